"""Dependent random inputs: the Nataf transform (Gaussian copula) from independent germs to correlated inputs.

The gPC machinery (:mod:`.polynomials`, :mod:`.collocation`, :mod:`.pce`) needs *independent* germs.  Dependent
physical inputs ``x`` with marginals ``F_j`` and a Gaussian copula of correlation ``R0`` are reached from
independent germs ``xi`` (each marginal's own Askey germ) by the Nataf transform (Liu & Der Kiureghian 1986,
"Multivariate distribution models with prescribed marginals and covariances", Prob. Eng. Mech. 1(2) 105-112;
Lebrun & Dutfoy 2009, "An innovating analysis of the Nataf transformation from the copula viewpoint", Prob.
Eng. Mech. 24 312-320), written here as the lower-triangular (Rosenblatt-ordered) map

    u_j = Phi^-1(F_gj(xi_j))           independent standard normals (F_gj: CDF of germ j)
    z   = L u,    L L^T = R0           correlated standard normals (Cholesky factor)
    x_j = F_j^-1(Phi(z_j))             the physical inputs, marginals exactly F_j

so the collocation points stay in the independent germ space and the map is applied before the model is
called (Sec. 5.3.1's "collocation points in the zeta-space, transformed to the X-space").  A row of ``L`` with
no off-diagonal entry (an input independent of those before it) reduces to the marginal's own iso-probabilistic
transform, which is affine for the Askey pairs: ``R0 = I`` gives back :class:`~.distributions.JointDistribution`
bit for bit.

The copula's correlation can be given as

* ``"normal"``: ``R0`` itself;
* ``"spearman"``: rank correlations, ``R0 = 2 sin(pi rho_S / 6)`` (closed form for the Gaussian copula, Kruskal
  1958, "Ordinal measures of association", JASA 53 814-861; invariant under the monotone marginal maps);
* ``"kendall"``: ``R0 = sin(pi tau / 2)`` (same reference);
* ``"pearson"``: the correlation of the physical inputs; ``R0`` solves the Nataf integral equation
  ``rho_x = E[(x_1 - mu_1)(x_2 - mu_2)] / (sigma_1 sigma_2)`` pair by pair (2-D Gauss-Hermite quadrature and
  :func:`scipy.optimize.brentq`), which for Gaussian marginals is the identity ``R0 = rho_x``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.polynomial.hermite_e import hermegauss
from scipy import linalg, optimize, stats

from .distributions import Distribution, JointDistribution

__all__ = ["NatafJoint", "CORRELATION_MEASURES", "normal_from_spearman", "spearman_from_normal",
           "normal_from_kendall", "pearson_from_normal", "normal_from_pearson"]

CORRELATION_MEASURES = ("normal", "spearman", "kendall", "pearson")
_QUAD_NODES = 40   # Gauss-Hermite nodes per axis of the Nataf integral (outermost node 8.1: Phi = 2.7e-16, inside
#                    the range where scipy's beta quantiles converge; 40^2 evaluations per correlation)


def normal_from_spearman(rho_s):
    """Gaussian-copula correlation of a Spearman rank correlation: ``2 sin(pi rho_S / 6)`` (array-like)."""
    return 2.0 * np.sin(np.pi * np.asarray(rho_s, dtype=float) / 6.0)


def spearman_from_normal(rho):
    """Spearman rank correlation of a Gaussian copula of correlation ``rho``: ``(6 / pi) arcsin(rho / 2)``."""
    return 6.0 / np.pi * np.arcsin(np.asarray(rho, dtype=float) / 2.0)


def normal_from_kendall(tau):
    """Gaussian-copula correlation of a Kendall tau: ``sin(pi tau / 2)`` (array-like)."""
    return np.sin(np.pi * np.asarray(tau, dtype=float) / 2.0)


def _ppf_of_normal(dist: Distribution, z: np.ndarray) -> np.ndarray:
    """``F^-1(Phi(z))`` with the upper half through the survival functions (accurate in both tails)."""
    z = np.asarray(z, dtype=float)
    out = np.empty_like(z)
    low = z <= 0.0
    out[low] = dist.ppf(stats.norm.cdf(z[low]))
    out[~low] = dist.isf(stats.norm.sf(z[~low]))
    return out


def _normal_of_cdf(cdf: np.ndarray, sf: np.ndarray) -> np.ndarray:
    """``Phi^-1`` of a probability given as (cdf, sf), taking the smaller one (accurate in both tails)."""
    return np.where(cdf <= sf, stats.norm.ppf(cdf), stats.norm.isf(sf))


def pearson_from_normal(m1: Distribution, m2: Distribution, rho0: float) -> float:
    """Pearson correlation of ``x_i = F_i^-1(Phi(z_i))`` when ``(z_1, z_2)`` is bivariate normal with ``rho0``.

    Args:
        m1, m2: the marginals.
        rho0: normal-space correlation in [-1, 1].

    Returns:
        the physical correlation (dimensionless), by a 40 x 40-node Gauss-Hermite rule.
    """
    t, w = hermegauss(_QUAD_NODES)
    w = w / np.sqrt(2.0 * np.pi)
    z1, z2 = np.meshgrid(t, t, indexing="ij")
    x1 = _ppf_of_normal(m1, z1)
    x2 = _ppf_of_normal(m2, rho0 * z1 + np.sqrt(max(0.0, 1.0 - rho0 ** 2)) * z2)
    ww = np.outer(w, w)
    mu1, mu2 = np.sum(ww * x1), np.sum(ww * x2)
    cov = np.sum(ww * (x1 - mu1) * (x2 - mu2))
    s1 = np.sqrt(np.sum(ww * (x1 - mu1) ** 2))
    s2 = np.sqrt(np.sum(ww * (x2 - mu2) ** 2))
    return float(cov / (s1 * s2))


def normal_from_pearson(m1: Distribution, m2: Distribution, rho_x: float) -> float:
    """Solve the Nataf integral equation: the normal-space correlation giving the physical correlation ``rho_x``.

    Raises:
        ValueError: ``rho_x`` outside the range these marginals can reach (the Frechet bounds of the Gaussian
            copula, ``pearson_from_normal`` at -1 and +1), naming the value and the range.
    """
    lo, hi = pearson_from_normal(m1, m2, -1.0), pearson_from_normal(m1, m2, 1.0)
    if not lo <= rho_x <= hi:
        raise ValueError(f"Pearson correlation {rho_x!r} is not reachable with these marginals by a Gaussian "
                         f"copula: it must lie in [{lo:.6g}, {hi:.6g}]")
    if rho_x in (lo, hi):
        return -1.0 if rho_x == lo else 1.0
    return float(optimize.brentq(lambda r: pearson_from_normal(m1, m2, r) - rho_x, -1.0, 1.0, xtol=1e-14))


def _matrix(correlation, names: Sequence[str]) -> np.ndarray:
    """A full symmetric matrix from an array or a ``{(name_i, name_j): value}`` mapping (unit diagonal)."""
    d = len(names)
    if isinstance(correlation, Mapping):
        c = np.eye(d)
        for pair, value in correlation.items():
            if not (isinstance(pair, tuple) and len(pair) == 2) or any(p not in names for p in pair):
                raise ValueError(f"correlation key {pair!r} must be a pair of input names among {list(names)}")
            i, j = names.index(pair[0]), names.index(pair[1])
            if i == j:
                raise ValueError(f"correlation key {pair!r}: an input's correlation with itself is 1")
            c[i, j] = c[j, i] = float(value)
        return c
    c = np.array(correlation, dtype=float)
    if c.shape != (d, d):
        raise ValueError(f"correlation matrix must have shape ({d}, {d}), got {c.shape}")
    if not np.allclose(c, c.T, rtol=0.0, atol=1e-12) or not np.allclose(np.diag(c), 1.0, rtol=0.0, atol=1e-12):
        raise ValueError("correlation matrix must be symmetric with a unit diagonal")
    return c


class NatafJoint(JointDistribution):
    """Dependent inputs: marginals joined by a Gaussian copula, reached from independent germs (module docstring).

    The germs (:attr:`germs`, :meth:`sample_germ`, :meth:`germ_logpdf`) stay those of the independent marginals,
    so designs and expansions work unchanged in the germ space; :meth:`from_germ` / :meth:`to_germ` apply the
    Nataf map, and :meth:`pdf` is the copula density times the marginal densities.

    Parameters
    ----------
    marginals : mapping name -> Distribution
        The inputs' marginal laws, in order (the Cholesky order: input j depends on inputs 0..j-1).
    correlation : array (d, d) or mapping {(name_i, name_j): value}
        The dependence, in the measure ``measure`` (unlisted pairs: 0).
    measure : str
        One of :data:`CORRELATION_MEASURES` (default ``"spearman"``).

    Attributes
    ----------
    normal_correlation : numpy.ndarray, shape (d, d)
        ``R0``, the correlation of the Gaussian copula.
    cholesky : numpy.ndarray, shape (d, d)
        Lower-triangular ``L`` with ``L L^T = R0``.
    """

    def __init__(self, marginals: Mapping[str, Distribution], correlation, *, measure: str = "spearman"):
        super().__init__(marginals)
        if measure not in CORRELATION_MEASURES:
            raise ValueError(f"correlation measure {measure!r} must be one of {', '.join(CORRELATION_MEASURES)}")
        c = _matrix(correlation, self.names)
        off = c[~np.eye(self.n_dim, dtype=bool)]
        if np.any(np.abs(off) >= 1.0):
            raise ValueError(f"off-diagonal correlations must lie in (-1, 1), got {off[np.abs(off) >= 1.0].tolist()}")
        self.measure, self.correlation = measure, c
        self.normal_correlation = self._normal_correlation(c, measure)
        try:
            self.cholesky = np.linalg.cholesky(self.normal_correlation)
        except np.linalg.LinAlgError:
            w = np.linalg.eigvalsh(self.normal_correlation)
            raise ValueError(f"the copula correlation matrix is not positive definite (smallest eigenvalue "
                             f"{w.min():.3g}): {self.normal_correlation.tolist()}") from None
        strict = np.tril(self.cholesky, -1)
        self._independent = ~np.any(strict != 0.0, axis=1)

    def _normal_correlation(self, c: np.ndarray, measure: str) -> np.ndarray:
        if measure == "normal":
            return c.copy()
        if measure == "spearman":
            r = normal_from_spearman(c)
        elif measure == "kendall":
            r = normal_from_kendall(c)
        else:
            r = np.eye(self.n_dim)
            for i in range(self.n_dim):
                for j in range(i):
                    if c[i, j] != 0.0:
                        r[i, j] = r[j, i] = normal_from_pearson(self.marginals[i], self.marginals[j], c[i, j])
        np.fill_diagonal(r, 1.0)
        return r

    @property
    def spearman(self) -> np.ndarray:
        """Rank correlation matrix of the inputs, ``(6 / pi) arcsin(R0 / 2)``, shape (d, d)."""
        s = spearman_from_normal(self.normal_correlation)
        np.fill_diagonal(s, 1.0)
        return s

    # ---- the map ----------------------------------------------------------------------------------------------
    def germ_to_standard_normal(self, z) -> np.ndarray:
        """Independent standard normals ``u_j = Phi^-1(F_gj(xi_j))`` of germ points, shape (n, d) -> (n, d)."""
        z = self._check(z, "z")
        return np.column_stack([_normal_of_cdf(g.cdf(z[:, j]), g.sf(z[:, j])) for j, g in enumerate(self.germs)])

    def from_standard_normal(self, u) -> np.ndarray:
        """Physical points of independent standard normals ``u`` (n, d): ``x_j = F_j^-1(Phi((L u)_j))``."""
        u = self._check(u, "u")
        zc = u @ self.cholesky.T
        return np.column_stack([_ppf_of_normal(m, zc[:, j]) for j, m in enumerate(self.marginals)])

    def to_standard_normal(self, x) -> np.ndarray:
        """Inverse of :meth:`from_standard_normal`: physical points (n, d) -> independent standard normals."""
        x = self._check(x, "x")
        zc = np.column_stack([_normal_of_cdf(m.cdf(x[:, j]), m.frozen.sf(x[:, j]))
                              for j, m in enumerate(self.marginals)])
        return linalg.solve_triangular(self.cholesky, zc.T, lower=True).T

    def from_germ(self, z) -> np.ndarray:
        """Physical points of independent germ points, shape (n, d) -> (n, d) (the Nataf map).

        Inputs independent of those before them (a unit row of ``L``) use their marginal's own transform.
        """
        z = self._check(z, "z")
        if np.all(self._independent):
            return super().from_germ(z)
        x = self.from_standard_normal(self.germ_to_standard_normal(z))
        for j in np.flatnonzero(self._independent):
            x[:, j] = self.marginals[j].from_germ(z[:, j])
        return x

    def to_germ(self, x) -> np.ndarray:
        """Germ points of physical points, shape (n, d) -> (n, d) (inverse Nataf map)."""
        x = self._check(x, "x")
        if np.all(self._independent):
            return super().to_germ(x)
        u = self.to_standard_normal(x)
        cols = []
        for j, g in enumerate(self.germs):
            if self._independent[j]:
                cols.append(self.marginals[j].to_germ(x[:, j]))
            else:
                col = np.where(u[:, j] <= 0.0, g.ppf(stats.norm.cdf(u[:, j])), g.isf(stats.norm.sf(u[:, j])))
                cols.append(col)
        return np.column_stack(cols)

    def pdf(self, x) -> np.ndarray:
        """Joint density: Gaussian copula density times the marginal densities, (n, d) -> (n,)."""
        x = self._check(x, "x")
        zc = np.column_stack([_normal_of_cdf(m.cdf(x[:, j]), m.frozen.sf(x[:, j]))
                              for j, m in enumerate(self.marginals)])
        r_inv = np.linalg.inv(self.normal_correlation)
        quad = np.einsum("ni,ij,nj->n", zc, r_inv - np.eye(self.n_dim), zc)
        copula = np.exp(-0.5 * quad) / np.sqrt(np.linalg.det(self.normal_correlation))
        return copula * super().pdf(x)

    def __repr__(self) -> str:
        inner = ", ".join(f"{n!r}: {m!r}" for n, m in zip(self.names, self.marginals))
        return f"NatafJoint({{{inner}}}, {self.measure}={self.correlation.tolist()})"
