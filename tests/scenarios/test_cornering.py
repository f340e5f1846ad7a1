"""Scenario cornering (issue 22): the slip-angle sweep through the FMU against the field figures and the brush."""

import math

import pytest
from validation_runs import run_cli_fmu, run_python, same_numbers, shortened

from tire_fmu.physics.friction import friction_coefficient

EDITS = {"slip_angles_deg = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0]": "slip_angles_deg = [2.0, 15.0]",
         "hold_s = 0.3": "hold_s = 0.15"}
KEYS = ("loads_N", "slip_angle_deg", "Fy_N", "Mz_Nm", "Mx_Nm", "cornering_stiffness_N_per_rad", "Fy_peak_N", "mu",
        "pneumatic_trail_m", "contact_length_m")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cornering")
    path = shortened("cornering", tmp, EDITS)
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_fmu_run_writes_the_issue_keys_and_agrees_with_python(runs):
    py, fmu = runs
    same_numbers(py, fmu, KEYS)
    assert fmu["loads_N"] == [2000.0, 4000.0, 6000.0]
    assert all(len(fmu[k]) == 3 and all(len(row) == 2 for row in fmu[k]) for k in ("Fy_N", "Mz_Nm", "Mx_Nm"))


def test_cornering_stiffness_trail_and_peak_against_the_field(runs, params):
    """C_Falpha / F_z within the field's 12-20 /rad (measured 16.6 / 17.5 / 16.6 at 2 / 4 / 6 kN: the brush's
    2 c_py a^2 grows with a^2 ~ F_z, so C_Falpha / F_z does not fall with load as a field tire's does); the trail a
    few cm and growing with the contact length; |F_y| <= mu F_z at 15 deg (reached within 1 %)."""
    py, _ = runs
    for L, C, t, length, Fy, Fz in zip(py["loads_N"], py["cornering_stiffness_N_per_rad"], py["pneumatic_trail_m"],
                                       py["contact_length_m"], py["Fy_N"], py["Fz_N"]):
        assert 12.0 < C / L < 20.0
        assert 0.01 < t < 0.05 and 0.15 < t / length < 0.35
        # the load at each angle (the axle held: F_z moves by < 0.2 % with the belt's roll)
        assert all(abs(z - L) < 2e-3 * L for z in Fz)
        # |F_y| at the rim reaches mu F_z within 1 % in full sliding (brush theory: F_y -> mu F_z once every element
        # slides; what is missing is the longitudinal slip's share of the friction circle), and may exceed it by a
        # few 1e-3: the implicit step hands the lagged force's clipped rate on to the belt (README, "Not yet there").
        # mu: the friction law shared with the longitudinal brush (issue 24, physics/friction.py) at the sliding speed
        # V tan(alpha) of the wheel (its kappa V ~ 0.02 m/s of free rolling adds < 1e-4 in quadrature)
        V = py["speed_kmh"] / 3.6
        mu = friction_coefficient(py["mu"], params.mu_kinetic_ratio, params.mu_decay_speed, params.mu_load_slope,
                                  params.F_z0, Fz[-1], V * math.tan(math.radians(py["slip_angle_deg"][-1]))).mu
        assert 0.99 * mu * Fz[-1] < abs(Fy[-1]) <= mu * Fz[-1] * (1 + 5e-3)
    assert py["pneumatic_trail_m"] == sorted(py["pneumatic_trail_m"])


def test_signs_of_the_moments(runs):
    """alpha > 0: F_y > 0, M_z = -t F_y < 0 (aligning), M_x ~ R_l F_y > 0 at the wheel centre."""
    py, _ = runs
    for Fy, Mz, Mx in zip(py["Fy_N"], py["Mz_Nm"], py["Mx_Nm"]):
        assert all(f > 0 for f in Fy) and all(m < 0 for m in Mz) and all(0.25 * f < x < 0.36 * f for f, x in
                                                                          zip(Fy, Mx))
