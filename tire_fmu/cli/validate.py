"""``tire-fmu validate``: FMI 2.0 compliance report of an FMU (non-zero exit on failure)."""

from __future__ import annotations

import argparse
import zipfile
from pathlib import Path

#: The FMU ``tire-fmu build`` writes by default, validated when no FMU is named.
BUILT_FMU = Path("dist") / "TireRing.fmu"


def add_subcommands(subparsers) -> None:
    """Add ``validate`` to the main CLI's sub-parser group (sets ``func``)."""
    p = subparsers.add_parser(
        "validate", help="FMI 2.0 compliance checks of an FMU (non-zero exit on failure)",
        description="Run the compliance checks (fmpy validation, XSD, units, FMI call statuses, "
                    "reset/state/instances, bad-input matrix) and print one line per check. Without an FMU: "
                    f"{BUILT_FMU} if it exists (what 'tire-fmu build' writes), else the FMU of the current "
                    "sources from the build cache (built on first use).")
    add_arguments(p)
    p.set_defaults(func=cmd_validate)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``tire-fmu validate``."""
    parser.add_argument("fmu", nargs="?", default=None,
                        help=f"FMU to validate (default: {BUILT_FMU} if it exists, else the cached build of the "
                             "current sources)")
    parser.add_argument("--memory-steps", type=int, default=0,
                        help="also run N communication steps and check RSS growth (e.g. 100000)")
    parser.add_argument("--memory-bound-mib", type=float, default=4.0,
                        help="allowed RSS growth after warm-up [MiB] (default 4)")
    parser.add_argument("--parameters", metavar="SET", default=None,
                        help="instead of the FMU checks: run the FMU's initialisation checks on a parameter set "
                             "(a built-in name or a file) with the --set values, without an FMU; exit 1 with the "
                             "FMU's message if fmi2ExitInitializationMode would return fmi2Error (libcosim aborts "
                             "the process on that error: check a set before such a run)")
    parser.add_argument("--set", dest="assignments", action="append", default=[], metavar="NAME=VALUE",
                        help="with --parameters: a parameter or initial input as the master will set it "
                             "(repeatable), e.g. --set k_bz=2e5 --set axle_z=0.31")


def fmu_to_validate(arg: str | None) -> tuple[Path, str]:
    """The FMU to validate and a sentence saying which it is.

    Raises:
        FileNotFoundError: a named FMU that does not exist.
        ValueError: a named file that is not an FMU (not a zip archive with a modelDescription.xml).
    """
    if arg is not None:
        fmu = Path(arg)
        if not fmu.is_file():
            raise FileNotFoundError(f"{fmu}: no such file")
        if not zipfile.is_zipfile(fmu):
            raise ValueError(f"{fmu}: not an FMU (an FMU is a zip archive; this file is not one)")
        with zipfile.ZipFile(fmu) as z:
            if "modelDescription.xml" not in z.namelist():
                raise ValueError(f"{fmu}: not an FMU (the zip archive has no modelDescription.xml)")
        return fmu, f"validating {fmu}"
    if BUILT_FMU.is_file():
        return BUILT_FMU, f"validating {BUILT_FMU} (the FMU 'tire-fmu build' wrote; name another FMU to check it)"
    from ..simulation.fmu_cache import ensure_fmu

    print(f"no {BUILT_FMU}: using the FMU of the current sources from the build cache (building it if needed) ...",
          flush=True)
    fmu = ensure_fmu()
    return fmu, f"validating {fmu} (the cached build of the current sources)"


def cmd_validate(args: argparse.Namespace) -> int:
    """Entry point of ``tire-fmu validate``: one line per check, then the verdict; 0 only if every check passed."""
    if args.parameters is not None or args.assignments:
        return cmd_check_parameters(args)
    from ..simulation.validate import format_check, format_verdict, validate

    fmu, sentence = fmu_to_validate(args.fmu)
    print(sentence, flush=True)
    results = validate(fmu, memory_steps=args.memory_steps, memory_bound=int(args.memory_bound_mib * 2 ** 20),
                       progress=lambda r: print(format_check(r), flush=True))
    print(format_verdict(results))
    return 0 if all(r.passed for r in results) else 1


def cmd_check_parameters(args: argparse.Namespace) -> int:
    """``tire-fmu validate --parameters SET [--set NAME=VALUE ...]``: 0 if the FMU would initialise, else 1."""
    from ..parameters import DEFAULT_SET
    from ..simulation.validate import check_parameters

    assignments = {}
    for item in args.assignments:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--set {item!r}: expected NAME=VALUE, e.g. --set k_bz=2e5")
        assignments[name.strip()] = value.strip()
    ok, message, _ = check_parameters(args.parameters or DEFAULT_SET, assignments)
    print(f"{'OK' if ok else 'FAIL'}: {message}")
    return 0 if ok else 1
