"""Stochastic LSU (thesis Ch. 7, tire_fmu.studies.lsu_uq): Table 7.2 inputs, shared germ, clipping, variance levels,
individual effects, the deflection curve against the exact search, one FMU point against evaluate_lsu, and the
studies' plumbing on the analytic stand-in model."""

import json
import math

import numpy as np
import pytest
import scipy.stats

from tire_fmu import uq
from tire_fmu.studies import lsu_uq
from tire_fmu.scenarios import load_scenario
from regression_pins import LSU_LAWS, check


@pytest.fixture
def spec():
    return load_scenario("pcm_lsu")


def stand_in_spec(spec, **uq_overrides):
    spec = json.loads(json.dumps(spec))
    spec["uq"].update(model="stand_in", **uq_overrides)
    return spec


def test_table72_supports_shared_germ_and_21_coefficients(spec):
    p = lsu_uq.build_problem(spec)
    # support from (mean, std, alpha, beta), Table 7.2 (values in the lsu_uq module docstring)
    m = p.marginals
    assert (m["Fz"].a, m["Fz"].b) == pytest.approx((3702.2356, 4058.0910), abs=1e-3)
    assert (m["RRoc"].a, m["RRoc"].b) == pytest.approx((0.127011, 0.730104), abs=1e-6)
    assert (m["RRoc1H"].a, m["RRoc1H"].b) == pytest.approx((-0.0128556, 0.4501149), abs=1e-6)
    for name, row in lsu_uq.TABLE_7_2.items():
        assert m[name].mean == pytest.approx(row["mean"], rel=1e-12)
        assert m[name].std == pytest.approx(row["std"], rel=1e-12)
    # the negative tail that gets clipped to 0: P(RRoc1H < 0) of Table 7.2's beta law, by scipy.stats.beta on
    # the support that Table 7.2's mean, std, alpha, beta imply (an independent route to 0.00158)
    r = lsu_uq.TABLE_7_2["RRoc1H"]
    a_, b_ = r["alpha"], r["beta"]
    width = r["std"] * (a_ + b_) * math.sqrt(a_ + b_ + 1) / math.sqrt(a_ * b_)
    lower = r["mean"] - width * a_ / (a_ + b_)
    p_neg = float(scipy.stats.beta(a_, b_, loc=lower, scale=width).cdf(0.0))
    assert p_neg == pytest.approx(0.00158, abs=1e-5)
    assert float(m["RRoc1H"].cdf(0.0)) == pytest.approx(p_neg, rel=1e-9)
    # n = 2 germs (F_z, RRoc), RRoc1H driven by the RRoc germ; 5th order -> 21 coefficients (Eq. 5.133)
    assert p.joint.names == ("Fz", "RRoc")
    assert uq.n_terms(p.joint.n_dim, 5) == 21
    z = p.design("pcm-indep", 5, None, None)
    assert z.shape == (21, 2)
    x, info = p.physical_inputs(p.design("mcs", 5, 200_000, 3))
    assert info["rroc1h_clipped_to_rroc"] == 0
    # a binomial count: 316 expected, standard deviation 17.8 (5.6 %); 4 standard deviations
    assert abs(info["rroc1h_clipped_to_zero"] - p_neg * 200_000) < 4 * math.sqrt(p_neg * 200_000)
    assert x[:, 2].min() == 0.0 and np.all(x[:, 2] <= x[:, 1])
    # comonotone: sorting by RRoc sorts RRoc1H
    order = np.argsort(x[:, 1])
    assert np.all(np.diff(x[order, 2]) >= 0)
    # F_z and RRoc are independent sources
    assert abs(np.corrcoef(x[:, 0], x[:, 1])[0, 1]) < 0.01


def test_rroc1h_above_rroc_is_clipped_and_counted(spec):
    spec = json.loads(json.dumps(spec))
    # RRoc1H with a law above RRoc's (e.g. an edited table): impossible profiles must be clipped
    spec["uq"]["inputs"]["RRoc1H"] = {"mean": 0.40, "std": 0.0877, "alpha": 2.99, "beta": 6.32, "source": "RRoc"}
    p = lsu_uq.build_problem(spec)
    x, info = p.physical_inputs(p.design("lhs", 5, 84, 1))
    assert info["rroc1h_clipped_to_rroc"] == 84          # same shapes, shifted up: every point
    assert np.array_equal(x[:, 2], x[:, 1])


def test_variance_levels_and_individual_effects(spec):
    row = lsu_uq.TABLE_7_2["RRoc"]
    b1, b8 = lsu_uq.beta_input(row, 1.0), lsu_uq.beta_input(row, 0.8)
    assert b8.mean == pytest.approx(b1.mean, rel=1e-12)
    assert b8.std == pytest.approx(0.8 * b1.std, rel=1e-12)
    assert b8.b - b8.a == pytest.approx(0.8 * (b1.b - b1.a), rel=1e-12)
    assert (b8.alpha, b8.beta) == (b1.alpha, b1.beta)
    with pytest.raises(ValueError):
        lsu_uq.beta_input(row, 1.2)
    # only F_z random (Fig. 7.8): RRoc and RRoc1H at their Table 7.2 means
    p = lsu_uq.build_problem(spec, random=["Fz"])
    x, _ = p.physical_inputs(p.design("pcm-indep", 5, None, None))
    assert x.shape == (6, 3) and np.ptp(x[:, 0]) > 100
    assert np.all(x[:, 1] == 0.3207) and np.all(x[:, 2] == 0.1788)
    # only the RRoc source random: F_z at its mean, RRoc1H follows RRoc
    p = lsu_uq.build_problem(spec, random=["RRoc"])
    x, _ = p.physical_inputs(p.design("pcm-indep", 5, None, None))
    assert np.all(x[:, 0] == 3921.5) and np.ptp(x[:, 1]) > 0.1 and np.ptp(x[:, 2]) > 0.1
    with pytest.raises(ValueError):
        lsu_uq.build_problem(spec, random=["RRoc1H"])   # not a source: it follows RRoc


def test_pcm_indep_agrees_with_monte_carlo_on_the_stand_in(spec):
    """PCM-Indep (21 points) vs 400 000 Monte Carlo samples of the analytic stand-in, through the same inputs."""
    p = lsu_uq.build_problem(stand_in_spec(spec))
    z = p.design("pcm-indep", 5, None, None)
    x, _ = p.physical_inputs(z)
    pce = uq.fit_pce_from_values(p.joint, 5, z, np.column_stack(lsu_uq.stand_in_response(*x.T)))
    xm, _ = p.physical_inputs(p.design("mcs", 5, 400_000, 1))
    ym = np.column_stack(lsu_uq.stand_in_response(*xm.T))
    mean_err = (pce.mean - ym.mean(0)) / ym.mean(0)
    std_err = (pce.std - ym.std(0, ddof=1)) / ym.std(0, ddof=1)
    # measured: mean -0.04 % / -0.09 %, std +0.004 % / -0.05 % (MC standard error of the mean ~0.05-0.08 %);
    # RFV1H is not a polynomial of the germ where RRoc1H is clipped at 0
    assert np.all(np.abs(mean_err) < 0.003), mean_err
    assert np.all(np.abs(std_err) < 0.005), std_err


@pytest.fixture(scope="module")
def fmu_problem():
    return lsu_uq.build_problem(load_scenario("pcm_lsu"), backend="fmu")


def test_deflection_curve_matches_the_exact_search(fmu_problem):
    """Sec. 7.3: F_z -> axle height by interpolating the static curve; error against the root search."""
    from tire_fmu.simulation.fmu_cache import shared_runner

    p = fmu_problem
    cs = p.curve_spec()
    curve = lsu_uq.compute_deflection_curve(p.settings, p.run, cs["f_min_N"], cs["f_max_N"], 40, "fmu")
    assert len(curve["F"]) == 40 and np.all(np.diff(curve["F"]) > 0)
    runner = shared_runner()
    d_force, d_height = [], []
    for load in np.linspace(p.marginals["Fz"].a, p.marginals["Fz"].b, 12):
        z_exact = runner.axle_height_for_load(p.settings, load, p.run["speed"])
        z_curve = lsu_uq.axle_height_from_curve(curve, load)
        d_height.append(z_curve - z_exact)
        d_force.append(runner.static(p.settings, z_curve, p.run["speed"])["Fz"] - load)
    # measured: |dF| <= 1.2e-4 N, |dz| <= 5.7e-10 m (40 nodes over 3624..4137 N)
    assert np.max(np.abs(d_force)) < 1e-3
    assert np.max(np.abs(d_height)) < 1e-8
    assert lsu_uq.axle_height_from_curve(curve, cs["f_max_N"] + 50) is None   # outside: exact search


def test_fmu_point_matches_evaluate_lsu(fmu_problem):
    """One collocation point through the sweep's point model (curve) equals the LSU scenario (exact search)."""
    from tire_fmu.simulation.fmu_cache import ensure_fmu, shared_runner
    from tire_fmu.scenarios.lsu import evaluate_lsu

    p = fmu_problem
    cs = p.curve_spec()
    curve = lsu_uq.compute_deflection_curve(p.settings, p.run, cs["f_min_N"], cs["f_max_N"], 40, "fmu")
    tasks, _ = p.tasks(np.array([[0.3, 0.5]]), curve, str(ensure_fmu()))
    x = tasks[0]["inputs"]
    got = lsu_uq.lsu_point_model(tasks[0])
    assert got["height"] == "curve"
    rro = f"random:rroc={x['RRoc_mm'] * 1e-3!r},rroc1h={x['RRoc1H_mm'] * 1e-3!r},seed=7"
    ref = evaluate_lsu(dict(p.settings, rro_profile=rro), dict(p.run, load=x["Fz_N"]), "fmu")
    assert got["axle_z_m"] == pytest.approx(ref["axle_z"], abs=1e-8)
    assert got["RFV_N"] == pytest.approx(ref["rfv"].peak_to_peak, abs=1e-3)
    assert got["RFV1H_N"] == pytest.approx(ref["rfv"].first_harmonic, abs=1e-3)
    # physics: the first harmonic follows k RRoc1H with k the tire's static radial stiffness at the point's load
    # (the footprint passes the first run-out harmonic: 0.3 % from k at 0.316 mm, tests/physics/test_runout.py),
    # k from the same runner's static curve +-50 N about the load (a second route)
    runner = shared_runner()
    uniform = dict(p.settings, rro_profile="")
    za = runner.axle_height_for_load(uniform, x["Fz_N"] - 50.0, p.run["speed"])
    zb = runner.axle_height_for_load(uniform, x["Fz_N"] + 50.0, p.run["speed"])
    k_static = 100.0 / (za - zb) * 1e-3                            # N/mm
    # measured: 207.49 against 206.92 N/mm (+0.28 %; +0.1 .. +0.65 % over three other points of the design)
    assert got["RFV1H_N"] / x["RRoc1H_mm"] == pytest.approx(k_static, rel=0.01)
    assert got["Fz_mean_N"] == pytest.approx(x["Fz_N"], abs=1.0)


def test_studies_on_the_stand_in(spec, tmp_path):
    """Table 7.3 / Fig. 7.8 / Fig. 7.11 studies, small, inline on the stand-in: tables, figures, trends."""
    s = stand_in_spec(spec)
    s["study"]["table73"] = {"random": [21, 42], "lhs": [42], "pcm_indep": [21], "mcs": 3000}
    s["study"]["surrogate_samples"] = 4000
    res = lsu_uq.run_studies(s, tmp_path, ["table7.3", "individual", "levels"], workers=0, progress=False)
    t = res["studies"]["table7.3"]
    assert [r["design"] for r in t["rows"]] == ["Measurement (200 tires)", "pcm-indep 21", "lhs 42", "random 21",
                                                "random 42", "mcs 3000"]
    # 3000 MC samples: the std of the sample mean is 16.2 / sqrt(3000) = 0.30 N = 0.5 %; the std's is ~1.3 %
    assert abs(t["pcm_indep_vs_mcs"]["RFV_mean_rel_error"]) < 0.02
    assert abs(t["pcm_indep_vs_mcs"]["RFV_std_rel_error"]) < 0.05
    assert t["pcm_indep_vs_mcs"]["met"] is True
    assert t["model_runs"] == 21 + 42 + 21 + 42 + 3000
    for f in t["figures"] + res["studies"]["individual"]["figures"] + res["studies"]["levels"]["figures"]:
        assert (tmp_path / f).stat().st_size > 10_000
    rows = (tmp_path / "table7_3.csv").read_text().splitlines()
    assert len(rows) == 1 + 6
    # Fig. 7.8 on the stand-in: RRoc dominates, F_z alone gives a spike
    cases = {"+".join(c["random"]): c for c in res["studies"]["individual"]["cases"]}
    assert set(cases) == {"Fz+RRoc", "Fz", "RRoc"}
    assert cases["Fz"]["RFV_std_N"] < 0.1 * cases["RRoc"]["RFV_std_N"]
    assert cases["Fz"]["points"] == 6 and cases["RRoc"]["points"] == 6
    # Fig. 7.11: the stand-in is nearly linear in RRoc, so std scales with the level; the mean stays
    lv = {r["level"]: r for r in res["studies"]["levels"]["levels"]}
    assert sorted(lv) == [0.6, 0.7, 0.8, 0.9, 1.0]
    for level, r in lv.items():
        assert r["RFV_std_N"] / lv[1.0]["RFV_std_N"] == pytest.approx(level, rel=0.01)
        assert r["RFV_mean_N"] == pytest.approx(lv[1.0]["RFV_mean_N"], rel=0.01)
    # rerun: everything is read back
    again = lsu_uq.run_studies(s, tmp_path, ["table7.3"], workers=0, progress=False)
    assert again["studies"]["table7.3"]["model_runs"] == 0
    assert again["studies"]["table7.3"]["rows"] == t["rows"]
    assert math.isfinite(res["wall_s"])


def test_pcm_indep_candidate_origin_option_and_conditioning(spec):
    """``pcm_include_origin`` adds each germ mean to its 1-D root set unless it lies within a quarter of the
    smallest root spacing of a root (tire_fmu/uq/collocation.py).  At order 5 both Table 7.2 germ means do (the
    RRoc one 0.012 from a root; adding it would give near-duplicate points and a condition number of 4.7e4
    instead of 721): the option then has no effect, by design, and both settings give the same 36 candidates
    and the same design.  At order 4 neither mean is near a root and the option adds them (36 candidates
    instead of 25).  The condition number 721.2 is a regression pin (tests/regression_pins.py)."""
    designs, candidates = {}, {}
    for inc in (True, False):
        s = json.loads(json.dumps(spec))
        s["uq"]["pcm_include_origin"] = inc
        p = lsu_uq.build_problem(s)
        designs[inc] = p.design("pcm-indep", 5, None, None)
        candidates[inc] = {order: uq.tensor_candidates(p.joint, order, inc) for order in (4, 5)}
        assert designs[inc].shape == (21, 2)
    for g in p.joint.germs:
        r5 = np.sort(g.roots(6))
        assert np.min(np.abs(r5 - g.mean)) < 0.25 * np.min(np.diff(r5))      # the guard applies at order 5
        r4 = np.sort(g.roots(5))
        assert np.min(np.abs(r4 - g.mean)) > 0.25 * np.min(np.diff(r4))      # and not at order 4
    assert np.array_equal(designs[True], designs[False])
    assert np.array_equal(candidates[True][5], candidates[False][5]) and candidates[True][5].shape == (36, 2)
    assert candidates[True][4].shape == (36, 2) and candidates[False][4].shape == (25, 2)
    means = [g.mean for g in p.joint.germs]
    for j in range(2):
        assert np.any(np.isclose(candidates[True][4][:, j], means[j], rtol=0, atol=1e-12))
        assert not np.any(np.isclose(candidates[False][4][:, j], means[j], rtol=0, atol=1e-12))
    cond = np.linalg.cond(uq.OrthonormalBasis(p.joint.germs, 5).design_matrix(designs[True]))
    check("lsu_uq.pcm_indep_condition_number", cond)


def test_amplitude_law_moves_rfv_not_rfv1h(fmu_problem):
    """Sec. 7.3 run-out law (physics/runout.py): at the mean inputs the law sets how much of the profile's
    peak-to-peak sits in orders the LSU machine passes (orders 1-8 at ~207 N/mm, little above 16), so it moves
    the RFV; the first harmonic is RRoc1H whatever the law.  Measured (GA set, shape seed 7, the drum at omega R_e so
    that the analysed second is one revolution of the tire, lsu.drum_speed): RFV 43.10 / 54.73 / 66.28 N for
    uniform / 1/k / 1/k^2, RFV1H 37.089 / 37.086 / 37.088 N (within 0.003 N).  The values themselves are
    the regression pin "lsu_uq.rfv_by_amplitude_law_N" (rtol 1e-3: orders 16-30 of the reconstruction off by 5 %
    move the uniform law's RFV by -0.5 %)."""
    from tire_fmu.scenarios.lsu import evaluate_lsu

    p = fmu_problem
    out = {}
    for law in LSU_LAWS:
        rro = f"random:rroc=0.3207e-3,rroc1h=0.1788e-3,seed=7,law={law}"
        out[law] = evaluate_lsu(dict(p.settings, rro_profile=rro), p.run, "fmu")["rfv"]
    assert out["uniform"].peak_to_peak < out["inverse_order"].peak_to_peak < out["inverse_order_squared"].peak_to_peak
    for fv in out.values():
        assert fv.first_harmonic == pytest.approx(out["uniform"].first_harmonic, abs=0.03)
    check("lsu_uq.rfv_by_amplitude_law_N", {law: {"RFV_N": fv.peak_to_peak, "RFV1H_N": fv.first_harmonic}
                                            for law, fv in out.items()})


#: Table 7.3: the thesis's Monte Carlo (2100 runs) of the RFV [N], and the aims of issue 12 for our PCM-Indep.
THESIS_MC = {"RFV_mean_N": 46.63, "RFV_std_N": 13.80}
AIM = {"RFV_mean_N": 0.10, "RFV_std_N": 0.15}


@pytest.fixture(scope="module")
def table73_sweep(tmp_path_factory):
    """The PCM-Indep row of Table 7.3 computed: 21 FMU runs of pcm_lsu.toml on 2 workers (~10 s)."""
    out = tmp_path_factory.mktemp("table73")
    return lsu_uq.run_sweep(load_scenario("pcm_lsu"), out, workers=2, progress=False)


@pytest.mark.slow
def test_table73_pcm_indep_mean_is_within_10_percent_of_the_thesis_monte_carlo(table73_sweep):
    # uniform amplitude law (the reading of Sec. 7.3), one shape (seed 7): measured 43.23 N, -7.3 % against the
    # thesis's 46.63 N (our Monte Carlo with a new shape per point, 1000 runs: 47.2 N, +1.3 %)
    s = table73_sweep
    assert (s["method"], s["points"], s["amplitude_law"], s["backend"]) == ("pcm-indep", 21, "uniform", "fmu")
    assert abs(s["RFV_mean_N"] / THESIS_MC["RFV_mean_N"] - 1.0) < AIM["RFV_mean_N"]


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="RFV std 17.7 N, +28 % against the thesis's Monte Carlo 13.80 N: the aim of "
                   "15 % is not met by a defensible reading.  The spread is pinned to RRoc1H (Table 7.2 CoV 0.49), which "
                   "Sec. 7.3 ties rank for rank to RRoc through one germ (2 germs -> the 21 terms of the 5th-order "
                   "expansion); no amplitude law changes RFV1H = 37 +- 18 N (README, 'LSU run-out law').  Nor is the tie the cause: "
                   "with the dependence estimated from the data (Gaussian copula, rho_S = 0.87) the std is 17.55 N "
                   "(tests/studies/test_lsu_uq_dependence.py, README 'Dependent random inputs')")
def test_table73_pcm_indep_std_is_within_15_percent_of_the_thesis_monte_carlo(table73_sweep):
    s = table73_sweep
    assert abs(s["RFV_std_N"] / THESIS_MC["RFV_std_N"] - 1.0) < AIM["RFV_std_N"]


def test_amplitude_law_is_in_the_key_and_reaches_the_point_model(spec):
    # the law changes every point's result, so it is part of the results-file hash and of each task
    keys = {}
    for law in ("uniform", "inverse_order"):
        s = json.loads(json.dumps(spec))
        s["uq"]["amplitude_law"] = law
        p = lsu_uq.build_problem(s)
        keys[law] = json.dumps(p.key(), sort_keys=True, default=str)
        tasks, _ = p.tasks(np.array([[0.0, 0.0]]))
        assert tasks[0]["options"]["amplitude_law"] == law
    assert keys["uniform"] != keys["inverse_order"]
    assert lsu_uq.build_problem(spec).amplitude_law == "uniform"          # pcm_lsu.toml
