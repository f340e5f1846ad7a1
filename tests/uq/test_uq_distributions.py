"""Distributions, germs, iso-probabilistic transforms, Table 7.2 beta supports, shared-germ mapping."""

import numpy as np
import pytest
from scipy import stats

from tire_fmu import uq

TABLE_7_2 = {  # mean, std, alpha, beta (Table 7.2)
    "Fz": (3921.5, 86.856, 1.83, 1.14),
    "RRoc": (0.3207, 0.0877, 2.99, 6.32),
    "RRoc1H": (0.1788, 0.0870, 2.43, 3.44),
}


@pytest.mark.parametrize("name", list(TABLE_7_2))
def test_beta_support_round_trip_table_7_2(name):
    mean, std, a_s, b_s = TABLE_7_2[name]
    d = uq.Beta.from_moments(mean, std, a_s, b_s)
    assert d.mean == pytest.approx(mean, rel=1e-12)
    assert d.std == pytest.approx(std, rel=1e-12)
    # and against scipy's four-parameter beta with the same support
    ref = stats.beta(a_s, b_s, loc=d.a, scale=d.b - d.a)
    assert ref.mean() == pytest.approx(mean, rel=1e-12) and ref.std() == pytest.approx(std, rel=1e-12)


def test_beta_support_values_table_7_2():
    a, b = uq.beta_support_from_moments(*TABLE_7_2["Fz"])
    assert (a, b) == pytest.approx((3702.2356, 4058.0910), abs=1e-3)
    a, b = uq.beta_support_from_moments(*TABLE_7_2["RRoc"])
    assert (a, b) == pytest.approx((0.127011, 0.730104), abs=1e-6)
    a, b = uq.beta_support_from_moments(*TABLE_7_2["RRoc1H"])
    assert a < 0.0 and a == pytest.approx(-0.012856, abs=1e-6)  # documented gap: support below zero


def test_beta_closed_form_random_support():
    rng = np.random.default_rng(0)
    for _ in range(20):
        alpha, beta = rng.uniform(0.3, 8.0, 2)
        a = rng.uniform(-5, 5)
        b = a + rng.uniform(0.1, 10)
        d = uq.Beta(alpha, beta, a, b)
        assert uq.beta_support_from_moments(d.mean, d.std, alpha, beta) == pytest.approx((a, b), rel=1e-11, abs=1e-11)


DISTS = [
    (uq.Normal(2.0, 0.5), "hermite"),
    (uq.Uniform(1.0, 3.0), "legendre"),
    (uq.Beta(2.5, 4.0, -1.0, 2.0), "jacobi"),
    (uq.Gamma(3.0, 2.0, 0.5), "laguerre"),
    (uq.GenericDistribution(stats.lognorm(0.3, scale=2.0)), "hermite"),
]


@pytest.mark.parametrize("dist,family", DISTS, ids=lambda d: repr(d))
def test_isoprobabilistic_transform(dist, family):
    assert dist.germ.family == family
    u = np.linspace(0.001, 0.999, 41)
    z = dist.germ.ppf(u)
    # T(z) maps germ quantiles onto physical quantiles
    np.testing.assert_allclose(dist.from_germ(z), dist.frozen.ppf(u), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(dist.to_germ(dist.from_germ(z)), z, rtol=1e-9, atol=1e-9)
    # pdf consistent with scipy
    x = dist.frozen.ppf(u)
    np.testing.assert_allclose(dist.pdf(x), dist.frozen.pdf(x), rtol=1e-14)


def test_beta_germ_parameters_swap():
    d = uq.Beta(2.5, 4.0, -1.0, 2.0)
    assert (d.germ.alpha, d.germ.beta) == (3.0, 1.5)  # (beta - 1, alpha - 1), Eq. (C.171)
    x = np.linspace(-0.9, 1.9, 9)
    # density change of variables x = a + (b-a)(1+z)/2
    np.testing.assert_allclose(d.pdf(x), d.germ.pdf(d.to_germ(x)) * 2.0 / 3.0, rtol=1e-12)


def test_gamma_germ_is_laguerre_shape_minus_one():
    d = uq.Gamma(3.0, 2.0)
    assert d.germ.alpha == 2.0
    g = uq.Gamma.from_moments(6.0, np.sqrt(12.0))
    assert (g.shape, g.scale) == pytest.approx((3.0, 2.0))


@pytest.mark.parametrize("dist,family", DISTS, ids=lambda d: repr(d))
def test_sampling_deterministic(dist, family):
    a = dist.sample(1000, 123)
    b = dist.sample(1000, 123)
    c = dist.sample(1000, 124)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.array_equal(dist.sample(10, np.random.SeedSequence(5)), dist.sample(10, 5))


def test_seed_required():
    with pytest.raises(ValueError):
        uq.Normal(0, 1).sample(10, None)


def test_joint_sample_and_transforms():
    joint = uq.JointDistribution({"a": uq.Normal(1, 2), "b": uq.Uniform(0, 1), "c": uq.Gamma(2.0)})
    x = joint.sample(50_000, 7)
    assert x.shape == (50_000, 3)
    assert np.array_equal(x, joint.sample(50_000, 7))
    np.testing.assert_allclose(x.mean(axis=0), [1.0, 0.5, 2.0], atol=0.04)
    np.testing.assert_allclose(joint.to_germ(joint.from_germ(joint.sample_germ(5, 1))), joint.sample_germ(5, 1), atol=1e-12)
    np.testing.assert_allclose(joint.germ_mean, [0.0, 0.0, 2.0])
    pt = np.array([[1.0, 0.5, 2.0]])
    assert joint.pdf(pt)[0] == pytest.approx(stats.norm(1, 2).pdf(1.0) * 1.0 * stats.gamma(2.0).pdf(2.0))


def test_input_mapping_shared_germ_sec_7_3():
    fz = uq.Beta.from_moments(*TABLE_7_2["Fz"])
    rroc = uq.Beta.from_moments(*TABLE_7_2["RRoc"])
    rroc1h = uq.Beta.from_moments(*TABLE_7_2["RRoc1H"])
    sources = uq.JointDistribution({"Fz": fz, "RRoc": rroc})
    mapping = uq.InputMapping(sources, {"Fz": "Fz", "RRoc": "RRoc", "RRoc1H": ("RRoc", rroc1h),
                                        "twice": ("Fz", lambda z: 2.0 * fz.from_germ(z))})
    assert mapping.names == ("Fz", "RRoc", "RRoc1H", "twice")
    z = sources.sample_germ(200_000, 11)
    x = mapping.to_array(z)
    assert x.shape == (200_000, 4)
    np.testing.assert_allclose(x[:, 0], fz.from_germ(z[:, 0]))
    np.testing.assert_allclose(x[:, 3], 2 * x[:, 0])
    # RRoc1H is a monotone function of the RRoc germ (one random source) ...
    assert stats.spearmanr(x[:, 1], x[:, 2]).statistic == pytest.approx(1.0, abs=1e-12)
    # ... with the RRoc1H marginal of Table 7.2 (Monte Carlo tolerance ~ 4 standard errors)
    assert x[:, 2].mean() == pytest.approx(0.1788, abs=4 * 0.087 / np.sqrt(2e5))
    assert x[:, 2].std() == pytest.approx(0.0870, rel=0.01)
    assert stats.kstest(x[:, 2], rroc1h.frozen.cdf).pvalue > 0.01
    d = mapping.to_dicts(z[:2])
    assert list(d[0]) == list(mapping.names) and d[1]["RRoc1H"] == x[1, 2]
