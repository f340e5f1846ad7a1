"""``tire-fmu tir export|read``: TeimOrbit ``.tir`` tire property files (``tire_fmu/parameters/tir.py``)."""

from __future__ import annotations

import json
import sys


def add_subcommands(subparsers) -> None:
    """Add ``tir`` to the main CLI's sub-parser group (sets ``func``)."""
    p = subparsers.add_parser(
        "tir", help=".tir tire property files: export a parameter set, read one (what was used, mapped, ignored)",
        description="export: write a parameter set as a TeimOrbit .tir (SI units; read back bit for bit). read: "
                    "load a .tir as the ring model would (a ring file, or an MF 6.1 / MF-Swift file mapped onto a "
                    "base set) and print which entries were used, mapped, checked, left to `tire-fmu identify tir` "
                    "and ignored.")
    p.set_defaults(func=cmd_tir)
    sub = p.add_subparsers(dest="tir_command", required=True, metavar="ACTION")
    e = sub.add_parser("export", help="write SET (built-in name, TOML or .tir) as FILE.tir")
    e.add_argument("set", metavar="SET")
    e.add_argument("file", metavar="FILE.tir")
    e.add_argument("--fnomin", type=float, default=4000.0,
                   help="FNOMIN [N] of the informational VERTICAL_STIFFNESS entry (default 4000)")
    e.add_argument("--longvl", type=float, default=60 / 3.6, help="LONGVL [m/s] (default 16.67, 60 km/h)")
    e.set_defaults(tir_func=cmd_export)
    r = sub.add_parser("read", help="read FILE.tir and print its report")
    r.add_argument("file", metavar="FILE.tir")
    r.add_argument("--base", default=None, help="set supplying what an MF file does not give "
                                                "(default thesis_205_55R16_identified)")
    r.add_argument("--json", action="store_true", help="print the report as one JSON line")
    r.set_defaults(tir_func=cmd_read)


def cmd_tir(args) -> int:
    """``tire-fmu tir ACTION``: run the action's command; returns the exit code."""
    return args.tir_func(args)


def cmd_export(args) -> int:
    """``tire-fmu tir export SET FILE.tir``."""
    from ..studies.identify.tir import export_tir

    if not str(args.file).lower().endswith(".tir"):
        raise ValueError(f"output file {args.file!r} must end in .tir")
    path = export_tir(args.set, args.file, fnomin=args.fnomin, speed=args.longvl)
    print(f"wrote {path}", file=sys.stderr)
    return 0


def cmd_read(args) -> int:
    """``tire-fmu tir read FILE.tir``."""
    from ..parameters import DEFAULT_SET
    from ..parameters.tir import tir_parameters

    params, report = tir_parameters(args.file, base=args.base or DEFAULT_SET)
    if args.json:
        print(json.dumps({"parameters": params.as_dict(), "report": report.as_dict()}, separators=(",", ":")))
    else:
        print("\n".join(report.lines()))
    return 0
