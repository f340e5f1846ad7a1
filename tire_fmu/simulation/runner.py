"""Run a tire model with input signals: the calls every scenario, study, co-simulation, benchmark and test uses.

There are two runners with the same calls, so that everything above them is written once:

- :class:`tire_fmu.simulation.python_runner.PythonRunner` drives the FMI-free model instance
  (:class:`tire_fmu.models.instance.TireInstance`) in this process;
- :class:`tire_fmu.simulation.fmu_runner.FmuRunner` drives a built FMU through fmpy.

Both drive the same :class:`~tire_fmu.models.instance.TireInstance` (the FMU slave wraps it too), so they
agree bit for bit.  Semantics of a run (:meth:`Runner.run`), with ``n = len(inputs[...])`` samples and the
communication step ``dt`` [s]:

1. the parameters are set, then the inputs' first samples ``u[0]``; leaving initialisation mode computes
   the static equilibrium for them;
2. for ``k = 0 .. n-1``: the inputs are set to ``u[k]`` and held over ``[t_k, t_k + dt]`` (zero-order
   hold), ``t_k = start_time + k dt``; after the step the outputs are read: ``y[k]`` is their value at
   ``t_k + dt``.

Inputs not given keep their start values.  Parameters are a flat mapping of interface names: ``parameter_set``,
the configuration of :data:`tire_fmu.interface.CONFIG` and any tire parameter of
:data:`tire_fmu.parameters.PARAMETER_SPECS` (which then overrides the set's value).

Timing, the one definition of the project's real-time factor (scenario JSON, ``tire-fmu bench``, README):
every runner records the wall time of its instantiation (``instantiate_s``, ending at the ``perf_counter`` value
``instantiated_at``; for an FMU: reading the description, extraction, loading the binary and
``fmi2Instantiate``, not a build of the FMU), and :meth:`Runner.run` records a
:class:`RunTiming` in ``last_timing``: the initialisation of step 1 (reset, parameters, first inputs and leaving
initialisation mode, i.e. the static equilibrium) and the stepping loop of step 2 (per step: set the inputs,
``fmi2DoStep`` or the instance's ``do_step``, read the outputs).  The **real-time factor** is the stepping loop's
wall time over the simulated time ``n dt``; instantiation and initialisation are reported beside it in seconds,
never folded into it.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from ..interface import INPUTS, OUTPUT_NAMES, STATUS_NAMES
from ..models import statics
from ..parameters import DEFAULT_SET, PARAMETER_SPECS, load_parameter_set


class RunError(RuntimeError):
    """A call of the model returned a status worse than Warning (Discard, Error or Fatal).

    Attributes:
        function: the FMI function (e.g. ``"fmi2DoStep"``), also for the Python runner.
        status: the status code (2 Discard, 3 Error, 4 Fatal).
        time: communication point of the failing step [s] (None outside stepping).
        messages: the model's log messages ``(status, category, text)`` collected so far in this run.
    """

    def __init__(self, function: str, status: int, time: float | None, messages: list[tuple[int, str, str]]):
        self.function = function
        self.status = status
        self.time = time
        self.messages = list(messages)
        last = messages[-1][2] if messages else "(no log message)"
        where = f" at t = {time!r} s" if time is not None else ""
        super().__init__(f"{function}{where} returned fmi2{STATUS_NAMES.get(status, status)}: {last}")


@dataclass(frozen=True)
class RunTiming:
    """Wall times of one :meth:`Runner.run` (``time.perf_counter``).

    Attributes:
        initialise_s: reset (if used), parameters, first inputs and leaving initialisation mode -- the static
            equilibrium included [s].
        stepping_s: the stepping loop: per step the inputs set, the step taken and the outputs read [s].
        n_steps: communication steps taken.
        dt: communication step [s].
    """

    initialise_s: float
    stepping_s: float
    n_steps: int
    dt: float

    @property
    def simulated_s(self) -> float:
        """Simulated time n_steps dt [s]."""
        return self.n_steps * self.dt

    @property
    def real_time_factor(self) -> float:
        """Stepping wall time over simulated time [-] (< 1: faster than real time; nan for an empty run)."""
        return self.stepping_s / self.simulated_s if self.n_steps else float("nan")


def free_radius(parameters: Mapping[str, Any]) -> float:
    """Unloaded outer radius R + h0 [m] of the tire the parameters describe."""
    p = load_parameter_set(parameters.get("parameter_set") or DEFAULT_SET,
                           **{k: v for k, v in parameters.items() if k in PARAMETER_SPECS})
    return p.R + p.h0


def input_matrix(inputs: Mapping[str, np.ndarray]) -> tuple[list[str], np.ndarray]:
    """Names and a (n_inputs, n_steps) matrix of input signals (each 1-D, of one length)."""
    names = list(inputs)
    if not names:
        raise ValueError("give at least one input signal (it defines the number of steps)")
    arrays = [np.asarray(inputs[nm], dtype=float) for nm in names]
    n = arrays[0].shape
    for nm, arr in zip(names, arrays):
        if arr.ndim != 1 or arr.shape != n:
            raise ValueError(f"input {nm!r} must be a 1-D array of shape {n}, got {arr.shape}")
    return names, np.vstack(arrays)


class Runner:
    """The calls common to both runners; subclasses implement the primitives (see the module docstring).

    Primitives: ``_setup_and_enter(start_time)``, ``set(values)``, ``get(names)``,
    ``exit_initialisation()``, ``step(dt, inputs)``, ``reset()``, ``close()``; attributes ``time``,
    ``state`` (``instantiated | initialization | stepping``) and ``messages``.
    """

    name = "runner"
    state = "instantiated"
    messages: list
    #: wall time of this runner's instantiation [s], and the ``time.perf_counter()`` at its end (set by the
    #: subclass's constructor; a caller that got a reused runner sees an ``instantiated_at`` before its call)
    instantiate_s: float = 0.0
    instantiated_at: float = 0.0
    #: timing of the last :meth:`run` (None before the first)
    last_timing: RunTiming | None = None

    def input_names(self) -> list[str]:  # pragma: no cover - implemented by the runners
        raise NotImplementedError

    # ---- composed calls ----------------------------------------------------------------------------------
    def enter_initialisation(self, parameters: Mapping[str, Any] | None = None, start_time: float = 0.0) -> None:
        """Reset if used, set parameters, set up the experiment and enter initialisation mode (no exit)."""
        if self.state != "instantiated":
            self.reset()
        self.messages.clear()
        if parameters:
            self.set(parameters)
        self._setup_and_enter(start_time)
        self.state = "initialization"

    def initialise(self, parameters: Mapping[str, Any] | None = None, inputs: Mapping[str, float] | None = None,
                   start_time: float = 0.0) -> None:
        """Reset if used, set parameters and initial inputs, and leave initialisation mode."""
        self.enter_initialisation(parameters, start_time)
        if inputs:
            self.set(inputs)
        self.exit_initialisation()

    def run(self, inputs: Mapping[str, np.ndarray], dt: float, parameters: Mapping[str, Any] | None,
            outputs: Sequence[str] = OUTPUT_NAMES, start_time: float = 0.0,
            include_initial: bool = False, progress: str | None = None) -> dict[str, np.ndarray]:
        """Run a whole simulation (module docstring) and return the output signals; its wall times are in
        :attr:`last_timing` afterwards (:class:`RunTiming`).

        Args:
            inputs: input name -> samples, each shape (n_steps,), SI units (e.g. ``axle_z`` [m]); sample k is
                held over step k.
            dt: communication step [s], in [1e-6, 1].
            parameters: parameter name -> value (see the module docstring).
            outputs: output names to return.
            start_time: time of the first communication point [s].
            include_initial: prepend the outputs right after initialisation: arrays of shape (n_steps + 1,).
            progress: label of a progress bar on stderr (None: no bar).

        Returns:
            output name -> array of shape (n_steps,), the value at the end of each step.

        Raises:
            RunError: a call returned Discard, Error or Fatal (its log messages are attached).
        """
        names, data = input_matrix(inputs)
        known = self.input_names()
        for name in names:
            if name not in known:
                raise ValueError(f"{name!r} is not an input of the model; inputs: {list(known)}")
        n = data.shape[1]
        t_init = _time.perf_counter()
        self.initialise(parameters, {nm: float(data[i, 0]) for i, nm in enumerate(names)} if n else None,
                        start_time=start_time)
        initialise_s = _time.perf_counter() - t_init
        initial = self.get(list(outputs)) if include_initial else {}
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=n, desc=progress, unit="step", leave=False, mininterval=0.5)
        try:
            t_steps = _time.perf_counter()
            result = self._step_loop(names, data, dt, list(outputs), start_time, bar)
            self.last_timing = RunTiming(initialise_s, _time.perf_counter() - t_steps, n, dt)
        finally:
            if bar is not None:
                bar.close()
        if include_initial:
            return {name: np.concatenate(([initial[name]], result[i])) for i, name in enumerate(outputs)}
        return {name: result[i].copy() for i, name in enumerate(outputs)}

    def _step_loop(self, names: list[str], data: np.ndarray, dt: float, outputs: list[str],
                   start_time: float, bar=None) -> np.ndarray:
        result = np.empty((len(outputs), data.shape[1]))
        for k in range(data.shape[1]):
            self.step(dt, {nm: float(data[i, k]) for i, nm in enumerate(names)})
            values = self.get(outputs)
            result[:, k] = [values[name] for name in outputs]
            if bar is not None and k % 100 == 99:
                bar.update(100)
        return result

    def simulate(self, parameters: Mapping[str, Any], inputs: Mapping[str, Any], dt: float,
                 progress: str | None = None) -> dict[str, np.ndarray]:
        """Run with input signals, scalars broadcast to the longest signal (``progress``: a progress-bar label).

        Returns:
            every output at t = 0, dt, ..., n dt (shape (n + 1,)), sample 0 right after initialisation, and
            ``time`` [s].
        """
        sig = {k: np.asarray(inputs.get(k, INPUTS[k].start), dtype=float) for k in INPUTS}
        unknown = sorted(set(inputs) - set(INPUTS))
        if unknown:
            raise ValueError(f"unknown input(s) {unknown}; inputs: {list(INPUTS)}")
        n = max(v.size for v in sig.values())
        sig = {k: np.broadcast_to(v, (n,)) if v.size == 1 else v for k, v in sig.items()}
        res = self.run(sig, dt, parameters, OUTPUT_NAMES, include_initial=True, progress=progress)
        res["time"] = np.arange(n + 1) * dt
        return res

    def static(self, parameters: Mapping[str, Any], axle_z: float, speed: float = 0.0,
               road_height: float = 0.0) -> dict[str, float]:
        """The outputs of the static equilibrium (initial unknowns) for an axle height and speed.

        Consecutive calls with the same parameters stay in initialisation mode and only re-solve the
        equilibrium, as a load search needs.

        Raises:
            ValueError: the equilibrium cannot be computed (the message names the parameter or input).
        """
        key = tuple(sorted((k, str(v)) for k, v in parameters.items()))
        if self.state != "initialization" or getattr(self, "_static_key", None) != key:
            self.enter_initialisation(parameters)
            self._static_key = key
        self.set({"axle_x": 0.0, "axle_z": float(axle_z), "speed": float(speed), "road_height": float(road_height),
                  "drive_torque": 0.0})
        out = self.get(list(OUTPUT_NAMES))
        message = self.get(["error_message"])["error_message"]
        if message:
            self.reset()
            self._static_key = None
            raise ValueError(message)
        return out

    def axle_height_for_load(self, parameters: Mapping[str, Any], load: float, speed: float = 0.0) -> float:
        """Axle height [m] at which the static spindle force equals ``load`` [N] (:mod:`tire_fmu.models.statics`)."""
        return statics.axle_height_for_load(lambda z: self.static(parameters, z, speed)["Fz"], load,
                                            free_radius(parameters))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
