"""The Nataf transform / Gaussian copula (tire_fmu.uq.dependence): closed forms, sampling, chaospy as a second
route, the independent limit, determinism and the errors."""

import math

import numpy as np
import pytest
import scipy.stats

from tire_fmu import uq

# Table 7.2's RRoc and RRoc1H laws (mm): two skewed beta marginals on bounded supports
RROC = uq.Beta.from_moments(0.3207, 0.0877, 2.99, 6.32)
RROC1H = uq.Beta.from_moments(0.1788, 0.0870, 2.43, 3.44)


def test_gaussian_marginals_keep_the_pearson_correlation_exactly():
    # closed form (Liu & Der Kiureghian 1986): for normal marginals the Nataf equation is the identity
    a, b = uq.Normal(1.0, 2.0), uq.Normal(-3.0, 0.5)
    for rho in (-0.9, -0.3, 0.0, 0.45, 0.97):
        assert uq.pearson_from_normal(a, b, rho) == pytest.approx(rho, abs=1e-12)
        assert uq.normal_from_pearson(a, b, rho) == pytest.approx(rho, abs=1e-12)
    joint = uq.NatafJoint({"a": a, "b": b}, {("a", "b"): 0.6}, measure="pearson")
    assert joint.normal_correlation[0, 1] == pytest.approx(0.6, abs=1e-12)
    # a bivariate normal: the map is affine, x = mu + sigma L u
    u = np.random.default_rng(0).standard_normal((5, 2))
    expected = np.array([1.0, -3.0]) + np.array([2.0, 0.5]) * (u @ np.linalg.cholesky([[1, 0.6], [0.6, 1]]).T)
    assert np.allclose(joint.from_standard_normal(u), expected, rtol=0, atol=1e-12)
    # the closed form of the copula's Spearman rho and its inverse
    assert uq.spearman_from_normal(uq.normal_from_spearman(0.87)) == pytest.approx(0.87, abs=1e-15)
    assert uq.normal_from_kendall(0.5) == pytest.approx(math.sin(math.pi / 4), abs=1e-15)


@pytest.mark.parametrize("measure,target", [("spearman", 0.87), ("pearson", 0.80), ("kendall", 0.65)])
def test_monte_carlo_of_the_mapped_samples_reproduces_the_target(measure, target):
    """Beta marginals (Table 7.2): 200 000 Nataf samples have the target correlation within 4 standard errors,
    and the marginals of Table 7.2 are kept (Kolmogorov-Smirnov)."""
    joint = uq.NatafJoint({"RRoc": RROC, "RRoc1H": RROC1H}, {("RRoc", "RRoc1H"): target}, measure=measure)
    n = 200_000
    x = joint.sample(n, 11)
    if measure == "spearman":
        got = scipy.stats.spearmanr(x[:, 0], x[:, 1])[0]
        se = (1 - target ** 2) / math.sqrt(n - 3) * 1.06       # Fisher-z s.e. of Spearman (Fieller et al. 1957)
    elif measure == "pearson":
        got = np.corrcoef(x.T)[0, 1]
        se = (1 - target ** 2) / math.sqrt(n - 3) * 1.5        # non-normal samples: a generous factor on Fisher's
    else:
        got = scipy.stats.kendalltau(x[:20_000, 0], x[:20_000, 1])[0]
        se = math.sqrt(2 * (2 * 20_000 + 5) / (9 * 20_000 * 19_999))   # s.e. of tau under independence (upper bound)
    assert abs(got - target) < 4 * se, (got, target, se)
    for j, m in enumerate((RROC, RROC1H)):
        assert scipy.stats.kstest(x[:, j], m.frozen.cdf).pvalue > 1e-3
    # the model's own rank correlation
    assert joint.spearman[0, 1] == pytest.approx(uq.spearman_from_normal(joint.normal_correlation[0, 1]), abs=1e-15)


def test_chaospy_nataf_is_a_second_route():
    """chaospy.Nataf on the same marginals and copula correlation: its inverse Rosenblatt map of the germs'
    probabilities equals our map; its density equals ours."""
    chaospy = pytest.importorskip("chaospy")
    joint = uq.NatafJoint({"Fz": uq.Beta.from_moments(3921.5, 86.856, 1.83, 1.14), "RRoc": RROC, "RRoc1H": RROC1H},
                          {("RRoc", "RRoc1H"): 0.87})
    cp_marg = chaospy.J(*(chaospy.Beta(m.alpha, m.beta, lower=m.a, upper=m.b) for m in joint.marginals))
    cp = chaospy.Nataf(cp_marg, joint.normal_correlation)
    z = uq.lhs_points(joint, 200, 3)                       # germ points, as a design would give
    q = np.column_stack([g.cdf(z[:, j]) for j, g in enumerate(joint.germs)])
    ours = joint.from_germ(z)
    theirs = cp.inv(q.T).T
    # measured: map within 3.8e-15 relative; density within 4.0e-5 (chaospy differentiates its Rosenblatt map
    # numerically for the density, ours is the closed-form copula density times the marginal densities)
    assert np.allclose(ours, theirs, rtol=1e-12, atol=0)
    assert np.allclose(joint.pdf(ours), cp.pdf(ours.T), rtol=2e-4, atol=0)


def test_independent_limit_and_round_trip_and_determinism():
    fz = uq.Beta.from_moments(3921.5, 86.856, 1.83, 1.14)
    plain = uq.JointDistribution({"Fz": fz, "RRoc": RROC, "RRoc1H": RROC1H})
    none = uq.NatafJoint({"Fz": fz, "RRoc": RROC, "RRoc1H": RROC1H}, {})
    z = plain.sample_germ(1000, 5)
    assert np.array_equal(none.from_germ(z), plain.from_germ(z))        # R0 = I: bit for bit the independent map
    dep = uq.NatafJoint({"Fz": fz, "RRoc": RROC, "RRoc1H": RROC1H}, {("RRoc", "RRoc1H"): 0.87})
    x = dep.from_germ(z)
    assert np.array_equal(x[:, :2], plain.from_germ(z)[:, :2])          # F_z and the first of the pair: affine
    assert np.allclose(dep.to_germ(x), z, rtol=0, atol=1e-9)             # inverse map
    assert np.array_equal(dep.sample(500, 42), dep.sample(500, 42))       # same seed, bit-identical
    assert not np.array_equal(dep.sample(500, 42), dep.sample(500, 43))
    # the comonotone limit: rho_S -> 1 gives Sec. 7.3's one-germ mapping (InputMapping with a target law)
    near = uq.NatafJoint({"RRoc": RROC, "RRoc1H": RROC1H}, {("RRoc", "RRoc1H"): 1 - 1e-12}, measure="normal")
    como = uq.InputMapping(uq.JointDistribution({"RRoc": RROC}), {"RRoc": "RRoc", "RRoc1H": ("RRoc", RROC1H)})
    zz = np.column_stack([z[:, 1], z[:, 2]])
    assert np.allclose(near.from_germ(zz)[:, 1], como.to_array(zz[:, :1])[:, 1], rtol=0, atol=1e-5)
    # a PCE on the dependent inputs: the germs and bases are the independent ones
    assert dep.germs == plain.germs


def test_bad_correlations_are_refused_with_the_value():
    with pytest.raises(ValueError, match=r"off-diagonal correlations must lie in \(-1, 1\), got \[1.2, 1.2\]"):
        uq.NatafJoint({"a": RROC, "b": RROC1H}, {("a", "b"): 1.2})
    with pytest.raises(ValueError, match="correlation key .* must be a pair of input names"):
        uq.NatafJoint({"a": RROC, "b": RROC1H}, {("a", "c"): 0.5})
    with pytest.raises(ValueError, match="measure 'rank' must be one of normal, spearman, kendall, pearson"):
        uq.NatafJoint({"a": RROC, "b": RROC1H}, {("a", "b"): 0.5}, measure="rank")
    with pytest.raises(ValueError, match="not positive definite"):
        uq.NatafJoint({"a": RROC, "b": RROC1H, "c": RROC}, [[1, 0.9, -0.9], [0.9, 1, 0.9], [-0.9, 0.9, 1]],
                      measure="normal")
    # a Pearson correlation these skewed marginals cannot reach (Frechet bound of the Gaussian copula)
    with pytest.raises(ValueError, match=r"Pearson correlation -0.99 is not reachable .* in \[-0.9"):
        uq.normal_from_pearson(RROC, RROC1H, -0.99)
