"""Run a built FMU through fmpy: the FMU runner (same calls as the Python runner).

:class:`FmuRunner` loads one FMI 2.0 co-simulation FMU (the TireRing tire, or any other, e.g. the QuarterCar
demo) through fmpy, captures its log messages and offers the calls of :class:`tire_fmu.simulation.runner.Runner`
plus the FMU-state calls.  The build cache and this process's reused runners are in
:mod:`tire_fmu.simulation.fmu_cache`.  Instances in several threads run in parallel: the FMU's compiled
kernels release the GIL (the Python around them holds it); :mod:`tire_fmu.simulation.executor` runs processes.
"""

from __future__ import annotations

import ctypes
from ctypes import byref
import shutil
import tempfile
import time as _time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..interface import STATUS_NAMES
from .runner import RunError, Runner

_STATUS = {**STATUS_NAMES, 5: "Pending"}


# ---- one FMU instance ------------------------------------------------------------------------------------------
@dataclass
class _Var:
    name: str
    vr: int
    type: str
    causality: str
    start: Any


class FmuRunner(Runner):
    """One FMI 2.0 co-simulation instance loaded through fmpy, with log-message capture.

    Args:
        fmu_path: path of the ``.fmu``.
        instance_name: FMI instance name.
        logging_on: instantiate with ``loggingOn`` (TireRing then forwards every message; without it only
            fmi2Error/fmi2Fatal ones, as QuarterCar on the same layer; pythonfmu FMUs forward messages only with it).
        fmi_call_logger: callable receiving one string per FMI call (fmpy's ``fmiCallLogger``).
        echo: print the FMU's log messages.
    """

    def __init__(self, fmu_path: str | Path, instance_name: str = "instance", logging_on: bool = True,
                 fmi_call_logger: Callable[[str], None] | None = None, echo: bool = False):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

        t_instantiate = _time.perf_counter()
        self.path = Path(fmu_path).resolve()
        self.md = read_model_description(str(self.path))
        self._unzip_dir = extract(str(self.path), unzipdir=tempfile.mkdtemp(prefix="tire_fmu_run_"))
        self.variables: dict[str, _Var] = {
            v.name: _Var(v.name, v.valueReference, v.type, v.causality, v.start) for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        self.echo = echo

        def log_message(_env, _instance, status, category, message):
            # a format string without arguments: TireRing doubles every '%' (fmpy's logger proxy, which would
            # format it, keeps one callback per process, so it cannot serve several runners)
            text = message.decode("utf-8", "replace").replace("%%", "%") if message else ""
            cat = category.decode("utf-8", "replace") if category else ""
            self.messages.append((int(status), cat, text))
            if self.echo:
                print(f"[{instance_name}] {_STATUS.get(status, status)} {cat}: {text}")

        self._callbacks = fmi2CallbackFunctions()  # kept alive: the FMU holds pointers into it
        self._callbacks.logger = fmi2CallbackLoggerTYPE(log_message)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self._unzip_dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance_name,
                             fmiCallLogger=fmi_call_logger)
        try:
            self.fmu.instantiate(callbacks=self._callbacks, loggingOn=logging_on)
        except Exception:
            # fmi2Instantiate returned NULL; the FMU logged why (e.g. a host without scipy, a wrong GUID)
            try:
                self.fmu.freeLibrary()
            except Exception:
                pass
            shutil.rmtree(self._unzip_dir, ignore_errors=True)
            self._closed = True
            raise RunError("fmi2Instantiate", 3, None, self.messages) from None
        self.time: float | None = None
        self.state = "instantiated"  # instantiated | initialization | stepping | terminated
        self.fatal = False  # an FMI call returned fmi2Fatal: the instance cannot be used any more
        self._closed = False
        # reading the description, extraction, loading the binary and fmi2Instantiate (the bootstrap's imports)
        self.instantiated_at = _time.perf_counter()
        self.instantiate_s = self.instantiated_at - t_instantiate

    def input_names(self) -> list[str]:
        return [v.name for v in self.variables.values() if v.causality == "input"]

    # ---- helpers ----
    def var(self, name: str) -> _Var:
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"{self.md.modelName} has no variable {name!r}; known: {sorted(self.variables)}") from None

    def _call(self, function: str, fn: Callable, *args, time: float | None = None):
        from fmpy.fmi1 import FMICallException

        try:
            return fn(*args)
        except FMICallException as exc:
            if int(exc.status) >= 4:
                self.fatal = True
            raise RunError(function, int(exc.status), time, self.messages) from None

    def c_function(self, function: str) -> Callable[..., int]:
        """The FMU's own C function ``function`` (e.g. ``"fmi2DoStep"``) for a master's hot loop: a call returns the
        fmi2Status, which the caller hands to :meth:`check`, and takes ctypes instances of the FMI types only
        (``c_void_p`` component, ``c_double``, ``c_size_t``, ``c_int``, arrays or ``c_void_p`` addresses): no
        argument conversion (ctypes' argtypes), no fmpy wrapper (FMU2Slave's method, ``_FMU._call``: an optional
        call log, then the status check).  Measured on a cached fmi2GetReal, 0.33 us a call against 0.77 us through
        fmpy's ctypes function and ~1.5 us through :meth:`_call` (issue 23).  With an ``fmi_call_logger`` the
        wrapper is kept, so every call is still logged."""
        from fmpy.fmi1 import FMICallException

        if self.fmu.fmiCallLogger is None:
            # the shared library's function (fmpy's ``dll``, a ctypes CDLL), its address under a prototype without
            # argtypes (fmpy sets argtypes on the library's own function object: that one converts every argument)
            address = ctypes.cast(getattr(self.fmu.dll, function), ctypes.c_void_p).value
            return ctypes.CFUNCTYPE(ctypes.c_int)(address)

        def logged(*args):
            try:
                return self.fmu._call(function, *args)
            except FMICallException as exc:
                return int(exc.status)
        return logged

    def check(self, function: str, status: int, time: float | None = None) -> None:
        """Raise :class:`RunError` (the FMU's last message) for a status worse than fmi2Warning, as fmpy's check
        and :meth:`_call` do; fmi2Fatal marks the instance unusable."""
        if status > 1:
            if status >= 4:
                self.fatal = True
            raise RunError(function, int(status), time, self.messages)

    def set(self, values: Mapping[str, Any]) -> None:
        """Set variables by name (type from the model description; String, Integer, Boolean or Real)."""
        groups: dict[str, tuple[list[int], list[Any]]] = {}
        for name, value in values.items():
            v = self.var(name)
            groups.setdefault(v.type, ([], []))
            groups[v.type][0].append(v.vr)
            groups[v.type][1].append(value)
        for typ, (vrs, vals) in groups.items():
            if typ == "Real":
                self._call("fmi2SetReal", self.fmu.setReal, vrs, [float(x) for x in vals])
            elif typ in ("Integer", "Enumeration"):
                self._call("fmi2SetInteger", self.fmu.setInteger, vrs, [int(x) for x in vals])
            elif typ == "Boolean":
                self._call("fmi2SetBoolean", self.fmu.setBoolean, vrs, [bool(x) for x in vals])
            elif typ == "String":
                self._call("fmi2SetString", self.fmu.setString, vrs, [str(x) for x in vals])
            else:  # pragma: no cover
                raise TypeError(f"cannot set variable of type {typ}")

    def get(self, names: Sequence[str]) -> dict[str, Any]:
        """Read variables by name."""
        out: dict[str, Any] = {}
        by_type: dict[str, list[_Var]] = {}
        for name in names:
            v = self.var(name)
            by_type.setdefault(v.type, []).append(v)
        getters = {"Real": ("fmi2GetReal", self.fmu.getReal), "Integer": ("fmi2GetInteger", self.fmu.getInteger),
                   "Enumeration": ("fmi2GetInteger", self.fmu.getInteger),
                   "Boolean": ("fmi2GetBoolean", self.fmu.getBoolean), "String": ("fmi2GetString", self.fmu.getString)}
        for typ, vs in by_type.items():
            fname, fn = getters[typ]
            values = self._call(fname, fn, [v.vr for v in vs])
            for v, val in zip(vs, values):
                out[v.name] = val.decode("utf-8") if isinstance(val, bytes) else val
        return {name: out[name] for name in names}

    # ---- life cycle ----
    def _setup_and_enter(self, start_time: float) -> None:
        self._call("fmi2SetupExperiment", self.fmu.setupExperiment, None, start_time, None)
        self._call("fmi2EnterInitializationMode", self.fmu.enterInitializationMode)
        self.time = start_time

    def exit_initialisation(self) -> None:
        self._call("fmi2ExitInitializationMode", self.fmu.exitInitializationMode)
        self.state = "stepping"

    def step(self, dt: float, inputs: Mapping[str, float] | None = None) -> None:
        """Set inputs (if any) and advance one communication step of ``dt`` [s]."""
        if inputs:
            self.set(inputs)
        self._call("fmi2DoStep", self.fmu.doStep, self.time, dt, True, time=self.time)
        self.time += dt

    def reset(self) -> None:
        self._call("fmi2Reset", self.fmu.reset)
        self.state = "instantiated"
        self.time = None

    def wants_to_terminate(self) -> bool | None:
        """``fmi2GetBooleanStatus(fmi2Terminated)``: True if the slave cannot continue (None: not available)."""
        from fmpy.fmi2 import fmi2Boolean, fmi2Terminated

        value = fmi2Boolean()
        try:
            self.fmu.fmi2GetBooleanStatus(self.fmu.component, fmi2Terminated, byref(value))
        except Exception:  # fmpy raises for a status worse than Warning
            return None
        return bool(value.value)

    def get_state(self):
        return self._call("fmi2GetFMUstate", self.fmu.getFMUstate)

    def set_state(self, state, time: float | None = None) -> None:
        self._call("fmi2SetFMUstate", self.fmu.setFMUstate, state)
        if time is not None:
            self.time = time

    def free_state(self, state) -> None:
        self._call("fmi2FreeFMUstate", self.fmu.freeFMUstate, state)

    def serialize_state(self, state) -> bytes:
        return bytes(self._call("fmi2SerializeFMUstate", self.fmu.serializeFMUstate, state))

    def deserialize_state(self, data: bytes):
        return self._call("fmi2DeSerializeFMUstate", self.fmu.deSerializeFMUstate, bytes(data))

    def close(self) -> None:
        """Terminate (if stepping), free the instance and delete the extracted files."""
        if self._closed:
            return
        self._closed = True
        try:
            if self.state == "stepping":
                self.fmu.terminate()
        except Exception:
            pass
        try:
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self._unzip_dir, ignore_errors=True)

    # ---- fast stepping loop (ctypes arrays, no per-step Python dicts) ----
    def _step_loop(self, names, data, dt, outputs, start_time, bar=None):
        out_vars = [self.var(name) for name in outputs]
        if any(v.type != "Real" for v in out_vars):
            raise ValueError("run() reads Real outputs only")
        from fmpy.fmi1 import FMICallException
        from fmpy.fmi2 import fmi2Real, fmi2True, fmi2ValueReference

        n = data.shape[1]
        vr_in = (fmi2ValueReference * len(names))(*[self.var(nm).vr for nm in names])
        val_in = (fmi2Real * max(len(names), 1))()
        vr_out = (fmi2ValueReference * len(out_vars))(*[v.vr for v in out_vars])
        val_out = (fmi2Real * max(len(out_vars), 1))()
        in_view = np.ctypeslib.as_array(val_in)
        out_view = np.ctypeslib.as_array(val_out)
        result = np.empty((len(out_vars), n))
        comp = self.fmu.component
        set_real, do_step, get_real = self.fmu.fmi2SetReal, self.fmu.fmi2DoStep, self.fmu.fmi2GetReal
        t = start_time
        try:
            for k in range(n):
                t = start_time + k * dt
                if names:
                    in_view[: len(names)] = data[:, k]
                    set_real(comp, vr_in, len(names), val_in)
                do_step(comp, t, dt, fmi2True)
                if out_vars:
                    get_real(comp, vr_out, len(out_vars), val_out)
                    result[:, k] = out_view[: len(out_vars)]
                if bar is not None and k % 100 == 99:
                    bar.update(100)
        except FMICallException as exc:
            if int(exc.status) >= 4:
                self.fatal = True
            raise RunError("fmi2DoStep" if "DoStep" in str(exc) else str(exc).split()[0], int(exc.status), t,
                           self.messages) from None
        self.time = start_time + n * dt
        return result
