"""Longitudinal tread force of slip with its friction limit, and the hysteresis rolling-resistance moment.

Both act on the rigid ring (belt) of :mod:`.rigid_ring`; the functions here are the closed forms, each with
its partial derivatives for the integrator's Jacobian.  Each is a compiled kernel (``*_kernel``: numba, GIL
released, returning a tuple) that the rigid ring's compiled step calls; the functions of the same name without
the suffix call it from Python and name the fields.

Slip force (issue 12, modelling choice 4 of :mod:`tire_fmu.models.coupled`).  The rigid ring carries the
lagged *linear* brush force F_lin: dF_lin/dt = -C_tx V_sx - |V| / sigma_t F_lin with C_tx = k_tx 2a and
sigma_t = C_x / C_tx = a (Eqs. 3.105-3.108), so that in steady state F_lin = C_x kappa with the slip
stiffness C_x = k_tx 2 a^2 (3.107) and the practical slip kappa = -V_sx / V.  The force the tread transmits
is the brush model's with a parabolic pressure distribution (Pacejka, Tire and Vehicle Dynamics, 3rd ed.
2012, Sec. 3.2.2, pure longitudinal slip):

    F = F_max sgn(z) [1 - (1 - |z|)^3]   for |z| < 1,     F = F_max sgn(z)   beyond,     z = F_lin / (3 F_max)

i.e. Pacejka's 3 mu F_z theta sigma (1 - |theta sigma| + (theta sigma)^2 / 3) with theta sigma = z, which
is F_lin (1 - |z| + z^2 / 3): F -> C_x kappa for small slip (relative error |z|) and |F| -> F_max from
|z| = 1 on (full sliding, kappa_sl = 3 F_max / C_x).  Interpretation: Pacejka writes it in the theoretical
slip sigma_x = -V_sx / V_r; the relaxation equation (3.105) with |V_r| the road speed, as the model had it,
produces kappa = -V_sx / V; the two agree to O(kappa^2), so the small-slip limit and the saturation are
those of the brush model.  The friction coefficient is the friction law mu(F_z, v_s) of :mod:`.friction`
(issue 24: static -> kinetic with the sliding speed, falling with the load; the caller forms it and passes it
in as ``mu``), and the friction budget is shared with the nominal force F_cx of the flexible
ring (Eq. 3.104), which is tread shear of the same footprint: F_max = mu F_z - sgn(F_lin) F_cx, so that
|F_cx + F| -> mu F_z at large slip.

In full sliding (|z| >= 1) the sliding tread builds up no more deflection: the rigid ring holds F_lin where
its rate would drive it further out (:meth:`tire_fmu.physics.rigid_ring.RigidRing.rhs_and_jacobian`) and a
step that crosses the boundary ends on it (:meth:`~tire_fmu.physics.rigid_ring.RigidRing.project_state`,
a return mapping), so |F_lin| <= 3 F_max at every grid point even at standstill, where the relaxation term
|V| / a F_lin vanishes (a wheel spun up on the spot does not wind the tread up and turn back when the torque
is removed).

Rolling resistance.  The flexible ring's rolling moment (3.109) comes from the viscous damping of the ring
(c_u, c_v) only, which makes the free-rolling resistance proportional to speed (identified set, 4 kN, flat
road: 0.0013 / 0.0025 / 0.0033 F_z at 30 / 60 / 80 km/h).  Tires show a nearly speed-independent coefficient
from the hysteresis of the rubber (ISO 28580: C_r at 80 km/h on a drum, 0.007-0.012 for passenger-car tires;
SAE J2452: a + b V + c V^2 with small b, c).  We add the hysteresis moment on the belt

    M_rr = -C_rr F_z R_e tanh(R_e omega_b / V_RR)

about +y (opposing forward rolling, like the pressure shift of (3.109) it stands for), so that free rolling
gives -F_x / F_z = C_rr + the ring's viscous part.  C_rr = 0 is the thesis's model.  The tanh makes it vanish
continuously at standstill: below V_RR = 0.1 m/s of belt surface speed it is a damper on the belt spin,
C_rr F_z R_e^2 / V_RR (no moment without rotation, so no creep at rest).  Interpretation: the thesis's
(3.109) is the pressure moment of the contact solution; with the ring's damping alone it under-predicts the
rolling resistance (0.0033 F_z at 80 km/h); the hysteresis of the tread and sidewall rubber is not in the
ring model, and this term adds it as a measured coefficient.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ..numerics._jit import kernel

#: Belt surface speed [m/s] below which the hysteresis moment fades out (tanh regularisation at standstill).
V_RR = 0.1


class BrushForce(NamedTuple):
    """Friction-limited slip force and its partial derivatives.

    Attributes:
        F: transmitted force [N].
        dF_lin: dF/dF_lin [-].
        dF_max: dF/dF_max [-].
        sliding: True in full sliding (|z| >= 1 or no friction available).
    """

    F: float
    dF_lin: float
    dF_max: float
    sliding: bool


@kernel
def brush_kernel(F_lin, F_max):
    """:func:`brush_force` as a tuple (F, dF/dF_lin, dF/dF_max, sliding) (compiled, GIL released)."""
    if F_max <= 0.0:
        return 0.0, 0.0, 0.0, True
    s = math.copysign(1.0, F_lin) if F_lin != 0.0 else 0.0
    w = abs(F_lin) / (3.0 * F_max)                     # |z|
    if w >= 1.0:
        return s * F_max, 0.0, s, True
    r = 1.0 - w
    h = w * (3.0 - w * (3.0 - w))                       # 1 - (1 - |z|)^3, without cancellation at small |z|
    # dF/dF_lin = (1 - |z|)^2; dF/dF_max = sgn(z) (h - |z| h'(|z|)) = sgn(z) z^2 (3 - 2|z|), h' = 3 (1 - |z|)^2
    return s * F_max * h, r * r, s * w * w * (3.0 - 2.0 * w), False


def brush_force(F_lin: float, F_max: float) -> BrushForce:
    """Brush-model force for a linear (fully adhering) force F_lin and the friction limit F_max.

    Args:
        F_lin: linear brush force C_x kappa' [N] (the rigid ring's lagged slip state).
        F_max: friction limit [N] (>= 0; 0 transmits nothing).

    Returns:
        :class:`BrushForce`; F = F_max sgn(z) [1 - (1 - |z|)^3], z = F_lin / (3 F_max), saturated at |z| = 1
        (:func:`brush_kernel`).
    """
    return BrushForce(*brush_kernel(float(F_lin), float(F_max)))


def brush_linear_force(F: float, F_max: float) -> float:
    """Inverse of :func:`brush_force`: the linear force F_lin [N] that transmits F [N] below the limit F_max [N].

    Raises:
        ValueError: unless |F| < F_max (at the limit the tread slides: no steady state).
    """
    if F == 0.0:
        return 0.0
    if not abs(F) < F_max:
        raise ValueError(f"slip force {F:.6g} N is not below the friction limit {F_max:.6g} N")
    return math.copysign(3.0 * F_max * (1.0 - (1.0 - abs(F) / F_max) ** (1.0 / 3.0)), F)


@kernel
def friction_kernel(mu, Fz, F_lin, F_cx):
    """:func:`friction_limit` (compiled, GIL released): (F_max [N], dF_max/dFz [-], dF_max/dF_cx [-])."""
    s = math.copysign(1.0, F_lin) if F_lin != 0.0 else 0.0
    F_max = mu * max(Fz, 0.0) - s * F_cx
    if F_max <= 0.0:
        return 0.0, 0.0, 0.0
    return F_max, (mu if Fz > 0.0 else 0.0), -s


def friction_limit(mu: float, Fz: float, F_lin: float, F_cx: float) -> tuple[float, float, float]:
    """Friction available to the slip force, F_max = mu F_z - sgn(F_lin) F_cx (>= 0), and its derivatives.

    Args:
        mu: tread-road friction coefficient [-].
        Fz: vertical contact force [N].
        F_lin: linear brush force [N] (its sign is the direction the slip force takes).
        F_cx: lagged nominal longitudinal force of the flexible ring [N] (Eq. 3.105).

    Returns:
        (F_max [N], dF_max/dFz [-], dF_max/dF_cx [-]) (:func:`friction_kernel`).
    """
    return friction_kernel(float(mu), float(Fz), float(F_lin), float(F_cx))


class RollingResistance(NamedTuple):
    """Hysteresis rolling-resistance moment on the belt and its partial derivatives.

    Attributes:
        M: moment about +y [N.m] (< 0 opposes forward rolling).
        dFz: dM/dF_z [m].
        domega: dM/domega_b [N.m.s/rad].
    """

    M: float
    dFz: float
    domega: float


@kernel
def rolling_resistance_kernel(C_rr, Fz, R_e, omega_b):
    """:func:`rolling_resistance_moment` (compiled, GIL released): (M [N.m], dM/dF_z [m], dM/domega_b)."""
    if Fz <= 0.0:
        return 0.0, 0.0, 0.0                           # no contact load, no hysteresis
    t = math.tanh(R_e * omega_b / V_RR)
    return (-C_rr * Fz * R_e * t, -C_rr * R_e * t,
            -C_rr * Fz * R_e * R_e * (1.0 - t * t) / V_RR)


def rolling_resistance_moment(C_rr: float, Fz: float, R_e: float, omega_b: float) -> RollingResistance:
    """M_rr = -C_rr F_z R_e tanh(R_e omega_b / V_RR) (see module docstring; :func:`rolling_resistance_kernel`).

    Args:
        C_rr: rolling-resistance coefficient of the hysteresis [-] (0: the thesis's model).
        Fz: vertical contact force [N].
        R_e: effective rolling radius [m].
        omega_b: belt spin [rad/s].
    """
    return RollingResistance(*rolling_resistance_kernel(float(C_rr), float(Fz), float(R_e), float(omega_b)))
