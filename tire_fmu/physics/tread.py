"""Tread elements of the flexible ring: deformation on the road and tread forces (thesis Sec. 3.2.2).

Frame of :mod:`.contact` (thesis Fig. 3.2: z downward, phi from the downward z-axis towards +x).  A contact
node i at angle phi_i has its tread surface point B on the road (full adhesion), at

    x_B = R_e phi_i                                                       Eq. (3.94) (printed "R_e Omega", a
                                                                          typo: (3.96)-(3.97) use R_e phi)
    z_B = R_l - z_w(x_B)                                                  Eq. (3.95)

which gives the tread's normal and tangential deformation (exact, Eqs. 3.96-3.97)

    u_s = -(R+u) cos(beta) - v sin(beta) + x_B sin(eta) + z_B cos(eta)
    v_s =  (R+u) sin(beta) - v cos(beta) + x_B cos(eta) - z_B sin(eta),    eta = phi + beta  (3.89, 3.93)

and the tread forces F_ns = k_E (u_s - (h0 + lambda_R)) (Eqs. 3.98, 4.119), F_ts = k_G v_s (3.99) limited
by Coulomb friction (see :func:`node_forces`), whose generalised forces on the ring are Eq. (3.100).

The per-node arithmetic is compiled (:func:`node_forces`, :func:`node_jacobian`, numba, GIL released): the
contact solve of :mod:`.contact` runs it inside its own compiled loop; :class:`Tread` evaluates it on arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..numerics._jit import kernel


class TreadGeometry(NamedTuple):
    """Per-node constants of the compatibility equations at a set of nodes, shape (n,) each.

    Attributes:
        phi: node angles [rad] (thesis frame).
        x_B: road contact point x_B = R_e phi [m], Eq. (3.94) (printed "R_e Omega", a typo).
        z_B: z_B = R_l - z_w [m], Eq. (3.95).
        h_t: tread thickness h0 + lambda_R [m], Eq. (4.119).
    """

    phi: np.ndarray
    x_B: np.ndarray
    z_B: np.ndarray
    h_t: np.ndarray

    def subset(self, a: np.ndarray) -> "TreadGeometry":
        """The geometry at the positions ``a`` (indices into these nodes)."""
        return TreadGeometry(*(g[a] for g in self))


class TreadDeformation(NamedTuple):
    """Tread deformation of Eqs. (3.96)-(3.97) with the trigonometric terms it needs, shape (n,) each."""

    cos_beta: np.ndarray
    sin_beta: np.ndarray
    cos_eta: np.ndarray
    sin_eta: np.ndarray
    u_s: np.ndarray          # normal deformation [m]
    v_s: np.ndarray          # tangential deformation [m]


class TreadForces(NamedTuple):
    """Tread forces at a set of nodes for a ring state.

    Attributes:
        q: generalised forces (F_u [N], F_v [N], M [N.m]) on the ring per node, Eq. (3.100), shape (n, 3).
        u_s, v_s: tread deformation [m], Eqs. (3.96)-(3.97), shape (n,).
        F_n, F_t: normal and shear tread forces [N], Eqs. (3.98)-(3.99), shape (n,); F_n < 0 in compression.
        cos_eta, sin_eta: of the road-frame angle eta = phi + beta (3.89), shape (n,) (for Eq. 3.101).
        D: Jacobian dq/dy with respect to the ring state (u, v, beta), shape (n, 3, 3); None unless asked.
    """

    q: np.ndarray
    u_s: np.ndarray
    v_s: np.ndarray
    F_n: np.ndarray
    F_t: np.ndarray
    cos_eta: np.ndarray
    sin_eta: np.ndarray
    D: np.ndarray | None = None


class Tread:
    """The tread elements of the discretised ring, one per node.

    The arithmetic is in the compiled kernels :func:`node_forces` and :func:`node_jacobian` (the contact solve
    of :mod:`.contact` calls them per node); these methods evaluate them on arrays of nodes.

    Args:
        R: ring mean radius [m].
        k_E: normal stiffness of one node's tread element [N/m].
        k_G: shear stiffness of one node's tread element [N/m].
        mu: tread-road friction coefficient [-] limiting the shear force.
    """

    def __init__(self, R: float, k_E: float, k_G: float, mu: float):
        self.R = R
        self.k_E = k_E
        self.k_G = k_G
        self.mu = mu

    def constants(self) -> np.ndarray:
        """(R [m], k_E [N/m], k_G [N/m], mu [-]) as the kernels take them, shape (4,)."""
        return np.array([self.R, self.k_E, self.k_G, self.mu], dtype=float)

    def _run(self, geom: TreadGeometry, y: np.ndarray, jacobian: bool):
        n = len(geom.phi)
        out = np.empty((n, _N_OUT))
        D = np.empty((n, 3, 3) if jacobian else (0, 3, 3))
        tread_kernel(self.constants(), *(np.ascontiguousarray(g, dtype=float) for g in geom),
                     np.ascontiguousarray(y, dtype=float).reshape(n, 3), jacobian, out, D)
        return out, (D if jacobian else None)

    def deformation(self, geom: TreadGeometry, y: np.ndarray) -> TreadDeformation:
        """Tread deformation (u_s, v_s), Eqs. (3.96)-(3.97), for ring state y (u [m], v [m], beta [rad]), (n, 3)."""
        out, _ = self._run(geom, y, False)
        return TreadDeformation(*(out[:, c].copy() for c in (_CB, _SB, _CE, _SE, _US, _VS)))

    def forces(self, geom: TreadGeometry, y: np.ndarray) -> TreadForces:
        """Tread forces and generalised forces (F_u, F_v, M) per node for ring state y, shape (n, 3).

        Args:
            geom: the nodes' geometry.
            y: ring displacements (u [m], v [m], beta [rad]) at those nodes, shape (n, 3).
        """
        return self._forces(*self._run(geom, y, False))

    def forces_and_jacobian(self, geom: TreadGeometry, y: np.ndarray) -> TreadForces:
        """:meth:`forces` with the Jacobian D = dq/dy, shape (n, 3, 3), derived from (3.96)-(3.100).

        D is the thesis's H of Eq. (3.102) at the current state, derived analytically: the printed
        coefficients (B.165)-(B.170) contain evident typos (e.g. terms R_e phi^2 cos(phi) that are not the
        derivative of any term of (3.96)); ``tests/physics/test_tread.py`` checks D against finite differences.
        """
        return self._forces(*self._run(geom, y, True))

    @staticmethod
    def _forces(out: np.ndarray, D: np.ndarray | None) -> TreadForces:
        return TreadForces(np.ascontiguousarray(out[:, _QU:_QM + 1]), *(out[:, c].copy() for c in
                           (_US, _VS, _FN, _FT, _CE, _SE)), D=D)


# columns of tread_kernel's output
_QU, _QV, _QM, _US, _VS, _FN, _FT, _CE, _SE, _CB, _SB = range(11)
_N_OUT = 11


@kernel
def cone_slope(mu, ce, se, vs):
    """rho = tan(eta + atan mu) (v_s >= 0) or tan(atan mu - eta) (v_s < 0): the tread-frame shear limit per unit
    normal force of the road-frame Coulomb cone (:func:`node_forces`), floored at 0 (a tilt beyond the cone: no
    shear on that side) and capped at 1e3 (a cone edge near the tread's direction)."""
    te = se / ce
    if vs >= 0.0:
        num, den = te + mu, 1.0 - te * mu
    else:
        num, den = mu - te, 1.0 + te * mu
    if den <= num * 1e-3:
        return 1e3
    return max(num / den, 0.0)


@kernel
def node_forces(R, k_E, k_G, mu, cp, sp, x_B, z_B, h_t, u, v, beta):
    """Tread deformation, forces and generalised forces of one node (compiled; scalars in, scalars out).

    Args:
        R: ring mean radius [m]; k_E, k_G: the node's tread normal and shear stiffness [N/m]; mu: friction [-].
        cp, sp: cos and sin of the node angle phi [rad]; x_B = R_e phi [m] (Eq. 3.94); z_B = R_l - z_w [m]
            (Eq. 3.95);
        h_t: tread thickness h0 + lambda_R [m] (Eq. 4.119).
        u, v, beta: ring displacements at the node [m], [m], [rad].

    Returns:
        (q_u [N], q_v [N], q_M [N.m] of Eq. 3.100, u_s [m], v_s [m], F_n [N], F_t [N], cos eta, sin eta,
        cos beta, sin beta, g = k_G v_s / S, tanh g, rho = the cone slope of S) -- the last five for
        :func:`node_jacobian`.
    """
    cb = np.cos(beta)
    sb = np.sin(beta)
    # cos and sin of eta = phi + beta (Eq. 3.89) by the angle sum: the node's cos/sin phi are constants of the
    # solve, so each evaluation costs one sincos instead of two (agrees with cos(phi + beta) to an ulp or two)
    ce = cp * cb - sp * sb
    se = sp * cb + cp * sb
    Ru = R + u
    us = -Ru * cb - v * sb + x_B * se + z_B * ce             # Eq. (3.96)
    vs = Ru * sb - v * cb + x_B * ce - z_B * se              # Eq. (3.97)
    Fn = k_E * (us - h_t)                                    # Eq. (3.98) / (4.119)
    # Eq. (3.99) F_ts = k_Gs v_s, limited by Coulomb friction through a smooth saturation
    # F_ts = S tanh(k_Gs v_s / S), S = rho max(-F_ns, 0) + 1 mN.  The limit is the road frame's (issue 24):
    # |p_tau| <= mu |p_sigma| of Eq. (3.101) with p_sigma = cos(eta) F_n - sin(eta) F_t, p_tau = sin(eta) F_n +
    # cos(eta) F_t bounds the tread-frame shear to N tan(eta - atan mu) <= F_ts <= N tan(eta + atan mu), N = -F_ns:
    # the friction cone turned by the tread's tilt eta, so rho = tan(eta + atan mu) on the side of a positive
    # shear and tan(atan mu - eta) on the other (rho = mu at eta = 0, the tread-frame limit |F_ts| <= mu |F_ns| of
    # before, which let the road-frame ratio reach 1.05-1.10 at the footprint edges).  The thesis assumes full
    # adhesion; then a node that touches down is at once sheared to x_B = R_e phi and the force-
    # deflection curve jumps *down* by up to 11 N whenever nodes enter (non-monotone, with cycling
    # contact sets).  With mu = 1 the curve is monotone and reproduces the thesis's simulated Table 3.2
    # deflections to 0.1 % (8.49/13.08, 13.57/20.67, 18.36/27.72 mm vs 8.50/13.07, 13.56/20.67,
    # 18.36/27.73 mm), so the thesis's own solver evidently limited the edge shear the same way.
    rho = cone_slope(mu, ce, se, vs)
    S = rho * max(-Fn, 0.0) + 1e-3
    g = k_G * vs / S
    th = np.tanh(g)
    Ft = S * th
    qu = cb * Fn - sb * Ft                                   # Eq. (3.100)
    qv = sb * Fn + cb * Ft
    qm = us * Ft
    return qu, qv, qm, us, vs, Fn, Ft, ce, se, cb, sb, g, th, rho


@kernel
def node_jacobian(k_E, k_G, rho, cb, sb, us, vs, Fn, Ft, g, th, D, k):
    """Write the node's Jacobian dq/d(u, v, beta) of Eqs. (3.96)-(3.100) into ``D[k]`` (3 x 3).

    Args: the node's stiffnesses, the cone slope rho of its friction limit, and the intermediates
    :func:`node_forces` returns.

    This is the thesis's H of Eq. (3.102) at the current state, derived analytically: the printed coefficients
    (B.165)-(B.170) contain evident typos (e.g. terms R_e phi^2 cos(phi) that are not the derivative of any
    term of (3.96)); ``tests/physics/test_tread.py`` checks it against finite differences.
    """
    # d(us, vs)/d(u, v, beta): du_s/dbeta = v_s and dv_s/dbeta = -u_s follow from (3.96)-(3.97)
    dus0, dus1, dus2 = -cb, -sb, vs
    dvs0, dvs1, dvs2 = sb, -cb, -us
    sech2 = 1.0 - th * th
    dFn0, dFn1, dFn2 = k_E * dus0, k_E * dus1, k_E * dus2
    # the Coulomb limit S = rho(eta) max(-F_n, 0) + 1 mN: through F_n in compression, and through the tilt
    # eta = phi + beta (d eta / d beta = 1) with d rho / d eta = +-(1 + rho^2) (rho = tan(eta +- atan mu))
    m = -rho if Fn < 0.0 else 0.0
    dS0, dS1, dS2 = m * dFn0, m * dFn1, m * dFn2
    if Fn < 0.0 and 0.0 < rho < 1e3:
        dS2 += (1.0 if vs >= 0.0 else -1.0) * (1.0 + rho * rho) * (-Fn)
    a = k_G * sech2
    c = th - g * sech2
    dFt0 = a * dvs0 + c * dS0
    dFt1 = a * dvs1 + c * dS1
    dFt2 = a * dvs2 + c * dS2
    D[k, 0, 0] = cb * dFn0 - sb * dFt0
    D[k, 0, 1] = cb * dFn1 - sb * dFt1
    D[k, 0, 2] = (cb * dFn2 - sb * dFt2) + (-sb * Fn - cb * Ft)
    D[k, 1, 0] = sb * dFn0 + cb * dFt0
    D[k, 1, 1] = sb * dFn1 + cb * dFt1
    D[k, 1, 2] = (sb * dFn2 + cb * dFt2) + (cb * Fn - sb * Ft)
    D[k, 2, 0] = Ft * dus0 + us * dFt0
    D[k, 2, 1] = Ft * dus1 + us * dFt1
    D[k, 2, 2] = Ft * dus2 + us * dFt2


@kernel
def tread_kernel(consts, phi, x_B, z_B, h_t, y, jacobian, out, D):
    """:func:`node_forces` (and :func:`node_jacobian` if ``jacobian``) at n nodes.

    Args:
        consts: (R, k_E, k_G, mu), shape (4,); phi, x_B, z_B, h_t: geometry, shape (n,) each.
        y: ring displacements (u, v, beta), shape (n, 3).
        jacobian: also write D.
        out: (n, 11) output, columns q_u, q_v, q_M, u_s, v_s, F_n, F_t, cos eta, sin eta, cos beta, sin beta.
        D: (n, 3, 3) output of the Jacobian (shape (0, 3, 3) when not asked).
    """
    R, k_E, k_G, mu = consts[0], consts[1], consts[2], consts[3]
    for k in range(len(phi)):
        r = node_forces(R, k_E, k_G, mu, np.cos(phi[k]), np.sin(phi[k]), x_B[k], z_B[k], h_t[k], y[k, 0], y[k, 1],
                        y[k, 2])
        for c in range(11):
            out[k, c] = r[c]
        if jacobian:
            node_jacobian(k_E, k_G, r[13], r[9], r[10], r[3], r[4], r[5], r[6], r[11], r[12], D, k)
