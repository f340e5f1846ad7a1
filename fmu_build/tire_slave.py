"""The FMI adapter of the tire: the slave object that the native FMI layer drives, mapped onto a model instance.

It holds no physics and no model life cycle: the variables of :mod:`tire_fmu.interface` get value references
0, 1, 2, ... in :func:`~tire_fmu.interface.all_variables` order (the build declares the same order in
``modelDescription.xml``), and every call is forwarded to a :class:`tire_fmu.models.instance.TireInstance`
(whose docstring states the model's status contract).  The native layer (``fmu_build/native/fmi2_python.c``)
owns the FMI state machine; this class owns the variable table and the FMU state format.

The build embeds this file in the FMU as ``<package>/fmu_slave.py`` of the renamed package
(``tire_fmu_<hash>``), rewriting its ``tire_fmu``/``fmu_build`` imports into relative ones; it needs no
pythonfmu at run time.  Every method returns a status code (:data:`tire_fmu.interface.OK` ... ``FATAL``, equal to
fmi2Status) and never raises: caller errors (unknown value reference, wrong type, setting an output,
bytes that are not a state of this build) return ERROR with a message and change nothing.
"""

from __future__ import annotations

import os
from typing import Any

from fmu_build.fmu_state import SlaveStateCalls
from tire_fmu.interface import (ERROR, LOG_CATEGORY_OF_STATUS, MAX_STEP, MIN_STEP, OK, TIME_TOLERANCE, WARNING,
                                Variable, all_variables)
from tire_fmu.models.fast_step import FAST_INPUTS, IO_CODE, IO_H, IO_IN, IO_T
from tire_fmu.models.instance import TireInstance
from tire_fmu.parameters import DEFAULT_SET, load_parameter_set

#: the one-call step in the native layer (issue 23); TIRE_FMU_FAST_STEP=0 runs every step in Python (A/B, tests)
_FAST_ENABLED = os.environ.get("TIRE_FMU_FAST_STEP", "1") != "0"

#: The FMI type of each interface type (the native layer's setter/getter names).
_FMI_TYPE = {"Real": "Real", "Integer": "Integer", "String": "String"}


def variable_table(parameter_set: str = DEFAULT_SET) -> list:
    """The interface variables in value-reference order (index = valueReference), start values of the set.

    The set's own name is the start of ``parameter_set`` (as in :class:`TireInstance`).
    """
    variables = all_variables(load_parameter_set(parameter_set))
    variables["parameter_set"] = Variable(**{**variables["parameter_set"].__dict__, "start": parameter_set})
    return list(variables.values())


def fmi_metadata() -> dict[str, dict]:
    """name -> {unit, min, max, description} of every variable (read by ``fmu_build.build``)."""
    return {v.name: {"unit": v.unit, "min": v.minimum, "max": v.maximum, "description": v.description,
                     "integer": v.type == "Integer"}
            for v in all_variables().values()}


class TireSlave(SlaveStateCalls):
    """One FMU instance: a :class:`TireInstance` behind value references (protocol of ``fmi2_python.c``).

    Args:
        instance_name: FMI instance name (used in messages).
        config: the FMU's ``fmu_runtime.json`` (``guid``, ``package``, ``model``, ``parameter_set``).
    """

    STATE_FORMAT, STATE_KEY = "TireRing", "instance"

    def __init__(self, instance_name: str, config: dict):
        self.instance_name = instance_name
        self.guid = config["guid"]
        self.package = config["package"]
        self.messages: list[tuple[int, str, str]] = []  # drained by the native layer after every call
        self.instance = TireInstance(config.get("model", "coupled"), log=self._log,
                                     parameter_set=config.get("parameter_set", DEFAULT_SET), start_keeps_set=True)
        self._state_owner = self.instance               # the FMU state is the instance's (SlaveStateCalls)
        self.variables = variable_table(self.instance.base_set)
        # vr -> name per FMI type and direction, for the checks and the fast paths below
        self._get = {t: {} for t in ("Real", "Integer", "Boolean", "String")}
        self._set = {t: {} for t in ("Real", "Integer", "Boolean", "String")}
        for vr, var in enumerate(self.variables):
            self._get[_FMI_TYPE[var.type]][vr] = var.name
            if var.causality in ("input", "parameter"):
                self._set[_FMI_TYPE[var.type]][vr] = var.name
        self._get_real, self._set_real = self._get["Real"], self._set["Real"]
        self._value, self._assign = self.instance.get, self.instance.set
        # names of the value-reference tuples of fmi2GetReal / fmi2SetReal calls (a master repeats the same ones)
        self._get_names: dict[tuple, tuple] = {}
        self._set_names: dict[tuple, tuple] = {}
        #: every Real variable's value reference: the native layer keeps their values after each successful step
        #: (:meth:`do_step_cached`) and serves fmi2GetReal from them without calling Python (issue 23)
        self.cached_real_refs = tuple(self._get_real)
        self._cached_names = tuple(self._get_real.values())
        self._fast = None                                   # the FastStep of the native layer's plan (_fast_plan)
        self._fast_pairs = None
        self._fast_failed = False                           # a plan could not be built (said once, _fast_plan)

    # ---- messages ---------------------------------------------------------------------------------------------
    def _log(self, status: int, message: str) -> None:
        self.messages.append((status, LOG_CATEGORY_OF_STATUS.get(status, "logStatusError"), message))

    def _error(self, message: str) -> int:
        self.instance.report(message, ERROR)
        return ERROR

    def _caller_error(self, function: str, vrs, typ: str, setting: bool) -> int:
        """The message for the first value reference of ``vrs`` that ``function`` cannot get or set."""
        for vr in vrs:
            if not 0 <= vr < len(self.variables):
                return self._error(f"{function}: unknown value reference {vr} (this FMU has 0..{len(self.variables) - 1})")
            var = self.variables[vr]
            if _FMI_TYPE[var.type] != typ:
                return self._error(f"{function}: value reference {vr} is {var.name!r} of type {var.type}, not {typ}")
            if setting and var.causality not in ("input", "parameter"):
                return self._error(f"{function}: {var.name!r} (value reference {vr}) is {'an' if var.causality[0] in 'aeiou' else 'a'} "
                                   f"{var.causality} and cannot be set")
        return self._error(f"{function}: bad arguments")

    # ---- variables (all-or-nothing: a bad reference sets none of the values) ------------------------------------
    def _setter(self, typ: str, function: str, vrs, values) -> int:
        table = self._set[typ]
        try:
            names = [table[vr] for vr in vrs]
        except KeyError:
            return self._caller_error(function, vrs, typ, True)
        status = OK
        for name, value in zip(names, values):
            status = max(status, self._assign(name, value))
        return status

    def _names(self, cache: dict, table: dict, vrs):
        """The names of value references ``vrs`` (a tuple from the native layer: remembered), or None if one is
        not in ``table``."""
        try:
            names = cache.get(vrs)
        except TypeError:                                   # an unhashable sequence: not remembered
            names = None
            cache = None
        if names is None:
            try:
                names = tuple([table[vr] for vr in vrs])
            except (KeyError, TypeError):
                return None
            if cache is not None:
                if len(cache) >= 64:
                    cache.clear()
                cache[vrs] = names
        return names

    def set_real(self, vrs, values) -> int:
        names = self._names(self._set_names, self._set_real, vrs)
        if names is None:
            return self._caller_error("fmi2SetReal", vrs, "Real", True)
        return self.instance.set_many(names, values)

    def set_integer(self, vrs, values) -> int:
        return self._setter("Integer", "fmi2SetInteger", vrs, values)

    def set_boolean(self, vrs, values) -> int:
        return self._setter("Boolean", "fmi2SetBoolean", vrs, values)

    def set_string(self, vrs, values) -> int:
        return self._setter("String", "fmi2SetString", vrs, values)

    def _getter(self, typ: str, function: str, vrs):
        table = self._get[typ]
        try:
            names = [table[vr] for vr in vrs]
        except KeyError:
            return self._caller_error(function, vrs, typ, False), ()
        get = self._value
        return OK, [get(name) for name in names]

    def get_real(self, vrs):
        names = self._names(self._get_names, self._get_real, vrs)
        if names is None:
            return self._caller_error("fmi2GetReal", vrs, "Real", False), ()
        return OK, self.instance.values_of(names)

    def get_integer(self, vrs):
        return self._getter("Integer", "fmi2GetInteger", vrs)

    def get_boolean(self, vrs):
        return self._getter("Boolean", "fmi2GetBoolean", vrs)

    def get_string(self, vrs):
        status, values = self._getter("String", "fmi2GetString", vrs)
        return status, [str(v) for v in values]

    # ---- life cycle ---------------------------------------------------------------------------------------------
    def setup_experiment(self, start_time: float, stop_time, tolerance) -> int:
        self.instance.setup_experiment(start_time)
        return OK

    def enter_initialization_mode(self) -> int:
        self.instance.enter_initialisation()
        return OK

    def exit_initialization_mode(self) -> int:
        return self.instance.exit_initialisation()  # ERROR for a bad parameter or initial input

    def do_step(self, current_time: float, step_size: float, no_set_prior: bool) -> int:
        return self.instance.do_step(current_time, step_size)

    def do_step_cached(self, current_time: float, step_size: float, no_set_prior: bool) -> tuple[int, list, Any]:
        """:meth:`do_step`, and after a successful step the values of :attr:`cached_real_refs` (what
        :meth:`get_real` of them would return until the next call into the slave) and the one-call step's plan
        (:meth:`_fast_plan`): ``(status, values, plan)``.  A one-call step that the native layer ran and that failed
        after its in-plane step is reported here instead of a step."""
        fast = self._fast
        if fast is not None and fast.io[IO_CODE] != 0.0:
            code, fast.io[IO_CODE] = int(fast.io[IO_CODE]), 0.0
            status = self.instance.fast_failed(current_time, step_size, code)
        else:
            status = self.instance.do_step(current_time, step_size)
        if status > WARNING:
            self._fast = None
            return status, (), None
        return status, self.instance.values_of(self._cached_names), self._fast_plan()

    # ---- the one-call step (tire_fmu/models/fast_step.py), run by the native layer without Python -------------------
    def _fast_plan(self):
        """``(entry, table, io, outputs, input refs, output pairs, step limits, io indices)`` of the one-call step for
        the native layer, or None (none for this configuration, or $TIRE_FMU_FAST_STEP = 0): the C function's and the
        table's addresses, the io vector's and the model's output vector's; the value reference of each of FAST_INPUTS
        (written to io[IO_IN + k] by fmi2SetReal), (value reference, output-vector index) of each output the native
        layer copies after a step; (MIN_STEP, MAX_STEP, TIME_TOLERANCE) of the step checks; the io vector's indices of
        t, h and the first input.  The slave keeps the plan's arrays alive until the next Python step replaces it.
        A plan that cannot be built (e.g. the C entry neither in the compile cache nor compilable) is no plan: the
        step has gone through, and this instance's steps run in Python (said once, in the log)."""
        self._fast = None
        if not _FAST_ENABLED:
            return None
        try:
            return self._build_plan()
        except Exception as exc:  # noqa: BLE001
            self._fast = None                            # (a FastStep built before the failure is not the plan)
            if not self._fast_failed:
                self._fast_failed = True
                self._log(OK, f"the one-call step is off for this instance (its steps run in Python): "
                              f"{type(exc).__name__}: {exc}")
            return None

    def _build_plan(self):
        """:meth:`_fast_plan`'s plan (may raise)."""
        self._fast = fast = self.instance.fast_step()
        if fast is None:
            return None
        if self._fast_pairs is None:
            vr_of = {name: vr for vr, name in self._get_real.items()}
            index = self.instance.output_index
            self._fast_pairs = (tuple(vr_of[n] for n in FAST_INPUTS),
                                tuple((vr_of[n], k) for n, k in index.items() if n in vr_of))
        inputs, outputs = self._fast_pairs
        return (fast.entry, int(fast.table.ctypes.data), int(fast.io.ctypes.data),
                int(self.instance.model.output_vector.ctypes.data), inputs, outputs,
                (MIN_STEP, MAX_STEP, TIME_TOLERANCE), (IO_T, IO_H, IO_IN))

    def fast_sync(self, time: float, inputs) -> int:
        """The native layer's one-call steps since the last Python call: their inputs and end time (:meth:`TireInstance.
        fast_sync`)."""
        self.instance.fast_sync(time, inputs)
        return OK

    def terminate(self) -> int:
        self.instance.terminate()
        return OK

    def reset(self) -> int:
        self.instance.reset()
        self._fast = None
        return OK


def create_slave(instance_name: str, resources: str, config: dict, logging_on: bool) -> Any:
    """Entry point of the bootstrap (``fmu_bootstrap.py``): one slave per ``fmi2Instantiate``."""
    return TireSlave(instance_name, config)
