"""Rigid ring (belt) on the 3-DOF sidewall spring-damper of a prescribed rim (thesis Sec. 3.2.3, Fig. 3.4).

Equations of motion (3.110)-(3.112) for the belt and (3.114) for the rim spin, in the package frame (x
forward, z up, y to the left; see :mod:`tire_fmu.models.coupled` for the modelling choices).  The rim centre
(the axle) is prescribed, so (3.113) is not integrated.  The state vector is

    y = (dx, dz, vx, vz, theta_r, omega_b, omega_a, F_cx, F_s)

with dx = x_b - x_a, dz = z_b - z_a the belt's displacement relative to the rim, (vx, vz) the belt's
absolute velocity, theta_r = theta_b - theta_a, omega_b, omega_a the belt and rim spins, F_cx the lagged
nominal contact force of Eq. (3.105) and F_s the lagged linear brush force of longitudinal slip, C_x kappa'
(modelling choice 4).  The tread transmits F_cx + F_slip, with F_slip the friction-limited brush force of
F_s (:mod:`.longitudinal`).  The belt carries the contact's rolling moment M_y (3.109) plus the hysteresis
rolling-resistance moment M_rr = -C_rr F_z R_e tanh(R_e omega_b / V_RR) (modelling choice 7).

Compiled: the right-hand side and Jacobian (:func:`ring_rhs_kernel`), the tread force (:func:`tread_force_kernel`),
the return mapping of the sliding tread (:func:`project_kernel`), the rim loads (:func:`rim_loads_kernel`) and the
linearly implicit midpoint step with its 9 x 9 solve (:func:`midpoint_kernel`) are numba kernels (GIL released,
cached, see :mod:`._jit`) over a parameter vector (:data:`P_MB` ...) and a contact vector (:data:`C_FZ` ...);
:class:`RigidRing` calls them from Python, and the model's compiled communication step
(:mod:`.ring_step`) calls them in its grid loop.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np
from scipy.optimize import brentq

from ..parameters import TireParameters
from ..numerics._jit import LAPACK_GESV, LAPACK_INT, kernel
from .friction import mu_kernel
from .longitudinal import (RollingResistance, brush_kernel, brush_linear_force, friction_kernel, friction_limit,
                           rolling_resistance_kernel, rolling_resistance_moment)

#: Indices of the state vector.
DX, DZ, VX, VZ, THETA_R, OMEGA_B, OMEGA_A, F_CX, F_S = range(9)
N_STATES = 9

#: Entries of the parameter vector of the kernels (:meth:`RigidRing.parameter_vector`): belt mass [kg], sidewall
#: stiffness and damping (x, z, rotation), belt and rim inertia [kg.m^2], R_e [m], gravity [m/s^2], airborne
#: decay time [s], k_tx [N/m^2], C_rr [-], mu [-], the combined-slip factor [-] of the longitudinal slip force
#: (issue 22: F_x / F_x^pure of the out-of-plane brush, lagged one communication step; exactly 1 in plane),
#: (issue 24) the contact's vertical damping c_cz [N.s/m], the belt's static imbalance m e [kg.m] and its angle [rad],
#: the friction law's kinetic ratio [-], decay speed [m/s], load slope [-] and nominal load [N] (:mod:`.friction`), and
#: the effective rolling radius law R_e(F_z) = a - b atan(c F_z) - d F_z of the brush slip (a [m], b [m], c [1/N],
#: d [m/N]; :func:`rolling_radius_kernel`; issue 24).  P_RE is the lever arm of the tread force (Eq. 3.112).
#: P_FYL, P_VSY (issue 22, the whole contact force in one friction circle; both exactly 0 in plane): the lateral
#: contact force [N] of the out-of-plane footprint brush of the last communication step, and the lateral sliding
#: speed [m/s] of the wheel (its lateral velocity) that the friction law adds to the longitudinal one
#: (:func:`combined_tread_force_kernel`).
(P_MB, P_KBX, P_CBX, P_KBZ, P_CBZ, P_KBT, P_CBT, P_IBY, P_IAY, P_RE, P_G, P_TAIR, P_KTX, P_CRR,
 P_MU, P_FXS, P_CCZ, P_IMB, P_IMBA, P_MUK, P_VMU, P_MUFZ, P_FZ0, P_REA, P_REB, P_REC, P_RED, P_FYL, P_VSY) = range(29)
N_PARAMS = 29

#: Entries of the contact vector of the kernels (the fields of :class:`ContactForces`, n as a float).
C_FZ, C_FXN, C_MY, C_LEN, C_K, C_N = range(6)
N_CONTACT = 6


class ContactForces(NamedTuple):
    """Resultant of the flexible ring's contact on the belt, as the rigid ring uses it.

    Attributes:
        Fz: vertical contact force [N] (> 0 carrying load), Eq. (3.103).
        Fxn: nominal longitudinal force [N], Eq. (3.104) (forward positive).
        My: rolling moment about +y [N.m], Eq. (3.109).
        length: contact length [m] (2a of the relaxation length sigma_t = a).
        K: tangent vertical stiffness dFz/dR_l [N/m] (< 0: the force grows as the loaded radius shrinks).
        n: number of nodes in contact (0 airborne).
    """

    Fz: float
    Fxn: float
    My: float
    length: float
    K: float
    n: int

    @classmethod
    def none(cls) -> "ContactForces":
        """No contact (the tire is clear of the road)."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0, 0)


class FrictionLimitError(ValueError):
    """No steady rolling state: the longitudinal force it needs exceeds the tread's friction limit."""


class TreadForce(NamedTuple):
    """Longitudinal force the tread transmits to the belt, F_x = F_cx + F_slip, and its partial derivatives.

    Attributes:
        Fx: F_cx + F_slip [N].
        dF_cx, dF_s: dF_x/dF_cx and dF_x/dF_s [-] (F_s the linear brush force).
        dFz: dF_x/dF_z [-] (through the friction limit).
        dv: dF_x/dv_s [N.s/m] (through the friction limit's sliding speed, :mod:`.friction`).
        sliding: the slip force is at its friction limit (full sliding).
    """

    Fx: float
    dF_cx: float
    dF_s: float
    dFz: float
    dv: float
    sliding: bool


#: half-width [m] of the first bracket of the static belt displacement around the previous iteration's
#: (:meth:`RigidRing._static_dz`); the search falls back to the whole range when the root is not inside
STATIC_GUESS_BRACKET = 1e-6


class RigidRing:
    """Right-hand side and Jacobian of the rigid-ring equations with a prescribed axle.

    Args:
        params: tire parameter set (masses, inertias, sidewall stiffness and damping of Table 3.4).
        R_e: lever arm of the tread force on the belt [m] (Eq. 3.112; the ring mean radius R), and the effective
            rolling radius of the brush slip unless ``rolling_radius`` is given.
        gravity: gravity acting on the belt mass [m/s^2] (0 by default, modelling choice 6).
        airborne_time: time constant [s] with which the tread forces decay without contact (the integrator's
            step h: they vanish within one step).
        rolling_radius: coefficients (a [m], b [m], c [1/N], d [m/N]) of the effective rolling radius of the brush
            slip, R_e(F_z) = a - b atan(c F_z) - d F_z (:func:`rolling_radius_kernel`, modelling choice 3 of
            :mod:`tire_fmu.models.coupled`); None: the constant R_e.
    """

    def __init__(self, params: TireParameters, R_e: float, gravity: float, airborne_time: float,
                 rolling_radius: tuple[float, float, float, float] | None = None):
        self.params = params
        self.R_e = R_e
        self.rolling_radius = (float(R_e), 0.0, 0.0, 0.0) if rolling_radius is None else tuple(
            float(x) for x in rolling_radius)
        self.gravity = gravity
        self.airborne_time = airborne_time
        self.k_tx = params.k_tx                      # longitudinal tread stiffness per unit length, Eq. (3.108)
        self.C_rr = params.C_rr                      # hysteresis rolling resistance (0: the thesis's model)
        self.pv = self.parameter_vector()            # the kernels' parameter vector

    def slip_stiffness(self, c: ContactForces) -> tuple[float, float]:
        """(C_x [N], C_tx [N/m]) of the contact c: C_x = k_tx 2 a^2 (Eq. 3.107), C_tx = k_tx 2a (3.108)."""
        a = 0.5 * c.length
        return self.k_tx * 2.0 * a * a, self.k_tx * c.length

    def rolling_resistance(self, c: ContactForces, omega_b: float) -> RollingResistance | None:
        """Hysteresis rolling-resistance moment on the belt (:mod:`.longitudinal`); None when C_rr = 0 or airborne.

        None (rather than a zero moment) keeps the thesis's model bit for bit at C_rr = 0.

        Args:
            c: contact forces (F_z).
            omega_b: belt spin [rad/s].
        """
        if not self.C_rr or not c.n:
            return None
        return rolling_resistance_moment(self.C_rr, c.Fz, self.R_e, omega_b)

    def tread_force(self, F_cx: float, F_s: float, c: ContactForces, v_s: float = 0.0) -> TreadForce:
        """Longitudinal tread force F_cx + F_slip on the belt, F_slip = brush(F_s) limited by mu(F_z, v_s) F_z.

        Args:
            F_cx: lagged nominal force of the flexible ring [N] (Eq. 3.105).
            F_s: lagged linear brush force C_x kappa' [N].
            c: contact forces (F_z sets the friction limit; no contact, no slip force).
            v_s: slip (sliding) velocity of the contact [m/s] (:mod:`.friction`).
        """
        return TreadForce(*tread_force_kernel(self.pv, float(F_cx), float(F_s), float(c.Fz), float(c.n),
                                              float(v_s)))

    def effective_radius(self, Fz: float) -> float:
        """Effective rolling radius R_e(F_z) [m] of the brush slip at the load F_z [N] (:func:`rolling_radius_kernel`).
        """
        return rolling_radius_kernel(self.pv, float(Fz))[0]

    def parameter_vector(self) -> np.ndarray:
        """The parameters as the kernels take them (:data:`P_MB` ...), shape (:data:`N_PARAMS`,)."""
        p = self.params
        pv = np.empty(N_PARAMS)
        pv[[P_MB, P_KBX, P_CBX, P_KBZ, P_CBZ, P_KBT, P_CBT, P_IBY, P_IAY]] = (
            p.m_b, p.k_bx, p.c_bx, p.k_bz, p.c_bz, p.k_btheta, p.c_btheta, p.I_by, p.I_ay)
        pv[[P_RE, P_G, P_TAIR, P_KTX, P_CRR, P_MU]] = (self.R_e, self.gravity, self.airborne_time, self.k_tx,
                                                       self.C_rr, p.mu)
        pv[P_FXS] = 1.0                              # no out-of-plane slip: the pure longitudinal brush
        pv[[P_FYL, P_VSY]] = 0.0                     # no lateral force, no lateral sliding (issue 22)
        pv[[P_CCZ, P_IMB, P_IMBA]] = (p.c_cz, p.imbalance, p.imbalance_angle)     # issue 24 (0: the former model)
        pv[[P_MUK, P_VMU, P_MUFZ, P_FZ0]] = (p.mu_kinetic_ratio, p.mu_decay_speed, p.mu_load_slope, p.F_z0)
        pv[[P_REA, P_REB, P_REC, P_RED]] = self.rolling_radius
        return pv

    def rhs_and_jacobian(self, y: np.ndarray, vxa: float, vza: float, V: float, T: float,
                         c: ContactForces, vroad: float = 0.0, psi: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """f(y) = dy/dt and its Jacobian df/dy for the contact c at the current belt position (:func:`ring_rhs_kernel`).

        Args:
            y: state (see module docstring), shape (9,).
            vxa, vza: axle velocity [m/s].
            V: speed over the road surface [m/s].
            T: drive torque on the rim [N.m].
            c: contact forces on the belt.
            vroad: vertical velocity of the road under the tire [m/s] (the contact damper's reference).
            psi: rim rotation angle [rad] that places the imbalance; None: without the imbalance's forcing (the
                linearised modes of the unforced tire).

        Returns:
            (f, J), shapes (9,) and (9, 9).
        """
        f = np.empty(N_STATES)
        J = np.empty((N_STATES, N_STATES))
        pv = self.pv
        if psi is None and pv[P_IMB] != 0.0:
            pv = pv.copy()
            pv[P_IMB] = 0.0
        ring_rhs_kernel(np.ascontiguousarray(y, dtype=float), float(vxa), float(vza), float(vroad),
                        0.0 if psi is None else float(psi), float(V), float(T), contact_vector(c), pv, f, J)
        return f, J

    def project_state(self, y: np.ndarray, c: ContactForces) -> np.ndarray:
        """Return y with the linear brush force F_s clipped to the sliding boundary |F_s| <= 3 F_max.

        Return mapping of the sliding tread (see :mod:`.longitudinal`, :func:`project_kernel`): a step that crosses
        into full sliding ends on the boundary, so F_s is bounded by 3 F_max at every grid point even at standstill,
        where no relaxation pulls it back.  y is modified in place and returned.

        Args:
            y: state after a step, shape (9,) (float64, contiguous).
            c: contact forces of that step.
        """
        project_kernel(y, float(c.Fz), float(c.n), self.pv)
        return y

    def contact_column(self, y: np.ndarray, c: ContactForces) -> np.ndarray:
        """d f / d(belt height) through the contact alone, shape (9,): the column a moving rim adds.

        The contact depends on the belt's absolute height z_a + dz, the sidewall on dz only; a free rim
        (:func:`tire_fmu.models.modes.free_rim_matrix`) needs the contact part of the dz column.
        """
        p = self.params
        tf = self.tread_force(y[7], y[8], c)     # the sliding-speed term of the friction law left out (dF/dv_s)
        col = np.zeros(9)
        col[2] = tf.dFz * c.K / p.m_b
        col[3] = c.K / p.m_b
        col[5] = -self.R_e * tf.dFz * c.K / p.I_by
        rr = self.rolling_resistance(c, y[OMEGA_B])
        if rr is not None:
            col[5] += rr.dFz * c.K / p.I_by
        return col

    def static_state(self, contact_at: Callable[[float, float], ContactForces], V: float, T: float,
                     dz_min: float) -> tuple[np.ndarray, ContactForces]:
        """Steady-rolling equilibrium of the belt for a fixed axle (all accelerations and rates zero).

        Solves k_bz dz + c_bz w dx = F_z(dz) - m_b g and -k_bx dx + c_bx w dz + F_x = 0 (Eqs. 3.110-3.111 at
        rest in the rotating frame) with the belt torque balance F_x R_e = M_y + M_rr + T at theta_r = -T / k_btheta
        (M_rr the hysteresis rolling resistance), iterating on the spin with the steady slip.

        Args:
            contact_at: contact forces as a function of (dx [m], dz [m]).
            V: rolling speed [m/s]; T: drive torque [N.m].
            dz_min: lowest belt displacement searched [m] (the penetration limit).

        Returns:
            (y, c): the state (belt velocities 0) and the contact forces there.
        """
        p = self.params
        w = V / self.rolling_radius[0]  # rim spin of the rotating dampers, corrected for the steady slip below
        dx = 0.0
        theta_r = -T / p.k_btheta
        dz = None
        for _ in range(8):
            dz = self._static_dz(contact_at, dx, w, dz_min, dz)
            c = contact_at(dx, dz)
            Fx = (self._rolling_moment(c, w) + T) / self.R_e   # belt torque balance, theta_r = -T / k_btheta
            w_new = self._steady_slip(c, Fx, V, T)[1]
            dx_new = (Fx + p.c_bx * w_new * dz) / p.k_bx
            done = abs(dx_new - dx) < 1e-14 and abs(w_new - w) <= 1e-15 * max(abs(w), 1.0)
            dx, w = dx_new, w_new
            if done:
                break
        c = contact_at(dx, dz)
        Fx = (self._rolling_moment(c, w) + T) / self.R_e
        F_s, w = self._steady_slip(c, Fx, V, T)
        return np.array([dx, dz, 0.0, 0.0, theta_r, w, w, c.Fxn, F_s]), c

    def _rolling_moment(self, c: ContactForces, omega_b: float) -> float:
        """Rolling moment on the belt [N.m]: the contact's (3.109) plus the hysteresis moment at spin omega_b."""
        rr = self.rolling_resistance(c, omega_b)
        return c.My if rr is None else c.My + rr.M

    def _steady_slip(self, c: ContactForces, Fx: float, V: float, T: float) -> tuple[float, float]:
        """(F_s [N], omega [rad/s]): the linear brush force and the spin that transmit F_x [N] in steady rolling.

        The slip force F_x - F_cx (F_cx = F_cxn in steady state) is the brush force of F_s = C_x kappa, so
        F_s is its inverse and the steady slip velocity V_sx = -F_s |V| / (C_tx sigma_t) = -kappa |V| (any sign of V;
        at V = 0 no slip: the standing tread carries F_s as a spring); the spin is (V - V_sx) / R_e(F_z).

        Without contact there is no tread force: F_s = 0 and the spin is V / R_e, whatever the torque (as
        before the friction limit; the torque spins the wheel up once stepping starts).

        Raises:
            FrictionLimitError: in contact, the slip force is at or beyond the friction limit (no steady state).
        """
        p = self.params
        F_cx = c.Fxn
        F_slip = Fx - F_cx                             # the slip force the tread must transmit
        sigma = 0.5 * c.length
        C_tx = self.k_tx * c.length
        steady = V != 0 and C_tx > 0                   # standstill: the tread holds F_s as a spring, no slip
        F_s = V_sx = 0.0
        if F_slip != 0.0 and c.n:
            # the friction law depends on the sliding speed V_sx, which the steady F_s sets: fixed point from
            # V_sx = 0 (the static mu; converges in a few passes, |dmu/dV_sx| V_sx << mu at steady slips)
            for _ in range(50):
                mu = mu_kernel(p.mu, p.mu_kinetic_ratio, p.mu_decay_speed, p.mu_load_slope, p.F_z0, c.Fz, V_sx)[0]
                F_max = friction_limit(mu, c.Fz, F_slip, F_cx)[0]
                try:
                    F_s = brush_linear_force(F_slip, F_max)
                except ValueError:
                    raise FrictionLimitError(
                        f"drive torque {T:g} N.m needs a slip force of {F_slip:.6g} N, at or beyond the friction "
                        f"limit mu F_z - sgn F_cx = {F_max:.6g} N (mu = {mu:g}, F_z = {c.Fz:.6g} N): "
                        "the wheel spins up or locks, there is no steady rolling state") from None
                V_new = -F_s * abs(V) / (C_tx * sigma) if steady else 0.0   # dF_s/dt = 0: kappa = -V_sx / |V|
                if V_new == V_sx:
                    break
                V_sx = V_new
        return F_s, (V - V_sx) / rolling_radius_kernel(self.pv, c.Fz if c.n else 0.0)[0]

    def _static_dz(self, contact_at, dx: float, w: float, dz_min: float, guess: float | None = None) -> float:
        """Vertical belt displacement [m] of the static equilibrium at a given dx.

        ``guess``: the root at the previous (dx, w) of :meth:`static_state`'s iteration, which moves it by
        micrometres: the root is first bracketed within :data:`STATIC_GUESS_BRACKET` of it, so that the contact
        solves stay next to each other (warm starts of a few Newton iterations instead of new contact sets).
        """
        p = self.params
        g = self.gravity

        def resid(dz):
            cc = contact_at(dx, dz)
            return p.k_bz * dz + p.c_bz * w * dx - cc.Fz + p.m_b * g
        if guess is not None:
            lo, hi = max(guess - STATIC_GUESS_BRACKET, dz_min), guess + STATIC_GUESS_BRACKET
            if resid(lo) < 0 < resid(hi):
                return brentq(resid, lo, hi, xtol=1e-13, rtol=1e-15, maxiter=200)
        # resid is increasing in dz: bracket between a belt 10 mm below the rim centre (or at the
        # penetration limit) and the sidewall deflection that carries the largest possible contact force
        lo = max(-0.01, dz_min)
        F_lo = contact_at(dx, lo).Fz
        hi = (F_lo + p.m_b * g + abs(p.c_bz * w * dx)) / p.k_bz + 1e-9
        if resid(lo) >= 0:
            return lo
        return brentq(resid, lo, hi, xtol=1e-13, rtol=1e-15, maxiter=200)

    def rim_loads(self, y: np.ndarray, vxa: float, vza: float) -> tuple[float, float, float]:
        """(Fx [N], Fz [N], My [N.m]): the sidewall's forces and torque on the rim (Eqs. 3.110-3.112, 3.114)."""
        return rim_loads_kernel(np.ascontiguousarray(y, dtype=float), float(vxa), float(vza), self.pv)


def jacobian_base(params: TireParameters, R_e: float) -> np.ndarray:
    """Entries of the rigid ring's Jacobian that depend on the parameters only, shape (9, 9) (:func:`_jacobian_base`).

    Args:
        params: tire parameter set.
        R_e: effective rolling radius [m].
    """
    J = np.empty((N_STATES, N_STATES))
    _jacobian_base(RigidRing(params, R_e, 0.0, 1.0).pv, J)
    return J


def contact_vector(c: ContactForces) -> np.ndarray:
    """The contact forces as the kernels take them (:data:`C_FZ` ...), shape (:data:`N_CONTACT`,)."""
    return np.array([c.Fz, c.Fxn, c.My, c.length, c.K, c.n], dtype=float)


# ---- compiled kernels ------------------------------------------------------------------------------------------
@kernel
def rolling_radius_kernel(pv, Fz):
    """(R_e [m], dR_e/dF_z [m/N]): the brush slip's effective rolling radius a - b atan(c F_z) - d F_z (F_z >= 0).

    The coefficients (pv[P_REA] ...) are fitted to the kinematic rolling radius of the flexible ring's footprint
    (:mod:`tire_fmu.models.rolling_radius`); b = c = d = 0 is a constant R_e = a (the thesis's R_e = R).
    """
    F = max(Fz, 0.0)
    b, c, d = pv[P_REB], pv[P_REC], pv[P_RED]
    R_e = pv[P_REA] - b * math.atan(c * F) - d * F
    dR = -(b * c / (1.0 + (c * F) ** 2) + d) if Fz > 0.0 else 0.0
    return R_e, dR


@kernel
def friction_of(pv, Fz, v_s):
    """(mu, dmu/dF_z, dmu/dv_s) of the friction law (:mod:`.friction`) with the parameters of pv."""
    return mu_kernel(pv[P_MU], pv[P_MUK], pv[P_VMU], pv[P_MUFZ], pv[P_FZ0], Fz, v_s)


@kernel
def tread_force_kernel(pv, F_cx, F_s, Fz, n, v_s):
    """:meth:`RigidRing.tread_force` as a tuple (F_x, dF_x/dF_cx, dF_x/dF_s, dF_x/dF_z, dF_x/dv_s, sliding).

    Args:
        pv: parameter vector (the friction law); F_cx, F_s: the lagged forces [N]; Fz: contact force [N]; n: nodes
        in contact; v_s: slip velocity of the contact [m/s] (the friction law's sliding speed).
    """
    if n == 0.0:
        return F_cx, 1.0, 0.0, 0.0, 0.0, True
    mu, dmu_dFz, dmu_dv = friction_of(pv, Fz, v_s)
    F_max, dmax_dFz, dmax_dFcx = friction_kernel(mu, Fz, F_s, F_cx)
    F, dF_lin, dF_max, sliding = brush_kernel(F_s, F_max)
    if F_max > 0.0:
        # the friction limit mu(F_z, v_s) F_z - sgn F_cx: the law's own load and sliding-speed dependence
        Fz_p = max(Fz, 0.0)
        dmax_dFz += dmu_dFz * Fz_p
        dmax_dv = dmu_dv * Fz_p
    else:
        dmax_dv = 0.0
    return F_cx + F, 1.0 + dF_max * dmax_dFcx, dF_lin, dF_max * dmax_dFz, dF_max * dmax_dv, sliding


@kernel
def combined_tread_force_kernel(pv, F_cx, F_s, Fz, n, v_s):
    """:func:`tread_force_kernel` inside the friction circle it shares with the lateral contact force (issue 22).

    The whole contact force (F_x, F_y) shares one friction limit (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012,
    Sec. 3.3, combined slip of the brush: one Coulomb limit on the resultant shear of each tread element; isotropic
    friction, so a circle, not an ellipse).  With the out-of-plane layer's footprint brush of the last communication
    step (``tire_fmu.physics.out_of_plane``; lagged one step, explicit coupling):

    1. one sliding speed: the friction law takes the combined v = hypot(v_s, V_y) of the longitudinal slip velocity
       v_s and the wheel's lateral velocity V_y = pv[P_VSY] (the footprint brush takes the same);
    2. the nominal force F_cx of the flexible ring (Eq. 3.104) uses the budget first, element by element: the
       footprint carries it as shear of its elements ahead of their slip deflection (``nominal_shear_kernel``), and
       the whole tread force F_cx + F_slip is scaled by the footprint's s = F_x / F_x^pure = pv[P_FXS] (an element
       that slides under the lateral deflection scales its nominal shear with its slip shear);
    3. the resultant is then clipped to the circle: abs(F_x) <= sqrt((mu F_z)^2 - F_y^2) with F_y = pv[P_FYL]
       (the footprint's lateral force, which is inside the circle element by element).  Why the clip: the in-plane
       brush is Pacejka's closed form over the parabola, the footprint brush runs on the contact solve's flatter
       pressure, whose leading elements still adhere at the parabola's full-sliding slip, so F_x^pure there is
       below mu F_z while the in-plane force saturates at it, and s alone let the resultant reach 1.010 mu F_z
       (combined_slip, constant mu, 8 deg, kappa = 0.2).  The clip takes the remainder of the circle for F_x: the
       lateral force, which the lateral brush builds on the same elements first, keeps its value.

    s == 1, F_y == 0 and V_y == 0 (no side slip or camber, or no out-of-plane layer) return
    :func:`tread_force_kernel`'s numbers untouched, so the in-plane model stays bit-identical.
    """
    v_y = pv[P_VSY]
    v_c = math.hypot(v_s, v_y) if v_y != 0.0 else v_s
    Fx, dF_cx, dF_s, dFz, dv, sliding = tread_force_kernel(pv, F_cx, F_s, Fz, n, v_c)
    dvc = v_s / v_c if (v_y != 0.0 and v_c > 0.0) else 1.0       # dv_c / dv_s
    if v_y != 0.0:
        dv = dv * dvc
    s = pv[P_FXS]
    if s != 1.0:
        Fx = s * Fx
        dF_cx = s * dF_cx
        dF_s = s * dF_s
        dFz = s * dFz
        dv = s * dv
    F_y = pv[P_FYL]
    if F_y != 0.0 and n != 0.0:
        mu, dmu_dFz, dmu_dv = friction_of(pv, Fz, v_c)
        Fz_p = max(Fz, 0.0)
        R = mu * Fz_p
        lim = math.sqrt(max(R * R - F_y * F_y, 0.0))
        if abs(Fx) > lim:
            sg = math.copysign(1.0, Fx)
            Fx = sg * lim
            dF_cx = 0.0
            dF_s = 0.0
            if lim > 0.0:
                dR_dFz = (mu + dmu_dFz * Fz_p) if Fz > 0.0 else 0.0
                dFz = sg * R * dR_dFz / lim
                dv = sg * R * dmu_dv * Fz_p * dvc / lim
            else:
                dFz = 0.0
                dv = 0.0
    return Fx, dF_cx, dF_s, dFz, dv, sliding


@kernel
def slip_velocity(pv, V, vx, vxa, wb, Fz, n):
    """(V_sx [m/s], R_e [m], dR_e/dF_z [m/N]): the contact's slip velocity V + vx - vxa - R_e(F_z) omega_b."""
    R_e, dR = rolling_radius_kernel(pv, Fz if n != 0.0 else 0.0)
    return V + vx - vxa - R_e * wb, R_e, dR


@kernel
def _jacobian_base(pv, J):
    """Write the parameter-only entries of the Jacobian into J (9, 9), zeros elsewhere."""
    mb = pv[P_MB]
    J[:, :] = 0.0
    J[0, 2] = 1.0
    J[1, 3] = 1.0
    J[2, 0] = -pv[P_KBX] / mb
    J[2, 2] = -pv[P_CBX] / mb
    J[3, 3] = -pv[P_CBZ] / mb
    J[4, 5] = 1.0
    J[4, 6] = -1.0
    J[5, 4] = -pv[P_KBT] / pv[P_IBY]
    J[5, 5] = -pv[P_CBT] / pv[P_IBY]
    J[5, 6] = pv[P_CBT] / pv[P_IBY]
    J[6, 4] = pv[P_KBT] / pv[P_IAY]
    J[6, 5] = pv[P_CBT] / pv[P_IAY]
    J[6, 6] = -pv[P_CBT] / pv[P_IAY]


@kernel
def _tread_rows(J, pv, dFx_dz, dFv, R_s, dF_cx, dF_s):
    """Add the tread force's entries to rows 2 and 5 (belt x, belt spin) of J: F_x depends on the belt height
    (dFx_dz, through F_z and R_e(F_z)), the belt velocity and spin (dFv, through the sliding speed
    v_s = V + vx - vxa - R_s omega_b) and the lagged forces F_cx, F_s; row 5 sees it through the lever -R_e."""
    for row, scale in ((2, 1.0 / pv[P_MB]), (5, -pv[P_RE] / pv[P_IBY])):
        J[row, 1] += dFx_dz * scale
        J[row, 2] += dFv * scale
        J[row, 5] -= dFv * R_s * scale
        J[row, 7] += dF_cx * scale
        J[row, 8] += dF_s * scale


@kernel
def _lag_rows(J, hold, n, rate, C_tx, dv_dz, R_s, t_air):
    """Rows 7 and 8 of J (the lagged tread forces F_cx, F_s, Eq. 3.105 form): held on the sliding boundary, in
    contact (the slip velocity's dependence on belt height dv_dz, velocity and spin through R_s), or airborne."""
    if hold:
        J[7, 7] = -rate
    elif n != 0.0:
        J[7, 7] = -rate
        J[8, 1] = -C_tx * dv_dz
        J[8, 2] = -C_tx
        J[8, 5] = C_tx * R_s
        J[8, 8] = -rate
    else:
        J[7, 7] = J[8, 8] = -1.0 / t_air


@kernel
def ring_rhs_kernel(y, vxa, vza, vroad, psi, V, T, c, pv, f, J):
    """f(y) = dy/dt and df/dy of Eqs. (3.110)-(3.114) with the longitudinal terms (compiled, GIL released).

    Args:
        y: state (see module docstring), shape (9,).
        vxa, vza, vroad: axle and road vertical velocity [m/s] (:func:`contact_damping_kernel`); psi: rim angle [rad]
            (:func:`imbalance_kernel`); V: speed over the road surface [m/s]; T: drive torque on the rim [N.m].
        c: contact vector (:data:`C_FZ` ...), shape (6,); pv: parameter vector (:data:`P_MB` ...).
        f: output, shape (9,); J: output, shape (9, 9).
    """
    mb, k_bx, c_bx, k_bz, c_bz = pv[P_MB], pv[P_KBX], pv[P_CBX], pv[P_KBZ], pv[P_CBZ]
    k_bt, c_bt, I_by, I_ay, R_e = pv[P_KBT], pv[P_CBT], pv[P_IBY], pv[P_IAY], pv[P_RE]
    t_air, k_tx, C_rr = pv[P_TAIR], pv[P_KTX], pv[P_CRR]
    dx, dz, vx, vz, th, wb, wa, Fcx, Fs = y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8]
    Fz, Fxn, My, length, K, n = c[C_FZ], c[C_FXN], c[C_MY], c[C_LEN], c[C_K], c[C_N]
    a = 0.5 * length
    C_tx = k_tx * length                         # Eq. (3.108): C_tx = k_tx 2a
    # |V| / sigma_t, sigma_t = C_x / C_tx = a (3.106); |V|: reversing relaxes as forward rolling does, and at
    # standstill the brush is the tread spring C_tx (no division by V: README, low-speed treatment)
    rate = abs(V) / a if a > 0 else 0.0
    # the slip velocity with the effective rolling radius R_e(F_z) of the footprint (modelling choice 3), the
    # sliding speed of the friction law
    v_s, R_s, dR_s = slip_velocity(pv, V, vx, vxa, wb, Fz, n)
    Fx_c, dF_cx, dF_s, dFz, dFv, sliding = combined_tread_force_kernel(pv, Fcx, Fs, Fz, n, v_s)
    f[0] = vx - vxa
    f[1] = vz - vza
    # Eqs. (3.110)-(3.111), the rotating dampers with opposite signs in x and z (modelling choice 5)
    f[2] = (-k_bx * dx - c_bx * (vx - vxa - wa * dz) + Fx_c) / mb
    f[3] = (-k_bz * dz - c_bz * (vz - vza + wa * dx) + Fz - mb * pv[P_G]) / mb
    f[4] = wb - wa
    # Eq. (3.112): the thesis's + F_cx R_e is in its frame (z down); here a forward force below the centre turns -y
    f[5] = (-k_bt * th - c_bt * (wb - wa) + My - R_e * Fx_c) / I_by
    # the hysteresis rolling resistance (modelling choice 7); none at C_rr = 0 (the thesis's model) or airborne
    has_rr = C_rr != 0.0 and n != 0.0
    rr_M = rr_dFz = rr_domega = 0.0
    if has_rr:
        rr_M, rr_dFz, rr_domega = rolling_resistance_kernel(C_rr, Fz, R_e, wb)
        f[5] += rr_M / I_by                                      # the hysteresis part of M_by, with (3.109)
    f[6] = (k_bt * th + c_bt * (wb - wa) + T) / I_ay                 # Eq. (3.114)
    hold = False
    if n != 0.0:
        f[7] = rate * (Fxn - Fcx)                                # Eq. (3.105)
        # (3.105) form: steady F_s = C_x kappa
        f[8] = -C_tx * v_s - rate * Fs
        if sliding and f[8] * Fs > 0.0:
            # full sliding and still loading: the sliding tread builds up no further deflection, the
            # state stays on the sliding boundary (see .longitudinal)
            f[8] = 0.0
            hold = True
    else:
        # airborne: no tread in contact, the tread forces vanish with the contact
        f[7] = -Fcx / t_air
        f[8] = -Fs / t_air
    # df/dy: the parameter-only entries of jacobian_base plus the state/contact-dependent ones
    _jacobian_base(pv, J)
    # the friction limit mu F_z follows the belt height, and through the sliding speed v_s the belt velocity, spin
    # and (R_e(F_z) omega_b) height
    dv_dz = -wb * dR_s * K
    _tread_rows(J, pv, dFz * K + dFv * dv_dz, dFv, R_s, dF_cx, dF_s)
    J[2, 1] += c_bx * wa / mb
    J[2, 6] = c_bx * dz / mb
    J[3, 0] = -c_bz * wa / mb
    J[3, 1] = (-k_bz + K) / mb             # K = dFz/dR_l < 0: the contact adds stiffness
    J[3, 6] = -c_bz * dx / mb
    _lag_rows(J, hold, n, rate, C_tx, dv_dz, R_s, t_air)
    if has_rr:
        J[5, 1] += rr_dFz * K / I_by
        J[5, 5] += rr_domega / I_by
    if pv[P_CCZ] != 0.0 and n != 0.0:          # issue 24: none at c_cz = 0 or U = 0 (the former model, bit for bit)
        contact_damping_kernel(pv[P_CCZ], Fz, K, vz, vroad, mb, f, J)
    if pv[P_IMB] != 0.0:
        imbalance_kernel(pv[P_IMB], psi + th + pv[P_IMBA], wb, mb, f, J)


@kernel
def contact_damping_kernel(c_cz, Fz, K, vz, vroad, mb, f, J):
    """Add the contact's vertical damper to f[3] and J (issue 24, item 3): F_d = -c_cz (v_z - v_road).

    The thesis's contact force (3.103) is elastic: the only damper in the vertical path is c_bz, in series with
    the contact stiffness, which leaves 12-13 N.s/m of equivalent vertical damping at 2-10 Hz.  A damper in
    parallel with the contact stiffness, on the deflection rate of the contact (the belt's vertical velocity
    against the road's), is MF-Swift's residual vertical damping between the rigid ring and the road (Zegelaar,
    PhD thesis, TU Delft 1998; Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Ch. 9: the residual stiffness and
    damping of the contact in series with the ring) and MF 6.1's VERTICAL_DAMPING on the deflection rate; as there, the force is applied
    in contact only and the total contact force is kept >= 0 (a tire does not pull the road: where the damper
    would, it cancels the elastic force).

    Args:
        c_cz: damping [N.s/m]; Fz: elastic contact force [N]; K: its tangent dFz/dR_l [N/m] (< 0);
        vz: belt vertical velocity [m/s]; vroad: road vertical velocity [m/s]; mb: belt mass [kg];
        f, J: right-hand side (9,) and Jacobian (9, 9), updated.
    """
    Fd = -c_cz * (vz - vroad)
    if Fz + Fd >= 0.0:
        f[3] += Fd / mb
        J[3, 3] -= c_cz / mb
    else:
        f[3] -= Fz / mb                        # lift-off: no contact force at all
        J[3, 1] -= K / mb


@kernel
def imbalance_kernel(U, angle, wb, mb, f, J):
    """Add the centrifugal force of the belt's static imbalance to f[2:4] and J (issue 24, item 5, HSU).

    A point mass m at radius e on the belt, at the belt angle ``angle`` from the top turning about +y (forward
    rolling moves the top forward: position e (sin, cos)(angle) in x, z), pulls the belt outward with
    U omega_b^2 (sin, cos)(angle), U = m e [kg.m] (steady spin: the tangential term -U d(omega_b)/dt and the
    point mass's own inertia and weight, ~1e-3 of the belt's, are left out).  Its force on the axle follows
    through the sidewall, so a rig below the belt's modes measures U Omega^2 (Stutts et al. [46] of the thesis).

    Args:
        U: imbalance m e [kg.m]; angle: belt angle of the imbalance [rad] (rim angle + theta_r + its phase);
        wb: belt spin [rad/s]; mb: belt mass [kg]; f, J: right-hand side (9,) and Jacobian (9, 9), updated.
    """
    s = math.sin(angle)
    co = math.cos(angle)
    w2 = wb * wb
    f[2] += U * w2 * s / mb
    f[3] += U * w2 * co / mb
    J[2, 4] += U * w2 * co / mb              # d angle / d theta_r = 1
    J[3, 4] -= U * w2 * s / mb
    J[2, 5] += 2.0 * U * wb * s / mb
    J[3, 5] += 2.0 * U * wb * co / mb


@kernel
def project_kernel(y, Fz, n, pv):
    """Clip F_s = y[8] to |F_s| <= 3 F_max in contact (n > 0), in place (:meth:`RigidRing.project_state`).

    F_max with the static friction of the law at the load (sliding speed 0, :mod:`.friction`): the largest limit
    the tread can reach; a sliding tread whose kinetic limit is lower stays saturated between the two.
    """
    if n != 0.0:
        Fs = y[F_S]
        bound = 3.0 * friction_kernel(friction_of(pv, Fz, 0.0)[0], Fz, Fs, y[F_CX])[0]
        if abs(Fs) > bound:
            y[F_S] = math.copysign(bound, Fs)


@kernel
def rim_loads_kernel(y, vxa, vza, pv):
    """(Fx [N], Fz [N], My [N.m]) of the sidewall on the rim (Eqs. 3.110-3.112, 3.114) for state y, axle velocity."""
    dx, dz, vx, vz, th, wb, wa = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
    Fx = pv[P_KBX] * dx + pv[P_CBX] * (vx - vxa - wa * dz)
    Fz = pv[P_KBZ] * dz + pv[P_CBZ] * (vz - vza + wa * dx)
    My = pv[P_KBT] * th + pv[P_CBT] * (wb - wa)
    return Fx, Fz, My


@kernel
def midpoint_kernel(y, f, J, h, y_new):
    """One linearly implicit midpoint step: (I - h/2 J) dy = h f, y_new = y + dy (LAPACK dgesv, as scipy's).

    Args:
        y: state at the start, shape (9,); f, J: right-hand side and Jacobian at the midpoint, (9,), (9, 9).
        h: step [s].
        y_new: output, shape (9,).

    Returns:
        LAPACK's info: 0, or > 0 for a singular matrix (y_new is then meaningless).
    """
    A = np.empty(N_STATES * N_STATES)            # column-major, as LAPACK takes it
    b = np.empty(N_STATES)
    piv = np.empty(N_STATES, dtype=LAPACK_INT)
    hh = 0.5 * h
    for j in range(N_STATES):
        for i in range(N_STATES):
            A[i + N_STATES * j] = (1.0 if i == j else 0.0) - hh * J[i, j]
    for i in range(N_STATES):
        b[i] = h * f[i]
    info = LAPACK_GESV(100, N_STATES, 1, A.ctypes, N_STATES, piv.ctypes, b.ctypes, N_STATES)   # 100 = ord("d")
    for i in range(N_STATES):
        y_new[i] = y[i] + b[i]
    return info

