"""Dependent RRoc and RRoc1H in the stochastic LSU (issue 24, item 6): the Gaussian copula problem, its estimate
from Table 7.2 and the measurement, PCM and Monte Carlo through the Nataf map, and Table 7.3 through the FMU."""

import json

import numpy as np
import pytest
import scipy.integrate
import scipy.stats

from tire_fmu import uq
from tire_fmu.scenarios import load_scenario
from tire_fmu.studies import lsu_uq
from tire_fmu.studies.lsu_uq.dependence import estimate_rank_correlation


@pytest.fixture
def spec():
    return load_scenario("pcm_lsu")


def copula_spec(spec, rho=None, **uq_overrides):
    s = json.loads(json.dumps(spec))
    s["uq"]["dependence"]["model"] = "gaussian_copula"
    if rho is not None:
        s["uq"]["dependence"]["rank_correlation"] = rho
    s["uq"].update(uq_overrides)
    return s


def test_the_scenario_default_is_sec_7_3_and_the_copula_has_three_germs(spec):
    como = lsu_uq.build_problem(spec)
    assert como.dependence == {"model": "comonotone"} and como.joint.names == ("Fz", "RRoc")
    assert "dependence" not in como.key()           # comonotone keys (results files) are those of before
    p = lsu_uq.build_problem(spec, dependence="gaussian_copula")
    assert p.dependence == {"model": "gaussian_copula", "rank_correlation": 0.87}
    assert isinstance(p.joint, uq.NatafJoint) and p.joint.names == ("Fz", "RRoc", "RRoc1H")
    assert p.joint.spearman[1, 2] == pytest.approx(0.87, abs=1e-12) and p.joint.spearman[0, 1] == 0.0
    z = p.design("pcm-indep", 5, None, None)
    assert z.shape == (56, 3)                            # (3 + 5)! / (3! 5!) = 56 terms (Eq. 5.133)
    # Monte Carlo through the Nataf map: Table 7.2's marginals kept, the rank correlation reproduced
    x, info = p.physical_inputs(p.design("mcs", 5, 100_000, 9))
    rho = scipy.stats.spearmanr(x[:, 1], x[:, 2])[0]
    assert abs(rho - 0.87) < 4 * (1 - 0.87 ** 2) / np.sqrt(100_000) * 1.06    # 4 Fisher-z standard errors
    assert abs(np.corrcoef(x[:, 0], x[:, 1])[0, 1]) < 0.015 and abs(np.corrcoef(x[:, 0], x[:, 2])[0, 1]) < 0.015
    assert x[:, 1].mean() == pytest.approx(0.3207, rel=0.003) and x[:, 2].std() == pytest.approx(0.0870, rel=0.01)
    # P(RRoc1H > RRoc) under the copula, a second route by 1-D quadrature of the conditional normal:
    # P = int phi(z1) Q((Phi^-1(F_H(F_R^-1(Phi(z1)))) - r0 z1) / sqrt(1 - r0^2)) dz1 = 7.67e-4; those tires get the
    # pure first-harmonic profile (clipped); the sampled count within 4 binomial standard deviations
    r0 = p.joint.normal_correlation[1, 2]
    rr, r1 = p.marginals["RRoc"], p.marginals["RRoc1H"]

    def integrand(z1):
        u = scipy.stats.norm.ppf(r1.cdf(rr.ppf(scipy.stats.norm.cdf(z1))))
        return scipy.stats.norm.pdf(z1) * scipy.stats.norm.sf((u - r0 * z1) / np.sqrt(1 - r0 ** 2))

    p_high = scipy.integrate.quad(integrand, -8.5, 8.5, limit=200)[0]
    assert p_high == pytest.approx(7.67e-4, rel=1e-3)
    assert abs(info["rroc1h_clipped_to_rroc"] - p_high * 100_000) < 4 * np.sqrt(p_high * 100_000)
    # F_z only random: RRoc and RRoc1H at their means, one germ
    pf = lsu_uq.build_problem(spec, dependence="gaussian_copula", random=["Fz"])
    assert pf.joint.names == ("Fz",)
    xf, _ = pf.physical_inputs(pf.design("pcm-indep", 5, None, None))
    assert np.all(xf[:, 1] == 0.3207) and np.all(xf[:, 2] == 0.1788)
    assert lsu_uq.build_problem(spec, dependence="gaussian_copula", random=["RRoc"]).joint.names == ("RRoc", "RRoc1H")


def test_dependence_errors_name_the_item(spec):
    s = copula_spec(spec)
    del s["uq"]["dependence"]["rank_correlation"]
    with pytest.raises(ValueError, match="rank_correlation"):
        lsu_uq.build_problem(s)
    with pytest.raises(ValueError, match="rank_correlation"):
        lsu_uq.build_problem(copula_spec(spec, rho=1.0))
    with pytest.raises(ValueError, match="dependence model 'nataf' must be one of comonotone, gaussian_copula"):
        lsu_uq.build_problem(spec, dependence="nataf")


def test_the_estimate_from_table_7_2_and_the_measurement(spec):
    """lsu_uq/dependence.py: the measurement model reproduces RRoc's Table 7.2 mean and std exactly and gives
    the rank correlation stored in pcm_lsu.toml (0.87).  Measured: 0.878 / 0.859 / 0.872 (seeds 24 / 25 at 4000
    tires, seed 24 at 20 000): the seed-to-seed scatter is about 0.01, so 0.87 within 0.03; a gamma scale law
    gives the same within 0.002 at the same seed."""
    e = estimate_rank_correlation(lsu_uq.TABLE_7_2, n_samples=4000, seed=24)
    assert e["rroc_mean_mm"] == pytest.approx(0.3207, rel=1e-6) and e["rroc_std_mm"] == pytest.approx(0.0877, rel=1e-6)
    stored = load_scenario("pcm_lsu")["uq"]["dependence"]["rank_correlation"]
    assert abs(e["rank_correlation"] - stored) < 0.03, e
    g = estimate_rank_correlation(lsu_uq.TABLE_7_2, n_samples=4000, seed=24, scale_law="gamma")
    assert g["rank_correlation"] == pytest.approx(e["rank_correlation"], abs=0.005)
    assert estimate_rank_correlation(lsu_uq.TABLE_7_2, n_samples=300, seed=3) == \
        estimate_rank_correlation(lsu_uq.TABLE_7_2, n_samples=300, seed=3)          # deterministic


def test_pcm_on_the_copula_agrees_with_monte_carlo_on_the_stand_in(spec):
    """PCM-Indep (56 points, collocation in the independent germ space, Nataf map applied) against 200 000
    Monte Carlo samples through the same map, on the analytic stand-in."""
    p = lsu_uq.build_problem(copula_spec(spec, model="stand_in"))
    z = p.design("pcm-indep", 5, None, None)
    x, _ = p.physical_inputs(z)
    pce = uq.fit_pce_from_values(p.joint, 5, z, np.column_stack(lsu_uq.stand_in_response(*x.T)))
    xm, _ = p.physical_inputs(p.design("mcs", 5, 200_000, 1))
    ym = np.column_stack(lsu_uq.stand_in_response(*xm.T))
    mean_err = (pce.mean - ym.mean(0)) / ym.mean(0)
    std_err = (pce.std - ym.std(0, ddof=1)) / ym.std(0, ddof=1)
    # MC standard errors: mean 0.06 % / 0.11 %, std about 0.2 %; the Nataf map is not a polynomial of the germs
    assert np.all(np.abs(mean_err) < 0.004), mean_err
    assert np.all(np.abs(std_err) < 0.01), std_err


def test_copula_sweep_on_the_stand_in_is_labelled_and_resumes(spec, tmp_path):
    s = copula_spec(spec, model="stand_in")
    a = lsu_uq.run_sweep(s, tmp_path, workers=0, progress=False)
    assert a["points"] == 56 and a["n_germs"] == 3 and a["dependence"]["rank_correlation"] == 0.87
    assert "_copula0.87" in a["files"]["summary"]
    assert set(a["sobol_first"]["RFV"]) == {"Fz", "RRoc", "RRoc1H"}
    b = lsu_uq.run_sweep(s, tmp_path, workers=0, progress=False)
    assert b["model_runs"] == 0 and b["RFV_std_N"] == a["RFV_std_N"]          # same design, read back bit for bit


#: Table 7.3: the thesis's Monte Carlo (2100 runs) of the RFV [N], and the aims of issues 12 / 24.
THESIS_MC = {"RFV_mean_N": 46.63, "RFV_std_N": 13.80}
AIM = {"RFV_mean_N": 0.10, "RFV_std_N": 0.15}


@pytest.fixture(scope="module")
def table73_both(tmp_path_factory):
    """Table 7.3's PCM-Indep row through the FMU, Sec. 7.3's one germ (21 runs) and the copula (56 runs)."""
    out = tmp_path_factory.mktemp("table73_dependence")
    spec = load_scenario("pcm_lsu")
    como = lsu_uq.run_sweep(spec, out, workers=2, progress=False)
    cop = lsu_uq.run_sweep(copula_spec(spec), out, workers=2, progress=False)
    return como, cop


@pytest.mark.slow
def test_table73_with_the_estimated_dependence_mean_within_10_percent_and_std_moved_by_it_under_3_percent(
        table73_both):
    """Measured (GA set, uniform law, shape seed 7): one germ 43.23 +- 17.73 N; copula rho_S = 0.87
    43.48 +- 17.55 N (mean -6.8 %, std +27.2 % against the thesis's MC 46.63 +- 13.80 N; our Monte Carlo of
    2100 FMU runs on the copula: 43.30 +- 17.47 N).  The dependence at its estimate moves the std by -1.0 %: the
    std gap is not Sec. 7.3's rank-for-rank tie.  Sensitivity (Monte Carlo 300 each, README "Dependent random
    inputs"): rho_S = 0.5 15.18 N, 0.3 13.87 N, 0 11.91 N -- the aim needs rho_S <~ 0.55, where 5-13 % of the
    tires would have RRoc1H > RRoc (0.08 % at 0.87)."""
    como, cop = table73_both
    assert (cop["points"], cop["n_germs"], cop["backend"]) == (56, 3, "fmu")
    assert abs(cop["RFV_mean_N"] / THESIS_MC["RFV_mean_N"] - 1.0) < AIM["RFV_mean_N"]
    assert abs(cop["RFV_std_N"] / como["RFV_std_N"] - 1.0) < 0.03
    # RFV1H = k RRoc1H whatever the dependence (its marginal is kept): the two designs agree on it
    assert cop["RFV1H_std_N"] == pytest.approx(como["RFV1H_std_N"], rel=0.02)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="RFV std 17.55 N with the RRoc-RRoc1H dependence estimated from Table 7.2 "
                   "and the measurement (Gaussian copula, rho_S = 0.87), +27.2 % against the thesis's Monte Carlo "
                   "13.80 N (our Monte Carlo, 2100 FMU runs: 17.47 N): the dependence moves the std by -1 % from Sec. 7.3's "
                   "one germ; the aim needs rho_S <~ 0.55, which would give 5-13 % of tires a first harmonic above their "
                   "total run-out, against 0.08 % at the estimate (README, 'Dependent random inputs')")
def test_table73_with_the_estimated_dependence_std_within_15_percent(table73_both):
    _, cop = table73_both
    assert abs(cop["RFV_std_N"] / THESIS_MC["RFV_std_N"] - 1.0) < AIM["RFV_std_N"]


def test_cli_dependence_flag(tmp_path, capsys):
    """``tire-fmu sweep --dependence gaussian_copula``: the 56-point copula design (stand-in model), and a
    point count of the one-germ design refused with the copula's N + 1."""
    from pathlib import Path

    from tire_fmu.cli.main import main

    text = (Path(__file__).resolve().parents[2] / "scenarios" / "pcm_lsu.toml").read_text()
    (tmp_path / "stand_in.toml").write_text(text.replace('model = "lsu" ', 'model = "stand_in" '))
    argv = ["sweep", str(tmp_path / "stand_in.toml"), "--dependence", "gaussian_copula", "--workers", "0",
            "--no-progress", "--out", str(tmp_path / "out")]
    assert main([*argv, "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert (s["points"], s["n_germs"], s["dependence"]) == (56, 3, {"model": "gaussian_copula", "rank_correlation": 0.87})
    assert main([*argv, "--points", "21"]) == 2
    assert "PCM-Indep has exactly N + 1 = 56 points at order 5 with 3 germs; --points 21 given" in capsys.readouterr().err


def test_table73_study_with_the_copula_scales_the_designs(spec, tmp_path):
    """Sec. 7.4.2 sizes the designs in multiples of N + 1: with the copula's 56 terms the Table 7.3 study runs
    PCM-Indep 56, LHS 2 x 56 = 112 (the thesis's 42) and random 56 (its 21), on the stand-in."""
    assert lsu_uq.table73_designs(spec) == [("pcm-indep", 21), ("lhs", 21), ("lhs", 42), ("lhs", 84),
                                            ("random", 21), ("random", 42), ("random", 84), ("random", 126),
                                            ("mcs", 2100)]
    s = copula_spec(spec, model="stand_in")
    s["study"]["table73"] = {"random": [21], "lhs": [42], "pcm_indep": [21], "mcs": 2000}
    s["study"]["surrogate_samples"] = 4000
    assert lsu_uq.table73_designs(s, 56) == [("pcm-indep", 56), ("lhs", 112), ("random", 56), ("mcs", 2000)]
    t = lsu_uq.run_studies(s, tmp_path, ["table7.3"], workers=0, progress=False)["studies"]["table7.3"]
    assert t["model_runs"] == 56 + 112 + 56 + 2000
    # 2000 Monte Carlo samples: the s.e. of the mean is 0.5 %, of the std about 1.6 %
    assert abs(t["pcm_indep_vs_mcs"]["RFV_mean_rel_error"]) < 0.02
    assert abs(t["pcm_indep_vs_mcs"]["RFV_std_rel_error"]) < 0.06
