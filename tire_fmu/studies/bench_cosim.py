"""Benchmarks of four TireRing FMUs as a vehicle's tires (issue 23, item 4: speed), for ``tire-fmu bench``.

The case: each tire on the rough road (:data:`~tire_fmu.studies.bench.ROUGH_ROAD`, 4 mm RMS), at 60 km/h
(:data:`SPEED`) and the axle height of a 4000 N static load, 1 ms communication steps, inputs held (a vehicle
body is not part of it: the figures are the tires' share of the vehicle's step).

- :func:`master_figures`: one tire's step in libcosim (its last-value observer, which reads every variable after
  each step, as an integrator's observer does) against ecospy, each master in a fresh process, interleaved; goal
  <= 1.3 for the ratio.  The process's CPU time per step (all threads) is given beside the wall time, and the
  verdict is on CPU time: on the shared 2-core machine the wall time of one process measures its neighbours too;
- :func:`thread_figures`: four FMU instances (fmpy) stepped from four threads against one after the other, with
  the GIL-free control loops of :func:`~tire_fmu.studies.bench.control_scaling` measured just before (what the
  machine gives at that moment); goal >= 1.6;
- :func:`rtf_figures`: the full vehicle (the Vehicle FMU on four tires, the rough-road scenario) in libcosim and in
  the project's master: real-time factor (goal <= 0.5, stretch 0.25), with the thesis's 360-node tires beside and a
  one-tire step as the machine's control;
- :func:`master_overhead_figures`: the project master's own cost per step on the full vehicle (its stepping time
  minus the FMUs' call times of the C layer's profile); goal <= 30 us.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import threading
import time

from .bench import BENCHMARKS, OUTPUTS, ROUGH_LOAD, ROUGH_ROAD, BareMaster, Figure, control_scaling

#: the vehicle's speed of the benchmarks [m/s] (issue 23: the 4 mm random road at 60 km/h)
SPEED = 60.0 / 3.6
STEP = 1e-3                 # communication step [s]

#: one master stepping ``n`` tires in a fresh process: prints one JSON line (wall and CPU time of the steps)
MASTER_RUN = r"""
import json, sys, time
master, fmu, n, tires, road, speed, axle_z = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), \
    sys.argv[5], float(sys.argv[6]), float(sys.argv[7])
names = [f"tire{k}" for k in range(tires)]
if master == "ecospy":
    from ecospy import EcosSimulation, EcosSimulationStructure
    with EcosSimulationStructure() as ss:
        params = {}
        for name in names:
            ss.add_model(name, fmu)
            params.update({f"{name}::road_profile": road, f"{name}::axle_z": axle_z, f"{name}::speed": speed})
        ss.add_parameter_set("init", params)
        with EcosSimulation(structure=ss, step_size=1e-3) as sim:
            sim.init(parameter_set="init")
            sim.step(50)
            c0, t0 = time.process_time(), time.perf_counter()
            sim.step(n)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            sim.terminate()
else:
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.WARNING)
    vr = {v.name: v.valueReference for v in read_model_description(fmu).modelVariables}
    if master == "libcosim_ssp":
        # the tires in an SSP package whose algorithm annotation steps them in libcosim's own thread
        import shutil, tempfile
        from tire_fmu.simulation.ssp import Component, System, write_package
        tmp = tempfile.mkdtemp(prefix="tire_bench_ssp_")
        comps = [Component(name, "resources/TireRing.fmu", {"road_profile": road, "axle_z": axle_z, "speed": speed},
                           {"road_profile": "parameter", "axle_z": "input", "speed": "input"}) for name in names]
        ssd = write_package(tmp + "/pkg", System("tires", comps, [], 0.0, 1e3, step_size=1e-3, worker_threads=0),
                            {"TireRing.fmu": fmu}, zip_it=False)
        ex = CosimExecution.from_ssp_file(str(ssd.parent))
    else:
        ex = CosimExecution.from_step_size(step_size=1_000_000)
    ex.add_observer(CosimObserver.create_last_value())
    if master == "libcosim":
        for name in names:
            s = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name=name))
            ex.string_initial_value(s, vr["road_profile"], road)
            ex.real_initial_value(s, vr["axle_z"], axle_z)
            ex.real_initial_value(s, vr["speed"], speed)
    ex.step(50)
    c0, t0 = time.process_time(), time.perf_counter()
    ex.step(n)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
print("RESULT " + json.dumps({"wall_us": 1e6 * wall / n, "cpu_us": 1e6 * cpu / n}), flush=True)
"""


def axle_height(road: str = ROUGH_ROAD, load: float = ROUGH_LOAD, speed: float = SPEED) -> float:
    """The axle height [m] whose static equilibrium carries ``load`` [N] on ``road`` at ``speed`` [m/s]."""
    from ..simulation.python_runner import PythonRunner

    return PythonRunner().axle_height_for_load({"road_profile": road}, load, speed)


def _pinned(cpu: int | None):
    """A ``preexec_fn`` that pins the child process (and every thread it starts) to one processor (None: no): the
    ``cpu``-th of the processors this process may use (a container's cpuset need not start at 0)."""
    if cpu is None or not hasattr(os, "sched_setaffinity"):
        return None
    allowed = sorted(os.sched_getaffinity(0))
    target = allowed[cpu % len(allowed)]
    return lambda: os.sched_setaffinity(0, {target})


def run_master(master: str, fmu, n: int, tires: int, axle_z: float, road: str = ROUGH_ROAD,
               cpu: int | None = None) -> dict:
    """``{"wall_us", "cpu_us"}`` per communication step of ``tires`` tires in ``master`` ("ecospy" or "libcosim"),
    n steps after 50 of warm-up, in a fresh process (:data:`MASTER_RUN`), pinned to processor ``cpu`` if given."""
    proc = subprocess.run([sys.executable, "-c", MASTER_RUN, master, str(fmu), str(n), str(tires), road, repr(SPEED),
                           repr(axle_z)], capture_output=True, text=True, timeout=1800, preexec_fn=_pinned(cpu))
    lines = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")]
    if not lines:
        raise RuntimeError(f"{master} run failed (exit {proc.returncode}): {proc.stderr[-2000:]}")
    return json.loads(lines[-1][len("RESULT "):])


def master_figures(args=None) -> list[Figure]:
    """One tire's step in libcosim over ecospy (median of interleaved fresh-process pairs): libcosim in an SSP package
    whose algorithm steps the FMU in libcosim's own thread (what the project ships, :mod:`tire_fmu.simulation.ssp`)
    and, for reference, libcosim's default algorithm (its API; worker threads)."""
    from ..simulation.fmu_cache import ensure_fmu

    fmu, z = ensure_fmu(), axle_height()
    quick = getattr(args, "quick", False)
    n, repeat = (500, 2) if quick else (2000, 4)
    runs = {"ecospy": [], "libcosim_ssp": [], "libcosim": []}
    for _ in range(repeat):                                      # interleaved: all see the same load
        for master in runs:
            runs[master].append(run_master(master, fmu, n, 1, z))
    med = {m: {k: statistics.median(r[k] for r in rs) for k in ("wall_us", "cpu_us")} for m, rs in runs.items()}
    ratio = {(m, k): statistics.median(c[k] / e[k] for c, e in zip(runs[m], runs["ecospy"]))
             for m in ("libcosim_ssp", "libcosim") for k in ("wall_us", "cpu_us")}
    sec = (f"one TireRing step, rough road (4 mm RMS) at 60 km/h, 4000 N, 1 ms: libcosim (last-value observer) vs "
           f"ecospy, fresh processes, median of {repeat} interleaved runs of {n} steps "
           f"(1-min load average {os.getloadavg()[0]:.1f})")
    threads = max((os.cpu_count() or 1) - 1, 0)
    return [Figure("ecospy: wall time per step", med["ecospy"]["wall_us"], "us", section=sec),
            Figure("libcosim, the package's algorithm (0 worker threads): wall time per step",
                   med["libcosim_ssp"]["wall_us"], "us", section=sec),
            Figure(f"libcosim, its default algorithm ({threads} worker threads): wall time per step",
                   med["libcosim"]["wall_us"], "us", section=sec),
            Figure("libcosim (0 worker threads) / ecospy, wall time", ratio[("libcosim_ssp", "wall_us")], "x", 1.3,
                   section=sec),
            Figure("libcosim (0 worker threads) / ecospy, CPU time", ratio[("libcosim_ssp", "cpu_us")], "x",
                   section=sec),
            Figure(f"libcosim ({threads} worker threads) / ecospy, wall time", ratio[("libcosim", "wall_us")], "x",
                   section=sec),
            Figure(f"libcosim ({threads} worker threads) / ecospy, CPU time", ratio[("libcosim", "cpu_us")], "x",
                   section=sec)]


# ---- four tires in one process, fmpy --------------------------------------------------------------------------
class Tire(BareMaster):
    """One tire on the road of the benchmarks at the static load, ready to step (fmpy, a bare master loop)."""

    def __init__(self, fmu, name: str, axle_z: float, road: str = ROUGH_ROAD):
        super().__init__(fmu, name)
        f = self.fmu
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.setString([self.vr["road_profile"]], [road])
        f.setReal([self.vr["axle_z"], self.vr["speed"]], [axle_z, SPEED])
        f.exitInitializationMode()
        self.t = 0.0

    def run(self, n: int) -> None:
        """n steps from where the last ended (the inputs held: speed set, outputs read every step)."""
        self.loop(n, STEP, {"speed": SPEED}, OUTPUTS, t0=self.t)
        self.t += n * STEP


def _threaded(tires: list[Tire], n: int) -> float:
    """Wall time [s] of n steps of every tire, each in its own thread."""
    threads = [threading.Thread(target=t.run, args=(n,)) for t in tires]
    t0 = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    return time.perf_counter() - t0


def _sequential(tires: list[Tire], n: int) -> float:
    t0 = time.perf_counter()
    for t in tires:
        t.run(n)
    return time.perf_counter() - t0


def four_tires(n: int, repeat: int) -> tuple[list[float], list[float]]:
    """(sequential, threaded) wall times [s] of n steps of four tires, ``repeat`` interleaved pairs."""
    from ..simulation.fmu_cache import ensure_fmu

    fmu, z = ensure_fmu(), axle_height()
    tires = [Tire(fmu, f"tire{k}", z) for k in range(4)]
    try:
        _sequential(tires, 20)                                    # warm-up
        seq, par = [], []
        for _ in range(repeat):
            seq.append(_sequential(tires, n))
            par.append(_threaded(tires, n))
        return seq, par
    finally:
        for t in tires:
            t.close()


def thread_figures(args=None) -> list[Figure]:
    """Four tires in four threads over one after the other (fmpy), with the GIL-free control beside."""
    quick = getattr(args, "quick", False)
    n, repeat = (150, 3) if quick else (400, 5)
    sec = (f"four tires (fmpy instances), rough road at 60 km/h, {n} steps each: sequential / threaded wall time, "
           f"median of {repeat} interleaved pairs ({os.cpu_count()} cores; 1-min load average "
           f"{os.getloadavg()[0]:.1f} before)")
    latency, throughput = control_scaling()
    seq, par = four_tires(n, repeat)
    ratio = statistics.median(s / p for s, p in zip(seq, par))
    return [Figure("control: a latency-bound GIL-free loop in 2 threads (what the machine gives now)", latency, "x",
                   section=sec),
            Figure("control: a throughput-bound GIL-free loop in 2 threads (2 on two free cores)", throughput, "x",
                   section=sec),
            Figure("4 tires in 4 threads / one after the other", ratio, "x", 1.6, ">=", section=sec),
            Figure("4 tires, threaded: wall time per tire step", 1e6 * statistics.median(par) / (4 * n), "us",
                   section=sec),
            Figure("4 tires, sequential: wall time per tire step", 1e6 * statistics.median(seq) / (4 * n), "us",
                   section=sec)]


def c_host_thread_figures(args=None) -> list[Figure]:
    """Four tires in four pthreads of a C master (``benchmarks/threads_host.c``, built with gcc) against one after the
    other, with its GIL-free control in the same pairs: the FMU's own thread scaling, without fmpy's GIL hand-overs
    around every FMI call of every thread."""
    import shutil
    import sysconfig
    import tempfile
    import zipfile
    from pathlib import Path

    import fmpy

    from ..simulation.fmu_cache import ensure_fmu

    src = Path(__file__).resolve().parents[2] / "benchmarks" / "threads_host.c"
    lib = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("INSTSONAME") or "")
    if shutil.which("gcc") is None or not src.is_file() or not lib.is_file():
        return [Figure("C master: 4 tires in 4 threads / one after the other (needs gcc, the source checkout and a "
                       "shared libpython)", float("nan"), "x", section="C master threads: not run")]
    quick = getattr(args, "quick", False)
    n, pairs = (150, 3) if quick else (400, 5)
    fmu, z = ensure_fmu(), axle_height()
    with tempfile.TemporaryDirectory(prefix="tire_threads_host_") as tmp:
        exe, folder = Path(tmp) / "threads_host", Path(tmp) / "fmu"
        subprocess.run(["gcc", "-std=c99", "-O2", f"-I{Path(fmpy.__file__).parent / 'c-code'}", str(src), "-o",
                        str(exe), "-ldl", "-lpthread", "-lm"], check=True, capture_output=True, text=True)
        with zipfile.ZipFile(fmu) as zf:
            zf.extractall(folder)
        env = {**os.environ, "PYTHONHOME": sys.base_prefix, "PYTHONPATH": sysconfig.get_paths()["purelib"]}
        proc = subprocess.run([str(exe), str(folder), str(lib), ROUGH_ROAD, repr(z), repr(SPEED), "4", str(n),
                               str(pairs)], capture_output=True, text=True, env=env, timeout=1800)
    rows = [[float(x) for x in line.split()[1:]] for line in proc.stdout.splitlines() if line.startswith("PAIR ")]
    if proc.returncode != 0 or not rows:
        raise RuntimeError(f"threads_host failed (exit {proc.returncode}): {proc.stderr[-2000:]}")
    sec = (f"four tires in a C master's pthreads (benchmarks/threads_host.c), rough road at 60 km/h, {n} steps each, "
           f"median of {len(rows)} interleaved pairs ({os.cpu_count()} cores; 1-min load average "
           f"{os.getloadavg()[0]:.1f})")
    return [Figure("control: a GIL-free latency-bound chain in 4 pthreads / one after the other (2 on two free "
                   "cores)", statistics.median(r[2] / r[3] for r in rows), "x", section=sec),
            Figure("C master: 4 tires in 4 threads / one after the other", statistics.median(r[0] / r[1] for r in rows),
                   "x", 1.6, ">=", section=sec),
            Figure("C master, 4 tires sequential: wall time per tire step", 1e6 * statistics.median(
                r[0] for r in rows) / (4 * n), "us", section=sec)]


#: the full vehicle of the real-time goal (issue 23 item 4): the rough-road scenario, whose tires run 180 ring nodes
VEHICLE_SCENARIO = "vehicle_rough_road"


def run_vehicle(master: str, duration: float, n_nodes: int | None = None, cpu: int | None = None,
                worker_threads: int | None = None, profile: str | None = None) -> dict:
    """One run of :data:`VEHICLE_SCENARIO` (body + four tires, 1 ms) in ``master`` ("project", "libcosim" or
    "ecospy") for ``duration`` [s], in a fresh process (``tire-fmu run``) pinned to processor ``cpu`` if given, the
    tires on ``n_nodes`` ring nodes (None: the file's), libcosim's worker threads ``worker_threads`` (the scenario's
    ``libcosim_worker_threads``; None: the file's, 0; -1: libcosim's default algorithm), with the C layer's call
    profile appended to the file ``profile`` if given ($TIRE_FMU_PROFILE); its JSON summary (``real_time_factor``:
    stepping wall time / simulated time)."""
    import tempfile

    try:
        import tomllib
    except ModuleNotFoundError:                  # Python 3.10
        import tomli as tomllib

    from ..scenarios import resolve_path

    spec = tomllib.loads(resolve_path(VEHICLE_SCENARIO).read_text())
    spec["simulation"].update(duration_s=duration, master=master)
    if n_nodes is not None:
        spec.setdefault("tire", {})["n_nodes"] = n_nodes
    if worker_threads is not None:
        spec["simulation"]["libcosim_worker_threads"] = worker_threads
    with tempfile.TemporaryDirectory(prefix="tire_vehicle_rtf_") as tmp:
        path = os.path.join(tmp, "vehicle.toml")
        with open(path, "w") as f:
            f.write(_toml(spec))
        env = {**os.environ, "TIRE_FMU_PROFILE": profile} if profile else None
        proc = subprocess.run([sys.executable, "-m", "tire_fmu.cli.main", "run", path, "--out", tmp, "--json"],
                              capture_output=True, text=True, timeout=1800, preexec_fn=_pinned(cpu), env=env)
        if proc.returncode != 0:
            raise RuntimeError(f"{master} vehicle run failed (exit {proc.returncode}): {proc.stderr[-2000:]}")
        return json.loads(proc.stdout.strip().splitlines()[-1])


def _toml(spec: dict) -> str:
    """A scenario dict of plain values (top-level scalars, one level of tables) as TOML."""
    scalars = [f"{k} = {json.dumps(v)}" for k, v in spec.items() if not isinstance(v, dict)]
    tables = [f"[{k}]\n" + "\n".join(f"{kk} = {json.dumps(vv)}" for kk, vv in v.items())
              for k, v in spec.items() if isinstance(v, dict)]
    return "\n".join(scalars) + "\n\n" + "\n\n".join(tables) + "\n"


def rtf_figures(args=None) -> list[Figure]:
    """Real-time factor of the full vehicle (body + four tires) on the rough road at 1 ms, in libcosim and in the
    project's master (the goal's two) and in ecospy, each run in a fresh process, the masters interleaved; the tires on
    the scenario's 180 nodes and, for reference, on the thesis's 360; libcosim with the package's algorithm (the FMUs in
    its own thread, :mod:`tire_fmu.simulation.ssp`) and, for reference, with its default (worker threads); the
    trivial pythonfmu FMU's step through fmpy as the machine's control."""
    quick = getattr(args, "quick", False)
    duration, repeat = (1.0, 1) if quick else (3.0, 3)
    # (master, n_nodes, cpu, libcosim worker threads)
    configs = {"libcosim": ("libcosim", None, None, None), "project": ("project", None, None, None),
               "ecospy": ("ecospy", None, None, None), "libcosim_pool": ("libcosim", None, None, -1),
               "libcosim_360": ("libcosim", 360, None, None)}
    runs: dict[str, list[float]] = {}
    for _ in range(repeat):
        for key, (master, n_nodes, cpu, threads) in configs.items():
            runs.setdefault(key, []).append(run_vehicle(master, duration, n_nodes, cpu, threads)["real_time_factor"])
    control = trivial_ratio_control(args)
    med = {k: statistics.median(v) for k, v in runs.items()}
    sec = (f"full vehicle (body + 4 tires), {VEHICLE_SCENARIO} (4 mm random road, 60 km/h), 1 ms, {duration:g} s, "
           f"fresh processes, median of {repeat} interleaved runs ({os.cpu_count()} cores; 1-min load average "
           f"{os.getloadavg()[0]:.1f}); libcosim with the package's algorithm: 0 worker threads, the FMUs in its "
           f"own thread")
    return [Figure("libcosim, tires on 180 nodes: real-time factor", med["libcosim"], "-", 0.5, section=sec),
            Figure("project master, tires on 180 nodes: real-time factor", med["project"], "-", 0.5, section=sec),
            Figure("ecospy, tires on 180 nodes: real-time factor", med["ecospy"], "-", section=sec),
            Figure("libcosim with its default algorithm (hardware_concurrency - 1 = "
                   f"{max((os.cpu_count() or 1) - 1, 0)} worker threads): real-time factor", med["libcosim_pool"], "-",
                   section=sec),
            Figure("libcosim, tires on the thesis's 360 nodes: real-time factor", med["libcosim_360"], "-",
                   section=sec),
            Figure(CONTROL, control,
                   "us", section=sec)]


def profile_calls_us(path: str, steps: int) -> float:
    """The FMUs' summed call time per communication step [us] in a C-layer profile file ($TIRE_FMU_PROFILE: one JSON
    line per instance, per FMI function its calls and us_per_call, stepping state only); the static-start instance
    (``statics``, before the run) left out."""
    total = 0.0
    with open(path) as f:
        for line in f:
            inst = json.loads(line)
            if inst.get("instance") != "statics":
                total += sum(v["calls"] * v["us_per_call"] for v in inst.values() if isinstance(v, dict))
    return total / steps


def master_overhead_figures(args=None) -> list[Figure]:
    """The project master's own cost per communication step on the full vehicle (issue 23 item 4): the stepping
    wall time per step minus the FMUs' summed fmi2DoStep / fmi2GetReal / fmi2SetReal times of the C layer's
    profile, in fresh runs of :data:`VEHICLE_SCENARIO` (3 s, sequential Jacobi), median of 3; goal <= 30 us.  An
    upper bound: the profile's own clock reads outside its timed window (two thread-CPU clocks, ~0.5 us a call,
    measured on a cached fmi2GetReal: 0.43 us unprofiled, 0.92 us profiled) count to the master, ~10 us for the
    step's 20 calls."""
    import tempfile

    quick = getattr(args, "quick", False)
    duration, repeat = (1.0, 1) if quick else (3.0, 3)
    step, calls = [], []
    for k in range(repeat):
        with tempfile.TemporaryDirectory(prefix="tire_master_profile_") as tmp:
            path = os.path.join(tmp, "profile.jsonl")
            summary = run_vehicle("project", duration, profile=path)
            steps = round(summary["duration_s"] / summary["communication_step_s"])
            step.append(1e6 * summary["stepping_s"] / steps)
            calls.append(profile_calls_us(path, steps))
    own = statistics.median(s - c for s, c in zip(step, calls))
    sec = (f"project master on the full vehicle, {VEHICLE_SCENARIO}, 1 ms, {duration:g} s, sequential Jacobi, "
           f"$TIRE_FMU_PROFILE, median of {repeat} fresh runs ({os.cpu_count()} cores; 1-min load average "
           f"{os.getloadavg()[0]:.1f})")
    return [Figure("stepping wall time per step (profiled)", statistics.median(step), "us", section=sec),
            Figure("the FMUs' summed call times per step (the C layer's profile)", statistics.median(calls), "us",
                   section=sec),
            Figure("the master's own cost per step (the difference; includes ~10 us of the profile's clocks)", own,
                   "us", 30.0, section=sec),
            Figure(CONTROL, trivial_ratio_control(args), "us", section=sec)]


#: the control's label: a step of the trivial pythonfmu FMU (no code of this project in it: since the tire's one-call
#: step its own flat-road step, the control before, measures the project too); 4.7 us measured on a quiet machine
CONTROL = "control: a trivial pythonfmu FMU's step through fmpy (4.7 us on a quiet machine)"


def trivial_ratio_control(args=None) -> float:
    """The trivial pythonfmu FMU's step [us] of :func:`~tire_fmu.studies.bench.trivial_ratio_figures` (the
    machine's control)."""
    from .bench import trivial_ratio_figures

    return next(f.value for f in trivial_ratio_figures(args) if f.name == "trivial pythonfmu step")


BENCHMARKS.update({
    "masters": lambda args: (master_figures(args), []),
    "vehicle_threads": lambda args: (thread_figures(args), []),
    "vehicle_rtf": lambda args: (rtf_figures(args), []),
    "vehicle_master": lambda args: (master_overhead_figures(args), []),
    "vehicle_threads_c": lambda args: (c_host_thread_figures(args), []),
})
