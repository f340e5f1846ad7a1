"""Coupled rigid-flexible ring model (thesis Sec. 3.2.3-3.2.4, Fig. 3.6): the model the FMU wraps.

Plain Python, no FMI code.  A rigid ring (belt: x_b, z_b, theta_b) is tied to the rim (theta_a; the rim
centre is the axle, whose position the caller prescribes) by the 3-DOF sidewall spring-damper of
Eqs. (3.110)-(3.114).  The contact forces on the belt come from the flexible ring solved at the belt
position at every internal step (Fig. 3.6).

Frame and signs (TYDEX C-axis at the wheel centre): x forward, z up, y to the left; spin omega > 0 when
rolling forward; ``Fz > 0`` when the tire carries load.  Outputs are the forces and moment the tire exerts
on the axle (rim): ``Fx = k_bx dx + c_bx (...)``, ``Fz = k_bz dz + c_bz (...)``, ``My`` = sidewall torque on
the rim about +y (in steady driving My = -drive_torque).

Inputs and their meaning:
    road_height  [m]   uniform mode: lifts the whole road under the footprint (added to road_profile);
                       preview mode: the road elevation ``preview_distance`` ahead of the axle, buffered
                       over travelled distance so that the footprint later sees that profile.
    axle_x       [m]   longitudinal position of the axle in the lab frame (0 on a drum rig).
    axle_z       [m]   height of the axle above the road reference plane (drum rig: above the drum top).
    speed        [m/s] axle speed over the road surface (drum: surface speed), signed: < 0 reverses (the
                       flexible ring is solved at the signed spin V / R_e, its damping asymmetry mirrors; the
                       brush relaxes with |V|), 0 is standstill (the brush is the tread spring, no division
                       by V).  The road surface moves in the lab frame at d(axle_x)/dt - speed, so the road
                       coordinate under the axle advances by the integral of ``speed`` (backwards when < 0).
                       Not < 0 in preview mode (the road is buffered ahead in the forward direction).
    drive_torque [N.m] torque on the rim about +y (> 0 drives forward); 0 = free rolling.
    heading      [rad] (:meth:`CoupledTireModel.set_heading`, with axle_y :meth:`~CoupledTireModel.set_lateral_position`)
                       yaw of the wheel plane in the world (from +x about +z): the compiled step's axle coordinate
                       is the world motion of (axle_x, axle_y) projected on the wheel plane, and a world road varying
                       across y is sampled along the heading (:meth:`CoupledTireModel._wheel_path`); 0: along +x,
                       today's arithmetic.
Inputs are held over each communication step (FMI semantics: the values set before ``step`` apply on
[t, t + dt]); axle positions are extrapolated with the slope of the last two inputs so that a moving axle
has a velocity for the sidewall dampers.

Modelling choices the thesis leaves open (documented here and in README):

1. *Which deflection the flexible ring sees.*  The flexible ring is solved about the **belt centre**:
   loaded radius R_l = belt-centre height above the road.  The belt's rigid translation relative to the
   rim is the rigid ring's (x_b, z_b).
2. *n = 1 mode vs sidewall spring.*  The ring's own n = 1 mode is also a rigid translation on the sidewall
   foundation, with vertical compliance 1/(pi R (k_u + k_v)) (Eq. 3.71 at n = 1).  Keeping it in full in
   series with k_bz would count the sidewall twice and make the tyre softer than Table 3.2.  We stiffen
   the n = 1 modal stiffness by ``dk_1`` so that 1/(pi R (k_1 + dk_1)) = 1/(pi R k_1) - 1/k_bz: the static
   axle-to-road stiffness of the whole model is then exactly that of the identified flexible ring
   (Table 3.2), while the belt mass m_b rides on k_bz dynamically.  Requires k_bz > pi R (k_u + k_v)
   (:func:`tire_fmu.parameters.check_coupling`, part of the parameter validation).
3. *Effective rolling radius.*  Two radii.  The contact solve places the road point of the node at phi at
   x_B = R phi (Eq. 3.94 with R_e = R, the ring mean radius: the inextensible belt keeps its arc length), and the
   tread force acts on the belt with the lever R (Eq. 3.112); Table 3.2 was identified with these.  The brush
   slip uses the effective rolling radius of the footprint's belt kinematics, R_e(F_z)
   (:mod:`.rolling_radius`, issue 24: the spin at zero F_x of the free-rolling ring / speed, fitted in MF 6.1's
   form): V_sx = speed + (dx/dt of the belt relative to the axle) - R_e(F_z) omega_b, at the contact's current
   load; free rolling (no torque) settles omega_b where the tread shear force balances the rolling moment
   M_y / R.
4. *Longitudinal force.*  F_x = F_cx + F_slip.  F_cx lags the flexible ring's nominal F_cxn with the
   relaxation length sigma_t = a (half the contact length), Eq. (3.105)-(3.108).  F_slip is the tread shear
   of longitudinal slip in the same brush/relaxation form: the state F_s obeys
   dF_s/dt = -C_tx V_sx - |V|/sigma_t F_s, with C_tx = k_tx 2a (3.108), so that in steady state
   F_s = C_x kappa with the slip stiffness C_x = k_tx 2 a^2 of Eq. (3.107); k_tx is a parameter (the thesis
   names it without a value; default C_x = 20 F_z at 4 kN, see ``parameters/sets.py``).  The tread transmits
   the brush model's friction-limited F_slip = brush(F_s) <= mu F_z - sgn F_cx (``physics/longitudinal.py``):
   C_x kappa at small slip, |F_x| -> mu F_z at large slip.  It is what makes free rolling and a drive/brake
   torque meaningful; the thesis prescribes the spin instead.
5. *Rotating sidewall damping.*  Eqs. (3.110)-(3.111) print the rotating-damper terms with the same sign;
   a damper turning with the rim gives F = -c (v_rel - omega x d), i.e. opposite signs in x and z, which
   we use.
6. *Rim.*  The axle (rim centre) is prescribed, so Eq. (3.113) is not integrated: the rim's translational
   mass m_a belongs to the vehicle / rig.  Gravity on the belt is off by default (``gravity``), because a
   vehicle model's unsprung mass normally contains the whole wheel, and a stiffness rig is tared.
7. *Rolling resistance.*  The contact's rolling moment (3.109) holds the ring's viscous damping only, which
   gives a resistance proportional to speed (0.0031 F_z at 80 km/h).  The belt also carries a hysteresis
   moment M_rr = -C_rr F_z R_e tanh(R_e omega_b / 0.1 m/s) (``physics/longitudinal.py``), so that free
   rolling gives -F_x / F_z = C_rr + the viscous part; the default C_rr = 0.0069 gives the ISO 28580
   C_r = 0.010 at 80 km/h, 0.8 LI, 2 m drum.  C_rr = 0 is the thesis's model, bit for bit.

Integrator: the state y = (dx, dz, vx, vz, theta_r, omega_b, omega_a, F_cx, F_s) advances on a fixed
internal grid h by the linearly implicit midpoint rule (I - h/2 J) dy = h f(t + h/2, y) -- exact
trapezoidal for the linear sidewall/slip dynamics (A-stable) and with the contact's vertical tangent
stiffness in J, so steps up to 1e-3 s and more are stable.  Outputs at communication points between grid
points are interpolated linearly, so results do not depend on how the caller splits time.

Structure (data flows one way): road and contact (:mod:`.road_contact`, with the flat-road tables of
:mod:`.tables`) -> rigid ring (:mod:`tire_fmu.physics.rigid_ring`) -> integrator (:mod:`.integrator`) -> this
model, which holds the inputs, the state and its snapshots; :mod:`.modes` linearises it.

Compiled hot path: a communication step is one call of :func:`tire_fmu.physics.ring_step.step_kernel` (GIL
released), which runs the grid loop, the flat-road route of the contact, the rigid ring's right-hand side, the
midpoint step and the output interpolation; the kernel returns to :meth:`CoupledTireModel.advance` only for a
contact it cannot take from the flat table (an obstacle under the band, run-out, a preview road: the compiled
contact solve of :meth:`RoadContact.contact`) or a table point not solved yet.  The state is one preallocated
vector (:data:`tire_fmu.physics.ring_step.T` ...); :attr:`CoupledTireModel.grid` is its snapshot as a
:class:`GridState`.
"""

from __future__ import annotations

import copy
import math
from typing import Callable

import numpy as np

from ..interface import MAX_ABS_INPUT, MIN_STEP, MAX_STEP, ModelInputError, StepOutputs
from ..parameters import TireParameters, check_coupling
from ..parameters.pressure import at_inflation_pressure
from ..physics import ring_step as rs
from ..physics.contact import ContactError
from ..physics.rigid_ring import N_STATES, OMEGA_A, P_IAY, ContactForces, FrictionLimitError, RigidRing
from . import statics
from .config import ModelConfig
from .integrator import GridState, MidpointIntegrator
from .modes import free_rim_matrix, modes_of
from ..roads.profiles import GridProfile, cross_slope_along, cross_slope_at, varies_across
from .road_contact import PreviewRoad, RoadContact
from .rolling_radius import rolling_radius_law
from .tables import SPEED_QUANTUM, quantised_speed

_INPUT_NAMES = ("road_height", "axle_x", "axle_z", "speed", "drive_torque")
_M = MAX_ABS_INPUT
# the communication steps the model accepts (1e-9 relative slack at the ends)
_DT_MIN, _DT_MAX = MIN_STEP * (1 - 1e-9), MAX_STEP * (1 + 1e-9)
_OUT_INDEX = {name: k for k, name in enumerate(rs.OUTPUT_FIELDS)}

__all__ = ["CoupledTireModel", "ModelConfig", "ModelInputError", "n1_stiffness_increment"]


def _held_input(name: str, value, unit: str) -> float:
    """``value`` of the input ``name`` as a float held over the next steps, or ModelInputError naming it: not a number,
    or not finite within +-MAX_ABS_INPUT[name] [unit] (NaN fails the comparison too)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ModelInputError(name, value, "must be a number") from None
    if not abs(v) <= MAX_ABS_INPUT[name]:
        raise ModelInputError(name, value, f"must be finite, magnitude at most {MAX_ABS_INPUT[name]:g} {unit}")
    return v


def n1_stiffness_increment(params: TireParameters) -> float:
    """dk_1 [N/m^2] added to the flexible ring's n = 1 modal stiffness (modelling choice 2).

    1/(pi R (k_1 + dk_1)) = 1/(pi R k_1) - 1/k_bz with k_1 = k_u + k_v, so that the sidewall spring k_bz in
    series with the stiffened n = 1 mode has the identified ring's static stiffness.

    Raises:
        ParameterError: unless k_bz > pi R (k_u + k_v) (:func:`tire_fmu.parameters.check_coupling`).
    """
    p = params
    check_coupling(p)                       # choice 2 needs k_bz > pi R (k_u + k_v)
    k1 = p.k_u + p.k_v
    c1 = 1.0 / (math.pi * p.R * k1)
    # choice 2: 1/(pi R (k1 + dk1)) = 1/(pi R k1) - 1/k_bz
    return 1.0 / (math.pi * p.R * (c1 - 1.0 / p.k_bz)) - k1


def _forces_of(v: np.ndarray) -> ContactForces:
    """The contact forces of a kernel's contact vector (``C_FZ`` .. ``C_N``)."""
    return ContactForces(float(v[0]), float(v[1]), float(v[2]), float(v[3]), float(v[4]), int(v[5]))


#: the fields of CoupledTireModel._path, in order (each a float attribute of the model, a property over the array)
_PATH_FIELDS = ("axle_y", "heading", "_psi_last", "_X_last", "_Y_last", "_d", "belt_along", "spin_speed")
PATH_AXLE_Y, PATH_HEADING, PATH_PSI_LAST, PATH_X_LAST, PATH_Y_LAST, PATH_D, PATH_BELT_ALONG, PATH_SPIN = \
    range(len(_PATH_FIELDS))
N_PATH = len(_PATH_FIELDS)


def _path_field(k: int) -> property:
    def get(self) -> float:
        return float(self._path[k])

    def put(self, value: float) -> None:
        self._path[k] = value
    return property(get, put, doc=f"``{_PATH_FIELDS[k]}`` (see ``CoupledTireModel.__init__``), in ``_path[{k}]``")


class CoupledTireModel:
    """Coupled rigid-flexible ring tire with a prescribed axle (see module docstring).

    Args:
        params: tire parameter set.
        config: model configuration (road, run-out, integrator, modes).
        runout: optional radial run-out lambda_R(theta) [m] as a callable of the material angle theta [rad]
            (periodic, 2 pi); overrides ``config.rro_profile``.

    Use :meth:`initialise` once (static equilibrium), then :meth:`step` repeatedly.
    """

    axle_y = _path_field(PATH_AXLE_Y)
    heading = _path_field(PATH_HEADING)
    _psi_last = _path_field(PATH_PSI_LAST)
    _X_last = _path_field(PATH_X_LAST)
    _Y_last = _path_field(PATH_Y_LAST)
    _d = _path_field(PATH_D)
    belt_along = _path_field(PATH_BELT_ALONG)
    spin_speed = _path_field(PATH_SPIN)

    def __init__(self, params: TireParameters, config: ModelConfig | None = None,
                 runout: Callable[[np.ndarray], np.ndarray] | None = None):
        # issue 24: the sidewall stiffnesses at the inflation pressure p0 (the set itself at p0 = p_ref)
        params = at_inflation_pressure(params)
        self.params = params
        self.config = config or ModelConfig()
        self.config.validate()
        if runout is None and self.config.rro_profile:
            from ..physics.runout import runout_from_spec
            runout = runout_from_spec(self.config.rro_profile)
        self.R_e = params.R
        self.dk1 = n1_stiffness_increment(params)
        self.h = float(self.config.internal_step)
        self.road_contact = RoadContact(params, self.config, runout, self.R_e, self.dk1)
        #: the effective rolling radius law R_e(F_z) of the brush slip (modelling choice 3, :mod:`.rolling_radius`)
        self.rolling_radius = rolling_radius_law(params)
        self.ring = RigidRing(params, self.R_e, self.config.gravity, self.h, rolling_radius=self.rolling_radius)
        self.integrator = MidpointIntegrator(self.h, project=self.ring.project_state)
        # the compiled step's vectors (tire_fmu.physics.ring_step): parameters and model constants, state,
        # its copy at the start of a step, work (inputs, requests, outputs) and the last finite outputs
        self._pv = np.concatenate([self.ring.pv, [params.R, params.h0, self.config.max_penetration,
                                                  1.0 if self.config.road_height_mode == "uniform" else 0.0,
                                                  self.h, 0.0]])
        assert len(self._pv) == rs.N_MODEL_PARAMS
        # spin mode (issue 22): 'speed' prescribes the rim spin omega_a (set_spin_speed), held over each step; in
        # the kernels an infinite rim inertia makes Eq. (3.114) d(omega_a)/dt = (k_bt th + c_bt (wb - wa) + T) / I_ay
        # exactly 0 (and its Jacobian row 0), so the same compiled step runs with omega_a as an input and
        # drive_torque unused; the sidewall torque on the rim (My) is then the driveline's reaction
        self._speed_mode = self.config.spin_mode == "speed"
        if self._speed_mode:
            self._pv[P_IAY] = math.inf
        # the held inputs of the wheel's path and spin, and the path's state, in one array (_PATH_FIELDS: properties
        # below) that the one-call step of models/fast_step.py reads and writes as this class's Python code does
        self._path = np.zeros(N_PATH)
        #: a step that the one-call step began and stopped with a request (models/fast_step.py): [1, its code]
        self.pending = np.zeros(2)
        #: the spin_speed input [rad/s] (:meth:`set_spin_speed`), used in spin_mode 'speed'
        self.spin_speed = 0.0
        self._spin_before = 0.0
        self._st = np.zeros(rs.N_STATE)
        self._backup = np.zeros(rs.N_STATE)
        self._w = np.zeros(rs.N_WORK)
        self._contact_c = np.zeros(rs.N_CONTACT)        # contact forces and work of _route_contact
        self._contact_w = np.zeros(rs.N_WORK)
        #: outputs (:attr:`output_fields`) of the last step whose outputs were all finite
        self.output_vector = np.zeros(rs.N_OUT)
        self.output_fields = rs.OUTPUT_FIELDS
        self._initialised = False
        # axle_y: the tire's world lateral position [m] (the axle_y input, :meth:`set_lateral_position`); heading: the
        # heading input [rad] (:meth:`set_heading`), held over the next step; the wheel on the world road along its
        # heading (:meth:`_wheel_path`): _psi_last the heading held over the last step (or at initialisation) [rad],
        # _X_last, _Y_last the world axle_x, axle_y then [m], and _d the offset [m] of the in-plane axle coordinate x_p
        # (the axle_x the compiled step sees) from the world axle_x: x_p = axle_x + d; belt_along: the belt centre's
        # offset [m] from the axle input along the wheel plane at the last output (on the heading's path,
        # :attr:`turned`), for the world outputs (belt_x, the contact point).  All 0 here (np.zeros above).
        #: the road coordinate under the axle at initialisation [m]: its world x (axle_x) on the flat base, 0 on a drum
        self._s0 = 0.0

    @property
    def road(self):
        """The road: base surface (flat or drum) and obstacle profile (:class:`tire_fmu.roads.profiles.Road`)."""
        return self.road_contact.road

    @property
    def preview(self):
        """The road buffered from the preview input (preview mode), else None."""
        return self.road_contact.preview

    # ---- inputs ---------------------------------------------------------------------------------------
    @staticmethod
    def _check_inputs(road_height, axle_x, axle_z, speed, drive_torque):
        vals = {"road_height": road_height, "axle_x": axle_x, "axle_z": axle_z, "speed": speed,
                "drive_torque": drive_torque}
        out = {}
        for name, v in vals.items():
            try:
                f = float(v)
            except (TypeError, ValueError):
                raise ModelInputError(name, v, "must be a number") from None
            if not math.isfinite(f):
                raise ModelInputError(name, v, "must be finite")
            if abs(f) > MAX_ABS_INPUT[name]:
                raise ModelInputError(name, v, f"magnitude must not exceed {MAX_ABS_INPUT[name]:g}")
            out[name] = f
        return out

    def _check_direction(self, speed) -> None:
        """Reversing (speed < 0) at initialisation is refused in preview mode: the preview road is buffered ahead
        of the axle in the forward direction, so a tire that starts rolling backwards runs onto road it never saw.
        Once stepping, a tire may reverse over the road it has passed (``PreviewRoad``, ``RoadContact.contact``)."""
        if speed < 0.0 and self.config.road_height_mode == "preview":
            raise ModelInputError("speed", speed, "must be >= 0 at initialisation with road_height_mode = 'preview' "
                                  "(the road is buffered preview_distance ahead of the axle in the forward "
                                  "direction; a tire may reverse over road it has passed)")

    def set_spin_speed(self, spin_speed: float) -> None:
        """Hold the rim spin ``spin_speed`` [rad/s] (about +y, > 0 rolling forward) from the next step (or
        :meth:`initialise`) on: the rim's spin in spin_mode 'speed' (kept, unused, in 'torque').

        Raises:
            ModelInputError: not a finite number within +-MAX_ABS_INPUT['spin_speed'] (the held value unchanged).
        """
        self.spin_speed = _held_input("spin_speed", spin_speed, "rad/s")

    def _static_state(self, contact_at, V: float, T: float, T_input, dz_min: float):
        """The steady rolling state (y, c) of :meth:`RigidRing.static_state` for the drive torque T [N.m]; in spin
        mode 'speed' for the held spin instead (:meth:`_torque_for_spin`), omega_a = omega_b = spin_speed."""
        if self._speed_mode:
            T = self._torque_for_spin(contact_at, V, dz_min)
        try:
            y, c = self.ring.static_state(contact_at, V, T, dz_min)
        except FrictionLimitError as exc:
            name, value = ("spin_speed", self.spin_speed) if self._speed_mode else ("drive_torque", T_input)
            raise ModelInputError(name, value, str(exc)) from None
        if self._speed_mode:
            y[5] = y[OMEGA_A] = self.spin_speed          # the converged spin to rounding, made exact
        return y, c

    def _torque_for_spin(self, contact_at, V: float, dz_min: float) -> float:
        """The rim torque T [N.m] whose steady rolling state spins at spin_speed (secant on T; the spin of the
        steady state rises monotonically with T through the brush's slip, Eq. 3.107).

        Raises:
            ModelInputError: no steady state spins at spin_speed (standstill with a spin, or beyond the friction
                limit).
        """
        target = self.spin_speed

        def spin(T):
            try:
                return float(self.ring.static_state(contact_at, V, T, dz_min)[0][OMEGA_A]) - target
            except FrictionLimitError:
                raise ModelInputError("spin_speed", target, "no steady rolling state spins at this speed: the "
                                      "slip it needs is at or beyond the friction limit") from None
        T0, r0 = 0.0, spin(0.0)
        if r0 == 0.0:
            return 0.0
        if V == 0.0:
            raise ModelInputError("spin_speed", target, "must be 0 at standstill (speed = 0) for a static start")
        T1, r1 = 10.0, spin(10.0)
        for _ in range(40):
            if r1 == r0 or abs(r1) <= 1e-13 * max(1.0, abs(target)):
                break
            T0, r0, T1 = T1, r1, T1 - r1 * (T1 - T0) / (r1 - r0)
            r1 = spin(T1)
        return T1

    def _check_penetration(self, R_l_axle: float, variable: str, value) -> None:
        # compression of the whole tire at the axle, beyond which the ring model is meaningless
        comp = self.params.R + self.params.h0 - R_l_axle
        if comp > self.config.max_penetration:
            raise ModelInputError(variable, value,
                                  f"axle is {comp * 1e3:.1f} mm into the road (free radius minus axle height); "
                                  f"the limit is max_penetration = {self.config.max_penetration * 1e3:.0f} mm")

    def _lift(self, road_height: float) -> float:
        """Uniform road lift [m] (the road_height input in uniform mode, 0 in preview mode), plus the world road's
        cross-slope height at the tire's lateral position."""
        return (road_height if self.preview is None else 0.0) + self._pv[rs.M_ROAD_Z]

    # ---- the world road ---------------------------------------------------------------------------------
    @property
    def path_state(self) -> np.ndarray:
        """The held world inputs and the path's state (``_PATH_FIELDS``), shape (N_PATH,): the array itself, which the
        one-call step (models/fast_step.py) writes."""
        return self._path

    def set_lateral_position(self, axle_y: float) -> None:
        """Put the tire at the world lateral position ``axle_y`` [m] (y to the left): the in-plane contact then
        samples the world road along its centre plane there (a grid road's section, a cross slope's height).  A road
        constant across y is unaffected (the value is only kept).  Held until the next call (an input held over a
        communication step).
        """
        y = _held_input("axle_y", axle_y, "m")
        if y == self.axle_y:
            return
        self.axle_y = y
        if self.turned:
            return                      # the road along the heading is set up at the next step (_wheel_path)
        self.road_contact.set_lateral_position(y)
        self._pv[rs.M_ROAD_Z] = self.road.profile.cross_slope * y

    def set_heading(self, heading: float) -> None:
        """Hold the wheel's heading ``heading`` [rad] (yaw of the wheel plane's forward axis from world +x about +z,
        counter-clockwise positive, ISO 8855) from the next step (or :meth:`initialise`) on: the in-plane axle motion
        is then the world motion projected on the wheel plane and a world road varying across y is sampled along it
        (:meth:`_wheel_path`).  No effect on a drum (its surface is the wheel's own road).

        Raises:
            ModelInputError: not a finite number within +-MAX_ABS_INPUT['heading'] (the held value unchanged).
        """
        psi = _held_input("heading", heading, "rad")
        if self.config.drum_radius == 0.0:
            was = self.turned
            self.heading = psi
            if was and not self.turned:     # back on +x before the path turned (a step refused): the section at y
                self.road_contact.set_lateral_position(self.axle_y)
                self._pv[rs.M_ROAD_Z] = self.road.profile.cross_slope * self.axle_y

    @property
    def turned(self) -> bool:
        """True once the wheel's path on the world road is not along +x: a heading now or over the last step, or an
        in-plane axle coordinate that differs from axle_x.  False: today's arithmetic, bit for bit (heading 0)."""
        return self.heading != 0.0 or self._psi_last != 0.0 or self._d != 0.0

    @property
    def world_axle(self) -> tuple[float, float, float]:
        """(axle_x [m], axle_y [m], heading [rad]) of the last step (or initialisation): the wheel centre's world
        position and heading the outputs are at."""
        return self._X_last, self.axle_y, self._psi_last

    def _wheel_path(self, axle_x: float, speed: float, dt: float, s_now: float) -> tuple[float, float]:
        """(x_p, d): the in-plane axle coordinate [m] for the world axle_x [m] of this step, and its offset d from
        axle_x; and the road along the heading for the step [t, t + dt], the road coordinate under the axle at t
        being s_now [m] (:meth:`_road_along_heading`).

        The in-plane model has one longitudinal axle coordinate along the wheel plane; its increment over the last
        communication interval is the world displacement projected on the wheel's forward axis,
        dX cos(psi_m) + dY sin(psi_m), with psi_m the mean of the heading at its two ends (the old and the new input:
        the chord of a path of constant curvature is parallel to its tangent at the mean heading, so a wheel on a
        circle advances by its chord, not by the chord's projection on either end's heading; the inputs are held
        over a step, and the axle velocity of the step is this increment over the interval, as for axle_x alone).
        The angle difference is wrapped to [-pi, pi] (a master that wraps its heading).  Kept as the offset d of x_p
        from axle_x, d += dX (cos psi_m - 1) + dY sin psi_m, so that along +x it stays exactly 0.
        """
        dpsi = math.remainder(self.heading - self._psi_last, 2.0 * math.pi)
        mid = self._psi_last + 0.5 * dpsi
        half = math.sin(0.5 * mid)
        d = self._d + (axle_x - self._X_last) * (-2.0 * half * half) + (self.axle_y - self._Y_last) * math.sin(mid)
        x_p = axle_x + d
        self._road_along_heading(axle_x, x_p, speed, dt, s_now)
        return x_p, d

    def _road_along_heading(self, axle_x: float, x_p: float, speed: float, dt: float, s_now: float) -> None:
        """A world road varying across y along the held heading psi for the step from the last output time over dt
        [s]: the road coordinate s is at the world point (axle_x + (s - x_p) cos psi, axle_y + (s - x_p) sin psi) --
        the axle's world point for s = x_p, the road moving under it at speed - d(x_p)/dt along the wheel plane
        (as along +x).  A grid (crg) road is tabulated on the window of s the step's footprints reach
        (:meth:`RoadContact.set_line`), a cross slope's height is the uniform lift at the world point under the axle
        (its ramp along the heading under the footprint is in the grid's line, not on a profile road: README,
        "Heading on the world road").  A road constant across y is the road along the wheel's path s (today's
        meaning): nothing to do."""
        profile = self.road.profile
        if not varies_across(profile):
            return
        psi = self.heading
        y_under = self.axle_y + (s_now - x_p) * math.sin(psi)
        self._pv[rs.M_ROAD_Z] = profile.cross_slope * y_under
        if isinstance(profile, GridProfile):
            p = self.params
            # the footprint's reach (no tread node lies farther from the belt centre than the free radius; the belt
            # moves a few mm from the axle), the travel over the step and the grid's lead of up to h, and a margin
            half = p.R + p.h0 + 0.1 + abs(speed) * (dt + 2.0 * self.h)
            self.road_contact.set_line(axle_x, self.axle_y, psi, x_p, s_now - half, s_now + half, y_under)

    def _commit_path(self, axle_x: float, d: float, x_p: float) -> None:
        """The step with the heading went through (axle_x [m] its world input, x_p = axle_x + d [m] the in-plane
        one): its inputs are the last ones, and the outputs in the world (:meth:`_world_outputs`)."""
        self._d = d
        self._X_last = axle_x
        self._Y_last = self.axle_y
        self._psi_last = self.heading
        self._world_outputs(x_p, self._w[rs.W_BAD] == 0.0)

    def _world_outputs(self, x_p: float, w_out: bool) -> None:
        """belt_x as the world x on the heading's path: axle_x + (belt_x - x_p) cos psi (the belt's offset along the
        wheel plane rotated into the world; at heading 0 and x_p = axle_x the in-plane value); into the work vector
        and, if its outputs were finite (w_out), the output vector."""
        w = self._w
        k = rs.W_OUT + _OUT_INDEX["belt_x"]
        self.belt_along = float(w[k]) - x_p
        w[k] = self._X_last + self.belt_along * math.cos(self._psi_last)
        if w_out:
            self.output_vector[_OUT_INDEX["belt_x"]] = w[k]

    def road_cross_slope(self, t: float | None = None) -> float:
        """The world road's cross slope dz/dy [1] under the axle at time t (default: the last output time), at the
        tire's lateral position (0 on a road constant across y)."""
        profile = self.road.profile
        if not varies_across(profile):
            return 0.0
        t = float(self._st[rs.OUT_T]) if t is None else t
        if self.turned:
            # across the wheel plane, at the world point under the axle (_road_along_heading)
            psi = self._psi_last
            e = self.s_at(t) - (self._X_last + self._d)
            return cross_slope_along(profile, self._X_last + e * math.cos(psi), self.axle_y + e * math.sin(psi), psi)
        return cross_slope_at(profile, self.s_at(t), self.axle_y)

    def _penetration_error(self, comp: float, value) -> ModelInputError:
        """The error for a compression comp [m] of the tire at the axle beyond max_penetration."""
        return ModelInputError("axle_z", value, f"axle is {comp * 1e3:.1f} mm into the road (free radius minus axle "
                                                f"height); the limit is max_penetration = "
                                                f"{self.config.max_penetration * 1e3:.0f} mm")

    def _axle(self, t: float) -> tuple[float, float]:
        st = self._st
        dt = t - st[rs.IN_TIME]
        return (float(st[rs.IN_AX] + st[rs.AXLE_VX] * dt), float(st[rs.IN_AZ] + st[rs.AXLE_VZ] * dt))

    # ---- state views ----------------------------------------------------------------------------------
    @property
    def grid(self) -> GridState:
        """The last two grid points (a snapshot of the state vector)."""
        st = self._st

        def contact(k):
            return _forces_of(st[k:k + rs.N_CONTACT])
        return GridState(float(st[rs.T]), float(st[rs.S]), float(st[rs.PSI]), st[rs.Y:rs.Y + N_STATES].copy(),
                         float(st[rs.T_PREV]), float(st[rs.S_PREV]), st[rs.Y_PREV:rs.Y_PREV + N_STATES].copy(),
                         contact(rs.C), contact(rs.C_PREV))

    @property
    def inputs(self) -> dict[str, float]:
        """The inputs held since the last communication point (name -> value)."""
        return {name: float(self._st[rs.IN_RH + k]) for k, name in enumerate(_INPUT_NAMES)}

    # ---- static state ---------------------------------------------------------------------------------
    def initialise(self, axle_x: float = 0.0, axle_z: float | None = None, speed: float = 0.0,
                   road_height: float = 0.0, drive_torque: float = 0.0, time: float = 0.0) -> StepOutputs:
        """Put the model in static (steady rolling) equilibrium for the given axle height and speed.

        Args:
            axle_x: axle longitudinal position [m].
            axle_z: axle height above the road reference [m]; default: the free radius (no load).
            speed: rolling speed [m/s], signed (< 0 reversing; not in preview mode).
            road_height: road-height input [m] (see module docstring).
            drive_torque: torque on the rim [N.m].
            time: start time [s].

        Returns:
            The outputs at the start time.
        """
        p = self.params
        if axle_z is None:
            axle_z = p.R + p.h0
        v = self._check_inputs(road_height, axle_x, axle_z, speed, drive_torque)
        self._check_direction(v["speed"])
        # the world road: the road coordinate under the axle starts at its world x on the flat base (on a drum,
        # the drum's own surface, at 0); a master starting at axle_x = 0 sees the road as before
        self._s0 = v["axle_x"] if self.config.drum_radius == 0.0 else 0.0
        # the heading's path starts here: x_p = axle_x (d = 0); a road varying across y along the heading, or (heading
        # 0) the road at axle_y as the section of before (a no-op unless a line of an earlier start is in place)
        self._psi_last, self._X_last, self._Y_last, self._d = self.heading, v["axle_x"], self.axle_y, 0.0
        self.belt_along = 0.0
        if self.turned:
            self._wheel_path(v["axle_x"], v["speed"], 0.0, self._s0)
        else:
            self.road_contact.set_lateral_position(self.axle_y)
            self._pv[rs.M_ROAD_Z] = self.road.profile.cross_slope * self.axle_y
        lift = self._lift(v["road_height"])
        self._check_penetration(v["axle_z"] - lift, "axle_z", axle_z)
        t = float(time)
        self.road_contact.reset_preview(self._s0 + self.config.preview_distance, v["road_height"], self._s0)
        V = v["speed"]
        z_a = v["axle_z"]

        def contact_at(dx, dz):
            return self._route_contact(dx, z_a + dz, lift, V)
        # static equilibrium: k_bz dz + c_bz w dx = Fz_c(z_a + dz) - m_b g, -k_bx dx + c_bx w dz + F_x = 0
        dz_min = p.R + p.h0 - self.config.max_penetration + lift - z_a + 1e-6
        y, c = self._static_state(contact_at, V, v["drive_torque"], drive_torque, dz_min)
        if self.config.table_prefill > 0.0:
            self._prefill_table(z_a + y[1] - lift, V)
        st = self._st
        st[:] = 0.0
        st[rs.T] = st[rs.T_PREV] = st[rs.IN_TIME] = st[rs.OUT_T] = t        # the grid starts at t, s = s0, psi = 0
        st[rs.S] = st[rs.S_PREV] = self._s0
        st[rs.Y:rs.Y + N_STATES] = y
        st[rs.Y_PREV:rs.Y_PREV + N_STATES] = y
        st[rs.C:rs.C + 6] = st[rs.C_PREV:rs.C_PREV + 6] = (c.Fz, c.Fxn, c.My, c.length, c.K, c.n)
        st[rs.IN_RH:rs.IN_RH + 5] = [v[name] for name in _INPUT_NAMES]
        st[rs.FIRST_MOTION] = 1.0
        self._w[rs.W_PHASE] = self._w[rs.W_HAVE_C] = 0.0
        self._initialised = True
        rs.outputs_kernel(st, self._pv, t, self._w)
        if self.turned:
            self._world_outputs(v["axle_x"], False)
        return self._step_outputs()

    def _prefill_table(self, R_l: float, speed: float) -> None:
        """Solve the flat-road tables of ``speed`` [m/s] and of the two neighbouring speed quanta (a rolling tire's
        speed wanders across a quantum's edge: a vehicle's wheel at 60 km/h moves by a few cm/s) on the band R_l +-
        ``config.table_prefill`` [m] about the static loaded radius R_l [m]
        (:meth:`~tire_fmu.models.tables.FlatTable.fill_range`; the grid index of a loaded radius is
        floor(R_l / spacing), :func:`~tire_fmu.physics.ring_step.table_lookup`)."""
        half = self.config.table_prefill
        vq = quantised_speed(speed)
        for v in (vq - SPEED_QUANTUM, speed, vq + SPEED_QUANTUM):
            table = self.road_contact.route_for(v).table
            table.fill_range(math.floor((R_l - half) / table.h), math.floor((R_l + half) / table.h) + 1)

    def _route_contact(self, dx: float, R_belt: float, lift: float, speed: float) -> ContactForces:
        """``RoadContact.contact(0, dx, R_belt, lift, speed, 0)`` by the compiled step's route (bit for bit the same
        forces, ``tests/models/test_road_contact.py``): one GIL-free call where the route is the kernel's, so that
        instances initialising in parallel threads do not take turns at the GIL dozens of times; the Python
        route where it is not (preview roads, trapezoidal and half-round cleats, single-point contact).

        Raises:
            ContactError: the solve failed.
        """
        route = self.road_contact.route_for(speed)
        c, w = self._contact_c, self._contact_w
        while True:
            code = rs.contact_kernel(self._s0, dx, R_belt, lift, 0.0, self._pv, route.rd, route.table.tab, route.arrays(),
                                     c, w)
            if code == rs.DONE:
                return _forces_of(c)
            if code == rs.NEED_POINT:
                route.table.fill(int(w[rs.W_POINT]))
            elif code == rs.NEED_BAND:
                route.set_band(int(w[rs.W_POINT]))
            elif code == rs.NEED_CONTACT:
                return self.road_contact.contact(self._s0, dx, R_belt, lift, speed, 0.0)
            else:
                raise ContactError(route.solver.failure_message(float(w[rs.W_COMP]), int(w[rs.W_POINT])))

    def axle_height_for_load(self, load: float, speed: float = 0.0, road_height: float = 0.0) -> float:
        """Axle height [m] at which the static spindle force Fz equals ``load`` [N] (flat road/drum top)."""
        p = self.params

        def spindle(z_a):
            return self.initialise(axle_z=z_a, speed=speed, road_height=road_height).Fz

        z = statics.axle_height_for_load(spindle, load, p.R + p.h0 + road_height,
                                         max_compression=min(statics.MAX_COMPRESSION, self.config.max_penetration))
        self._initialised = False
        return z

    # ---- stepping -------------------------------------------------------------------------------------
    def _rhs_and_jacobian(self, y, t_mid, s_mid, psi_mid):
        """Rigid-ring right-hand side and Jacobian at the interval's midpoint, with the contact there."""
        st = self._st
        V = float(st[rs.IN_V])
        _x_a, z_a = self._axle(t_mid)
        c = self.road_contact.contact(s_mid, y[0], z_a + y[1], self._lift(float(st[rs.IN_RH])), V, psi_mid + y[4])
        f, J = self.ring.rhs_and_jacobian(y, float(st[rs.AXLE_VX]), float(st[rs.AXLE_VZ]), V,
                                          float(st[rs.IN_TQ]), c)
        return f, J, c

    def step(self, dt: float, road_height: float, axle_x: float, axle_z: float, speed: float,
             drive_torque: float = 0.0) -> StepOutputs:
        """Advance the model by one communication step.

        Args:
            dt: communication step [s], 1e-6 <= dt <= 1.
            road_height, axle_x, axle_z, speed, drive_torque: inputs held over [t, t + dt] (see module
                docstring for units and meaning).

        Returns:
            Outputs at t + dt.

        Raises:
            ModelInputError: a non-finite, out-of-range or physically invalid input (state unchanged).
        """
        self.advance(dt, road_height, axle_x, axle_z, speed, drive_torque)
        return self._step_outputs()

    def advance(self, dt: float, road_height: float, axle_x: float, axle_z: float, speed: float,
                drive_torque: float = 0.0, checked: bool = False) -> int:
        """:meth:`step` without building the outputs: they are in :attr:`output_vector` (the instance's fast path).

        Args:
            dt, road_height, axle_x, axle_z, speed, drive_torque: as :meth:`step`.
            checked: the caller has checked that dt and the inputs are floats within their ranges (the instance
                does, with the interface's ranges, which are these); they are then not checked again.

        Returns:
            0, or 1 + the index in :data:`tire_fmu.physics.ring_step.OUTPUT_FIELDS` of the first non-finite output
            (the model advanced, :attr:`output_vector` keeps the last finite outputs).

        Raises:
            ModelInputError: as :meth:`step` (state unchanged).
        """
        if not self._initialised:
            raise RuntimeError("call initialise() before step()")
        # inputs checked once, with plain float comparisons (NaN fails every one); anything else gets the
        # detailed checks, which convert or name the variable, the value and the limit
        if not checked:
            if not (type(dt) is float and _DT_MIN <= dt <= _DT_MAX):
                dt = self._check_step(dt)
            if not (type(road_height) is float and -_M["road_height"] <= road_height <= _M["road_height"]
                    and type(axle_x) is float and -_M["axle_x"] <= axle_x <= _M["axle_x"]
                    and type(axle_z) is float and -_M["axle_z"] <= axle_z <= _M["axle_z"]
                    and type(speed) is float and -_M["speed"] <= speed <= _M["speed"]
                    and type(drive_torque) is float and -_M["drive_torque"] <= drive_torque <= _M["drive_torque"]):
                v = self._check_inputs(road_height, axle_x, axle_z, speed, drive_torque)
                road_height, axle_x, axle_z, speed, drive_torque = (v[name] for name in _INPUT_NAMES)
        w, st = self._w, self._st
        turned, world_x = self.turned, axle_x
        if turned:      # the heading's path (_wheel_path): the compiled step sees the in-plane axle coordinate x_p
            axle_x, d = self._wheel_path(world_x, speed, dt, self.s_at(float(st[rs.OUT_T])))
        if self._speed_mode:
            # the held spin input: omega_a from the first grid point of the step on (undone by _roll_back)
            self._spin_before = st[rs.Y + OMEGA_A]
            st[rs.Y + OMEGA_A] = self.spin_speed
        w[rs.W_NEW:rs.W_DT + 1] = (road_height, axle_x, axle_z, speed, drive_torque, dt)
        route = self.road_contact.route_for(speed)
        rd, table = route.rd, route.table
        preview = self.preview
        saved_preview = None
        if preview is not None:
            saved_preview = (preview.s, preview.z, preview.exact_from)
            t0 = float(st[rs.OUT_T])
            s_now = rs.grid_s_at(t0, st[rs.T], st[rs.T_PREV], st[rs.S], st[rs.S_PREV])
            preview.add(s_now + self.config.preview_distance, road_height, s_now)
        pending = self.pending
        if pending[0] != 0.0:
            # the one-call step (models/fast_step.py) began this step (the inputs above, the same values) and stopped
            # with this request: go on from it as if the first step_kernel call below had returned it
            code = int(pending[1])
            pending[0] = 0.0
        else:
            code = rs.step_kernel(st, w, self._backup, self._pv, rd, table.tab, route.arrays(), self.output_vector)
        while code != rs.DONE:
            self._answer(code, route, axle_z, saved_preview)
            code = rs.step_kernel(st, w, self._backup, self._pv, rd, table.tab, route.arrays(), self.output_vector)
        if turned:
            self._commit_path(world_x, d, axle_x)
        return int(w[rs.W_BAD])

    def _answer(self, code: int, route, axle_z: float, saved_preview) -> None:
        """Answer the compiled step's request ``code`` (a contact, a table point, a band) so that it can go on, or
        restore the state of the step's start and raise the error it stands for (ModelInputError naming axle_z)."""
        w = self._w
        if code == rs.NEED_CONTACT:
            try:
                c = self.road_contact.contact(*w[rs.W_REQ:rs.W_REQ + 6].tolist())
            except ContactError as exc:
                self._roll_back(saved_preview)
                raise ModelInputError("axle_z", axle_z, f"contact solve failed: {exc}") from exc
            except ModelInputError:
                self._roll_back(saved_preview)          # a preview road reversed beyond its buffer
                raise
            w[rs.W_C:rs.W_C + 6] = c
            w[rs.W_HAVE_C] = 1.0
        elif code == rs.NEED_POINT:
            route.table.fill(int(w[rs.W_POINT]))
        elif code == rs.NEED_BAND:
            route.set_band(int(w[rs.W_POINT]))
        elif code == rs.PENETRATION:
            self._roll_back(saved_preview)
            raise self._penetration_error(float(w[rs.W_COMP]), axle_z)
        elif code == rs.CONTACT_FAILED:
            self._roll_back(saved_preview)
            message = route.solver.failure_message(float(w[rs.W_COMP]), int(w[rs.W_POINT]))
            raise ModelInputError("axle_z", axle_z, f"contact solve failed: {message}")
        else:
            self._roll_back(saved_preview)
            raise ModelInputError("axle_z", axle_z, "contact solve failed: singular integrator matrix")

    @staticmethod
    def _check_step(dt) -> float:
        try:
            dtf = float(dt)
        except (TypeError, ValueError):
            raise ModelInputError("dt", dt, "must be a number") from None
        if not math.isfinite(dtf) or not _DT_MIN <= dtf <= _DT_MAX:
            raise ModelInputError("dt", dt, "communication step must be in [1e-6, 1] s")
        return dtf

    def _roll_back(self, saved_preview) -> None:
        """Restore the state saved when the rejected step started (and the preview buffer)."""
        self._st[:] = self._backup
        if self._speed_mode:
            self._st[rs.Y + OMEGA_A] = self._spin_before
        self._w[rs.W_PHASE] = self._w[rs.W_HAVE_C] = 0.0
        if saved_preview is not None:
            self.preview.s, self.preview.z, self.preview.exact_from = saved_preview

    def output_value(self, name: str) -> float:
        """The output ``name`` (a field of :class:`StepOutputs`) of the last step with finite outputs."""
        return float(self.output_vector[_OUT_INDEX[name]])

    def _step_outputs(self) -> StepOutputs:
        """The outputs the kernel computed last (w[W_OUT:]) as :class:`StepOutputs`."""
        o = self._w[rs.W_OUT:rs.W_OUT + rs.N_OUT].tolist()
        o[-1] = int(o[-1])
        return StepOutputs(*o)

    def bad_output(self, code: int) -> tuple[str, float]:
        """(name, value) of the non-finite output that :meth:`advance` reported with ``code``."""
        k = code - 1
        return rs.OUTPUT_FIELDS[k], float(self._w[rs.W_OUT + k])

    def s_at(self, t: float) -> float:
        """Road coordinate under the axle at time t (between the last two grid points)."""
        st = self._st
        return rs.grid_s_at(float(t), st[rs.T], st[rs.T_PREV], st[rs.S], st[rs.S_PREV])

    # ---- state ----------------------------------------------------------------------------------------
    def get_state(self):
        """Snapshot of all hidden state (picklable); :meth:`set_state` restores it bit-identically."""
        state = {"st": self._st.copy(), "out": self.output_vector.copy(), "initialised": self._initialised}
        # the preview buffer as plain arrays: the FMU's state format (fmu_build/fmu_state.py) writes data, not objects
        preview = self.preview
        state["preview"] = None if preview is None else {"s": preview.s.copy(), "z": preview.z.copy(),
                                                         "keep_behind": preview.keep_behind,
                                                         "exact_from": preview.exact_from}
        # warm starts of the contact solvers affect the converged result only below the Newton tolerance;
        # they are saved too so that a restored run is bit-identical
        state["warm"] = copy.deepcopy(self.road_contact.warm_states())
        state["axle_y"], state["s0"] = self.axle_y, self._s0
        state["heading"] = (self.heading, self._psi_last, self._X_last, self._Y_last, self._d, self.belt_along)
        return state

    def set_state(self, state) -> None:
        """Restore a snapshot taken by :meth:`get_state`."""
        state = copy.deepcopy(state)
        self._st[:] = state["st"]
        self.output_vector[:] = state["out"]
        self._initialised = state["initialised"]
        self._w[rs.W_PHASE] = self._w[rs.W_HAVE_C] = 0.0
        (self.heading, self._psi_last, self._X_last, self._Y_last, self._d,
         self.belt_along) = state.get("heading", (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        self.set_lateral_position(state.get("axle_y", 0.0))
        self._s0 = state.get("s0", 0.0)
        if not self.turned:                             # the section at axle_y (a line of a later step replaced)
            self.road_contact.set_lateral_position(self.axle_y)
            self._pv[rs.M_ROAD_Z] = self.road.profile.cross_slope * self.axle_y
        buffered = state["preview"]
        if buffered is None:
            self.road_contact.preview = None
        else:
            preview = PreviewRoad(buffered["keep_behind"])
            preview.s, preview.z = buffered["s"], buffered["z"]
            preview.exact_from = float(buffered.get("exact_from", -np.inf))     # states saved before issue 22's
            self.road_contact.preview = preview
        self.road_contact.set_warm_states(state.get("warm", {}))

    # ---- linearisation --------------------------------------------------------------------------------
    def linearised_modes(self, axle_z: float, speed: float, rim: str = "fixed") -> list[dict]:
        """Natural frequencies and damping ratios of the rigid ring linearised about the static state.

        Args:
            axle_z: axle height [m] of the static state; speed: rolling speed [m/s].
            rim: "fixed" -- the axle (rim centre) is held, as on a drum rig and in this model;
                "free" -- the rim translates under a constant load (thesis Eq. 3.113, mass m_a).

        Returns:
            A list of modes sorted by frequency: dicts with frequency_Hz, damping_ratio and the dominant
            degree of freedom ("vertical", "longitudinal", "rotation_belt", "rotation_rim", ...).
        """
        self.initialise(axle_z=axle_z, speed=speed)
        g = self.grid
        y = g.y
        f, J, c = self._rhs_and_jacobian(y, g.t, 0.0, 0.0)
        if rim == "free":
            J = free_rim_matrix(J, y, self.params, self.ring.contact_column(y, c))
        modes = modes_of(J, self.params)
        self._initialised = False
        return modes
