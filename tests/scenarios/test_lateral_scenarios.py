"""Scenarios camber and lateral_relaxation (issue 22) through the FMU, against the field figures."""

import math

import pytest
from validation_runs import REPO, run_cli_fmu, run_python, same_numbers, shortened


@pytest.fixture(scope="module")
def camber(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("camber")
    path = shortened("camber", tmp, {"camber_deg = [-6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0]": "camber_deg = [-6.0, 6.0]",
                                     "hold_s = 0.3": "hold_s = 0.15"})
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_camber_keys_fmu_agrees_and_stiffness_in_the_field_range(camber):
    """C_Fgamma / F_z within 0.5-1.5 /rad (measured 1.35 at 4 kN); camber thrust towards the lean (gamma > 0 leans the
    top to -y: F_y < 0) and odd in gamma; the brush sees less camber than the rim (the belt rolls back)."""
    py, fmu = camber
    same_numbers(py, fmu, ("load_N", "camber_stiffness_N_per_rad", "Fy_N", "Mz_Nm"))
    assert 0.5 < py["camber_stiffness_N_per_rad"] / py["load_N"] < 1.5
    lo, hi = py["Fy_N"]
    assert hi < 0.0 < lo and lo == pytest.approx(-hi, rel=0.05)
    assert 0.0 < py["camber_contact_rad"][1] < 0.105          # 6 deg = 0.1047 rad at the rim


@pytest.fixture(scope="module")
def relaxation(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("lateral_relaxation")
    path = shortened("lateral_relaxation", tmp, {"duration_s = 0.4": "duration_s = 0.3"})
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_relaxation_length_in_the_field_range_and_growing_with_load(relaxation):
    """sigma of the equal-area first-order lag: 0.3-0.7 m at 4 kN (measured 0.47 m), growing with the load, several
    half contact lengths (the carcass part C_Falpha / C_cy dominates the brush's own lag a)."""
    py, fmu = relaxation
    same_numbers(py, fmu, ("loads_N", "relaxation_length_m"))
    sigma = dict(zip(py["loads_N"], py["relaxation_length_m"]))
    assert 0.3 < sigma[4000.0] < 0.7
    assert sigma[2000.0] < sigma[4000.0] < sigma[6000.0]
    assert all(s > 3 * a for s, a in zip(py["relaxation_length_m"], py["half_contact_length_m"]))


@pytest.fixture(scope="module")
def lateral_stiffness(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("lateral_stiffness")
    path = shortened("lateral_stiffness", tmp, {"rest_s = 1.0": "rest_s = 0.3"})
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_standing_lateral_stiffness_is_the_closed_form(lateral_stiffness):
    """-F_y / Delta of the standing tire against the 3D ring's series 1/(1/C_cy + 1/(2a c_py)) with the pressure
    centre's restoring roll moment (measured 0.3 % above; 1.8 % above without it: the shift stiffens the roll)."""
    py, fmu = lateral_stiffness
    same_numbers(py, fmu, ("lateral_stiffness_N_per_m", "closed_form_N_per_m"))
    k = py["lateral_stiffness_N_per_m"]
    assert k == pytest.approx(py["closed_form_with_pressure_shift_N_per_m"], rel=0.01)
    assert py["closed_form_N_per_m"] < k < 1.03 * py["closed_form_N_per_m"]
    assert py["Fy_N"] < 0.0                      # the rim pushed to +y: the road holds the foot point, F_y < 0


@pytest.fixture(scope="module")
def combined(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("combined_slip")
    path = shortened("combined_slip", tmp, {"slip_angles_deg = [2.0, 4.0, 8.0]": "slip_angles_deg = [4.0]",
                                            "slip_ratios = [-0.2, -0.1, -0.05, -0.02, 0.0, 0.02, 0.05, 0.1, 0.2]":
                                            "slip_ratios = [0.0, 0.05, 0.2]"})
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


#: the largest excess of the steady resultant over the friction limit the explicit coupling may leave: the in-plane
#: force is clipped with the footprint's F_y of the last communication step (0.5 ms), and the scenario averages the rim
#: forces, which equal the contact forces once the belt has settled (the shipped hold_s = 0.4 s; after 0.25 s the
#: 4 deg, kappa = 0.2 point still read 1 + 1.4e-6); measured 1 + 1.4e-8 (constant mu) and 1 + 2.9e-8 (the law) over
#: the shipped 27-point grid, and before the shared budget 1.0159 mu F_z (constant mu, 8 deg, kappa = -0.1) and
#: 1.0505 mu(F_z, v_s) F_z (the law, 8 deg, kappa = -0.2)
BUDGET_TOL = 1e-6


def test_combined_slip_shares_one_friction_circle(combined):
    """At alpha = 4 deg, F_y falls as the slip ratio grows (measured 3062 / 2633 / 1517 N at kappa = 0 / 0.05 / 0.2)
    while F_x rises, and the whole contact force stays inside the friction law's mu(F_z, v_s) F_z at the combined
    sliding speed (BUDGET_TOL; before the shared budget 1.019 at kappa = 0.2), on it in full sliding (kappa = 0.2)."""
    py, fmu = combined
    same_numbers(py, fmu, ("Fx_N", "Fy_N", "Fz_N", "mu", "mu_law", "resultant_over_mu_law_Fz_max"))
    Fx, Fy = py["Fx_N"], py["Fy_N"]
    assert Fy[0] > Fy[1] > Fy[2] > 0.0 and Fx[0] < Fx[1] < Fx[2]
    ratio = [math.hypot(x, y) / (m * z) for x, y, z, m in zip(Fx, Fy, py["Fz_N"], py["mu_law"])]
    assert py["resultant_over_mu_law_Fz_max"] == max(ratio) <= 1.0 + BUDGET_TOL
    assert ratio[2] > 1.0 - 1e-4                               # the saturated point sits on the circle
    assert all(m < py["mu"] for m in py["mu_law"])             # the law's sliding mu is below the static one


@pytest.fixture(scope="module")
def combined_constant_mu(tmp_path_factory):
    """8 deg at kappa = -0.1 and 0.2 (the former worst points) with the friction law made constant
    (mu_kinetic_ratio = 1, mu_load_slope = 0: mu(F_z, v_s) = mu), Python backend."""
    tmp = tmp_path_factory.mktemp("combined_slip_constant_mu")
    text = (REPO / "tire_fmu" / "parameters" / "data" / "thesis_205_55R16_identified.toml").read_text()
    for old, new in (("mu_kinetic_ratio = { value = 0.6,", "mu_kinetic_ratio = { value = 1.0,"),
                     ("mu_load_slope = { value = -0.05,", "mu_load_slope = { value = 0.0,")):
        assert old in text, old
        text = text.replace(old, new, 1)
    (tmp / "constant_mu.toml").write_text(text)
    path = shortened("combined_slip", tmp, {
        'parameter_set = "thesis_205_55R16_identified"': f'parameter_set = "{(tmp / "constant_mu.toml").as_posix()}"',
        "slip_angles_deg = [2.0, 4.0, 8.0]": "slip_angles_deg = [8.0]",
        "slip_ratios = [-0.2, -0.1, -0.05, -0.02, 0.0, 0.02, 0.05, 0.1, 0.2]": "slip_ratios = [-0.1, 0.2]"})
    return run_python(path, tmp / "python")


def test_combined_slip_inside_one_circle_with_constant_mu(combined_constant_mu):
    """Constant mu: sqrt(F_x^2 + F_y^2) <= mu F_z (1 + BUDGET_TOL) where the nominal force and the in-plane brush's
    own limit sat outside the shared circle (1.0159 mu F_z at kappa = -0.1 before), both points on the circle
    (full sliding), and the law's mu is the constant one."""
    s = combined_constant_mu
    assert s["mu_law"] == [s["mu"]] * 2
    ratio = [math.hypot(x, y) / (s["mu"] * z) for x, y, z in zip(s["Fx_N"], s["Fy_N"], s["Fz_N"])]
    assert s["resultant_over_mu_Fz_max"] == s["resultant_over_mu_law_Fz_max"] == max(ratio) <= 1.0 + BUDGET_TOL
    assert min(ratio) > 1.0 - 1e-4
