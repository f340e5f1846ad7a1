"""The wheel's heading on the world road (issue 22 "Wheel kinematics as inputs"): the ``heading`` input.

With a heading psi (yaw of the wheel plane's forward axis from world +x about +z, counter-clockwise) the in-plane
axle motion is the world motion projected on the wheel plane, dX cos psi_m + dY sin psi_m (psi_m: the mean heading
of the interval), and a world road that varies across y (cross slope, grid, crg) is sampled along the heading: the
footprint at xi ahead of the axle sees z(X + xi cos psi, Y + xi sin psi).  Heading 0 is today's model, bit for bit.
Through :class:`TireInstance`, the FMU's life cycle (the FMU and the Python runner agree bit for bit by
construction); the FMU's own checks of ``heading`` (its modelDescription entry, NaN/inf refused naming it) are in
``tests/simulation/test_fmu_build.py`` and the bad-input matrix of ``tests/simulation/test_fmu_bad_inputs.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tire_fmu.interface import ERROR, OK
from tire_fmu.models.config import ModelConfig
from tire_fmu.models.coupled import CoupledTireModel
from tire_fmu.models.instance import TireInstance
from tire_fmu.models.registry import create_model
from tire_fmu.parameters import load_parameter_set
from tire_fmu.physics import ring_step as rs

SMALL = {"n_nodes": 120, "n_modes": 20}
V = 10.0                        # [m/s]
DT = 1e-3                       # communication step [s]
OUT = ("Fx", "Fy", "Fz", "My", "Mz", "omega", "loaded_radius", "belt_x", "belt_z", "contact_point_x",
       "contact_point_y", "contact_point_z", "road_cross_slope")


@pytest.fixture(scope="module")
def axle_z():
    """The axle height of 4 kN on the flat road at V [m]."""
    return CoupledTireModel(load_parameter_set(**SMALL), ModelConfig()).axle_height_for_load(4000.0, V)


def _grid(path, xs, ys, z) -> str:
    """Write the grid road z(X, Y) [m] (a function of the mesh arrays) at xs, ys [m] to path; its road spec."""
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    Z = z(X, Y)
    rows = ["x\\y," + ",".join(repr(float(y)) for y in ys)]
    rows += [repr(float(x)) + "," + ",".join(repr(float(v)) for v in Z[i]) for i, x in enumerate(xs)]
    path.write_text("\n".join(rows) + "\n")
    return f"grid:path={path}"


def _tire(road: str, inputs: dict, heading: float | None = None) -> TireInstance:
    inst = TireInstance()
    for k, v in {**SMALL, "road_profile": road, **inputs}.items():
        assert inst.set(k, v) == OK
    if heading is not None:
        assert inst.set("heading", heading) == OK
    inst.enter_initialisation()
    assert inst.exit_initialisation() == OK, inst.values["error_message"]
    return inst


def _run(inst: TireInstance, n: int, inputs, k0: int = 0) -> dict:
    """n steps of DT from k0 DT, inputs(k) -> {name: value} for the step ending at (k + 1) DT; the OUT histories."""
    out = {name: np.empty(n) for name in OUT}
    for i in range(n):
        k = k0 + i
        for name, value in inputs(k).items():
            inst.set(name, value)
        assert inst.do_step(k * DT, DT) == OK, inst.values["error_message"]
        for name in OUT:
            out[name][i] = inst.get(name)
    return out


def _along(x0, y0, psi, z, speed=V, lift=None):
    """Inputs of a wheel rolling along its heading psi from (x0, y0) at speed; z(d) the axle height at distance d."""
    c, s = math.cos(psi), math.sin(psi)

    def inputs(k):
        d = speed * (k + 1) * DT
        out = {"axle_x": x0 + d * c, "axle_y": y0 + d * s, "axle_z": z(d), "speed": speed}
        if lift is not None:
            out["road_height"] = lift(d)
        return out
    return inputs


# ---- (a) a ramp z = a x + b y seen along the heading -------------------------------------------------------------
def test_ramp_is_seen_with_the_along_path_slope_point_by_point_and_in_the_loads(tmp_path, axle_z):
    """A grid road that is a pure ramp z = a x + b y (a = 0.01, b = 0.02), a tire at heading psi = 0.5 rad, standing
    and rolling along its heading with the axle following the ramp.

    (1) Point by point: the road under the footprint is a (X + xi cos psi) + b (Y + xi sin psi) (linear: the
        bilinear grid and the line's linear samples are exact, 1e-12 m), at the start and after 2 m of travel.
    (2) Second route: a tire at heading 0 on the ramp z = g (x - X0) + h0 of the along-path slope
        g = a cos psi + b sin psi, with the same height h0 under the axle, sees the same road along its path: the
        same F_z, F_x, loaded radius (1e-9 relative, 1e-6 N: rounding of the sampled road).
    (3) Closed forms of the tilt: standing, F_x = -g F_z, the vertical load's component down the slope, within 2 %
        (the ring's contact forces are radial, not normal to the road: measured 1.3 %); F_z equal to a uniform lift
        by h0 within 1 % (the tilted footprint's vertical geometry, measured 0.41 % at g = 0.018) and the loaded
        radius the axle's height above the ramp's reference plane, z_axle - 0 (the grid's heights are the road
        profile's, not a lift: ``loaded_radius`` subtracts only road_height and a cross slope)."""
    a, b, psi, X0, Y0 = 0.01, 0.02, 0.5, 3.0, 1.2
    g = a * math.cos(psi) + b * math.sin(psi)
    h0 = a * X0 + b * Y0
    xs = ys = np.linspace(-20.0, 40.0, 61)
    ramp = _grid(tmp_path / "ramp.csv", xs, ys, lambda X, Y: a * X + b * Y)
    along = _grid(tmp_path / "along.csv", xs, ys, lambda X, Y: g * (X - X0) + h0 + 0.0 * Y)
    z = axle_z + h0
    xi = np.linspace(-0.2, 0.2, 81)
    for speed in (0.0, V):
        start = {"axle_x": X0, "axle_y": Y0, "axle_z": z, "speed": speed}
        tilted, straight = _tire(ramp, start, heading=psi), _tire(along, start)
        lifted = _tire("", {**start, "road_height": h0})
        model = tilted.model.inner
        closed = a * (X0 + xi * math.cos(psi)) + b * (Y0 + xi * math.sin(psi))
        np.testing.assert_allclose(model.road.profile.height(model.s_at(0.0) + xi), closed, rtol=0.0, atol=1e-12)
        for name in ("Fz", "Fx", "loaded_radius"):
            assert tilted.get(name) == pytest.approx(straight.get(name), rel=1e-9, abs=1e-6), (speed, name)
        assert tilted.get("loaded_radius") == z
        if speed == 0.0:
            assert tilted.get("Fx") == pytest.approx(-g * tilted.get("Fz"), rel=0.02)
            assert tilted.get("Fz") == pytest.approx(lifted.get("Fz"), rel=0.01)
        else:
            n = 200                              # 2 m along the heading, the axle following the ramp
            ra = _run(tilted, n, _along(X0, Y0, psi, lambda d: z + g * d))
            rb = _run(straight, n, _along(X0, Y0, 0.0, lambda d: z + g * d))
            np.testing.assert_allclose(ra["Fz"], rb["Fz"], rtol=1e-9)
            np.testing.assert_allclose(ra["Fx"], rb["Fx"], rtol=0.0, atol=1e-6)
            X, Y = X0 + 2.0 * math.cos(psi), Y0 + 2.0 * math.sin(psi)
            closed = a * (X + xi * math.cos(psi)) + b * (Y + xi * math.sin(psi))
            np.testing.assert_allclose(model.road.profile.height(model.s_at(tilted.time) + xi), closed, rtol=0.0,
                                       atol=1e-12)
            # the slope across the wheel plane: -a sin psi + b cos psi (1e-12)
            assert ra["road_cross_slope"][-1] == pytest.approx(-a * math.sin(psi) + b * math.cos(psi), rel=1e-12)
            # the contact point in the world: ahead of the axle along the heading by the belt's and the pressure
            # centre's offsets (a few mm here), not across it (no side slip or camber: 1e-6 m)
            dx, dy = ra["contact_point_x"][-1] - X, ra["contact_point_y"][-1] - Y
            assert 0.0 < dx * math.cos(psi) + dy * math.sin(psi) < 0.03
            assert abs(-dx * math.sin(psi) + dy * math.cos(psi)) < 1e-6


# ---- (b) a transverse strip crossed at an angle ----------------------------------------------------------------
def test_transverse_strip_crossed_at_a_heading_is_longer_by_one_over_cos(tmp_path, axle_z):
    """A grid road with a strip 0.3 m wide and 10 mm high across the road (constant in y, 2 mm edges), crossed at
    heading psi = 0.8 rad from (0, 0) at 10 m/s.  Along the path the strip is z_strip(s cos psi): (1) closed form,
    sample by sample the F_z of a tire at heading 0 on the grid stretched by 1/cos psi along x, within 1e-9 of the
    event's 3 kN range (the line is sampled at every grid line it crosses, so its linear interpolation has the
    strip's kinks exactly: rounding, measured 3e-10 N);
    (2) the event (F_z above half its peak) starts x1 (1/cos psi - 1) / V later and lasts w (1/cos psi - 1) / V
    longer than the crossing at heading 0 of the same grid (the footprint's own share cancels), within 0.5 ms (the
    crossings interpolated between 1 ms samples; measured 0.09 ms / 0.02 ms)."""
    psi, x1, w, h, e = 0.8, 1.0, 0.3, 0.01, 0.002
    xs = np.array([-10.0, x1, x1 + e, x1 + w - e, x1 + w, 60.0])
    zs = [0.0, 0.0, h, h, 0.0, 0.0]
    ys = np.array([-50.0, 50.0])
    strip = _grid(tmp_path / "strip.csv", xs, ys, lambda X, Y: np.interp(X, xs, zs) + 0.0 * Y)
    c = math.cos(psi)
    stretched = _grid(tmp_path / "stretched.csv", xs / c, ys, lambda X, Y: np.interp(X, xs / c, zs) + 0.0 * Y)
    n, level = 260, {"axle_z": axle_z, "speed": V}
    fz = _run(_tire(strip, level, heading=psi), n, _along(0.0, 0.0, psi, lambda d: axle_z))["Fz"]
    ref = _run(_tire(stretched, level), n, _along(0.0, 0.0, 0.0, lambda d: axle_z))["Fz"]
    square = _run(_tire(strip, level), n, _along(0.0, 0.0, 0.0, lambda d: axle_z))["Fz"]
    assert np.ptp(fz) > 2500.0
    assert np.max(np.abs(fz - ref)) <= 1e-9 * np.ptp(fz)
    t = (np.arange(n) + 1) * DT

    def event(f):
        lvl = 0.5 * (f[0] + f.max())
        i = np.flatnonzero(f > lvl)
        i0, i1 = i[0], i[-1]
        on = t[i0 - 1] + (lvl - f[i0 - 1]) / (f[i0] - f[i0 - 1]) * DT
        off = t[i1] + (lvl - f[i1]) / (f[i1 + 1] - f[i1]) * DT
        return on, off - on
    (on, length), (on0, length0) = event(fz), event(square)
    assert on - on0 == pytest.approx(x1 * (1.0 / c - 1.0) / V, abs=5e-4)
    assert length - length0 == pytest.approx(w * (1.0 / c - 1.0) / V, abs=5e-4)


# ---- (c) heading 0 is today's model ------------------------------------------------------------------------------
ROADS = ["", "rectangular_cleat:height=0.02,width=0.05,position=2.4", "flat:cross_slope=0.03",
         "random:rms=0.004,seed=3", "crg:belgian_block_ride.crg"]


@pytest.mark.parametrize("road", ROADS + ["grid"], ids=["flat", "cleat", "cross_slope", "random", "crg", "grid"])
def test_heading_zero_is_bit_identical_to_no_heading_input(road, tmp_path, axle_z):
    """The FMU's model through the instance with heading = 0 set (axle_y moving: the grid's lateral section and the
    cross slope's lift follow it) against the model driven without any heading call: equal bit for bit
    (np.array_equal).  And a model that ran at a heading and is started again at heading 0 has today's lateral
    section back (the profile's samples and the compiled route's level regions bit for bit those of a fresh model)
    and today's outputs (1e-9 relative: its contact solver's warm start differs, below the Newton tolerance)."""
    if road == "grid":
        xs, ys = np.linspace(-5.0, 20.0, 51), np.array([-1.0, 0.0, 0.3, 1.0])
        road = _grid(tmp_path / "g.csv", xs, ys, lambda X, Y: 0.01 * np.sin(3.0 * X) * (1.0 + Y))
    x0, n = 2.1, 60

    def y(k):
        return 0.1 + 0.002 * k                         # a moving lateral position
    inst = _tire(road, {"axle_x": x0, "axle_y": y(-1), "axle_z": axle_z, "speed": V}, heading=0.0)
    got = _run(inst, n, lambda k: {"axle_x": x0 + V * (k + 1) * DT, "axle_y": y(k), "heading": 0.0})
    p = load_parameter_set(**SMALL)
    fresh, turned = (create_model("coupled", p, ModelConfig(road_profile=road)) for _ in range(2))
    turned.set_lateral_position(0.7)
    turned.set_heading(0.7)
    turned.initialise(axle_x=x0, axle_z=axle_z, speed=V)
    for k in range(5):
        turned.step(DT, 0.0, x0 + 0.7 * V * (k + 1) * DT, axle_z, V)
    turned.set_heading(0.0)
    for model in (fresh, turned):
        model.set_lateral_position(y(-1))
        model.initialise(axle_x=x0, axle_z=axle_z, speed=V)
    a, b = fresh.road.profile, turned.road.profile
    assert np.array_equal(a.height(np.linspace(-5, 25, 3001)), b.height(np.linspace(-5, 25, 3001)))
    if hasattr(a, "s"):
        assert np.array_equal(a.s, b.s) and np.array_equal(a.z, b.z)
    ra, rb = fresh.road_contact.route_for(V).rd, turned.road_contact.route_for(V).rd
    assert np.array_equal(ra[rs.R_LO_END:rs.R_HI_LEVEL + 1], rb[rs.R_LO_END:rs.R_HI_LEVEL + 1])
    assert ra[rs.R_ZMAX] == rb[rs.R_ZMAX]
    runs = {}
    for name, model in (("fresh", fresh), ("turned", turned)):
        outs = []
        for k in range(n):
            model.set_lateral_position(y(k))
            o = model.step(DT, 0.0, x0 + V * (k + 1) * DT, axle_z, V)
            outs.append([getattr(o, q) for q in OUT[:-1]])
        runs[name] = np.array(outs)
    for i, q in enumerate(OUT[:-1]):
        assert np.array_equal(runs["fresh"][:, i], got[q]), (road, q)
        np.testing.assert_allclose(runs["turned"][:, i], got[q], rtol=1e-9, atol=1e-6, err_msg=q)


# ---- (d) a circle: the belt no longer sees the world-x acceleration ---------------------------------------------
def test_on_a_circle_fx_stays_the_straight_free_rolling_value(axle_z):
    """A master drives the wheel on a circle of R = 10 m at V = 10 m/s on a flat road (X = R sin(V t / R),
    Y = R (1 - cos(V t / R)), heading = V t / R, speed V, lateral_velocity 0) for a quarter turn.  With the heading
    the in-plane axle moves at V along the wheel plane: F_x, F_z, M_y and omega stay the straight run's (1e-6 N: the
    chord of each step is V dt (1 - (V dt / R)^2 / 24), 4e-8 shorter than the arc; measured 3e-9 N).  With the
    heading ignored (0) the axle's x-velocity V cos(V t / R) drives the belt: F_x leaves the free-rolling value by
    tens of N (the belt mass times V^2 / R plus the slip of speed against the axle motion; measured 67 N)."""
    R = 10.0
    n = int(round(0.5 * math.pi * R / V / DT))

    def circle(heading):
        def inputs(k):
            a = V * (k + 1) * DT / R
            return {"axle_x": R * math.sin(a), "axle_y": R * (1.0 - math.cos(a)), "heading": a if heading else 0.0}
        return inputs
    level = {"axle_z": axle_z, "speed": V}
    straight = _run(_tire("", level), n, lambda k: {"axle_x": V * (k + 1) * DT})
    turning = _run(_tire("", level, heading=0.0), n, circle(True))
    ignored = _run(_tire("", level), n, circle(False))
    for name, tol in (("Fx", 1e-6), ("Fz", 1e-6), ("My", 1e-6), ("omega", 1e-9)):
        assert np.max(np.abs(turning[name] - straight[name])) <= tol, name
    assert np.max(np.abs(ignored["Fx"] - straight["Fx"])) > 20.0
    # the wheel ends a quarter turn on, at (R, R) heading +y: its contact point there (the belt a few mm ahead)
    assert turning["contact_point_x"][-1] == pytest.approx(R, abs=1e-3)
    assert R < turning["contact_point_y"][-1] < R + 0.03


# ---- (e) bad input -----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("value", [math.nan, math.inf, -2e4])
def test_bad_heading_is_an_error_naming_it_and_the_value(value, axle_z):
    inst = _tire("", {"axle_z": axle_z, "speed": V})
    inst.set("heading", value)
    assert inst.do_step(0.0, DT) == ERROR
    message = inst.values["error_message"]
    assert "heading" in message and repr(value) in message, message


def test_state_restored_mid_turn_on_a_grid_road_gives_the_same_bits(tmp_path, axle_z):
    """Determinism: a snapshot (get_state, the FMU's fmi2GetFMUstate) taken mid-turn on a grid road with a cross
    slope, restored and stepped again, repeats the outputs bit for bit (the heading's path d, the last inputs and
    the line's window are rebuilt from the state)."""
    xs, ys = np.linspace(-5.0, 20.0, 101), np.linspace(-3.0, 3.0, 13)
    road = _grid(tmp_path / "g.csv", xs, ys, lambda X, Y: 0.004 * np.sin(2.0 * X + Y)) + ",cross_slope=0.02"
    R = 15.0

    def turn(k):
        a = V * (k + 1) * DT / R
        return {"axle_x": R * math.sin(a), "axle_y": R * (1.0 - math.cos(a)), "heading": a}
    inst = _tire(road, {"axle_z": axle_z, "speed": V}, heading=0.0)
    _run(inst, 50, turn)
    state = inst.get_state()
    first = _run(inst, 40, turn, k0=50)
    inst.set_state(state)
    again = _run(inst, 40, turn, k0=50)
    for name in OUT:
        assert np.array_equal(first[name], again[name]), name
