"""Scenario slip_sweep: the slip-controlled rig against the brush model's closed forms."""

import math

import pytest
from validation_runs import run_cli_fmu, run_python, same_numbers, shortened

from tire_fmu.models.config import ModelConfig
from tire_fmu.models.coupled import CoupledTireModel
from tire_fmu.models.rolling_radius import law, rolling_radius_law
from tire_fmu.physics.friction import friction_coefficient
from tire_fmu.physics.longitudinal import friction_limit
from tire_fmu.scenarios import load_scenario
from tire_fmu.scenarios.schema import ScenarioError
from tire_fmu.scenarios.slip_sweep import slip_grid

EDITS = {"loads_N = [2000.0, 4000.0, 6000.0]": "loads_N = [2000.0, 6000.0]", "step = 0.01": "step = 0.1"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("slip_sweep")
    path = shortened("slip_sweep", tmp, EDITS)
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_fmu_run_writes_the_issue_keys_and_agrees_with_python(runs):
    py, fmu = runs
    same_numbers(py, fmu, ("loads_N", "mu", "slip_ratio", "Fx_N", "slip_stiffness_N", "Fx_peak_N"))
    assert fmu["slip_ratio"] == pytest.approx([-0.2, -0.1, 0.0, 0.1, 0.2], abs=1e-12)
    assert len(fmu["Fx_N"]) == 2 and all(len(row) == 5 for row in fmu["Fx_N"])


def test_the_controller_holds_the_slip_and_the_load(runs):
    py, _ = runs
    # PI on the spin: no steady error (measured 6e-10); integral load control: F_z to 1.4e-5 N (measured)
    assert py["slip_error_max"] < 1e-8
    for L, Fz in zip(py["loads_N"], py["Fz_N"]):
        assert max(abs(f - L) for f in Fz) < 1e-3
    # at kappa = 0 the rig rolls freely: F_x is the free-rolling (rolling resistance) force (measured within
    # 7e-4 N at 6 kN, where the settling after the step from -0.1 is slowest: 39 ms)
    for row, free in zip(py["Fx_N"], py["free_rolling_Fx_N"]):
        assert row[2] == pytest.approx(free, abs=0.01)


def _mu(params, Fz, v_s):
    return friction_coefficient(params.mu, params.mu_kinetic_ratio, params.mu_decay_speed, params.mu_load_slope,
                                params.F_z0, Fz, v_s)


def test_full_sliding_transmits_the_friction_law(runs, params):
    # brush model (physics/longitudinal.py): from kappa_sl = 3 F_max / C_x ~ 0.15 on, |F_cx + F_slip| = mu F_z
    # exactly, with mu(F_z, v_s) of the friction law (physics/friction.py) at the slip velocity
    # v_s = V - R_e(F_z) omega of the brush (models/rolling_radius.py), omega = V (1 + kappa) / R_e,measured
    py, _ = runs
    V = py["speed_kmh"] / 3.6
    coeffs = rolling_radius_law(params)
    for L, row, kap, Fz, R_m in zip(py["loads_N"], py["Fx_N"], py["slip_ratio_measured"], py["Fz_N"],
                                    py["effective_rolling_radius_m"]):
        for i in (0, -1):
            v_s = V - law(Fz[i], *coeffs) * V * (1.0 + kap[i]) / R_m
            assert abs(row[i]) == pytest.approx(_mu(params, Fz[i], v_s).mu * Fz[i], rel=1e-6)
    # the peak lies inside the grid and the locked wheel (kappa = -1, omega = 0: v_s = V) transmits mu(F_z, V) F_z
    for L, locked, ratio in zip(py["loads_N"], py["Fx_locked_N"], py["Fx_locked_over_peak"]):
        assert abs(locked) == pytest.approx(_mu(params, L, V).mu * L, rel=1e-4)
        assert 0.6 < ratio < 0.9                  # the field's range (issue 24); MF 6.1: 0.71-0.72


def test_slip_stiffness_is_the_brush_closed_form(runs, params):
    # at free rolling the brush state is F_s0 = C_x kappa'_0; dF/dF_s = (1 - |z_0|)^2 (z_0 = F_s0 / 3 F_max) and
    # dkappa'/dkappa = R_e(F_z) / R_e,measured (kappa' in the brush's R_e(F_z), kappa in the measured free-rolling
    # R_e), so dF_x/dkappa = C_x R_e(F_z) / R_e,measured (1 - |z_0|)^2 (plus the friction law's sliding-speed term)
    # with C_x = k_tx 2 a^2 (Eq. 3.107).  Measured: -1.3e-6 at 2 kN, -2.6e-6 at 6 kN (Richardson from +-2.5e-4,
    # +-5e-4 keeps the brush state on one side of F_s = 0, where F_max = mu F_z - sgn(F_s) F_cx jumps)
    py, _ = runs
    V = py["speed_kmh"] / 3.6
    for load, C, R_e in zip(py["loads_N"], py["slip_stiffness_N"], py["effective_rolling_radius_m"]):
        model = CoupledTireModel(params, ModelConfig())
        model.initialise(axle_z=model.axle_height_for_load(load, V), speed=V)
        y, c = model.grid.y, model.grid.contact
        C_x = params.k_tx * 2.0 * (0.5 * c.length) ** 2
        # the brush slip's R_e(F_z) (models/rolling_radius.py) and mu(F_z, v_s) at the free-rolling slip velocity
        R_law = model.ring.effective_radius(c.Fz)
        v0 = V - R_law * y[5]
        m = _mu(params, c.Fz, v0)
        z0 = abs(y[8]) / (3.0 * friction_limit(m.mu, c.Fz, y[8], y[7])[0])
        # dF/dkappa = dF/dF_s C_x dkappa'/dkappa + dF/dF_max F_z dmu/dv_s dv_s/dkappa, dv_s/dkappa = -V R_law / R_e
        sliding_term = math.copysign(1.0, y[8]) * z0 ** 2 * (3.0 - 2.0 * z0) * c.Fz * m.dv * (-V * R_law / R_e)
        assert C == pytest.approx(C_x * R_law / R_e * (1.0 - z0) ** 2 + sliding_term, rel=2e-5)
    # C_x / F_z of the default k_tx: 20 at 4 kN by construction (parameters/sets.py), 16.8 at 2 kN, 22.4 at 6 kN
    assert py["slip_stiffness_per_load"][0] < 20.0 < py["slip_stiffness_per_load"][1]


def test_slip_grid_and_its_errors():
    spec = load_scenario("slip_sweep")
    grid = slip_grid(spec["slip"])
    assert len(grid) == 41 and grid[0] == -0.2 and grid[-1] == 0.2 and 0.0 in grid
    with pytest.raises(ScenarioError, match="at least 3"):
        slip_grid({**spec["slip"], "step": 0.3})
