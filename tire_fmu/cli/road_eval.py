"""``tire-fmu road-eval FILE.crg [--uv]``: evaluate an OpenCRG road like the ASAM reference API's evaluation demo.

Reads "a b" lines from stdin -- world x y [m], or road u v [m] with ``--uv`` -- and prints "a b z" lines (z [m];
``nan`` where the road's border mode 0 gives no value).  Blank lines and ``#`` lines are skipped; a line that is
not two numbers is an error naming its line number.
"""

from __future__ import annotations

import sys


def add_subcommands(subparsers) -> None:
    """Add ``road-eval`` to the main CLI's sub-parser group (sets ``func``)."""
    r = subparsers.add_parser("road-eval", help="z of an OpenCRG road at 'x y' (or 'u v') lines from stdin")
    r.add_argument("file", help="the OpenCRG file (.crg)")
    r.add_argument("--uv", action="store_true", help="the lines are road coordinates u v [m] (default: world x y)")
    r.set_defaults(func=cmd_road_eval)


def read_pairs(lines, source: str = "stdin"):
    """The (n, 2) float array of the "a b" lines; ValueError naming the line of a malformed one."""
    import numpy as np                  # here, not at import: the CLI's --help stays light (tests/cli/test_startup)

    pairs = []
    for k, line in enumerate(lines, 1):
        text = line.split("#")[0].strip()
        if not text:
            continue
        parts = text.replace(",", " ").split()
        try:
            if len(parts) != 2:
                raise ValueError
            pairs.append((float(parts[0]), float(parts[1])))
        except ValueError:
            raise ValueError(f"{source}: line {k}: {line.strip()!r} is not two numbers 'a b'") from None
    return np.asarray(pairs, dtype=float).reshape(-1, 2)


def cmd_road_eval(args) -> int:
    from ..roads.crg import read_crg

    road = read_crg(args.file)
    ab = read_pairs(sys.stdin)
    z = road.eval_uv(ab[:, 0], ab[:, 1]) if args.uv else road.eval_xy(ab[:, 0], ab[:, 1])
    out = sys.stdout
    for (a, b), zi in zip(ab, z):
        out.write(f"{float(a):.17g} {float(b):.17g} {float(zi):.17g}\n")
    return 0
