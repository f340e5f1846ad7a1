"""Scenario hsu (issue 24, item 5): high-speed uniformity with run-out and a static mass imbalance.

Second routes: the LSU result at the LSU's 60 rpm; the belt's force balance (the imbalance force U Omega^2 is what
the spindle and the contact carry, plus the belt's inertia); off resonance the spindle's share of it in closed form.
"""

import math

import numpy as np
import pytest
from validation_runs import run_cli_fmu, run_python, same_numbers, shortened

from tire_fmu.models.config import ModelConfig
from tire_fmu.models.coupled import CoupledTireModel
from tire_fmu.parameters import load_parameter_set
from tire_fmu.scenarios import load_scenario
from tire_fmu.scenarios import schema as sc
from tire_fmu.scenarios.hsu import SCHEMA, evaluate_speed, first_harmonic, hsu_settings
from tire_fmu.scenarios.lsu import evaluate_lsu, lsu_settings
from tire_fmu.scenarios.rig import tangent_stiffness
from tire_fmu.simulation.backends import make_runner

SHORT = {"speeds_kmh = [20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 150.0, 180.0, 210.0]": "speeds_kmh = [20.0, 60.0, 120.0]",
         "settle_s = 0.3": "settle_s = 0.15"}
U = 0.005                 # kg.m, the shipped file's static imbalance
DRUM_R = 0.8545 / 2


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hsu")
    path = shortened("hsu", tmp, SHORT)
    return run_python(path, tmp / "python"), run_cli_fmu(path, tmp / "fmu")


def test_fmu_run_writes_the_issue_keys_and_agrees_with_python(runs):
    py, fmu = runs
    same_numbers(py, fmu, ("speeds_kmh", "RFV1H_N", "TFV1H_N", "RFV_N", "TFV_N", "rotation_frequency_Hz"))
    assert fmu["speeds_kmh"] == [20.0, 60.0, 120.0]
    # the imbalance force U Omega^2 (amplitude) and the couple's rigid-wheel moment U_c Omega^2
    w = 2 * math.pi * np.array(fmu["rotation_frequency_Hz"])
    assert fmu["imbalance_force_N"] == pytest.approx(U * w ** 2, rel=1e-12)
    assert fmu["couple_moment_1H_Nm"] == pytest.approx(5e-4 * w ** 2, rel=1e-12)
    # the resonances: the belt's rotation and vertical modes with the axle held, each with where it is met
    assert {r["mode"] for r in fmu["resonances"]} == {"rotation_belt", "vertical"}
    assert all(r["speed_kmh"] > 0 for r in fmu["resonances"])


def test_shipped_sweep_holds_at_least_five_speeds_up_to_120_kmh():
    spec = load_scenario("hsu")
    speeds = spec["rig"]["speeds_kmh"]
    assert len(speeds) >= 5 and min(speeds) <= 20.0 and max(speeds) >= 150.0


def test_low_speed_limit_is_the_lsu_result():
    # the HSU evaluation at the LSU's drum speed (omega R_e: the tire at 60 rpm, lsu.drum_speed), same set, drum, load
    # and run-out, without imbalance, settled 2 s (the LSU analyses its 3rd revolution): RFV 43.0995 against 43.0994 N,
    # RFV1H 37.0894 N both (measured, python backend, after issue 24's R_e(F_z); the HSU samples the tire's steady
    # spin, the LSU 2 pi / omega, the same revolution now: at omega R the LSU gave 37.237 N); tolerance 0.1 %
    runner = make_runner("python")
    lsu_s, lsu_run = lsu_settings(load_scenario("lsu_60rpm"))
    lsu = evaluate_lsu(lsu_s, lsu_run, runner=runner)
    spec = sc.validate(dict(load_scenario("hsu"), imbalance={"static_kg_m": 0.0}), SCHEMA)
    hsu = evaluate_speed(runner, hsu_settings(spec), lsu["speed"], lsu_run["load"],
                         dict(spec["analysis"], settle_s=2.0))
    assert hsu["rfv"].peak_to_peak == pytest.approx(lsu["rfv"].peak_to_peak, rel=1e-3)
    assert hsu["rfv"].first_harmonic == pytest.approx(lsu["rfv"].first_harmonic, rel=1e-3)
    assert hsu["rfv"].mean == pytest.approx(lsu["rfv"].mean, rel=1e-4)


def _imbalance_run(speed, params):
    """The last revolution (256 samples of the steady spin) of the GA tire with the imbalance alone on the drum."""
    model = CoupledTireModel(params, ModelConfig(drum_radius=DRUM_R))
    z = model.axle_height_for_load(3921.5, speed)
    w = model.initialise(axle_z=z, speed=speed).omega
    dt = 2 * math.pi / w / 256
    model = CoupledTireModel(params, ModelConfig(drum_radius=DRUM_R, internal_step=dt))
    model.initialise(axle_z=z, speed=speed)
    n = (math.ceil(0.5 / (256 * dt)) + 1) * 256
    out = [model.step(dt, 0.0, 0.0, z, speed) for _ in range(n)][-256:]
    return z, w, {k: first_harmonic(np.array([getattr(o, k) for o in out]))
                  for k in ("Fz", "Fx", "Fz_contact", "Fx_contact", "belt_z", "belt_x")}


@pytest.mark.parametrize("v_kmh", [20.0, 150.0])
def test_belt_force_balance_is_the_imbalance_force(v_kmh):
    # the belt's equations (3.110)-(3.111): F_imb = F_sidewall - F_contact - F_damper + m_b a.  First harmonics of the
    # model's outputs (the contact damper -c_cz v_z from the belt height), against U Omega^2: measured within
    # 0.05 % (z) and 0.01 % (x) at 20 and 150 km/h, x a quarter turn from z; tolerance 0.5 %
    p = load_parameter_set("thesis_205_55R16_ga", imbalance=U)
    _, w, h = _imbalance_run(v_kmh / 3.6, p)
    f_z = h["Fz"] - h["Fz_contact"] + p.c_cz * 1j * w * h["belt_z"] - p.m_b * w ** 2 * h["belt_z"]
    f_x = h["Fx"] - h["Fx_contact"] - p.m_b * w ** 2 * h["belt_x"]
    assert abs(f_z) == pytest.approx(U * w ** 2, rel=5e-3)
    assert abs(f_x) == pytest.approx(U * w ** 2, rel=5e-3)
    assert np.angle(f_x / f_z) == pytest.approx(-math.pi / 2, abs=0.01)


def test_spindle_carries_the_imbalance_force_off_resonance():
    # at 20 km/h the first harmonic (2.8 Hz) is far below the axle-held modes (26.6 Hz rotation, 62.8 Hz vertical):
    # fore-aft the spindle carries U Omega^2 (measured +0.8 %: the tread's longitudinal reaction is small below the
    # rotation mode); vertically the imbalance force splits between the sidewall and the contact in proportion to
    # their stiffness, k_bz / (k_bz + k_c), k_c the contact in series with k_bz in the static tangent stiffness
    # (measured +0.2 %); tolerance 3 % each
    p = load_parameter_set("thesis_205_55R16_ga", imbalance=U)
    z, w, h = _imbalance_run(20 / 3.6, p)
    k_t = tangent_stiffness(make_runner("python"), {"parameter_set": "thesis_205_55R16_ga", "drum_radius": DRUM_R},
                            z, 20 / 3.6)
    k_c = 1.0 / (1.0 / k_t - 1.0 / p.k_bz)
    assert abs(h["Fx"]) == pytest.approx(U * w ** 2, rel=0.03)
    assert abs(h["Fz"]) == pytest.approx(U * w ** 2 * p.k_bz / (p.k_bz + k_c), rel=0.03)
