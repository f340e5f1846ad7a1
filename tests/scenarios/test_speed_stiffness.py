"""Scenario speed_stiffness: deflection, vertical stiffness and effective rolling radius against speed and load."""

import pytest
from validation_runs import run_cli_fmu, run_python, same_numbers, shortened

from tire_fmu.models.config import ModelConfig
from tire_fmu.models.coupled import CoupledTireModel
from tire_fmu.scenarios.speed_stiffness import MF_REFF, reference_effective_radius

EDITS = {"speeds_kmh = [0.0, 30.0, 60.0, 90.0, 120.0]": "speeds_kmh = [0.0, 120.0]",
         "loads_N = [2000.0, 3000.0, 4000.0, 5000.0, 6000.0, 7000.0]": "loads_N = [2000.0, 7000.0]"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("speed_stiffness")
    path = shortened("speed_stiffness", tmp, EDITS)
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_fmu_run_writes_the_issue_keys_and_agrees_with_python(runs):
    py, fmu = runs
    same_numbers(py, fmu, ("speeds_kmh", "deflection_mm", "vertical_stiffness_N_per_mm", "effective_rolling_radius_m",
                           "load_sweep_loaded_radius_m", "load_sweep_effective_rolling_radius_m"))
    assert fmu["speeds_kmh"] == [0.0, 120.0] and fmu["effective_rolling_radius_m"][0] is None   # V / omega at rest


def test_effective_rolling_radius_is_the_footprint_law_less_the_steady_slip(runs, params):
    # modelling choice 3 (issue 24): the brush slips with R_e(F_z) of the footprint's kinematics; free rolling turns
    # at omega = V (1 + kappa') / R_e(F_z) with the steady slip kappa' = F_s / C_x of the brush state
    # (rigid_ring._steady_slip), so V / omega = R_e(F_z) / (1 + F_s / C_x) exactly
    py, _ = runs
    V = py["load_sweep_speed_kmh"] / 3.6
    for load, R_e, R_l in zip(py["load_sweep_loads_N"], py["load_sweep_effective_rolling_radius_m"],
                              py["load_sweep_loaded_radius_m"]):
        model = CoupledTireModel(params, ModelConfig())
        model.initialise(axle_z=R_l, speed=V)           # flat road: the loaded radius is the axle height
        F_s, c = model.grid.y[8], model.grid.contact
        C_x = params.k_tx * 2.0 * (0.5 * c.length) ** 2  # Eq. (3.107)
        R_law = model.ring.effective_radius(c.Fz)
        assert R_e == pytest.approx(R_law / (1.0 + F_s / C_x), rel=1e-12)
        assert abs(R_e - R_law) < 5e-4                   # the slip moves R_e by < 0.5 mm (measured 0.26-0.38 mm)
    # nearly load-independent, as for a steel-belted radial: 2 -> 7 kN moves R_e by 0.08 mm (measured) while the
    # loaded radius drops 22 mm; the MF-Tyre 6.1 reference law drops 3.1 mm
    assert abs(py["effective_rolling_radius_drop_mm"]) < 0.01 * py["loaded_radius_drop_mm"]
    assert 0.05 * py["loaded_radius_drop_mm"] < py["reference_effective_rolling_radius_drop_mm"] < 0.2 * py[
        "loaded_radius_drop_mm"]


def test_speed_changes_the_stiffness_little(runs):
    # the centrifugal hoop tension of Eq. (2.11) is nearly balanced by the belt's convective inertia in steady
    # rolling: 0 -> 120 km/h changes the tangent stiffness by -0.45 % and the deflection by -0.03 mm (measured)
    py, _ = runs
    assert abs(py["stiffness_change_pct"]) < 1.0
    assert abs(py["deflection_mm"][1] - py["deflection_mm"][0]) < 0.1


def test_reference_law_limits():
    # MF-Tyre 6.1: R_e(0) = R_0 and, at large load, the slope -rho_0 F_reff / F_z0 (arctan saturated)
    R0, rho0, Fz0 = 0.33, 0.02, 4000.0
    assert reference_effective_radius([0.0], R0, rho0, Fz0, **MF_REFF)[0] == R0
    big = reference_effective_radius([1e6, 1e6 + 1.0], R0, rho0, Fz0, **MF_REFF)
    assert big[1] - big[0] == pytest.approx(-rho0 * MF_REFF["F_reff"] / Fz0, rel=1e-3)
