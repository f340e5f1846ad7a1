"""The full vehicle (issue 23): the Vehicle body FMU on four TireRing FMUs, as an SSP 1.0 package, and three masters.

The system (:func:`vehicle_system`): components ``body`` (``Vehicle.fmu``) and ``tire_fl``, ``tire_fr``,
``tire_rl``, ``tire_rr`` (four instances of ``TireRing.fmu``, spin_mode 'speed': the body integrates the wheel
spin). Connections per wheel w: body ``axle_x_w``, ``axle_y_w``, ``axle_z_w``, ``speed_w``, ``lateral_velocity_w``,
``camber_w``, ``yaw_rate_w``, ``heading_w``, ``spin_speed_w`` -> the tire's inputs of the same name; the tire's ``Fx``, ``Fy``,
``Fz``, ``Mx``, ``My``, ``Mz`` -> body ``Fx_w`` ... ``Mz_w``. Every tire gets the same ``road_profile``: the world
road, sampled by each tire at its own world x, y (README, "World road").

Static start: the body's static corner loads are closed-form (:func:`fmu_build.vehicle_model.static_loads`); the
wheel-centre heights that carry them (``axle_z0_front``/``rear``) are found on a tire FMU's static equilibrium in
initialisation mode (:func:`tire_fmu.simulation.cosim.static_axle_height`) when the package is written, and the
wheels' free-rolling spin there gives the body's ``rolling_radius`` = speed / omega; so every master starts the
coupled system in its equilibrium without iterating.

Masters (:func:`run_package`): ``"project"``, this module's fixed-step master over fmpy's FMU2Slave (``jacobi``:
every FMU steps [t_k, t_k + h] on the outputs of t_k, one step of delay each way, as libcosim's and Ecos's fixed-step
algorithms; ``gauss_seidel``: in document order, body first, so the tires see the body's outputs of t_k + h);
``"libcosim"`` (libcosimpy's SSP loader, fixed step); ``"ecospy"`` (Ecos's SSP loader, fixed step).
"""

from __future__ import annotations

import ctypes
import threading
import time
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .ssp import PARAMETER_SET, Component, System, read_package, write_package

WHEELS = ("fl", "fr", "rl", "rr")
BODY_TO_TIRE = ("axle_x", "axle_y", "axle_z", "speed", "lateral_velocity", "camber", "yaw_rate", "heading")
TIRE_TO_BODY = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: the spin exchange: the tires integrate the spin (body parameter spin_in_body = 0, tire spin_mode 'torque') or the
#: body does (1, 'speed'); (body output -> tire input, tire output -> body input)
SPIN_LINKS = {"torque": (("wheel_torque", "drive_torque"), ("omega", "omega")),
              "speed": (("spin_speed", "spin_speed"), ("My", "My"))}
MASTERS = ("project", "libcosim", "ecospy")
#: the project master's Jacobi step threads by default: 1 (sequential).  Measured on the shared 2-core machine, the
#: rough-road vehicle at 180 nodes, 3 s: 2 threads gave a real-time factor of 0.90 / 0.93 against 0.64 / 0.55
#: sequential (process CPU time 1.27 / 1.31 against 1.05 / 0.65 per simulated second): the tires' GIL-held parts
#: (the FMI and Python layers around the compiled step, and the body's Python step) serialise, and the hand-overs
#: cost more than the parallel kernels gain (README "A vehicle in 5 minutes"); with the master's calls prebuilt
#: (README "The vehicle's budget") 2 threads still took 1.18x the sequential time (6 interleaved pairs of 3 s runs)
DEFAULT_STEP_THREADS = 1
COUPLINGS = ("jacobi", "gauss_seidel")


def body_defaults() -> dict[str, float]:
    """The Vehicle FMU's parameter start values (the C-segment car of ``fmu_build/vehicle_model.py``)."""
    from fmu_build.vehicle_model import PARAMETERS

    return {name: spec[1] for name, spec in PARAMETERS.items()}


def static_start(body: Mapping[str, float], tire: Mapping[str, Any], tire_fmu: str | Path) -> dict[str, float]:
    """``axle_z0_front``, ``axle_z0_rear``, ``rolling_radius`` (and ``tread_lever``) [m]: the tire's static
    equilibrium under the body's static corner loads at ``initial_speed`` (module docstring), on a flat road. With
    the speed driver on, the front (driven) wheels are searched again under the cruise torque the body starts with
    (``VehicleModel._cruise_torque``: drag plus the free-rolling resistance), which changes their F_z at a given
    height by ~2 N: the cruise torque of a steady sum F_x = drag, on the tread force's lever arm measured from the
    tire (``tread_lever``, F_x = T / lever + F_x,free; the body's initialisation uses it, not speed / omega, which
    is the brush slip's R_e(F_z))."""
    from fmu_build.vehicle_model import static_loads

    from .fmu_runner import FmuRunner

    full = {**body_defaults(), **body}
    loads = static_loads(full)[1]
    speed = float(full["initial_speed"])
    flat = {k: v for k, v in tire.items() if k not in ("road_profile", "spin_mode")}
    runner = FmuRunner(tire_fmu, instance_name="statics")
    try:
        front = _static_point(runner, flat, float(loads[0]), speed, 0.0)
        rear = _static_point(runner, flat, float(loads[2]), speed, 0.0)
        radius = speed / front["omega"] if speed > 0 and front["omega"] > 0 else full["rolling_radius"]
        out = {}
        if full["driver_speed"] > 0 and full["spin_in_body"] < 0.5:
            drag = 0.5 * full["air_density"] * full["cd_area"] * speed ** 2
            demand = drag - 2 * front["Fx"] - 2 * rear["Fx"]              # My = 0 at zero torque
            probe = _static_point(runner, flat, float(loads[0]), speed, demand * radius / 2)
            lever = demand * radius / 2 / (probe["Fx"] - front["Fx"])      # F_x = T / lever + F_x,free
            front = _static_point(runner, flat, float(loads[0]), speed, demand * lever / 2)
            out["tread_lever"] = lever
    finally:
        runner.close()
    return {"axle_z0_front": front["axle_z"], "axle_z0_rear": rear["axle_z"], "rolling_radius": radius, **out}


def _static_point(runner, tire: Mapping[str, Any], load: float, speed: float, torque: float) -> dict[str, float]:
    """The axle height carrying ``load`` [N] at ``speed`` [m/s] under ``drive_torque`` [N.m] and the tire's Fx, omega
    there (the runner's static equilibrium in initialisation mode)."""
    from ..models import statics
    from .runner import free_radius

    runner.enter_initialisation(tire)
    inputs = {"speed": speed, "axle_x": 0.0, "road_height": 0.0, "drive_torque": torque}

    def fz(z):
        runner.set({**inputs, "axle_z": z})
        return runner.get(["Fz"])["Fz"]

    z = statics.axle_height_for_load(fz, load, free_radius(tire))
    runner.set({**inputs, "axle_z": z})
    return {"axle_z": z, **runner.get(["Fx", "omega"])}


def vehicle_system(body: Mapping[str, float], tire: Mapping[str, Any], stop_time: float,
                   name: str = "vehicle", step_size: float | None = None, worker_threads: int = 0) -> System:
    """The SSP system of the body and four tires (module docstring) with the given parameter bindings; with
    ``step_size`` [s] its default experiment carries libcosim's fixed-step algorithm at that step with
    ``worker_threads`` threads (0: the FMUs stepped in the master's thread; :mod:`.ssp`'s module docstring)."""
    from fmu_build.vehicle_model import INPUTS, OUTPUTS

    spin = "speed" if body.get("spin_in_body", 0.0) > 0.5 else "torque"
    (b_out, t_in), (t_out, b_in) = SPIN_LINKS[spin]
    body_con = {**{n: "input" for n in INPUTS}, **{n: "output" for n in OUTPUTS}, **{n: "parameter" for n in body}}
    comps = [Component("body", "resources/Vehicle.fmu", dict(body), body_con)]
    tire_con = {**{n: "input" for n in BODY_TO_TIRE + (t_in,)}, **{n: "output" for n in TIRE_TO_BODY + (t_out,)},
                **{n: "parameter" for n in tire}}
    connections = []
    for w in WHEELS:
        comps.append(Component(f"tire_{w}", "resources/TireRing.fmu", {**tire, "spin_mode": spin},
                               {**tire_con, "spin_mode": "parameter"}))
        connections += [("body", f"{n}_{w}", f"tire_{w}", n) for n in BODY_TO_TIRE]
        connections += [(f"tire_{w}", n, "body", f"{n}_{w}") for n in TIRE_TO_BODY]
        connections += [("body", f"{b_out}_{w}", f"tire_{w}", t_in)]
        if t_out != "My":
            connections += [(f"tire_{w}", t_out, "body", f"{b_in}_{w}")]
    return System(name, comps, connections, 0.0, float(stop_time), step_size=step_size, worker_threads=worker_threads)


def write_vehicle_package(folder: str | Path, body: Mapping[str, float], tire: Mapping[str, Any], stop_time: float,
                          tire_fmu: str | Path | None = None, body_fmu: str | Path | None = None,
                          step_size: float | None = None, worker_threads: int = 0) -> Path:
    """Write the SSP package (folder + ``.ssp``) of the vehicle with its static start; returns the ``.ssd`` path.

    Args:
        folder: package folder (replaced).
        body: Vehicle parameters that differ from the FMU's start values (driver, speed, ...).
        tire: TireRing parameters (``parameter_set``, ``road_profile``, ...) of all four tires.
        stop_time: the default experiment's stop time [s].
        tire_fmu, body_fmu: FMU paths (default: the cached builds of the current sources).
        step_size: the communication step [s] of the default experiment's fixed-step algorithm (libcosim's
            annotation, :func:`vehicle_system`) and its worker threads; None: none written.
    """
    from .fmu_cache import ensure_fmu

    tire_fmu = Path(tire_fmu) if tire_fmu else ensure_fmu("TireRing")
    body_fmu = Path(body_fmu) if body_fmu else ensure_fmu("Vehicle")
    full_body = {**dict(body), **static_start(body, tire, tire_fmu)}
    files = {"Vehicle.fmu": body_fmu, "TireRing.fmu": tire_fmu}
    tire = dict(tire)
    road = str(tire.get("road_profile", ""))
    for kind in ("grid:path=", "csv:path="):
        if road.startswith(kind):        # the road file travels in the package (its absolute path: the tire opens
            src = Path(road[len(kind):].split(",")[0])   # it relative to the master's working folder otherwise)
            files[src.name] = src
            tire["road_profile"] = road.replace(str(src), str((Path(folder) / "resources" / src.name).resolve()))
    system = vehicle_system(full_body, tire, stop_time, name=Path(folder).name, step_size=step_size,
                            worker_threads=worker_threads)
    return write_package(folder, system, files)


# ---- the project's master -------------------------------------------------------------------------------------
class ProjectMaster:
    """Fixed-step master over fmpy's FMU2Slave (through :class:`~tire_fmu.simulation.fmu_runner.FmuRunner`) for an
    SSP system of Real connections (module docstring for the coupling schemes)."""

    def __init__(self, package: str | Path, coupling: str = "jacobi", threads: int | None = None):
        from .fmu_runner import FmuRunner

        if coupling not in COUPLINGS:
            raise ValueError(f"coupling = {coupling!r} must be one of {COUPLINGS}")
        if threads is None:
            threads = DEFAULT_STEP_THREADS
        if not (isinstance(threads, int) and 1 <= threads <= 64):
            raise ValueError(f"threads = {threads!r} must be an integer in [1, 64]")
        self.system = read_package(package)
        self.coupling = coupling
        t0 = time.perf_counter()
        self.runners = {c.name: FmuRunner(self.system.root / c.source, instance_name=c.name)
                        for c in self.system.components}
        self.instantiate_s = time.perf_counter() - t0
        self.order = [c.name for c in self.system.components]
        # per destination: [(source, [source value references], [destination value references])]
        self.links: dict[str, list[tuple[str, list[int], list[int]]]] = {n: [] for n in self.order}
        grouped: dict[tuple[str, str], tuple[list[int], list[int]]] = {}
        for a, ac, b, bc in self.system.connections:
            src, dst = grouped.setdefault((a, b), ([], []))
            src.append(self.runners[a].var(ac).vr)
            dst.append(self.runners[b].var(bc).vr)
        for (a, b), (src, dst) in grouped.items():
            self.links[b].append((a, src, dst))
        # the exchange through value-reference arrays and buffers built once (fmpy's getReal / setReal build both at
        # every call), every source read once and every destination set once per exchange (the body's 28 tire
        # loads in one call, not four): _Exchange
        self._exchange_plan = _Exchange(self.runners, self.links)
        # Jacobi: the FMUs' steps of one communication point are independent, so ``threads`` groups of them step in
        # parallel (the tires release the GIL in their compiled step); Gauss-Seidel is sequential by definition
        self.groups = step_groups(self.order, threads if coupling == "jacobi" else 1)
        self._pool = _StepPool(self.runners, self.groups) if len(self.groups) > 1 else None

    def _exchange(self, names: Sequence[str]) -> None:
        _run_calls(self._exchange_plan.program(names))

    def initialise(self) -> float:
        """Parameters, initialisation mode, two passes of the exchange (outputs computed in initialisation mode
        reach every input), exit; returns its wall time [s]."""
        t0 = time.perf_counter()
        for comp in self.system.components:
            self.runners[comp.name].enter_initialisation(comp.parameters, self.system.start_time)
        for _ in range(2):
            self._exchange(self.order)
        for name in self.order:
            self.runners[name].exit_initialisation()
        self._exchange(self.order)
        return time.perf_counter() - t0

    def run(self, duration: float, dt: float, record: Sequence[str]) -> dict[str, np.ndarray]:
        """Step ``duration`` [s] at ``dt`` [s]; returns ``time`` and each recorded ``component.variable`` (n + 1,)
        with sample 0 after initialisation, and the wall times ``stepping_s``, ``initialise_s``, ``instantiate_s``."""
        n = int(round(duration / dt))
        initialise_s = self.initialise()
        rec_vr = {name: [] for name in self.order}
        for item in record:
            comp, var = item.split(".", 1)
            rec_vr[comp].append(self.runners[comp].var(var).vr)
        # the record: per component one fmi2GetReal into its part of one row buffer, copied into the data row
        row = (_REAL * max(len(record), 1))()
        reads, offset = [], 0
        for name, vrs in rec_vr.items():
            if vrs:
                reads.append(_real_call(self.runners[name], "fmi2GetReal", vrs, row, offset))
                offset += len(vrs)
        row_view = np.ctypeslib.as_array(row)[:len(record)]
        data = np.empty((n + 1, len(record)))
        _run_calls(reads)
        data[0] = row_view
        t0 = time.perf_counter()
        self._step_loop(n, dt, data, reads, row_view)
        stepping = time.perf_counter() - t0
        out = {item: data[:, i] for i, item in enumerate(record)}
        out.update(time=self.system.start_time + np.arange(n + 1) * dt, stepping_s=stepping,
                   initialise_s=initialise_s, instantiate_s=self.instantiate_s)
        return out

    def _step_loop(self, n: int, dt: float, data: np.ndarray, reads: list, row_view: np.ndarray) -> None:
        """The ``n`` communication steps of :meth:`run`; row k + 1 of ``data`` gets the recorded values (``reads``
        into the buffer under ``row_view``) after step k.  Every FMI call is a prebuilt ctypes call (_run_calls)."""
        exchange = self._exchange_plan.program(self.order)
        steps = [_do_step_call(self.runners[name]) for name in self.order]
        per_name = [(self._exchange_plan.program([name]), [step]) for name, step in zip(self.order, steps)]
        start = self.system.start_time
        for k in range(n):
            t = start + k * dt
            if self._pool is not None:
                self._pool.step(t, dt)
                _run_calls(exchange)
            elif self.coupling == "jacobi":
                _do_steps(steps, t, dt)
                _run_calls(exchange)
            else:
                for calls, step in per_name:
                    _run_calls(calls)
                    _do_steps(step, t, dt)
            _run_calls(reads)
            data[k + 1] = row_view

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None
        for runner in self.runners.values():
            runner.close()


_REAL = ctypes.c_double          # fmi2Real
_VR = ctypes.c_uint              # fmi2ValueReference


def _real_call(runner, function: str, vrs: Sequence[int], buf, offset: int) -> tuple:
    """One prebuilt fmi2GetReal / fmi2SetReal (``function``) of the value references ``vrs`` of one FMU, on the
    values at ``offset`` in the ctypes fmi2Real array ``buf`` (kept alive by the call): the FMU's C function
    (FmuRunner.c_function) and its ctypes arguments, for :func:`_run_calls` (fmpy's getReal / setReal build their
    arrays at every call and convert every argument)."""
    address = ctypes.c_void_p(ctypes.addressof(buf) + offset * ctypes.sizeof(_REAL))
    args = (ctypes.c_void_p(runner.fmu.component), (_VR * len(vrs))(*vrs), ctypes.c_size_t(len(vrs)), address)
    return runner.c_function(function), args, runner, function, None, buf


def _run_calls(calls: Sequence[tuple]) -> None:
    """Make prebuilt FMI calls (:func:`_real_call`) in order; a call's ``gather`` (source view, indices, destination
    view), if any, is copied first (np.take: the values, not converted).  A status worse than fmi2Warning raises the
    runner's RunError with the FMU's last message, as FmuRunner._call."""
    for fn, args, runner, function, gather, _buf in calls:
        if gather is not None:
            np.take(gather[0], gather[1], out=gather[2])
        status = fn(*args)
        if status > 1:
            runner.check(function, status)


def _do_step_call(runner) -> tuple:
    """fmi2DoStep of one FMU as (C function, component, t, dt, noSetFMUStatePriorToCurrentPoint = fmi2True, runner),
    the arguments ctypes instances, for :func:`_do_steps`."""
    return (runner.c_function("fmi2DoStep"), ctypes.c_void_p(runner.fmu.component), ctypes.c_double(),
            ctypes.c_double(), ctypes.c_int(1), runner)


def _do_steps(steps: Sequence[tuple], t: float, dt: float) -> None:
    """fmi2DoStep(t [s], dt [s]) of each of ``steps`` (:func:`_do_step_call`) in order; a status worse than
    fmi2Warning raises the runner's RunError (time t).  An FMU's step is always made from the same thread."""
    for fn, comp, t_arg, dt_arg, no_set, runner in steps:
        t_arg.value, dt_arg.value = t, dt
        status = fn(comp, t_arg, dt_arg, no_set)
        if status > 1:
            runner.check("fmi2DoStep", status, t)


class _Exchange:
    """The Real connections of a system as fixed fmi2GetReal / fmi2SetReal calls: per source FMU one read of every
    output any destination takes, into its part of one buffer of all sources' values; per destination one write of
    all its connected inputs, straight from that buffer where they lie there in a contiguous run in input order
    (the vehicle's every link), else gathered into its own buffer; the values are copied, not converted (the
    sequential link-by-link exchange's values, bit for bit).  A failed call raises the runner's RunError."""

    def __init__(self, runners: Mapping[str, Any], links: Mapping[str, list[tuple[str, list[int], list[int]]]]):
        outputs: dict[str, list[int]] = {}
        for dst_links in links.values():
            for src, svr, _dvr in dst_links:
                known = outputs.setdefault(src, [])
                known.extend(vr for vr in svr if vr not in known)
        size = sum(len(vrs) for vrs in outputs.values())
        self.values = (_REAL * max(size, 1))()
        view = np.ctypeslib.as_array(self.values)
        self.reads, offset, pos = {}, {}, 0
        for src, vrs in outputs.items():
            offset[src] = pos
            self.reads[src] = _real_call(runners[src], "fmi2GetReal", vrs, self.values, pos)
            pos += len(vrs)
        self.writes, self.sources = {}, {}
        for dst, dst_links in links.items():
            dvrs = [vr for _src, _svr, dvr in dst_links for vr in dvr]
            if not dvrs:
                continue
            idx = np.array([offset[src] + outputs[src].index(vr) for src, svr, _dvr in dst_links for vr in svr])
            if np.all(np.diff(idx) == 1):
                self.writes[dst] = _real_call(runners[dst], "fmi2SetReal", dvrs, self.values, int(idx[0]))
            else:
                buf = (_REAL * len(dvrs))()
                fn, args, runner, function, _gather, _buf = _real_call(runners[dst], "fmi2SetReal", dvrs, buf, 0)
                self.writes[dst] = (fn, args, runner, function, (view, idx, np.ctypeslib.as_array(buf)), buf)
            self.sources[dst] = sorted({src for src, _svr, _dvr in dst_links})
        self._programs: dict[tuple[str, ...], list[tuple]] = {}

    def program(self, names: Sequence[str]) -> list[tuple]:
        """The calls (for :func:`_run_calls`) that update the inputs of the components ``names``, in that order,
        from their sources' present outputs: a source is read when a destination first needs it and again after it
        was itself set (in initialisation mode a component's outputs follow its inputs), so each destination sees
        what a read just before its write would give, as link by link.  Built once per ``names``."""
        key = tuple(names)
        if key not in self._programs:
            calls, fresh = [], set()
            for name in names:
                if name not in self.writes:
                    continue
                for src in self.sources[name]:
                    if src not in fresh:
                        calls.append(self.reads[src])
                        fresh.add(src)
                calls.append(self.writes[name])
                fresh.discard(name)
            self._programs[key] = calls
        return self._programs[key]


def step_groups(order: Sequence[str], threads: int) -> list[list[str]]:
    """The components in ``threads`` groups stepped in parallel, dealt round-robin in document order (the vehicle's
    body first, then its four tires: the body and two tires in the first group, which the calling thread steps, two
    tires in the second).  Fewer components than threads: one group each."""
    groups: list[list[str]] = [[] for _ in range(max(1, min(threads, len(order))))]
    for k, name in enumerate(order):
        groups[k % len(groups)].append(name)
    return groups


class _StepPool:
    """Worker threads for :class:`ProjectMaster`'s Jacobi step: worker k steps group k + 1 at every communication
    point while the calling thread steps group 0; a barrier starts and one ends each step.  Each FMU instance is
    always stepped from the same thread; its other calls (the exchange) come from the calling thread between steps,
    never at the same time (FMI 2.0 allows an instance's calls from different threads when not concurrent).  The
    results are those of the sequential loop, bit for bit: a Jacobi step of one FMU reads only its own inputs."""

    def __init__(self, runners: Mapping[str, Any], groups: list[list[str]]):
        self.runners, self.groups = runners, groups
        self._steps = [[_do_step_call(runners[name]) for name in group] for group in groups]
        self._start = threading.Barrier(len(groups))
        self._end = threading.Barrier(len(groups))
        self._t = self._dt = 0.0
        self._stop = False
        self._errors: list[tuple[int, BaseException]] = []
        self._threads = [threading.Thread(target=self._work, args=(k,), daemon=True, name=f"tire-fmu step {k}")
                         for k in range(1, len(groups))]
        for th in self._threads:
            th.start()

    def _step_group(self, k: int) -> None:
        t, dt = self._t, self._dt
        try:
            _do_steps(self._steps[k], t, dt)
        except BaseException as exc:          # reported by step() in the calling thread
            self._errors.append((k, exc))

    def _work(self, k: int) -> None:
        try:
            while True:
                self._start.wait()
                if self._stop:
                    return
                self._step_group(k)
                self._end.wait()
        except threading.BrokenBarrierError:
            return                            # close() aborted the barriers (the caller stopped)

    def step(self, t: float, dt: float) -> None:
        """Step every group over [t, t + dt]; raises the first group's error (in group order) if any failed."""
        self._t, self._dt = t, dt
        try:
            self._start.wait()
            self._step_group(0)
            self._end.wait()
        except BaseException:
            self.close()                      # an interrupt in the caller: no worker is left waiting
            raise
        if self._errors:
            errors, self._errors = sorted(self._errors, key=lambda e: e[0]), []
            raise errors[0][1]

    def close(self) -> None:
        """Stop the workers: they leave their barrier wait at once (the barriers are aborted) and are joined."""
        self._stop = True
        self._start.abort()
        self._end.abort()
        for th in self._threads:
            th.join(timeout=5.0)


def _record_order(record: Sequence[str], order: Sequence[str]) -> list[str]:
    """``record`` sorted by component in ``order`` (the project master reads component by component)."""
    return sorted(record, key=lambda item: (order.index(item.split(".", 1)[0]), record.index(item)))


def run_package(package: str | Path, duration: float, dt: float, record: Sequence[str], master: str = "project",
                coupling: str = "jacobi", threads: int | None = None) -> dict[str, Any]:
    """Run an SSP package in one of :data:`MASTERS`; returns the recorded signals (``component.variable`` ->
    (n + 1,), sample 0 after initialisation), ``time`` and ``stepping_s`` (wall time of the stepping) [s].
    ``threads``: the project master's Jacobi step threads (default :data:`DEFAULT_STEP_THREADS`; 1: sequential)."""
    if master == "project":
        pm = ProjectMaster(package, coupling, threads)
        try:
            return pm.run(duration, dt, _record_order(record, pm.order))
        finally:
            pm.close()
    if coupling != "jacobi":
        raise ValueError(f"master {master!r} runs its own fixed-step (Jacobi) algorithm, not {coupling!r}")
    if master == "libcosim":
        return _run_libcosim(package, duration, dt, record)
    if master == "ecospy":
        return _run_ecospy(package, duration, dt, record)
    raise ValueError(f"master = {master!r} must be one of {MASTERS}")


def _vr_table(package: str | Path) -> dict[str, dict[str, int]]:
    from fmpy import read_model_description

    system = read_package(package)
    return {c.name: {v.name: v.valueReference for v in read_model_description(
        str(system.root / c.source)).modelVariables} for c in system.components}


def _run_libcosim(package, duration: float, dt: float, record: Sequence[str]) -> dict[str, Any]:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    system = read_package(package)
    ssd_dir = str(system.root)
    vrs = _vr_table(package)
    if system.step_size is not None and abs(system.step_size - dt) <= 1e-12 * dt:
        # the package's own algorithm (its annotation: libcosim's fixed step, the FMUs in this thread, .ssp)
        ex = CosimExecution.from_ssp_file(ssd_dir)
    else:
        # libcosim's default fixed-step algorithm at dt (its worker threads: hardware_concurrency - 1)
        ex = CosimExecution.from_ssp_file(ssd_dir, step_size=int(round(dt * 1e9)))
    n = int(round(duration / dt))
    obs = CosimObserver.create_time_series(buffer_size=n + 10)
    ex.add_observer(obs)
    index = {}
    for item in record:
        comp, var = item.split(".", 1)
        index[item] = (ex.slave_index_from_instance_name(comp), vrs[comp][var])
        obs.start_time_series(*index[item], CosimVariableType.REAL)
    t0 = time.perf_counter()
    ok = ex.step(1)                                            # initialisation + the first step
    t1 = time.perf_counter()
    ok = ok and ex.simulate_until(int(round(duration * 1e9)))
    t2 = time.perf_counter()
    # the stepping's wall time, as the other masters': libcosim initialises the FMUs in its first step, so that
    # step's time is the initialisation's, and the stepping is the other n - 1 steps' time scaled to n
    stepping = (t2 - t1) * n / (n - 1) if n > 1 else t2 - t0
    if not ok:
        raise RuntimeError(f"libcosim stopped before t = {duration} s (see its log)")
    out: dict[str, Any] = {}
    for item in record:
        # libcosimpy 0.0.6 trims its sample arrays by the count of step numbers equal to 0, so a read from step 0
        # always loses its last sample: read steps 0 .. n - 1, then step n alone
        times, _steps, values = obs.time_series_real_samples(*index[item], from_step=0, sample_count=n + 1)
        last_t, _s, last = obs.time_series_real_samples(*index[item], from_step=n, sample_count=1)
        out[item] = np.asarray(list(values) + list(last), dtype=float)
        out["time"] = np.asarray(list(times) + list(last_t), dtype=float) * 1e-9
    out["stepping_s"] = stepping
    out["initialise_s"] = t1 - t0
    return out


def _run_ecospy(package, duration: float, dt: float, record: Sequence[str]) -> dict[str, Any]:
    from ecospy import EcosSimulation

    ssd_dir = str(read_package(package).root)
    n = int(round(duration / dt))
    out: dict[str, Any] = {item: np.empty(n + 1) for item in record}
    keys = {item: item.replace(".", "::", 1) for item in record}
    with EcosSimulation(ssp_path=ssd_dir, step_size=dt) as sim:
        sim.init(parameter_set=PARAMETER_SET)
        for item in record:
            out[item][0] = sim.get_real(keys[item])
        t0 = time.perf_counter()
        for k in range(n):
            sim.step()
            for item in record:
                out[item][k + 1] = sim.get_real(keys[item])
        out["stepping_s"] = time.perf_counter() - t0
        sim.terminate()
    out["time"] = np.arange(n + 1) * dt
    return out
