"""Newton's method on one contact set and the compliance blocks it needs (thesis Sec. 3.2.2, Eq. 3.102).

On a fixed set of contact nodes a the exact compatibility conditions are U_a = T_aa Q(U_a) (Eq. 3.87
restricted to the set, Q the tread's generalised forces (3.100)).  Newton's method on
r(U) = U - T_aa Q(U) needs the Jacobian I - T_aa D, D = dQ/dU block diagonal (one 3 x 3 block per node);
its first iterate from U = 0 is the thesis's linearised system (I - T H) U = T F (Eq. 3.102).

The factorised Jacobian is kept while the contact set is unchanged: chord iterations (linear convergence
at a few microseconds each) until the contraction is slow, then a fresh factorisation (a full Newton step).

The iteration is compiled (:func:`newton_on_set`, numba, GIL released) and called by the compiled contact
solve of :mod:`.contact`; :func:`solve_on_set` runs it on one set from Python.  Matrices in the kernels are
column-major in flat arrays (``A[i + j n]``): the products and the LU factorisation then run down contiguous
columns, which the compiler vectorises without reordering any sum.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._jit import LAPACK_GETRF, LAPACK_INT, kernel
from .flexible_ring import RingCompliance
from .tread import Tread, TreadGeometry, node_forces, node_jacobian

NEWTON_TOL = 1e-12
NEWTON_ACCEPT = 1e-9
NEWTON_MAX_ITER = 40

#: base of the pivot indices of :func:`factorise` (LAPACK's are 1-based)
PIVOT_BASE = 1 if LAPACK_GETRF is not None else 0

#: status codes of :func:`newton_on_set`
CONVERGED, NOT_CONVERGED, SINGULAR = 0, 1, 2


class ContactError(RuntimeError):
    """The contact problem has no (converged) solution for the given input."""


class ComplianceBlocks:
    """Compliance block of the contact band, cached per band size.

    The band is always centred on node 0, so its block depends on its size only.  The blocks of a contact set
    are gathered from it by the compiled solve (:func:`tire_fmu.physics.contact_kernel.solve_kernel`).

    Args:
        compliance: the ring's block-circulant compliance.
    """

    def __init__(self, compliance: RingCompliance):
        self.compliance = compliance
        self._band: dict[int, np.ndarray] = {}

    def band(self, band: np.ndarray) -> np.ndarray:
        """T_bb: compliance of the band nodes among themselves, shape (3 nb, 3 nb), column-major (Fortran)."""
        T_bb = self._band.get(len(band))
        if T_bb is None:
            T_bb = np.asfortranarray(self.compliance.block(band, band))
            self._band[len(band)] = T_bb
        return T_bb


class NewtonOutcome(NamedTuple):
    """Result of :func:`solve_on_set`.

    Attributes:
        y: ring displacements (u, v, beta) at the set's nodes, shape (na, 3).
        lu: the last LU factors (column-major matrix, flat (3na)^2; pivots (3na,)) of the Jacobian, or None
            (to re-factorise next time).
        converged: the iteration met its tolerance.
        iterations: Newton/chord iterations used.
    """

    y: np.ndarray
    lu: tuple[np.ndarray, np.ndarray] | None
    converged: bool
    iterations: int


def solve_on_set(tread: Tread, geom: TreadGeometry, y: np.ndarray, T_aa: np.ndarray, lu=None,
                 R_l: float = float("nan")) -> NewtonOutcome:
    """Solve U = T_aa Q(U) on one contact set by chord/full Newton iterations (:func:`newton_on_set`).

    Args:
        tread: the tread elements.
        geom: geometry of the set's nodes.
        y: start displacements (u [m], v [m], beta [rad]), shape (na, 3).
        T_aa: the set's compliance block, shape (3 na, 3 na).
        lu: LU factors of a previous solve on the same set (``NewtonOutcome.lu``) to start chord iterations
            with, or None.
        R_l: loaded radius [m] (for messages).

    Raises:
        ContactError: a singular Jacobian.
    """
    n3 = 3 * len(y)
    taa = np.asfortranarray(T_aa, dtype=float).ravel(order="F")
    lu_m = np.empty(n3 * n3) if lu is None else lu[0].copy()
    piv = np.empty(n3, dtype=LAPACK_INT) if lu is None else lu[1].copy()
    ya = np.array(y, dtype=float).reshape(-1, 3)
    g = [np.ascontiguousarray(v, dtype=float) for v in geom]
    status, iterations, have_lu, _f = newton_on_set(tread.constants(), np.cos(g[0]), np.sin(g[0]), g[1], g[2], g[3],
                                                    ya, taa, lu_m, piv, lu is not None)
    if status == SINGULAR:
        raise ContactError(f"singular contact Jacobian (R_l = {R_l:.6f} m)")
    return NewtonOutcome(ya, (lu_m, piv) if have_lu else None, status == CONVERGED, int(iterations))


if LAPACK_GETRF is not None:
    _getrf = LAPACK_GETRF

    @kernel
    def factorise(A, n, piv):
        """LU factorisation with partial pivoting, in place, of the n x n column-major matrix in ``A[:n*n]``.

        LAPACK's dgetrf (blocked, the library's own kernels: at n = 75 several times faster than the
        column-by-column :func:`lu_factor`), the factorisation the numpy implementation called through scipy.

        Args:
            A: flat array, column-major (``A[i + j n]``), overwritten by L (below the diagonal) and U.
            n: order.
            piv: row interchanges (LAPACK's, 1-based: row k swapped with ``piv[k]`` - 1), shape (>= n,) of
                :data:`~._jit.LAPACK_INT`.

        Returns:
            0, or k + 1 for the first exactly zero pivot U[k, k] (singular matrix).
        """
        return _getrf(100, n, n, A.ctypes, n, piv.ctypes)      # 100 = ord("d"): double precision


@kernel
def lu_factor(A, n, piv):
    """LU factorisation with partial pivoting, in place, of the n x n column-major matrix in ``A[:n*n]``.

    As LAPACK's getf2: P A = L U with unit lower L, the pivot the first largest entry of its column.  The
    factorisation of the kernels when numba offers no LAPACK binding (:func:`factorise`).

    Args:
        A: flat array, column-major (``A[i + j n]``), overwritten by L (below the diagonal) and U.
        n: order.
        piv: row interchanges, k swapped with ``piv[k]`` - :data:`PIVOT_BASE`, shape (>= n,).

    Returns:
        0, or k + 1 for the first exactly zero pivot U[k, k] (singular matrix).
    """
    info = 0
    for k in range(n):
        ck = k * n
        p = k
        amax = abs(A[k + ck])
        for i in range(k + 1, n):
            v = abs(A[i + ck])
            if v > amax:
                amax = v
                p = i
        piv[k] = p + PIVOT_BASE
        if A[p + ck] != 0.0:
            if p != k:
                for j in range(n):
                    t = A[k + j * n]
                    A[k + j * n] = A[p + j * n]
                    A[p + j * n] = t
            inv = 1.0 / A[k + ck]
            for i in range(k + 1, n):
                A[i + ck] *= inv
        elif info == 0:
            info = k + 1
        # rank-1 update of the trailing columns, one contiguous column at a time
        for j in range(k + 1, n):
            cj = j * n
            akj = A[k + cj]
            if akj != 0.0:
                for i in range(k + 1, n):
                    A[i + cj] -= A[i + ck] * akj
    return info


if LAPACK_GETRF is None:                                         # pragma: no cover
    factorise = lu_factor


@kernel
def lu_solve(A, n, piv, b):
    """Solve A x = b in place in ``b[:n]`` with the factors of :func:`factorise` (pivots of base
    :data:`PIVOT_BASE`)."""
    for k in range(n):
        p = piv[k] - PIVOT_BASE
        if p != k:
            t = b[k]
            b[k] = b[p]
            b[p] = t
    for k in range(n - 1):                   # L z = P b, unit lower
        # the column below the diagonal as slices that start at 0: numba's LLVM vectorises this update, not
        # the loop over range(k + 1, n) (the same operations in the same order: bit-identical results)
        bk = b[k]
        below = b[k + 1:n]
        col = A[k * n + k + 1:(k + 1) * n]
        for i in range(n - 1 - k):
            below[i] -= col[i] * bk
    for k in range(n - 1, -1, -1):           # U x = z
        ck = k * n
        b[k] /= A[k + ck]
        bk = b[k]
        if bk != 0.0:
            for i in range(k):
                b[i] -= A[i + ck] * bk


@kernel
def newton_on_set(consts, cp, sp, x_B, z_B, h_t, y, taa, lu, piv, have_lu):
    """Chord/full Newton iterations for U = T_aa Q(U) on one contact set (in place in ``y``).

    Args:
        consts: tread constants (R, k_E, k_G, mu), shape (4,).
        cp, sp, x_B, z_B, h_t: the set's geometry (:class:`~tire_fmu.physics.tread.TreadGeometry`, the angles as
            their cos and sin), shape (na,).
        y: start displacements (u, v, beta), shape (na, 3); overwritten by the solution.
        taa: T_aa column-major in ``taa[:(3 na)^2]``.
        lu, piv: LU factors of I - T_aa D (:func:`factorise`), used if ``have_lu``, overwritten when the
            Jacobian is re-factorised; capacity >= (3 na)^2 and 3 na.
        have_lu: ``lu`` holds factors of this set's Jacobian at an earlier state (start with chord steps).

    Returns:
        (status CONVERGED / NOT_CONVERGED / SINGULAR, iterations, whether ``lu`` holds valid factors,
        number of factorisations).
    """
    R, k_E, k_G, mu = consts[0], consts[1], consts[2], consts[3]
    na = len(cp)
    n = 3 * na
    q = np.empty(n)
    D = np.empty((na, 3, 3))
    rhs = np.empty(n)
    yf = y.reshape(n)
    prev_norm = 0.0
    has_prev = False
    factorisations = 0
    for iteration in range(1, NEWTON_MAX_ITER + 1):
        fresh = not have_lu
        for k in range(na):
            r = node_forces(R, k_E, k_G, mu, cp[k], sp[k], x_B[k], z_B[k], h_t[k], y[k, 0], y[k, 1], y[k, 2])
            q[3 * k], q[3 * k + 1], q[3 * k + 2] = r[0], r[1], r[2]
            if fresh:
                node_jacobian(k_E, k_G, mu, r[9], r[10], r[3], r[4], r[5], r[6], r[11], r[12], D, k)
        if fresh:
            # Newton matrix I - T_aa D, D block diagonal: column 3k+j of T_aa D is
            # sum_i T_aa[:, 3k+i] D[k, i, j]
            for k in range(na):
                c0, c1, c2 = (3 * k) * n, (3 * k + 1) * n, (3 * k + 2) * n
                for j in range(3):
                    d0, d1, d2 = D[k, 0, j], D[k, 1, j], D[k, 2, j]
                    col = (3 * k + j) * n
                    for i in range(n):
                        lu[i + col] = -(taa[i + c0] * d0 + taa[i + c1] * d1 + taa[i + c2] * d2)
                    lu[3 * k + j + col] += 1.0
            factorisations += 1
            if factorise(lu, n, piv) != 0:
                return SINGULAR, iteration, False, factorisations
            have_lu = True
        # Newton step: (I - T_aa D) dU = -r, r = U - T_aa Q(U)
        for i in range(n):
            rhs[i] = 0.0
        for c in range(n):
            qc = q[c]
            col = c * n
            for i in range(n):
                rhs[i] += taa[i + col] * qc
        for i in range(n):
            rhs[i] = rhs[i] - yf[i]
        lu_solve(lu, n, piv, rhs)
        norm = 0.0
        for i in range(n):
            yf[i] += rhs[i]
            norm = max(norm, abs(rhs[i]))
        if fresh:
            # quadratic convergence: after a Newton step below NEWTON_ACCEPT the remaining error
            # is of the order of its square (< 1e-15 m)
            if norm < NEWTON_ACCEPT:
                return CONVERGED, iteration, have_lu, factorisations
        else:
            has_rho = has_prev and prev_norm != 0.0
            rho = norm / prev_norm if has_rho else 0.0
            # linear convergence at rate rho: remaining error ~ rho / (1 - rho) * step
            if norm < NEWTON_TOL * 1e-1 or (has_rho and rho < 0.5 and rho / (1.0 - rho) * norm < NEWTON_TOL):
                return CONVERGED, iteration, have_lu, factorisations
            if has_rho and rho > 0.3:
                have_lu = False          # slow contraction: fresh Jacobian next iteration
        prev_norm = norm
        has_prev = True
    return NOT_CONVERGED, NEWTON_MAX_ITER, have_lu, factorisations
