"""The ASAM reference C API's z of the OpenCRG samples: points, the live C build, the committed table.

``python tests/roads/crg_reference.py --write OPENCRG_DIR`` builds ``c-api/baselib`` of an OpenCRG checkout
(``fetch github:asam-ev/OpenCRG``; gcc, ``make lib CFLGS="-O2 -std=gnu99 -Iinc"``: the sources' ``//`` comments
do not pass the makefile's ``-ansi``), links ``crgref.c`` (a 20-line driver: crgLoaderReadFile, crgCheck,
crgDataSetModifiersApply, a contact point without history, then crgEvaluv2z / crgEvalxy2z per stdin line, as the
demo crgEvalz does, printed with 17 digits) and writes ``data/crg_reference.csv.gz``: file, mode (uv/xy), a, b, z.
"""

from __future__ import annotations

import gzip
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "data" / "crg-txt"
TABLE = HERE / "data" / "crg_reference.csv.gz"
BELGIAN = HERE.parents[1] / "tire_fmu" / "roads" / "data" / "belgian_block.crg"
DRIVER = r'''
#include <stdio.h>
#include <string.h>
#include "crgBaseLib.h"
int main(int argc, char** argv) {
    int id, cp, uv, ok; double a, b, z;
    if (argc < 3) return 2;
    crgMsgSetLevel(dCrgMsgLevelNone);
    if ((id = crgLoaderReadFile(argv[1])) <= 0 || !crgCheck(id)) return 1;
    crgDataSetModifiersApply(id);
    if ((cp = crgContactPointCreate(id)) < 0) return 1;
    crgContactPointSetHistory(cp, 0);
    uv = !strcmp(argv[2], "uv");
    while (scanf("%lf %lf", &a, &b) == 2) {
        z = 0.0;
        ok = uv ? crgEvaluv2z(cp, a, b, &z) : crgEvalxy2z(cp, a, b, &z);
        if (ok) printf("%.17g %.17g %.17g\n", a, b, z); else printf("%.17g %.17g nan\n", a, b);
    }
    return 0;
}
'''


def sample_files() -> list[Path]:
    """Every sample that loads (the bad include excluded) and the belgian block."""
    return sorted(p for p in DATA.glob("*.crg") if p.name != "testOptionBorderMode.crg") + [BELGIAN]


def points(road, n_random: int = 150, seed: int = 0) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Test points of a road: (u, v) on a grid over the road and half its length/width beyond (the borders and
    corners included) and random ones; (x, y) the images of those and random world points around the road."""
    rng = np.random.default_rng(seed)
    length, width = road.u1 - road.u0, max(road.v[-1] - road.v[0], 1.0)
    uu = np.r_[road.u0 + length / 10 * np.arange(-3, 14), road.u0, road.u1]
    vv = np.r_[road.v[0] + width / 8 * np.arange(-3, 12), road.v_first, road.v_last, road.v]
    U, V = np.meshgrid(uu, vv)
    u = np.r_[U.ravel(), rng.uniform(road.u0 - 0.3 * length, road.u1 + 0.3 * length, n_random)]
    v = np.r_[V.ravel(), rng.uniform(road.v[0] - 0.5 * width, road.v[-1] + 0.5 * width, n_random)]
    x, y = road.uv_to_xy(u, v)
    x = np.r_[x, rng.uniform(road.x.min() - 3, road.x.max() + 3, n_random)]
    y = np.r_[y, rng.uniform(road.y.min() - 3, road.y.max() + 3, n_random)]
    return {"uv": (u, v), "xy": (x, y)}


def build_reference(opencrg: Path, work: Path) -> Path:
    """Build the C API of an OpenCRG checkout and the driver; returns the driver's path."""
    base = opencrg / "c-api" / "baselib"
    subprocess.run(["make", "-s", "lib", "CFLGS=-O2 -std=gnu99 -w -Iinc"], cwd=base, check=True,
                   capture_output=True)
    (work / "crgref.c").write_text(DRIVER)
    exe = work / "crgref"
    subprocess.run(["gcc", "-O2", f"-I{base / 'inc'}", str(work / "crgref.c"), str(base / "lib" / "libOpenCRG.a"),
                    "-lm", "-o", str(exe)], check=True, capture_output=True)
    return exe


def reference_z(exe: Path, path: Path, mode: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z of the C API at the points (a, b) (NaN where it gives none); runs in the file's folder (its includes
    are relative to the working directory there)."""
    text = "".join(f"{float(p)!r} {float(q)!r}\n" for p, q in zip(a, b))
    out = subprocess.run([str(exe), path.name, mode], input=text, capture_output=True, text=True, check=True,
                         cwd=path.parent).stdout.split("\n")
    return np.array([float(line.split()[2]) for line in out if line.strip()])


def write_table(exe: Path) -> None:
    from tire_fmu.roads.crg import read_crg

    rows = ["file,mode,a,b,z"]
    for path in sample_files():
        for mode, (a, b) in points(read_crg(path)).items():
            z = reference_z(exe, path, mode, a, b)
            rows += [f"{path.name},{mode},{p!r},{q!r},{r!r}" for p, q, r in zip(a.tolist(), b.tolist(), z.tolist())]
    with gzip.open(TABLE, "wt", newline="\n") as fh:
        fh.write("\n".join(rows) + "\n")


def read_table() -> dict[tuple[str, str], np.ndarray]:
    """{(file name, mode): (n, 3) array of a, b, z} of the committed table."""
    out: dict[tuple[str, str], list] = {}
    with gzip.open(TABLE, "rt") as fh:
        next(fh)
        for line in fh:
            name, mode, *vals = line.strip().split(",")
            out.setdefault((name, mode), []).append([float(v) for v in vals])
    return {k: np.asarray(v) for k, v in out.items()}


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] != "--write":
        sys.exit("usage: python tests/roads/crg_reference.py --write OPENCRG_DIR")
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        write_table(build_reference(Path(sys.argv[2]), Path(tmp)))
    print(f"wrote {TABLE}")
