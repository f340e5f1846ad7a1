"""Newton's method on one contact set and the compliance blocks it needs (thesis Sec. 3.2.2, Eq. 3.102).

On a fixed set of contact nodes a the exact compatibility conditions are U_a = T_aa Q(U_a) (Eq. 3.87
restricted to the set, Q the tread's generalised forces (3.100)).  Newton's method on
r(U) = U - T_aa Q(U) needs the Jacobian I - T_aa D, D = dQ/dU block diagonal (one 3 x 3 block per node);
its first iterate from U = 0 is the thesis's linearised system (I - T H) U = T F (Eq. 3.102).

The factorised Jacobian is kept while the contact set is unchanged: chord iterations (linear convergence
at a few microseconds each) until the contraction is slow, then a fresh factorisation (a full Newton step).
When the set changes by a few nodes at the end of the order of its unknowns (a set's deepest nodes come first,
so the ones that leave and join are last), the kept nodes' factors are bordered with the new ones
(:func:`border_factors`: solves with the kept factors instead of a new factorisation).  The matrix factorised
is J with its beta unknowns scaled (:data:`BETA_SCALE`), so that partial pivoting stays on the diagonal blocks
and a set's leading factors are those of its leading block.

The iteration is compiled (:func:`newton_on_set`, numba, GIL released) and called by the compiled contact
solve of :mod:`.contact`; :func:`solve_on_set` runs it on one set from Python.  Matrices in the kernels are
column-major in flat arrays (``A[i + j n]``): the products and the LU factorisation then run down contiguous
columns, which the compiler vectorises without reordering any sum.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..numerics._jit import LAPACK_GETRF, LAPACK_INT, kernel
from .flexible_ring import RingCompliance
from .tread import Tread, TreadGeometry, node_forces, node_jacobian

#: the estimated error [m or rad] at which chord iterations stop.  1e-12 before issue 13's bordered factors and
#: trial sets; at 1e-12 the iteration path showed in three small figures of the scenarios at 1e-9 of themselves
#: (a 0.13 N TFV harmonic of the LSU run, a rim mode's damping ratio, a Sobol index of 4.5e-5: 1e-12 left them
#: 9.1e-9, 1.2e-9 and 9.5e-8 off the solution at 1e-15); at 1e-13 every figure of the scenarios is within 2.3e-10 of
#: it, for about 4 % more time on the rough road
NEWTON_TOL = 1e-13
NEWTON_ACCEPT = 1e-9
NEWTON_MAX_ITER = 40
#: chord iterations whose contraction rate exceeds this take a fresh Jacobian.  0.3 before the bordered factors
#: (:func:`border_factors`): those keep a factorisation over many contact sets, and on the LSU drum, whose state
#: drifts slowly, the rate then crept to 0.3 without reaching it (one LSU evaluation: 8111 chord solves in 833
#: Newton runs at 0.3, 3622 before the bordering; 0.15 gives back the evaluation's time, 77 ms, and no change on the
#: rough road)
CHORD_REFRESH_RATE = 0.15

#: base of the pivot indices of :func:`factorise` (LAPACK's are 1-based)
PIVOT_BASE = 1 if LAPACK_GETRF is not None else 0

#: the scale of the beta unknowns in the factorised Newton matrix S J S^-1 (S = 1 on u, v and this on beta; a
#: power of two, so the scaling is exact): J's beta rows carry the ring's rotation under every node's radial
#: force (entries up to 15 in a u column, whose diagonal is about 3), so partial pivoting on J itself takes its
#: pivots from the beta rows of other nodes; scaled, the pivots stay on the diagonal blocks and the factors of a
#: set's leading nodes are those of its leading block (what :func:`border_factors` needs)
BETA_SCALE = 2.0 ** -7

#: status codes of :func:`newton_on_set`
CONVERGED, NOT_CONVERGED, SINGULAR = 0, 1, 2


class ContactError(RuntimeError):
    """The contact problem has no (converged) solution for the given input."""


class ComplianceBlocks:
    """Compliance of the contact band as the compiled solve reads it, cached per band size.

    The band is always centred on node 0, so its block T_bb (``RingCompliance.block(band, band)``) depends on its
    size only.  The blocks of a contact set are gathered by the compiled solve
    (:func:`tire_fmu.physics.contact_kernel.solve_kernel`) from the block's generator (:meth:`generator`).

    Args:
        compliance: the ring's block-circulant compliance.
    """

    def __init__(self, compliance: RingCompliance):
        self.compliance = compliance
        self._generator: dict[int, np.ndarray] = {}

    def generator(self, nb: int) -> np.ndarray:
        """The block-Toeplitz generator of T_bb of the band of nb = 2m + 1 nodes centred on node 0, what the
        compiled solve reads: ``T_bb[r, 3 j + q] == G[q, 3 (nb - 1 - j) + r]``, shape (3, 3 (2 nb - 1)).

        The ring's compliance is block-circulant (:meth:`RingCompliance.block` indexes one kernel by the node
        distance), and the band's nodes are consecutive, so T_bb is block-Toeplitz: every column of it is a
        contiguous slice of one of G's three rows.  G holds the same numbers as T_bb in 9 (2 nb - 1) values
        instead of 9 nb^2: 10 KB instead of 0.4 MB for the 73 nodes of a rough-road band, which stays in a core's
        L1 cache when several instances run in parallel.
        """
        G = self._generator.get(nb)
        if G is None:
            k = np.arange(2 * nb - 1)
            K = self.compliance.kernels[:, :, (nb - 1 - k) % self.compliance.n_nodes]     # (p, q, k)
            G = np.ascontiguousarray(K.transpose(1, 2, 0).reshape(3, 3 * (2 * nb - 1)))
            self._generator[nb] = G
        return G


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
                                                    ya, taa, lu_m, piv, np.empty(9 * len(ya)), lu is not None)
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
def _newton_matrix(taa, D, n, lu, key_d):
    """The Newton matrix I - T_aa D into lu (column-major, scaled: :data:`BETA_SCALE`), and the blocks of D into
    key_d (9 per node).

    D is block diagonal: column 3k+j of T_aa D is sum_i T_aa[:, 3k+i] D[k, i, j].
    """
    for k in range(n // 3):
        c0, c1, c2 = (3 * k) * n, (3 * k + 1) * n, (3 * k + 2) * n
        for j in range(3):
            d0, d1, d2 = D[k, 0, j], D[k, 1, j], D[k, 2, j]
            col = (3 * k + j) * n
            for i in range(n):
                lu[i + col] = -(taa[i + c0] * d0 + taa[i + c1] * d1 + taa[i + c2] * d2)
            _scale_column(lu[col:col + n], n, j == 2)
            lu[3 * k + j + col] += 1.0
            for r in range(3):
                key_d[9 * k + 3 * r + j] = D[k, r, j]


@kernel
def prefix_factors_valid(piv, m):
    """True when the first m rows and columns of factors from :func:`factorise` are the LU factors of the matrix's
    leading m x m block (no row interchange of the first m steps brought in a row beyond m)."""
    for k in range(m):
        if piv[k] - PIVOT_BASE >= m:
            return False
    return True


@kernel
def _scale(beta_row, beta_col):
    """The factor of an entry of J in S J S^-1 (:data:`BETA_SCALE`)."""
    f = BETA_SCALE if beta_row else 1.0
    return f * (1.0 / BETA_SCALE) if beta_col else f


@kernel
def _scale_column(col, m, beta_col):
    """A column of J (its first m rows) to S J S^-1, in place (:data:`BETA_SCALE`)."""
    if beta_col:
        for i in range(m):
            col[i] *= 1.0 / BETA_SCALE
    for i in range(2, m, 3):
        col[i] *= BETA_SCALE


@kernel
def _dot(a, b):
    """Sum of a[i] b[i] in four interleaved partial sums (a dot product's chain of additions is its latency)."""
    n = len(a)
    s0 = s1 = s2 = s3 = 0.0
    i = 0
    while i + 4 <= n:
        s0 += a[i] * b[i]
        s1 += a[i + 1] * b[i + 1]
        s2 += a[i + 2] * b[i + 2]
        s3 += a[i + 3] * b[i + 3]
        i += 4
    while i < n:
        s0 += a[i] * b[i]
        i += 1
    return (s0 + s1) + (s2 + s3)


@kernel
def _relayout(lu, n_old, m, n):
    """Move the leading m x m block of the column-major matrix in ``lu`` from leading dimension n_old to n, in place
    (m <= min(n_old, n); the order of the copies never overwrites an entry not yet moved)."""
    if n > n_old:
        for c in range(m - 1, -1, -1):
            for i in range(m - 1, -1, -1):
                lu[c * n + i] = lu[c * n_old + i]
    elif n < n_old:
        for c in range(m):
            for i in range(m):
                lu[c * n + i] = lu[c * n_old + i]


@kernel
def _border_columns(lu, piv, m, n, taa, D_new):
    """U12 = L^-1 P J_KN of :func:`border_factors` (column-major, leading dimension m), J_KN = -T_KN D_N scaled."""
    k = n - m
    U12 = np.empty(m * k)
    for j in range(k):
        node, c = j // 3, j % 3
        col = U12[j * m:(j + 1) * m]
        col[:] = 0.0
        for r in range(3):
            d = D_new[node, r, c]
            tcol = taa[(m + 3 * node + r) * n:(m + 3 * node + r) * n + m]
            for i in range(m):
                col[i] -= tcol[i] * d
        _scale_column(col, m, c == 2)
        for kk in range(m):                  # P: the kept factors' row interchanges
            p = piv[kk] - PIVOT_BASE
            if p != kk:
                col[kk], col[p] = col[p], col[kk]
        for kk in range(m - 1):              # L: unit lower
            ck = col[kk]
            below = col[kk + 1:m]
            lcol = lu[kk * n + kk + 1:kk * n + m]
            for i in range(m - 1 - kk):
                below[i] -= lcol[i] * ck
    return U12


@kernel
def _border_rows(lu, m, n, taa, key_d):
    """L21 = J_NK U^-1 of :func:`border_factors`, shape (n - m, m), J_NK = -T_NK D_K scaled (D_K from key_d)."""
    k = n - m
    L21 = np.zeros((k, m))
    for node in range(m // 3):               # J_NK, reading T by columns
        for r in range(3):
            tcol = taa[(3 * node + r) * n + m:(3 * node + r + 1) * n]
            for c in range(3):
                d = key_d[9 * node + 3 * r + c]
                for row in range(k):
                    L21[row, 3 * node + c] -= tcol[row] * d
    ut = np.empty(m * m)                     # U by rows (row c in ut[c m:(c + 1) m]), for the row solves
    for j in range(m):
        for c in range(j + 1):
            ut[c * m + j] = lu[c + j * n]
    for row in range(k):                     # x U = J_NK[row], forward by the rows of U
        x = L21[row]
        for c in range(m):
            x[c] *= _scale(row % 3 == 2, c % 3 == 2)
        for c in range(m):
            x[c] /= ut[c * m + c]
            xc = x[c]
            rest = x[c + 1:m]
            urow = ut[c * m + c + 1:(c + 1) * m]
            for i in range(m - 1 - c):
                rest[i] -= xc * urow[i]
    return L21


@kernel
def border_factors(lu, piv, n_old, m, taa, n, D_new, key_d):
    """Extend LU factors of a Newton matrix to unknowns appended to its first m (in place, with the new order n).

    ``lu``, ``piv`` hold P J = L U of a set's Newton matrix J (order n_old, column-major); its first m unknowns
    (whole nodes, :func:`prefix_factors_valid`) stay, and the nodes of the unknowns m..n-1 are appended.  The
    appended matrix is J' = [[J_KK, J_KN], [J_NK, J_NN]], J_KK the kept block (its D at the factorisation, from
    ``key_d``), J_KN = -T_KN D_N, J_NK = -T_NK D_K, J_NN = I - T_NN D_N with the appended nodes' current D_N; its
    factors are the kept ones bordered: U12 = L^-1 P J_KN, L21 = J_NK U^-1, and the Schur complement
    S = J_NN - L21 U12 factorised with pivoting (P_S), L21 permuted by P_S.  Cost: solves with the kept factors
    for 2 (n - m) right-hand sides instead of a new factorisation of order n.

    Args:
        lu, piv: the factors (leading dimension n_old), overwritten by those of J' (leading dimension n).
        n_old: order of the old factors; m: unknowns kept (a multiple of 3).
        taa: T of the new set, column-major, order n.
        n: order of J'.
        D_new: D blocks of the appended nodes, shape ((n - m) / 3, 3, 3).
        key_d: D blocks of the set's nodes (9 per node): read for the kept nodes, written for the appended ones.

    Returns:
        False when S is singular (the factors are then invalid).
    """
    k = n - m
    _relayout(lu, n_old, m, n)               # the kept factors, now at leading dimension n
    if k == 0:
        return True                          # nodes only left: the kept factors are the set's
    U12 = _border_columns(lu, piv, m, n, taa, D_new)
    L21 = _border_rows(lu, m, n, taa, key_d)
    S = np.empty(k * k)                      # J_NN - L21 U12, column-major
    for j in range(k):
        node, c = j // 3, j % 3
        for i in range(k):
            acc = 0.0
            for r in range(3):
                acc += taa[m + i + (m + 3 * node + r) * n] * D_new[node, r, c]
            S[i + j * k] = ((1.0 if i == j else 0.0) - acc * _scale(i % 3 == 2, c == 2)
                            - _dot(L21[i], U12[j * m:(j + 1) * m]))
    piv_s = np.empty(k, dtype=piv.dtype)
    if factorise(S, k, piv_s) != 0:
        return False
    for i in range(k):                       # P_S on the rows of L21
        p = piv_s[i] - PIVOT_BASE
        if p != i:
            for t in range(m):
                L21[i, t], L21[p, t] = L21[p, t], L21[i, t]
    for c in range(m):                       # assemble [[L\U, U12], [P_S L21, L_S\U_S]], leading dimension n
        for i in range(k):
            lu[c * n + m + i] = L21[i, c]
    for j in range(k):
        lu[(m + j) * n:(m + j) * n + m] = U12[j * m:(j + 1) * m]
        lu[(m + j) * n + m:(m + j + 1) * n] = S[j * k:(j + 1) * k]
        piv[m + j] = m + piv_s[j]
    key_d[3 * m:3 * n] = D_new.reshape(3 * k)            # the appended nodes' D blocks (9 per node)
    return True


@kernel
def newton_on_set(consts, cp, sp, x_B, z_B, h_t, y, taa, lu, piv, key_d, have_lu, tol=NEWTON_TOL):
    """Chord/full Newton iterations for U = T_aa Q(U) on one contact set (in place in ``y``).

    Args:
        consts: tread constants (R, k_E, k_G, mu), shape (4,).
        cp, sp, x_B, z_B, h_t: the set's geometry (:class:`~tire_fmu.physics.tread.TreadGeometry`, the angles as
            their cos and sin), shape (na,).
        y: start displacements (u, v, beta), shape (na, 3); overwritten by the solution.
        taa: T_aa column-major in ``taa[:(3 na)^2]``.
        lu, piv: LU factors of I - T_aa D (:func:`factorise`), used if ``have_lu``, overwritten when the
            Jacobian is re-factorised; capacity >= (3 na)^2 and 3 na.
        key_d: the blocks of D in ``lu`` (9 per node, row-major), shape (>= 9 na,); written with a fresh
            factorisation (:func:`border_factors` needs them).
        have_lu: ``lu`` holds factors of this set's Jacobian at an earlier state (start with chord steps).
        tol: the estimated error [m or rad] at which chord iterations stop (:data:`NEWTON_TOL`; a coarser one
            for a trial set, whose Newton steps then stop below it too).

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
                node_jacobian(k_E, k_G, r[13], r[9], r[10], r[3], r[4], r[5], r[6], r[11], r[12], D, k)
        if fresh:
            _newton_matrix(taa, D, n, lu, key_d)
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
        for i in range(2, n, 3):
            rhs[i] *= BETA_SCALE
        lu_solve(lu, n, piv, rhs)
        for i in range(2, n, 3):
            rhs[i] *= 1.0 / BETA_SCALE
        norm = 0.0
        for i in range(n):
            yf[i] += rhs[i]
            norm = max(norm, abs(rhs[i]))
        if fresh:
            # quadratic convergence: after a Newton step below NEWTON_ACCEPT the remaining error
            # is of the order of its square (< 1e-15 m)
            if norm < max(NEWTON_ACCEPT, tol):
                return CONVERGED, iteration, have_lu, factorisations
        else:
            has_rho = has_prev and prev_norm != 0.0
            rho = norm / prev_norm if has_rho else 0.0
            # linear convergence at rate rho: remaining error ~ rho / (1 - rho) * step
            if norm < tol * 1e-1 or (has_rho and rho < 0.5 and rho / (1.0 - rho) * norm < tol):
                return CONVERGED, iteration, have_lu, factorisations
            if has_rho and rho > CHORD_REFRESH_RATE:
                have_lu = False          # slow contraction: fresh Jacobian next iteration
        prev_norm = norm
        has_prev = True
    return NOT_CONVERGED, NEWTON_MAX_ITER, have_lu, factorisations
