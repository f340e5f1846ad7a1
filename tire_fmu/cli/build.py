"""``tire-fmu build``: build the FMI 2.0 co-simulation FMUs."""

from __future__ import annotations

import argparse


def add_subcommands(subparsers) -> None:
    """Add ``build`` to the main CLI's sub-parser group (sets ``func``)."""
    p = subparsers.add_parser("build", help="build dist/TireRing.fmu (and the QuarterCar and Vehicle FMUs)",
                              description="Build the FMI 2.0 co-simulation FMUs on the project's FMI layer and "
                                          "post-process their modelDescription.xml (units, ranges, ModelStructure, GUID).")
    p.add_argument("--out", default="dist", help="output directory (default: dist/)")
    p.add_argument("--model", default="TireRing", choices=["TireRing", "QuarterCar", "Vehicle", "all"],
                   help="which FMU to build (default: TireRing)")
    p.add_argument("--parameter-set", default=None, metavar="NAME",
                   help="TireRing: the built-in parameter set whose values are the FMU's start values "
                        "(default: the default set); the FMU is written as TireRing_<NAME>.fmu")
    p.set_defaults(func=cmd_build)


def cmd_build(args: argparse.Namespace) -> int:
    """Build the FMU(s) and print their paths; returns the exit code."""
    from fmu_build.build import MODELS, build_fmu

    from ..simulation.validate import probe_state_capabilities

    models = list(MODELS) if args.model == "all" else [args.model]
    for model in models:
        parameter_set = args.parameter_set if model == "TireRing" else None
        print(build_fmu(args.out, model, probe=probe_state_capabilities, parameter_set=parameter_set))
    return 0
