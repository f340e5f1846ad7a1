"""Scenario ride (scenarios/belgian_block.toml): a quarter car over the ASAM OpenCRG belgian block, through the FMU.

Short settings: 0.6 s at 30 km/h (x = 0 .. 5 m: the 2 m flat run-in and 3 m of blocks).  The checks:

- the impulse balance of the quarter car (a closed system under F_z and gravity):
  sum_k F_z,k dt - (m_s + m_u) g T = m_s dv_s + m_u dv_u, so the mean F_z is the static load up to the momentum
  change over T; measured residual ~1e-17 of load x T (the QuarterCar integrates the held F_z exactly), tolerance
  1e-9;
- the road the model builds from road_profile = "crg:..." under the axle equals tire-fmu road-eval's z: measured
  max 2.05 mm over the whole track (the curved road sampled on its 1 cm world grid, bilinear between: block
  edges), tolerance 3 mm (the scenario file's);
- the FMU and the Python backend give the same numbers.
"""

import csv

import numpy as np
import pytest
from validation_runs import run_cli_fmu, run_python, same_numbers, shortened

SHORT = {"duration_s = 2.5 ": "duration_s = 0.6 "}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("belgian_block")
    path = shortened("belgian_block", tmp, SHORT)
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_fmu_agrees_with_python(runs):
    py, fmu = runs
    same_numbers(py, fmu, ("mean_Fz_N", "Fz_rms_dev_N", "Fz_max_N", "Fz_min_N", "body_acc_rms_m_s2",
                           "road_vs_road_eval_max_m"))


def test_impulse_balance_and_mean_load(runs):
    _, s = runs
    load, T = s["static_load_N"], s["duration_s"]
    assert abs(s["impulse_balance_rel_residual"]) <= 1e-9 and s["momentum_ok"]
    # mean Fz / load - 1 is the momentum change over load x T (the same identity, read the other way)
    assert s["mean_Fz_rel_error"] == pytest.approx(s["momentum_change_N_s"] / (load * T), abs=1e-9)
    # the ride is a ride: the blocks shake the car (Fz varies by more than 10 % of the load)
    assert s["Fz_rms_dev_N"] > 0.1 * load and s["body_acc_rms_m_s2"] > 0.5


def test_road_under_the_axle_is_road_eval(runs):
    _, s = runs
    assert s["road_ok"] and s["road_vs_road_eval_max_m"] <= 3e-3
    with open(s["files"]["csv"]) as fh:
        rows = list(csv.DictReader(fh))
    x = np.array([float(r["x [m]"]) for r in rows])
    z = np.array([float(r["road_z [m]"]) for r in rows])
    z_eval = np.array([float(r["road_eval_z [m]"]) for r in rows])
    assert np.all(z[x < 1.99] == 0.0) and np.all(z_eval[x < 1.99] == 0.0)    # the flat run-in (border mode 1)
    on_road = x > 2.02
    assert np.ptp(z_eval[on_road]) > 0.05                                     # the blocks: over 5 cm of relief
    assert np.max(np.abs(z - z_eval)[on_road]) <= 3e-3
