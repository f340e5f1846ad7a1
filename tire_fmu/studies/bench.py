"""Benchmarks (``tire-fmu bench``): figures with their goals (issue 13), not tests.

One figure per goal of issue 13, each with its verdict, measured through the FMU with fmpy as the master:

- the 0.4 LI / 30 km/h cleat scenario at the defaults (360 nodes, 30 modes): real-time factor at its 0.5 ms
  communication step and at 1 ms; goal <= 0.05.  The factor is the one of :mod:`tire_fmu.simulation.runner`
  ("Timing") and of the scenario JSON's ``real_time_factor``: the stepping loop's wall time over the simulated
  time, instantiation and initialisation reported beside it in seconds.  Both come from one code path,
  :func:`tire_fmu.scenarios.cleat.simulate_cleat`: here the best of repeated runs in one process (after a
  warm-up run), and once as ``tire-fmu run`` reports it (the JSON of a fresh process: one run, its first);
- the rough road (:data:`ROUGH_ROAD`, a seeded 4 mm RMS random profile, 4000 N, 30 km/h, 1 ms steps): wall time
  per communication step, initialisation excluded (the difference of a 1.0 s and a 0.2 s run); goal <= 0.2 ms;
- a flat-road step of the tire (4000 N, 30 km/h, 1 ms, five inputs set and eight outputs read per step) over the
  step of a trivial pythonfmu FMU (one input, one output, ``do_step`` returns True; built with pythonfmu's own
  builder in a temporary folder), the same master loop in the same run, interleaved; goal <= 8;
- 2 and 4 tire instances (rough road, 0.3 s each) stepped from as many threads over the same run one after the
  other (throughput ratio), through fmpy FMU instances and through Python runners; goal >= 1.6 for 2 instances
  (2 cores; other load on the machine caps it: the 1-minute load average is printed, and as controls the same
  ratio of two trivial loops compiled with the GIL released, a latency-bound and a throughput-bound one, which
  is what the machine gives at that moment: two hyperthreads of one core give about 2 for the first and much
  less for the second; best of 5 interleaved pairs, 3 with ``--quick``);
- first instantiation + initialisation of the FMU in a fresh process, compile cache warm (goal <= 3 s) and cold
  (a temporary ``TIRE_FMU_NUMBA_CACHE``: compiles every kernel; documented, no goal; not with ``--quick``);
- one LSU evaluation (axle-height search + 3 revolutions at 60 rpm) through the FMU; goal <= 0.1 s;
- the Monte Carlo sweep of 2100 LSU runs on 2 workers (``tire-fmu sweep scenarios/pcm_lsu.toml --method mcs
  --points 2100 --workers 2``): by default *extrapolated* linearly from two measured Monte Carlo sweeps of 14
  and 42 points (start-up and deflection curve included in both), with ``--full`` measured; goal <= 5 min;

and for information the contact solve at rest (cold / warm) and the cleat run of the Python model.  Wall times
are minima over repeats (the machine is shared: a figure can only be worse than the code's).

Each benchmark returns :class:`Figure` objects (name, value, unit, goal, comparison); :func:`verdict_lines`
prints them as one table with met / not met.  A new case is a function returning figures, added to
:data:`BENCHMARKS`.
"""

from __future__ import annotations

import cProfile
import io
import functools
import json
import math
import os
import pstats
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from scipy.optimize import brentq

#: the rough road of the benchmarks: 4 mm RMS, wavelengths 5 cm to 5 m, seeded
ROUGH_ROAD = "random:rms=0.004,seed=1,wavelength_min=0.05,wavelength_max=5,length=200,spacing=0.002"
ROUGH_SPEED = 30.0 / 3.6        # m/s
ROUGH_LOAD = 4000.0             # N
OUTPUTS = ["Fx", "Fz", "My", "omega", "contact_length", "loaded_radius", "belt_x", "belt_z"]
INPUTS = ["road_height", "axle_x", "axle_z", "speed", "drive_torque"]
REPO = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Figure:
    """One benchmark figure: its value with unit, and the goal it is held to (if any).

    Attributes:
        name: what is measured (one line).
        value: the measured value.
        unit: its unit.
        goal: the goal value in the same unit, or None (a figure for information).
        comparison: ``"<="`` (the value must not exceed the goal) or ``">="``.
        section: the benchmark it belongs to.
    """

    name: str
    value: float
    unit: str
    goal: float | None = None
    comparison: str = "<="
    section: str = ""

    @property
    def met(self) -> bool | None:
        """True / False against the goal; None without a goal."""
        if self.goal is None:
            return None
        return self.value <= self.goal if self.comparison == "<=" else self.value >= self.goal

    def as_dict(self) -> dict:
        return {**asdict(self), "met": self.met}


def best_time(fn, repeat: int) -> float:
    """Shortest wall time [s] of ``repeat`` calls of the zero-argument ``fn``."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def loaded_radius(solver, load: float) -> float:
    """Loaded radius R_l [m] at which the contact ``solver`` carries ``load`` [N] on a flat road."""
    p = solver.params
    R0 = p.R + p.h0
    return brentq(lambda r: solver.solve(r).Fz - load, R0 - 0.05, R0, xtol=1e-12)


def alternating_resolve(solver, R_l: float, step: float = 1e-4):
    """A zero-argument call that re-solves ``solver`` alternately at R_l and R_l + step [m] (warm starts)."""
    state = {"r": R_l}

    def resolve():
        state["r"] = R_l + step if state["r"] == R_l else R_l
        solver.solve(state["r"])

    return resolve


def _repeat(args, quick: int, default: int) -> int:
    return quick if getattr(args, "quick", False) else default


# ---- cases --------------------------------------------------------------------------------------------------
def cleat_case(dt: float):
    """(settings, inputs, simulated time [s]) of the 0.4 LI / 30 km/h cleat scenario at communication step dt [s]."""
    from ..scenarios import load_scenario
    from ..scenarios.cleat import scenario_settings
    from ..simulation.python_runner import PythonRunner

    settings, run = scenario_settings(load_scenario("cleat_0p4LI_30kmh"))
    z_a = PythonRunner().axle_height_for_load(settings, run["load"], run["speed"])
    n = round(run["duration"] / dt)
    return settings, _constant_inputs(n, z_a, run["speed"]), n * dt


def rough_case(dt: float = 1e-3, duration: float = 1.0):
    """(settings, inputs, simulated time [s]) of the rough road (:data:`ROUGH_ROAD`, 4000 N, 30 km/h)."""
    return _flat_case({"road_profile": ROUGH_ROAD}, dt, duration)


def flat_case(dt: float = 1e-3, duration: float = 1.0):
    """(settings, inputs, simulated time [s]) of a flat road (4000 N, 30 km/h)."""
    return _flat_case({}, dt, duration)


def _flat_case(settings: dict, dt: float, duration: float):
    from ..simulation.python_runner import PythonRunner

    z_a = PythonRunner().axle_height_for_load(settings, ROUGH_LOAD, ROUGH_SPEED)
    n = round(duration / dt)
    return settings, _constant_inputs(n, z_a, ROUGH_SPEED), n * dt


def _constant_inputs(n: int, axle_z: float, speed: float) -> dict:
    return {"road_height": np.zeros(n), "axle_x": np.zeros(n), "axle_z": np.full(n, axle_z),
            "speed": np.full(n, speed), "drive_torque": np.zeros(n)}


# ---- a bare fmpy master (the same loop for the tire and the trivial FMU) ------------------------------------
class BareMaster:
    """One FMU instance through fmpy's FMI calls, stepped by the loop a master runs (setReal, doStep, getReal).

    Args:
        fmu: path of the FMU.
        name: instance name.
    """

    def __init__(self, fmu: str | Path, name: str = "bench"):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.md = read_model_description(str(fmu))
        self.dir = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="tire_bench_"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()

    def initialise(self, start: dict) -> None:
        """Set up, set start values (Real) and leave initialisation mode at t = 0."""
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if start:
            self.fmu.setReal([self.vr[k] for k in start], [float(v) for v in start.values()])
        self.fmu.exitInitializationMode()

    def loop(self, n: int, dt: float, inputs: dict, outputs: list[str], t0: float = 0.0) -> float:
        """Wall time [s] of n steps of dt [s] from t0, setting ``inputs`` (name -> value, held) before each step and
        reading ``outputs`` after it, through fmpy's ctypes FMI functions (no per-step Python objects)."""
        from fmpy.fmi2 import fmi2Real, fmi2True, fmi2ValueReference

        vr_in = (fmi2ValueReference * len(inputs))(*[self.vr[k] for k in inputs])
        val_in = (fmi2Real * len(inputs))(*[float(v) for v in inputs.values()])
        vr_out = (fmi2ValueReference * len(outputs))(*[self.vr[k] for k in outputs])
        val_out = (fmi2Real * len(outputs))()
        f = self.fmu
        comp, set_real, do_step, get_real = f.component, f.fmi2SetReal, f.fmi2DoStep, f.fmi2GetReal
        n_in, n_out = len(inputs), len(outputs)
        start = time.perf_counter()
        for k in range(n):
            set_real(comp, vr_in, n_in, val_in)
            do_step(comp, t0 + k * dt, dt, fmi2True)
            get_real(comp, vr_out, n_out, val_out)
        return time.perf_counter() - start

    def close(self) -> None:
        try:
            self.fmu.terminate()
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)


TRIVIAL_SLAVE = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Trivial(Fmi2Slave):
    """One input, one output, a step that does nothing: the cost of an FMI step of a Python FMU."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.y = 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        return True
'''


def build_trivial_fmu(folder: str | Path) -> Path:
    """Build the trivial pythonfmu FMU (:data:`TRIVIAL_SLAVE`) with pythonfmu's own builder into ``folder``."""
    from pythonfmu.builder import FmuBuilder

    folder = Path(folder)
    script = folder / "trivial.py"
    script.write_text(TRIVIAL_SLAVE)
    return Path(FmuBuilder.build_FMU(script, dest=folder))


# ---- the goals ----------------------------------------------------------------------------------------------
def cleat_scenario_json(scenario: str = "cleat_0p4LI_30kmh") -> dict:
    """The JSON summary of ``tire-fmu run SCENARIO --json`` in a fresh process (FMU backend, a temporary output
    folder): what a user's first run reports, its ``instantiate_s``, ``initialise_s`` and ``real_time_factor``."""
    with tempfile.TemporaryDirectory(prefix="tire_bench_run_") as out:
        p = subprocess.run([sys.executable, "-m", "tire_fmu.cli.main", "run", scenario, "--out", out, "--json"],
                           capture_output=True, text=True, check=True, cwd=REPO)
    return json.loads(p.stdout.strip().splitlines()[-1])


def cleat_fmu_figures(args=None) -> list[Figure]:
    """Real-time factor of the 0.4 LI / 30 km/h cleat scenario through the FMU at 0.5 ms and 1 ms steps: the
    scenario's own run (:func:`~tire_fmu.scenarios.cleat.simulate_cleat`), best of repeats in this process, and
    the JSON of ``tire-fmu run`` in a fresh process (module docstring)."""
    from ..scenarios import load_scenario
    from ..scenarios.cleat import simulate_cleat

    # best of 15: a run's steps last about 15-25 ms, so one busy moment of a shared machine is a large part of
    # them (best of 5 scattered from 0.043 to 0.062 between runs of the same build; best of 15, 0.040 to 0.041)
    repeat = _repeat(args, 2, 15)
    sec = ("cleat 0.4 LI / 30 km/h through the FMU, 360 nodes / 30 modes (real-time factor: the steps' wall time / "
           "simulated time)")
    out = []
    for dt in (5e-4, 1e-3):
        spec = load_scenario("cleat_0p4LI_30kmh")
        spec["simulation"]["communication_step_s"] = dt
        simulate_cleat(spec, "fmu", progress=False)                # warm-up (loading, tables, caches)
        runs = [simulate_cleat(spec, "fmu", progress=False)["timing"] for _ in range(repeat)]
        best = min(runs, key=lambda r: r["stepping_s"])
        n = round(best["simulated_s"] / dt)
        out.append(Figure(f"real-time factor at {dt * 1e3:g} ms steps, best of {repeat}", best["real_time_factor"],
                          "-", 0.05, section=sec))
        out.append(Figure(f"wall time per {dt * 1e3:g} ms step", 1e6 * best["stepping_s"] / n, "us", section=sec))
        out.append(Figure(f"initialisation at {dt * 1e3:g} ms (axle-height search + reset + static equilibrium), "
                          f"best of {repeat}", min(r["initialise_s"] for r in runs), "s", section=sec))
    first = cleat_scenario_json()
    out += [Figure("`tire-fmu run` JSON, fresh process, 0.5 ms: real_time_factor", first["real_time_factor"], "-",
                   section=sec),
            Figure("`tire-fmu run` JSON: instantiate_s", first["instantiate_s"], "s", section=sec),
            Figure("`tire-fmu run` JSON: initialise_s", first["initialise_s"], "s", section=sec)]
    return out


def rough_figures(args=None) -> list[Figure]:
    """Wall time per 1 ms step on the rough road through the FMU (initialisation excluded)."""
    from ..simulation.fmu_cache import shared_runner

    runner = shared_runner()
    # 6 interleaved pairs: one pair costs about 0.25 s, and the best of 4 still caught a busy moment on a shared
    # machine (figures scattered by 20 % between runs of the same build)
    repeat = _repeat(args, 2, 6)
    settings, long_inputs, _sim = rough_case(1e-3, 1.0)
    short_inputs = {k: v[:200] for k, v in long_inputs.items()}
    runner.run(long_inputs, 1e-3, settings, OUTPUTS)              # warm-up
    t_long = t_short = float("inf")
    for _ in range(repeat):                                      # interleaved: both see the same load
        t_long = min(t_long, best_time(lambda: runner.run(long_inputs, 1e-3, settings, OUTPUTS), 1))
        t_short = min(t_short, best_time(lambda: runner.run(short_inputs, 1e-3, settings, OUTPUTS), 1))
    per_step = (t_long - t_short) / 800
    sec = "rough road (4 mm RMS random profile, seed 1), 4000 N, 30 km/h, 1 ms steps, through the FMU"
    return [Figure("wall time per step (initialisation excluded)", 1e3 * per_step, "ms", 0.2, section=sec),
            Figure("real-time factor of the steps", per_step / 1e-3, "-", section=sec),
            Figure("reset + initialisation (static equilibrium on the rough road)", t_short - 200 * per_step, "s",
                   section=sec)]


#: the slip angle of the out-of-plane rows [rad] (issue 22: lateral_velocity = -V tan 2 deg, ISO 8855)
SLIP_ANGLE = math.radians(2.0)


def slip_angle_figures(args=None) -> list[Figure]:
    """Step cost at a 2 deg slip angle against 0 deg on the cleat (0.4 LI / 30 km/h, 1 ms) and the rough road
    (:data:`ROUGH_ROAD`), through the FMU in one run: issue 22's goal that a step with the out-of-plane part costs
    <= 1.5x today's step on the same road (the 0 deg row is today's FMU step, the layer running without side slip).
    Per-step wall time from a long and a 200-step run (initialisation cancels), interleaved, best of repeats."""
    from ..simulation.fmu_cache import shared_runner

    runner = shared_runner()
    repeat = _repeat(args, 2, 6)
    sec = ("out-of-plane step cost at 2 deg slip angle (lateral_velocity = -V tan 2 deg) against 0 deg, 1 ms steps, "
           "through the FMU")
    out = []
    for label, (settings, inputs, _sim) in (("cleat 0.4 LI / 30 km/h", cleat_case(1e-3)),
                                            ("rough road", rough_case(1e-3, 1.0))):
        n = len(inputs["speed"])
        vy = -float(inputs["speed"][0]) * math.tan(SLIP_ANGLE)
        per_step = {}
        for deg, case in ((0, inputs), (2, {**inputs, "lateral_velocity": np.full(n, vy)})):
            short = {k: v[:200] for k, v in case.items()}
            runner.run(case, 1e-3, settings, OUTPUTS)                   # warm-up
            t_long = t_short = float("inf")
            for _ in range(repeat):
                t_long = min(t_long, best_time(lambda: runner.run(case, 1e-3, settings, OUTPUTS), 1))
                t_short = min(t_short, best_time(lambda: runner.run(short, 1e-3, settings, OUTPUTS), 1))
            per_step[deg] = (t_long - t_short) / (n - 200)
            out.append(Figure(f"{label}: wall time per step at {deg} deg", 1e6 * per_step[deg], "us", section=sec))
        out.append(Figure(f"{label}: step at 2 deg / step at 0 deg", per_step[2] / per_step[0], "-", 1.5,
                          section=sec))
    return out


def trivial_ratio_figures(args=None) -> list[Figure]:
    """Flat-road tire step over a trivial pythonfmu FMU step: the same bare fmpy loop, interleaved in one run."""
    from ..simulation.fmu_cache import ensure_fmu

    settings, inputs, _sim = flat_case(1e-3, 0.01)
    start = {k: float(v[0]) for k, v in inputs.items()}
    n = _repeat(args, 1000, 3000)
    repeat = _repeat(args, 3, 5)
    with tempfile.TemporaryDirectory(prefix="tire_trivial_") as tmp:
        trivial = BareMaster(build_trivial_fmu(tmp), "trivial")
        tire = BareMaster(ensure_fmu(), "tire")
        try:
            trivial.initialise({})
            tire.initialise(start)
            tire.loop(200, 1e-3, start, OUTPUTS)                  # warm-up: the table points of this load
            trivial.loop(200, 1e-3, {"u": 1.0}, ["y"])
            t_tire = t_triv = float("inf")
            t = 0.2
            for _ in range(repeat):
                t_tire = min(t_tire, tire.loop(n, 1e-3, start, OUTPUTS, t0=t) / n)
                t_triv = min(t_triv, trivial.loop(n, 1e-3, {"u": 1.0}, ["y"], t0=t) / n)
                t += n * 1e-3
        finally:
            trivial.close()
            tire.close()
    sec = "flat-road step (4000 N, 30 km/h, 1 ms; 5 inputs, 8 outputs) vs a trivial pythonfmu FMU (1 in, 1 out)"
    return [Figure("tire step / trivial FMU step", t_tire / t_triv, "-", 8.0, section=sec),
            Figure("tire flat-road step", 1e6 * t_tire, "us", section=sec),
            Figure("trivial pythonfmu step", 1e6 * t_triv, "us", section=sec)]


def seq_over_par(calls: list, repeat: int) -> float:
    """Sequential over threaded wall time of the zero-argument ``calls`` (best of ``repeat`` interleaved pairs)."""
    t_seq = t_par = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for call in calls:
            call()
        t_seq = min(t_seq, time.perf_counter() - t0)
        threads = [threading.Thread(target=call) for call in calls]
        t0 = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        t_par = min(t_par, time.perf_counter() - t0)
    return t_seq / t_par


def _scaling(runners: list, inputs: dict, settings: dict, repeat: int) -> float:
    """Sequential over threaded wall time of one run per runner (best of ``repeat`` interleaved pairs)."""
    calls = [functools.partial(r.run, inputs, 1e-3, settings, OUTPUTS) for r in runners]
    for call in calls:
        call()                                                    # warm-up
    return seq_over_par(calls, repeat)


def control_scaling(seconds: float = 0.3) -> tuple[float, float]:
    """Threaded / sequential throughput of 2 threads of two trivial loops compiled with the GIL released: the
    scaling that the machine gives at that moment, against which the tire's ratios are to be read.

    Returns:
        (latency-bound, throughput-bound): one dependent chain of square roots, which leaves a core's execution
        ports mostly idle, and 16 independent multiply-add chains, which fill them.  Two free cores give 2 for
        both; two hyperthreads of one core (or cores shared with a neighbour's load) give about 2 for the
        first and much less for the second (1.25 was measured on the machine of issue 13's closing note).
    """
    import numba

    @numba.njit(nogil=True)
    def spin(n):
        s = 0.0
        for i in range(n):
            s += math.sqrt(i + 1.0)
        return s

    @numba.njit(nogil=True)
    def chains(n):
        a = np.ones(16)
        for _ in range(n):
            for k in range(16):
                a[k] = a[k] * 0.9999999 + 1e-9
        return a.sum()

    out = []
    for loop in (spin, chains):
        loop(10)
        t0 = time.perf_counter()
        loop(100_000)
        n = max(1, int(1e5 * seconds / max(time.perf_counter() - t0, 1e-9)))
        out.append(seq_over_par([functools.partial(loop, n)] * 2, 3))
    return out[0], out[1]


def thread_figures(args=None) -> list[Figure]:
    """Throughput of 2 and 4 tire instances stepped from as many threads over one after the other (rough road)."""
    from ..simulation.fmu_cache import ensure_fmu
    from ..simulation.fmu_runner import FmuRunner
    from ..simulation.python_runner import PythonRunner

    settings, inputs, _sim = rough_case(1e-3, 0.3)
    repeat = _repeat(args, 3, 5)
    fmu = ensure_fmu()
    sec = (f"rough road, 0.3 s per instance, threaded / sequential throughput, best of {repeat} interleaved pairs "
           f"({os.cpu_count()} cores; 1-min load average {os.getloadavg()[0]:.1f} before)")
    latency, throughput = control_scaling()
    out = [Figure("control: a latency-bound GIL-free loop in 2 threads (what the machine gives now)", latency, "x",
                  section=sec),
           Figure("control: a throughput-bound GIL-free loop in 2 threads (2 on two free cores)", throughput, "x",
                  section=sec)]
    for count in (2, 4):
        fmus = [FmuRunner(fmu, instance_name=f"thread_{k}") for k in range(count)]
        try:
            ratio = _scaling(fmus, inputs, settings, repeat)
        finally:
            for r in fmus:
                r.close()
        out.append(Figure(f"{count} FMU instances (fmpy) in {count} threads", ratio, "x",
                          1.6 if count == 2 else None, ">=", section=sec))
        ratio = _scaling([PythonRunner() for _ in range(count)], inputs, settings, repeat)
        out.append(Figure(f"{count} Python runners in {count} threads", ratio, "x",
                          1.6 if count == 2 else None, ">=", section=sec))
    return out


_FIRST = r"""
import json, shutil, sys, tempfile, time
t0 = time.perf_counter()
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
md = read_model_description(sys.argv[1])
unzip = extract(sys.argv[1], unzipdir=tempfile.mkdtemp(prefix="tire_first_"))
vr = {v.name: v.valueReference for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="first")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.setReal([vr["axle_z"], vr["speed"]], [0.30, 8.0])
fmu.exitInitializationMode()
fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
fz = fmu.getReal([vr["Fz"]])[0]
t1 = time.perf_counter()
fmu.terminate()
fmu.freeInstance()
shutil.rmtree(unzip, ignore_errors=True)
print(json.dumps({"s": t1 - t0, "Fz": fz}))
"""


def first_instantiation(cache: str | None, fmu: str | Path | None = None) -> float:
    """Seconds from a fresh process's first fmpy import to the first step's outputs (extraction, instantiation,
    initialisation at 0.30 m / 8 m/s, one step) -- with the compile cache at ``cache`` (None: the default), of
    ``fmu`` (default: the build cache's FMU)."""
    from ..simulation.fmu_cache import ensure_fmu

    env = dict(os.environ)
    if cache is not None:
        env["TIRE_FMU_NUMBA_CACHE"] = cache
    p = subprocess.run([sys.executable, "-c", _FIRST, str(fmu or ensure_fmu())], env=env, capture_output=True,
                       text=True, check=True)
    return float(json.loads(p.stdout.strip().splitlines()[-1])["s"])


def first_instantiation_figures(args=None) -> list[Figure]:
    """First instantiation + initialisation of the FMU in a fresh process: warm compile cache, and cold."""
    first_instantiation(None)                                    # fills the default cache if it is empty
    sec = "first instantiation + initialisation + first step in a fresh process (fmpy)"
    out = [Figure("compile cache warm", min(first_instantiation(None) for _ in range(2)), "s", 3.0, section=sec)]
    if not getattr(args, "quick", False):
        from fmu_build.build import without_compile_cache

        from ..simulation.fmu_cache import ensure_fmu

        # an empty cache alone is seeded from the one the FMU carries (issue 21): cold is the FMU without it
        with tempfile.TemporaryDirectory(prefix="tire_numba_cold_") as cold:
            out.append(Figure("compile cache cold (every kernel compiled)",
                              first_instantiation(os.path.join(cold, "numba"), without_compile_cache(ensure_fmu(), cold)),
                              "s", section=sec))
    return out


def lsu_figures(args=None) -> list[Figure]:
    """One LSU evaluation (axle-height search + 3 revolutions at 256 samples) through the FMU, and the Python model."""
    from ..scenarios import load_scenario
    from ..scenarios.lsu import evaluate_lsu, lsu_settings

    settings, run = lsu_settings(load_scenario("lsu_60rpm"))
    repeat = _repeat(args, 2, 4)
    sec = "one LSU evaluation (axle-height search + 3 revolutions at 60 rpm)"
    out = []
    for backend, goal in (("fmu", 0.1), ("python", None)):
        evaluate_lsu(settings, run, backend)          # warm-up: FMU build/load, shared tables
        out.append(Figure(f"wall time, {'FMU' if backend == 'fmu' else 'Python model'}",
                          best_time(lambda backend=backend: evaluate_lsu(settings, run, backend), repeat), "s", goal,
                          section=sec))
    return out


def _mc_sweep(points: int, workers: int) -> float:
    """Wall time [s] of a Monte Carlo LSU sweep of ``points`` runs on ``workers`` processes, in a fresh folder (as
    ``tire-fmu sweep scenarios/pcm_lsu.toml --method mcs --points N --workers W`` runs it)."""
    from ..scenarios import load_scenario
    from . import lsu_uq

    spec = load_scenario(REPO / "scenarios" / "pcm_lsu.toml")
    with tempfile.TemporaryDirectory(prefix="tire_bench_mc_") as out:
        t0 = time.perf_counter()
        lsu_uq.run_sweep(spec, out, method="mcs", points=points, workers=workers, progress=False)
        return time.perf_counter() - t0


def monte_carlo_figures(args=None) -> list[Figure]:
    """The 2100-run Monte Carlo LSU sweep on 2 workers: measured (``--full``) or extrapolated from 14 and 42 runs."""
    sec = "Monte Carlo LSU sweep, 2100 runs, 2 workers (scenarios/pcm_lsu.toml --method mcs)"
    if getattr(args, "full", False):
        return [Figure("wall time, measured", _mc_sweep(2100, 2) / 60.0, "min", 5.0, section=sec)]
    t14, t42 = _mc_sweep(14, 2), _mc_sweep(42, 2)
    per_run = (t42 - t14) / 28
    return [Figure("wall time, EXTRAPOLATED from 14 and 42 runs (--full measures it)",
                   (t42 + per_run * (2100 - 42)) / 60.0, "min", 5.0, section=sec),
            Figure("measured: 42-run sweep", t42, "s", section=sec),
            Figure("measured: wall time per run on 2 workers", per_run, "s", section=sec)]


# ---- for information ----------------------------------------------------------------------------------------
def contact_figures(repeat: int = 20) -> list[Figure]:
    from ..parameters import load_parameter_set
    from ..physics.contact import ContactSolver
    from ..physics.flexible_ring import RingCompliance

    p = load_parameter_set()
    s = ContactSolver(p)
    R_l = loaded_radius(s, 0.8 * 7179.0)
    compliance = RingCompliance(p, 0.0)

    def cold_with_kernels():
        ContactSolver(p).solve(R_l)

    def cold():
        ContactSolver(p, compliance=compliance).solve(R_l)

    warm_solver = ContactSolver(p, compliance=compliance)
    warm_solver.solve(R_l)
    warm = alternating_resolve(warm_solver, R_l)
    n_contact = s.solve(R_l).n_contact
    sec = f"contact solve, {p.n_nodes} nodes / {p.n_modes} modes, {0.8 * 7179.0:g} N ({n_contact} nodes in contact)"
    return [Figure("cold solve (new solver, kernels given)", 1e3 * best_time(cold, repeat), "ms", 2.0, section=sec),
            Figure("cold solve with the compliance kernels", 1e3 * best_time(cold_with_kernels, repeat), "ms", section=sec),
            Figure("compliance kernels alone", 1e3 * best_time(lambda: RingCompliance(p, 0.0), repeat), "ms", section=sec),
            Figure("warm re-solve after a 0.1 mm move", 1e3 * best_time(warm, repeat * 5), "ms", 0.2, section=sec)]


def cleat_figures(profile: bool = False) -> tuple[list[Figure], list[str]]:
    """Real-time factor of the 0.4 LI / 30 km/h cleat scenario in the Python model (best of 3), and with
    ``profile`` the top entries of its cProfile (by own time)."""
    from ..scenarios import load_scenario
    from ..scenarios.cleat import simulate_cleat

    spec = load_scenario("cleat_0p4LI_30kmh")
    simulate_cleat(spec, "python", progress=False)          # warm-up (imports, caches)
    runs = [simulate_cleat(spec, "python", progress=False)["timing"] for _ in range(3)]
    sim = min(runs, key=lambda r: r["stepping_s"])
    sec = f"cleat 0.4 LI / 30 km/h, Python model (scenario run, 0.5 ms), {sim['simulated_s']:g} s simulated"
    figures = [Figure("real-time factor (steps' wall time / simulated)", sim["real_time_factor"], "-", section=sec),
               Figure("wall time of the steps", sim["stepping_s"], "s", section=sec),
               Figure("initialisation (axle-height search + reset + static equilibrium)", sim["initialise_s"], "s",
                      section=sec)]
    lines: list[str] = []
    if profile:
        pr = cProfile.Profile()
        pr.enable()
        simulate_cleat(spec, "python", progress=False)
        pr.disable()
        buf = io.StringIO()
        pstats.Stats(pr, stream=buf).sort_stats("tottime").print_stats(10)
        lines = [line.rstrip() for line in buf.getvalue().splitlines() if line.strip()][-11:]
    return figures, lines


#: The benchmarks of ``tire-fmu bench``: name -> function(args) -> (figures, profile lines).  Modules that build on
#: this one add theirs when imported (:mod:`tire_fmu.studies.bench_cosim`: issue 23's, the CLI imports it).
BENCHMARKS: dict[str, Callable] = {
    "contact": lambda args: (contact_figures(5 if getattr(args, "quick", False) else 20), []),
    "cleat_python": lambda args: cleat_figures(profile=getattr(args, "profile", False)),
    "cleat_fmu": lambda args: (cleat_fmu_figures(args), []),
    "rough_fmu": lambda args: (rough_figures(args), []),
    "slip_angle_fmu": lambda args: (slip_angle_figures(args), []),
    "trivial_ratio": lambda args: (trivial_ratio_figures(args), []),
    "threads": lambda args: (thread_figures(args), []),
    "first_instantiation": lambda args: (first_instantiation_figures(args), []),
    "lsu": lambda args: (lsu_figures(args), []),
    "monte_carlo": lambda args: (monte_carlo_figures(args), []) if not getattr(args, "quick", False) else ([], []),
}


def verdict_lines(figures: list[Figure]) -> list[str]:
    """The figures as one table per section: figure, value, goal and met / not met; then a verdict line."""
    from ..scenarios.output import fmt, table_lines

    lines: list[str] = []
    for section in dict.fromkeys(f.section for f in figures):
        rows = [(f.name, f.value, f.unit, f"{f.comparison} {fmt(f.goal)}" if f.goal is not None else "",
                 {True: "met", False: "NOT MET", None: ""}[f.met]) for f in figures if f.section == section]
        lines += [section] + table_lines(("figure", "value", "unit", "goal", "verdict"), rows, digits=3)
    goals = [f for f in figures if f.goal is not None]
    missed = [f.name for f in goals if not f.met]
    lines.append(f"{len(goals) - len(missed)} of {len(goals)} goals met" + (f"; not met: {', '.join(missed)}" if missed
                                                                           else ""))
    return lines


def main(args) -> int:
    """``tire-fmu bench``: run :data:`BENCHMARKS` (``--only`` some of them), print the verdict table (``--json``:
    one JSON line; ``--profile``: also the cleat run's cProfile top entries); returns 0 (figures, not a test)."""
    figures: list[Figure] = []
    profile: list[str] = []
    only = getattr(args, "only", None)
    chosen = set(only.split(",")) if only else None
    for name, bench in BENCHMARKS.items():
        if chosen is not None and name not in chosen:
            continue
        f, p = bench(args)
        figures += f
        profile += p
    if getattr(args, "json", False):
        sys.stdout.flush()
        print(json.dumps({"figures": [f.as_dict() for f in figures], "profile_top": profile}, separators=(",", ":")))
        return 0
    for line in verdict_lines(figures):
        print(line)
    if profile:
        print("cleat run, Python model: cProfile top entries by own time")
        for line in profile:
            print(f"  {line}")
    return 0
