"""The coupled model with the out-of-plane layer (issue 22, tire_fmu/models/out_of_plane.py): in plane unchanged
with zero side slip, camber and yaw; cornering signs; combined slip; state round trip; bad inputs named."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tire_fmu.interface import ModelInputError
from tire_fmu.models.config import ModelConfig
from tire_fmu.models.coupled import CoupledTireModel
from tire_fmu.models.out_of_plane import LAYER_OUTPUTS, OutOfPlaneTireModel
from tire_fmu.models.registry import create_model
from tire_fmu.parameters import load_parameter_set
from tire_fmu.physics import ring_step as rs

V = 60 / 3.6
Z = 0.3123          # ~4 kN at 60 km/h on the default set


@pytest.fixture(scope="module")
def params():
    return load_parameter_set()


def _run(model, n, torque=lambda k: 0.0, **layer):
    model.initialise(axle_z=Z, speed=V)
    rows = []
    for k in range(n):
        if layer:
            model.advance(1e-3, 0.0, 0.0, Z, V, torque(k), **layer)
        else:
            model.advance(1e-3, 0.0, 0.0, Z, V, torque(k))
        rows.append(model.output_vector[:rs.N_OUT].copy())
    return np.array(rows)


@pytest.mark.parametrize("road", ["", "rectangular_cleat:height=0.015,width=0.02,position=0.3"])
def test_in_plane_outputs_bit_identical_without_side_slip(params, road):
    """Zero lateral velocity, camber and yaw rate: every in-plane output of every step equals the in-plane model's
    bit for bit (flat-road table route and the compiled contact solve over a cleat), with a drive/brake torque."""
    config = ModelConfig(road_profile=road)
    torque = lambda k: 0.0 if k < 30 else (250.0 if k < 70 else -500.0)       # noqa: E731
    a = _run(CoupledTireModel(params, config), 110, torque)
    b = _run(OutOfPlaneTireModel(params, config), 110, torque)
    assert np.array_equal(a, b)


def test_registry_coupled_is_the_layered_model(params):
    assert isinstance(create_model("coupled", params, ModelConfig()), OutOfPlaneTireModel)
    assert isinstance(create_model("in_plane", params, ModelConfig()), CoupledTireModel)


def test_cornering_signs_trail_and_camber(params):
    """alpha = 2 deg (V_y < 0): Fy > 0 with C_Falpha / Fz within the field's 12-20 /rad at ~4 kN, Mz = -t Fy with a
    trail of a few cm, Mx ~ R_l Fy; camber 2 deg: Fy < 0 (towards the lean), camber stiffness 0.5-1.5 Fz/rad."""
    m = OutOfPlaneTireModel(params, ModelConfig())
    alpha = math.radians(1.0)
    _run(m, 300, lateral_velocity=-V * math.tan(alpha))
    o = dict(zip(m.output_fields, m.output_vector))
    assert o["slip_angle"] == pytest.approx(alpha, rel=1e-12)
    assert 12.0 < o["Fy"] / alpha / o["Fz"] < 20.0
    trail = -o["Mz"] / o["Fy"]
    assert 0.01 < trail < 0.05
    assert o["Mx"] == pytest.approx(o["belt_z"] * o["Fy"], rel=0.1)
    gamma = math.radians(2.0)
    _run(m, 300, camber=gamma)
    o = dict(zip(m.output_fields, m.output_vector))
    assert o["Fy"] < 0.0
    assert 0.5 < -o["Fy"] / gamma / o["Fz"] < 1.5
    # the belt rolls back against the camber thrust's moment R_l Fy on the sidewall (K_gamma): the brush sees less
    assert 0.8 * gamma < o["camber_contact"] < gamma


def test_combined_slip_shares_one_friction_circle(params):
    """A brake torque of 900 N.m at alpha = 6 deg: the prescribed torque still gets its Fx (= T / R_e in steady
    state) but needs more longitudinal slip than at alpha = 0 (the friction budget F_x / F_x^pure fed back to the
    in-plane brush, lagged one step), and the lateral force falls below the free-rolling one; at alpha = 0 the
    factor is exactly 1 and the resultant stays inside mu F_z."""
    torque = lambda k: -900.0            # noqa: E731
    vy = -V * math.tan(math.radians(6.0))
    m = OutOfPlaneTireModel(params, ModelConfig())
    _run(m, 300, torque, lateral_velocity=0.0)
    assert m._scale == 1.0
    kappa_pure = m.output_value("slip_ratio")
    _run(m, 300, lateral_velocity=vy)
    Fy_free = m.output_value("Fy")
    _run(m, 300, torque, lateral_velocity=vy)
    assert m._scale < 1.0
    assert m.output_value("slip_ratio") < kappa_pure < 0.0
    assert 0.0 < m.output_value("Fy") < Fy_free
    assert math.hypot(m.output_value("Fx"), m.output_value("Fy")) <= params.mu * m.output_value("Fz") * 1.02


def test_state_round_trip_with_side_slip(params):
    m = OutOfPlaneTireModel(params, ModelConfig())
    layer = dict(lateral_velocity=-0.6, camber=0.02, yaw_rate=0.1, mu_scale=0.8)
    _run(m, 50, **layer)
    saved = m.get_state()
    for _ in range(40):
        m.advance(1e-3, 0.0, 0.0, Z, V, 0.0, **layer)
    first = m.output_vector.copy()
    m.set_state(saved)
    for _ in range(40):
        m.advance(1e-3, 0.0, 0.0, Z, V, 0.0, **layer)
    assert np.array_equal(first, m.output_vector)
    assert first[rs.N_OUT + LAYER_OUTPUTS.index("Fy")] != 0.0


@pytest.mark.parametrize("name, value", [("lateral_velocity", math.nan), ("camber", 0.7), ("yaw_rate", -math.inf),
                                         ("mu_scale", 0.0)])
def test_bad_layer_input_names_the_variable(params, name, value):
    m = OutOfPlaneTireModel(params, ModelConfig())
    m.initialise(axle_z=Z, speed=V)
    before = m.get_state()
    with pytest.raises(ModelInputError, match=name):
        m.advance(1e-3, 0.0, 0.0, Z, V, 0.0, **{name: value})
    after = m.get_state()
    assert np.array_equal(before["in_plane"]["st"], after["in_plane"]["st"])
    assert np.array_equal(before["y"], after["y"])


def test_mu_scale_lowers_the_peak_lateral_force(params):
    m = OutOfPlaneTireModel(params, ModelConfig())
    vy = -V * math.tan(math.radians(12.0))
    _run(m, 300, lateral_velocity=vy)
    full = m.output_value("Fy")
    _run(m, 300, lateral_velocity=vy, mu_scale=0.5)
    half = m.output_value("Fy")
    Fz = m.output_value("Fz")
    assert half < 0.5 * params.mu * Fz * 1.02 and half < 0.6 * full


def test_brush_runs_on_the_contact_solves_pressure_on_every_compiled_route(params):
    """Over a cleat (the compiled solve, route ROUTE_SAMPLED) the brush's footprint is the solve's node shape, and on
    the level stretch before the cleat (the flat table) the table's stored shape of the same solve: on both its forces
    sum to the contact's F_z, its pressure centre is the solve's (-My_contact / F_z) and it spans the contact
    length."""
    from tire_fmu.physics import out_of_plane as op
    from tire_fmu.physics.rigid_ring import C_FZ, C_LEN
    m = OutOfPlaneTireModel(params, ModelConfig(road_profile="rectangular_cleat:height=0.0125,width=0.01,position=0.6"))
    m.initialise(axle_z=Z, speed=V)
    vy = -V * math.tan(math.radians(2.0))
    seen = []
    for k in range(300):
        m.advance(1e-3, 0.0, V * (k + 1) * 1e-3, Z, V, 0.0, lateral_velocity=vy)
        seen.append(int(m._lay[op.L_NODES]))
        assert m.footprint_from_solve
        c = m.inner._st[rs.C:]
        Fz = c[C_FZ]
        assert math.isclose(float(np.sum(m._fz)), Fz, rel_tol=1e-12)
        # the solve's lever: My_contact sums R_e sin(phi) F_i, the brush x = -R_e phi (0.2 mm at the cleat; on the
        # table its two points' shapes interpolated)
        assert abs(float(np.sum(m._fz * m._x)) / Fz - (-c[2] / Fz)) < 5e-4
        assert math.isclose(float(m._x[0] - m._x[-1]) * len(m._x) / (len(m._x) - 1), c[C_LEN], rel_tol=1e-9)
    assert set(seen[:20]) == {2} and 1 in seen


def test_lateral_force_is_continuous_where_the_route_changes_from_the_table_to_the_solve(params):
    """Approaching a cleat the in-plane contact changes from the flat-road table to the compiled solve; the brush's
    footprint is the same solve's shape on both (the table stores each point's node shape), so F_y changes there by
    no more than between two steps on the level: measured 0.0004 % at 4 kN, 2 deg (step before: 0.0006 %); with the
    parabola on the table it jumped by up to 9 % (issue 22)."""
    from tire_fmu.physics import out_of_plane as op
    m = OutOfPlaneTireModel(params, ModelConfig(road_profile="rectangular_cleat:height=0.0125,width=0.01,position=1.2"))
    vy = -V * math.tan(math.radians(2.0))
    m.initialise(axle_z=Z, speed=V, lateral_velocity=vy)
    fy, nodes = [], []
    for k in range(70):
        m.advance(1e-3, 0.0, V * (k + 1) * 1e-3, Z, V, 0.0, lateral_velocity=vy)
        fy.append(m.output_value("Fy"))
        nodes.append(int(m._lay[op.L_NODES]))
    i = nodes.index(1)
    assert set(nodes[:i]) == {2} and i > 10
    assert abs(fy[i] - fy[i - 1]) < 1e-4 * abs(fy[i - 1])


def test_contact_point_is_the_pressure_centre_under_the_wheel(params):
    """contact_point_x is belt_x plus the footprint's pressure centre, which is the contact solve's own (-M_y,contact
    / F_z: ahead of the belt centre in rolling, 0.8 mm at 4 kN 60 km/h); with no camber the contact point is at the
    wheel's axle_y and on the flat road's level (z = 0), a shift of axle_y moves it by as much; camber moves its foot
    towards +y (C-axis: the bottom of a wheel cambered about +x moves to +y, R_l tan(gamma) for a rigid wheel) but by
    less, since the pressure shifts to the lower shoulder at -y (y_p = -gamma K_z w^2 / (12 F_z)): measured 5.8 mm
    against R_l tan(gamma) = 15.8 mm at 0.05 rad."""
    out = []
    for axle_y, camber in ((0.0, 0.0), (1.5, 0.0), (0.0, 0.05)):
        m = OutOfPlaneTireModel(params, ModelConfig())
        m.inner.set_lateral_position(axle_y)
        m.initialise(axle_x=5.0, axle_z=Z, speed=V, camber=camber)
        for k in range(300):
            m.advance(1e-3, 0.0, 5.0 + V * (k + 1) * 1e-3, Z, V, 0.0, camber=camber)
        o = m._step_outputs()
        c = m.inner._st[rs.C:]
        assert abs(o.contact_point_x - o.belt_x - (-c[2] / c[0])) < 5e-4
        assert 0.0 < o.contact_point_x - o.belt_x < 0.01
        out.append(o)
    flat, shifted, cambered = out
    assert flat.contact_point_y == 0.0 and flat.contact_point_z == 0.0
    assert shifted.contact_point_y == 1.5 and shifted.contact_point_x == flat.contact_point_x
    R_l = cambered.belt_z - cambered.contact_point_z
    assert 0.0 < cambered.contact_point_y < R_l * math.tan(0.05)


def test_contact_point_height_is_the_road_under_the_pressure_centre(params):
    """contact_point_z is the road's surface under the footprint's pressure centre: on the top of a 10 mm high,
    0.4 m wide box (the axle over its middle, the whole footprint, 0.1 m, on it) the box's height, before it the level
    road, under a uniform
    road_height lift the lift on top of both (closed form: the profile's height at the pressure centre's road
    coordinate, plus the lift)."""
    road = "rectangular_cleat:height=0.01,width=0.4,position=1.0"
    for lift in (0.0, 0.003):
        m = OutOfPlaneTireModel(params, ModelConfig(road_profile=road))
        m.initialise(axle_z=Z + lift, speed=2.0, road_height=lift)
        heights = {}
        for k in range(650):                        # 1.3 m at 2 m/s: the axle from 0 to 1.3 m (the box: 1.0-1.4 m)
            m.advance(1e-3, lift, 0.0, Z + lift, 2.0, 0.0)
            s = 2.0 * (k + 1) * 1e-3
            if abs(s - 0.4) < 1e-9 or abs(s - 1.2) < 1e-9:
                heights[round(s, 3)] = m._step_outputs().contact_point_z
        assert heights[0.4] == pytest.approx(lift, abs=1e-12)          # 0.4 m ahead of the box: the level road
        assert heights[1.2] == pytest.approx(lift + 0.01, abs=1e-12)   # the footprint on the box's top


def _lateral_run(params, n=300, **config):
    """2 deg at ~4 kN, 60 km/h: (F_y per step, the footprint source per step: 1 the contact solve's node shape, 2 the
    flat table's stored solve shape, 0 Pacejka's parabola)."""
    from tire_fmu.physics import out_of_plane as op
    m = OutOfPlaneTireModel(params, ModelConfig(**config))
    vy = -V * math.tan(math.radians(2.0))
    m.initialise(axle_z=Z, speed=V, lateral_velocity=vy)
    Fy, source = [], []
    for _ in range(n):
        m.advance(1e-3, 0.0, 0.0, Z, V, 0.0, lateral_velocity=vy)
        Fy.append(m.output_value("Fy"))
        source.append(float(m._lay[op.L_NODES]))
    return np.array(Fy), np.array(source)


def test_python_solved_routes_take_the_solve_node_shape(params):
    """The routes whose contact the Python side solves (``contact_table = false``; trapezoidal cleats) give the brush
    the solve's nodal pressure, not the parabola.  On a road flat to 0.1 um (random, rms 1e-7 m) the compiled route
    solves every contact (ROUTE_SAMPLED) and ``contact_table = false`` solves the same contacts in Python with the same
    kernel: F_y is the same at every step, bit for bit (before: the table's interpolated shape, 4.8e-6 apart).  On the
    plain flat road the Python solve's F_y is within 1e-6 of the table route's (the table interpolates F_z and the
    shape between its points: measured 4.6e-7).  On a trapezoidal cleat the footprint is the solve's on the cleat and
    the table's on the level road, never the parabola (before: the parabola on the cleat)."""
    road = "random:rms=1e-7,seed=1"
    compiled, src_c = _lateral_run(params, road_profile=road)
    python, src_p = _lateral_run(params, road_profile=road, contact_table=False)
    assert set(src_c) == set(src_p) == {1.0}
    assert np.array_equal(compiled, python)
    table, src_t = _lateral_run(params)
    flat_python, src_f = _lateral_run(params, contact_table=False)
    assert set(src_t) == {2.0} and set(src_f) == {1.0}
    assert np.max(np.abs(flat_python - table)) < 1e-6 * np.max(np.abs(table))
    _, src_trap = _lateral_run(params, 200, road_profile=(
        "trapezoidal_cleat:height=0.01,top_width=0.02,ramp_length=0.01,position=1.0"))
    assert set(src_trap) == {1.0, 2.0}


def test_lateral_force_is_smooth_in_the_load_where_contact_nodes_leave():
    """F_y / F_z at a fixed slip angle (1.1 deg, 10.4 m/s) over a slow load ramp, 3.4 -> 3.1 kN in 4 s: the flat
    table's solve changes its contact set by one node several times on the way (17 -> 16 nodes at 3.24 kN), and the
    brush's footprint must follow continuously (``node_shape_kernel``: the pressure falls to zero at the solve's
    interpolated edges).  With the edges half a cell beyond the outermost nodes, F_y jumped by 7 % within 4 N there
    (the vehicle's steady circle showed the kink).  Smoothness: within 0.5 % of a quadratic in F_z (measured 0.14 %,
    the brush's start transient and the cells' own small steps)."""

    from tire_fmu.models.instance import TireInstance
    from tire_fmu.simulation.python_runner import PythonRunner

    V, alpha = 10.4, 0.019
    z0 = PythonRunner().axle_height_for_load({}, 3400.0, V)
    z1 = PythonRunner().axle_height_for_load({}, 3100.0, V)
    inst = TireInstance()
    for name, value in (("axle_z", z0), ("speed", V), ("lateral_velocity", -V * math.tan(alpha))):
        inst.set(name, value)
    inst.setup_experiment(0.0)
    inst.enter_initialisation()
    assert inst.exit_initialisation() == 0
    t, rows, n = 0.0, [], 4000
    for k in range(n + 500):                       # 0.5 s settling, then the ramp
        inst.set("axle_z", z0 if k < 500 else z0 + (z1 - z0) * (k - 500) / n)
        assert inst.do_step(t, 1e-3) == 0
        t += 1e-3
        if k >= 500:
            rows.append(inst.values_of(("Fz", "Fy")))
    fz, fy = np.array(rows).T
    ratio = fy / fz
    residual = ratio - np.polyval(np.polyfit(fz, ratio, 2), fz)
    assert fz.max() - fz.min() > 250.0
    assert np.abs(residual).max() <= 5e-3 * ratio.mean()


def test_a_refused_step_leaves_the_friction_and_couplings_as_they_were(params):
    """A step refused by the in-plane model (the axle 0.2 m into the road) after the layer set its inputs for it (a
    new mu_scale, the lateral velocity, the lagged brush forces) leaves both layers as before: the same step with the
    old inputs then gives what a model that never saw the refused one gives, bit for bit."""
    vy = -V * math.tan(math.radians(4.0))

    def settled():
        m = OutOfPlaneTireModel(params, ModelConfig())
        m.initialise(axle_z=Z, speed=V, lateral_velocity=vy)
        for _ in range(100):
            m.advance(1e-3, 0.0, 0.0, Z, V, 0.0, lateral_velocity=vy)
        return m

    a, b = settled(), settled()
    with pytest.raises(ModelInputError):
        a.advance(1e-3, 0.0, 0.0, Z - 0.2, V, 0.0, lateral_velocity=-vy, mu_scale=0.5)
    a.advance(1e-3, 0.0, 0.0, Z, V, 0.0, lateral_velocity=vy)
    b.advance(1e-3, 0.0, 0.0, Z, V, 0.0, lateral_velocity=vy)
    assert np.array_equal(a.output_vector, b.output_vector)
