"""Scenario files through the public CLI (``tire-fmu run ... --json``)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from regression_pins import pin
from waits import HANG_TIMEOUT_S

REPO = Path(__file__).resolve().parents[2]


def run_cli(*args, cwd):
    proc = subprocess.run([sys.executable, "-m", "tire_fmu.cli.main", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=HANG_TIMEOUT_S)
    assert proc.returncode == 0, proc.stderr
    return proc


# Table 3.2 as printed: loads [N]; the thesis's simulated deflections [mm] at 50 % / 80 % of each load and the
# stiffness [N/mm] (Eq. 3.117) they give; the measured stiffness of the test
TABLE_3_2_LOADS_N = (3077.0, 5128.0, 7179.0)
TABLE_3_2_SIMULATED_50_MM = (8.50, 13.56, 18.36)
TABLE_3_2_SIMULATED_80_MM = (13.07, 20.67, 27.73)
TABLE_3_2_SIMULATED_STIFFNESS = (202.11, 216.36, 229.73)
TABLE_3_2_MEASURED_STIFFNESS = (194.33, 217.30, 230.60)


def test_radial_stiffness_scenario_against_table_3_2(tmp_path):
    proc = run_cli("run", str(REPO / "scenarios" / "radial_stiffness.toml"), "--out", str(tmp_path), "--json",
                   "--backend", "python", cwd=tmp_path)
    s = json.loads(proc.stdout.strip().splitlines()[-1])
    assert s["loads_N"] == list(TABLE_3_2_LOADS_N)
    # deflections against the thesis's simulated ones: measured -0.13 .. +0.08 % (8.489/13.076, 13.571/20.670,
    # 18.359/27.720 mm); tolerance 0.3 %
    for ours, ref in zip(s["deflection_50_mm"] + s["deflection_80_mm"],
                         TABLE_3_2_SIMULATED_50_MM + TABLE_3_2_SIMULATED_80_MM):
        assert ours == pytest.approx(ref, rel=0.003)
    # stiffness against the thesis's simulated one: measured -0.41 / +0.17 / +0.15 % (201.28, 216.73, 230.07);
    # tolerance 0.6 %
    for ours, ref in zip(s["stiffness_N_per_mm"], TABLE_3_2_SIMULATED_STIFFNESS):
        assert ours == pytest.approx(ref, rel=0.006)
    # and against the measured one: +3.6 % at 3077 N (the thesis's own simulation is +4.0 % there), -0.26 %
    # and -0.23 % at the others; tolerances 4 %, 0.5 %, 0.5 %
    for ours, ref, tol in zip(s["stiffness_N_per_mm"], TABLE_3_2_MEASURED_STIFFNESS, (0.04, 0.005, 0.005)):
        assert ours == pytest.approx(ref, rel=tol)
    # the whole coupled model and the stand-alone flexible ring have one static curve (coupled.py, choice 2)
    assert s["deflection_50_mm"] == pytest.approx(s["flexible_ring_deflection_50_mm"], abs=1e-5)
    assert s["deflection_80_mm"] == pytest.approx(s["flexible_ring_deflection_80_mm"], abs=1e-5)
    # the reference columns of the output are Table 3.2 as printed
    assert tuple(s["thesis_simulated_deflection_50_mm"]) == TABLE_3_2_SIMULATED_50_MM
    assert tuple(s["thesis_simulated_deflection_80_mm"]) == TABLE_3_2_SIMULATED_80_MM
    assert tuple(s["thesis_measured_stiffness_N_per_mm"]) == TABLE_3_2_MEASURED_STIFFNESS
    # the reported deviations are (ours - thesis) / thesis in % (a mutation probe: the sign flipped passed)
    for key, ours, ref in (("deviation_from_thesis_simulated_50_pct", "deflection_50_mm", TABLE_3_2_SIMULATED_50_MM),
                           ("deviation_from_thesis_simulated_80_pct", "deflection_80_mm", TABLE_3_2_SIMULATED_80_MM),
                           ("deviation_from_measured_stiffness_pct", "stiffness_N_per_mm", TABLE_3_2_MEASURED_STIFFNESS)):
        assert s[key] == pytest.approx([100.0 * (a - b) / b for a, b in zip(s[ours], ref)], rel=1e-12), key
    for ext in ("csv", "png", "json"):
        assert (tmp_path / f"radial_stiffness.{ext}").stat().st_size > 0


@pytest.mark.parametrize("name", ["cleat_0p4LI_30kmh", "cleat_0p8LI_30kmh", "cleat_1p2LI_30kmh",
                                  "cleat_0p4LI_60kmh", "cleat_0p4LI_90kmh"])
def test_cleat_scenarios_are_well_formed(name):
    from tire_fmu.scenarios import load_scenario
    from tire_fmu.scenarios.cleat import scenario_settings
    spec = load_scenario(REPO / "scenarios" / f"{name}.toml")
    settings, run = scenario_settings(spec)
    assert settings["drum_radius"] == 1.0 and "height=0.01,width=0.02" in settings["road_profile"]
    assert run["load"] in (2471.0, 4942.0, 7414.0)


# Sec. 3.4.3: the measured cleat tests' spectrum peaks, vertical force ~92 Hz, longitudinal force 29 Hz
THESIS_FZ_PEAK_HZ, THESIS_FX_PEAK_HZ = 92.0, 29.0


def test_cleat_scenario_json_shows_table_3_4_own_peaks_not_the_thesis_peaks(tmp_path):
    """The 0.4 LI / 30 km/h cleat scenario with Table 3.4 (its default set): its spectrum peaks are that rigid
    ring's damped modes with the axle held, 70.86 / 18.37 Hz (71.47 / 18.37 Hz without the contact damper of issue
    24), not the thesis's measured 92 / 29 Hz (-23 % and -37 %; README, "Modes").  Tolerances against the modes as
    in tests/models/test_coupled.py (measured -1.8 % and +0.1 %); the gap to the thesis is asserted to stay what
    README says, within 1 %."""
    from tire_fmu.models.coupled import CoupledTireModel, ModelConfig
    from tire_fmu.parameters import load_parameter_set

    proc = run_cli("run", "cleat_0p4LI_30kmh", "--out", str(tmp_path), "--json", "--backend", "python", cwd=REPO)
    s = json.loads(proc.stdout.strip().splitlines()[-1])
    assert s["parameter_set"] == "thesis_205_55R16_identified"
    assert s["Fz_static_N"] == pytest.approx(2471.0, rel=1e-6)           # the axle height of the static load
    assert s["Fz_max_N"] > s["Fz_static_N"] > s["Fz_min_N"]
    m = CoupledTireModel(load_parameter_set(s["parameter_set"]), ModelConfig(drum_radius=1.0))
    modes = m.linearised_modes(s["axle_height_m"], 30 / 3.6, rim="fixed")
    vertical = next(x["damped_frequency_Hz"] for x in modes if x["dominant"] == "vertical")
    rot = next(x["damped_frequency_Hz"] for x in modes if x["dominant"] == "rotation_belt")
    assert s["Fz_peak_freq_Hz"] == pytest.approx(vertical, rel=0.035)
    assert s["Fx_peak_freq_Hz"] == pytest.approx(rot, rel=0.01)
    assert s["Fz_peak_freq_Hz"] / THESIS_FZ_PEAK_HZ - 1 == pytest.approx(-0.223, abs=0.01)
    assert s["Fx_peak_freq_Hz"] / THESIS_FX_PEAK_HZ - 1 == pytest.approx(-0.367, abs=0.01)
    assert (tmp_path / "cleat_0p4LI_30kmh.png").stat().st_size > 0


@pytest.mark.parametrize("name,fx_in_thesis", [("cleat_0p4LI_30kmh", True), ("cleat_0p4LI_60kmh", True),
                                               ("cleat_0p4LI_90kmh", False), ("cleat_0p8LI_30kmh", False),
                                               ("cleat_1p2LI_30kmh", False)])
def test_cleat_scenarios_with_the_cleat_peaks_set_show_the_thesis_peaks(tmp_path, name, fx_in_thesis):
    """The cleat scenarios choose their set with ``parameter_set``; with ``thesis_205_55R16_cleat_peaks`` (k_bx,
    k_bz identified from the thesis's 92 / 29 Hz at 0.4 LI / 30 km/h) the Fz peak is 92 Hz at every load and
    speed of Sec. 3.4.3: measured -0.42 .. +0.18 % (-0.02 .. +0.64 % without the contact damper of issue 24),
    tolerance 1 %.  The Fx peak (29 Hz in the thesis at 0.4 LI)
    is 28.99 / 29.42 Hz at 30 / 60 km/h (-0.03 / +1.4 %, tolerance 2 %); at 90 km/h the largest Fx peak in
    10-60 Hz is another one (53.5 Hz), and at 0.8 / 1.2 LI it rises to 30.9 / 31.9 Hz (README, "Modes").
    README's table of these peaks is a regression pin (tests/regression_pins.py)."""
    from tire_fmu.scenarios import load_scenario
    from tire_fmu.scenarios.cleat import run

    spec = dict(load_scenario(name), parameter_set="thesis_205_55R16_cleat_peaks")
    s = run(spec, tmp_path, name, backend="python")
    assert s["parameter_set"] == "thesis_205_55R16_cleat_peaks"
    assert s["Fz_peak_freq_Hz"] == pytest.approx(THESIS_FZ_PEAK_HZ, rel=0.01)
    if fx_in_thesis:
        assert s["Fx_peak_freq_Hz"] == pytest.approx(THESIS_FX_PEAK_HZ, rel=0.02)
    stored = pin("cleat.cleat_peaks_set_spectrum_peaks_Hz")[name]
    assert [s["Fz_peak_freq_Hz"], s["Fx_peak_freq_Hz"]] == pytest.approx(stored, rel=2e-3)


def test_unknown_scenario_is_a_clear_error(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tire_fmu.cli.main", "run", "nope.toml", "--backend", "python"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=HANG_TIMEOUT_S)
    assert proc.returncode == 2 and "not found" in proc.stderr
