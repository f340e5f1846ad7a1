"""Parameter identification (tire_fmu.studies.identify): static fit to Table 3.2, LSU and cleat recovery, CLI, files.

Tolerances and where they come from:

- static: the fit must beat Table 3.3 against the measured points (Table 3.2) and reproduce the measured
  radial stiffness (Eq. 3.117) at each test load: measured +1.8 / +0.4 / +1.4 %, tolerance 2.5 %; its RMS
  deflection error is 0.089 mm, bound 0.12 mm (the measurement's own inconsistency: 2462 N -> 14.33 mm and
  2564 N -> 14.59 mm of two test loads imply a local stiffness of ~390 N/mm, twice the tangent), against
  1.08 mm of Table 3.3.
- recovery (uniformity, cleat): "within the noise level" = the RMS difference between the recovered model's
  trace and the clean trace is below the noise sigma (1 % of the RMS of the clean force variation); the
  start must not already satisfy it (otherwise the test proves nothing); the residual against the noisy
  trace must sit at the noise floor (0.8..1.25 sigma).
"""

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from tire_fmu.cli.identify import format_result
from tire_fmu.studies.identify import (GA_SET, IDENTIFIED_SET, NOISE_FRACTION, TABLE_3_2, THESIS_CLEAT_PEAKS_HZ,
                                      LogParameters, identify_cleat, identify_modes, identify_static,
                                      identify_uniformity, static_loads, static_measured_mm,
                                      stiffness_from_deflections, summary, synthetic_measurement, write_result)
from tire_fmu.parameters import load_parameter_set
from waits import HANG_TIMEOUT_S


# ---- static (Table 3.2) ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def static_result():
    return identify_static(workers=1, backend="python")


def test_table_3_2_data_and_eq_3_117():
    assert static_loads() == pytest.approx([1538.5, 2461.6, 2564.0, 4102.4, 3589.5, 5743.2], rel=1e-12)
    # Eq. (3.117) on the measured points gives the printed stiffnesses (to the table's rounding)
    k = stiffness_from_deflections(static_measured_mm())
    assert k == pytest.approx(TABLE_3_2["measured_stiffness_N_per_mm"], abs=0.02)


@pytest.mark.slow
def test_static_fit_beats_table_3_3_and_matches_measured_stiffness(static_result):
    rep = static_result.report
    e = rep["rms_error_mm"]
    # Table 3.3 reproduces the thesis's simulated deflections (RMS 0.008 mm), not the measured ones (1.08 mm)
    assert e["table_3_3_vs_thesis_simulated"] < 0.02
    assert e["table_3_3_vs_measured"] > 0.8
    # the fit is better than Table 3.3 against the measurement, in absolute terms too (0.089 mm)
    assert e["fitted_vs_measured"] < e["table_3_3_vs_measured"]
    assert e["fitted_vs_measured"] < 0.12
    assert rep["stiffness_N_per_mm"]["measured"] == [194.33, 217.30, 230.60]          # Table 3.2
    for ours, meas in zip(rep["stiffness_N_per_mm"]["fitted"], rep["stiffness_N_per_mm"]["measured"]):
        assert abs(ours - meas) / meas < 0.025
    # only the fitted parameters moved, and they stay inside their search box
    for row in rep["flexible_ring_vs_table_3_3"]:
        if not row["was_fitted"]:
            assert row["fitted"] == row["table_3_3"]
    for row in rep["parameters"]:
        assert row["lower"] <= row["fitted"] <= row["upper"]
    # whole coupled model (loaded from the written TOML) has the flexible ring's static curve (coupled.py, choice 2)
    whole = np.array(rep["whole_model_check"]["deflection_mm"])
    assert np.max(np.abs(whole - np.array(rep["fitted_deflection_mm"]))) < 0.01


@pytest.mark.slow
def test_static_result_files_load(static_result, tmp_path):
    paths = write_result(static_result, tmp_path)
    p = load_parameter_set(paths["toml"])
    for row in static_result.report["parameters"]:
        assert getattr(p, row["name"]) == pytest.approx(row["fitted"], rel=1e-12)
    ref = load_parameter_set(IDENTIFIED_SET)
    assert p.EI == ref.EI and p.k_bz == ref.k_bz and p.name == "identified_static"
    rep = json.loads(paths["json"].read_text())
    assert rep["problem"] == "static" and rep["files"]["toml"] == str(paths["toml"])
    assert paths["csv"].read_text().splitlines()[0].startswith("load_N,measured_mm")


def test_static_resumes_from_its_evaluations_file(tmp_path):
    """An identification with an evaluations file replays the stored evaluations: same fit, nothing rerun."""
    path = tmp_path / "evaluations.jsonl"
    kw = dict(workers=0, backend=None, sensitivity=False, alternative=False, evaluations_file=path)
    first = identify_static(**kw).report
    n = len(path.read_text().splitlines())
    again = identify_static(**kw).report
    assert len(path.read_text().splitlines()) == n == first["optimizer"]["model_evaluations"]
    assert again["parameters"] == first["parameters"] and again["fitted_deflection_mm"] == first["fitted_deflection_mm"]


# ---- helpers ------------------------------------------------------------------------------------------------
def test_log_parameters_round_trip_and_bounds():
    p = load_parameter_set(IDENTIFIED_SET)
    pm = LogParameters.around(p, ("k_u", "c_bz"), {"k_u": 2.0, "c_bz": 3.0})
    x = pm.vector(load_parameter_set(GA_SET))
    assert pm.values(x)["k_u"] == pytest.approx(4.43e5, rel=1e-12)
    assert pm.values(x)["c_bz"] == pytest.approx(9.12e2, rel=1e-12)
    lo, hi = pm.bounds
    assert np.allclose(lo, -np.log([2.0, 3.0])) and np.allclose(hi, np.log([2.0, 3.0]))


def test_synthetic_noise_is_seeded_and_one_percent():
    clean = 3900.0 + 30.0 * np.sin(np.linspace(0, 2 * np.pi, 256, endpoint=False))
    a, sa = synthetic_measurement(clean, seed=11)
    b, sb = synthetic_measurement(clean, seed=11)
    c, _ = synthetic_measurement(clean, seed=12)
    assert np.array_equal(a, b) and sa == sb and not np.array_equal(a, c)
    assert sa == pytest.approx(NOISE_FRACTION * np.std(clean), rel=1e-12)     # 1 % of the variation's RMS
    assert np.std(a - clean) == pytest.approx(sa, rel=0.15)                   # 256 samples: +-9 % at 2 sigma


def test_log_covariance_resolves_weak_directions():
    # J = U diag(s) V^T with s down to 1e-9 of the largest (the 14-parameter LSU recovery has 2e-9): the
    # covariance must be the exact sigma^2 V diag(1/s^2) V^T.  Through the normal matrix J^T J the weakest
    # directions were lost to rounding and floored, and every parameter's 1-sigma came out as the 1e6 cap.
    from tire_fmu.studies.identify.fisher import log_covariance

    rng = np.random.default_rng(1)
    m, n, sigma = 60, 6, 0.1
    U, _ = np.linalg.qr(rng.normal(size=(m, n)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    s = np.logspace(0, -9, n)
    J = (U * s) @ V.T
    exact = sigma ** 2 * (V / s ** 2) @ V.T
    for weights in (None, np.ones(m)):              # efficient weights and the unweighted (sandwich) estimator
        se = np.sqrt(np.diag(log_covariance(J, sigma, weights)))
        np.testing.assert_allclose(se, np.sqrt(np.diag(exact)), rtol=1e-6)
    # heteroscedastic noise, unweighted estimator: the sandwich (J^T J)^-1 J^T diag(s2) J (J^T J)^-1
    J2, noise = rng.normal(size=(m, n)), rng.uniform(0.5, 2.0, m)
    A_inv = np.linalg.inv(J2.T @ J2)
    np.testing.assert_allclose(log_covariance(J2, noise, np.ones(m)), A_inv @ J2.T @ ((noise ** 2)[:, None] * J2)
                               @ A_inv, rtol=1e-9, atol=1e-15)
    # fewer residuals than parameters: the rest of the space is undetermined (the 1e6 cap of the reports)
    assert np.all(np.sqrt(np.diag(log_covariance(rng.normal(size=(3, 5)), 1.0))) > 1e4)


# ---- CLI text of a recovery -----------------------------------------------------------------------------------
def _row(name, unit, se, identifiable, recovered=False):
    return {"name": name, "unit": unit, "start": 1.0e5, "truth": 2.0e5, "fitted": 2.1e5, "error_relative": 0.05,
            "se_relative": se, "se_conditional": 0.01, "identifiable": identifiable, "recovered": recovered}


def _recovery_report(problem):
    if problem == "cleat":
        ch = {"start_vs_clean": 64.95, "recovered_vs_clean": 0.28, "recovered_vs_measured": 3.46, "noise_sigma": 3.54}
        rms, noise = {"Fz": ch, "Fx": dict(ch, start_vs_clean=46.8)}, {"fraction": 0.01, "sigma_Fz_N": 3.54}
    else:
        rms = {"start_vs_clean": 0.227, "recovered_vs_clean": 0.022, "recovered_vs_measured": 0.131,
               "noise_sigma": 0.134}
        noise = {"fraction": 0.01, "sigma_N": 0.134}
    dirs = [{"identifiable": True, "se_relative": 0.0014, "error": 0.0015, "error_in_se": 1.1,
             "loadings": {"k_u": 0.97, "k_v": 0.22}},
            {"identifiable": False, "se_relative": 7.0, "error": 0.4, "error_in_se": 0.06, "loadings": {"c_v": 1.0}}]
    return {"description": f"{problem} recovery: test", "noise": noise, "rms_N": rms, "recovered_within_noise": True,
            "parameters": [_row("k_u", "N/m2", 9.96, False), _row("k_bz", "N/m", 0.05, True, True)],
            "fisher_directions": dirs, "wall_s": 1.0}


@pytest.mark.parametrize("problem", ["uniformity", "cleat"])
def test_recovery_prints_tables_with_units_and_consistent_verdicts(problem):
    from tire_fmu.studies.identify import IdentificationResult

    result = IdentificationResult(problem, None, _recovery_report(problem))
    lines = format_result(result, {k: f"out.{k}" for k in ("toml", "json", "csv")})
    text = "\n".join(lines)
    assert "{" not in text and "'" not in text                      # no dict or repr printed
    channels = ["Fz [N]", "Fx [N]"] if problem == "cleat" else ["Fz [N]"]
    head = next(i for i, x in enumerate(lines) if x.lstrip().startswith("trace RMS difference"))
    assert lines[head].split()[3:] == " ".join(channels).split()
    # each table: header, a rule of dashes, rows; every cell stays within its column of the rule, and the numbers
    # are right-aligned to its end
    numeric_columns = {"trace RMS difference ": slice(1, None), "param ": slice(2, 8), "1-sigma [%] ": slice(0, 3)}
    for title, numeric in numeric_columns.items():
        i = next(k for k, x in enumerate(lines) if x.lstrip().startswith(title))
        rule, rows = lines[i + 1], []
        for x in lines[i + 2:]:
            if not x.strip() or x.lstrip().startswith("("):
                break
            rows.append(x)
        assert rule.strip() and set(rule.strip()) <= {"-", " "} and rows
        columns = [(m.start(), m.end()) for m in re.finditer("-+", rule)]
        for x in rows:
            for a, b in columns[:-1]:
                assert x[a - 1] == " " and x[b] == " ", (x, a, b)
        for a, b in columns[numeric]:
            assert all(x[b - 1] != " " for x in rows), (title, a, b)
    params = next(i for i, x in enumerate(lines) if x.lstrip().startswith("param "))
    assert lines[params].split() == ["param", "unit", "start", "truth", "fitted", "error", "[%]", "1-sigma", "[%]",
                                     "alone", "[%]", "status"]
    k_u, k_bz = lines[params + 2].split(), lines[params + 3].split()
    assert k_u[:2] == ["k_u", "N/m2"] and k_u[-3:] == ["1", "not", "identifiable"] and ">1000" not in k_u
    assert k_u[6] == "996" and k_bz[6] == "5" and k_bz[-1] == "recovered"
    # the verdicts say what each one is about, and agree with the rows and the combinations
    assert "  trace recovered within the noise (RMS recovered vs clean below the noise sigma" in text
    assert ("parameters identifiable alone (Fisher 1-sigma < 10 %): 1 of 2; recovered (identifiable and within "
            "3 sigma + 1 % of the truth): 1 of 2; the trace determines 1 combination of them (below)") in text
    assert "recovered within noise: True" not in text
    assert sum("ln k_u" in x for x in lines) == 1 and not any("ln c_v" in x for x in lines)


# ---- uniformity (LSU, differential evolution) -----------------------------------------------------------------
@pytest.fixture(scope="module")
def lsu_result():
    # reduced problem: k_u and k_Es searched (x/÷ 1.5 about the identified values), the other 12 of the 14
    # known (GA set); 2 revolutions per evaluation; 8 members x 5 generations, 2 worker processes
    return identify_uniformity(names=("k_u", "k_Es"), base=GA_SET, revolutions=2, popsize=4, maxiter=5,
                               workers=2, seed=3)


@pytest.mark.slow
def test_uniformity_recovers_lsu_trace_within_noise(lsu_result):
    rep = lsu_result.report
    sigma = rep["noise"]["sigma_N"]
    rms = rep["rms_N"]
    assert rms["start_vs_clean"] > sigma                       # the start is not already within the noise
    assert rms["recovered_vs_clean"] < sigma                    # recovered within the noise level
    assert rep["recovered_within_noise"] is True
    assert 0.8 * sigma < rms["recovered_vs_measured"] < 1.25 * sigma   # at the noise floor, not over-fitted
    # Eq. (3.115) objective: at least as good as the truth's own norm against the noisy data (+25 %)
    obj = rep["objective_eq_3_115_N"]
    assert obj["recovered_vs_measured"] < 1.25 * obj["truth_vs_measured"]
    assert obj["recovered_vs_measured"] < obj["start_vs_measured"]
    # RFV (peak-to-peak of the filtered force) recovered to within 3 sigma
    assert abs(rep["RFV_N"]["recovered"] - rep["RFV_N"]["clean"]) < 3 * sigma
    assert rep["optimizer"]["model_evaluations"] == rep["optimizer"]["nfev"]
    # both searched parameters are identifiable from the trace (Fisher 1-sigma < 10 %) ...
    assert [r["identifiable"] for r in rep["parameters"]] == [True, True]
    # ... and the dominant combination (mostly k_u) is recovered to the precision that "trace within the
    # noise" implies in the linear regime: |error| < sigma / s_1, s_1 = its RMS trace change per unit ln p.
    # (A 5-generation DE is not converged to the Fisher precision itself: the test does not claim that.)
    s1 = rep["sensitivity_singular_values_N_rms_per_unit_log"][0]
    d1 = rep["fisher_directions"][0]
    assert abs(d1["loadings"]["k_u"]) > 0.9
    assert abs(d1["error"]) < sigma / s1
    # the CLI's text is tables, not the report's dicts
    text = "\n".join(format_result(lsu_result, {k: f"out.{k}" for k in ("toml", "json", "csv")}))
    assert "{" not in text and "trace recovered within the noise" in text and "identifiable alone" in text
    # the written set loads and carries the recovered values
    p = lsu_result.params
    for row in rep["parameters"]:
        assert getattr(p, row["name"]) == pytest.approx(row["fitted"], rel=1e-12)


@pytest.mark.slow
def test_uniformity_is_deterministic():
    kw = dict(names=("k_u",), base=GA_SET, revolutions=2, popsize=5, maxiter=1, seed=5, sensitivity=False)
    a = identify_uniformity(workers=2, **kw).report            # two spawned worker processes
    b = identify_uniformity(workers=0, **kw).report            # in this process
    assert a["parameters"][0]["fitted"] == b["parameters"][0]["fitted"]
    assert a["objective_eq_3_115_N"] == b["objective_eq_3_115_N"]
    assert a["optimizer"]["best_per_generation"] == b["optimizer"]["best_per_generation"]


# ---- cleat (least squares, Eq. 3.118) -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def cleat_result():
    # the six sidewall coefficients from the GA values (Table 4.2, 24-138 % off) to the identified ones
    # (Table 3.4), 0.2 s of the 0.4 LI / 30 km/h cleat run
    return identify_cleat(duration=0.2, max_iterations=20, workers=2, seed=2)


@pytest.mark.slow
def test_cleat_recovers_traces_within_noise(cleat_result):
    rep = cleat_result.report
    for ch in ("Fz", "Fx"):
        r = rep["rms_N"][ch]
        assert r["start_vs_clean"] > 10 * r["noise_sigma"]
        assert r["recovered_vs_clean"] < r["noise_sigma"]
        assert 0.8 * r["noise_sigma"] < r["recovered_vs_measured"] < 1.25 * r["noise_sigma"]
    assert rep["recovered_within_noise"] is True
    rows = {r["name"]: r for r in rep["parameters"]}
    # the well-determined sidewall coefficients come back within 3 sigma of their own uncertainty (+1 %)
    for name in ("k_bx", "k_bz", "c_bx", "c_bz"):
        assert rows[name]["identifiable"], name
        assert abs(rows[name]["error_relative"]) < 3 * rows[name]["se_relative"] + 0.01, name
    lines = format_result(cleat_result, {k: f"out.{k}" for k in ("toml", "json", "csv")})
    assert not any("{" in x for x in lines)
    assert next(x for x in lines if x.lstrip().startswith("trace RMS difference")).split()[-4:] == \
        ["Fz", "[N]", "Fx", "[N]"]


# ---- CLI ------------------------------------------------------------------------------------------------------
@pytest.mark.slow
def test_cli_identify_static_json(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tire_fmu.cli.main", "identify", "static", "--out", str(tmp_path),
                           "--workers", "1", "--no-progress", "--json"], capture_output=True, text=True, cwd=tmp_path,
                          timeout=HANG_TIMEOUT_S)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    assert summary["problem"] == "static"
    p = load_parameter_set(summary["parameter_set"])
    assert p.k_u == pytest.approx(summary["fitted"]["k_u"], rel=1e-12)
    assert summary["rms_error_mm"]["fitted_vs_measured"] < summary["rms_error_mm"]["table_3_3_vs_measured"]


# ---- modes: the thesis's measured cleat peaks (Sec. 3.4.3) ----------------------------------------------------
@pytest.fixture(scope="module")
def modes_result():
    # the default problem: the spectrum peaks of the 0.4 LI / 30 km/h cleat run (axle held), started from the
    # linearised-modes fit, Table 3.4 as the start; in this process (each evaluation is ~0.3 s)
    return identify_modes(workers=0)


@pytest.mark.slow
def test_modes_fit_reaches_the_thesis_peaks_and_reproduces_the_builtin_set(modes_result, tmp_path):
    rep = modes_result.report
    t = THESIS_CLEAT_PEAKS_HZ
    assert (t["vertical"], t["longitudinal"]) == (92.0, 29.0)                       # Sec. 3.4.3
    # the start must not already pass: Table 3.4 on the rig gives 71.45 / 18.37 Hz
    start = rep["start"]["spectrum_peaks"]
    assert abs(start["vertical_Hz"] - 92.0) > 10 and abs(start["longitudinal_Hz"] - 29.0) > 5
    # the fit: the peaks at the thesis's values (measured residuals < 1e-8 Hz), the static stiffness kept
    # (relative change < 2e-7: by choice 2 the rigid ring does not enter it)
    f = rep["features_at_fit"]
    assert f["vertical_Hz"] == pytest.approx(92.0, abs=0.01) and f["longitudinal_Hz"] == pytest.approx(29.0, abs=0.01)
    k = rep["static_stiffness_N_per_mm"]
    assert k["fitted"] == pytest.approx(k["start"], rel=1e-6)
    assert k["table_3_2_measured"] == [194.33, 217.30, 230.60]
    # the Fisher / sensitivity choice: (k_bx, k_bz) best conditioned; k_btheta, the dampers and k_tx move the
    # peaks by < 0.08 per unit ln p; nothing moves the static stiffness
    sens = rep["sensitivity"]
    assert sens["chosen"] == ["k_bx", "k_bz"] and rep["fitted_names"] == ["k_bx", "k_bz"]
    e = np.array(sens["elasticity"])
    col = {n: i for i, n in enumerate(sens["parameters"])}
    assert e[1, col["k_bx"]] > 0.3 and e[0, col["k_bz"]] > 0.3
    assert abs(e[0, col["k_bx"]]) < 0.01 and abs(e[1, col["k_bz"]]) < 0.01
    for n in ("k_btheta", "c_bx", "c_bz", "c_btheta", "k_tx"):
        assert np.all(np.abs(e[:2, col[n]]) < 0.08), n
    assert np.all(np.abs(e[2:]) < 1e-5)
    # 1-sigma for a 1 Hz reading of the peaks: k_bz 2.5 %, k_bx 10.6 %
    se = {r["name"]: r["se_relative"] for r in rep["parameters"]}
    assert se["k_bz"] < 0.05 and se["k_bx"] < 0.15
    # the built-in set is this result rounded to Table 3.4's three digits
    builtin = load_parameter_set("thesis_205_55R16_cleat_peaks")
    for r in rep["parameters"]:
        assert getattr(builtin, r["name"]) == pytest.approx(r["fitted"], rel=0.002), r["name"]
    # the result files load; the CLI's lines and summary
    paths = write_result(modes_result, tmp_path)
    p = load_parameter_set(paths["toml"])
    assert p.k_bz == pytest.approx(rep["parameters"][1]["fitted"], rel=1e-12) and p.k_btheta == builtin.k_btheta
    s = summary(modes_result, paths)
    assert s["problem"] == "modes" and s["spectrum_peaks_Hz"]["vertical_Hz"] == pytest.approx(92.0, abs=0.01)
    lines = format_result(modes_result, paths)
    assert lines[0].startswith("cleat-peak fit of k_bx, k_bz") and any("Fz spectrum peak" in x for x in lines)


def test_cli_identify_modes_arguments():
    from tire_fmu.cli.main import build_parser

    a = build_parser().parse_args(["identify", "modes", "--target", "modes", "--workers", "0"])
    assert (a.problem, a.target, a.workers) == ("modes", "modes", 0)
    with pytest.raises(ValueError, match="target"):
        identify_modes(target="peaks")
