"""One world road (issue 22; issue 23's four tires under a car): every tire samples the road at its own world (x, y).

``axle_x`` at initialisation is the road coordinate under the axle on the flat base (then it advances with
``speed``); ``axle_y`` is the lateral position where the in-plane contact samples the road (a grid road's section,
a cross slope's height); the drum is its own surface (road coordinate from 0, whatever axle_x says).
"""

from __future__ import annotations

import numpy as np
import pytest

from tire_fmu.interface import OK
from tire_fmu.models.config import ModelConfig
from tire_fmu.models.coupled import CoupledTireModel
from tire_fmu.models.instance import TireInstance
from tire_fmu.parameters import load_parameter_set
from tire_fmu.roads.profiles import RoadError

SMALL = {"n_nodes": 120, "n_modes": 20}
V = 50.0 / 3.0                  # 60 km/h [m/s]
WHEELBASE, TRACK = 2.7, 1.55    # a C-segment car [m]
DT = 1e-3                       # communication step [s]; WHEELBASE / V = 0.162 s = 162 steps
CLEAT = "rectangular_cleat:height=0.02,width=0.05,position=0.3"


def _car_tires(road: str, corners: dict, axle_z: float) -> dict:
    tires = {}
    for name, (x, y) in corners.items():
        inst = TireInstance()
        for k, v in {**SMALL, "road_profile": road, "axle_x": x, "axle_y": y, "axle_z": axle_z,
                     "speed": V}.items():
            assert inst.set(k, v) == OK
        inst.enter_initialisation()
        assert inst.exit_initialisation() == OK, inst.values["error_message"]
        tires[name] = inst
    return tires


def _run(tires: dict, corners: dict, n: int) -> dict:
    """n steps with the car moving at V (axle_x = x0 + V t, speed = V); Fz histories [N]."""
    fz = {name: np.empty(n) for name in tires}
    for k in range(n):
        for name, inst in tires.items():
            inst.set("axle_x", corners[name][0] + V * (k + 1) * DT)
            assert inst.do_step(k * DT, DT) == OK, inst.values["error_message"]
            fz[name][k] = inst.get("Fz")
    return fz


def _axle_z(load: float = 4000.0) -> float:
    return CoupledTireModel(load_parameter_set(**SMALL), ModelConfig()).axle_height_for_load(load, V)


def test_four_tires_on_one_cleat_string_rear_hits_wheelbase_over_speed_later():
    half = 0.5 * TRACK
    corners = {"FL": (0.0, half), "FR": (0.0, -half), "RL": (-WHEELBASE, half), "RR": (-WHEELBASE, -half)}
    n_delay = round(WHEELBASE / V / DT)
    assert n_delay == 162
    fz = _run(_car_tires(CLEAT, corners, _axle_z()), corners, n_delay + 40)
    # left and right see the same road (constant across y): bit for bit
    assert np.array_equal(fz["FL"], fz["FR"]) and np.array_equal(fz["RL"], fz["RR"])
    front, rear = fz["FL"][:40], fz["RL"][n_delay:n_delay + 40]
    assert front.max() - front.min() > 1500.0            # the front tires hit the cleat (a 2 cm cleat at 4 kN)
    assert np.ptp(fz["RL"][:n_delay - 40]) < 1.0        # the rear ones roll on level road meanwhile
    # the same history, wheelbase / speed later (the road coordinates differ by rounding only)
    np.testing.assert_allclose(rear, front, rtol=0.0, atol=1e-6 * front.max())


def test_grid_road_bump_under_the_left_track_only_hits_the_left_tire(tmp_path):
    path = tmp_path / "left_bump.csv"
    ys = [-2.0, 0.3, 0.4, 2.0]
    xs = [-10.0, 0.30, 0.31, 0.36, 0.37, 100.0]
    rows = ["x\\y," + ",".join(map(str, ys))]
    for x in xs:
        z = 0.02 if 0.31 <= x <= 0.36 else 0.0
        rows.append(f"{x}," + ",".join(str(z if y >= 0.4 else 0.0) for y in ys))
    path.write_text("\n".join(rows) + "\n")
    corners = {"FL": (0.0, 0.5 * TRACK), "FR": (0.0, -0.5 * TRACK)}
    tires = _car_tires(f"grid:path={path}", corners, _axle_z())
    fz = _run(tires, corners, 40)
    flat = _run(_car_tires("", {"F": (0.0, 0.0)}, _axle_z()), {"F": (0.0, 0.0)}, 40)["F"]
    assert fz["FL"].max() - flat.max() > 1500.0                        # the left tire hits the bump
    np.testing.assert_allclose(fz["FR"], flat, rtol=1e-12, atol=0.0)   # the right one sees level road
    # over the bump's lateral edge (y 0.3 .. 0.4 m: dz/dy = 0.2) the output shows the cross slope
    edge = _car_tires(f"grid:path={path}", {"E": (0.335, 0.35)}, _axle_z() + 0.01)["E"]
    assert edge.get("road_cross_slope") == pytest.approx(0.2, rel=1e-9)


def test_cross_slope_lifts_the_road_at_the_tires_y_same_load_above_the_local_surface():
    slope, y = 0.02, 0.775
    z = _axle_z()
    flat = _car_tires("", {"F": (0.0, y)}, z)["F"]
    sloped = _car_tires(f"flat:cross_slope={slope}", {"S": (0.0, y)}, z + slope * y)["S"]
    assert sloped.get("Fz") == pytest.approx(flat.get("Fz"), rel=1e-9)
    assert sloped.get("loaded_radius") == pytest.approx(flat.get("loaded_radius"), rel=1e-12)
    assert sloped.get("road_cross_slope") == slope and flat.get("road_cross_slope") == 0.0
    f1 = _run({"S": sloped}, {"S": (0.0, y)}, 5)["S"]
    f0 = _run({"F": flat}, {"F": (0.0, y)}, 5)["F"]
    np.testing.assert_allclose(f1, f0, rtol=1e-9)


def test_axle_x_at_initialisation_is_the_road_coordinate_on_the_flat_base_not_on_a_drum():
    p = load_parameter_set(**SMALL)
    z = _axle_z()

    def fz(x0, road, drum=0.0):
        m = CoupledTireModel(p, ModelConfig(road_profile=road, drum_radius=drum))
        m.initialise(axle_x=x0, axle_z=z, speed=V)
        return np.array([m.step(DT, 0.0, x0, z, V).Fz for _ in range(40)])
    # the world road: starting at x0 = 2 m over a cleat at 2.3 m is starting at 0 over one at 0.3 m
    np.testing.assert_allclose(fz(2.0, CLEAT.replace("0.3", "2.3")), fz(0.0, CLEAT), rtol=0, atol=1e-3)
    # the drum is its own surface: its road coordinate starts at 0 whatever axle_x says
    drum = "rectangular_cleat:height=0.01,width=0.02,position=0.3"
    assert np.array_equal(fz(5.0, drum, 1.25), fz(0.0, drum, 1.25))
    with pytest.raises(RoadError, match="drum_radius"):
        CoupledTireModel(p, ModelConfig(road_profile="flat:cross_slope=0.01", drum_radius=1.25))
