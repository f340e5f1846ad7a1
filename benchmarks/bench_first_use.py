"""First use of the FMU as a new user meets it (issue 21, item 4): a fresh process with empty user caches.

Every run is a new Python process whose ``HOME``, ``XDG_CACHE_HOME`` and ``TIRE_FMU_CACHE`` point at new, empty
temporary folders (``TIRE_FMU_NUMBA_CACHE`` unset), which loads the FMU with fmpy's ``FMU2Slave`` -- so the FMU's
own embedded package runs, as in any master -- and times:

- ``import``: importing fmpy and reading the modelDescription; ``load``: extraction and ``fmi2Instantiate``;
  ``init``: setupExperiment, initialisation mode (0.30 m axle height, 8 m/s) and fmi2ExitInitializationMode (the
  static equilibrium); ``first_step``: the first ``fmi2DoStep``; ``to_first_step``: all of these (the goal: 5 s);
- the wall time of each of ``--steps`` 1 ms steps (fmi2SetReal of the axle height for ``wave`` inputs,
  fmi2DoStep, fmi2GetReal of Fz): median and mean of steps 2-250 against those of the later steps;
- where the first steps' time goes: the points of the flat-road contact table (``tire_fmu/models/tables.py``,
  filled lazily: one full contact solve per new 0.025 mm of loaded radius) each step solved, and the median
  step with and without one;
- how numba answered in that process: compile-cache hits, misses (= compilations) and the specialisations loaded
  during the steps (a lazy load there costs a step).

Cases: ``seeded`` (the FMU as built: it carries its compile cache, which seeds the empty user cache), with
``constant`` inputs (0.30 m axle height, 8 m/s) and ``wave`` inputs (the axle height 2 mm at 5 Hz about 0.30 m, as
a vehicle's axle moves), and ``cold`` (a copy of the FMU without the carried cache, constant inputs: what a host
that does not match the build machine -- another numba, Python or CPU -- pays, since numba's index refuses the
carried entries there and compiles).  Figures are medians over ``--runs`` / ``--cold-runs`` processes (the
machine is shared and noisy).

Usage: ``python benchmarks/bench_first_use.py [--fmu dist/TireRing.fmu] [--runs 5] [--cold-runs 1] [--steps 1000]
[--inputs constant,wave] [--json]`` (without ``--fmu``: the build cache's FMU of the current sources, built if
missing).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from fmu_build.build import CARRIED_CACHE, without_compile_cache

#: Seconds from process start to the first step's outputs that issue 21 asks for on the build machine.
GOAL_FIRST_STEP_S = 5.0

_CHILD = r"""
import json, math, os, sys, tempfile, time
t0 = time.perf_counter()
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
md = read_model_description(sys.argv[1])
steps = int(sys.argv[2])
t_import = time.perf_counter()
unzip = extract(sys.argv[1], unzipdir=tempfile.mkdtemp(prefix="tire_first_use_"))
vr = {v.name: v.valueReference for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="first_use")
fmu.instantiate()
t_load = time.perf_counter()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.setReal([vr["axle_z"], vr["speed"]], [0.30, 8.0])
fmu.exitInitializationMode()
t_init = time.perf_counter()

def dispatchers():
    # the FMU's renamed package runs in this interpreter: its numba dispatchers and their statistics
    import numba.core.registry as reg
    pkg = json.load(open(os.path.join(str(unzip), "resources", "fmu_runtime.json")))["package"]
    out = {}
    for name, mod in list(sys.modules.items()):
        if name.startswith(pkg + "."):
            for attr, obj in vars(mod).items():
                if isinstance(obj, reg.CPUDispatcher):
                    out[obj.py_func.__module__ + "." + obj.py_func.__qualname__] = obj
    return out

loaded_after_init = {k: len(d.overloads) for k, d in dispatchers().items()}
pkg = json.load(open(os.path.join(str(unzip), "resources", "fmu_runtime.json")))["package"]
tables = sys.modules[pkg + ".models.tables"]._SHARED_TABLES      # the flat-road tables, filled lazily

def points():
    return sum(len(table.points) for _, table in tables.values())

wave = sys.argv[3] == "wave"
Fz, dt, t, z = vr["Fz"], 1e-3, 0.0, vr["axle_z"]
per_step, solved = [], []
for k in range(steps):
    s = time.perf_counter()
    if wave:  # a vehicle's axle: 2 mm at 5 Hz about the initial height
        fmu.setReal([z], [0.30 + 0.002 * math.sin(2 * math.pi * 5.0 * t)])
    n = points()
    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
    fz = fmu.getReal([Fz])[0]
    per_step.append(time.perf_counter() - s)
    solved.append(points() - n)
    t += dt
    if k == 0:
        t_first = time.perf_counter()
ds = dispatchers()
loaded_in_steps = {k: len(d.overloads) - loaded_after_init.get(k, 0) for k, d in ds.items()}
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"import": t_import - t0, "load": t_load - t_import, "init": t_init - t_load,
                  "first_step": t_first - t_init, "to_first_step": t_first - t0, "per_step": per_step, "Fz": fz,
                  "solved": solved,
                  "hits": sum(sum(d.stats.cache_hits.values()) for d in ds.values()),
                  "misses": sum(sum(d.stats.cache_misses.values()) for d in ds.values()),
                  "loaded_in_steps": {k: v for k, v in loaded_in_steps.items() if v}}))
"""


def default_fmu() -> Path:
    from tire_fmu.simulation.fmu_cache import ensure_fmu

    return ensure_fmu("TireRing")


def fresh_run(fmu: Path, steps: int, inputs: str = "constant") -> dict:
    """One fresh process with empty HOME / XDG_CACHE_HOME / TIRE_FMU_CACHE; its figures."""
    with tempfile.TemporaryDirectory(prefix="tire_first_use_home_") as home:
        env = {k: v for k, v in os.environ.items() if k not in ("TIRE_FMU_NUMBA_CACHE", "NUMBA_CACHE_DIR")}
        env.update(HOME=home, XDG_CACHE_HOME=os.path.join(home, ".cache"),
                   TIRE_FMU_CACHE=os.path.join(home, "tire-fmu-cache"))
        p = subprocess.run([sys.executable, "-c", _CHILD, str(fmu), str(steps), inputs], env=env, capture_output=True,
                           text=True, timeout=900)
        if p.returncode != 0:
            raise RuntimeError(f"the fresh process failed ({p.returncode}):\n{p.stderr[-3000:]}")
        out = json.loads(p.stdout.strip().splitlines()[-1])
    per, solved = out.pop("per_step"), out.pop("solved")
    out["step_2_250_us"] = 1e6 * statistics.median(per[1:250])
    out["step_after_250_us"] = 1e6 * statistics.median(per[250:]) if len(per) > 250 else float("nan")
    out["step_mean_2_250_us"] = 1e6 * statistics.fmean(per[1:250])
    out["step_mean_after_250_us"] = 1e6 * statistics.fmean(per[250:]) if len(per) > 250 else float("nan")
    out["step_max_first_250_us"] = 1e6 * max(per[1:250])
    # where the first steps' time goes: the flat-road table points they solve (a full contact solve each)
    out["points_2_250"] = sum(solved[1:250])
    out["points_after_250"] = sum(solved[250:])
    with_point = [x for x, n in zip(per[1:], solved[1:]) if n]
    without = [x for x, n in zip(per[1:], solved[1:]) if not n]
    out["step_with_point_us"] = 1e6 * statistics.median(with_point) if with_point else float("nan")
    out["step_without_point_us"] = 1e6 * statistics.median(without) if without else float("nan")
    return out


def summary(runs: list[dict]) -> dict:
    keys = ("import", "load", "init", "first_step", "to_first_step", "step_2_250_us", "step_after_250_us",
            "step_mean_2_250_us", "step_mean_after_250_us", "step_max_first_250_us", "points_2_250",
            "points_after_250", "step_with_point_us", "step_without_point_us", "hits", "misses")
    out = {k: statistics.median(r[k] for r in runs) for k in keys}
    out["runs"] = len(runs)
    out["to_first_step_all"] = [round(r["to_first_step"], 3) for r in runs]
    out["loaded_in_steps"] = sorted({name for r in runs for name in r["loaded_in_steps"]})
    return out


def report(label: str, s: dict) -> None:
    print(f"== {label}: median of {s['runs']} fresh processes with empty user caches", flush=True)
    print(f"  import {s['import']:.2f} s, load {s['load']:.2f} s, init {s['init']:.2f} s, first step "
          f"{s['first_step']:.3f} s: to the first step {s['to_first_step']:.2f} s (runs: {s['to_first_step_all']})")
    print(f"  numba: {s['hits']:.0f} cache hits, {s['misses']:.0f} misses (compilations); specialisations loaded during "
          f"the steps: {', '.join(n.split('.', 1)[1] for n in s['loaded_in_steps']) or 'none'}")
    print(f"  step wall time: steps 2-250 median {s['step_2_250_us']:.0f} us, mean {s['step_mean_2_250_us']:.0f} us "
          f"(max {s['step_max_first_250_us']:.0f} us); after 250 median {s['step_after_250_us']:.0f} us, mean "
          f"{s['step_mean_after_250_us']:.0f} us")
    print(f"  flat-road table points solved: {s['points_2_250']:.0f} in steps 2-250, {s['points_after_250']:.0f} "
          f"after; a step that solves one {s['step_with_point_us']:.0f} us, one that does not "
          f"{s['step_without_point_us']:.0f} us (medians)", flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=Path, default=None, help="the FMU (default: the build cache's, built if missing)")
    parser.add_argument("--runs", type=int, default=5, help="fresh processes per seeded case (median)")
    parser.add_argument("--cold-runs", type=int, default=1, help="fresh processes without the carried cache (0: skip)")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--inputs", default="constant,wave",
                        help="axle inputs of the seeded runs: constant (0.30 m, 8 m/s) and/or wave (2 mm, 5 Hz)")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON line at the end")
    args = parser.parse_args(argv)
    fmu = args.fmu or default_fmu()
    with zipfile.ZipFile(fmu) as zf:
        carried = [n for n in zf.namelist() if n.startswith(f"resources/{CARRIED_CACHE}/")]
    print(f"FMU {fmu}: {fmu.stat().st_size / 1e6:.2f} MB, {len(carried)} carried compile-cache files", flush=True)
    figures = {}
    seeded = "seeded" if carried else "no carried cache"
    for inputs in args.inputs.split(","):
        label = f"{seeded}, {inputs} inputs"
        figures[label] = summary([fresh_run(fmu, args.steps, inputs) for _ in range(args.runs)])
        report(label, figures[label])
    if args.cold_runs > 0 and carried:
        with tempfile.TemporaryDirectory(prefix="tire_first_use_fmu_") as tmp:
            cold = without_compile_cache(fmu, tmp)
            figures["cold"] = summary([fresh_run(cold, args.steps) for _ in range(args.cold_runs)])
        report("cold (the FMU without its carried cache: a host that does not match the build's)", figures["cold"])
    first = figures[next(iter(figures))]
    ok = first["to_first_step"] <= GOAL_FIRST_STEP_S
    print(f"verdict: first step in {first['to_first_step']:.2f} s (goal <= {GOAL_FIRST_STEP_S:g} s): "
          f"{'MET' if ok else 'NOT MET'}; compilations in a fresh process: {first['misses']:.0f}")
    for label, s in figures.items():
        if label != "cold":
            print(f"verdict ({label}): steps 2-250 cost {s['step_mean_2_250_us'] / s['step_mean_after_250_us']:.2f} x "
                  f"the later ones (means)")
    if args.json:
        print(json.dumps(figures, separators=(",", ":")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
