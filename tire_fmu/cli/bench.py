"""``tire-fmu bench``: benchmark figures against their goals (issue 13: the FMU's real-time factors, the rough-road
step, the overhead over a trivial FMU, thread scaling, first instantiation, the LSU evaluation and sweep)."""

from __future__ import annotations


def add_subcommands(subparsers) -> None:
    """Add ``bench`` to the main CLI's sub-parser group (sets ``func``)."""
    b = subparsers.add_parser(
        "bench", help="benchmark figures against their goals (real-time factors, rough road, overhead, threads, "
                      "first instantiation, LSU)",
        description="Measure the benchmark figures and print one table: figure, value, unit, goal and whether "
                    "the goal is met (about two minutes; --quick about one, --full adds the measured 2100-run "
                    "Monte Carlo sweep, about five).")
    b.add_argument("--quick", action="store_true",
                   help="fewer repetitions; no cold-cache instantiation and no Monte Carlo figure")
    b.add_argument("--full", action="store_true",
                   help="measure the 2100-run Monte Carlo LSU sweep on 2 workers instead of extrapolating it")
    b.add_argument("--only", metavar="NAMES",
                   help="comma-separated benchmarks to run (contact, cleat_python, cleat_fmu, rough_fmu, "
                        "slip_angle_fmu, trivial_ratio, threads, first_instantiation, lsu, monte_carlo, masters, "
                        "vehicle_threads, vehicle_threads_c, vehicle_rtf, vehicle_master)")
    b.add_argument("--json", action="store_true", help="print the figures as one JSON line instead of the table")
    b.add_argument("--profile", action="store_true", help="also print the top cProfile entries of the cleat run")
    b.set_defaults(func=cmd_bench)


def cmd_bench(args) -> int:
    """Run the benchmarks of :mod:`tire_fmu.studies.bench` and print their figures; returns the exit code."""
    from ..studies import bench, bench_cosim  # noqa: F401 - bench_cosim adds issue 23's benchmarks to bench's

    return bench.main(args)
