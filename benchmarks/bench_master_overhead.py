"""Developer benchmark (issue 23 item 4): the project master's own cost per communication step, alone.

The full vehicle's SSP package (written once, the rough-road scenario's body and tires) is run in
:class:`tire_fmu.simulation.vehicle.ProjectMaster` with every fmi2DoStep / fmi2GetReal / fmi2SetReal of the stepping
loop replaced by a C function that only returns fmi2OK (compiled here with gcc), so the loop's wall time is the
master's alone: its Python, the ctypes calls, the exchange's copies and the record (no FMU work, warm caches).
The instances are real and initialised; the no-op replaces the functions the master calls (through
``FmuRunner.c_function``, and fmpy's ctypes functions, which an older master called through fmpy's wrappers, so a
checkout of an earlier version on ``PYTHONPATH`` is measured the same way).

Usage: ``python benchmarks/bench_master_overhead.py [--runs 3] [--duration 3.0] [--threads 1]``; prints each run's
and the median time per step [us].  ``tire-fmu bench --only vehicle_master`` gives the master's cost on the real
FMUs (stepping time minus the FMUs' call times of the C layer's profile).
"""

from __future__ import annotations

import argparse
import ctypes
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

NOOP = "int tire_fmu_noop(void *a, void *b, void *c, void *d) { (void)a; (void)b; (void)c; (void)d; return 0; }\n"
HOT = ("fmi2DoStep", "fmi2GetReal", "fmi2SetReal")


def noop_address(folder: Path) -> tuple[ctypes.CDLL, int]:
    """Compile the no-op and return its library (keep it loaded) and its address."""
    src, lib = folder / "noop.c", folder / "libnoop.so"
    src.write_text(NOOP)
    subprocess.run(["gcc", "-O2", "-shared", "-fPIC", str(src), "-o", str(lib)], check=True)
    dll = ctypes.CDLL(str(lib))
    return dll, ctypes.cast(dll.tire_fmu_noop, ctypes.c_void_p).value


def package(folder: Path) -> Path:
    """The SSP package of the rough-road vehicle scenario (``scenarios/vehicle_rough_road.toml``'s settings)."""
    import tomllib

    from tire_fmu.scenarios import resolve_path
    from tire_fmu.scenarios.vehicle import scenario_settings
    from tire_fmu.studies.bench_cosim import VEHICLE_SCENARIO
    from tire_fmu.simulation.vehicle import write_vehicle_package

    settings = scenario_settings(tomllib.loads(resolve_path(VEHICLE_SCENARIO).read_text()), folder)
    return write_vehicle_package(folder / "vehicle_ssp", settings["body"], settings["tire"], 3.0).parent


def run_once(pkg: Path, address: int, duration: float, threads: int) -> float:
    """One run of the master with the no-op FMI functions; its stepping wall time per step [us]."""
    from tire_fmu.scenarios.vehicle import SIGNALS
    from tire_fmu.simulation import vehicle
    from tire_fmu.simulation.fmu_runner import FmuRunner

    if hasattr(FmuRunner, "c_function"):       # the master's calls, built when it is made
        FmuRunner.c_function = lambda self, function, *a, **k: ctypes.CFUNCTYPE(ctypes.c_int)(address)
    pm = vehicle.ProjectMaster(pkg, threads=threads)
    initialise = pm.initialise

    def initialise_then_noop():                # fmpy's functions after a real initialisation
        wall = initialise()
        for runner in pm.runners.values():
            functions = runner.fmu._functions
            for name in HOT:
                fn = ctypes.CFUNCTYPE(ctypes.c_int)(address)
                fn.argtypes, fn.restype = functions[name].argtypes, ctypes.c_int
                functions[name] = fn
        return wall

    pm.initialise = initialise_then_noop
    try:
        record = [name for name, _col, _unit in SIGNALS]
        out = pm.run(duration, 1e-3, sorted(record, key=lambda s: pm.order.index(s.split(".")[0])))
    finally:
        pm.close()
    return 1e6 * out["stepping_s"] / round(duration / 1e-3)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--one", nargs=3, help=argparse.SUPPRESS)          # package, no-op library, (internal)
    args = ap.parse_args()
    if args.one:
        _dll, address = noop_address(Path(args.one[1]))
        print(run_once(Path(args.one[0]), address, args.duration, args.threads))
        return
    with tempfile.TemporaryDirectory(prefix="tire_master_overhead_") as tmp:
        pkg = package(Path(tmp))
        values = []
        for k in range(args.runs):              # a fresh process each (the monkeypatch stays in it)
            proc = subprocess.run([sys.executable, __file__, "--duration", str(args.duration), "--threads",
                                   str(args.threads), "--one", str(pkg), tmp, "x"], capture_output=True, text=True)
            if proc.returncode != 0:
                raise SystemExit(proc.stderr[-2000:])
            values.append(float(proc.stdout.split()[-1]))
            print(f"run {k}: {values[-1]:.2f} us per step", flush=True)
    print(f"the project master alone (no-op FMI calls), median of {args.runs}: {statistics.median(values):.2f} us "
          "per step")


if __name__ == "__main__":
    main()
