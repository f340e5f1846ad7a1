"""The coupled model with the out-of-plane layer (issue 22): the FMU's model (registry key ``coupled``).

:class:`OutOfPlaneTireModel` composes the in-plane :class:`~tire_fmu.models.coupled.CoupledTireModel` (unchanged:
its compiled step is :mod:`tire_fmu.physics.ring_step`) and the out-of-plane rigid ring with its footprint brush
(:mod:`tire_fmu.physics.out_of_plane`), as that module's *wiring plan* asks: a layer after the in-plane step, on
the same communication step, not branches inside the in-plane code.  Per communication step [t, t + dt]:

1. the in-plane step runs first (its own grid h, its own contact), with the friction coefficient mu mu_scale and
   its longitudinal slip force scaled by the combined-slip factor s = F_x / F_x^pure of the footprint brush of the
   *last* step (``rigid_ring.combined_tread_force_kernel``; explicit coupling lagged one communication step: the
   lateral state changes slowly against dt; s is exactly 1.0 with no side slip, camber or yaw, so that the in-plane
   step is the same numbers as the plain model's);
2. the out-of-plane layer takes from it the contact at t + dt (F_z, the contact length 2a, K_z = |dF_z/dR_l|), the
   loaded radius R_l (belt centre above the road), the belt spin omega_b and the longitudinal slip
   kappa = F_s / C_x of the in-plane brush (C_x = k_tx 2 a^2, Eq. 3.107), and integrates its 8 states over dt with
   the inputs held, in ceil(dt / h) substeps of the linearly implicit midpoint rule (h = the in-plane
   ``internal_step``, default 0.5 ms; :func:`~tire_fmu.physics.out_of_plane.layer_step_kernel`).  Why substeps
   and not the in-plane grid: the in-plane kernel's grid loop is compiled and returns only at the communication
   point, and the layer must not branch inside it; with h = 0.5 ms the 36-40 Hz lateral/yaw/camber modes have
   omega h ~ 0.13 (the trapezoidal rule's phase error ~0.1 %) and the brush lag a/|V| (3 ms at 60 km/h, 0.5 ms at
   100 m/s) is resolved too; the midpoint rule is A-stable, so a 1 ms or 1 s communication step stays stable
   either way (the substeps keep it accurate);
3. the footprint: the flat-road table route of the in-plane step keeps no node forces, so the brush runs on
   Pacejka's parabolic pressure q_z = 3 F_z / (4a) (1 - (x/a)^2) over the in-plane contact's length and load
   (:func:`~tire_fmu.physics.out_of_plane.parabolic_footprint`, :data:`N_FOOTPRINT_NODES` nodes, the wiring plan's
   fallback).  It is used on every route in this version, also where the in-plane step solves the contact (a
   cleat): the solve's F_z and length enter, its node shape not yet (README, "Out-of-plane tire": not yet there).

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
from ..physics.rigid_ring import C_FZ, C_K, C_LEN, C_N, F_S, OMEGA_B, P_FXS, P_MU
from .config import ModelConfig
from .coupled import CoupledTireModel

#: nodes of the parabolic footprint of the brush (the table route's fallback, module docstring)
N_FOOTPRINT_NODES = 24

#: the layer's inputs, after the in-plane model's (names of :data:`tire_fmu.interface.INPUTS`) and their defaults
LAYER_INPUTS = ("lateral_velocity", "camber", "yaw_rate", "mu_scale")
LAYER_DEFAULTS = (0.0, 0.0, 0.0, 1.0)
#: the layer's outputs, appended to the in-plane model's output vector
LAYER_OUTPUTS = ("Fy", "Mx", "Mz", "slip_angle", "slip_ratio", "camber_contact")
OUTPUT_FIELDS = rs.OUTPUT_FIELDS + LAYER_OUTPUTS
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
        self._scale = 1.0
        self._layer_in = list(LAYER_DEFAULTS)
        self.output_vector = np.zeros(len(OUTPUT_FIELDS))
        self.output_fields = OUTPUT_FIELDS
        self._k_tx = float(self.inner.ring.k_tx)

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
    def _layer_inputs(self, lateral_velocity, camber, yaw_rate) -> bool:
        """Fill u and the footprint from the in-plane state at its last grid point; True if in contact."""
        st = self.inner._st
        c = rs.C
        Fz, length, K, n = st[c + C_FZ], st[c + C_LEN], st[c + C_K], st[c + C_N]
        y = st[rs.Y:rs.Y + 9]
        u = self._u
        u[:] = 0.0
        V = float(st[rs.IN_V])
        lift = st[rs.IN_RH] if self.inner.config.road_height_mode == "uniform" else 0.0
        u[op.U_V], u[op.U_VY], u[op.U_RA], u[op.U_GA] = V, lateral_velocity, yaw_rate, camber
        u[op.U_OMEGA] = y[OMEGA_B]
        # belt centre above the road: the axle height at the grid point plus the belt's dz, minus the uniform lift
        u[op.U_RL] = st[rs.IN_AZ] + st[rs.AXLE_VZ] * (st[rs.T] - st[rs.IN_TIME]) + y[1] - lift
        if n == 0.0 or Fz <= 0.0 or length <= 0.0:
            return False
        a = 0.5 * length
        u[op.U_KAPPA] = y[F_S] / (self._k_tx * 2.0 * a * a)         # kappa = F_s / C_x, Eq. (3.107)
        u[op.U_FZ], u[op.U_LEN], u[op.U_KZ], u[op.U_XC] = Fz, length, abs(K), 0.0
        u[op.U_DX] = length / N_FOOTPRINT_NODES
        op.parabolic_nodes_kernel(Fz, a, 0.0, self._x, self._fz)
        return True

    def _layer_outputs(self, V: float, lateral_velocity: float, camber: float) -> None:
        """The layer's outputs into the output vector (after the in-plane outputs, copied first)."""
        o = self.output_vector
        o[:_N_IN] = self.inner.output_vector
        Fy, Mx, Mz = op.rim_loads_kernel(self._y, self._u, self._pv)
        omega = o[4]
        aV = abs(V)
        R_e = self.inner.R_e
        o[_N_IN] = Fy
        o[_N_IN + 1] = Mx
        o[_N_IN + 2] = Mz
        o[_N_IN + 3] = -math.atan(lateral_velocity / aV) if aV > 0.0 else 0.0      # ISO 8855 alpha
        o[_N_IN + 4] = (R_e * omega - V) / aV if aV > 0.0 else 0.0                  # practical slip kappa
        o[_N_IN + 5] = camber + self._y[op.GAM_B]

    def _combined_factor(self) -> float:
        """F_x / F_x^pure of the footprint brush in [0, 1] (1 without a longitudinal slip force).  Within 1e-12 of 1
        it is 1.0: the rows' lateral contributions cancel there only to rounding, and s == 1 keeps the in-plane
        step bit-identical (``rigid_ring.combined_tread_force_kernel``)."""
        fo = self._fo
        if fo[op.O_FXP] == 0.0:
            return 1.0
        s = fo[op.O_FX] / fo[op.O_FXP]
        if not math.isfinite(s) or abs(s - 1.0) < 1e-12:
            return 1.0
        return min(max(s, 0.0), 1.0)

    # ---- static state -------------------------------------------------------------------------------------------
    def initialise(self, axle_x: float = 0.0, axle_z: float | None = None, speed: float = 0.0,
                   road_height: float = 0.0, drive_torque: float = 0.0, time: float = 0.0,
                   lateral_velocity: float = 0.0, camber: float = 0.0, yaw_rate: float = 0.0,
                   mu_scale: float = 1.0) -> StepOutputs:
        """:meth:`CoupledTireModel.initialise` (the in-plane static state at mu mu_scale), then the layer's steady
        state for the held lateral inputs (zero with none; a steady state that does not exist, beyond the friction
        limit, starts from zero)."""
        vy, cam, r, ms = self._check_layer(lateral_velocity, camber, yaw_rate, mu_scale)
        self._set_friction(ms)
        self.inner._pv[P_FXS] = 1.0
        self.inner.initialise(axle_x=axle_x, axle_z=axle_z, speed=speed, road_height=road_height,
                              drive_torque=drive_torque, time=time)
        self.inner.output_vector[:] = self.inner._w[rs.W_OUT:rs.W_OUT + rs.N_OUT]
        self._y[:] = 0.0
        self._fo[:] = 0.0
        self._scale = 1.0
        self._layer_in = [vy, cam, r, ms]
        contact = self._layer_inputs(vy, cam, r)
        if contact and (vy != 0.0 or cam != 0.0 or r != 0.0):
            fp = op.Footprint(self._x.copy(), self._fz.copy(), self._fx0.copy(), float(self._u[op.U_DX]), 0.0,
                              0.5 * float(self._u[op.U_LEN]), float(self._u[op.U_KZ]))
            w = op.WheelInputs(*(float(self._u[k]) for k in (op.U_V, op.U_VY, op.U_RA, op.U_PA, op.U_GA,
                                                               op.U_OMEGA, op.U_KAPPA, op.U_RL)))
            try:
                self._y[:] = self.ring.steady_state(w, fp)
            except RuntimeError:
                self._y[:] = 0.0
        if contact:
            op.rhs_kernel(self._y, self._u, self._x, self._fz, self._fx0, self._pv, np.empty(op.N_STATES),
                          np.empty((op.N_STATES, op.N_STATES)), self._fo)
        self._layer_outputs(float(speed), vy, cam)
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
        if not inner._initialised:
            raise RuntimeError("call initialise() before step()")
        self._set_friction(mu_scale)
        inner._pv[P_FXS] = self._scale
        code = inner.advance(dt, road_height, axle_x, axle_z, speed, drive_torque, checked=checked)
        self._layer_in = [lateral_velocity, camber, yaw_rate, mu_scale]
        y_old = self._y.copy()
        if self._layer_inputs(lateral_velocity, camber, yaw_rate):
            info = op.layer_step_kernel(self._y, self._u, self._x, self._fz, self._fx0, self._pv, float(dt),
                                        inner.h, self._fo)
            if info != 0:
                self._y[:] = y_old
                raise RuntimeError("out-of-plane layer: singular integrator matrix")
            self._scale = self._combined_factor()
        else:
            # airborne: the brush forces decay (rhs_kernel's airborne branch), the factor is 1
            self._u[op.U_FZ] = self._u[op.U_LEN] = 0.0
            op.layer_step_kernel(self._y, self._u, self._x[:0], self._fz[:0], self._fx0[:0], self._pv, float(dt),
                                 inner.h, self._fo)
            self._fo[:] = 0.0
            self._scale = 1.0
        V = float(inner._st[rs.IN_V])
        vec = self.output_vector.copy()
        self._layer_outputs(V, lateral_velocity, camber)
        if code == 0:
            for k in range(_N_IN, len(OUTPUT_FIELDS)):
                if not math.isfinite(self.output_vector[k]):
                    code = k + 1
                    break
        if code:
            self._bad = (OUTPUT_FIELDS[code - 1], float(self.output_vector[code - 1]) if code > _N_IN
                         else inner.bad_output(code)[1])
            self.output_vector[:] = vec                     # the last finite outputs
        return code

    def bad_output(self, code: int) -> tuple[str, float]:
        """(name, value) of the non-finite output that :meth:`advance` reported with ``code``."""
        if code <= _N_IN:
            return self.inner.bad_output(code)
        return self._bad

    def output_value(self, name: str) -> float:
        """The output ``name`` of the last step with finite outputs."""
        return float(self.output_vector[OUTPUT_FIELDS.index(name)])

    # ---- state --------------------------------------------------------------------------------------------------
    def get_state(self):
        """Snapshot of both layers (picklable, plain data); :meth:`set_state` restores it bit-identically."""
        return {"in_plane": self.inner.get_state(), "y": self._y.copy(), "u": self._u.copy(), "fo": self._fo.copy(),
                "x": self._x.copy(), "fz": self._fz.copy(), "scale": self._scale, "inputs": list(self._layer_in),
                "out": self.output_vector.copy(), "pv_mu": float(self._pv[op.P_MU])}

    def set_state(self, state) -> None:
        """Restore a snapshot of :meth:`get_state`."""
        state = copy.deepcopy(state)
        self.inner.set_state(state["in_plane"])
        self._y[:] = state["y"]
        self._u[:] = state["u"]
        self._fo[:] = state["fo"]
        self._x[:] = state["x"]
        self._fz[:] = state["fz"]
        self._scale = float(state["scale"])
        self._layer_in = list(state["inputs"])
        self.output_vector[:] = state["out"]
        self._set_friction(float(state["inputs"][3]))
