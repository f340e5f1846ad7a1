"""PCM fits (Eqs. 5.137-5.139): Ishigami closed forms, exact polynomial reproduction, LOO, hold-out, APIs."""

import concurrent.futures as cf
import json
from math import gamma as gamma_fn

import numpy as np
import pytest
from scipy import special

from tire_fmu import uq

REF = uq.ishigami_reference()
ISHIGAMI = uq.JointDistribution({"x1": uq.Uniform(-np.pi, np.pi), "x2": uq.Uniform(-np.pi, np.pi),
                                 "x3": uq.Uniform(-np.pi, np.pi)})


def _check_ishigami(pce):
    s, t = pce.sobol_first(), pce.sobol_total()
    assert pce.mean == pytest.approx(REF["mean"], rel=0.01)
    assert pce.variance == pytest.approx(REF["variance"], rel=0.01)
    assert s[0] == pytest.approx(REF["S1"], rel=0.01)
    assert s[1] == pytest.approx(REF["S2"], rel=0.01)
    assert s[2] == pytest.approx(REF["S3"], abs=0.01)
    assert t[0] == pytest.approx(REF["ST1"], rel=0.01)
    assert t[2] == pytest.approx(REF["ST3"], rel=0.01)
    assert pce.sobol_index(["x1", "x3"]) == pytest.approx(REF["S13"], rel=0.01)


def test_ishigami_tensor_p12():
    pce = uq.fit_pce(uq.ishigami, ISHIGAMI, 12, method="tensor", vectorized=True)
    assert pce.n_points == 13**3 and pce.n_terms == 455
    _check_ishigami(pce)
    # much tighter than the 1 % requirement on the Gauss-Legendre tensor grid
    assert pce.variance == pytest.approx(REF["variance"], rel=1e-5)
    assert pce.sobol_first()[0] == pytest.approx(REF["S1"], rel=1e-4)
    assert pce.loo_error() < 1e-7


def test_ishigami_lhs_p12_oversampled():
    pce = uq.fit_pce(uq.ishigami, ISHIGAMI, 12, method="lhs", n_points=3 * 455, seed=1, vectorized=True)
    _check_ishigami(pce)
    assert pce.is_oversampled and pce.validation_error() < 1e-5


def test_ishigami_random_p12_oversampled():
    pce = uq.fit_pce(uq.ishigami, ISHIGAMI, 12, method="random", n_points=3 * 455, seed=7, vectorized=True)
    _check_ishigami(pce)


def test_ishigami_pcm_indep_p12():
    pce = uq.fit_pce(uq.ishigami, ISHIGAMI, 12, method="pcm-indep", vectorized=True, n_holdout=500)
    assert pce.n_points == 455 and not pce.is_oversampled
    _check_ishigami(pce)
    assert np.isnan(pce.loo_error())
    assert pce.validation_error() < 1e-3  # hold-out set
    summary = json.loads(json.dumps(pce.summary()))
    assert summary["n_points"] == 455 and summary["mean"] == pytest.approx(pce.mean)


# ---------------------------------------------------------------- exact polynomial, four Askey germs
# Physical inputs and their independent (hand-written) germ maps
X1 = uq.Normal(2.0, 0.5)                # Hermite
X2 = uq.Uniform(1.0, 3.0)               # Legendre
X3 = uq.Gamma(3.0, 2.0)                 # Laguerre alpha = 2
X4 = uq.Beta(2.5, 4.0, -1.0, 2.0)       # Jacobi (alpha, beta) = (3, 1.5)
POLY_JOINT = uq.JointDistribution({"x1": X1, "x2": X2, "x3": X3, "x4": X4})
JA, JB = 3.0, 1.5


def _he(n, z):
    return {0: 1.0 + 0 * z, 1: z, 2: z**2 - 1, 3: z**3 - 3 * z}[n] / np.sqrt(gamma_fn(n + 1))


def _leg(n, z):
    return {0: 1.0 + 0 * z, 1: z, 2: 0.5 * (3 * z**2 - 1)}[n] * np.sqrt(2 * n + 1)


def _lag(n, z, a=2.0):
    raw = {0: 1.0 + 0 * z, 1: -z + a + 1, 2: 0.5 * z**2 - (a + 2) * z + 0.5 * (a + 1) * (a + 2)}[n]
    return raw / np.sqrt(gamma_fn(n + a + 1) / (gamma_fn(n + 1) * gamma_fn(a + 1)))


def _jac1(z):
    raw = 0.5 * (JA - JB + (JA + JB + 2) * z)  # Eq. (C.174)
    h2 = (JA + 1) * (JB + 1) / (JA + JB + 3)  # Eq. (C.176), n = 1
    return raw / np.sqrt(h2)


TRUE_COEF = {  # multi-index -> coefficient, total degree <= 3
    (0, 0, 0, 0): 1.5,
    (1, 0, 0, 0): -2.0,
    (0, 0, 0, 1): 0.75,
    (2, 1, 0, 0): 0.5,
    (0, 2, 1, 0): -1.25,
    (0, 0, 1, 1): 0.3,
    (1, 1, 0, 1): 2.0,
    (0, 0, 2, 0): 0.6,
    (3, 0, 0, 0): -0.4,
}


def poly_model(x):
    """Polynomial of total degree 3 in the physical inputs, shape (n, 4) -> (n,)."""
    x = np.atleast_2d(x)
    z1 = (x[:, 0] - 2.0) / 0.5
    z2 = x[:, 1] - 2.0
    z3 = x[:, 2] / 2.0
    z4 = 2.0 * (x[:, 3] + 1.0) / 3.0 - 1.0
    terms = {
        (0, 0, 0, 0): 1.0,
        (1, 0, 0, 0): _he(1, z1),
        (0, 0, 0, 1): _jac1(z4),
        (2, 1, 0, 0): _he(2, z1) * _leg(1, z2),
        (0, 2, 1, 0): _leg(2, z2) * _lag(1, z3),
        (0, 0, 1, 1): _lag(1, z3) * _jac1(z4),
        (1, 1, 0, 1): _he(1, z1) * _leg(1, z2) * _jac1(z4),
        (0, 0, 2, 0): _lag(2, z3),
        (3, 0, 0, 0): _he(3, z1),
    }
    return sum(TRUE_COEF[k] * v for k, v in terms.items())


@pytest.mark.parametrize("method,n_points", [("pcm-indep", None), ("tensor", None), ("lhs", 70), ("random", 105)])
def test_polynomial_reproduced_exactly(method, n_points):
    pce = uq.fit_pce(poly_model, POLY_JOINT, 3, method=method, n_points=n_points, seed=5, vectorized=True,
                     n_holdout=0)
    expect = np.zeros(pce.n_terms)
    for k, c in TRUE_COEF.items():
        row = np.flatnonzero(np.all(pce.multi_indices == k, axis=1))
        assert row.size == 1
        expect[row[0]] = c
    np.testing.assert_allclose(pce.coefficients[:, 0], expect, atol=1e-10)
    assert pce.mean == pytest.approx(1.5, abs=1e-10)
    assert pce.variance == pytest.approx(sum(c * c for c in TRUE_COEF.values()) - 1.5**2, abs=1e-9)
    # surrogate equals the model off the collocation points
    x = POLY_JOINT.sample(200, 99)
    np.testing.assert_allclose(pce.predict(x), poly_model(x), atol=1e-9)


def test_sobol_of_polynomial_closed_form():
    pce = uq.fit_pce(poly_model, POLY_JOINT, 3, method="pcm-indep", vectorized=True, n_holdout=0)
    c2 = {k: v * v for k, v in TRUE_COEF.items() if any(k)}
    var = sum(c2.values())
    first = [sum(v for k, v in c2.items() if k[i] > 0 and sum(1 for m in k if m) == 1) / var for i in range(4)]
    total = [sum(v for k, v in c2.items() if k[i] > 0) / var for i in range(4)]
    np.testing.assert_allclose(pce.sobol_first(), first, atol=1e-12)
    np.testing.assert_allclose(pce.sobol_total(), total, atol=1e-12)


# ---------------------------------------------------------------- validation errors
def test_loo_closed_form_equals_brute_force():
    joint = uq.JointDistribution([uq.Normal(0, 1), uq.Uniform(-1, 1)])
    model = lambda x: np.exp(0.3 * x[:, 0]) * np.cos(x[:, 1])
    pce = uq.fit_pce(model, joint, 4, method="lhs", n_points=40, seed=3, vectorized=True)
    z, y = pce.germ_points, pce.values[:, 0]
    errs = []
    for i in range(z.shape[0]):
        keep = np.arange(z.shape[0]) != i
        sub = uq.fit_pce_from_values(joint, 4, z[keep], y[keep])
        errs.append(y[i] - sub.predict_germ(z[i:i + 1])[0])
    brute = np.mean(np.square(errs)) / np.var(y)
    assert pce.loo_error() == pytest.approx(brute, rel=1e-8)
    assert pce.validation_error() == pce.loo_error()


def test_holdout_error_default_for_interpolating_fit():
    joint = uq.JointDistribution([uq.Normal(0, 1), uq.Uniform(-1, 1)])
    model = lambda x: np.exp(0.3 * x[:, 0]) * np.cos(x[:, 1])
    pce = uq.fit_pce(model, joint, 4, method="pcm-indep", vectorized=True, seed=11)
    assert pce.holdout_points.shape == (pce.n_terms, 2)  # default hold-out size N + 1
    zh, yh = pce.holdout_points, pce.holdout_values[:, 0]
    expect = np.mean((yh - pce.predict_germ(zh)) ** 2) / np.var(yh)
    assert pce.validation_error() == pytest.approx(expect, rel=1e-12)
    assert 0 < pce.validation_error() < 1e-3
    bare = uq.fit_pce_from_values(joint, 4, pce.germ_points, pce.values[:, 0])
    with pytest.raises(ValueError):
        bare.validation_error()


# ---------------------------------------------------------------- statistics from the expansion
def test_linear_gaussian_percentiles_and_pdf():
    joint = uq.JointDistribution([uq.Normal(1.0, 2.0), uq.Normal(-1.0, 0.5)])
    model = lambda x: 3.0 * x[:, 0] - 2.0 * x[:, 1]  # N(5, 37)
    pce = uq.fit_pce(model, joint, 1, method="pcm-indep", vectorized=True, n_holdout=0)
    sd = np.sqrt(37.0)
    assert pce.mean == pytest.approx(5.0, abs=1e-12) and pce.std == pytest.approx(sd, rel=1e-12)
    q = pce.percentiles([5, 50, 95], n_samples=200_000, seed=0)
    np.testing.assert_allclose(q, 5.0 + sd * np.array([-1.6448536, 0.0, 1.6448536]), atol=0.05)
    y, dens = pce.pdf(np.array([5.0 - sd, 5.0, 5.0 + sd]), n_samples=50_000, seed=1)
    exact = np.exp(-0.5 * np.array([1.0, 0.0, 1.0])) / (sd * np.sqrt(2 * np.pi))
    np.testing.assert_allclose(dens, exact, rtol=0.03)
    # same seed, bit-identical surrogate samples
    assert pce.sample(1000, 4).tobytes() == pce.sample(1000, 4).tobytes()


def test_multiple_outputs_and_low_level_api():
    joint = uq.JointDistribution({"a": uq.Normal(0, 1), "b": uq.Beta(2.0, 3.0, 0.0, 1.0), "c": uq.Gamma(2.0)})

    def model(x):  # one point -> 3 outputs
        return np.array([x[0] + x[1], x[0] * x[2], x[1] ** 2])

    design = uq.make_design(joint, 2, "lhs", n_points=30, seed=8)
    values = np.array([model(row) for row in design.physical_points])  # "evaluated elsewhere"
    low = uq.fit_pce_from_values(joint, 2, design.germ_points, values)
    high = uq.fit_pce(model, joint, 2, method="lhs", n_points=30, seed=8)
    assert low.coefficients.shape == (10, 3)
    np.testing.assert_array_equal(low.coefficients, high.coefficients)
    b = joint["b"]
    np.testing.assert_allclose(high.mean, [b.mean, 0.0, b.var + b.mean**2], atol=1e-12)
    np.testing.assert_allclose(high.std[1], np.sqrt(1.0 * (2.0 + 4.0)), rtol=1e-12)  # E[a^2 c^2] = 1 * E[c^2]
    assert high.sobol_first().shape == (3, 3) and high.percentiles([50], 1000, seed=0).shape == (1, 3)
    np.testing.assert_allclose(high.sobol_total()[:, 2], [0.0, 1.0, 0.0], atol=1e-12)


def test_fit_pce_deterministic_with_seed():
    f = lambda x: np.sin(x[:, 0]) * x[:, 1]
    joint = uq.JointDistribution([uq.Uniform(0, 2), uq.Normal(1, 0.3)])
    for method in ("random", "lhs"):
        a = uq.fit_pce(f, joint, 4, method=method, seed=17, vectorized=True)
        b = uq.fit_pce(f, joint, 4, method=method, seed=17, vectorized=True)
        assert a.coefficients.tobytes() == b.coefficients.tobytes()
        assert a.germ_points.tobytes() == uq.collocation_points(joint, 4, method, seed=17).tobytes()
    with pytest.raises(ValueError):
        uq.fit_pce(f, joint, 4, method="lhs", vectorized=True)


def test_map_fn_process_pool_and_dict_inputs():
    pts_model = uq.ishigami  # picklable per-point model: (3,) -> float
    with cf.ProcessPoolExecutor(max_workers=2) as ex:
        par = uq.fit_pce(pts_model, ISHIGAMI, 3, method="lhs", n_points=40, seed=2, map_fn=ex.map)
    seq = uq.fit_pce(uq.ishigami, ISHIGAMI, 3, method="lhs", n_points=40, seed=2, vectorized=True)
    np.testing.assert_allclose(par.coefficients, seq.coefficients, rtol=1e-12, atol=1e-12)
    named = uq.fit_pce(lambda d: uq.ishigami([d["x1"], d["x2"], d["x3"]]), ISHIGAMI, 3, method="lhs",
                       n_points=40, seed=2, as_dict=True)
    np.testing.assert_allclose(named.coefficients, seq.coefficients, rtol=1e-12, atol=1e-12)


def test_shared_germ_mapping_chapter_7():
    """Sec. 7.3: RRoc and RRoc1H driven by one germ; n = 2 sources, p = 5 -> 21 PCM-Indep points."""
    fz = uq.Beta.from_moments(3921.5, 86.856, 1.83, 1.14)
    rroc = uq.Beta.from_moments(0.3207, 0.0877, 2.99, 6.32)
    rroc1h = uq.Beta.from_moments(0.1788, 0.0870, 2.43, 3.44)
    sources = uq.JointDistribution({"Fz": fz, "RRoc": rroc})
    mapping = uq.InputMapping(sources, {"Fz": "Fz", "RRoc": "RRoc", "RRoc1H": ("RRoc", rroc1h)})
    seen = []

    def model(d):
        seen.append(d)
        return d["Fz"] / 1000.0 + d["RRoc"] + d["RRoc1H"]

    pce = uq.fit_pce(model, sources, 5, method="pcm-indep", mapping=mapping, as_dict=True, n_holdout=0)
    assert pce.n_points == 21 and len(seen) == 21 and set(seen[0]) == {"Fz", "RRoc", "RRoc1H"}
    # reference by 200-point Gauss-Jacobi quadrature on the shared germ: Fz is independent of the
    # comonotone pair (RRoc, RRoc1H), so var = var(Fz/1000) + var(RRoc + RRoc1H)
    g = rroc.germ
    zq, wq = special.roots_jacobi(200, g.alpha, g.beta)
    wq = wq / wq.sum()
    pair = rroc.from_germ(zq) + rroc1h.ppf(g.cdf(zq))
    m_pair = wq @ pair
    v_pair = wq @ (pair - m_pair) ** 2
    v_fz = (86.856 / 1000.0) ** 2
    assert m_pair == pytest.approx(0.3207 + 0.1788, abs=1e-12)
    assert pce.mean == pytest.approx(3.9215 + m_pair, abs=1e-4)
    assert pce.variance == pytest.approx(v_fz + v_pair, rel=2e-3)
    s = pce.sobol_indices()
    assert set(s["first"]) == {"Fz", "RRoc"}
    assert s["first"]["Fz"] == pytest.approx(v_fz / (v_fz + v_pair), abs=1e-3)
    assert s["total"]["RRoc"] == pytest.approx(v_pair / (v_fz + v_pair), abs=1e-3)
