"""Multivariate orthonormal gPC bases: total-degree multi-indices and design matrices.

The p-order gPC expansion of Eq. (5.135) in ``n`` independent germs uses the products

    Phi_k(z) = prod_j psi^(j)_{alpha_kj}(z_j),    |alpha_k| = sum_j alpha_kj <= p,

of the orthonormal 1-D polynomials of each germ (:mod:`tire_fmu.uq.germs`); there are
``N + 1 = (n + p)! / (n! p!)`` of them (Eq. 5.133 / 5.140).  Multi-indices are in *graded* order:
by total degree, and within one degree in decreasing lexicographic order, e.g. for n = 2, p = 2:
(0,0), (1,0), (0,1), (2,0), (1,1), (0,2).  Row ``i`` of the design matrix is
``[Phi_0(z_i), ..., Phi_N(z_i)]`` -- the matrix A of Eqs. (5.137)-(5.138).
"""

from __future__ import annotations

from collections.abc import Sequence
from math import comb

import numpy as np

from .germs import Germ

__all__ = ["n_terms", "total_degree_indices", "OrthonormalBasis"]


def n_terms(n_dim: int, order: int) -> int:
    """Number of terms N + 1 = (n + p)! / (n! p!) of a total-degree expansion (Eq. 5.133).

    Parameters
    ----------
    n_dim : int
        Number of germs ``n``.
    order : int
        Total degree ``p``.

    Returns
    -------
    int
    """
    return comb(int(n_dim) + int(order), int(order))


def _compositions(total: int, n: int):
    """All ``n``-tuples of non-negative ints summing to ``total``, decreasing lexicographic order."""
    if n == 1:
        yield (total,)
        return
    for first in range(total, -1, -1):
        for rest in _compositions(total - first, n - 1):
            yield (first,) + rest


def total_degree_indices(n_dim: int, order: int) -> np.ndarray:
    """Total-degree multi-indices in graded order.

    Parameters
    ----------
    n_dim : int
        Number of germs ``n >= 1``.
    order : int
        Total degree ``p >= 0``.

    Returns
    -------
    numpy.ndarray of int, shape (N + 1, n_dim)
        Row ``k`` is the multi-index alpha_k; rows sorted by total degree, then decreasing lex order.
    """
    if n_dim < 1 or order < 0:
        raise ValueError("need n_dim >= 1 and order >= 0")
    rows = [c for d in range(order + 1) for c in _compositions(d, n_dim)]
    out = np.array(rows, dtype=int).reshape(-1, n_dim)
    assert out.shape[0] == n_terms(n_dim, order)
    return out


class OrthonormalBasis:
    """Tensor-product orthonormal polynomial basis on a vector of independent germs.

    Parameters
    ----------
    germs : sequence of Germ
        One germ per dimension.
    order : int
        Total degree ``p``.
    multi_indices : array_like of int, shape (n_terms, n_dim), optional
        Custom index set (default :func:`total_degree_indices`); must contain the zero index first.

    Attributes
    ----------
    germs : tuple of Germ
    order : int
    multi_indices : numpy.ndarray, shape (n_terms, n_dim)
    n_terms : int
        N + 1.
    n_dim : int
    """

    def __init__(self, germs: Sequence[Germ], order: int, multi_indices=None):
        self.germs = tuple(germs)
        self.n_dim = len(self.germs)
        self.order = int(order)
        if multi_indices is None:
            multi_indices = total_degree_indices(self.n_dim, self.order)
        mi = np.asarray(multi_indices, dtype=int)
        if mi.ndim != 2 or mi.shape[1] != self.n_dim:
            raise ValueError("multi_indices must have shape (n_terms, n_dim)")
        if np.any(mi[0] != 0):
            raise ValueError("the first multi-index must be the constant term (0, ..., 0)")
        self.multi_indices = mi
        self.n_terms = mi.shape[0]
        self._max_deg = mi.max(axis=0)

    def design_matrix(self, z) -> np.ndarray:
        """Evaluate all basis functions at germ points: the matrix A of Eq. (5.137).

        Parameters
        ----------
        z : array_like, shape (n_points, n_dim)
            Germ points (dimensionless).

        Returns
        -------
        numpy.ndarray, shape (n_points, n_terms)
            ``A[i, k] = Phi_k(z_i)``.
        """
        z = np.asarray(z, dtype=float)
        if z.ndim == 1:
            z = z.reshape(-1, self.n_dim)
        if z.shape[1] != self.n_dim:
            raise ValueError(f"z must have {self.n_dim} columns, got shape {z.shape}")
        a = np.ones((z.shape[0], self.n_terms))
        for j, g in enumerate(self.germs):
            table = g.orthonormal(z[:, j], int(self._max_deg[j]))  # (n_points, p_j + 1)
            a *= table[:, self.multi_indices[:, j]]
        return a

    def __repr__(self) -> str:  # pragma: no cover - cosmetic
        return f"OrthonormalBasis(n_dim={self.n_dim}, order={self.order}, n_terms={self.n_terms})"
