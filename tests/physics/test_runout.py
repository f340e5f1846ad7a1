"""Run-out profiles, uniformity metrics and the LSU scenario (Ch. 4, Sec. 7.3)."""

import math

import numpy as np
import pytest

from tire_fmu.simulation.python_runner import PythonRunner
from tire_fmu.scenarios import load_scenario
from tire_fmu.scenarios.lsu import evaluate_lsu, lsu_settings
from tire_fmu.physics.runout import (AMPLITUDE_LAWS, RunoutError, RunoutProfile, harmonic_amplitudes,
                                     reconstruct_runout, runout_from_spec)
from tire_fmu.scenarios.signals import force_variation


@pytest.mark.parametrize("law", sorted(AMPLITUDE_LAWS))
def test_reconstruction_matches_targets_and_is_deterministic(law):
    p = reconstruct_runout(0.3207e-3, 0.1788e-3, seed=7, amplitude_law=law)
    assert abs(p.peak_to_peak() - 0.3207e-3) < 1e-7              # 1e-4 mm (Sec. 7.3)
    assert p.first_harmonic_peak_to_peak() == pytest.approx(0.1788e-3, rel=1e-9)
    assert p.harmonics.shape == (30, 3)
    q = reconstruct_runout(0.3207e-3, 0.1788e-3, seed=7, amplitude_law=law)
    assert np.array_equal(p.harmonics, q.harmonics)
    assert not np.array_equal(p.harmonics, reconstruct_runout(0.3207e-3, 0.1788e-3, seed=8, amplitude_law=law).harmonics)


def test_amplitude_laws_share_the_draws():
    # one set of draws for every law, after the phases: the laws differ by k^-p only, and "inverse_order" is the
    # package's earlier u / k (same generator calls, so its profiles are unchanged bit for bit)
    k = np.arange(1, 31)
    for law, p in AMPLITUDE_LAWS.items():
        rng = np.random.default_rng(7)
        rng.uniform(0, 2 * np.pi, size=30)                       # the phases
        a = harmonic_amplitudes(rng, 30, law)
        rng0 = np.random.default_rng(7)
        rng0.uniform(0, 2 * np.pi, size=30)
        u = rng0.uniform(0.2, 1.0, size=30)
        assert np.array_equal(a, u / k if p == 1 else u / k ** p)
    with pytest.raises(RunoutError, match="amplitude law"):
        harmonic_amplitudes(np.random.default_rng(0), 30, "one_over_k")


def test_reconstructed_shapes_follow_the_law():
    # the higher harmonics of a reconstruction are c u_k / k^p (one scale c): between two laws and one seed the
    # amplitude ratio is proportional to k^(p1 - p2), the phases are the same, the first harmonic is RRoc1H
    profiles = {law: reconstruct_runout(0.3207e-3, 0.1788e-3, seed=3, amplitude_law=law) for law in AMPLITUDE_LAWS}
    k = np.arange(2, 31)
    ratio = profiles["uniform"].harmonics[1:, 1] / profiles["inverse_order"].harmonics[1:, 1]
    assert np.allclose(ratio / k, ratio[0] / 2, rtol=1e-12)
    ratio2 = profiles["inverse_order"].harmonics[1:, 1] / profiles["inverse_order_squared"].harmonics[1:, 1]
    assert np.allclose(ratio2 / k, ratio2[0] / 2, rtol=1e-12)
    for prof in profiles.values():
        assert np.array_equal(prof.harmonics[:, 2], profiles["uniform"].harmonics[:, 2])
        assert prof.harmonics[0, 1] == 0.1788e-3
    # uniform: orders 16-30 carry as much amplitude as orders 2-15 (on average over seeds); 1/k: far less
    hi_lo = {law: np.mean([reconstruct_runout(0.3207e-3, 0.1788e-3, seed=s, amplitude_law=law).harmonics[:, 1]
                           for s in range(20)], axis=0) for law in ("uniform", "inverse_order")}
    assert 0.8 < hi_lo["uniform"][15:].mean() / hi_lo["uniform"][1:15].mean() < 1.25
    assert hi_lo["inverse_order"][15:].mean() / hi_lo["inverse_order"][1:15].mean() < 0.4



@pytest.mark.parametrize("law", sorted(AMPLITUDE_LAWS))
@pytest.mark.parametrize("seed", [3, 7, 11])
def test_reconstructed_spectrum_is_the_law_order_by_order(law, seed):
    """Sec. 7.3's law, order by order, from the generator's draws taken here (not via harmonic_amplitudes): the
    phases phi_k ~ uniform(0, 2 pi) then u_k ~ uniform(0.2, 1), k = 1..30; order 1 has the peak-to-peak RRoc1H,
    every order k >= 2 the peak-to-peak c u_k / k^p with ONE scale c for all of them (p of the law).  And the
    profile the model evaluates has that spectrum: its DFT on 8192 points per revolution gives each order's
    peak-to-peak 4 |X_k| / N and phase, and nothing above order 30.

    Tolerances: 1e-12 relative for the ratios (one multiplication each); 1e-9 of RRoc for the DFT (8192-point
    sums of cosines of amplitude 1e-4 m, round-off 1e-16 m each).  A factor of 1.05 on any group of orders, a
    k^-p law off by one power, or a phase shifted, fails."""
    rroc, rroc1h = 0.3207e-3, 0.1788e-3
    prof = reconstruct_runout(rroc, rroc1h, seed=seed, amplitude_law=law)
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0, 2 * np.pi, size=30)
    u = rng.uniform(0.2, 1.0, size=30)
    k = np.arange(1, 31)
    orders, pp, ph = prof.harmonics.T
    assert np.array_equal(orders, k) and np.array_equal(ph, phases)
    assert pp[0] == rroc1h
    c = pp[1:] * k[1:] ** AMPLITUDE_LAWS[law] / u[1:]          # the one scale, order by order
    assert np.allclose(c, c[0], rtol=1e-12, atol=0.0), (c / c[0] - 1).tolist()
    assert abs(prof.peak_to_peak() - rroc) < 1e-7                # the scale is the one that meets RRoc
    n = 8192
    X = np.fft.rfft(prof(2 * np.pi * np.arange(n) / n))
    assert np.allclose(4 * np.abs(X[1:31]) / n, pp, rtol=0.0, atol=1e-9 * rroc)
    # lambda = sum (pp_k / 2) cos(k theta - phi_k): X_k = (n pp_k / 4) e^(-i phi_k)
    assert np.allclose(X[1:31], n * pp / 4 * np.exp(-1j * phases), rtol=0.0, atol=1e-9 * rroc * n)
    assert np.max(np.abs(X[31:])) < 1e-9 * rroc * n and abs(X[0]) < 1e-9 * rroc * n

def test_random_spec_carries_the_law():
    base = "random:rroc=0.0003207,rroc1h=0.0001788,seed=7"
    assert np.array_equal(runout_from_spec(base).harmonics, reconstruct_runout(0.3207e-3, 0.1788e-3, 7).harmonics)
    for law in AMPLITUDE_LAWS:
        got = runout_from_spec(f"{base},law={law}").harmonics
        assert np.array_equal(got, reconstruct_runout(0.3207e-3, 0.1788e-3, 7, amplitude_law=law).harmonics)
    with pytest.raises(RunoutError, match="amplitude law"):
        runout_from_spec(f"{base},law=pink")
    with pytest.raises(RunoutError, match="optionally law"):
        runout_from_spec(f"{base},shape=3")


@pytest.mark.parametrize("rroc,rroc1h", [(0.1e-3, 0.2e-3), (-0.1e-3, 0.0), (math.nan, 0.1e-3), (0.0, 0.0)])
def test_impossible_targets(rroc, rroc1h):
    with pytest.raises(RunoutError):
        reconstruct_runout(rroc, rroc1h, seed=1)


def test_profile_specs(tmp_path):
    h = runout_from_spec("harmonics:1=0.316e-3@0")
    assert h.peak_to_peak() == pytest.approx(0.316e-3, rel=1e-6)
    theta = 2 * np.pi * np.arange(256) / 256
    f = tmp_path / "rro.csv"
    f.write_text("runout_m\n" + "\n".join(str(0.1e-3 * np.cos(t)) for t in theta))
    c = runout_from_spec(str(f))
    assert c(np.array([0.3]))[0] == pytest.approx(0.1e-3 * np.cos(0.3), rel=1e-4)
    assert runout_from_spec("") is None
    with pytest.raises(RunoutError):
        runout_from_spec("harmonics:1=abc")
    with pytest.raises(RunoutError):
        runout_from_spec(str(tmp_path / "missing.csv"))
    with pytest.raises(RunoutError):
        RunoutProfile.from_samples([0.0, np.nan] * 8)


def test_lsu_scenario_passes_the_law():
    from tire_fmu.scenarios.lsu import runout_spec

    spec = load_scenario("lsu_60rpm")
    assert runout_spec(spec).endswith(",seed=7,law=uniform")
    spec["runout"]["amplitude_law"] = "inverse_order"
    assert runout_spec(spec).endswith(",law=inverse_order")


def test_force_variation_conventions():
    theta = 2 * np.pi * np.arange(256) / 256
    f = 4000 + 10 * np.cos(theta - 0.5) + 3 * np.cos(5 * theta) + 20 * np.cos(20 * theta)
    fv = force_variation(f)
    assert fv.harmonics_pp[0] == pytest.approx(20.0, rel=1e-9)      # 2 x amplitude
    assert fv.harmonics_phase[0] == pytest.approx(-0.5, abs=1e-9)
    assert fv.harmonics_pp[4] == pytest.approx(6.0, rel=1e-9)
    assert fv.mean == pytest.approx(4000.0)
    # the 20th harmonic is above the 12x low-pass: RFV is that of harmonics 1 and 5 only
    ref = np.ptp(10 * np.cos(theta - 0.5) + 3 * np.cos(5 * theta))
    assert fv.peak_to_peak == pytest.approx(ref, rel=0.01)


@pytest.fixture(scope="module")
def lsu():
    spec = load_scenario("lsu_60rpm")
    settings, run = lsu_settings(spec)
    return spec, settings, run


def lsu_with(lsu, rro):
    spec, settings, run = lsu
    return evaluate_lsu(dict(settings, rro_profile=rro), run, "python")


def test_uniform_tire_has_only_discretisation_ripple(lsu):
    ev = lsu_with(lsu, "")
    assert ev["rfv"].peak_to_peak < 1.0
    assert ev["rfv"].mean == pytest.approx(3921.5, rel=1e-3)


def test_first_harmonic_runout_gives_stiffness_times_runout(lsu):
    spec, settings, run = lsu
    runner, uniform = PythonRunner(), dict(settings, rro_profile="")
    za = runner.axle_height_for_load(uniform, run["load"] - 50, run["speed"])
    zb = runner.axle_height_for_load(uniform, run["load"] + 50, run["speed"])
    k_static = 100.0 / (za - zb)                                # N/m at the test load
    ev = lsu_with(lsu, "harmonics:1=0.316e-3@0")
    # at 60 rpm the first run-out harmonic reaches the spindle through the static stiffness (the footprint
    # passes a wave of one circumference): measured 65.55 N against k RRO = 206.88 N/mm x 0.316 mm = 65.37 N
    # (+0.27 %); tolerance 1 %
    assert ev["rfv"].first_harmonic == pytest.approx(k_static * 0.316e-3, rel=0.01)
    # Sec. 4.2.1: "although the amplitude fluctuation of the RRoc is only 0.316mm, the variation of the
    # steady-state vertical force reaches 63.93N" (GA set, Fig. 4.3, spindle fixed, 60 rpm).  The thesis's
    # profile is a measured one, not printed; a pure first harmonic of the same 0.316 mm peak-to-peak gives
    # 65.55 N (+2.5 %); tolerance 4 %
    thesis_sec_4_2_1_N = 63.93
    assert ev["rfv"].first_harmonic == pytest.approx(thesis_sec_4_2_1_N, rel=0.04)


def test_footprint_filters_short_runout_waves(lsu):
    # Sec. 4.2.1: the footprint does not pass short run-out waves completely. Measured (GA set, 3921.5 N):
    # the spindle-force harmonic for a 0.316 mm run-out of order k is 65.6 N (k=1), 49.4 N (k=10),
    # 9.0 N (k=20, wavelength 2 pi R / 20 = 0.10 m ~ the contact length: the waves under the footprint
    # cancel) and 34.3 N (k=30, past the first zero of the footprint's sinc-like filter, and close to the
    # 29.6 Hz rotational mode at 60 rpm).
    amp = {}
    for k in (1, 20, 30):
        ev = lsu_with(lsu, f"harmonics:{k}=0.316e-3@0")
        c = np.fft.rfft(ev["Fz"]) / len(ev["Fz"])
        amp[k] = 4 * abs(c[k])
    assert amp[20] < 0.2 * amp[1]
    assert amp[30] < 0.7 * amp[1]


def test_halving_the_internal_step_changes_rfv_by_less_than_0p1_percent(lsu):
    spec, settings, run = lsu
    a = evaluate_lsu(settings, run, "python")["rfv"].peak_to_peak
    b = evaluate_lsu(dict(settings, internal_step=settings["internal_step"] / 2), run, "python")["rfv"].peak_to_peak
    assert abs(a - b) / b < 1e-3


def test_lsu_analysis_defaults_are_the_thesis_machine():
    """Sec. 4.2.2: the RFV is read after an 8th-order Butterworth low-pass at 12x the rotation frequency.  A scenario
    that leaves [analysis] out gets that machine (the schema's defaults), the same as the shipped LSU scenarios
    state explicitly and as force_variation's own defaults (a mutation probe: a default of 11 passed every test,
    as both shipped scenarios set 12)."""
    import copy
    import inspect

    for name in ("lsu_60rpm", "pcm_lsu"):
        spec = copy.deepcopy(load_scenario(name))
        assert (spec["analysis"]["lowpass_harmonic"], spec["analysis"]["lowpass_order"]) == (12.0, 8)
        for key in ("lowpass_harmonic", "lowpass_order"):
            del spec["analysis"][key]
        _settings, run = lsu_settings(spec)
        assert (run["lowpass_harmonic"], run["lowpass_order"]) == (12.0, 8)
    defaults = inspect.signature(force_variation).parameters
    assert (defaults["lowpass_harmonic"].default, defaults["order"].default, defaults["n_harmonics"].default) == (12.0, 8, 12)
