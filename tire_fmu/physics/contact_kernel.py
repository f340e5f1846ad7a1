"""The compiled contact solve: one numba kernel per contact solve on a band of nodes (GIL released).

:func:`solve_kernel` runs the whole solve of :class:`~.contact.ContactSolver` for one input: the band geometry
(Eqs. 3.94-3.95, 4.119), the warm-start policy, the active-set loop, Newton on each contact set
(:func:`~.contact_newton.newton_on_set`, Eqs. 3.96-3.100 with the compliance of Eq. 3.87) and the result
quantities (Eqs. 3.101-3.104, 3.109).  It works on arrays only; :mod:`.contact` owns the buffers, the band's
compliance block and the result objects, and :mod:`.ring_step` calls it from the model's compiled step.
The integer codes below are the interface between the three: status codes, the entries of the result vector,
of the kernel's integer state and the columns of its per-node output.
"""

from __future__ import annotations

import math

import numpy as np

from ..numerics._jit import inline_kernel, kernel
from .contact_newton import (CONVERGED, NEWTON_TOL, NOT_CONVERGED, border_factors, newton_on_set,
                             prefix_factors_valid)
from .tread import node_forces, node_jacobian

ACTIVE_SET_MAX_ITER = 60

# hysteresis of the active-set rules (1e-10 m of gap, 1e-6 N of tension), see _next_set
_GAP_HYSTERESIS = 1e-10
_TENSION_HYSTERESIS = 1e-6
# after a solve whose contact set moved, the next warm start first solves its set to this estimated error [m or
# rad] only, then takes the set that solution proposes (_proposed_set): on a rough road the start set is wrong in
# most solves, and the iterations that would converge it fully are wasted (rough road of the benchmark, per solve:
# 13.1 Newton iterations without, 9.6 with a trial at 1e-6; a trial costs a pass of the set's forces and gaps, so
# only after a moved set: the cleat's warm starts are right)
_TRIAL_TOL = 1e-5
# a warm start keeps the last contact set except for the nodes whose tread gap at the warm displacements is beyond
# this margin [m] (about the tread compression of an edge node): see _start
_START_MARGIN = 3e-4

# status codes of solve_kernel (res[RESULT_STATUS])
STATUS_SETTLED, STATUS_CLEAR, STATUS_NEWTON_FAILED, STATUS_SINGULAR, STATUS_NOT_SETTLED, STATUS_NOT_FINITE = range(6)
# entries of the kernel's result vector
(RESULT_STATUS, RESULT_FZ, RESULT_FX, RESULT_MY, RESULT_LENGTH, RESULT_ITERATIONS, RESULT_GAP, RESULT_NA, RESULT_DETAIL,
 RESULT_SETS, RESULT_FACTORISATIONS, RESULT_RESTARTS, RESULT_FRONT) = range(13)
N_RESULTS = 13
# a contact set that keeps a prefix of the factorised set's nodes and adds at most this many more borders its
# factors (border_factors) instead of a new factorisation: see _system
BORDER_MAX_NODES = 3

# entries of the kernel's integer state: the warm start (displacements and last contact set, of a band of WARM_NB
# nodes), the factorised set (KEY_N nodes of a band of KEY_NB; HAVE_LU: its factors are valid) and whether the
# last warm solve ended on another contact set than it started with (the next one then starts with a trial set)
STATE_HAS_WARM, STATE_WARM_NB, STATE_HAS_KEY, STATE_KEY_NB, STATE_HAVE_LU, STATE_KEY_N, STATE_SET_MOVED = range(7)
N_STATE = 7
# the sections of the kernel's integer array ``key``, each of the largest band's size: the factorised set's band
# positions in the order of its unknowns, and the last contact set (1 per band node in it)
KEY_POS, KEY_LAST = range(2)
N_KEY = 2
# how a contact set is solved (_system): with the factors of the same set, with them bordered, or afresh
SYSTEM_SAME, SYSTEM_BORDER, SYSTEM_FRESH = range(3)
# columns of the per-node output
OUT_FN, OUT_FT, OUT_PS, OUT_PT, OUT_U, OUT_V, OUT_B = range(7)


@kernel
def band_half_width(R_l, z_max, r_out, dphi):
    """Half-width m [nodes] of the candidate band at loaded radius R_l [m] under a road below z_max [m], or -1
    when the tire is clear of it (its outer radius bound r_out [m] does not reach the road).

    The nodes whose undeformed outer radius can reach the road, plus two on each side, at most a quarter turn.
    """
    c = (R_l - z_max) / r_out
    if c >= 1.0:
        return -1
    phi_b = math.acos(max(c, -1.0)) + 2.0 * dphi
    phi_b = min(phi_b, np.pi / 2)
    return math.ceil(phi_b / dphi)


@kernel
def _tread_gap(R, cp, sp, x_B, z_B, h_t, u, v, beta):
    """Tread gap u_s - h_t [m] of one node at angle phi (cos cp, sin sp), u_s of Eq. (3.96) (as
    :func:`~.tread.node_forces` computes it, eta = phi + beta by the angle sum)."""
    cb = np.cos(beta)
    sb = np.sin(beta)
    Ru = R + u
    us = -Ru * cb - v * sb + x_B * (sp * cb + cp * sb) + z_B * (cp * cb - sp * sb)
    return us - h_t


@kernel
def _edge(x_fwd, gap, i_in, i_out):
    """Forward position [m] of a footprint edge between band nodes i_in (in contact) and i_out (free).

    Interpolated where the tread gap crosses zero; at the band's end, the last node in contact.
    """
    if i_out < 0 or i_out >= len(x_fwd):
        return x_fwd[i_in]
    g_in, g_out = gap[i_in], gap[i_out]
    if g_out <= g_in or g_in >= 0:
        return 0.5 * (x_fwd[i_in] + x_fwd[i_out])
    t = -g_in / (g_out - g_in)
    return x_fwd[i_in] + t * (x_fwd[i_out] - x_fwd[i_in])


@kernel
def _next_set(active, a, Fn, gap, seen, counts, outer, new_active):
    """Next contact set after a converged solve on ``active`` (written to ``new_active``).

    Args:
        active: current set (mask over the band), shape (nb,); a: its positions, shape (na,).
        Fn: normal tread forces [N] of the set's nodes, shape (>= na,).
        gap: tread gap u_s - h_t [m] at every band node, shape (nb,).
        seen: masks of the sets tried so far, rows [:counts[0]] (a row is appended).
        counts: (number of sets seen, 1 if the current set is the common part of a cycling pair (accept
            it) else 0), updated.
        outer: iteration count of the active-set loop.

    Returns:
        True when the set is settled (``new_active`` is then meaningless).
    """
    nb = len(active)
    na = len(a)
    n_seen = counts[0]
    accepting = counts[1] != 0
    same = _proposed_set(active, a, Fn, gap, new_active)
    if same or accepting:
        return True
    known = False
    for s in range(n_seen):
        equal = True
        for p in range(nb):
            if seen[s, p] != new_active[p]:
                equal = False
                break
        if equal:
            known = True
            break
    seen[n_seen, :] = new_active
    counts[0] = n_seen + 1
    if known:
        # The set cycles: a node at the edge is tensile when in contact and penetrates when free
        # (its own shear force couples into its normal force, so the complementarity problem is not
        # monotone there).  Take the common part of the two sets, solve once more and accept it; the
        # residual violation is reported in ContactResult.complementarity_gap.
        for p in range(nb):
            new_active[p] = new_active[p] and active[p]
        accepting = True
        counts[1] = 1
    if outer >= 4 and not accepting:
        # slow down: change one node per iteration (release the most tensile, else add the deepest)
        new_active[:] = active
        worst = -1
        for i in range(na):
            if Fn[i] >= _TENSION_HYSTERESIS and (worst < 0 or Fn[i] > Fn[worst]):
                worst = i
        if worst >= 0:
            new_active[a[worst]] = False
        else:
            deepest = 0
            g_min = np.inf if active[0] else gap[0]
            for p in range(1, nb):
                g = np.inf if active[p] else gap[p]
                if g < g_min:
                    g_min = g
                    deepest = p
            new_active[deepest] = True
    return False


@kernel
def _band_geometry(R_l, m, z_band, phi, offset, R_e, h0, N):
    """Angles phi_b [rad] with their cos and sin, x_B, z_B [m] and tread thickness h_t [m] of the band's nodes
    (each shape (nb,)).

    x_B = R_e phi (Eq. 3.94, printed "R_e Omega", a typo), z_B = R_l - z_w (Eq. 3.95), h_t = h0 + lambda_R
    (Eq. 4.119); band position p is node (p - m) mod N.
    """
    nb = 2 * m + 1
    phi_b = np.empty(nb)
    cp_b = np.empty(nb)
    sp_b = np.empty(nb)
    x_B = np.empty(nb)
    z_B = np.empty(nb)
    h_t = np.empty(nb)
    for p in range(nb):
        node = (p - m) % N
        phi_b[p] = phi[node]
        cp_b[p] = np.cos(phi_b[p])
        sp_b[p] = np.sin(phi_b[p])
        x_B[p] = R_e * phi_b[p]
        z_B[p] = R_l - z_band[p]
        h_t[p] = h0 + offset[node]
    return phi_b, cp_b, sp_b, x_B, z_B, h_t


@kernel
def _band_gaps(R, cp_b, sp_b, x_B, z_B, h_t, y_band, gap):
    """Tread gap u_s - h_t [m] of every band node at the ring displacements y_band (nb, 3), written to gap."""
    for p in range(len(cp_b)):
        gap[p] = _tread_gap(R, cp_b[p], sp_b[p], x_B[p], z_B[p], h_t[p], y_band[p, 0], y_band[p, 1], y_band[p, 2])


@kernel
def _start(R, cp_b, sp_b, x_B, z_B, h_t, st, warm_y, last, y_band, active, gap):
    """The warm-start policy: start displacements y_band (nb, 3) and first contact set ``active`` (written).

    Returns False when no node touches the road (the caller reports a clear tire).
    """
    nb = len(cp_b)
    # start displacements: the previous solution's where the bands overlap (bands are centred on node 0:
    # band i of size 2m+1 is node i - m, so the previous band maps by an index offset)
    y_band[:] = 0.0
    warm = st[STATE_HAS_WARM] != 0
    if warm:
        prev_nb = st[STATE_WARM_NB]
        off = (prev_nb - nb) // 2
        for p in range(max(0, -off), min(nb, prev_nb - off)):
            for c in range(3):
                y_band[p, c] = warm_y[p + off, c]
    # every start policy below needs the tread gaps at the start displacements
    _band_gaps(R, cp_b, sp_b, x_B, z_B, h_t, y_band, gap)
    if warm and st[STATE_WARM_NB] == nb:
        # warm start on the same band: the last contact set (verified after convergence, and its factorised
        # Jacobian starts the chord iterations), but with the nodes the moved road clearly closes (gap below
        # -_START_MARGIN at the warm displacements) or opens (above it).  The sets predicted by the gaps alone
        # fail on a rough road, where the road moves by more than the edge nodes' compression: rough road of
        # the benchmark, per solve in the model, 1.55 factorisations and 10.7 iterations from the gaps, 0.87 and
        # 11.1 from the last set, 0.97 and 10.8 with the margin; the margin keeps the obstacles' predictions
        # (0.4 LI cleat run: 65 / 95 / 70 factorisations in 525 solves)
        for p in range(nb):
            active[p] = last[p] != 0
            if gap[p] < -_START_MARGIN:
                active[p] = True
            elif gap[p] > _START_MARGIN:
                active[p] = False
    else:
        for p in range(nb):
            active[p] = gap[p] < 0.0
    if not active.any() and warm:
        # the warm state may be far from this input (e.g. a jump in R_l): restart from the undeformed ring
        y_band[:] = 0.0
        st[STATE_HAS_KEY] = 0
        st[STATE_HAVE_LU] = 0
        _band_gaps(R, cp_b, sp_b, x_B, z_B, h_t, y_band, gap)
        for p in range(nb):
            active[p] = gap[p] < 0.0
    if not warm or not y_band.any():
        # cold start: the flexible ring flattens, so the contact is much shorter than the chord of the
        # undeformed circle; start with the nodes that penetrate deeper than 3/4 of the deepest one
        # (about the final set on a flat road), the active-set loop settles the edges
        pen_max = -np.inf
        for p in range(nb):
            pen_max = max(pen_max, -gap[p])
        deep = np.zeros(nb, dtype=np.bool_)
        for p in range(nb):
            deep[p] = -gap[p] > 0.75 * pen_max
        if deep.any():
            active[:] = deep
    return active.any()


@kernel
def _loop_scratch(active):
    """Work arrays of the active-set loop on a band of nb nodes: the sets seen (the first is ``active``), the
    counters of :func:`_next_set`, the set's positions and unknown rows, its positions in the order of the
    unknowns and their rows, a mask, the next set, F_n, F_t, cos/sin eta, loads."""
    nb = len(active)
    seen = np.zeros((ACTIVE_SET_MAX_ITER + 1, nb), dtype=np.bool_)
    seen[0, :] = active
    counts = np.ones(2, dtype=np.int64)              # sets seen, accepting
    counts[1] = 0
    return (seen, counts, np.empty(nb, dtype=np.int64), np.empty(3 * nb, dtype=np.int64),
            np.empty(nb, dtype=np.int64), np.empty(3 * nb, dtype=np.int64), np.empty(nb, dtype=np.bool_),
            np.empty(nb, dtype=np.bool_), np.empty(nb), np.empty(nb), np.empty(nb), np.empty(nb), np.empty(3 * nb))


@kernel
def _append_by_depth(a, na, mark, gap, order, ns):
    """Append the set's positions a[:na] not in ``mark`` to order[ns:], the deepest in the road first (most
    negative tread gap): the nodes that leave the contact set next are the shallow ones, and they come last; the
    new length."""
    start = ns
    for i in range(na):
        p = a[i]
        if mark[p]:
            continue
        j = ns
        while j > start and gap[order[j - 1]] > gap[p]:      # insertion sort (a is ordered: ties keep it)
            order[j] = order[j - 1]
            j -= 1
        order[j] = p
        ns += 1
    return ns


@kernel
def _system(active, a, gap, st, key, piv, order, mark):
    """The contact set's positions a[:na] and the order of its unknowns order[:na], and how it is solved.

    The order is the factorised set's while the new set keeps a prefix of it (all its nodes still in contact, its
    factors those of the leading block: :func:`~.contact_newton.prefix_factors_valid`) and adds at most
    :data:`BORDER_MAX_NODES` nodes: those are appended and the factors bordered (SYSTEM_BORDER).  Otherwise the
    set is ordered afresh, the deepest nodes in the road first (SYSTEM_FRESH, HAVE_LU cleared).  The nodes that
    leave are shallow ones and those that join are shallow too, so the kept prefix is long.

    Returns:
        (mode SYSTEM_SAME / SYSTEM_BORDER / SYSTEM_FRESH, na, the prefix's nodes).
    """
    nb = len(active)
    key_pos = key[KEY_POS * (len(key) // N_KEY):]
    na = 0
    for p in range(nb):
        if active[p]:
            a[na] = p
            na += 1
    mark[:] = False
    if st[STATE_HAVE_LU] != 0 and st[STATE_HAS_KEY] != 0 and st[STATE_KEY_NB] == nb:
        nk = st[STATE_KEY_N]
        n_pre = 0
        while n_pre < nk and active[key_pos[n_pre]]:
            n_pre += 1
        if n_pre == nk and na == nk:
            order[:na] = key_pos[:na]
            return SYSTEM_SAME, na, nk
        while n_pre > 0 and not prefix_factors_valid(piv, 3 * n_pre):
            n_pre -= 1
        if 0 < n_pre and na - n_pre <= BORDER_MAX_NODES:
            for i in range(n_pre):
                order[i] = key_pos[i]
                mark[key_pos[i]] = True
            _append_by_depth(a, na, mark, gap, order, n_pre)
            return SYSTEM_BORDER, na, n_pre
    _append_by_depth(a, na, mark, gap, order, 0)
    st[STATE_HAVE_LU] = 0
    return SYSTEM_FRESH, na, 0


@inline_kernel
def _band_column(T_gen, nb, c):
    """Column c of the band's compliance T_bb, shape (3 nb,): a contiguous slice of its block-Toeplitz generator,
    ``T_bb[r, 3 j + q] = T_gen[q, 3 (nb - 1 - j) + r]`` (:meth:`~.contact_newton.ComplianceBlocks.generator`)."""
    j = c // 3
    start = 3 * (nb - 1 - j)
    return T_gen[c - 3 * j, start:start + 3 * nb]


@kernel
def gather_set_block(order, na, T_gen, nb, lu_taa, rows):
    """The unknown rows rows[:3 na] in T_bb of the nodes at band positions order[:na], and their block of T_bb
    gathered into lu_taa (column-major).  Also :meth:`~.contact.ContactSolver.set_warm_state`'s gather."""
    for i in range(na):
        for c in range(3):
            rows[3 * i + c] = 3 * order[i] + c
    n3 = 3 * na
    for j in range(n3):
        col = _band_column(T_gen, nb, rows[j])
        for i in range(n3):
            lu_taa[i + j * n3] = col[rows[i]]


@kernel
def _border(consts, n_pre, na, ca, sa, xa, za, ha, ya, st, key_d, lu_taa, lu_m, lu_piv):
    """Border the factorised set's factors (its first n_pre nodes kept) to the set's na nodes, their D at the
    start displacements ya (:func:`~.contact_newton.border_factors`); HAVE_LU cleared if that fails."""
    R, k_E, k_G, mu = consts[0], consts[1], consts[2], consts[3]
    D_new = np.empty((na - n_pre, 3, 3))
    for k in range(n_pre, na):
        r = node_forces(R, k_E, k_G, mu, ca[k], sa[k], xa[k], za[k], ha[k], ya[k, 0], ya[k, 1], ya[k, 2])
        node_jacobian(k_E, k_G, r[13], r[9], r[10], r[3], r[4], r[5], r[6], r[11], r[12], D_new, k - n_pre)
    if not border_factors(lu_m, lu_piv, 3 * st[STATE_KEY_N], 3 * n_pre, lu_taa, 3 * na, D_new, key_d):
        st[STATE_HAVE_LU] = 0


@kernel
def _proposed_set(active, a, Fn, gap, new_active):
    """The rules of the active set, without :func:`_next_set`'s cycle guard: nodes in contact with a tensile force
    leave, free nodes that penetrate join (into new_active); True when that is ``active``."""
    nb = len(active)
    # hysteresis (1e-10 m of gap, 1e-6 N of tension) so that a node exactly at the edge does not
    # flip forever; both are far below any output resolution
    for p in range(nb):
        new_active[p] = gap[p] < -_GAP_HYSTERESIS if not active[p] else True
    for i in range(len(a)):
        new_active[a[i]] = Fn[i] < _TENSION_HYSTERESIS
    for p in range(nb):
        if new_active[p] != active[p]:
            return False
    return True


@kernel
def _take_proposal(active, a, Fn, gap, new_active, seen):
    """After a trial set: the set to solve exactly, the trial set or the one its approximate solution proposes
    (``active`` and the first set seen, updated)."""
    if not _proposed_set(active, a, Fn, gap, new_active) and new_active.any():
        active[:] = new_active
        seen[0, :] = active


@kernel
def _solve_set(consts, active, a, gap, st, key, key_d, T_gen, cp_b, sp_b, x_B, z_B, h_t, y_band, lu_taa, lu_m,
               lu_piv, order, rows, mark, tol):
    """Newton on the contact set ``active`` (:func:`~.contact_newton.newton_on_set`), with the factors of the last
    factorised set while they serve (:func:`_system`); the solution into y_band at the set's positions.

    Returns:
        (status, Newton iterations, factorisations, na), the set's positions in a[:na].
    """
    nb = len(active)
    nbm = len(key) // N_KEY
    mode, na, n_pre = _system(active, a, gap, st, key, lu_piv, order, mark)
    if mode != SYSTEM_SAME:
        gather_set_block(order, na, T_gen, nb, lu_taa, rows)
    ca, sa, xa, za, ha, ya = _set_nodes(order, na, cp_b, sp_b, x_B, z_B, h_t, y_band)
    if mode == SYSTEM_BORDER:
        _border(consts, n_pre, na, ca, sa, xa, za, ha, ya, st, key_d, lu_taa, lu_m, lu_piv)
    if mode != SYSTEM_SAME:
        key[KEY_POS * nbm:KEY_POS * nbm + na] = order[:na]
        st[STATE_HAS_KEY] = 1
        st[STATE_KEY_NB] = nb
        st[STATE_KEY_N] = na
    status, iterations, have_lu, factorisations = newton_on_set(consts, ca, sa, xa, za, ha, ya, lu_taa, lu_m,
                                                                lu_piv, key_d, st[STATE_HAVE_LU] != 0, tol)
    st[STATE_HAVE_LU] = 1 if have_lu else 0
    for i in range(na):
        for c in range(3):
            y_band[order[i], c] = ya[i, c]
    return status, iterations, factorisations, na


@kernel
def _set_nodes(a, na, cp_b, sp_b, x_B, z_B, h_t, y_band):
    """The set's node data: cos and sin of the angles, x_B, z_B, tread thickness (shape (na,)) and displacements
    (na, 3), copies."""
    ca = np.empty(na)
    sa = np.empty(na)
    xa = np.empty(na)
    za = np.empty(na)
    ha = np.empty(na)
    ya = np.empty((na, 3))
    for i in range(na):
        p = a[i]
        ca[i], sa[i], xa[i], za[i], ha[i] = cp_b[p], sp_b[p], x_B[p], z_B[p], h_t[p]
        for c in range(3):
            ya[i, c] = y_band[p, c]
    return ca, sa, xa, za, ha, ya


@kernel
def _set_forces(consts, ca, sa, xa, za, ha, ya, q, Fn, Ft, ce, se):
    """Tread forces of the set's nodes: the load vector q (3 na,), F_n, F_t [N] and cos/sin of eta, written."""
    R, k_E, k_G, mu = consts[0], consts[1], consts[2], consts[3]
    for i in range(len(ca)):
        r = node_forces(R, k_E, k_G, mu, ca[i], sa[i], xa[i], za[i], ha[i], ya[i, 0], ya[i, 1], ya[i, 2])
        q[3 * i], q[3 * i + 1], q[3 * i + 2] = r[0], r[1], r[2]
        Fn[i], Ft[i], ce[i], se[i] = r[5], r[6], r[7], r[8]


@kernel
def _band_displacements(T_gen, rows, q, n3, a, na, y_band):
    """Displacements at the band nodes off the set from the set's loads, y_band = T_ba q (written, shape (nb, 3)).

    A set of consecutive band positions a[:na] keeps its own rows (the Newton solution, equal to T_aa q to the
    solver's tolerance); otherwise every row is recomputed.
    """
    nb = len(y_band)
    yb = y_band.reshape(y_band.size)
    lo, hi = 3 * a[0], 3 * (a[na - 1] + 1)
    if hi - lo != n3:
        lo = hi = 0
    yb[:lo] = 0.0
    yb[hi:] = 0.0
    for j in range(n3):
        col = _band_column(T_gen, nb, rows[j])     # a contiguous column: vectorised
        qj = q[j]
        for i in range(lo):
            yb[i] += col[i] * qj
        tail = yb[hi:]
        ctail = col[hi:]
        for i in range(len(tail)):
            tail[i] += ctail[i] * qj


@kernel
def _set_pass(consts, a, na, cp_b, sp_b, x_B, z_B, h_t, T_gen, rows, y_band, q, Fn, Ft, ce, se, gap):
    """After Newton on the set a[:na] (its solution in y_band): the set's tread forces (q, F_n, F_t, cos/sin eta),
    the displacements of the other band nodes and every band node's tread gap.  Returns the set's displacements
    (na, 3), ordered."""
    ca, sa, xa, za, ha, ya = _set_nodes(a, na, cp_b, sp_b, x_B, z_B, h_t, y_band)
    for i in range(na):                  # the set's unknown rows in T_bb, ordered
        for c in range(3):
            rows[3 * i + c] = 3 * a[i] + c
    _set_forces(consts, ca, sa, xa, za, ha, ya, q, Fn, Ft, ce, se)
    _band_displacements(T_gen, rows, q, 3 * na, a, na, y_band)
    _band_gaps(consts[0], cp_b, sp_b, x_B, z_B, h_t, y_band, gap)
    return ya


@kernel
def _settle(st, nb, y_band, warm_y, last, active, start_set):
    """The warm start of the next solve: this one's displacements and contact set, and whether the set moved."""
    st[STATE_HAS_WARM] = 1
    st[STATE_WARM_NB] = nb
    warm_y[:nb, :] = y_band
    st[STATE_SET_MOVED] = 0
    for p in range(nb):
        last[p] = 1 if active[p] else 0
        if active[p] != start_set[p]:
            st[STATE_SET_MOVED] = 1


@kernel
def _results(R_e, phi_b, sp_b, active, gap, a, na, Fn, Ft, ce, se, ya, total_newton, res, out_a, out_node):
    """Forces, moment, contact length and per-node outputs of a settled set, written to res, out_a, out_node."""
    nb = len(phi_b)
    violation = 0.0
    for p in range(nb):
        if not active[p]:
            violation = max(violation, -gap[p])
    Fz = 0.0
    Fx = 0.0
    My = 0.0
    for i in range(na):
        p = a[i]
        p_sigma = ce[i] * Fn[i] - se[i] * Ft[i]              # Eq. (3.101)
        p_tau = se[i] * Fn[i] + ce[i] * Ft[i]
        Fz -= p_sigma                                        # Eq. (3.103), upward on the tire
        Fx -= p_tau                                          # Eq. (3.104), thesis x is backwards
        # Eq. (3.109): M_by = sum sigma_i R_e sin(phi_i) in the thesis frame (z down, phi towards +x, i.e.
        # backwards).  In the package frame (x forward, y left, z up) an upward nodal force -p_sigma at
        # x = -R_e sin(phi) ahead of the axle has the moment -x (-p_sigma) about +y, hence the minus sign:
        # pressure shifted forward gives My < 0, a moment opposing forward rolling.
        My -= p_sigma * R_e * sp_b[p]
        out_a[i] = p
        out_node[i, 0], out_node[i, 1], out_node[i, 2], out_node[i, 3] = Fn[i], Ft[i], p_sigma, p_tau
        out_node[i, 4], out_node[i, 5], out_node[i, 6] = ya[i, 0], ya[i, 1], ya[i, 2]
    # contact length with edges interpolated where the tread gap (u_s - h_t) crosses zero
    x_fwd = np.empty(nb)
    for p in range(nb):
        x_fwd[p] = -R_e * phi_b[p]
    lo, hi = a[0], a[na - 1]
    front = _edge(x_fwd, gap, lo, lo - 1)
    rear = _edge(x_fwd, gap, hi, hi + 1)
    res[RESULT_STATUS] = STATUS_SETTLED
    res[RESULT_FZ] = Fz
    res[RESULT_FX] = Fx
    res[RESULT_MY] = My
    res[RESULT_LENGTH] = front - rear
    res[RESULT_FRONT] = front            # the leading edge [m] ahead of the belt centre (the brush's footprint)
    res[RESULT_ITERATIONS] = total_newton
    res[RESULT_GAP] = violation
    res[RESULT_NA] = na


@kernel
def _forget_warm_state(st):
    """Drop the warm start and the factorised set: the next solve starts as a first one (cold)."""
    st[STATE_HAS_WARM] = 0
    st[STATE_HAS_KEY] = 0
    st[STATE_HAVE_LU] = 0
    st[STATE_SET_MOVED] = 0


@kernel
def _attempt(R_e, consts, st, warm_y, key, key_d, T_gen, phi_b, cp_b, sp_b, x_B, z_B, h_t, lu_taa, lu_m, lu_piv,
             last, res, out_a, out_node):
    """The start (:func:`_start`, warm or cold by ``st``) and the active-set loop of :func:`solve_kernel` on the
    band's geometry; the outcome in res (its counters of Newton iterations, sets and factorisations accumulate
    over the attempts of one solve)."""
    R = consts[0]
    nb = len(phi_b)
    y_band = np.zeros((nb, 3))
    active = np.zeros(nb, dtype=np.bool_)
    gap = np.empty(nb)
    if not _start(R, cp_b, sp_b, x_B, z_B, h_t, st, warm_y, last, y_band, active, gap):
        st[STATE_HAS_WARM] = 0
        res[RESULT_STATUS] = STATUS_CLEAR
        return

    # ---- active-set loop: solve on contact sets until the set is stable ------------------------------
    seen, counts, a, rows, order, orows, mark, new_active, Fn, Ft, ce, se, q = _loop_scratch(active)
    total_newton, settled, na, ya = int(res[RESULT_ITERATIONS]), False, 0, np.empty((0, 3))
    # a warm start after a moved set is first a trial (solved to _TRIAL_TOL; replaced by the set it proposes)
    trial = st[STATE_HAS_WARM] != 0 and st[STATE_SET_MOVED] != 0
    start_set = active.copy()
    for outer in range(ACTIVE_SET_MAX_ITER):
        tol = _TRIAL_TOL if trial else NEWTON_TOL
        status, iterations, factorisations, na = _solve_set(consts, active, a, gap, st, key, key_d, T_gen, cp_b, sp_b,
                                                            x_B, z_B, h_t, y_band, lu_taa, lu_m, lu_piv, order,
                                                            orows, mark, tol)
        total_newton += iterations
        res[RESULT_SETS] += 1
        res[RESULT_FACTORISATIONS] += factorisations
        if status != CONVERGED:
            res[RESULT_STATUS] = STATUS_NEWTON_FAILED if status == NOT_CONVERGED else STATUS_SINGULAR
            res[RESULT_DETAIL] = iterations
            res[RESULT_NA] = na
            res[RESULT_ITERATIONS] = total_newton
            return
        ya = _set_pass(consts, a, na, cp_b, sp_b, x_B, z_B, h_t, T_gen, rows, y_band, q, Fn, Ft, ce, se, gap)
        if trial:
            _take_proposal(active, a[:na], Fn, gap, new_active, seen)
            trial = False
            continue
        settled = _next_set(active, a[:na], Fn, gap, seen, counts, outer, new_active)
        if settled:
            break
        if not new_active.any():
            # an empty set is the solution only if the ring without contact forces (U = 0) clears the road: from a
            # warm state far from the input the set can empty while the undeformed ring penetrates (a corrupted warm
            # state ended "clear" with F_z = 0 where the solution carries 4.5 kN); then it is not settled, and a
            # warm attempt is solved again from the undeformed ring (solve_kernel)
            y_band[:] = 0.0
            _band_gaps(R, cp_b, sp_b, x_B, z_B, h_t, y_band, gap)
            if (gap < 0.0).any():
                res[RESULT_STATUS] = STATUS_NOT_SETTLED
                res[RESULT_ITERATIONS] = total_newton
                return
            st[STATE_HAS_WARM] = 0                # the tire lifts off
            res[RESULT_STATUS] = STATUS_CLEAR
            return
        active[:] = new_active
    if not settled:
        res[RESULT_STATUS] = STATUS_NOT_SETTLED
        res[RESULT_ITERATIONS] = total_newton
        return
    _settle(st, nb, y_band, warm_y, last, active, start_set)
    _results(R_e, phi_b, sp_b, active, gap, a, na, Fn, Ft, ce, se, ya, total_newton, res, out_a, out_node)


@kernel
def solve_kernel(R_l, m, z_band, phi, offset, T_gen, consts, geo, st, warm_y, key, key_d, lu_taa, lu_m, lu_piv,
                 res, out_a, out_node):
    """One contact solve on the band of 2m + 1 nodes centred on node 0 (compiled, GIL released).

    Args:
        R_l: loaded radius [m].
        m: half-width of the band [nodes]; band position p is node (p - m) mod N.
        z_band: road height [m] under each band node, shape (nb,).
        phi: angles of all N nodes [rad]; offset: tread run-out lambda_R [m] of all nodes (Eq. 4.119).
        T_gen: compliance among the band nodes T_bb as its block-Toeplitz generator, shape (3, 3 (2 nb - 1))
            (:meth:`~.contact_newton.ComplianceBlocks.generator`).
        consts: tread constants (R, k_E, k_G, mu); geo: (R_e [m], h0 [m], N).
        st: integer state (warm start, factorised set; see ``STATE_HAS_WARM`` ...), updated.
        warm_y: displacements of the last solution's band, (>= nb, 3), updated.
        key: the factorised set's band positions in the order of its unknowns and the last contact set (sections
            ``KEY_POS``, ``KEY_LAST``, each of the largest band's size), updated; key_d: the factorised set's D
            blocks (9 per node), updated; lu_taa, lu_m, lu_piv: its T_aa and LU factors (column-major, flat),
            updated.
        res: results (status, Fz, Fx_nominal, My, contact length, Newton iterations, complementarity gap,
            nodes in contact, failure detail, contact sets solved, Jacobian factorisations, cold restarts after a
            failed warm start, the interpolated leading edge [m] ahead of the belt centre), written.
        out_a: band positions of the contact nodes, front to rear, written [:na].
        out_node: per contact node F_n, F_t, p_sigma, p_tau, u, v, beta, written [:na].
    """
    R_e, h0, N = geo[0], geo[1], int(geo[2])
    nb = 2 * m + 1
    res[:] = 0.0
    for p in range(nb):
        if not np.isfinite(z_band[p]):
            res[RESULT_STATUS] = STATUS_NOT_FINITE
            return
    phi_b, cp_b, sp_b, x_B, z_B, h_t = _band_geometry(R_l, m, z_band, phi, offset, R_e, h0, N)
    last = key[KEY_LAST * (len(key) // N_KEY):]
    warm = st[STATE_HAS_WARM] != 0
    _attempt(R_e, consts, st, warm_y, key, key_d, T_gen, phi_b, cp_b, sp_b, x_B, z_B, h_t, lu_taa, lu_m, lu_piv,
             last, res, out_a, out_node)
    status = res[RESULT_STATUS]
    if warm and (status == STATUS_NEWTON_FAILED or status == STATUS_SINGULAR or status == STATUS_NOT_SETTLED):
        # The warm start failed (issue 23's rough road: a warm state whose footprint nodes are in tension or in full
        # slip under the moved road linearises to a Jacobian without tread shear stiffness, and Newton then cycles
        # between the footprint sliding forwards and backwards).  Solve again from the undeformed ring, the start
        # of a first solve (full adhesion at every node): a solve that converged before is untouched
        _forget_warm_state(st)
        res[RESULT_RESTARTS] += 1
        _attempt(R_e, consts, st, warm_y, key, key_d, T_gen, phi_b, cp_b, sp_b, x_B, z_B, h_t, lu_taa, lu_m,
                 lu_piv, last, res, out_a, out_node)

