"""Out-of-plane tire (issue 22, physics layer): the rigid ring's lateral, yaw and camber DOF and a lateral brush
over the flexible ring's footprint.  Not wired into the model or the FMU yet (see *Wiring plan* below).

Frames and signs
----------------
Package frame = TYDEX C-axis at the wheel centre, as the in-plane model: x forward along the wheel heading
(in the road plane), y to the left, z up; rotations by the right-hand rule about +x (camber/roll gamma, p),
+z (yaw psi, r) and +y (spin Omega > 0 rolling forward).  ISO 8855 / TYDEX W-axis conventions follow:

- slip angle alpha = -atan(V_y / |V_x|) (ISO 8855, Pacejka Sec. 1.2): a wheel moving to the right (V_y < 0)
  has alpha > 0 and the road pushes it left, F_y = C_Falpha alpha > 0;
- camber gamma = rotation of the wheel plane about +x: gamma > 0 leans the top of the wheel to the right (-y).
  The camber thrust then points to -y (towards the lean), F_y = -C_Fgamma gamma with C_Fgamma > 0 (the sign of
  MF-Tyre's PKY6 < 0 in the ISO W-axis).  A side-dependent "camber" (top outward positive) is the master's
  conversion;
- aligning moment M_z = -t F_y with the pneumatic trail t > 0 (force behind the contact centre);
- forces of the road on the tire at the footprint (:func:`footprint_kernel`): F_y and F_x in the road plane,
  M_z about the normal through the belt centre's foot point, M_x^W = y_p F_z about x at that point (the
  lateral shift y_p of the pressure centre); the W-axis of TYDEX with its origin below the belt centre;
- loads on the rim at the wheel centre (:func:`rim_loads_kernel`): the sidewall's F_y, M_x, M_z on the rim, i.e.
  what the tire exerts on the axle, in the C-axis.  In steady state M_x = M_x^W + R_l F_y + R_l gamma_b F_z
  (+ gyroscopic), M_z = M_z^W.  Small angles: the C- and W-axes differ by the camber rotation, neglected
  (first order) in the transfer; the lead's FMU outputs should name the W-axis at the contact and the
  C-axis at the wheel centre.

Rigid ring out of plane (extension of the thesis's Fig. 3.4 to three more DOF of the belt relative to the rim)
---------------------------------------------------------------------------------------------------------
State y = (y_b, psi_b, gamma_b, v_y, r_b, p_b, F_a, F_phi): belt lateral displacement, yaw and camber relative to
the rim; the belt's absolute lateral velocity, yaw rate and roll rate (as the in-plane state carries the belt's
absolute vx, vz); the lagged linear brush forces of side slip F_a and of spin F_phi.  Equations:

    d y_b / dt = v_y - V_y,  d psi_b / dt = r_b - r_a,  d gamma_b / dt = p_b - p_a
    m_b  dv_y/dt = -K_y y_b - C_y (v_y - V_y) + F_y
    I_bz dr_b/dt = -K_psi psi_b - C_psi (r_b - r_a) + M_z - I_by Omega p_b                 (gyroscopic: Euler)
    I_bx dp_b/dt = -K_gamma gamma_b - C_gamma (p_b - p_a) + M_x^W + R_l F_y + R_l gamma_b F_z + I_by Omega r_b
    dF_a/dt   = -C_ty V_sy - |V| / a F_a,   V_sy = v_y + R_l p_b - V psi_b,  C_ty = 2 a c_py
    dF_phi/dt = -(2/3) c_py a^2 omega_s sgn(V) - |V| / a F_phi,  omega_s = r_b + (1 - eps_gamma) |V| sgn(V) sin(gamma_a + gamma_b) / R_0

with K, C of :mod:`tire_fmu.parameters.out_of_plane` (n = 0 / n = 1 of the 3D ring's foundation, Eq. 2.12).
V_sy is the lateral slip velocity of the belt's base line at the contact centre in the belt's heading: the belt
centre moves at v_y, its foot point R_l below it adds R_l p_b, and the belt yawed by psi_b sees the forward
speed at the angle psi_b.  In steady state F_a = C_Falpha tan(alpha_b) with C_Falpha = 2 c_py a^2 (Pacejka
(3.8)-ish) and alpha_b = alpha + psi_b the belt's slip angle, and F_phi = -(2/3) c_py a^3 kappa_s with the path
curvature mismatch kappa_s = omega_s / V (turn slip r / V plus camber spin (1 - eps) sin(gamma) / R_0, Pacejka
Sec. 3.2.2: a cambered wheel rolls freely on a circle of curvature -sin(gamma) / R_0).  The relaxation of both
with sigma = a is the tread's own, as the in-plane F_s (Eq. 3.106); the belt's lateral, roll and yaw compliance
add the carcass part, so that the relaxation length *emerges* (sigma_alpha ~ a + C_Falpha / C_cy with the
contact-point lateral stiffness 1 / C_cy = 1 / K_y + R_l^2 / K_gamma: Pacejka Sec. 5.3's stretched string with
its carcass spring).  No relaxation length is a parameter.  The R_l gamma_b F_z term is the vertical load on the
laterally displaced foot point of the rolled belt (it softens the camber mode by R_l F_z, 5 % at 4 kN).

Lateral contact: brush over the flexible-ring footprint (:func:`footprint_kernel`)
--------------------------------------------------------------------------------
Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Ch. 3 (brush with a given pressure distribution, Sec. 3.2;
combined slip Sec. 3.3; spin/camber Sec. 3.2.2).  Each contact node i of the in-plane solve (position x_i
relative to the belt centre, normal force F_zi, longitudinal tread force F_xi^0 of the flexible ring) carries a
tread segment of length dx, split into two rows at y_r = +-w / (2 sqrt 3) (the two-point Gauss rule for
int y^2 over the width w: the bore moment of spin).  With xi_i the distance from the leading edge (x_c + a for
V >= 0, x_c - a reversing), the adhesive deflections of the row element are

    e_y = alpha' xi - kappa_s' (a^2 - (x - x_c)^2) / 2        (side slip; spin: the curved base line)
    e_x = kappa' xi + sgn(V) kappa_s' y_r xi                  (longitudinal slip; bore of the spin)

(alpha' = F_a / (2 c_py a^2), kappa_s' = -F_phi / ((2/3) c_py a^3) from the lagged states; kappa' = F_s / C_x of
the in-plane state), the elastic forces g = (F_xi^0 / 2 + c_px dx/2 e_x, c_py dx/2 e_y), and

    F = g                     if |g| <= mu F_z,ir      (adhesion)
    F = mu F_z,ir g / |g|     otherwise                (sliding)

ONE friction circle per element, shared by the in-plane longitudinal tread force and the lateral one
(isotropic Coulomb friction: a circle, not an ellipse).  The sliding force is taken along the elastic force
(Pacejka's simple combined brush takes it opposite to the sliding velocity; the two coincide for c_px = c_py
and for pure slip).  Taking the minimum element by element is the exact brush solution for pure side slip
with a pressure that falls to the trailing edge (a sliding element never re-adheres), e.g. Fiala's parabolic
case (Pacejka (3.26)-(3.30), ``tests/physics/test_out_of_plane.py``); under mixed spin and slip an element
could re-adhere, which this ignores.  Row loads F_z,ir = F_zi (1/2 +- sqrt(3) y_p / w) put the pressure centre
at the lateral shift y_p = -(gamma_a + gamma_b) K_z w^2 / (12 F_z) of the belt tilted on the road (a linear
foundation of stiffness K_z = |dF_z/dR_l| across the width; the camber part of M_x).

Outputs: F_y = sum F_y,ir; M_z = sum [x_i F_y,ir - (y_r + y_off) F_x,ir] (pneumatic trail plus the lever of
the longitudinal forces at the rows and at the foot point's lateral offset y_off = R_l gamma_b); F_x = sum
F_x,ir (the longitudinal force with the shared friction) and F_x^pure (the same with no lateral deflection),
whose ratio is the combined-slip reduction for the in-plane side; M_x^W = sum y_r F_z,ir = y_p F_z.  In the model
F_xi^0 is the in-plane nominal force F_cx spread with the pressure (:func:`nominal_shear_kernel`), so the whole
contact force shares the circle (README, "Friction budget of the whole contact force").

Choices the thesis does not give (it is in-plane only, Sec. 8.3)
--------------------------------------------------------------
1. The belt's out-of-plane DOF, stiffness and damping: from the 3D ring of Ch. 2 (parameters module).
2. c_py from k_Gs (isotropic rubber; default) or k_tx; c_px = k_tx (parameters module).
3. The lag of the brush forces with sigma = a (Eq. 3.106, as the in-plane F_s), not a distributed string;
   the footprint forces are the steady brush's at the lagged slips (Pacejka Sec. 7.2's non-lagging contact
   model with the tread's own lag).
4. Practical slips (tan alpha, kappa) in place of Pacejka's theoretical ones (divided by 1 + kappa): the same to
   O(kappa).
5. Camber thrust from the curvature of the tilted belt's base line, sin(gamma) / R_0 reduced by (1 - eps_gamma)
   (default eps_gamma = 0); camber's M_z from the bore of the two rows.  Turn slip from the belt's yaw rate.
6. The pressure centre's lateral shift from the belt's tilt only (no shift from F_y itself); the tread
   deflection's own lever (mm) is left out of M_z.
7. Sliding: when every element slides and the slip drives F_a (F_phi) further out, it is held (as the in-plane
   F_s), and :func:`project_kernel` clips |F_phi| <= 3 mu F_z and |F_a| at the footprint's full-sliding force
   (:func:`sliding_bound_kernel`; 3 mu F_z on Pacejka's parabola), so standstill stays bounded.
8. Standstill (V = 0): no relaxation term, F_a = -C_ty int V_sy dt is the footprint's lateral spring 2 a c_py
   (no division by V); no turn slip or camber spin (sgn 0 = 0).  Reversing: the leading edge is at x_c - a.

Wiring plan (for the lead; none of it is done here)
---------------------------------------------------
- Inputs the FMU needs: the wheel centre's lateral velocity V_y (C-axis) or the slip angle, the yaw rate r_a
  and camber gamma_a (and roll rate p_a) of the rim, the forward speed V (signed) and the spin (the in-plane
  omega_b); the in-plane contact gives F_z, the contact length 2a, K_z = |c.K|, the loaded radius R_l = belt
  centre height, and the footprint (node x, F_z, F_x^0).  The flat-table route has no node forces:
  :func:`parabolic_footprint` of (F_z, a) is the fallback, or the table could keep each point's normalised
  node shape (a few floats per point).
- Outputs: F_y, M_x, M_z at the wheel centre from :func:`rim_loads_kernel`; F_y, M_z, M_x^W at the contact
  from :func:`footprint_kernel`; alpha, gamma, the contact point y_b + R_l gamma_b.
- Coupling into ``models/coupled.py``'s step: a separate layer after the in-plane midpoint step on the same
  grid: (1) the in-plane step gives the contact and the state (F_s, omega_b); (2) this layer's
  :func:`rhs_kernel` + a linearly implicit midpoint step of its 8 states (same form as ``midpoint_kernel``);
  (3) the friction budget goes back (done: the whole tread force F_cx + F_slip is scaled by F_x / F_x^pure of
  :func:`footprint_kernel` and clipped to the rest of the circle that F_y leaves,
  ``rigid_ring.combined_tread_force_kernel``), lagged by one communication step (explicit coupling; the
  lateral state changes slowly against h), so that with zero slip angle, camber and steer F_x / F_x^pure = 1
  exactly and the in-plane figures stay bit-identical (with alpha = gamma = 0 every e_y is 0 and both sums are
  the same numbers).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.optimize import root

from ..parameters.out_of_plane import OutOfPlaneParameters
from ..numerics._jit import LAPACK_GESV, LAPACK_INT, inline_kernel, kernel
from .friction import mu_kernel
from .contact_kernel import (OUT_PS as _OUT_PS, RESULT_FRONT as _RES_FRONT, RESULT_FZ as _RES_FZ,
                             RESULT_LENGTH as _RES_LEN, RESULT_NA as _RES_NA, RESULT_STATUS as _RES_STATUS,
                             STATUS_SETTLED as _SETTLED)
from .rigid_ring import (C_FZ as _C_FZ, C_K as _C_K, C_LEN as _C_LEN, C_N as _C_N, F_CX as _F_CX, F_S as _F_S,
                         OMEGA_B as _OMEGA_B, VX as _VX, slip_velocity)
from .ring_step import (AXLE_VX as _RS_AXLE_VX, AXLE_VZ as _RS_AXLE_VZ, C as _RS_C, IN_AZ as _RS_IN_AZ, IN_RH as _RS_IN_RH,
                        IN_TIME as _RS_IN_TIME, IN_V as _RS_IN_V, R_BAND_M as _RS_BAND_M, R_DPHI as _RS_DPHI, R_RE as _RS_RE,
                        R_ROUTE as _RS_ROUTE, ROUTE_SAMPLED as _RS_SAMPLED, T as _RS_T, Y as _RS_Y)
from .ring_step import (N_TAB_SHAPE as _RS_NSHAPE, TAB_FZ as _RS_TAB_FZ, TAB_SET as _RS_TAB_SET,
                        TAB_SHAPE as _RS_TAB_SHAPE, TAB_XC as _RS_TAB_XC)

#: Indices of the state vector (module docstring).
Y_B, PSI_B, GAM_B, V_Y, R_B, P_B, F_A, F_PHI = range(8)
N_STATES = 8

#: Entries of the parameter vector (:meth:`OutOfPlaneRing.parameter_vector`).
#: P_MUK .. P_FZ0: the friction law beyond mu (kinetic ratio, decay speed, load slope, nominal load; :mod:`.friction`).
(P_MB, P_IBX, P_IBZ, P_IBY, P_KY, P_CY, P_KPSI, P_CPSI, P_KGAM, P_CGAM, P_CPY, P_CPX, P_W, P_MU, P_EPS, P_R0,
 P_TAIR, P_MUK, P_VMU, P_MUFZ, P_FZ0) = range(21)
N_PARAMS = 21

#: Entries of the input vector (:class:`WheelInputs` and the contact scalars).  U_VSX: the longitudinal sliding
#: speed [m/s] of the friction law (the in-plane contact's slip velocity in the model, ``layer_kernel``; -kappa V of
#: the wheel inputs standing alone, :meth:`OutOfPlaneRing.input_vector`).
(U_V, U_VY, U_RA, U_PA, U_GA, U_OMEGA, U_KAPPA, U_RL, U_FZ, U_LEN, U_KZ, U_XC, U_DX, U_VSX) = range(14)
N_INPUTS = 14

#: Entries of the footprint kernel's outputs and of the columns of its derivatives.
O_FY, O_MZ, O_FX, O_MX, O_FXP, O_SLIDE = range(6)
N_OUT = 6
D_ALPHA, D_KS, D_KAPPA, D_YP, D_YOFF = range(5)
N_DERIV = 5

_ROW = 1.0 / (2.0 * math.sqrt(3.0))      # row offset / width: two-point Gauss rule of int y^2 dy over the width


class Footprint(NamedTuple):
    """The in-plane contact's footprint as the lateral brush uses it (belt-centre frame, x forward).

    Attributes:
        x: node positions relative to the belt centre [m], shape (n,).
        fz: node normal forces [N] (> 0 in compression), shape (n,).
        fx: node longitudinal tread forces of the flexible ring [N], forward positive, shape (n,).
        node_length: tread segment per node [m].
        x_c: centre of the footprint [m]; a: half contact length [m].
        K_z: vertical tangent stiffness |dF_z / dR_l| of the contact [N/m].
    """

    x: np.ndarray
    fz: np.ndarray
    fx: np.ndarray
    node_length: float
    x_c: float
    a: float
    K_z: float

    @property
    def Fz(self) -> float:
        """Total normal force [N]."""
        return float(np.sum(self.fz))

    @classmethod
    def from_contact(cls, result, K_z: float) -> "Footprint":
        """From a :class:`tire_fmu.physics.contact.ContactResult` (nodes front to rear, thesis signs).

        Args:
            result: the contact solve; its p_sigma, p_tau are the road's nodal forces (Eq. 3.101, thesis signs:
                F_z = -sum p_sigma, forward force -p_tau).
            K_z: |dF_z/dR_l| [N/m] (the model's ``ContactForces.K``).
        """
        x = np.ascontiguousarray(result.x, dtype=float)
        x_c = 0.5 * (x[0] + x[-1]) if len(x) else 0.0
        return cls(x, np.ascontiguousarray(-result.p_sigma, dtype=float),
                   np.ascontiguousarray(-result.p_tau, dtype=float), float(result.node_length), float(x_c),
                   0.5 * float(result.contact_length), abs(float(K_z)))


def parabolic_footprint(Fz: float, a: float, n: int, K_z: float = 0.0, x_c: float = 0.0) -> Footprint:
    """Footprint with Pacejka's parabolic pressure q_z = 3 F_z / (4 a) (1 - (x/a)^2) on n midpoint nodes.

    Args:
        Fz: normal force [N]; a: half contact length [m]; n: nodes; K_z: vertical stiffness [N/m];
        x_c: footprint centre [m].

    Returns:
        :class:`Footprint`, nodes front to rear, no longitudinal tread force; node forces integrate q_z over
        each node's segment exactly, so they sum to F_z.
    """
    edges = np.linspace(a, -a, n + 1)
    cum = lambda s: 3.0 * Fz / (4.0 * a) * (s - s ** 3 / (3.0 * a * a))      # noqa: E731  int q_z ds
    fz = cum(edges[:-1]) - cum(edges[1:])
    x = 0.5 * (edges[:-1] + edges[1:]) + x_c
    return Footprint(x, fz, np.zeros(n), 2.0 * a / n, float(x_c), float(a), float(K_z))


# ---- footprint brush ---------------------------------------------------------------------------------------
@inline_kernel
def _element(gx, gy, L, gy_a, gy_k, gx_k, gx_q, L_p):
    """One row element: its force (F_x, F_y) [N] of the elastic force (gx, gy) capped at the friction limit L [N], the
    derivative columns (dF_x, dF_y) with respect to alpha, kappa_s, kappa and y_p from the non-zero derivatives of
    gy (gy_a, gy_k), gx (gx_k, gx_q) and L (L_p), and 1.0 if it slides (else 0.0)."""
    g = math.hypot(gx, gy)
    if g <= L or g == 0.0:
        # adhesion: F = g
        return gx, gy, 0.0, gy_a, gx_k, gy_k, gx_q, 0.0, 0.0, 0.0, 0.0
    # sliding: F = L g / |g|, dF = (L/|g|)(I - u u^T) dg + u dL
    sc = L / g
    ux, uy = gx / g, gy / g
    pa = uy * gy_a
    pk = ux * gx_k + uy * gy_k
    pq = ux * gx_q
    return (sc * gx, sc * gy, -sc * ux * pa, sc * (gy_a - uy * pa), sc * (gx_k - ux * pk), sc * (gy_k - uy * pk),
            sc * (gx_q - ux * pq), -sc * uy * pq, ux * L_p, uy * L_p, 1.0)


@kernel
def footprint_kernel(x, fz, fx0, dxn, x_c, a, sgn, alpha, kappa_s, kappa, y_p, y_off, mu, c_py, c_px, w,
                     out, dout):
    """Brush forces of the footprint with one friction circle per element (module docstring), compiled.

    Args:
        x, fz, fx0: node positions [m] (belt-centre frame), normal forces [N], longitudinal tread forces [N],
            shape (n,) each.
        dxn: tread segment per node [m]; x_c: footprint centre [m]; a: half length [m] (> 0).
        sgn: +1 rolling forward (V >= 0), -1 reversing: the leading edge is at x_c + sgn a.
        alpha: lateral slip tan(alpha') [-]; kappa_s: spin (path-curvature mismatch) [1/m]; kappa: longitudinal
            slip [-]; y_p: lateral shift of the pressure centre [m]; y_off: lateral offset of the foot point from
            the belt centre [m] (R_l gamma_b); mu [-]; c_py, c_px: tread stiffness per length [N/m^2]; w: width [m].
        out: output (N_OUT,): F_y [N], M_z [N.m] about the belt centre's normal, F_x [N], M_x^W = y_p F_z [N.m],
            F_x^pure [N], sliding share of the normal load [-].
        dout: output (4, N_DERIV): d(F_y, M_z, F_x, M_x^W) / d(alpha, kappa_s, kappa, y_p, y_off).
    """
    out[:] = 0.0
    dout[:, :] = 0.0
    b = 2.0 * math.sqrt(3.0) * y_p / w                      # row load split 1/2 (1 +- b)
    db = 2.0 * math.sqrt(3.0) / w
    if b >= 1.0 or b <= -1.0:
        b = 1.0 if b > 0.0 else -1.0
        db = 0.0
    ky, kx = 0.5 * c_py * dxn, 0.5 * c_px * dxn              # per row element
    # sums of the loads, the forces and their derivative columns (alpha, kappa_s, kappa, y_p) of dF_y (y.), dF_x (x.),
    # dM_z (z.), dM_x / dy_p in scalars (no array traffic per element); written to out and dout at the end
    Fz_tot = slide_fz = Fy_s = Fx_s = Mz_s = Mx_s = Fxp_s = mx_p = 0.0
    ya = yk = yq = yp = xa = xk = xq = xp = za = zk = zq = zp = 0.0
    for i in range(x.shape[0]):
        xi = min(max(a + sgn * (x_c - x[i]), 0.0), 2.0 * a)  # distance from the leading edge
        xr = x[i] - x_c
        spin_y = -0.5 * (a * a - xr * xr)
        Fz_tot += fz[i]
        lever = x[i]
        for r in range(2):
            sr = 1.0 if r == 0 else -1.0
            y_r = sr * _ROW * w
            yr = y_r + y_off
            wt = 0.5 * (1.0 + sr * b)
            fz_r = fz[i] * wt
            L = mu * max(fz_r, 0.0)
            gx = 0.5 * fx0[i] + kx * (kappa * xi + sgn * kappa_s * y_r * xi)
            gy = ky * (alpha * xi + kappa_s * spin_y)
            # the non-zero derivatives of (gx, gy, L) with respect to (alpha, kappa_s, kappa, y_p, y_off)
            gy_a = ky * xi
            gy_k = ky * spin_y
            gx_k = kx * sgn * y_r * xi
            gx_q = kx * xi
            L_p = mu * fz[i] * 0.5 * sr * db if fz_r > 0.0 else 0.0
            Fx, Fy, dxa, dya, dxk, dyk, dxq, dyq, dxp, dyp, slide = _element(gx, gy, L, gy_a, gy_k, gx_k, gx_q, L_p)
            slide_fz += slide * fz_r
            xa, ya, za = xa + dxa, ya + dya, za + (lever * dya - yr * dxa)
            xk, yk, zk = xk + dxk, yk + dyk, zk + (lever * dyk - yr * dxk)
            xq, yq, zq = xq + dxq, yq + dyq, zq + (lever * dyq - yr * dxq)
            xp, yp, zp = xp + dxp, yp + dyp, zp + (lever * dyp - yr * dxp)
            Fy_s += Fy
            Fx_s += Fx
            Mz_s += lever * Fy - yr * Fx
            Mx_s += y_r * fz_r
            mx_p += y_r * fz[i] * 0.5 * sr * db
            # pure longitudinal: the same element with e_y = 0, by the same arithmetic (bit-identical at alpha = 0)
            Fxp_s += gx if abs(gx) <= L else (L / abs(gx)) * gx
    out[O_FY] = Fy_s
    out[O_FX] = Fx_s
    out[O_MZ] = Mz_s
    out[O_MX] = Mx_s
    out[O_FXP] = Fxp_s
    dout[O_FY, D_ALPHA], dout[O_FY, D_KS], dout[O_FY, D_KAPPA], dout[O_FY, D_YP] = ya, yk, yq, yp
    dout[O_FX, D_ALPHA], dout[O_FX, D_KS], dout[O_FX, D_KAPPA], dout[O_FX, D_YP] = xa, xk, xq, xp
    dout[O_MZ, D_ALPHA], dout[O_MZ, D_KS], dout[O_MZ, D_KAPPA], dout[O_MZ, D_YP] = za, zk, zq, zp
    dout[O_MZ, D_YOFF] = -Fx_s                               # y_r = row + y_off: dM_z / dy_off = -sum F_x
    dout[O_MX, D_YP] = mx_p
    out[O_SLIDE] = slide_fz / Fz_tot if Fz_tot > 0.0 else 0.0


class FootprintForces(NamedTuple):
    """Forces of :func:`footprint_kernel` (W-axis at the belt centre's foot point, module docstring).

    Attributes:
        Fy [N], Mz [N.m], Fx [N] (shared friction), Mx [N.m] (= y_p F_z), Fx_pure [N] (no lateral deflection),
        sliding: share of the normal load on sliding elements [-];
        d: d(Fy, Mz, Fx, Mx) / d(alpha, kappa_s, kappa, y_p, y_off), shape (4, 5).
    """

    Fy: float
    Mz: float
    Fx: float
    Mx: float
    Fx_pure: float
    sliding: float
    d: np.ndarray

    @property
    def longitudinal_reduction(self) -> float:
        """F_x / F_x^pure [-]: the combined-slip factor for the in-plane longitudinal force (1 without F_x)."""
        return self.Fx / self.Fx_pure if self.Fx_pure != 0.0 else 1.0


def footprint_forces(fp: Footprint, alpha: float, kappa_s: float = 0.0, kappa: float = 0.0, y_p: float = 0.0,
                     y_off: float = 0.0, mu: float = 1.0, c_py: float = 1e7, c_px: float = 1e7, w: float = 0.17,
                     sgn: float = 1.0) -> FootprintForces:
    """:func:`footprint_kernel` from Python (arguments as there; fp supplies x, fz, fx0, dxn, x_c, a)."""
    out = np.zeros(N_OUT)
    dout = np.zeros((4, N_DERIV))
    footprint_kernel(fp.x, fp.fz, fp.fx, float(fp.node_length), float(fp.x_c), float(fp.a), float(sgn),
                     float(alpha), float(kappa_s), float(kappa), float(y_p), float(y_off), float(mu), float(c_py),
                     float(c_px), float(w), out, dout)
    return FootprintForces(*out.tolist(), dout)


# ---- rigid ring out of plane -------------------------------------------------------------------------------
@kernel
def contact_slips_kernel(y, u, pv):
    """(alpha', kappa_s', y_p, y_off, sgn, a) of the state y and inputs u; a = 0 without contact (compiled).

    alpha' = F_a / (2 c_py a^2) [-], kappa_s' = -F_phi / ((2/3) c_py a^3) [1/m], y_p = -(gamma_a + gamma_b) K_z
    w^2 / (12 F_z) [m], y_off = R_l gamma_b [m], sgn = sign of V (0 -> +1 for the leading edge).
    """
    a = 0.5 * u[U_LEN]
    if a <= 0.0 or u[U_FZ] <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 1.0, 0.0
    c_py = pv[P_CPY]
    alpha = y[F_A] / (2.0 * c_py * a * a)
    kappa_s = -y[F_PHI] / (2.0 / 3.0 * c_py * a * a * a)
    y_p = -(u[U_GA] + y[GAM_B]) * u[U_KZ] * pv[P_W] ** 2 / (12.0 * u[U_FZ])
    sgn = -1.0 if u[U_V] < 0.0 else 1.0
    return alpha, kappa_s, y_p, u[U_RL] * y[GAM_B], sgn, a


@kernel
def _lagged_rates(y, u, pv, a, f, J):
    """Rows F_A, F_PHI of f and J: the lagged brush forces with sigma = a (module docstring)."""
    V = u[U_V]
    aV = abs(V)
    sV = 0.0 if V == 0.0 else math.copysign(1.0, V)
    C_ty = 2.0 * a * pv[P_CPY]
    V_sy = y[V_Y] + u[U_RL] * y[P_B] - V * y[PSI_B]
    f[F_A] = -C_ty * V_sy - aV / a * y[F_A]
    J[F_A, V_Y] = -C_ty
    J[F_A, P_B] = -C_ty * u[U_RL]
    J[F_A, PSI_B] = C_ty * V
    J[F_A, F_A] = -aV / a
    C_phi = 2.0 / 3.0 * pv[P_CPY] * a * a
    g = u[U_GA] + y[GAM_B]
    cam = (1.0 - pv[P_EPS]) * aV / pv[P_R0]
    f[F_PHI] = -C_phi * (y[R_B] * sV + cam * math.sin(g)) - aV / a * y[F_PHI]
    J[F_PHI, R_B] = -C_phi * sV
    J[F_PHI, GAM_B] = -C_phi * cam * math.cos(g)
    J[F_PHI, F_PHI] = -aV / a


@kernel
def rhs_kernel(y, u, x, fz, fx0, pv, f, J, fo):
    """f(y) = dy/dt and df/dy of the out-of-plane rigid ring with the footprint brush (compiled, GIL released).

    Args:
        y: state (Y_B ...), shape (8,); u: inputs (U_V ...), shape (14,); x, fz, fx0: the footprint's nodes
            (:class:`Footprint`), shape (n,); pv: parameters (P_MB ...), shape (17,).
        f: output (8,); J: output (8, 8); fo: output (N_OUT,), the footprint forces (:func:`footprint_kernel`).
    """
    f[:] = 0.0
    J[:, :] = 0.0
    fo[:] = 0.0
    m, Ix, Iz, Iy = pv[P_MB], pv[P_IBX], pv[P_IBZ], pv[P_IBY]
    Om, R_l, Fz = u[U_OMEGA], u[U_RL], u[U_FZ]
    f[Y_B] = y[V_Y] - u[U_VY]
    f[PSI_B] = y[R_B] - u[U_RA]
    f[GAM_B] = y[P_B] - u[U_PA]
    J[Y_B, V_Y] = J[PSI_B, R_B] = J[GAM_B, P_B] = 1.0
    f[V_Y] = -pv[P_KY] * y[Y_B] - pv[P_CY] * (y[V_Y] - u[U_VY])
    f[R_B] = -pv[P_KPSI] * y[PSI_B] - pv[P_CPSI] * (y[R_B] - u[U_RA]) - Iy * Om * y[P_B]
    f[P_B] = -pv[P_KGAM] * y[GAM_B] - pv[P_CGAM] * (y[P_B] - u[U_PA]) + Iy * Om * y[R_B]
    J[V_Y, Y_B], J[V_Y, V_Y] = -pv[P_KY], -pv[P_CY]
    J[R_B, PSI_B], J[R_B, R_B], J[R_B, P_B] = -pv[P_KPSI], -pv[P_CPSI], -Iy * Om
    J[P_B, GAM_B], J[P_B, P_B], J[P_B, R_B] = -pv[P_KGAM], -pv[P_CGAM], Iy * Om
    alpha, kappa_s, y_p, y_off, sgn, a = contact_slips_kernel(y, u, pv)
    if a > 0.0:
        d = np.zeros((4, N_DERIV))
        # the friction law shared with the in-plane brush (issue 24, :mod:`.friction`) at the combined sliding speed
        # sqrt(V_sx^2 + V_y^2) of the in-plane contact's slip velocity and the wheel's lateral velocity, the speed at
        # which the in-plane brush takes it too (``rigid_ring.combined_tread_force_kernel``: one friction limit; the
        # combined-slip brush of Pacejka 3rd ed. Ch. 3 slides at one speed): inputs only, so J stays exact
        mu = friction_of(pv, Fz, math.hypot(u[U_VSX], u[U_VY]))
        footprint_kernel(x, fz, fx0, u[U_DX], u[U_XC], a, sgn, alpha, kappa_s, u[U_KAPPA], y_p, y_off, mu,
                         pv[P_CPY], pv[P_CPX], pv[P_W], fo, d)
        # chain rule to the state: alpha' <- F_a, kappa_s' <- F_phi, y_p and y_off <- gamma_b
        dA = 1.0 / (2.0 * pv[P_CPY] * a * a)
        dK = -1.0 / (2.0 / 3.0 * pv[P_CPY] * a * a * a)
        dyp = -u[U_KZ] * pv[P_W] ** 2 / (12.0 * Fz)
        Mx_b = fo[O_MX] + R_l * fo[O_FY] + y_off * Fz          # about the belt centre
        f[V_Y] += fo[O_FY]
        f[R_B] += fo[O_MZ]
        f[P_B] += Mx_b
        for row, q in ((V_Y, O_FY), (R_B, O_MZ)):
            J[row, F_A] += d[q, D_ALPHA] * dA
            J[row, F_PHI] += d[q, D_KS] * dK
            J[row, GAM_B] += d[q, D_YP] * dyp + d[q, D_YOFF] * R_l
        J[P_B, F_A] += (d[O_MX, D_ALPHA] + R_l * d[O_FY, D_ALPHA]) * dA
        J[P_B, F_PHI] += (d[O_MX, D_KS] + R_l * d[O_FY, D_KS]) * dK
        J[P_B, GAM_B] += ((d[O_MX, D_YP] + R_l * d[O_FY, D_YP]) * dyp
                          + (d[O_MX, D_YOFF] + R_l * d[O_FY, D_YOFF]) * R_l + R_l * Fz)
        _lagged_rates(y, u, pv, a, f, J)
        if fo[O_SLIDE] >= 1.0 - 1e-12:
            # full sliding: a slip that drives the lagged force further out builds no more deflection (as F_s)
            for k in (F_A, F_PHI):
                if f[k] * y[k] > 0.0:
                    f[k] = 0.0
                    J[k, :] = 0.0
    else:
        # airborne: no tread in contact, the brush forces vanish with the contact
        f[F_A] = -y[F_A] / pv[P_TAIR]
        f[F_PHI] = -y[F_PHI] / pv[P_TAIR]
        J[F_A, F_A] = J[F_PHI, F_PHI] = -1.0 / pv[P_TAIR]
    for row, inertia in ((V_Y, m), (R_B, Iz), (P_B, Ix)):
        f[row] /= inertia
        for k in range(N_STATES):
            J[row, k] /= inertia


@kernel
def friction_of(pv, Fz, v_s):
    """The friction coefficient mu(F_z, v_s) of the law (:func:`tire_fmu.physics.friction.mu_kernel`), pv's
    parameters."""
    return mu_kernel(pv[P_MU], pv[P_MUK], pv[P_VMU], pv[P_MUFZ], pv[P_FZ0], Fz, v_s)[0]


@kernel
def project_kernel(y, Fz, mu, bound_a):
    """Clip |F_a| <= bound_a (:func:`sliding_bound_kernel`) and |F_phi| <= 3 mu F_z in place (the sliding boundary
    of the brush, as the in-plane F_s); mu: the static friction coefficient at F_z (:func:`friction_of` at v_s = 0,
    the law's largest)."""
    bound = 3.0 * mu * max(Fz, 0.0)
    if abs(y[F_A]) > bound_a:
        y[F_A] = math.copysign(bound_a, y[F_A])
    if abs(y[F_PHI]) > bound:
        y[F_PHI] = math.copysign(bound, y[F_PHI])


@kernel
def sliding_bound_kernel(x, fz, u, pv):
    """The bound [N] of |F_a|: the lagged lateral force 2 c_py a^2 alpha' at a slip alpha' where every element of
    the footprint (x, fz; u's U_XC, U_LEN, U_DX, U_V) slides, and at least 3 mu F_z.

    A row element at the distance x_i from the leading edge (stiffness c_py dx / 2, load w_r f_z,i with the row
    share w_r <= 1) slides when (c_py dx / 2) x_i alpha' > mu w_r f_z,i, so every element of both rows slides, for
    any row split, from alpha' = max_i 2 mu f_z,i / (c_py dx x_i): F_a = 4 a^2 max_i mu f_z,i / (dx x_i).  The
    bound only keeps a standstill's integrated F_a finite; in rolling the full-sliding hold of :func:`rhs_kernel`
    acts first.  A bound of 3 mu F_z (Pacejka's tan alpha_sl = 3 mu F_z / (2 c_py a^2) of the parabola, Sec. 3.2.2:
    exact there with even rows) clipped F_a below the slip on the contact solve's footprint, whose pressure falls
    less steeply at the leading edge, and held its front elements adhesive: |F_y(15 deg)| was 0.977 mu F_z at
    6 kN (2 kN: 1.000)."""
    a = 0.5 * u[U_LEN]
    mu = friction_of(pv, u[U_FZ], 0.0)               # the law's static value at the load: its largest
    bound = 3.0 * mu * max(u[U_FZ], 0.0)
    if a <= 0.0 or u[U_DX] <= 0.0:
        return bound
    sgn = -1.0 if u[U_V] < 0.0 else 1.0
    for i in range(x.shape[0]):
        xi = a + sgn * (u[U_XC] - x[i])
        if xi > 0.0 and fz[i] > 0.0:
            bound = max(bound, 4.0 * a * a * mu * fz[i] / (u[U_DX] * xi))
    return bound


@kernel
def rim_loads_kernel(y, u, pv):
    """(F_y [N], M_x [N.m], M_z [N.m]) of the sidewall on the rim at the wheel centre (C-axis), compiled."""
    Fy = pv[P_KY] * y[Y_B] + pv[P_CY] * (y[V_Y] - u[U_VY])
    Mx = pv[P_KGAM] * y[GAM_B] + pv[P_CGAM] * (y[P_B] - u[U_PA])
    Mz = pv[P_KPSI] * y[PSI_B] + pv[P_CPSI] * (y[R_B] - u[U_RA])
    return Fy, Mx, Mz


@kernel
def parabolic_nodes_kernel(Fz, a, x_c, x, fz):
    """:func:`parabolic_footprint`'s nodes, compiled: x [m] and fz [N] of n = len(x) midpoint nodes (written)."""
    n = x.shape[0]
    c = 3.0 * Fz / (4.0 * a)
    prev = a
    cum_prev = c * (prev - prev ** 3 / (3.0 * a * a))
    for i in range(n):
        e = a - 2.0 * a * (i + 1) / n
        cum = c * (e - e ** 3 / (3.0 * a * a))
        fz[i] = cum_prev - cum
        x[i] = 0.5 * (prev + e) + x_c
        prev, cum_prev = e, cum


@kernel
def solved_nodes_kernel(Fz, length, n, rd, res, out_a, out_node, phi, x, fz):
    """The contact solve's pressure distribution on the brush's n_b = len(x) nodes, compiled (x [m], fz [N] written).

    Used when the in-plane step's last contact (F_z, length, n nodes) is the compiled solve's (route
    ``ROUTE_SAMPLED``; the solver's results ``res`` are then that contact's, bit for bit, which a table contact
    does not match).  The solve's contact nodes (x_i = -R_e phi, band position p is node (p - m) mod N; normal force
    -p_sigma of ``out_node``) sample a pressure that is linear between them and zero at the solve's interpolated
    contact edges (its leading edge ``RESULT_FRONT``, the trailing one a contact length 2a behind); the contact is
    cut into n_b equal segments that take that pressure's force over them, scaled to the nodes' F_z and shifted to
    the solve's pressure centre (:func:`node_shape_kernel`).

    Returns:
        (x_c [m] centre, 2a [m] length of the brush's footprint), or (NaN, 0) with nothing written when the contact
        is not the solve's.
    """
    na = int(n)
    if (rd[_RS_ROUTE] != _RS_SAMPLED or res[_RES_STATUS] != _SETTLED or res[_RES_NA] != n or res[_RES_FZ] != Fz
            or res[_RES_LEN] != length or na < 1):
        return np.nan, 0.0
    R_e = rd[_RS_RE]
    return node_shape_kernel(length, res[_RES_FRONT], na, int(rd[_RS_BAND_M]), R_e, out_a, out_node, phi, x,
                             fz), length


@kernel
def node_shape_kernel(length, front, na, m, R_e, out_a, out_node, phi, x, fz):
    """The solve's na contact nodes (band half-width m; the solver's out_a, out_node, phi) resampled on the brush's
    n_b = len(x) segments over the solve's contact (x [m], fz [N] written): the body of :func:`solved_nodes_kernel`,
    also the flat-road table's footprint (``models/tables.py``).

    Args:
        length: the solve's contact length [m], its edges interpolated where the tread gap crosses zero.
        front: its leading edge [m] ahead of the belt centre (the solve's ``RESULT_FRONT``; rear = front - length).

    Returns:
        x_c [m], the centre of the brush's footprint.
    """
    N = phi.shape[0]
    rear = front - length
    nb = x.shape[0]
    seg = length / nb
    # The nodal forces are samples of the ring's contact pressure at the node centres, q_i = F_i / dx: between them
    # the pressure is piecewise linear, and it falls to zero at the contact's edges, where the solve's tread gap
    # crosses zero (a smooth ring's continuous contact has no pressure step at its edges; a cell-wise constant
    # spread left one at the leading edge, where the brush stays adhesive however large the slip: |F_y(15 deg)|
    # 0.979 mu F_z at 6 kN).  The edges are the interpolated ones, not half a cell beyond the outermost nodes: a node
    # leaves the contact when its force and its gap reach zero together, and the interpolated edge is then at that
    # node on both sides of the change, so the footprint's shape is continuous in the load.  Fixed at half a cell
    # beyond the outermost node, the edge jumped by one cell when a node left (360 nodes, 3.24 kN: the pressure
    # centre of the brush's footprint moved by 1.3 mm within 4 N of load, and F_y at a fixed slip angle of 1.1 deg
    # by 7 %: the vehicle's steady circle saw it as a kink in its understeer curve).  Knots run from the front to
    # the rear: front, the na node centres, rear.  The common factor 1 / dx of q cancels in the normalisation.
    total = 0.0
    centre = 0.0
    for i in range(na):
        total -= out_node[i, _OUT_PS]
        centre -= out_node[i, _OUT_PS] * (-R_e * phi[(out_a[i] - m) % N])
    centre /= total                                      # the solve's own pressure centre (kept below)
    prev = 0.0
    for k in range(nb):
        e = front - (k + 1) * seg                        # rear edge of segment k
        cum = 0.0                                        # the pressure's integral ahead of e
        x_hi, q_hi = front, 0.0
        for j in range(na + 1):
            if j < na:
                x_lo, q_lo = -R_e * phi[(out_a[j] - m) % N], -out_node[j, _OUT_PS]
            else:
                x_lo, q_lo = rear, 0.0
            if x_lo > x_hi:                              # an edge node at the edge itself: an empty interval
                x_lo = x_hi
            if e <= x_lo:
                cum += 0.5 * (x_hi - x_lo) * (q_hi + q_lo)
            elif e < x_hi:
                q_e = q_lo + (q_hi - q_lo) * (e - x_lo) / (x_hi - x_lo)
                cum += 0.5 * (x_hi - e) * (q_hi + q_e)
            x_hi, q_hi = x_lo, q_lo
        fz[k] = cum - prev
        x[k] = front - (k + 0.5) * seg
        prev = cum
    # the segment forces sum to the nodes' F_z, and their centre is the solve's pressure centre
    x_r = 0.0
    for k in range(nb):
        fz[k] *= total / prev
        x_r += fz[k] * x[k]
    x_r /= total
    for k in range(nb):
        x[k] += centre - x_r
    return 0.5 * (front + rear) + centre - x_r


@kernel
def table_nodes_kernel(Fz, K, length, R_l, tab, x, fz):
    """The flat-road table's footprint (the solve's node shape of its two points, interpolated) on the brush's
    n_b = len(x) nodes (x [m], fz [N] written), when the in-plane contact (F_z, its slope K, length; R_l [m] the belt
    centre's height, where the table was read) is the table's.

    The table (``ring_step``'s layout; columns :data:`~tire_fmu.physics.ring_step.TAB_SHAPE` ... the normalised
    segment forces, :data:`~tire_fmu.physics.ring_step.TAB_XC` the centre / length, from the same solve as the
    point's F_z) is interpolated like ``table_lookup``: the row pair is the one whose F_z slope is K bit for bit
    with F_z between its points (a solved contact takes its K from the table too, but is caught by
    :func:`solved_nodes_kernel` first); the weight t follows from F_z.  The segment forces are F_z times the
    interpolated shape, equally spaced over the contact length about the interpolated centre.

    Returns:
        x_c [m] centre of the footprint, or NaN with nothing written when no row pair matches.
    """
    h = tab[0, 1]
    nb = x.shape[0]
    if nb != _RS_NSHAPE or tab.shape[1] < _RS_TAB_XC + 1:
        return np.nan
    # the row pair: first the one at R_l (where table_lookup took it, O(1)), else a scan of the table
    guess = int(math.floor(R_l / h)) - int(tab[0, 0]) + 1
    for j in range(-1, tab.shape[0] - 2):
        ka = guess if j == -1 else 1 + j
        if ka < 1 or ka + 1 >= tab.shape[0] or (j >= 0 and ka == guess):
            continue
        f0, f1 = tab[ka, _RS_TAB_FZ], tab[ka + 1, _RS_TAB_FZ]
        if (tab[ka, _RS_TAB_SET] == 0.0 or tab[ka + 1, _RS_TAB_SET] == 0.0 or (f1 - f0) / h != K
                or not (f1 <= Fz <= f0)):
            continue
        t = (f0 - Fz) / (f0 - f1) if f0 != f1 else 0.0
        s = 1.0 - t
        for k in range(nb):
            fz[k] = Fz * (s * tab[ka, _RS_TAB_SHAPE + k] + t * tab[ka + 1, _RS_TAB_SHAPE + k])
            x[k] = (0.5 - (k + 0.5) / nb) * length
        x_c = length * (s * tab[ka, _RS_TAB_XC] + t * tab[ka + 1, _RS_TAB_XC])
        for k in range(nb):
            x[k] += x_c
        return x_c
    return np.nan


@kernel
def layer_step_kernel(y, u, x, fz, fx0, pv, dt, h_max, fo):
    """Advance the out-of-plane state y by dt [s] with inputs u held, in n = ceil(dt / h_max) equal substeps of the
    linearly implicit midpoint rule (I - h/2 J) dy = h f(y) (the form of ``rigid_ring.midpoint_kernel``: exact
    trapezoidal for the linear sidewall and lag dynamics, A-stable), clipping the lagged brush forces after each
    substep (:func:`project_kernel`).  fo: the footprint forces (:data:`O_FY` ...) of the last substep's start.

    Returns:
        0, or LAPACK's info > 0 for a singular matrix (y is then meaningless; the caller restores it).
    """
    n_sub = max(1, int(math.ceil(dt / h_max - 1e-9)))
    h = dt / n_sub
    hh = 0.5 * h
    f = np.empty(N_STATES)
    J = np.empty((N_STATES, N_STATES))
    A = np.empty(N_STATES * N_STATES)            # column-major, as LAPACK takes it
    b = np.empty(N_STATES)
    piv = np.empty(N_STATES, dtype=LAPACK_INT)
    bound_a = sliding_bound_kernel(x, fz, u, pv)
    for _ in range(n_sub):
        rhs_kernel(y, u, x, fz, fx0, pv, f, J, fo)
        for j in range(N_STATES):
            for i in range(N_STATES):
                A[i + N_STATES * j] = (1.0 if i == j else 0.0) - hh * J[i, j]
        for i in range(N_STATES):
            b[i] = h * f[i]
        info = LAPACK_GESV(100, N_STATES, 1, A.ctypes, N_STATES, piv.ctypes, b.ctypes, N_STATES)   # 100 = ord("d")
        if info != 0:
            return info
        for i in range(N_STATES):
            y[i] += b[i]
        project_kernel(y, u[U_FZ], friction_of(pv, u[U_FZ], 0.0), bound_a)
    return 0


#: Entries of the layer's work vector (:func:`layer_kernel`): k_tx [N/m^2], R_e [m], 1 in uniform road-height mode,
#: the substep h [s], the communication step dt [s], the inputs V_y [m/s], camber [rad], yaw rate [rad/s], the
#: in-plane step's code (0: its outputs finite), the combined-slip factor F_x / F_x^pure (out), 1 + index of the
#: first non-finite layer output (out; 0: none), 1 when the footprint was the contact solve's node shape
#: (:func:`solved_nodes_kernel`; out), 2 when it was the flat-road table's stored solve shape
#: (:func:`table_nodes_kernel`), 0 the parabola; the footprint's lateral force F_y [N] for the in-plane friction
#: circle (out; ``rigid_ring.P_FYL``)
L_KTX, L_RE, L_UNIFORM, L_H, L_DT, L_VY, L_CAM, L_YAW, L_CODE, L_SCALE, L_BAD, L_NODES, L_FY = range(13)
N_LAY = 13
#: the layer's outputs after the in-plane ones in the output vector (:func:`layer_kernel`)
N_LAYER_OUT = 6
#: the low-speed floor [m/s] of the reported slips' denominator: alpha = -atan(V_y / max(|V|, V_LOW)) and
#: kappa = (R_e omega - V) / max(|V|, V_LOW).  The practice of MF 6.1's VXLOW (the MF-Tyre property file's [MODEL]
#: VXLOW, typically 1 m/s; Pacejka, Tire and Vehicle Dynamics, 3rd ed., Sec. 4.3.2's slips over |V_cx|): below it
#: the slip definitions use a regularised |V|, so that standstill and creeping give finite slips.  Only these two
#: outputs divide by the speed: the brushes' forces are lagged deflection states whose relaxation rate is |V| / a
#: (no division by V; at V = 0 the tread is a spring), so no force depends on V_LOW.  At |V| >= V_LOW bit for bit
#: the slips over |V|.
V_LOW = 1.0


@kernel
def brush_footprint_kernel(Fz, length, K, n, rd, res, out_a, out_node, phi, tab, x, fz, u, lay):
    """The brush's footprint (x, fz; u's U_XC, U_LEN, U_DX) of the in-plane contact (F_z, length, its slope K, n
    nodes): the compiled solve's node shape where the last contact is that solve's (:func:`solved_nodes_kernel`;
    lay[L_NODES] = 1), the flat-road table's stored solve shape where it is the table's (:func:`table_nodes_kernel`;
    lay[L_NODES] = 2), else Pacejka's parabola over F_z and length (:func:`parabolic_nodes_kernel`; 0)."""
    x_c, length_b = solved_nodes_kernel(Fz, length, n, rd, res, out_a, out_node, phi, x, fz)
    lay[L_NODES] = 1.0
    if np.isnan(x_c):
        length_b = length
        x_c = table_nodes_kernel(Fz, K, length, u[U_RL], tab, x, fz)
        lay[L_NODES] = 2.0
    if np.isnan(x_c):
        lay[L_NODES] = 0.0
        parabolic_nodes_kernel(Fz, 0.5 * length, 0.0, x, fz)
    else:                                            # the brush on the solve's footprint
        u[U_XC] = x_c
        u[U_LEN] = length_b
        u[U_DX] = length_b / x.shape[0]


@kernel
def nominal_shear_kernel(F_cx, fz, fx0):
    """Spread the flexible ring's nominal longitudinal force F_cx [N] over the footprint's segments in proportion to
    their normal forces fz [N] (fx0 [N] written, sum F_cx; zeros without load).

    Why (issue 22's one friction budget; a choice, the thesis is in-plane only): F_cx, the lagged Eq. (3.104)-(3.105)
    force of the contact solve, is tread shear of the same footprint as the slip forces, so each element carries its
    share before its slip deflection, g_x = f_x0,i / 2 + (c_px dx / 2) e_x, inside its own friction circle
    (:func:`footprint_kernel`; Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Sec. 3.3: the combined-slip brush
    limits the resultant shear of each element).  The share follows the pressure (one shear-to-normal ratio over the
    footprint) because the in-plane brush budgets the *net* nominal force, F_max = mu F_z - sgn(F_s) F_cx
    (:func:`~tire_fmu.physics.longitudinal.friction_kernel`): with this spread every element of a fully sliding
    footprint has the same limit left, and the sum is that budget."""
    tot = 0.0
    for k in range(fz.shape[0]):
        tot += fz[k]
    for k in range(fz.shape[0]):
        fx0[k] = F_cx * fz[k] / tot if tot > 0.0 else 0.0


@kernel
def layer_kernel(st, out_in, y, u, x, fz, fx0, pv, fo, lay, work, out, rd, res, out_a, out_node, phi, tab, pv_in):
    """The out-of-plane layer of one communication step after the in-plane step (``models/out_of_plane.py``), compiled.

    Reads the in-plane model's state st (``ring_step``'s layout: the contact at the last grid point, the belt's dz,
    omega_b and F_s, the axle height) and its outputs out_in; builds the inputs u and the footprint (x, fz): the
    contact solve's node shape (:func:`brush_footprint_kernel`: the compiled solve's, from the route vector rd and the
    solver's res, out_a, out_node, phi, or the flat-road table tab's) with the in-plane nominal force as its shear
    (:func:`nominal_shear_kernel`), and the friction law's sliding speed from the in-plane slip velocity (the in-plane
    parameter vector pv_in: R_e(F_z)); advances y by dt (:func:`layer_step_kernel`); writes the footprint's F_y
    (lay[L_FY]) and the combined-slip factor lay[L_SCALE] = F_x / F_x^pure in [0, 1] (exactly 1
    within 1e-12 of 1: the rows' lateral contributions cancel there only to rounding, and 1 keeps the in-plane step
    bit-identical); and the outputs (out_in, then F_y, M_x, M_z at the wheel centre, alpha, kappa, the brush's
    camber) into work, copied to out when lay[L_CODE] == 0 and all are finite (else lay[L_BAD]).

    Returns:
        0, or LAPACK's info > 0 (a singular integrator matrix).
    """
    c = _RS_C
    Fz, length, K, n = st[c + _C_FZ], st[c + _C_LEN], st[c + _C_K], st[c + _C_N]
    V = st[_RS_IN_V]
    lift = st[_RS_IN_RH] if lay[L_UNIFORM] != 0.0 else 0.0
    for k in range(N_INPUTS):
        u[k] = 0.0
    u[U_V] = V
    u[U_VY] = lay[L_VY]
    u[U_RA] = lay[L_YAW]
    u[U_GA] = lay[L_CAM]
    u[U_OMEGA] = st[_RS_Y + _OMEGA_B]
    # belt centre above the road: the axle at the last grid point plus the belt's dz, less the uniform lift
    u[U_RL] = st[_RS_IN_AZ] + st[_RS_AXLE_VZ] * (st[_RS_T] - st[_RS_IN_TIME]) + st[_RS_Y + 1] - lift
    if n != 0.0 and Fz > 0.0 and length > 0.0:
        a = 0.5 * length
        u[U_KAPPA] = st[_RS_Y + _F_S] / (lay[L_KTX] * 2.0 * a * a)       # kappa = F_s / C_x, Eq. (3.107)
        u[U_FZ] = Fz
        u[U_LEN] = length
        u[U_KZ] = abs(K)
        u[U_DX] = length / x.shape[0]
        u[U_VSX] = slip_velocity(pv_in, V, st[_RS_Y + _VX], st[_RS_AXLE_VX], u[U_OMEGA], Fz, n)[0]
        brush_footprint_kernel(Fz, length, K, n, rd, res, out_a, out_node, phi, tab, x, fz, u, lay)
        nominal_shear_kernel(st[_RS_Y + _F_CX], fz, fx0)
        info = layer_step_kernel(y, u, x, fz, fx0, pv, lay[L_DT], lay[L_H], fo)
        s = 1.0
        if fo[O_FXP] != 0.0:
            s = fo[O_FX] / fo[O_FXP]
            if not abs(s - 1.0) >= 1e-12:             # also NaN
                s = 1.0
            else:
                s = min(max(s, 0.0), 1.0)
        lay[L_SCALE] = s
        lay[L_FY] = fo[O_FY]
    else:
        # airborne: the brush forces decay (rhs_kernel's airborne branch)
        info = layer_step_kernel(y, u, x[:0], fz[:0], fx0[:0], pv, lay[L_DT], lay[L_H], fo)
        fo[:] = 0.0
        lay[L_SCALE] = 1.0
        lay[L_FY] = 0.0
        lay[L_NODES] = 0.0
    no = out_in.shape[0]
    for k in range(no):
        work[k] = out_in[k]
    Fy, Mx, Mz = rim_loads_kernel(y, u, pv)
    aV = max(abs(V), V_LOW)                              # the regularised |V| of the slips (V_LOW, MF's VXLOW)
    work[no] = Fy
    work[no + 1] = Mx
    work[no + 2] = Mz
    work[no + 3] = -math.atan(lay[L_VY] / aV)                                       # ISO 8855 alpha
    work[no + 4] = (lay[L_RE] * out_in[4] - V) / aV                                # practical slip, rim spin
    work[no + 5] = lay[L_CAM] + y[GAM_B]
    lay[L_BAD] = 0.0
    for k in range(no, no + N_LAYER_OUT):
        if not np.isfinite(work[k]):
            lay[L_BAD] = k + 1
            break
    if lay[L_CODE] == 0.0 and lay[L_BAD] == 0.0 and info == 0:
        for k in range(no + N_LAYER_OUT):
            out[k] = work[k]
    return info


class WheelInputs(NamedTuple):
    """Kinematics of the rim and the in-plane quantities the out-of-plane layer takes per step (SI, C-axis).

    Attributes:
        V: forward speed of the wheel centre along the wheel heading [m/s] (signed; < 0 reversing).
        V_y: lateral velocity of the wheel centre [m/s] (slip angle alpha = -atan(V_y / |V|), :func:`lateral_velocity`).
        r_a: yaw rate of the rim about z [rad/s]; p_a: roll rate of the rim about x [rad/s].
        gamma_a: camber of the rim about +x relative to the road normal [rad] (> 0: top leans to -y).
        Omega: belt spin about +y [rad/s] (gyroscopic coupling).
        kappa: longitudinal slip of the in-plane brush, F_s / C_x [-] (0 free rolling).
        R_l: loaded radius = height of the belt centre above the road [m].
    """

    V: float
    V_y: float = 0.0
    r_a: float = 0.0
    p_a: float = 0.0
    gamma_a: float = 0.0
    Omega: float = 0.0
    kappa: float = 0.0
    R_l: float = 0.3


def lateral_velocity(alpha: float, V: float) -> float:
    """Lateral velocity V_y [m/s] of the wheel centre that gives the slip angle alpha [rad] at speed V [m/s]."""
    return -abs(V) * math.tan(alpha)


class OutOfPlaneRing:
    """Right-hand side, Jacobian, rim loads and steady state of the out-of-plane rigid ring (:func:`rhs_kernel`).

    Args:
        params: out-of-plane parameters (:func:`tire_fmu.parameters.out_of_plane.derive_out_of_plane`).
        airborne_time: decay time [s] of the brush forces without contact (the in-plane model uses its step h).
    """

    def __init__(self, params: OutOfPlaneParameters, airborne_time: float = 1e-3):
        self.params = params
        self.airborne_time = float(airborne_time)
        self.pv = self.parameter_vector()

    def parameter_vector(self) -> np.ndarray:
        """The parameters as the kernels take them (:data:`P_MB` ...), shape (:data:`N_PARAMS`,)."""
        p = self.params
        return np.array([p.m_b, p.I_bx, p.I_bz, p.I_by, p.K_y, p.C_y, p.K_psi, p.C_psi, p.K_gamma, p.C_gamma,
                         p.c_py, p.c_px, p.w_tread, p.mu, p.eps_gamma, p.R_0, self.airborne_time, *p.friction_law],
                        dtype=float)

    @staticmethod
    def input_vector(w: WheelInputs, fp: Footprint | None) -> np.ndarray:
        """The kernels' input vector (:data:`U_V` ...) of the wheel inputs and the footprint (None: airborne)."""
        u = np.zeros(N_INPUTS)
        u[[U_V, U_VY, U_RA, U_PA, U_GA, U_OMEGA, U_KAPPA, U_RL]] = (w.V, w.V_y, w.r_a, w.p_a, w.gamma_a, w.Omega,
                                                                    w.kappa, w.R_l)
        u[U_VSX] = -w.kappa * w.V                    # the steady slip velocity of the slip kappa (no in-plane state)
        if fp is not None and len(fp.x):
            u[[U_FZ, U_LEN, U_KZ, U_XC, U_DX]] = (fp.Fz, 2.0 * fp.a, fp.K_z, fp.x_c, fp.node_length)
        return u

    @staticmethod
    def _arrays(fp: Footprint | None):
        if fp is None:
            e = np.zeros(0)
            return e, e, e
        return (np.ascontiguousarray(fp.x, dtype=float), np.ascontiguousarray(fp.fz, dtype=float),
                np.ascontiguousarray(fp.fx, dtype=float))

    def rhs_and_jacobian(self, y: np.ndarray, w: WheelInputs, fp: Footprint | None
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(f, J, footprint outputs) at state y, shapes (8,), (8, 8), (N_OUT,) (:func:`rhs_kernel`)."""
        f, J, fo = np.empty(N_STATES), np.empty((N_STATES, N_STATES)), np.empty(N_OUT)
        rhs_kernel(np.ascontiguousarray(y, dtype=float), self.input_vector(w, fp), *self._arrays(fp), self.pv,
                   f, J, fo)
        return f, J, fo

    def rim_loads(self, y: np.ndarray, w: WheelInputs) -> tuple[float, float, float]:
        """(F_y [N], M_x [N.m], M_z [N.m]) on the rim at the wheel centre (C-axis, :func:`rim_loads_kernel`)."""
        return rim_loads_kernel(np.ascontiguousarray(y, dtype=float), self.input_vector(w, None), self.pv)

    def project_state(self, y: np.ndarray, w: WheelInputs, fp: Footprint | None) -> np.ndarray:
        """Clip the lagged brush forces in place (:func:`project_kernel`, :func:`sliding_bound_kernel`) and return y."""
        u = self.input_vector(w, fp)
        x, fz, _ = self._arrays(fp)
        project_kernel(y, u[U_FZ], friction_of(self.pv, u[U_FZ], 0.0), sliding_bound_kernel(x, fz, u, self.pv))
        return y

    def steady_state(self, w: WheelInputs, fp: Footprint, y0: np.ndarray | None = None) -> np.ndarray:
        """The state with dy/dt = 0 for constant inputs (scipy ``root``, hybr with the kernel's Jacobian).

        Raises:
            RuntimeError: no convergence (e.g. beyond the friction limit, where no steady state exists).
        """
        y = np.zeros(N_STATES) if y0 is None else np.array(y0, dtype=float)
        y[V_Y], y[R_B], y[P_B] = w.V_y, w.r_a, w.p_a
        sol = root(lambda s: self.rhs_and_jacobian(s, w, fp)[0], y,
                   jac=lambda s: self.rhs_and_jacobian(s, w, fp)[1], method="hybr", options={"xtol": 1e-13})
        if not sol.success:
            raise RuntimeError(f"no steady out-of-plane state: {sol.message}")
        return sol.x

    def contact_lateral_stiffness(self, R_l: float, Fz: float = 0.0) -> float:
        """Static lateral stiffness [N/m] of the belt's foot point against the rim (no footprint):
        1 / (1 / K_y + R_l^2 / (K_gamma - R_l F_z)), the series of the n = 0 and n = 1 sidewall springs."""
        p = self.params
        return 1.0 / (1.0 / p.K_y + R_l ** 2 / (p.K_gamma - R_l * Fz))
