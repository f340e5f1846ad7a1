"""Askey-scheme orthonormal polynomials and total-degree multi-indices (Eqs. 5.121, 5.133, App. C.1)."""

from math import comb, factorial

import numpy as np
import pytest
from scipy import integrate, special

from tire_fmu import uq

GERMS = [
    uq.HermiteGerm(),
    uq.LegendreGerm(),
    uq.JacobiGerm(3.0, 1.5),
    uq.JacobiGerm(-0.5, 0.7),
    uq.LaguerreGerm(0.0),
    uq.LaguerreGerm(2.0),
]


def _gauss_rule(germ, n):
    """Independent n-point Gauss rule for the germ's probability measure (weights sum to 1)."""
    if isinstance(germ, uq.HermiteGerm):
        x, w = special.roots_hermitenorm(n)
    elif isinstance(germ, uq.LegendreGerm):
        x, w = special.roots_legendre(n)
    elif isinstance(germ, uq.JacobiGerm):
        x, w = special.roots_jacobi(n, germ.alpha, germ.beta)
    else:
        x, w = special.roots_genlaguerre(n, germ.alpha)
    return x, w / w.sum()


@pytest.mark.parametrize("germ", GERMS, ids=lambda g: repr(g))
def test_orthonormal_gram_matrix_is_identity(germ):
    p = 10
    x, w = _gauss_rule(germ, 30)  # exact for degree <= 59
    psi = germ.orthonormal(x, p)
    gram = psi.T @ (w[:, None] * psi)
    np.testing.assert_allclose(gram, np.eye(p + 1), atol=1e-10)


@pytest.mark.parametrize("germ", GERMS, ids=lambda g: repr(g))
def test_orthonormality_against_pdf_quadrature(germ):
    """Integrate psi_m psi_n * pdf with scipy.integrate.quad (independent of the Gauss rules)."""
    lo, hi = germ.frozen.support()
    for m, n in [(0, 0), (1, 1), (2, 2), (3, 3), (1, 2), (0, 3), (2, 4)]:
        f = lambda z: germ.orthonormal([z], max(m, n))[0, m] * germ.orthonormal([z], max(m, n))[0, n] * germ.pdf(z)
        val, _ = integrate.quad(f, lo, hi, limit=200)
        assert val == pytest.approx(1.0 if m == n else 0.0, abs=1e-7)


def test_jacobi_norm_matches_eq_c176():
    """h_n^2 = (a+1)_n (b+1)_n / (n! (2n+a+b+1) (a+b+2)_(n-1)) (Eq. C.176), rising factorials."""
    for a, b in [(3.0, 1.5), (0.14, 0.83), (-0.5, 0.7), (5.32, 1.99)]:
        g = uq.JacobiGerm(a, b)
        for n in range(1, 9):
            rising = lambda x, k: special.poch(x, k)
            h2 = rising(a + 1, n) * rising(b + 1, n) / (factorial(n) * (2 * n + a + b + 1) * rising(a + b + 2, n - 1))
            assert g.norm_squared(n) == pytest.approx(h2, rel=1e-12)


def test_jacobi_first_polynomial_matches_eq_c174():
    a, b = 3.0, 1.5
    g = uq.JacobiGerm(a, b)
    z = np.linspace(-1, 1, 7)
    j1 = 0.5 * (a - b + (a + b + 2) * z)  # Eq. (C.174)
    np.testing.assert_allclose(g.orthonormal(z, 1)[:, 1], j1 / np.sqrt(g.norm_squared(1)), rtol=1e-14)


def test_legendre_is_jacobi_zero_zero():
    z = np.linspace(-1, 1, 11)
    np.testing.assert_allclose(uq.LegendreGerm().orthonormal(z, 6), uq.JacobiGerm(0, 0).orthonormal(z, 6), atol=1e-13)


def test_roots_are_zeros_of_order_k_polynomial():
    for g in GERMS:
        for k in (1, 2, 5, 9):
            r = g.roots(k)
            assert r.shape == (k,) and np.all(np.diff(r) > 0)
            np.testing.assert_allclose(g.orthonormal(r, k)[:, k], 0.0, atol=1e-9)


@pytest.mark.parametrize("n,p", [(1, 0), (1, 7), (2, 5), (3, 4), (4, 3), (5, 6)])
def test_total_degree_count_eq_5_133(n, p):
    mi = uq.total_degree_indices(n, p)
    assert mi.shape == (comb(n + p, p), n) == (uq.n_terms(n, p), n)
    assert len({tuple(r) for r in mi}) == mi.shape[0]  # unique
    deg = mi.sum(axis=1)
    assert deg.max() == p and np.all(np.diff(deg) >= 0)  # graded order


def test_graded_order_example():
    np.testing.assert_array_equal(
        uq.total_degree_indices(2, 2), [[0, 0], [1, 0], [0, 1], [2, 0], [1, 1], [0, 2]])


def test_design_matrix_is_product_of_1d_tables():
    germs = (uq.HermiteGerm(), uq.LaguerreGerm(1.0), uq.JacobiGerm(0.5, 2.0))
    basis = uq.OrthonormalBasis(germs, 4)
    rng = np.random.default_rng(3)
    z = np.column_stack([g.sample(13, rng) for g in germs])
    a = basis.design_matrix(z)
    k = next(i for i, m in enumerate(basis.multi_indices) if tuple(m) == (2, 1, 1))
    expect = germs[0].orthonormal(z[:, 0], 2)[:, 2] * germs[1].orthonormal(z[:, 1], 1)[:, 1] \
        * germs[2].orthonormal(z[:, 2], 1)[:, 1]
    np.testing.assert_allclose(a[:, k], expect, rtol=1e-13)
    np.testing.assert_array_equal(a[:, 0], 1.0)
