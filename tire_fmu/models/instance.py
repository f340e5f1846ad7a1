"""One instance of a tire model behind the interface's variables: the life cycle both the FMU and Python drive.

:class:`TireInstance` holds the value of every variable of :mod:`tire_fmu.interface` by name, builds the model
of the registry (:mod:`tire_fmu.models.registry`) from the parameter values when it leaves initialisation
mode, computes the static equilibrium for the initial inputs, and advances the model one communication step
at a time.  It contains no FMI code: the FMU slave (``fmu_build/tire_slave.py``) maps FMI calls onto it, and
the Python runner (:class:`tire_fmu.simulation.python_runner.PythonRunner`) calls it directly, so the two
backends agree bit for bit by construction.

Status contract (codes of :mod:`tire_fmu.interface`; the FMU returns them as fmi2Status).  It is designed from what
the masters do with a status (``fmu_build/README.md``, "Masters"): fmpy's ``simulate_fmu`` retries a step for ever
on fmi2Discard while fmi2Terminated is false, libcosim stops on a failed step, ecospy ignores statuses.  A bad
input is the master's error, and no retry of the same step can succeed, so no step is ever discarded:

- a bad input (NaN, inf, out of range, reversing in preview mode, deep penetration), a communication step outside
  [1e-6, 1] s, or a ``current_time`` that is not where the last step ended (:data:`TIME_TOLERANCE`):
  :meth:`do_step` returns ERROR with a message naming the variable and the value; the model state is
  unchanged (the model rejects the input before advancing, or rolls itself back) and the outputs keep their
  last valid values, but the instance is in *error* (every later :meth:`do_step` returns ERROR, naming the
  first error) until :meth:`reset` or :meth:`set_state` (FMI 2.0: fmi2Reset, fmi2SetFMUstate);
- any other model failure (a bug, a non-finite result): ERROR with the message, the same error state;
- a bad parameter (out of range, unknown parameter set, bad road spec, bad mode string):
  :meth:`exit_initialisation` returns ERROR with a message naming the parameter and the value, and the
  instance is in error (outputs stay 0) until :meth:`reset`.

Every message also goes to the ``log`` callback given at construction and to the ``error_message`` variable.

Hot path (issue 13): :meth:`TireInstance.do_step` checks the inputs once, with plain float comparisons (the
detailed checks run only to word a message), and advances a model that offers ``advance`` (the coupled model's
compiled step) without building any result object; the outputs stay in the model's output vector and are read
from it when the master asks for them (FMI 2.0 lets outputs be evaluated at the communication point on demand);
:meth:`values_of` and :meth:`set_many` serve the adapter's getters and setters for a whole list of variables.
"""

from __future__ import annotations

import functools
import math
import traceback
from typing import Any, Callable

from ..interface import (CONFIG, ERROR, INPUTS, MAX_ABS_INPUT, MAX_STEP, MIN_STEP, MODEL_CONFIG_NAMES, OK, OUTPUTS,
                         WARNING, TIME_TOLERANCE, ModelInputError, Variable, all_variables)
from ..parameters import BUILTIN_SETS, DEFAULT_SET, PARAMETER_SPECS, ParameterError, load_parameter_set
from ..roads.profiles import varies_across
from .config import ModelConfig
from .fast_step import FAST_INPUTS, FastStep
from .registry import DEFAULT_MODEL, create_model
from .tables import quantum_interval

LogCallback = Callable[[int, str], None]
"""``log(status, message)``: receives every message the instance reports."""


def _fmt(value) -> str:
    return repr(value)


@functools.lru_cache(maxsize=64)
def _builtin_set(name: str, overrides: tuple):
    """A built-in parameter set with overrides ``((name, type, value), ...)``, parsed once (the built-in sets are
    bytes read at import; the result is a frozen TireParameters that no caller mutates)."""
    return load_parameter_set(name, **{key: value for key, _, value in overrides})


def _load_set(source: str, overrides: dict | None = None):
    """:func:`load_parameter_set`, memoised for the built-in sets (a reset or a new model parsed the TOML again: ~2
    ms each, three times per run); a file is read every time, as it may change."""
    overrides = overrides or {}
    if source in BUILTIN_SETS:
        try:
            # the type is part of the key: True == 1 == 1.0 hash alike, but True is rejected and 1.0 is not
            return _builtin_set(source, tuple(sorted((k, type(v), v) for k, v in overrides.items())))
        except TypeError:                          # an unhashable override value: no memo
            pass
    return load_parameter_set(source, **overrides)


@functools.lru_cache(maxsize=16)
def _variables(parameter_set: str) -> tuple[dict, dict]:
    """(name -> Variable, name -> start value) of an instance on a set (immutable Variables; copied by the caller)."""
    variables = all_variables(_load_set(parameter_set))
    variables["parameter_set"] = Variable(**{**variables["parameter_set"].__dict__, "start": parameter_set})
    values: dict[str, Any] = {}
    for name, var in variables.items():
        if var.causality == "output":
            values[name] = 0.0
        elif var.type == "Integer":
            values[name] = int(var.start)
        elif var.type == "Real":
            values[name] = float(var.start)
        else:
            values[name] = var.start
    return variables, values


# the inputs' valid ranges for do_step's comparisons (INPUTS' minimum and maximum)
_RH, _AX, _AZ, _V, _TQ = ((INPUTS[n].minimum, INPUTS[n].maximum)
                          for n in ("road_height", "axle_x", "axle_z", "speed", "drive_torque"))
# the out-of-plane inputs (issue 22) of a model that declares them (OUT_OF_PLANE_INPUTS), in that order
_VY, _CAM, _YAW, _MUS = ((INPUTS[n].minimum, INPUTS[n].maximum)
                         for n in ("lateral_velocity", "camber", "yaw_rate", "mu_scale"))
_INPUT_NAMES = frozenset(INPUTS)
_NAME_CACHE_MAX = 64        # variable lists remembered by values_of / set_many


class TireInstance:
    """A tire model behind the variables of the interface (see the module docstring).

    Args:
        model: name of the model in :mod:`tire_fmu.models.registry`.
        log: callback receiving ``(status, message)`` for every message (default: none).
        parameter_set: the built-in set whose values are the tire parameters' start values and the start of
            ``parameter_set`` (an FMU built with ``--parameter-set NAME`` passes NAME).
        start_keeps_set: FMI semantics (the FMU passes True): a tire parameter set to its start value does not
            override the chosen ``parameter_set``, so a master that writes every start value (many do) gets
            exactly the chosen set's tire.  False (the Python runner): every parameter set explicitly overrides.
    """

    def __init__(self, model: str = DEFAULT_MODEL, log: LogCallback | None = None, parameter_set: str = DEFAULT_SET,
                 start_keeps_set: bool = False):
        self.model_name = model
        self._log = log
        self.base_set = parameter_set
        self.start_keeps_set = start_keeps_set
        variables, values = _variables(parameter_set) if parameter_set in BUILTIN_SETS else \
            _variables.__wrapped__(parameter_set)
        self.variables = dict(variables)
        # All variable values live in one dict so that a state snapshot can copy them wholesale.
        self.values: dict[str, Any] = dict(values)
        self.overrides: set[str] = set()  # tire parameters explicitly set by the caller
        self.mode = "instantiated"  # instantiated -> initialization -> stepping | failed
        self.failure = ""
        self.time = 0.0
        self.model = None
        self._model_key = None
        self._needs_initialise = True
        self._model_error = ""  # why the last (lazy) build/initialise failed, for the failed state
        # fast path of a model with ``advance``: outputs live in its output vector after a successful step
        self._advance = None
        self._out_vector = None
        self._spin = None       # the in-plane model that takes the spin_speed input (set_spin_speed), issue 22
        self._out_index: dict[str, int] = {}
        self._live = False
        self._plans: dict[tuple, tuple] = {}
        self._layer_names: tuple = ()
        self._layer = False
        self._world = None
        self._varies = False

    # ---- variable access -------------------------------------------------------------------------------------
    def get(self, name: str) -> Any:
        """Value of one variable (outputs in initialisation mode: the static equilibrium for the current inputs)."""
        if self._live:
            k = self._out_index.get(name)
            if k is not None:
                return float(self._out_vector[k])
        if self.mode == "initialization" and self._needs_initialise and name in OUTPUTS:
            self._initialise(log_failure=False)
        return self.values[name]

    @property
    def output_index(self) -> dict[str, int]:
        """name -> index in the model's output vector of each output read from it after a step (a copy)."""
        return dict(self._out_index)

    def values_of(self, names: tuple) -> list:
        """[:meth:`get` of each name]: after a step, outputs straight from the model's output vector (and, in a
        list that mixes them with other variables, the others from the values, as :meth:`get` reads them then)."""
        if self._live:
            plan = self._plans.get(names)
            if plan is None:
                plan = self._plan(names)
            vec = self._out_vector.tolist()
            if plan[0]:
                return [vec[k] for k in plan[1]]
            values = self.values
            return [vec[k] if k >= 0 else values[n] for n, k in zip(names, plan[1])]
        get = self.get
        return [get(name) for name in names]

    def _plan(self, names: tuple) -> tuple:
        """(all outputs, the output-vector index of each name or -1) of ``names``, remembered for the next call."""
        index = self._out_index
        plan = tuple(index.get(n, -1) for n in names)
        if len(self._plans) >= _NAME_CACHE_MAX:
            self._plans.clear()
        self._plans[names] = (min(plan, default=0) >= 0, plan)
        return self._plans[names]

    def set_many(self, names, values) -> int:
        """:meth:`set` for each (name, value); the worst status.  Inputs only: stored at once."""
        if _INPUT_NAMES.issuperset(names):
            store = self.values
            for name, value in zip(names, values):
                # Stored as given (NaN included): inputs are checked in do_step, where a step can be discarded.
                store[name] = float(value)
            if self.mode != "stepping":
                self._needs_initialise = True
            return OK
        status = OK
        for name, value in zip(names, values):
            status = max(status, self.set(name, value))
        return status

    def set(self, name: str, value: Any) -> int:
        """Set one variable; returns OK, or WARNING when a fixed parameter is set after initialisation."""
        var = self.variables[name]
        if var.causality == "input":
            # Stored as given (NaN included): inputs are checked in do_step, where a step can be discarded.
            self.values[name] = float(value)
            if self.mode != "stepping":
                self._needs_initialise = True
            return OK
        if self.mode in ("stepping", "failed"):
            self.report(f"parameter {name!r} has variability 'fixed': setting it to {_fmt(value)} after "
                        "initialisation is ignored", WARNING)
            return WARNING
        self.values[name] = value
        if name in PARAMETER_SPECS:
            # FMI: only a value other than the start value overrides the chosen set (see start_keeps_set).
            if self.start_keeps_set and value == var.start:
                self.overrides.discard(name)
            else:
                self.overrides.add(name)
        self._model_key = None  # force a rebuild
        self._needs_initialise = True
        return OK

    def report(self, message: str, status: int = ERROR) -> None:
        """Record a message in ``error_message`` and pass it to the log callback."""
        self.values["error_message"] = message
        if self._log is not None:
            self._log(status, message)

    # ---- life cycle ------------------------------------------------------------------------------------------
    def setup_experiment(self, start_time: float) -> None:
        self.time = float(start_time)

    def enter_initialisation(self) -> None:
        self.mode = "initialization"

    def exit_initialisation(self) -> int:
        """Leave initialisation mode: build the model and compute the static equilibrium; OK or ERROR."""
        if self._needs_initialise or self.model is None:
            ok = self._initialise(log_failure=True)
        else:
            ok = True
        if ok:
            self.mode = "stepping"
            return OK
        self.mode = "failed"
        self.failure = self._model_error
        return ERROR

    def reset(self) -> None:
        """Back to the instantiated state with the start values, as after construction (fmi2Reset)."""
        self.__init__(self.model_name, self._log, self.base_set, self.start_keeps_set)

    def terminate(self) -> None:
        pass

    def do_step(self, current_time: float, step_size: float) -> int:
        """Advance one communication step [current_time, current_time + step_size]; OK or ERROR.

        ERROR leaves the model as it was before the call and puts the instance in error (module docstring):
        later steps are refused until :meth:`reset` or :meth:`set_state`.
        """
        if self.mode != "stepping":
            if self.mode == "failed":
                return self._fail(f"doStep at t={current_time!r} s refused: the instance is in error since "
                                  f"{self.failure} (call fmi2Reset, or fmi2SetFMUstate with a state saved before)",
                                  keep_failure=True)
            return self._fail(f"doStep at t={current_time!r} s called before fmi2ExitInitializationMode",
                              keep_failure=True)
        if not MIN_STEP <= step_size <= MAX_STEP:                  # NaN and inf fail too
            return self._fail(f"doStep at t={current_time!r} s: communication step size = {step_size!r} s is "
                              f"outside [{MIN_STEP:g}, {MAX_STEP:g}] s")
        # FMI 2.0 (4.2.2, fmi2DoStep): currentCommunicationPoint is where the last step ended, or the restored
        # state's time after fmi2SetFMUstate, or the start time.  Rounding of t_k + h against t_(k+1) is allowed.
        if not abs(current_time - self.time) <= TIME_TOLERANCE * step_size + 1e-12 * max(1.0, abs(self.time)):
            return self._fail(f"doStep: currentCommunicationPoint = {current_time!r} s is not the end of the last "
                              f"step, {self.time!r} s (FMI 2.0 steps continue where the last one ended; "
                              f"fmi2SetFMUstate restores an earlier time)")
        v = self.values
        rh, ax, az, sp, tq = v["road_height"], v["axle_x"], v["axle_z"], v["speed"], v["drive_torque"]
        vy, cam, yaw, mus = v["lateral_velocity"], v["camber"], v["yaw_rate"], v["mu_scale"]
        # inputs checked once per step: plain comparisons with the ranges (NaN fails them); the detailed check
        # only words the message
        if not (_RH[0] <= rh <= _RH[1] and _AX[0] <= ax <= _AX[1] and _AZ[0] <= az <= _AZ[1]
                and _V[0] <= sp <= _V[1] and _TQ[0] <= tq <= _TQ[1] and _VY[0] <= vy <= _VY[1]
                and _CAM[0] <= cam <= _CAM[1] and _YAW[0] <= yaw <= _YAW[1] and _MUS[0] <= mus <= _MUS[1]):
            bad = self._check_inputs()
            if bad:
                return self._fail(f"doStep at t={current_time!r} s: {bad}")
        try:
            world = self._world
            if world is not None and v["axle_y"] != world.axle_y:
                world.set_lateral_position(v["axle_y"])         # checks it (NaN included)
            if world is not None and v["heading"] != world.heading:
                world.set_heading(v["heading"])                 # checks it (NaN included); held from this step
            spin = self._spin
            if spin is not None and v["spin_speed"] != spin.spin_speed:
                spin.set_spin_speed(v["spin_speed"])            # checks it (NaN included); held from this step
            if self._layer:
                code = self._advance(step_size, rh, ax, az, sp, tq, vy, cam, yaw, mus, checked=True)
                message = ""
                if code:
                    name, value = self.model.bad_output(code)
                    message = f"the model produced a non-finite output {name!r} = {value!r}"
                else:
                    self._live = True
            elif self._advance is not None:
                code = self._advance(step_size, rh, ax, az, sp, tq, checked=True)
                message = ""
                if code:
                    name, value = self.model.bad_output(code)
                    message = f"the model produced a non-finite output {name!r} = {value!r}"
                else:
                    self._live = True
            elif self._layer_names:
                out = self.model.step(step_size, rh, ax, az, sp, tq, vy, cam, yaw, mus)
                message = self._store_outputs(out)
            else:
                out = self.model.step(step_size, rh, ax, az, sp, drive_torque=tq)
                message = self._store_outputs(out)
        except Exception as exc:  # ModelInputError (state unchanged, by the model's contract) or a model failure
            message = self._describe(exc)
        if message:
            return self._fail(f"doStep at t={current_time!r} s, step {step_size!r} s: {message}")
        self.time = current_time + step_size
        if self._varies:
            self.values["road_cross_slope"] = self._world.road_cross_slope()
        return OK

    # ---- the one-call step (models/fast_step.py), for the FMU's C layer --------------------------------------------
    def fast_step(self) -> FastStep | None:
        """The one-call step of the model at the present speed's contact route
        (:class:`~tire_fmu.models.fast_step.FastStep`), or None: not stepping, no such step for this model or
        configuration (``fast_step_arrays``), or a world road whose cross-slope output needs Python after a step.
        Its steps are this instance's do_step, bit for bit, while the caller keeps :meth:`fast_sync` informed."""
        getter = getattr(self.model, "fast_step_arrays", None)
        if self.mode != "stepping" or not self._layer or self._varies or not self._live or getter is None:
            return None
        v = self.values
        arrays = getter(v["speed"])
        if isinstance(arrays, str):
            return None
        bounds = quantum_interval(v["speed"])         # the speeds of this contact route (route_for's key)
        fields = self.model.output_fields
        try:
            return FastStep(arrays, (_RH, _AX, _AZ, _V, _TQ, _VY, _CAM, _YAW, _MUS),
                            [MAX_ABS_INPUT[n] for n in FAST_INPUTS[-3:]], bounds,
                            getattr(self.model.inner.road.profile, "cross_slope", 0.0), fields.index("spin_torque"),
                            fields.index("contact_point_x"), [float(v[n]) for n in FAST_INPUTS])
        except ValueError:                      # an array of another type or layout: the Python step only
            return None

    def fast_sync(self, time: float, inputs) -> None:
        """After one-call steps: the inputs they took (FAST_INPUTS' values) and the time [s] the last one ended."""
        store = self.values
        for name, value in zip(FAST_INPUTS, inputs):
            store[name] = float(value)
        self.time = float(time)

    def fast_failed(self, current_time: float, step_size: float, code: int) -> int:
        """Report a one-call step that failed after its in-plane step (FAST_FAILED: code -1 the layer's matrix, else
        the non-finite output's code) as :meth:`do_step` reports it; ERROR."""
        if code < 0:
            message = "RuntimeError: out-of-plane layer: singular integrator matrix"
        else:
            name, value = self.model.bad_output(code)
            message = f"the model produced a non-finite output {name!r} = {value!r}"
        return self._fail(f"doStep at t={current_time!r} s, step {step_size!r} s: {message}")

    def _fail(self, message: str, keep_failure: bool = False) -> int:
        """Report ``message`` as ERROR and put the instance in error (the first cause is kept as ``failure``)."""
        if not keep_failure:
            self.mode, self.failure = "failed", message
        self.report(message, ERROR)
        return ERROR

    # ---- model construction and static equilibrium ----------------------------------------------------------
    def _key(self):
        return tuple(sorted((k, self.values[k]) for k in list(PARAMETER_SPECS) + list(CONFIG)))

    def _build_model(self) -> str:
        """Build the model from the current parameter values; returns an error message or ''."""
        if self.model is not None and self._model_key == self._key():
            return ""
        self.model = None
        source = self.values["parameter_set"] or DEFAULT_SET
        try:
            _load_set(source)
        except Exception as exc:  # the set itself (name, file, content) is bad
            return f"initialisation failed: parameter 'parameter_set' = {source!r}: {exc}"
        overrides = {k: self.values[k] for k in sorted(self.overrides)}
        try:
            params = _load_set(source, overrides)
        except ParameterError as exc:  # names the parameter, the value and the range
            return f"initialisation failed: {exc}"
        config_values = {k: self.values[k] for k in MODEL_CONFIG_NAMES}
        try:
            model = create_model(self.model_name, params, ModelConfig(**config_values))
        except Exception as exc:  # validates the configuration, parses the road
            return f"initialisation failed: {self._blame(params, config_values, exc)}: {exc}"
        self.model = model
        self._model_key = self._key()
        self._live = False
        self._advance = getattr(model, "advance", None)
        self._out_vector = getattr(model, "output_vector", None) if self._advance is not None else None
        # a model with the out-of-plane layer takes its inputs after the in-plane ones (issue 22)
        self._layer_names = tuple(getattr(model, "OUT_OF_PLANE_INPUTS", ()))
        if self._out_vector is None:
            self._advance = None
        else:
            fields = model.output_fields
            # outputs a model does not have (the out-of-plane ones of the in-plane model) stay 0 in the values
            self._out_index = {name: fields.index(name) for name in OUTPUTS if name in fields}
            self._plans = {}
        self._layer = bool(self._layer_names) and self._advance is not None
        self._spin = getattr(model, "inner", model) if hasattr(model, "set_spin_speed") else None
        # the world road (axle_y, heading, road_cross_slope): the in-plane model that samples it
        inner = getattr(model, "inner", model)
        self._world = inner if hasattr(inner, "set_lateral_position") else None
        self._varies = self._world is not None and varies_across(self._world.road.profile)
        return ""

    def _blame(self, params, values: dict, exc: Exception) -> str:
        """Name the parameter(s) responsible for a model-construction failure."""
        if isinstance(exc, ParameterError) or str(exc).startswith("parameter '"):
            return "parameter set"  # the message names the tire parameter itself
        culprits = []
        for name, value in values.items():  # each configuration value alone on the defaults
            try:
                config = ModelConfig(**{name: value})
                config.validate()
                if name in ("road_profile", "rro_profile") and value:
                    create_model(self.model_name, params, config)
            except Exception:
                culprits.append(name)
        if not culprits:
            text = str(exc)
            culprits = [n for n, v in values.items() if n in text or (isinstance(v, str) and v and v in text)]
        if not culprits:
            culprits = list(values)
        return ", ".join(f"parameter {n!r} = {_fmt(values[n])}" for n in culprits)

    def _initialise(self, log_failure: bool) -> bool:
        """(Re)build the model if needed and compute the static equilibrium for the current inputs."""
        self._live = False          # the equilibrium's outputs go to the values
        try:
            message = self._build_model()
            if not message:
                bad = self._check_inputs()
                if bad:
                    message = f"initialisation failed: {bad}"
            if not message:
                v = self.values
                layer = {name: v[name] for name in self._layer_names}
                if self._spin is not None:
                    self._spin.set_spin_speed(v["spin_speed"])
                if self._world is not None:
                    self._world.set_lateral_position(v["axle_y"])
                    self._world.set_heading(v["heading"])
                out = self.model.initialise(axle_x=v["axle_x"], axle_z=v["axle_z"], speed=v["speed"],
                                            road_height=v["road_height"], drive_torque=v["drive_torque"],
                                            time=self.time, **layer)
                message = self._store_outputs(out)
                if not message and self._varies:
                    self.values["road_cross_slope"] = self._world.road_cross_slope()
                if message:
                    message = f"initialisation failed: {message}"
        except Exception as exc:
            message = f"initialisation failed: {self._describe(exc)}"
        if message:
            self._model_error = message
            for name in OUTPUTS:
                self.values[name] = 0.0
            if log_failure:
                self.report(message)
            else:  # initial unknowns read in initialisation mode: record without logging (not final yet)
                self.values["error_message"] = message
            return False
        self._needs_initialise = False
        self._model_error = ""
        if self.mode == "initialization":
            self.values["error_message"] = ""  # in initialisation mode it describes the current equilibrium
        return True

    def _check_inputs(self) -> str:
        for name, var in INPUTS.items():
            message = var.check(self.values[name])
            if message:
                return f"input {message}"
        return ""

    @staticmethod
    def _describe(exc: Exception) -> str:
        if isinstance(exc, ModelInputError):
            text = str(exc)
            if not text.startswith(f"{exc.variable} = "):
                text = f"{exc.variable} = {exc.value!r}: {text}"
            return f"input {text}" if exc.variable in INPUTS else text
        last = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
        where = f" (at {last[0].filename.rsplit('/', 1)[-1]}:{last[0].lineno})" if last else ""
        return f"{type(exc).__name__}: {exc}{where}"

    def _store_outputs(self, out) -> str:
        values = {}
        for name in OUTPUTS:
            value = float(getattr(out, name, 0.0))
            if not math.isfinite(value):
                return f"the model produced a non-finite output {name!r} = {value!r}"
            values[name] = value
        self.values.update(values)
        return ""

    # ---- state -----------------------------------------------------------------------------------------------
    def get_state(self) -> dict:
        """Snapshot of the instance and its model (the model's own snapshot is deep-copied by the model)."""
        values = dict(self.values)
        if self._live:                                    # the outputs of the last step, as values
            values.update((name, float(self._out_vector[k])) for name, k in self._out_index.items())
        return {
            "values": values, "overrides": sorted(self.overrides), "mode": self.mode,
            "failure": self.failure, "time": self.time, "needs_initialise": self._needs_initialise,
            "model_error": self._model_error, "model_key": self._model_key,
            "model_state": None if self.model is None else self.model.get_state(),
        }

    def set_state(self, state: dict) -> None:
        """Restore a snapshot of :meth:`get_state` (rebuilding the model if its parameters differ)."""
        self._live = False                                # the snapshot's values hold its outputs
        self.values = dict(state["values"])
        self.overrides = set(state["overrides"])
        self.mode = state["mode"]
        self.failure = state["failure"]
        self.time = state["time"]
        self._model_error = state["model_error"]
        if state["model_state"] is None:
            self.model = None
            self._model_key = None
        else:
            if self.model is None or self._model_key != state["model_key"]:
                message = self._build_model()
                if message:  # cannot happen for a state this instance produced; keep the instance consistent
                    self.mode, self.failure = "failed", f"restoring state: {message}"
                    self.report(self.failure)
                    return
            self.model.set_state(state["model_state"])
        self._needs_initialise = state["needs_initialise"]
