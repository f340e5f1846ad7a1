"""Quarter-car co-simulation (TireRing + QuarterCar FMUs): scenario checks and backend agreement."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tire_fmu.scenarios.quarter_car import run_quarter_car
from tire_fmu.simulation.cosim import cosimulate
from tire_fmu.scenarios import load_scenario


def test_quarter_car_cleat_scenario(tmp_path, tire_fmu_path, quarter_car_fmu_path):
    spec = load_scenario("quarter_car_cleat")
    summary = run_quarter_car(spec, tmp_path, "qc")
    json.dumps(summary)  # serialisable
    assert summary["static_ok"], summary["Fz_before_cleat_max_rel_error"]
    assert summary["Fz_before_cleat_max_rel_error"] < 0.01
    assert summary["decay_ok"] and summary["checks_passed"]
    assert summary["Fz_max_N"] > 1.2 * summary["static_load_N"]  # the cleat excites the system
    assert summary["static_load_N"] == pytest.approx((350.0 + 40.0) * 9.81)
    assert (tmp_path / "qc.csv").is_file() and (tmp_path / "qc.png").stat().st_size > 10_000
    header = (tmp_path / "qc.csv").read_text().splitlines()[0]
    assert "body_acc [m/s2]" in header and "Fz [N]" in header
    # one real-time factor (issue 21): the stepping loop's wall time over the simulated time; instantiation and
    # initialisation beside it, disjoint parts of the call that wall_s times
    assert 0.0 < summary["stepping_s"] < summary["wall_s"]
    assert summary["instantiate_s"] + summary["initialise_s"] + summary["stepping_s"] < summary["wall_s"]
    assert summary["real_time_factor"] == summary["stepping_s"] / summary["duration_s"]


@pytest.mark.parametrize("coupling", ["jacobi", "gauss_seidel"])
def test_fmu_and_python_backends_agree(coupling, tire_fmu_path, quarter_car_fmu_path):
    tire = {"n_nodes": 120, "n_modes": 20, "road_profile": "rectangular_cleat:height=0.02,width=0.05,position=0.8"}
    a = cosimulate(tire, {}, 40 / 3.6, 0.15, 1e-3, coupling=coupling, backend="fmu")
    b = cosimulate(tire, {}, 40 / 3.6, 0.15, 1e-3, coupling=coupling, backend="python")
    for name in ("Fz", "axle_z", "body_acc"):
        np.testing.assert_allclose(a[name], b[name], rtol=1e-9, atol=1e-12, err_msg=name)
    assert np.ptp(a["Fz"]) > 500.0
