"""The FMI adapter of the quarter car: the slave object that the native FMI layer drives, mapped onto
:class:`quarter_car_model.QuarterCarModel` (the protocol is documented at the top of ``native/fmi2_python.c``).

It holds no physics: the variables get value references 0, 1, 2, ... in :func:`variable_table` order
(parameters, the input, the outputs, ``error_message``; the build declares the same order in
``modelDescription.xml`` and checks it), setters are all-or-nothing (a bad value reference sets none of the
values), and every call is forwarded to the model, whose docstring states the status contract.  Every method
returns a status code (0 OK ... 4 Fatal, equal to fmi2Status) and never raises: caller errors (unknown value
reference, wrong type, setting an output, bytes that are not a state of this build) return Error with a
message and change nothing.  FMU states use the project's format (``fmu_state.py``), tied to the build's GUID.

The build embeds this file in ``QuarterCar.fmu`` as ``<package>/fmu_slave.py`` of the renamed package
(``quarter_car_<hash>``), with ``quarter_car_model.py`` and ``fmu_state.py`` beside it; its ``fmu_build``
imports are made relative.  It needs neither pythonfmu nor ``tire_fmu`` at run time.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from fmu_build.fmu_state import SlaveStateCalls
from fmu_build.quarter_car_model import (ERROR, ERROR_MESSAGE_DESCRIPTION, OK,
                                         QuarterCarModel)

#: The log category of each status (the names of ``fmi2_python.c``'s table, as in ``tire_fmu.interface``).
_CATEGORY = {0: "logEvents", 1: "logStatusWarning", 2: "logStatusDiscard", 3: "logStatusError", 4: "logStatusFatal"}


class QcVariable(NamedTuple):
    """One variable of the FMU: name, FMI type, causality, unit, start, min, max, description."""

    name: str
    type: str
    causality: str
    unit: str | None
    start: Any
    minimum: float | None
    maximum: float | None
    description: str


def variable_table(model=QuarterCarModel) -> list[QcVariable]:
    """The variables of ``model`` (a class with PARAMETERS, INPUTS, OUTPUTS tables) in value-reference order (index =
    valueReference)."""
    table = [QcVariable(n, "Real", "parameter", u, s, lo, hi, d) for n, (u, s, lo, hi, d) in model.PARAMETERS.items()]
    table += [QcVariable(n, "Real", "input", u, s, lo, hi, d) for n, (u, s, lo, hi, d) in model.INPUTS.items()]
    table += [QcVariable(n, "Real", "output", u, None, None, None, d) for n, (u, d) in model.OUTPUTS.items()]
    table.append(QcVariable("error_message", "String", "local", None, "", None, None, ERROR_MESSAGE_DESCRIPTION))
    return table


def fmi_metadata(model=QuarterCarModel) -> dict[str, dict]:
    """name -> {unit, min, max, description} of every variable of ``model`` (read by ``fmu_build.build``)."""
    return {v.name: {"unit": v.unit, "min": v.minimum, "max": v.maximum, "description": v.description}
            for v in variable_table(model)}


class QuarterCarSlave(SlaveStateCalls):
    """One FMU instance: a :class:`QuarterCarModel` behind value references.

    Args:
        instance_name: FMI instance name.
        config: the FMU's ``fmu_runtime.json`` (``guid``, ``package``).
    """

    STATE_FORMAT, STATE_KEY = "QuarterCar", "model"
    MODEL = QuarterCarModel  # the model class behind the slave (the vehicle body's slave subclasses this one)

    def __init__(self, instance_name: str, config: dict):
        self.instance_name = instance_name
        self.guid = config["guid"]
        self.package = config["package"]
        self.messages: list[tuple[int, str, str]] = []  # drained by the native layer after every call
        self.model = self.MODEL(log=self._log)
        self._state_owner = self.model                  # the FMU state is the model's (SlaveStateCalls)
        self.variables = variable_table(self.MODEL)
        self._get = {t: {} for t in ("Real", "Integer", "Boolean", "String")}
        self._set = {t: {} for t in ("Real", "Integer", "Boolean", "String")}
        for vr, var in enumerate(self.variables):
            self._get[var.type][vr] = var.name
            if var.causality in ("input", "parameter"):
                self._set[var.type][vr] = var.name

    # ---- messages ---------------------------------------------------------------------------------------------
    def _log(self, status: int, message: str) -> None:
        self.messages.append((status, _CATEGORY.get(status, "logStatusError"), message))

    def _error(self, message: str) -> int:
        self.model.report(message, ERROR)
        return ERROR

    def _caller_error(self, function: str, vrs, typ: str, setting: bool) -> int:
        """The message for the first value reference of ``vrs`` that ``function`` cannot get or set."""
        for vr in vrs:
            if not (isinstance(vr, int) and 0 <= vr < len(self.variables)):
                return self._error(f"{function}: unknown value reference {vr} (this FMU has 0..{len(self.variables) - 1})")
            var = self.variables[vr]
            if var.type != typ:
                return self._error(f"{function}: value reference {vr} is {var.name!r} of type {var.type}, not {typ}")
            if setting and var.causality not in ("input", "parameter"):
                return self._error(f"{function}: {var.name!r} (value reference {vr}) is {'an' if var.causality[0] in 'aeiou' else 'a'} "
                                   f"{var.causality} and cannot be set")
        return self._error(f"{function}: bad arguments")

    # ---- variables (all-or-nothing: a bad reference sets none of the values) ------------------------------------
    def _setter(self, typ: str, vrs, values) -> int:
        table = self._set[typ]
        try:
            names = [table[vr] for vr in vrs]
        except (KeyError, TypeError):
            return self._caller_error(f"fmi2Set{typ}", vrs, typ, True)
        if typ == "Real" and self.model.set_inputs(names, values):
            return OK
        status = OK
        for name, value in zip(names, values):
            status = max(status, self.model.set(name, value))
        return status

    def _getter(self, typ: str, vrs):
        table = self._get[typ]
        try:
            names = [table[vr] for vr in vrs]
        except (KeyError, TypeError):
            return self._caller_error(f"fmi2Get{typ}", vrs, typ, False), ()
        return OK, [self.model.get(name) for name in names]

    def set_real(self, vrs, values) -> int:
        return self._setter("Real", vrs, values)

    def set_integer(self, vrs, values) -> int:
        return self._setter("Integer", vrs, values)

    def set_boolean(self, vrs, values) -> int:
        return self._setter("Boolean", vrs, values)

    def set_string(self, vrs, values) -> int:
        return self._setter("String", vrs, values)

    def get_real(self, vrs):
        return self._getter("Real", vrs)

    def get_integer(self, vrs):
        return self._getter("Integer", vrs)

    def get_boolean(self, vrs):
        return self._getter("Boolean", vrs)

    def get_string(self, vrs):
        status, values = self._getter("String", vrs)
        return status, [str(v) for v in values]

    # ---- life cycle ---------------------------------------------------------------------------------------------
    def setup_experiment(self, start_time: float, stop_time, tolerance) -> int:
        self.model.setup_experiment(start_time)
        return OK

    def enter_initialization_mode(self) -> int:
        self.model.enter_initialisation()
        return OK

    def exit_initialization_mode(self) -> int:
        return self.model.exit_initialisation()  # ERROR for a bad parameter

    def do_step(self, current_time: float, step_size: float, no_set_prior: bool) -> int:
        return self.model.do_step(current_time, step_size)

    def terminate(self) -> int:
        self.model.terminate()
        return OK

    def reset(self) -> int:
        self.model.reset()
        return OK


def create_slave(instance_name: str, resources: str, config: dict, logging_on: bool) -> Any:
    """Entry point of the bootstrap (``fmu_bootstrap.py``): one slave per ``fmi2Instantiate``."""
    return QuarterCarSlave(instance_name, config)
