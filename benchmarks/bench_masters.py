"""Developer benchmark behind ``tire-fmu bench --only masters`` (issue 23): one or more TireRing FMUs (e.g. a build
before and after a change of the native layer) stepped in ecospy and in libcosim (last-value observer), each run in
a fresh process, interleaved; per FMU and road the median wall and CPU time per step and the median of the per-pair
libcosim / ecospy ratios.

Usage: ``python benchmarks/bench_masters.py [--fmu A.fmu --fmu B.fmu] [--road rough|flat] [--steps 2000]
[--pairs 4] [--tires 1]`` (default: the build cache's FMU, both roads).  With ``TIRE_FMU_PROFILE=1`` set, each
run's FMU also prints its call profile (``fmu_build/native/fmi2_python.c``) to stderr (not shown here).
"""

from __future__ import annotations

import argparse
import statistics

from tire_fmu.studies.bench import ROUGH_ROAD
from tire_fmu.studies.bench_cosim import axle_height, run_master

ROADS = {"rough": ROUGH_ROAD, "flat": ""}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", action="append", help="an FMU (repeatable; default: the build cache's)")
    ap.add_argument("--road", action="append", choices=sorted(ROADS), help="road (repeatable; default: both)")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--pairs", type=int, default=4)
    ap.add_argument("--tires", type=int, default=1)
    args = ap.parse_args()
    if not args.fmu:
        from tire_fmu.simulation.fmu_cache import ensure_fmu

        args.fmu = [str(ensure_fmu())]
    for road in args.road or ["rough", "flat"]:
        z = axle_height(ROADS[road])
        runs = {(f, m): [] for f in args.fmu for m in ("ecospy", "libcosim")}
        for _ in range(args.pairs):                       # interleaved: every FMU and master sees the same load
            for f, m in runs:
                runs[(f, m)].append(run_master(m, f, args.steps, args.tires, z, ROADS[road]))
        for f in args.fmu:
            e, c = runs[(f, "ecospy")], runs[(f, "libcosim")]
            line = [f"{road:5s} {f}"]
            for k in ("wall_us", "cpu_us"):
                line.append(f"{k[:-3]}: ecospy {statistics.median(r[k] for r in e):7.1f} us, libcosim "
                            f"{statistics.median(r[k] for r in c):7.1f} us, ratio "
                            f"{statistics.median(b[k] / a[k] for a, b in zip(e, c)):.2f}")
            print("\n   ".join(line), flush=True)


if __name__ == "__main__":
    main()
