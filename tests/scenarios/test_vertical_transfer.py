"""Scenario vertical_transfer: Fz / z of the rolling tire against the two-mass closed form."""

import math

import numpy as np
import pytest
from validation_runs import run_cli_fmu, run_python, same_numbers, shortened

from tire_fmu.scenarios.vertical_transfer import sampling_factor

# the impulse (default) with a 0.5 s record on a 2 Hz grid; a chirp over 90-190 Hz in 2 s (50 Hz/s, away from
# the resonance, whose half-power band is 70-79 Hz) on the same grid, compared over 110-150 Hz (clear of the
# sweep's ends, where the onset excites the 74 Hz mode)
IMPULSE = {"record_s = 1.0 ": "record_s = 0.5 ", "df_Hz = 1.0": "df_Hz = 2.0"}
CHIRP = {**IMPULSE, 'type = "impulse" ': 'type = "chirp" ', "f_start_Hz = 1.0": "f_start_Hz = 90.0",
         "f_end_Hz = 160.0": "f_end_Hz = 190.0", "duration_s = 10.0": "duration_s = 2.0",
         "f_min_Hz = 2.0": "f_min_Hz = 110.0"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("vertical_transfer")
    impulse = shortened("vertical_transfer", tmp, IMPULSE)
    (tmp / "chirp").mkdir()
    chirp = shortened("vertical_transfer", tmp / "chirp", CHIRP)
    return run_python(impulse, tmp / "python"), run_cli_fmu(impulse, tmp / "fmu"), run_python(chirp, tmp / "chirp" / "out")


def test_fmu_run_writes_the_issue_keys_and_agrees_with_python(runs):
    py, fmu, _ = runs
    same_numbers(py, fmu, ("frequency_Hz", "magnitude_N_per_mm", "phase_deg", "peak_freq_Hz"))
    assert fmu["frequency_Hz"][0] == 2.0 and fmu["frequency_Hz"][-1] == 150.0 and fmu["excitation"] == "impulse"


def test_chirp_and_impulse_give_the_same_transfer_function(runs):
    # two excitations, two estimators (ratio of FFTs / H1 of Welch spectra): measured within 0.74 % (complex
    # difference over |H|; 0.42 deg in phase) over 110-150 Hz, the chirp's coherence above 0.9996
    imp, _, chirp = runs
    f = np.array(imp["frequency_Hz"])
    sel = np.isin(f, chirp["frequency_Hz"])
    H_imp = np.array(imp["real_N_per_mm"])[sel] + 1j * np.array(imp["imag_N_per_mm"])[sel]
    H_chirp = np.array(chirp["real_N_per_mm"]) + 1j * np.array(chirp["imag_N_per_mm"])
    assert np.max(np.abs(H_chirp - H_imp) / np.abs(H_imp)) < 0.01
    assert min(chirp["coherence"]) > 0.999


def test_two_mass_closed_form(runs, params):
    # rim held: the belt mass m_b on the sidewall k_bz and, in parallel, the contact k_c (in series with k_bz it
    # gives the static tangent stiffness k_t).  H(0) = k_t; the zero of H is the belt on k_c alone,
    # sqrt(k_c / m_b); the pole the belt on both, sqrt((k_bz + k_c) / m_b).  Measured: |H(2 Hz)| 0.2 % below k_t
    # (the dynamic stiffness falls toward the zero), zero 31.96 Hz against 31.9 Hz, peak 73.9 Hz against 73.4 Hz
    # (0.7 %: damping, the ring's own inertia and the rolling coupling are not in the two-mass form)
    imp, _, _ = runs
    k_t = imp["static_stiffness_N_per_mm"] * 1e3
    k_c = 1.0 / (1.0 / k_t - 1.0 / params.k_bz)
    assert imp["magnitude_N_per_mm"][0] == pytest.approx(k_t / 1e3, rel=0.005)
    assert imp["antiresonance_freq_Hz"] == pytest.approx(math.sqrt(k_c / params.m_b) / (2 * math.pi), rel=0.01)
    assert imp["peak_freq_Hz"] == pytest.approx(math.sqrt((params.k_bz + k_c) / params.m_b) / (2 * math.pi), rel=0.015)


def test_sampling_factor_limits():
    # the factor -> 1 as f dt -> 0; to first order it is the one-step offset e^{i theta}, and the path's component
    # c has |c| = 1 + 5 theta^2 / 12 (the extrapolated line overshoots by (tau dt + tau^2) / 2 u'' on average)
    g = sampling_factor(np.array([1e-3, 100.0]), 1e-4)
    assert abs(g[0] - 1.0) < 1e-6
    theta = 2 * np.pi * 100.0 * 1e-4
    assert np.angle(g[1]) == pytest.approx(theta, rel=2e-3)
    assert abs(g[1]) == pytest.approx(1.0 + 5.0 * theta ** 2 / 12.0, rel=1e-5)


def test_equivalent_damping_in_the_field_range_and_the_two_mass_form(runs, params):
    # issue 24: c_eq = Im H / omega at 2-10 Hz.  Field: MF 6.1's example VERTICAL_DAMPING 50 N.s/m, TNO's 205/60R15
    # 500 N.s/m (range 50-600); the thesis's model (c_cz = 0) has 12.9 N.s/m.  Second route: the two-mass form with
    # its dampers, the sidewall Z_s = k_bz + i w c_bz in series with the belt m_b on the contact Z_c = k_c + i w c_cz,
    # H = Z_s (Z_c - m_b w^2) / (Z_s + Z_c - m_b w^2): measured within 1.5 % of the scenario at 2-10 Hz (the ring's
    # rolling coupling and the flexible ring's own damping are not in it; measured -1.8 .. +0.1 %); tolerance 4 %
    imp, fmu, _ = runs
    assert fmu["equivalent_damping_Ns_per_m"] == imp["equivalent_damping_Ns_per_m"]
    assert 50.0 <= imp["equivalent_damping_Ns_per_m"] <= 600.0
    f = np.array(imp["frequency_Hz"])
    c_eq = np.array(imp["equivalent_damping_by_frequency_Ns_per_m"])
    band = (f >= 2.0) & (f <= 10.0)
    assert imp["equivalent_damping_band_Hz"] == [2.0, 10.0]
    assert imp["equivalent_damping_Ns_per_m"] == pytest.approx(float(np.median(c_eq[band])), rel=1e-12)
    k_t = imp["static_stiffness_N_per_mm"] * 1e3
    k_c = 1.0 / (1.0 / k_t - 1.0 / params.k_bz)
    w = 2 * np.pi * f[band]
    Zs, Zc = params.k_bz + 1j * w * params.c_bz, k_c + 1j * w * params.c_cz
    H = Zs * (Zc - params.m_b * w ** 2) / (Zs + Zc - params.m_b * w ** 2)
    assert c_eq[band] == pytest.approx(H.imag / w, rel=0.04)
