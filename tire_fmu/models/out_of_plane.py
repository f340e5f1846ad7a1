"""The coupled model with the out-of-plane layer (issue 22): the FMU's model (registry key ``coupled``).

:class:`OutOfPlaneTireModel` composes the in-plane :class:`~tire_fmu.models.coupled.CoupledTireModel` (unchanged:
its compiled step is :mod:`tire_fmu.physics.ring_step`) and the out-of-plane rigid ring with its footprint brush
(:mod:`tire_fmu.physics.out_of_plane`), as that module's *wiring plan* asks: a layer after the in-plane step, on
the same communication step, not branches inside the in-plane code.  Per communication step [t, t + dt]:

1. the in-plane step runs first (its own grid h, its own contact), with the friction coefficient mu mu_scale, its
   whole tread force (nominal F_cx included) scaled by the combined-slip factor s = F_x / F_x^pure of the footprint
   brush of the *last* step and clipped to the part of the friction circle its F_y leaves, with mu at the combined
   sliding speed hypot(V_sx, V_y) (``rigid_ring.combined_tread_force_kernel``; explicit coupling lagged one
   communication step: the lateral state changes slowly against dt; s is exactly 1.0, F_y and V_y exactly 0 with
   no side slip, camber or yaw, so that the in-plane step is the same numbers as the plain model's);
2. the out-of-plane layer takes from it the contact at t + dt (F_z, the contact length 2a, K_z = |dF_z/dR_l|), the
   loaded radius R_l (belt centre above the road), the belt spin omega_b and the longitudinal slip
   kappa = F_s / C_x of the in-plane brush (C_x = k_tx 2 a^2, Eq. 3.107), and integrates its 8 states over dt with
   the inputs held, in ceil(dt / h) substeps of the linearly implicit midpoint rule (h <= :data:`LAYER_STEP` =
   1 ms; :func:`~tire_fmu.physics.out_of_plane.layer_step_kernel`).  Why once per communication step with substeps
   and not on the in-plane grid: the in-plane kernel's grid loop is compiled and returns only at the communication
   point, and the layer must not branch inside it.  Why 1 ms is enough: the midpoint rule is A-stable (exact
   trapezoidal for the linear sidewall, lag and tread dynamics), so no step is unstable; at h = 1 ms the 36-40 Hz
   lateral/yaw/camber modes have omega h ~ 0.25 (phase error ~0.5 %), the stiffest mode, the belt on the tread's
   lateral spring 2 a c_py (~75 Hz, damped by the brush lag), omega h ~ 0.46, and the brush lag a/|V| (3 ms at
   60 km/h) has h |V| / a = 0.33 (at 100 m/s, 2: damped, not oscillating, as the trapezoidal factor (1 - 1)/(1 + 1)
   = 0).  Measured: the 2 deg step response (steady F_y and its 63 % rise time) agrees with 0.5 ms substeps within
   0.01 %;
3. the footprint: where the in-plane step solved the last contact (the compiled solve, ``ROUTE_SAMPLED``: cleats,
   random roads; or the Python side's solve with the same solver, :meth:`OutOfPlaneTireModel._solve_arrays`:
   trapezoidal and half-round cleats, preview roads, ``contact_table = false``) the brush runs on the solve's node
   forces resampled on :data:`N_FOOTPRINT_NODES` segments (:func:`~tire_fmu.physics.out_of_plane.solved_nodes_kernel`;
   the solver's result arrays are read, not changed); on the flat-road table on each table point's stored solve
   shape (``table_nodes_kernel``); only a contact that matches neither takes Pacejka's parabolic
   pressure q_z = 3 F_z / (4a) (1 - (x/a)^2) (:func:`~tire_fmu.physics.out_of_plane.parabolic_footprint`; README,
   "Out-of-plane tire", Footprint).  :attr:`OutOfPlaneTireModel.footprint_from_solve` tells which; the nominal force
   F_cx of the in-plane state is the footprint's element shear (``nominal_shear_kernel``).

Lateral tread stiffness (lead's decision, issue 22): c_py = k_tx (``derive_out_of_plane(lateral_tread="k_tx")``).
Rubber is isotropic, so the lateral brush stiffness equals the longitudinal one that the in-plane slip force
already uses (k_tx, set from C_x = 20 F_z, not from lateral data); the contact solve's tread stiffness k_Gs
overestimates the slip stiffness ~4x laterally as it does longitudinally (C_Falpha 51 F_z against the field's
12-20).  The k_Gs option stays in :func:`~tire_fmu.parameters.out_of_plane.derive_out_of_plane` and here
(``lateral_tread``).  eps_gamma = 0 (not in the thesis).

Inputs of the layer (TYDEX C-axis at the wheel centre, SI; :data:`tire_fmu.interface.INPUTS`): ``lateral_velocity``
V_y [m/s] of the wheel centre in the wheel frame (slip angle alpha = -atan(V_y / |V|), ISO 8855), ``camber``
gamma [rad] (about +x: > 0 leans the top of the wheel to -y), ``yaw_rate`` r [rad/s] of the rim about +z (turn
slip through the belt's yaw rate), ``mu_scale`` [-] on the friction coefficient.  The rim's roll rate is taken as
0 (camber held over each step).  Steer is the master's: it gives the wheel-centre velocity in the wheel frame.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from ..interface import ModelInputError, StepOutputs
from ..parameters import TireParameters
from ..parameters.out_of_plane import derive_out_of_plane
from ..physics import out_of_plane as op
from ..physics import ring_step as rs
from ..physics.out_of_plane import L_BAD, L_CAM, L_CODE, L_DT, L_FY, L_SCALE, L_VY, L_YAW, layer_kernel
from ..physics.rigid_ring import P_FXS, P_FYL, P_MU, P_VSY
from ..roads.profiles import varies_across
from .config import ModelConfig
from .coupled import CoupledTireModel
from .fast_step import pressure_centre

#: nodes of the parabolic footprint of the brush (the table route's fallback, module docstring).  The node count sets
#: how much of the trailing edge slides at small slip (the last nodes carry little load): F_y / alpha at 0.25 deg,
#: 4 kN, 60 km/h is 69338 / 68192 / 67840 / 67912 N/rad at 16 / 24 / 32 / 48 nodes (measured): 32 nodes are within
#: 0.1 % of 48 there, and F_y within 0.02 % at 2 deg
N_FOOTPRINT_NODES = 32
#: largest substep of the layer [s] (module docstring, step 2): F_y at 2 deg and its 63 % rise time agree with
#: 0.5 ms substeps within 0.01 % and 1 ms (measured at 4 kN, 60 km/h)
LAYER_STEP = 1e-3

#: the layer's inputs, after the in-plane model's (names of :data:`tire_fmu.interface.INPUTS`) and their defaults
LAYER_INPUTS = ("lateral_velocity", "camber", "yaw_rate", "mu_scale")
LAYER_DEFAULTS = (0.0, 0.0, 0.0, 1.0)
#: the layer's outputs, appended to the in-plane model's output vector
LAYER_OUTPUTS = ("Fy", "Mx", "Mz", "slip_angle", "slip_ratio", "camber_contact")
#: and the spin mode's reaction (issue 22): spin_torque, the sidewall torque on the rim (= My), last
OUTPUT_FIELDS = rs.OUTPUT_FIELDS + LAYER_OUTPUTS + ("spin_torque", "contact_point_x", "contact_point_y",
                                                     "contact_point_z")
_MY = rs.OUTPUT_FIELDS.index("My")
_BELT_X, _BELT_Z = rs.OUTPUT_FIELDS.index("belt_x"), rs.OUTPUT_FIELDS.index("belt_z")
_SPIN_TORQUE = OUTPUT_FIELDS.index("spin_torque")
_CP_X = OUTPUT_FIELDS.index("contact_point_x")
_N_IN = rs.N_OUT
_LIMITS = {"lateral_velocity": 100.0, "camber": 0.5, "yaw_rate": 100.0}
_MU_SCALE = (0.05, 5.0)


def _read_ring3d_text() -> str:
    from importlib import resources

    from ..parameters import ring3d
    return resources.files(ring3d.__package__).joinpath("data", f"{ring3d.DEFAULT_PARAMETER_SET}.toml").read_text(
        encoding="utf-8")


#: the 3D-ring set's TOML, read at import as the in-plane sets are (``parameters/sets.py``): a master may remove the
#: FMU's unpacked resources after instantiation
_RING3D_TEXT = _read_ring3d_text()


def _ring3d_set(R: float):
    """The 3D-ring set of Ch. 2 (``parameters/data/ring3d_205_55R16.toml``) on the ring radius R [m] of the in-plane
    set (the two must agree; an R set by the master keeps the 3D foundation per unit length)."""
    import dataclasses

    from ..parameters import ring3d

    name = ring3d.DEFAULT_PARAMETER_SET
    r3 = ring3d.parse_parameters(ring3d.SCHEMA.toml_document(_RING3D_TEXT, name), name=name, label=name)
    if r3.values["R"] != R:
        r3 = dataclasses.replace(r3, values={**r3.values, "R": float(R)})
    return r3


class OutOfPlaneTireModel:
    """The in-plane coupled model plus the out-of-plane layer (module docstring).

    Args:
        params: tire parameter set; config: model configuration (as :class:`CoupledTireModel`).
        lateral_tread: ``"k_tx"`` (default, the lead's decision) or ``"k_Gs"``.

    Every attribute the layer does not define is the in-plane model's (``grid``, ``road_contact``, ...).
    """

    OUT_OF_PLANE_INPUTS = LAYER_INPUTS

    def __init__(self, params: TireParameters, config: ModelConfig | None = None, lateral_tread: str = "k_tx"):
        self.inner = CoupledTireModel(params, config)
        self.params = params
        oop = derive_out_of_plane(ring3d=_ring3d_set(params.R), tire=params, lateral_tread=lateral_tread)
        self.oop_params = oop
        self.ring = op.OutOfPlaneRing(oop, airborne_time=self.inner.h)
        self._pv = self.ring.pv
        self._mu = float(params.mu)
        self._y = np.zeros(op.N_STATES)
        self._u = np.zeros(op.N_INPUTS)
        self._fo = np.zeros(op.N_OUT)
        self._x = np.zeros(N_FOOTPRINT_NODES)
        self._fz = np.zeros(N_FOOTPRINT_NODES)
        self._fx0 = np.zeros(N_FOOTPRINT_NODES)
        self._y_old = np.zeros(op.N_STATES)
        # the layer's inputs of the last step (lateral_velocity, camber, yaw_rate, mu_scale), an array that the one-call
        # step of models/fast_step.py writes; the couplings and friction a step that it began set, saved for a refusal
        # in the step's Python part ([1, the five values of ``before`` in advance()])
        self._layer_in = np.array(LAYER_DEFAULTS, dtype=float)
        self.pending_before = np.zeros(6)
        self.output_vector = np.zeros(len(OUTPUT_FIELDS))
        self._work = np.zeros(len(OUTPUT_FIELDS))
        self._lay = np.zeros(op.N_LAY)
        self._lay[[op.L_KTX, op.L_RE, op.L_UNIFORM, op.L_H, op.L_SCALE]] = (
            float(self.inner.ring.k_tx), float(self.inner.R_e),
            1.0 if self.inner.config.road_height_mode == "uniform" else 0.0, LAYER_STEP, 1.0)
        self.output_fields = OUTPUT_FIELDS
        self._route = None
        self._caller_rd = None
        self._solve = ()

    def __getattr__(self, name):
        # only reached for attributes not found on the layer: the in-plane model's
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)

    # ---- inputs -----------------------------------------------------------------------------------------------
    @staticmethod
    def _check_layer(lateral_velocity, camber, yaw_rate, mu_scale) -> tuple:
        values = (lateral_velocity, camber, yaw_rate, mu_scale)
        out = []
        for name, value in zip(LAYER_INPUTS, values):
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise ModelInputError(name, value, "must be a number") from None
            lo, hi = _MU_SCALE if name == "mu_scale" else (-_LIMITS[name], _LIMITS[name])
            if not (lo <= v <= hi):                       # NaN fails too
                raise ModelInputError(name, value, f"must be finite and in [{lo:g}, {hi:g}]")
            out.append(v)
        return tuple(out)

    def _set_friction(self, mu_scale: float) -> None:
        """mu mu_scale into both layers' parameter vectors (mu_scale == 1: the parameter itself, bit for bit)."""
        mu = self._mu if mu_scale == 1.0 else self._mu * mu_scale
        self.inner._pv[P_MU] = mu
        self._pv[op.P_MU] = mu

    # ---- the layer ----------------------------------------------------------------------------------------------
    def _run_layer(self, dt: float, lateral_velocity: float, camber: float, yaw_rate: float, code: int) -> int:
        """:func:`~tire_fmu.physics.out_of_plane.layer_kernel` after the in-plane step (code: its code): the inputs
        and footprint from the in-plane state, the layer's substeps over dt, the factor and the outputs.  Returns
        the code of :meth:`advance`."""
        lay = self._lay
        lay[op.L_DT] = dt
        lay[op.L_VY] = lateral_velocity
        lay[op.L_CAM] = camber
        lay[op.L_YAW] = yaw_rate
        lay[op.L_CODE] = code
        self._y_old[:] = self._y
        speed = float(self.inner._st[rs.IN_V])
        info = op.layer_kernel(self.inner._st, self.inner.output_vector, self._y, self._u, self._x, self._fz,
                               self._fx0, self._pv, self._fo, lay, self._work, self.output_vector,
                               *self._solve_arrays(speed), self.inner.road_contact.route_for(speed).table.tab,
                               self.inner._pv)
        if info != 0:
            self._y[:] = self._y_old
            raise RuntimeError("out-of-plane layer: singular integrator matrix")
        self.output_vector[_SPIN_TORQUE] = self.output_vector[_MY]
        self._contact_point(self.output_vector)
        if code == 0 and lay[op.L_BAD] != 0.0:
            code = int(lay[op.L_BAD])
        return code

    def _contact_point(self, out: np.ndarray) -> None:
        """The contact point's world x, y, z [m] into out (interface's ``contact_point_*``): the footprint's pressure
        centre (the brush nodes' sum of f_z x / F_z, x from the belt centre) ahead of belt_x; laterally axle_y plus
        the belt's displacement y_b, the cambered belt's foot R_l tan(gamma_a + gamma_b) (C-axis: camber about +x
        moves the bottom of the wheel to +y) and the rows' pressure-centre shift y_p (``contact_slips_kernel``);
        height the road's under the pressure centre: its base level belt_z - R_l (R_l is the belt centre's height
        above it: the uniform lift and a cross slope's) plus the road profile's height at the pressure centre's road
        coordinate (a cleat's top, a random road's height).  Airborne: no pressure centre, no y_p."""
        u, y = self._u, self._y
        gamma = u[op.U_GA] + y[op.GAM_B]
        R_l = u[op.U_RL]
        Fz = u[op.U_FZ]
        x_p = y_p = 0.0
        if Fz > 0.0 and u[op.U_LEN] > 0.0:
            x_p = pressure_centre(self._fz, self._x)       # the one-call step's summation (models/fast_step.py)
            y_p = -gamma * u[op.U_KZ] * self._pv[op.P_W] ** 2 / (12.0 * Fz)
        inner = self.inner
        lateral = y[op.Y_B] + R_l * math.tan(gamma) + y_p
        if inner.turned:
            # on the heading's path: the offsets along (belt, pressure centre) and across the wheel plane (C-axis x,
            # y) rotated by the heading psi into the world, from the axle's world position
            X, Y, psi = inner.world_axle
            along = inner.belt_along + x_p
            c, s = math.cos(psi), math.sin(psi)
            out[_CP_X] = X + along * c - lateral * s
            out[_CP_X + 1] = Y + along * s + lateral * c
        else:
            out[_CP_X] = out[_BELT_X] + x_p
            out[_CP_X + 1] = inner.axle_y + y[op.Y_B] + R_l * math.tan(gamma) + y_p
        st = inner._st
        out[_CP_X + 2] = out[_BELT_Z] - R_l + inner.road_contact.height_at(inner.s_at(float(st[rs.OUT_T]))
                                                                           + float(st[rs.Y]) + x_p)

    def _solve_arrays(self, speed: float) -> tuple:
        """(route vector, results, contact positions, per-node output, node angles) of the contact solver at
        ``speed``, which the layer reads for the solve's node shape (:func:`~tire_fmu.physics.out_of_plane.
        solved_nodes_kernel`); cached per route (the solver keeps these arrays).

        On a route whose contacts the Python side solves (``ROUTE_CALLER``, ``ROUTE_LEVEL``: trapezoidal and
        half-round cleats, preview roads, ``contact_table = false``) the same solver's result arrays hold the last
        Python solve (``RoadContact.contact`` -> ``ContactSolver.solve_band``), so the layer reads them as the
        compiled route's: through a copy of the route vector marked sampled, with the band of that solve
        (:meth:`~tire_fmu.physics.contact.ContactSolver.band_half_width`, updated per step in :meth:`advance`);
        the kernel still takes the node shape only when the result is the last contact's, bit for bit."""
        route = self.inner.road_contact.route_for(speed)
        if route is not self._route:
            b = route.solver.kernel_buffers()
            self._route = route
            rd = route.rd
            self._caller_rd = None
            if rd[rs.R_ROUTE] != rs.ROUTE_SAMPLED:
                rd = rd.copy()
                rd[rs.R_ROUTE] = rs.ROUTE_SAMPLED
                self._caller_rd = rd
            self._solve = (rd, b[rs.CX_RES], b[rs.CX_OUT_A], b[rs.CX_OUT_NODE], b[rs.CX_PHI])
        if self._caller_rd is not None:
            self._caller_rd[rs.R_BAND_M] = route.solver.band_half_width
        return self._solve

    def fast_step_arrays(self, speed: float) -> list | str:
        """The arrays of the one-call step (:func:`tire_fmu.models.fast_step.fast_step_kernel`, without its io vector)
        at ``speed`` [m/s], or why this configuration has none: its glue must be what that kernel mirrors (a road
        constant across y and not a drum, no preview road, spin mode 'torque', the flexible contact, a compiled route
        whose profile the kernel's height reads: flat, tabulated or random), and the layer's solve arrays the
        route's own (the compiled route)."""
        inner = self.inner
        config, profile = inner.config, inner.road.profile
        if inner.preview is not None or config.spin_mode != "torque" or config.contact_mode != "flexible":
            return "a preview road, spin mode 'speed' or the single-point contact"
        if config.drum_radius != 0.0 or varies_across(profile):
            return "a drum or a road that varies across y"
        route = inner.road_contact.route_for(speed)
        rd = route.rd
        if rd[rs.R_ROUTE] == rs.ROUTE_CALLER or rd[rs.R_PROFILE] not in (rs.PROFILE_FLAT, rs.PROFILE_TABULATED,
                                                                        rs.PROFILE_RANDOM):
            return "a contact route or profile of the Python side"
        self._solve_arrays(speed)
        if route is not self._route or self._caller_rd is not None:
            return "the layer reads a Python-side solve"
        return [inner._st, inner._w, inner._backup, inner._pv, rd, route.table.tab, *route.arrays(),
                inner.output_vector, inner.path_state, inner.pending, self._y, self._y_old, self._u, self._x, self._fz,
                self._fx0, self._pv, self._fo, self._lay, self._work, self.output_vector, *self._solve, self._layer_in,
                self.pending_before]

    @property
    def footprint_from_solve(self) -> bool:
        """True when the last step's brush ran on the contact solve's node shape (False: the parabola)."""
        return bool(self._lay[op.L_NODES] != 0.0)

    @property
    def _scale(self) -> float:
        """The combined-slip factor F_x / F_x^pure of the last step (1 without side slip or camber)."""
        return float(self._lay[op.L_SCALE])

    # ---- static state -------------------------------------------------------------------------------------------
    def initialise(self, axle_x: float = 0.0, axle_z: float | None = None, speed: float = 0.0,
                   road_height: float = 0.0, drive_torque: float = 0.0, time: float = 0.0,
                   lateral_velocity: float = 0.0, camber: float = 0.0, yaw_rate: float = 0.0,
                   mu_scale: float = 1.0) -> StepOutputs:
        """:meth:`CoupledTireModel.initialise` (the in-plane static state with the set's mu), then the layer's steady
        state for the held lateral inputs (zero with none; a steady state that does not exist, beyond the friction
        limit, starts from zero)."""
        vy, cam, r, ms = self._check_layer(lateral_velocity, camber, yaw_rate, mu_scale)
        self._set_friction(ms)
        self.inner._pv[[P_FXS, P_FYL, P_VSY]] = (1.0, 0.0, 0.0)      # the in-plane static state: pure slip
        self.inner.initialise(axle_x=axle_x, axle_z=axle_z, speed=speed, road_height=road_height,
                              drive_torque=drive_torque, time=time)
        self.inner.output_vector[:] = self.inner._w[rs.W_OUT:rs.W_OUT + rs.N_OUT]
        self._y[:] = 0.0
        self._fo[:] = 0.0
        self._lay[op.L_SCALE] = 1.0
        self._layer_in[:] = (vy, cam, r, ms)
        self._run_layer(0.0, vy, cam, r, 0)                 # dt = 0: the inputs, footprint and outputs only
        contact = self._u[op.U_FZ] > 0.0
        if contact and (vy != 0.0 or cam != 0.0 or r != 0.0):
            fp = op.Footprint(self._x.copy(), self._fz.copy(), self._fx0.copy(), float(self._u[op.U_DX]), 0.0,
                              0.5 * float(self._u[op.U_LEN]), float(self._u[op.U_KZ]))
            w = op.WheelInputs(*(float(self._u[k]) for k in (op.U_V, op.U_VY, op.U_RA, op.U_PA, op.U_GA,
                                                               op.U_OMEGA, op.U_KAPPA, op.U_RL)))
            try:
                self._y[:] = self.ring.steady_state(w, fp)
            except RuntimeError:
                self._y[:] = 0.0
            self._run_layer(0.0, vy, cam, r, 0)
        self._lay[op.L_SCALE] = 1.0          # the in-plane static state is the pure-slip one
        return self._step_outputs()

    def _step_outputs(self) -> StepOutputs:
        o = self.output_vector.tolist()
        o[rs.N_OUT - 1] = int(o[rs.N_OUT - 1])
        return StepOutputs(*o)

    # ---- stepping -----------------------------------------------------------------------------------------------
    def step(self, dt: float, road_height: float, axle_x: float, axle_z: float, speed: float,
             drive_torque: float = 0.0, lateral_velocity: float = 0.0, camber: float = 0.0, yaw_rate: float = 0.0,
             mu_scale: float = 1.0) -> StepOutputs:
        """Advance one communication step (arguments: :meth:`CoupledTireModel.step` and the layer's inputs)."""
        self.advance(dt, road_height, axle_x, axle_z, speed, drive_torque, lateral_velocity, camber, yaw_rate,
                     mu_scale)
        return self._step_outputs()

    def advance(self, dt: float, road_height: float, axle_x: float, axle_z: float, speed: float,
                drive_torque: float = 0.0, lateral_velocity: float = 0.0, camber: float = 0.0,
                yaw_rate: float = 0.0, mu_scale: float = 1.0, checked: bool = False) -> int:
        """:meth:`step` without building the outputs (in :attr:`output_vector`); the code of
        :meth:`CoupledTireModel.advance` (1 + index of a non-finite output in :attr:`output_fields`).

        Raises:
            ModelInputError: a bad input (both layers' states unchanged).
        """
        if not checked:
            lateral_velocity, camber, yaw_rate, mu_scale = self._check_layer(lateral_velocity, camber, yaw_rate,
                                                                             mu_scale)
        inner = self.inner
        lay = self._lay
        pv_in = inner._pv
        saved = self.pending_before
        if saved[0] != 0.0:         # a step the one-call step began (models/fast_step.py): its values before it
            before = tuple(saved[1:].tolist())
            saved[0] = 0.0
        else:
            before = (pv_in[P_MU], self._pv[op.P_MU], pv_in[P_FXS], pv_in[P_FYL], pv_in[P_VSY])
        if mu_scale != self._layer_in[3]:
            self._set_friction(mu_scale)
        pv_in[P_FXS] = lay[L_SCALE]
        pv_in[P_FYL] = lay[L_FY]
        pv_in[P_VSY] = lateral_velocity
        try:
            code = inner.advance(dt, road_height, axle_x, axle_z, speed, drive_torque, checked=checked)
        except ModelInputError:
            # a refused step leaves both layers as they were: the couplings and the friction set for it too
            pv_in[P_MU], self._pv[op.P_MU], pv_in[P_FXS], pv_in[P_FYL], pv_in[P_VSY] = before
            raise
        self._layer_in[:] = (lateral_velocity, camber, yaw_rate, mu_scale)
        # _run_layer, inline (the FMU's hot path)
        lay[L_DT] = dt
        lay[L_VY] = lateral_velocity
        lay[L_CAM] = camber
        lay[L_YAW] = yaw_rate
        lay[L_CODE] = code
        y = self._y
        self._y_old[:] = y
        route = inner.road_contact.route_for(speed)
        if route is not self._route or self._caller_rd is not None:
            self._solve_arrays(speed)
        rd, res, out_a, out_node, phi = self._solve
        if layer_kernel(inner._st, inner.output_vector, y, self._u, self._x, self._fz, self._fx0, self._pv,
                        self._fo, lay, self._work, self.output_vector, rd, res, out_a, out_node, phi,
                        route.table.tab, inner._pv) != 0:
            y[:] = self._y_old
            raise RuntimeError("out-of-plane layer: singular integrator matrix")
        out = self.output_vector
        out[_SPIN_TORQUE] = out[_MY]
        self._contact_point(out)
        if code == 0 and lay[L_BAD] != 0.0:
            code = int(lay[L_BAD])
        return code

    def bad_output(self, code: int) -> tuple[str, float]:
        """(name, value) of the non-finite output that :meth:`advance` reported with ``code``."""
        if code <= _N_IN:
            return self.inner.bad_output(code)
        return OUTPUT_FIELDS[code - 1], float(self._work[code - 1])

    def output_value(self, name: str) -> float:
        """The output ``name`` of the last step with finite outputs."""
        return float(self.output_vector[OUTPUT_FIELDS.index(name)])

    # ---- state --------------------------------------------------------------------------------------------------
    def get_state(self):
        """Snapshot of both layers (picklable, plain data); :meth:`set_state` restores it bit-identically."""
        return {"in_plane": self.inner.get_state(), "y": self._y.copy(), "u": self._u.copy(), "fo": self._fo.copy(),
                "x": self._x.copy(), "fz": self._fz.copy(), "lay": self._lay.copy(), "inputs": self._layer_in.tolist(),
                "out": self.output_vector.copy()}

    def set_state(self, state) -> None:
        """Restore a snapshot of :meth:`get_state`."""
        state = copy.deepcopy(state)
        self.inner.set_state(state["in_plane"])
        self._y[:] = state["y"]
        self._u[:] = state["u"]
        self._fo[:] = state["fo"]
        self._x[:] = state["x"]
        self._fz[:] = state["fz"]
        self._lay[:] = state["lay"]
        self._layer_in[:] = list(state["inputs"])
        self.output_vector[:] = state["out"]
        self._set_friction(float(state["inputs"][3]))
