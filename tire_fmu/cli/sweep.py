"""``tire-fmu sweep``: gPC/PCM or Monte Carlo sweeps of the LSU scenario (Ch. 7) over the FMU."""

from __future__ import annotations

import json
import sys
from pathlib import Path

#: The design methods of ``--method``: :data:`tire_fmu.studies.lsu_uq.SWEEP_METHODS` written out, because that
#: registry imports the UQ code (scipy.stats, ~0.5 s) and building the parser must stay cheap (``tire-fmu
#: --help`` in well under 0.5 s); tests/cli/test_cli.py checks that the two stay equal.
METHOD_CHOICES = ("pcm-indep", "tensor", "lhs", "random", "mcs")
STUDY_CHOICES = ("table7.3", "individual", "levels", "all")


def add_subcommands(subparsers) -> None:
    """Register ``tire-fmu sweep`` on the main CLI's subparsers (called by :mod:`tire_fmu.cli.main`)."""
    p = subparsers.add_parser(
        "sweep", help="gPC/PCM or Monte Carlo sweep of a scenario over the FMU, in parallel, resumable",
        description="Evaluate a stochastic LSU scenario (kind = lsu_uq, e.g. scenarios/pcm_lsu.toml) at the "
                    "points of a collocation design or a Monte Carlo sample, one FMU run per point, in worker "
                    "processes (or on a Dask cluster), storing each finished point at once (rerun to resume); "
                    "then fit the gPC expansion and print the statistics of RFV and RFV1H.")
    p.add_argument("scenario", help="scenario TOML (path or name in scenarios/), kind = lsu_uq")
    p.add_argument("--method", choices=METHOD_CHOICES, default=None,
                   help="collocation method, or mcs for Monte Carlo on the model (default: the scenario's)")
    p.add_argument("--order", type=int, default=None, help="gPC total order P (default: the scenario's, 5)")
    p.add_argument("--points", type=int, default=None,
                   help="number of points (random/lhs/mcs; pcm-indep has exactly N + 1)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: CPU count; 0: inline)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (runs on that cluster)")
    p.add_argument("--out", default=None, help="output folder (default: results/<scenario name>)")
    p.add_argument("--seed", type=int, default=None, help="seed of random/lhs/mcs designs (default: the scenario's)")
    p.add_argument("--backend", choices=("fmu", "python"), default=None,
                   help="fmu (default): each point one FMU run through fmpy; python: the plain model")
    p.add_argument("--level", type=float, default=None,
                   help="variance level: input ranges scaled to this fraction about the mean (Fig. 7.11)")
    p.add_argument("--random", default=None,
                   help="comma-separated random sources among Fz,RRoc (others at their means; Fig. 7.8)")
    p.add_argument("--dependence", choices=("comonotone", "gaussian_copula"), default=None,
                   help="RRoc-RRoc1H dependence: one germ (Sec. 7.3) or the Gaussian copula of [uq.dependence] "
                        "rank_correlation (default: the scenario's)")
    p.add_argument("--study", choices=STUDY_CHOICES, default=None,
                   help="run a whole study instead of one sweep: table7.3 (all designs of Table 7.3 + MC, "
                        "Figs. 7.5-7.7), individual (Fig. 7.8), levels (Fig. 7.11), all")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the JSON summary as the last line of stdout")
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    """``tire-fmu sweep``: run one sweep (or a study) and print its summary; returns the exit code."""
    # the sweep and UQ code (numpy, scipy.stats, the model) only when a sweep runs, not when the parser is built
    from ..scenarios.output import jsonable
    from ..simulation.executor import SweepError
    from ..studies import load_scenario, lsu_uq
    from .run import print_written

    spec = load_scenario(args.scenario)
    if spec["kind"] != "lsu_uq":
        raise ValueError(f"{args.scenario}: tire-fmu sweep needs a scenario of kind 'lsu_uq', not {spec['kind']!r}")
    if args.dependence:
        u = dict(spec.get("uq", {}))
        spec = dict(spec, uq=dict(u, dependence=dict(u.get("dependence", {}), model=args.dependence)))
    out = Path(args.out) if args.out else Path("results") / spec["name"]
    common = dict(workers=args.workers, scheduler=args.scheduler, backend=args.backend,
                  progress=not args.no_progress)
    try:
        if args.study:
            studies = ("table7.3", "individual", "levels") if args.study == "all" else (args.study,)
            summary = lsu_uq.run_studies(spec, out, studies, **common)
        else:
            random = tuple(s.strip() for s in args.random.split(",") if s.strip()) if args.random else None
            summary = lsu_uq.run_sweep(spec, out, method=args.method, order=args.order, points=args.points,
                                       seed=args.seed, level=args.level, random=random, **common)
    except KeyboardInterrupt:
        print(f"tire-fmu sweep: interrupted; finished points are stored under {out} (rerun to resume)",
              file=sys.stderr)
        return 130
    except SweepError as exc:
        print(f"tire-fmu sweep: error: {exc}", file=sys.stderr)
        return 2
    print_written(summary.get("files", {}))
    if args.json:
        sys.stdout.flush()
        print(json.dumps(jsonable(summary), separators=(",", ":")))
    else:
        for line in lsu_uq.format_summary(summary):
            print(line)
    return 0
