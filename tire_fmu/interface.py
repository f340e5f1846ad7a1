"""The I/O contract of a tire model: its inputs, outputs and configuration, its errors and the TireModel protocol.

This module is the one definition of the tire component's interface.  Everything that exposes a tire model
derives from it: the FMU slave's variables (``fmu_build/tire_slave.py``), the units, ranges and
descriptions of ``modelDescription.xml`` (``fmu_build/model_description.py``), the model instance that both
the FMU and the Python runner drive (:mod:`tire_fmu.models.instance`), the compliance checks
(:mod:`tire_fmu.simulation.validate`) and the variable table of ``fmu_build/README.md``.

Frame and signs (TYDEX C-axis at the wheel centre): x forward, z up, y to the left; SI units.  Outputs are
the forces and moment the tire exerts on the axle (rim); ``Fz > 0`` when the tire carries load; spin
``omega > 0`` when rolling forward.

Inputs are held over each communication step (FMI semantics: the values set before a step apply on
[t, t + dt]).  Outputs have no direct feed-through: they change only when the model steps (and, in
initialisation mode, when the static equilibrium is recomputed for new inputs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Protocol

from .parameters import APPENDED_PARAMETERS, BUILTIN_SETS, DEFAULT_SET, PARAMETER_SPECS, TireParameters

#: Valid communication step sizes [s].
MIN_STEP = 1e-6
MAX_STEP = 1.0

#: Allowed mismatch of a step's currentCommunicationPoint against the end of the last step, as a fraction of the
#: step size (plus 1e-12 of the time itself): a master's t_k + h and its own t_(k+1) differ by rounding only.
TIME_TOLERANCE = 1e-6

#: Status codes of a step or an initialisation, numerically equal to FMI 2.0's fmi2Status.
OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
STATUS_NAMES = {OK: "OK", WARNING: "Warning", DISCARD: "Discard", ERROR: "Error", FATAL: "Fatal"}

#: Log categories of the FMU (modelDescription.xml ``LogCategories``, in this order; the native layer
#: ``fmu_build/native/fmi2_python.c`` has the same table): name -> description.  A message's category follows
#: its status; fmi2Error and fmi2Fatal messages are logged even with logging off.
LOG_CATEGORIES = {
    "logEvents": "Information messages (fmi2OK)",
    "logStatusWarning": "Messages with status fmi2Warning (e.g. a fixed parameter set after initialisation)",
    "logStatusDiscard": "Messages with status fmi2Discard (not used by fmi2DoStep: a bad input is fmi2Error)",
    "logStatusError": "Messages with status fmi2Error (bad input or step, bad parameter, caller or calling-sequence error)",
    "logStatusFatal": "Messages with status fmi2Fatal (the FMU cannot be used any more)",
    "logAll": "All messages",
}
LOG_CATEGORY_OF_STATUS = {OK: "logEvents", WARNING: "logStatusWarning", DISCARD: "logStatusDiscard",
                          ERROR: "logStatusError", FATAL: "logStatusFatal"}


@dataclass(frozen=True)
class Variable:
    """One variable of the interface.

    Attributes:
        name: identifier in the Python API and the FMU.
        type: ``"Real"``, ``"Integer"`` or ``"String"``.
        causality: ``"input"``, ``"output"``, ``"parameter"`` or ``"local"`` (FMI 2.0 terms).
        unit: SI unit string (FMI style, e.g. ``N.m``); None for strings and counts.
        start: start value (inputs, parameters); None for outputs.
        minimum, maximum: valid range (inclusive); None where unbounded.
        description: one line, with the sign convention where one applies.
        choices: the allowed values of an enumerated String.
    """

    name: str
    type: str
    causality: str
    unit: str | None
    start: Any
    minimum: float | None
    maximum: float | None
    description: str
    choices: tuple[str, ...] = ()

    def check(self, value: Any) -> str:
        """Return '' if ``value`` is valid for this variable, else a message naming it, the value and the range."""
        if self.type == "String":
            if not isinstance(value, str):
                return f"{self.name!r} = {value!r} must be a string"
            if self.choices and value not in self.choices:
                return f"{self.name!r} = {value!r} must be one of {', '.join(self.choices)}"
            return ""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f"{self.name!r} = {value!r} must be a number"
        unit = f" {self.unit}" if self.unit else ""
        if not math.isfinite(value):
            return f"{self.name!r} = {value!r}{unit} is not finite"
        if (self.minimum is not None and value < self.minimum) or (self.maximum is not None and value > self.maximum):
            lo = "-inf" if self.minimum is None else f"{self.minimum:g}"
            hi = "inf" if self.maximum is None else f"{self.maximum:g}"
            return f"{self.name!r} = {value!r}{unit} is outside its range [{lo}, {hi}]{unit}"
        return ""


def _real(name, causality, unit, start, lo, hi, description):
    return Variable(name, "Real", causality, unit, start, lo, hi, description)


#: Magnitude limits of the inputs the model accepts (beyond them the ring model is meaningless).
MAX_ABS_INPUT = {"road_height": 10.0, "axle_x": 1e7, "axle_z": 10.0, "speed": 100.0, "drive_torque": 1e5,
                 "lateral_velocity": 100.0, "camber": 0.5, "yaw_rate": 100.0, "spin_speed": 500.0, "axle_y": 1e7,
                 "heading": 1e4}
_M = MAX_ABS_INPUT

INPUTS: dict[str, Variable] = {v.name: v for v in (
    _real("road_height", "input", "m", 0.0, -_M["road_height"], _M["road_height"],
          "Road elevation under the tire [m], up positive: with road_height_mode='uniform' it lifts the whole road "
          "under the footprint; with 'preview' it is the elevation at preview_distance ahead of the axle, buffered "
          "over travelled distance"),
    _real("axle_x", "input", "m", 0.0, -_M["axle_x"], _M["axle_x"],
          "World longitudinal position of the wheel centre [m], forward positive: on the flat base its value at "
          "initialisation is the road coordinate under the axle, which then advances with speed (the road moves "
          "under the axle at d(axle_x)/dt - speed; a vehicle master with speed = d(axle_x)/dt keeps it under the "
          "wheel centre); 0 on a drum rig, whose road coordinate starts at 0; with a heading the in-plane axle "
          "motion is that of (axle_x, axle_y) projected on the wheel plane"),
    _real("axle_z", "input", "m", 0.31, -_M["axle_z"], _M["axle_z"],
          "Height of the wheel centre above the road reference plane [m] (on a drum: above the drum top)"),
    _real("speed", "input", "m/s", 8.33, -_M["speed"], _M["speed"],
          "Axle speed over the road surface [m/s] (drum surface speed on a rig), forward positive: < 0 reverses "
          "(with road_height_mode='preview' over road already passed, up to 2 m behind the furthest point), 0 is "
          "standstill (static forces: the tread holds as a spring)"),
    _real("drive_torque", "input", "N.m", 0.0, -_M["drive_torque"], _M["drive_torque"],
          "Torque on the rim about +y [N.m], > 0 drives forward; 0 = free rolling"),
    # out-of-plane inputs (issue 22), appended after today's; their value references follow every variable of
    # today's interface (all_variables), so today's value references are unchanged
    _real("lateral_velocity", "input", "m/s", 0.0, -_M["lateral_velocity"], _M["lateral_velocity"],
          "Lateral velocity V_y of the wheel centre over the road in the wheel frame [m/s] (C-axis y, to the left of "
          "the wheel heading; steer is the master's rotation of its velocity into the wheel frame); the slip angle "
          "is alpha = -atan(V_y/abs(speed)) (ISO 8855): V_y < 0 (moving right) gives alpha > 0 and Fy > 0"),
    _real("camber", "input", "rad", 0.0, -_M["camber"], _M["camber"],
          "Camber (inclination) of the wheel plane to the road normal [rad], rotation about +x (C-axis): > 0 leans "
          "the top of the wheel to -y (right), camber thrust then to -y; a side-dependent 'top outward' camber is "
          "the master's conversion; held over the step (roll rate 0)"),
    _real("yaw_rate", "input", "rad/s", 0.0, -_M["yaw_rate"], _M["yaw_rate"],
          "Yaw rate of the wheel (rim) about the road normal +z [rad/s], counter-clockwise positive: turn slip of "
          "the brush through the belt's yaw rate"),
    _real("mu_scale", "input", "1", 1.0, 0.05, 5.0,
          "Scale on the friction coefficient mu of the parameter set [1] (wet or split-mu patches): the friction "
          "limit of both the longitudinal and the lateral brush is mu_scale mu F_z; 1 = the set's mu"),
    # the world road (issue 22 "One world road"), appended after every variable above
    _real("axle_y", "input", "m", 0.0, -_M["axle_y"], _M["axle_y"],
          "World lateral position of the wheel centre [m] (road frame y, to the left): the in-plane contact samples "
          "the world road along the centre plane at this y (a grid road's section, a cross slope's height); no "
          "effect on a road constant across y, nor on a drum"),
    # spin mode (issue 22), appended
    _real("spin_speed", "input", "rad/s", 0.0, -_M["spin_speed"], _M["spin_speed"],
          "Spin speed of the rim about +y [rad/s] from the master's driveline, > 0 rolling forward: used with "
          "spin_mode='speed' (the rim spin is then prescribed, the rim inertia I_ay and drive_torque unused; "
          "spin_torque is the reaction); ignored with spin_mode='torque'"),
    # the wheel's heading on the world road (issue 22 "Wheel kinematics as inputs"), appended after every variable
    # (APPENDED)
    _real("heading", "input", "rad", 0.0, -_M["heading"], _M["heading"],
          "Heading (yaw) of the wheel plane's forward axis in the world [rad]: from world +x about world +z (up), "
          "counter-clockwise positive (ISO 8855; the road frame of axle_x, axle_y); unwrapped, so a vehicle may turn "
          "many times. The in-plane axle motion is the world motion of axle_x, axle_y projected on it, and a world "
          "road varying across y (cross slope, grid, crg) is sampled along it; 0 = today's (along +x); no effect "
          "on a drum"),
)}

#: today's inputs and outputs (before issue 22): their value references are 0 .. in all_variables order
LEGACY_INPUTS = ("road_height", "axle_x", "axle_z", "speed", "drive_torque")
LEGACY_OUTPUTS = ("Fx", "Fz", "My", "omega", "contact_length", "loaded_radius", "belt_x", "belt_z")

OUTPUTS: dict[str, Variable] = {v.name: v for v in (
    _real("Fx", "output", "N", None, None, None, "Longitudinal force of the tire on the axle [N], forward positive"),
    _real("Fz", "output", "N", None, None, None,
          "Vertical force of the tire on the axle [N], > 0 when the tire carries load; 0 in steady airborne state "
          "(transiently non-zero while the belt mass settles)"),
    _real("My", "output", "N.m", None, None, None,
          "Sidewall torque of the tire on the rim about +y [N.m] (steady driving: My = -drive_torque)"),
    _real("omega", "output", "rad/s", None, None, None, "Spin speed of the rim about +y [rad/s], > 0 rolling forward"),
    _real("contact_length", "output", "m", None, 0.0, None, "Length of the contact patch [m] (0 when airborne)"),
    _real("loaded_radius", "output", "m", None, None, None,
          "Axle height above the road surface under it [m] (axle_z minus the uniform road_height)"),
    _real("belt_x", "output", "m", None, None, None,
          "Longitudinal position of the belt (rigid ring) centre [m], axle_x frame (with a heading: axle_x plus the "
          "belt's offset along the wheel plane times cos(heading), the world x)"),
    _real("belt_z", "output", "m", None, None, None,
          "Height of the belt (rigid ring) centre above the road reference plane [m]"),
    # out-of-plane outputs (issue 22), appended; TYDEX C-axis at the wheel centre as the outputs above (the W-axis
    # at the contact differs by the camber rotation about x, first order neglected, and by the lever R_l in Mx)
    _real("Fy", "output", "N", None, None, None,
          "Lateral force of the tire on the axle [N], C-axis y (to the left): > 0 for a positive slip angle "
          "(cornering force), < 0 for positive camber (camber thrust towards the lean)"),
    _real("Mx", "output", "N.m", None, None, None,
          "Overturning moment of the tire on the rim about +x at the wheel centre [N.m] (C-axis): steady "
          "Mx = R_l Fy + Mx_W (+ R_l gamma_b Fz), with Mx_W = y_p Fz the lateral shift y_p of the pressure centre"),
    _real("Mz", "output", "N.m", None, None, None,
          "Aligning moment of the tire on the rim about +z [N.m] (C-axis = W-axis z to first order): "
          "Mz = -t Fy with the pneumatic trail t > 0, i.e. < 0 for a positive slip angle below the limit"),
    _real("slip_angle", "output", "rad", None, None, None,
          "Kinematic slip angle of the wheel centre alpha = -atan(lateral_velocity/max(abs(speed), 1 m/s)) [rad] "
          "(ISO 8855; the 1 m/s floor is MF 6.1's VXLOW practice, so standstill gives a finite slip)"),
    _real("slip_ratio", "output", "1", None, None, None,
          "Practical longitudinal slip kappa = (R_e omega - speed)/max(abs(speed), 1 m/s) [1] with R_e = R (rim spin "
          "omega), the sign of the slip force: > 0 driving forward or braking in reverse"),
    _real("camber_contact", "output", "rad", None, None, None,
          "Camber the brush sees [rad]: the input camber plus the belt's roll relative to the rim (about +x)"),
    # the world road (issue 22 "One world road"), appended
    _real("road_cross_slope", "output", "1", None, None, None,
          "Cross slope dz/dy of the world road under the wheel centre at axle_y [1] (y to the left: > 0 rises to "
          "the left); with a heading, the slope across the wheel plane (along its left normal "
          "(-sin heading, cos heading)); 0 on a road constant across y"),
    # spin mode (issue 22), appended
    _real("spin_torque", "output", "N.m", None, None, None,
          "Torque of the tire on the rim about +y [N.m] (the sidewall torque, = My): with spin_mode='speed' the "
          "reaction on the master's driveline, which applies -spin_torque to hold spin_speed; steady driving "
          "spin_torque = -(R_e Fx - R_e Fx_free), R_e = R (< 0 when the tire drives forward)"),
    # the contact point (issue 22 "Outputs"), appended after spin_mode (APPENDED)
    _real("contact_point_x", "output", "m", None, None, None,
          "World x of the contact point [m] (axle_x frame): the centre of pressure of the footprint, belt_x plus "
          "the pressure centre's offset from the belt centre (ahead of it in rolling: the rolling resistance's "
          "lever); belt_x when airborne; with a heading, the offsets along and across the wheel plane rotated by it "
          "from the wheel centre's world position"),
    _real("contact_point_y", "output", "m", None, None, None,
          "World y of the contact point [m] (axle_y frame, to the left): axle_y plus the belt's lateral "
          "displacement, the foot of the cambered belt R_l tan(camber_contact) and the pressure centre's lateral "
          "shift y_p (Mx_W = y_p Fz); with a heading, rotated by it as contact_point_x"),
    _real("contact_point_z", "output", "m", None, None, None,
          "Height of the contact point [m]: the road surface under the footprint's pressure centre, the road's "
          "base level under the belt (belt_z less R_l, the belt centre's height above it: uniform road_height, cross "
          "slope) plus the road profile's height there (a cleat's top, a random road's height)"),
)}

ROAD_HEIGHT_MODES = ("uniform", "preview")
CONTACT_MODES = ("flexible", "single_point")
SPIN_MODES = ("torque", "speed")

#: Configuration: everything that is not a tire parameter (fixed parameters of the FMU).
CONFIG: dict[str, Variable] = {v.name: v for v in (
    # the built-in names come from the registry, so a new set appears in the modelDescription without an edit here
    Variable("parameter_set", "String", "parameter", None, DEFAULT_SET, None, None,
             f"Built-in parameter set name ({', '.join(BUILTIN_SETS)}) or a path to a "
             "parameter-set TOML file or a .tir tire property file (relative to the working directory); physical parameters set by the master override its values (in the FMU only when "
             "set to a value other than their start value, so writing every start value keeps the chosen set)"),
    Variable("road_profile", "String", "parameter", None, "", None, None,
             "Road obstacle profile: '' (flat), 'TYPE:key=value,...' (e.g. "
             "'rectangular_cleat:height=0.02,width=0.05,position=3.0'), 'crg:PATH' (an ASAM OpenCRG road, the "
             "world road z(x, y)) or a CSV path (s [m], z [m])"),
    Variable("rro_profile", "String", "parameter", None, "", None, None,
             "Radial run-out: a CSV path or harmonics; '' for none"),
    _real("drum_radius", "parameter", "m", 0.0, 0.0, None,
          "Radius of a drum test rig [m]: 0 for a flat road, else >= 0.3"),
    _real("internal_step", "parameter", "s", 5e-4, 1e-5, 5e-3,
          "Internal integration step of the coupled model [s]; outputs between grid points are interpolated, so "
          "results do not depend on the communication step"),
    Variable("road_height_mode", "String", "parameter", None, "uniform", None, None,
             f"How road_height is applied, one of {', '.join(ROAD_HEIGHT_MODES)}: 'uniform' lifts the road under "
             "the whole footprint; 'preview' is the road elevation at preview_distance ahead of the axle, buffered "
             "over travelled distance", ROAD_HEIGHT_MODES),
    _real("preview_distance", "parameter", "m", 0.0, 0.0, 100.0,
          "Distance ahead of the axle at which road_height is measured in 'preview' mode [m]"),
    Variable("contact_mode", "String", "parameter", None, "flexible", None, None,
             f"Contact model, one of {', '.join(CONTACT_MODES)}: 'flexible' (the flexible-ring footprint samples "
             "the road at every node) or 'single_point' (road height under the belt centre)", CONTACT_MODES),
    # spin mode (issue 22), appended
    Variable("spin_mode", "String", "parameter", None, "torque", None, None,
             f"Who integrates the rim spin, one of {', '.join(SPIN_MODES)}: 'torque' (the FMU, with the rim inertia "
             "I_ay driven by drive_torque) or 'speed' (the master's driveline, which has the wheel inertia: the "
             "spin_speed input prescribes the rim spin and spin_torque is the tire's reaction torque)", SPIN_MODES),
    # real-time use (issue 23), appended
    _real("table_prefill", "parameter", "m", 0.0, 0.0, 0.1,
          "Half-width [m] of the loaded-radius band, about the static loaded radius, in which the flat-road contact "
          "table (the integrator's vertical tangent stiffness on every road, the flat road's contact) is solved at "
          "initialisation instead of point by point on first use during the steps: 0 (default) fills it lazily; a "
          "real-time run sets the band the ride will reach (e.g. 0.015 on a rough road). Results are the same bit "
          "for bit"),
)}

#: Variables of any kind added after the out-of-plane block, in the order they were introduced: in all_variables
#: they follow every other variable, each after the one before it, so that no value reference moves when one is
#: added.  Append a new variable (input, output, configuration or tire parameter) here.
APPENDED = ("spin_mode",                                               # issue 22, spin mode
            "contact_point_x", "contact_point_y", "contact_point_z",   # issue 22, the contact point
            *APPENDED_PARAMETERS,                                      # issue 24's tire parameters (parameters.sets:
                                                                       # damping, pressure, imbalance, friction law)
            "heading",                                                 # issue 22, the wheel's heading in the world
            "table_prefill")                                           # issue 23, the table solved at initialisation

#: The configuration entries that configure the model itself (all of CONFIG but the parameter-set choice).
MODEL_CONFIG_NAMES = tuple(name for name in CONFIG if name != "parameter_set")

#: Diagnostics readable by a master (FMI local variables).
DIAGNOSTICS: dict[str, Variable] = {
    "error_message": Variable("error_message", "String", "local", None, "", None, None,
                              "Last error reported by the FMU (empty if none); also sent to the FMI logger"),
}


def parameter_variables() -> dict[str, Variable]:
    """The tire parameters (:data:`tire_fmu.parameters.PARAMETER_SPECS`) as fixed parameters of the interface."""
    out = {}
    for name, spec in PARAMETER_SPECS.items():
        out[name] = Variable(name, "Integer" if spec.integer else "Real", "parameter",
                             None if spec.integer else spec.unit, None, spec.minimum, spec.maximum, spec.description)
    return out


def all_variables(defaults: TireParameters | None = None) -> dict[str, Variable]:
    """Every variable of the interface in FMU order: inputs, outputs, tire parameters, configuration, diagnostics.

    Args:
        defaults: the parameter set whose values are the tire parameters' start values (default: none set).
            It also sets the start of ``axle_z`` to just above the set's free radius (:func:`free_radius_start`):
            a master that never sets the axle height gets an unloaded tire (Fz = 0), not an arbitrary load.
    """
    params = parameter_variables()
    inputs = INPUTS
    if defaults is not None:
        params = {k: Variable(**{**v.__dict__, "start": getattr(defaults, k)}) for k, v in params.items()}
        inputs = {**INPUTS, "axle_z": Variable(**{**INPUTS["axle_z"].__dict__,
                                                 "start": free_radius_start(defaults)})}
    # today's variables first (their value references unchanged), the out-of-plane inputs and outputs appended
    new_in = {k: v for k, v in inputs.items() if k not in LEGACY_INPUTS and k not in APPENDED}
    new_out = {k: v for k, v in OUTPUTS.items() if k not in LEGACY_OUTPUTS and k not in APPENDED}
    config = {k: v for k, v in CONFIG.items() if k not in APPENDED}
    core = {k: v for k, v in params.items() if k not in APPENDED}
    every = {**inputs, **OUTPUTS, **params, **CONFIG}
    return {**{k: inputs[k] for k in LEGACY_INPUTS}, **{k: OUTPUTS[k] for k in LEGACY_OUTPUTS}, **core, **config,
            **DIAGNOSTICS, **new_in, **new_out, **{k: every[k] for k in APPENDED}}


def free_radius_start(params: TireParameters) -> float:
    """Start value of ``axle_z`` [m] for a parameter set: 1 mm above its free radius ``R + h0``, to 0.1 mm.

    At exactly the free radius the tread touches the road (a few mN of load); 1 mm clear gives Fz = 0.
    """
    return math.ceil((params.R + params.h0 + 1e-3) * 1e4 - 1e-6) / 1e4


class ModelInputError(ValueError):
    """An input of the model is invalid; ``variable`` and ``value`` name it."""

    def __init__(self, variable: str, value, message: str):
        super().__init__(f"{variable} = {value!r}: {message}")
        self.variable = variable
        self.value = value


@dataclass
class StepOutputs:
    """Outputs of a tire model at one instant (SI units, package frame; see the module docstring).

    The fields are :data:`OUTPUTS` and three diagnostics of the contact (Fz_contact, Fx_contact, n_contact: not FMU
    outputs), in the order of the models' output vectors.
    """

    time: float
    Fx: float
    Fz: float
    My: float
    omega: float
    contact_length: float
    loaded_radius: float
    belt_x: float
    belt_z: float
    Fz_contact: float
    Fx_contact: float
    n_contact: int
    # out-of-plane outputs (issue 22; 0 for a model without the layer)
    Fy: float = 0.0
    Mx: float = 0.0
    Mz: float = 0.0
    slip_angle: float = 0.0
    slip_ratio: float = 0.0
    camber_contact: float = 0.0
    # spin mode (issue 22; the sidewall torque on the rim, = My)
    spin_torque: float = 0.0
    # the contact point (issue 22; 0 for a model without the layer)
    contact_point_x: float = 0.0
    contact_point_y: float = 0.0
    contact_point_z: float = 0.0

    def as_dict(self) -> dict:
        return dict(self.__dict__)


OUTPUT_NAMES = tuple(OUTPUTS)


class TireModel(Protocol):
    """What a tire model offers to the instance that exposes it (the FMU and the Python runner).

    A model is built from a :class:`~tire_fmu.parameters.TireParameters` and a configuration mapping with the
    names of :data:`MODEL_CONFIG_NAMES`; ``initialise`` puts it in static equilibrium for the inputs, ``step``
    advances one communication step.  Both raise :class:`ModelInputError` for an invalid input and then leave
    the state unchanged.
    """

    params: TireParameters

    def initialise(self, axle_x: float = 0.0, axle_z: float | None = None, speed: float = 0.0,
                   road_height: float = 0.0, drive_torque: float = 0.0, time: float = 0.0) -> StepOutputs: ...

    def step(self, dt: float, road_height: float, axle_x: float, axle_z: float, speed: float,
             drive_torque: float = 0.0) -> StepOutputs: ...

    def get_state(self) -> Mapping[str, Any]: ...

    def set_state(self, state: Mapping[str, Any]) -> None: ...


def variables_markdown(defaults: TireParameters | None = None) -> str:
    """The variable table of ``fmu_build/README.md`` (Markdown), generated from this module.

    Regenerate the README's table with
    ``python -c "from tire_fmu.interface import variables_markdown as t; from tire_fmu.parameters import load_parameter_set as l; print(t(l()))"``.
    """
    def fmt(x):
        if x is None:
            return ""
        if isinstance(x, str):
            return repr(x)
        return f"{x:g}"

    rows = ["| variable | causality | type | unit | start | range | meaning |", "|---|---|---|---|---|---|---|"]
    for v in all_variables(defaults).values():
        rng = "" if v.minimum is None and v.maximum is None else f"[{fmt(v.minimum)}, {fmt(v.maximum)}]"
        rows.append(f"| `{v.name}` | {v.causality} | {v.type} | {v.unit or ''} | {fmt(v.start)} | {rng} | "
                    f"{v.description} |")
    return "\n".join(rows)
