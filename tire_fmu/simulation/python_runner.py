"""Run the tire model in this process: the Python runner (no FMI layer, same calls as the FMU runner).

:class:`PythonRunner` drives a :class:`tire_fmu.models.instance.TireInstance` -- the object the FMU slave
wraps -- so a run here and a run of the FMU agree bit for bit.  See :mod:`tire_fmu.simulation.runner` for
the semantics of the calls.
"""

from __future__ import annotations

import time as _time
from typing import Any, Mapping, Sequence

import numpy as np

from ..interface import DISCARD, ERROR, OK, STATUS_NAMES, WARNING
from ..models.instance import TireInstance
from ..models.registry import DEFAULT_MODEL
from .runner import RunError, Runner

_CATEGORY = {OK: "logAll", WARNING: "logStatusWarning", DISCARD: "logStatusDiscard", ERROR: "logStatusError"}


class PythonRunner(Runner):
    """A tire model of the registry (or any object with the calls of a model instance) run in this process.

    Args:
        model: registry name of the model (:mod:`tire_fmu.models.registry`).
        echo: print the model's log messages.
        instance_factory: ``factory(log) -> instance`` for another model with the calls of
            :class:`~tire_fmu.models.instance.TireInstance` (e.g. the quarter car of the co-simulation demo);
            default: a ``TireInstance`` of ``model``.
    """

    name = "python"

    def __init__(self, model: str = DEFAULT_MODEL, echo: bool = False, instance_factory=None):
        self.messages: list[tuple[int, str, str]] = []
        self.echo = echo
        t_instantiate = _time.perf_counter()
        if instance_factory is None:
            self.instance = TireInstance(model, log=self._log)
        else:
            self.instance = instance_factory(self._log)
        self.instantiated_at = _time.perf_counter()
        self.instantiate_s = self.instantiated_at - t_instantiate
        self.label = model if instance_factory is None else type(self.instance).__name__
        self.time: float | None = None
        self.state = "instantiated"

    def _log(self, status: int, message: str) -> None:
        self.messages.append((status, _CATEGORY.get(status, "logAll"), message))
        if self.echo:
            print(f"[{self.label}] {STATUS_NAMES.get(status, status)}: {message}")

    def _check(self, function: str, status: int, time: float | None = None) -> None:
        if status > WARNING:
            raise RunError(function, status, time, self.messages)

    def input_names(self) -> list[str]:
        return [n for n, v in self.instance.variables.items() if getattr(v, "causality", v) == "input"]

    # ---- primitives --------------------------------------------------------------------------------------
    def _setup_and_enter(self, start_time: float) -> None:
        self.instance.setup_experiment(start_time)
        self.instance.enter_initialisation()
        self.time = start_time

    def set(self, values: Mapping[str, Any]) -> None:
        for name, value in values.items():
            if name not in self.instance.variables:
                raise KeyError(f"{self.label} has no variable {name!r}; "
                               f"known: {sorted(self.instance.variables)}")
            self.instance.set(name, value)

    def get(self, names: Sequence[str]) -> dict[str, Any]:
        return {name: self.instance.get(name) for name in names}

    def exit_initialisation(self) -> None:
        self._check("fmi2ExitInitializationMode", self.instance.exit_initialisation())
        self.state = "stepping"

    def _step_loop(self, names, data, dt, outputs, start_time, bar=None):
        """:meth:`Runner._step_loop` through the instance's fast calls (``set_many``, ``values_of``), as the FMU
        adapter calls them: no per-step dictionaries (run() has checked that ``names`` are inputs)."""
        inst = self.instance
        if not (hasattr(inst, "set_many") and hasattr(inst, "values_of")):
            return super()._step_loop(names, data, dt, outputs, start_time, bar)
        names, outs = tuple(names), tuple(outputs)
        result = np.empty((len(outs), data.shape[1]))
        set_many, do_step, values_of = inst.set_many, inst.do_step, inst.values_of
        for k in range(data.shape[1]):
            t = self.time
            if names:
                set_many(names, data[:, k].tolist())
            self._check("fmi2DoStep", do_step(t, dt), t)
            self.time = t + dt
            if outs:
                result[:, k] = values_of(outs)
            if bar is not None and k % 100 == 99:
                bar.update(100)
        return result

    def step(self, dt: float, inputs: Mapping[str, float] | None = None) -> None:
        """Set inputs (if any) and advance one communication step of ``dt`` [s]."""
        if inputs:
            self.set(inputs)
        self._check("fmi2DoStep", self.instance.do_step(self.time, dt), self.time)
        self.time += dt

    def reset(self) -> None:
        self.instance.reset()
        self.state = "instantiated"
        self.time = None

    def get_state(self):
        return self.instance.get_state()

    def set_state(self, state, time: float | None = None) -> None:
        self.instance.set_state(state)
        if time is not None:
            self.time = time

    def close(self) -> None:
        pass
