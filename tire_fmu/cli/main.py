"""Command-line interface: tire-fmu run | modes | bench | build | validate | identify | sweep | road-eval.

Each sub-command is one module of this package with ``add_subcommands(subparsers)``, which adds its parser
and sets ``func``; :func:`main` parses and calls ``args.func(args)`` (the exit code).  A user's mistake (a bad
scenario file, a missing FMU, an impossible option) is one line on stderr and exit code 2; ``--debug`` shows
the traceback instead.
"""

from __future__ import annotations

import argparse
import sys

from . import bench, build, identify, modes, road_eval, run, sweep, tir, validate

#: The sub-command modules, in the order of ``tire-fmu --help``.
SUBCOMMANDS = (run, modes, bench, build, validate, identify, sweep, tir, road_eval)

#: The one-line description of ``tire-fmu --help`` (plain text: argparse prints it as it is).
DESCRIPTION = ("The coupled rigid-flexible ring tire model of the 205/55R16 thesis as an FMI 2.0 co-simulation FMU: "
               "scenario runs, the FMU's build and validation, identification and uncertainty studies.")

#: Exceptions that report a user's mistake (one line, exit 2); anything else is a bug and keeps its traceback.
USER_ERRORS = (ValueError, FileNotFoundError, RuntimeError)


def version() -> str:
    """The installed package's version (its metadata), else the source tree's ``tire_fmu.__version__``."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as dist_version

    try:
        return dist_version("tire-fmu")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree that is not installed
        from .. import __version__

        return __version__


def build_parser() -> argparse.ArgumentParser:
    """The ``tire-fmu`` argument parser with every sub-command."""
    p = argparse.ArgumentParser(prog="tire-fmu", description=DESCRIPTION,
                                epilog="Run 'tire-fmu COMMAND --help' for the options of a command.")
    p.add_argument("--version", action="version", version=f"tire-fmu {version()}")
    p.add_argument("--debug", action="store_true", help="show the full traceback of an error")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.add_subcommands(sub)
    for parser in sub.choices.values():     # --debug after the command too (tire-fmu run x.toml --debug)
        parser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                            help="show the full traceback of an error")
    return p


def main(argv=None) -> int:
    """Run ``tire-fmu`` with ``argv`` (default: the command line); returns the exit code (2 on a usage or
    input error)."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except USER_ERRORS as exc:
        if args.debug:
            raise
        message = " ".join(str(exc).split()) or type(exc).__name__
        print(f"tire-fmu: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
