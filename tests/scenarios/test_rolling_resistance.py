"""Scenario rolling_resistance: -Fx/Fz of free rolling against speed, the ring's viscous part and C_rr."""

import pytest
from validation_runs import run_cli_fmu, run_python, same_numbers, shortened

SPEEDS = ("speeds_kmh = [20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0, 130.0]")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("rolling_resistance")
    path = shortened("rolling_resistance", tmp, {SPEEDS: "speeds_kmh = [20.0, 80.0, 130.0]"})
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_fmu_run_writes_the_issue_keys_and_agrees_with_python(runs):
    py, fmu = runs
    same_numbers(py, fmu, ("speeds_kmh", "rr_coefficient", "rr_coefficient_viscous", "Fx_N", "Fz_N"))
    assert fmu["speeds_kmh"] == [20.0, 80.0, 130.0]


def test_hysteresis_part_is_c_rr_and_viscous_part_grows_with_speed(runs):
    py, _ = runs
    # steady free rolling: M_rr = -C_rr F_z R_e on the belt adds exactly C_rr to -F_x/F_z (rigid-ring torque
    # balance, F_z of the contact = F_z of the rim in steady state); measured to 1e-14
    for h in py["rr_coefficient_hysteresis"]:
        assert h == pytest.approx(py["C_rr"], rel=1e-6)
    # the ring's rolling moment (3.109) comes from its viscous damping: proportional to speed (-Fx/Fz / V
    # constant within 1.0 % over 12 speeds from 20 to 130 km/h, measured)
    per_speed = [r / v for r, v in zip(py["rr_coefficient_viscous"], py["speeds_kmh"])]
    assert max(per_speed) / min(per_speed) - 1.0 < 0.015
    assert all(b > a for a, b in zip(py["rr_coefficient"], py["rr_coefficient"][1:]))


def test_iso_28580_condition_gives_the_calibrated_coefficient(tmp_path):
    # parameters/sets.py: C_rr = 0.0069 makes C_r = 0.010 at 80 km/h, 0.8 LI = 4942 N on the 2 m drum (C_rr
    # is rounded to 2 digits: measured 0.00998)
    path = shortened("rolling_resistance", tmp_path, {SPEEDS: "speeds_kmh = [80.0]", "load_N = 4000.0": "load_N = 4942.0",
                                                      "drum_diameter_m = 0.0 ": "drum_diameter_m = 2.0 "})
    s = run_python(path, tmp_path / "out")
    assert s["rr_coefficient"][0] == pytest.approx(0.010, rel=0.005)


def test_csv_columns_are_the_summary_values(runs):
    """The CSV a run writes has, column by column, the summary's values (a mutation probe: the total and the
    viscous coefficient swapped in the CSV passed every other test)."""
    import csv

    _py, fmu = runs
    with open(fmu["files"]["csv"], newline="") as fh:
        rows = list(csv.DictReader(fh))
    columns = {"speed_kmh": "speeds_kmh", "rr_coefficient": "rr_coefficient",
               "rr_coefficient_viscous": "rr_coefficient_viscous", "Fx_N": "Fx_N", "Fz_N": "Fz_N"}
    for column, key in columns.items():
        assert [float(r[column]) for r in rows] == pytest.approx(fmu[key], rel=1e-12), column
