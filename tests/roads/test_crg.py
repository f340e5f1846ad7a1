"""OpenCRG roads against the ASAM reference C API (OpenCRG 1.2.0, c-api/baselib) on the ASAM sample files.

The committed table ``data/crg_reference.csv.gz`` holds the C API's z at fixed (u, v) and (x, y) points of every
sample (grid points over the road and half its size beyond, the borders and corners, random points; written by
``tests/roads/crg_reference.py --write OPENCRG_DIR``, which builds the C API).  Measured on the 17 samples:
max |dz| <= 1.1e-15 m at (u, v), <= 1.1e-12 m at (x, y) (the belgian block; rounding in the reference-line
search).  Tolerance 1e-9 m: far below any road's resolution, far above double rounding.  With ``OPENCRG_DIR`` set
(an OpenCRG checkout, gcc and make) the test also builds the C API and compares at 1000 more random points each.
"""

from __future__ import annotations

import io
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import crg_reference as ref  # noqa: E402

from tire_fmu.roads.crg import CrgError, crg_grid_profile, read_crg  # noqa: E402
from tire_fmu.roads.profiles import GridProfile, profile_from_spec  # noqa: E402

TOL = 1e-9     # [m], see the module text


def _max_dz(z_ref: np.ndarray, z: np.ndarray) -> float:
    assert np.array_equal(np.isnan(z_ref), np.isnan(z)), "NaN (no value) at other points than the C API"
    ok = ~np.isnan(z_ref)
    return float(np.max(np.abs(z_ref[ok] - z[ok]))) if ok.any() else 0.0


@pytest.mark.parametrize("path", ref.sample_files(), ids=lambda p: p.name)
def test_agrees_with_the_reference_c_api_table(path):
    table = ref.read_table()
    road = read_crg(path)
    for mode, evaluate in (("uv", road.eval_uv), ("xy", road.eval_xy)):
        a, b, z_ref = table[(path.name, mode)].T
        assert len(a) > 300
        dz = _max_dz(z_ref, evaluate(a, b))
        print(f"{path.name} {mode}: max |dz| = {dz:.3g} m over {len(a)} points")
        assert dz <= TOL


@pytest.mark.skipif(not os.environ.get("OPENCRG_DIR") or not shutil.which("gcc"),
                    reason="set OPENCRG_DIR to an OpenCRG checkout (fetch github:asam-ev/OpenCRG) to build the C API")
def test_agrees_with_the_live_reference_c_api(tmp_path):
    src = Path(os.environ["OPENCRG_DIR"])
    shutil.copytree(src / "c-api", tmp_path / "c-api")
    exe = ref.build_reference(tmp_path, tmp_path)
    for path in ref.sample_files():
        road = read_crg(path)
        for mode, (a, b) in ref.points(road, n_random=1000, seed=7).items():
            z = road.eval_uv(a, b) if mode == "uv" else road.eval_xy(a, b)
            assert _max_dz(ref.reference_z(exe, path, mode, a, b), z) <= TOL, (path.name, mode)


def test_format_values():
    """Values of the format's documentation and the sample headers, read back."""
    straight = read_crg(ref.DATA / "handmade_straight.crg")       # 23 x 7 grid, v = -1.5 .. 1.5 by 0.5
    assert (straight.nu, len(straight.v), straight.du) == (23, 7, 1.0)
    np.testing.assert_allclose(straight.v, np.linspace(-1.5, 1.5, 7))
    # default modifiers: the start of the right border (u = 0, v = -1.5) moved to x = y = z = 0, heading 0
    x, y = straight.uv_to_xy([0.0], [-1.5])
    assert abs(x[0]) < 1e-12 and abs(y[0]) < 1e-12 and abs(straight.eval_uv([0.0], [-1.5])[0]) < 1e-12
    belgian = read_crg(ref.BELGIAN)                                # binary KRBI: 1001 x 341, 1 cm grid
    assert (belgian.nu, len(belgian.v)) == (1001, 341)
    assert belgian.u0 == 730.0 and abs(belgian.u1 - 740.0) < 1e-9
    # the heading channel integrated: the line turns from 2.6528 to 2.3053 rad (header) = -0.3475 rad here
    assert abs((belgian.phi[-1] - belgian.phi[0]) - (2.3053245544433594 - 2.6527974605560303)) < 1e-6


def test_bad_files_name_file_line_and_what(tmp_path):
    with pytest.raises(CrgError, match=r"testOptionBorderMode\.crg: line \d+: included OpenCRG file "
                                       r"'../../../crg-txt/handmade_sloped_opt.crg' does not exist"):
        read_crg(ref.DATA / "testOptionBorderMode.crg")
    text = (ref.DATA / "handmade_straight.crg").read_text()
    bad = tmp_path / "typo.crg"
    bad.write_text(text.replace("REFERENCE_LINE_INCREMENT", "REFERENCE_LINE_INCREMNT"))
    with pytest.raises(CrgError, match=r"typo\.crg: line \d+: unknown \$ROAD_CRG entry 'REFERENCE_LINE_INCREMNT' "
                                       r"\(did you mean 'REFERENCE_LINE_INCREMENT'\?\)"):
        read_crg(bad)
    bad.write_text(text.replace("REFERENCE_LINE_INCREMENT = 1.0", "REFERENCE_LINE_INCREMENT = one"))
    with pytest.raises(CrgError, match=r"line \d+: REFERENCE_LINE_INCREMENT = 'one' is not a number"):
        read_crg(bad)
    raw = ref.BELGIAN.read_bytes()
    cut = raw.index(b"$$$$")
    cut = raw.index(b"\n", cut) + 1 + 1368 * 500              # record 501 (342 channels x 4 bytes), its phi
    (tmp_path / "damaged.crg").write_bytes(raw[:cut] + b"\x7f\xc0\x00\x00" + raw[cut + 4:])
    with pytest.raises(CrgError, match=r"damaged\.crg: data record 501: reference line phi is missing \(NaN\)"):
        read_crg(tmp_path / "damaged.crg")
    with pytest.raises(CrgError, match="does not exist"):
        profile_from_spec("crg:no/such/road.crg")


@pytest.mark.parametrize("name", ["handmade_straight.crg", "handmade_curved_banked_sloped.crg"])
def test_world_road_is_the_crg_road(name):
    """road_profile = "crg:PATH" is a GridProfile whose z(x, y) is the CRG road's: exact on a straight road,
    at the world grid's nodes on a curved one (between them, bilinear)."""
    path = ref.DATA / name
    profile = profile_from_spec(f"crg:{path}")
    assert type(profile) is GridProfile
    road = read_crg(path)
    X, Y = np.meshgrid(profile.xs[::3], profile.ys[::2], indexing="ij")
    z_grid = np.array([profile.height_slope(a, b)[0] for a, b in zip(X.ravel(), Y.ravel())])
    assert np.max(np.abs(z_grid - road.eval_xy(X.ravel(), Y.ravel()))) <= TOL
    if name == "handmade_straight.crg":       # straight: exact between the nodes too
        rng = np.random.default_rng(3)
        x, y = rng.uniform(0, 22, 200), rng.uniform(-1.4, 1.4, 200) + 1.5
        z_grid = np.array([profile.height_slope(a, b)[0] for a, b in zip(x, y)])
        assert np.max(np.abs(z_grid - road.eval_xy(x, y))) <= TOL
    assert crg_grid_profile(path).Z.shape == profile.Z.shape


def test_road_eval_cli(monkeypatch, capsys):
    from tire_fmu.cli.main import main

    road = read_crg(ref.DATA / "handmade_curved_banked_sloped.crg")
    for flag, evaluate in (([], road.eval_xy), (["--uv"], road.eval_uv)):
        monkeypatch.setattr(sys, "stdin", io.StringIO("3 0.5\n# comment\n\n10.25 -1\n"))
        assert main(["road-eval", str(ref.DATA / "handmade_curved_banked_sloped.crg"), *flag]) == 0
        rows = np.array([[float(t) for t in line.split()] for line in capsys.readouterr().out.splitlines()])
        np.testing.assert_array_equal(rows[:, 2], evaluate(rows[:, 0], rows[:, 1]))
    monkeypatch.setattr(sys, "stdin", io.StringIO("3 0.5\n1 2 3\n"))
    assert main(["road-eval", str(ref.DATA / "handmade_straight.crg")]) == 2
    assert "stdin: line 2: '1 2 3' is not two numbers" in capsys.readouterr().err
