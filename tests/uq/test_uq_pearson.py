"""Pearson system (Sec. 7.2, App. C.2): coefficients, kappa criterion, classification, Type I fit, plot."""

import numpy as np
import pytest
from scipy import stats

from tire_fmu import uq


def _exact(dist):
    s, k = dist.stats(moments="sk")
    return float(s) ** 2, float(k) + 3.0


def test_coefficients_match_scipy():
    x = stats.gamma(3.0).rvs(size=5000, random_state=np.random.default_rng(0))
    b1, b2 = uq.pearson_coefficients(x)
    assert b1 == pytest.approx(stats.skew(x) ** 2, rel=1e-12)
    assert b2 == pytest.approx(stats.kurtosis(x, fisher=False), rel=1e-12)


def test_kappa_equals_discriminant_of_eq_7_143():
    """kappa = b1^2 / (4 b0 b2) with the coefficients of Eq. (7.143)."""
    for skew, b2 in [(0.6, 2.9), (1.2, 6.0), (-0.8, 3.5), (1.5, 9.0)]:
        a, b0, b1, bb2 = uq.pearson_ode_coefficients(1.0, skew, b2)
        assert a == b1
        assert uq.pearson_kappa(skew**2, b2) == pytest.approx(b1**2 / (4 * b0 * bb2), rel=1e-12)


def test_pearson_ode_normal_case():
    a, b0, b1, b2 = uq.pearson_ode_coefficients(1.0, 0.0, 3.0)
    assert (a, b0, b1, b2) == pytest.approx((0.0, 1.0, 0.0, 0.0))  # df/dz = -z f (sign-corrected 7.142)


@pytest.mark.parametrize("dist,expect", [
    (stats.norm(), "0"),
    (stats.beta(2.0, 5.0), "I"),
    (stats.uniform(), "II"),
    (stats.gamma(2.0), "III"),
    (stats.invgamma(6.0), "V"),
    (stats.betaprime(5.0, 20.0), "VI"),
    (stats.t(10.0), "VII"),
])
def test_exact_moment_points(dist, expect):
    b1, b2 = _exact(dist)
    assert uq.pearson_type(b1, b2, tol_beta1=1e-12, tol_beta2=1e-9, tol_line=1e-9, tol_kappa=1e-9) == expect


def test_type_iv_point_and_impossible_region():
    assert uq.pearson_kappa(0.5, 6.0) == pytest.approx(0.1)
    assert uq.pearson_type(0.5, 6.0) == "IV"
    with pytest.raises(ValueError):
        uq.pearson_type(1.0, 1.9)  # beta2 < beta1 + 1


@pytest.mark.parametrize("dist,expect", [
    (stats.norm(3.0, 2.0), "0"),
    (stats.beta(2.0, 5.0, loc=1.0, scale=3.0), "I"),
    (stats.gamma(4.0, scale=2.0), "III"),
    (stats.t(10.0), "VII"),
    (stats.uniform(-1.0, 2.0), "II"),
])
@pytest.mark.parametrize("seed", [1, 2])
def test_classify_large_seeded_samples(dist, expect, seed):
    x = dist.rvs(size=100_000, random_state=np.random.default_rng(seed))
    c = uq.classify_pearson(x, n_sigma=3.0, n_boot=200, seed=0)
    assert c.type == expect, (c.type, c.beta1, c.beta2, c.tolerances)
    assert c.description == uq.PEARSON_TYPES[expect]
    # same bootstrap seed -> identical result
    assert uq.classify_pearson(x, n_boot=50, seed=4) == uq.classify_pearson(x, n_boot=50, seed=4)


def test_region_only_classification_beta_sample():
    """n_sigma = 0: only region types (the thesis' Sec. 7.2 usage) -- a beta sample is Type I."""
    x = stats.beta(2.99, 6.32).rvs(size=200, random_state=np.random.default_rng(3))
    assert uq.classify_pearson(x, n_sigma=0.0, n_boot=20, seed=0).type == "I"


def test_type1_parameters_from_exact_moments():
    for alpha, beta, a, b in [(2.0, 5.0, 1.0, 4.0), (1.83, 1.14, 3702.2, 4058.1), (6.0, 2.5, -1.0, 0.5)]:
        d = uq.Beta(alpha, beta, a, b)
        s, k = d.frozen.stats(moments="sk")
        got = uq.pearson_type1_parameters(d.mean, d.std, float(s), float(k) + 3.0)
        assert got == pytest.approx((alpha, beta, a, b), rel=1e-9)


def test_fit_type1_from_sample():
    true = uq.Beta(2.5, 4.0, 1.0, 3.0)
    x = true.sample(400_000, 21)
    fit = uq.fit_pearson_type1(x)
    assert fit.alpha == pytest.approx(2.5, rel=0.05)
    assert fit.beta == pytest.approx(4.0, rel=0.05)
    assert fit.a == pytest.approx(1.0, abs=0.02 * 2.0)
    assert fit.b == pytest.approx(3.0, abs=0.02 * 2.0)
    assert fit.mean == pytest.approx(x.mean(), rel=1e-12) and fit.std == pytest.approx(x.std(), rel=1e-12)
    with pytest.raises(ValueError):  # lognormal(0.5): beta2 = 8.9 > 1.5 beta1 + 3 = 7.6, not Type I
        uq.fit_pearson_type1(stats.lognorm(0.5).rvs(size=100_000, random_state=np.random.default_rng(0)))


def test_plot_pearson_diagram(tmp_path):
    pts = {"beta": _exact(stats.beta(2.0, 5.0)), "gamma": _exact(stats.gamma(2.0)),
           "sample": uq.sample_moments(stats.norm().rvs(size=1000, random_state=np.random.default_rng(0)))}
    out = uq.plot_pearson_diagram(pts, tmp_path / "sub" / "pearson.png")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
