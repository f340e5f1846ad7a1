"""The compile cache of the kernels survives a move of the package (a new FMU extraction, a renamed package)."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import tire_fmu

PROBE = r"""
import importlib, json, sys
pkg = importlib.import_module(sys.argv[1])
contact = importlib.import_module(sys.argv[1] + ".physics.contact")
params = importlib.import_module(sys.argv[1] + ".parameters").load_parameter_set().replace(n_nodes=120, n_modes=12)
Fz = contact.ContactSolver(params).solve(params.R + params.h0 - 0.012).Fz if sys.argv[2] == "solve" else None
k = importlib.import_module(sys.argv[1] + ".physics.contact_kernel").solve_kernel
print(json.dumps({"Fz": Fz, "hits": sum(k.stats.cache_hits.values()), "misses": sum(k.stats.cache_misses.values()),
                  "path": k._cache.cache_path}))
"""


def _copy_package(dest: Path, name: str) -> None:
    src = Path(tire_fmu.__file__).parent
    target = dest / name
    target.mkdir(parents=True)
    shutil.copy2(src / "__init__.py", target / "__init__.py")
    for part in ("interface.py", "parameters", "numerics", "roads", "physics"):
        if (src / part).is_dir():
            shutil.copytree(src / part, target / part, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src / part, target / part)


def _probe(root: Path, name: str, cache: Path, solve: bool = True) -> dict:
    env = dict(os.environ, TIRE_FMU_NUMBA_CACHE=str(cache), PYTHONPATH=str(root))
    env.pop("NUMBA_DISABLE_JIT", None)
    p = subprocess.run([sys.executable, "-c", PROBE, name, "solve" if solve else "import"], cwd=root, env=env, capture_output=True, text=True,
                       timeout=600, check=False)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_a_moved_package_loads_the_compiled_kernels_and_a_renamed_one_compiles_its_own(tmp_path):
    cache = tmp_path / "cache"
    _copy_package(tmp_path / "a", "tire_copy")
    _copy_package(tmp_path / "b", "tire_copy")
    _copy_package(tmp_path / "c", "tire_other")
    first = _probe(tmp_path / "a", "tire_copy", cache)            # compiles into the empty cache
    second = _probe(tmp_path / "b", "tire_copy", cache)           # the same build extracted to another folder
    assert first["misses"] >= 1 and second["misses"] == 0 and second["hits"] >= 1
    assert first["path"] == second["path"] and Path(first["path"]).parent == cache
    assert second["Fz"] == first["Fz"]
    other = _probe(tmp_path / "c", "tire_other", cache)           # another package name: entries of its own
    assert other["path"] != first["path"] and other["Fz"] == first["Fz"]
    # an edited kernel file is another cache entry, never stale code
    f = tmp_path / "b" / "tire_copy" / "physics" / "tread.py"
    f.write_text(f.read_text() + "\n# edited\n")
    third = _probe(tmp_path / "b", "tire_copy", cache, solve=False)
    assert third["path"] != first["path"]


# ---- seeding the cache from the one an FMU carries (issue 21: first use fast) ------------------------------------
def _carried(tmp_path: Path) -> Path:
    """A carried cache for this package's digest: two functions, one with two specialisations."""
    from tire_fmu.numerics import _jit

    carried = tmp_path / "numba_cache"
    folder = carried / _jit.package_digest()
    folder.mkdir(parents=True)
    for name, data in {"tread.f-10.py311.nbi": b"index f", "tread.f-10.py311.1.nbc": b"f1",
                       "tread.f-10.py311.2.nbc": b"f2", "road.g-20.py311.nbi": b"index g",
                       "road.g-20.py311.1.nbc": b"g1"}.items():
        (folder / name).write_bytes(data)
    return carried


def test_seed_cache_copies_missing_entries_and_keeps_the_users_own(tmp_path, monkeypatch):
    from tire_fmu.numerics import _jit

    carried = _carried(tmp_path)
    monkeypatch.setenv("TIRE_FMU_NUMBA_CACHE", str(tmp_path / "root"))
    target = tmp_path / "root" / _jit.package_digest()
    target.mkdir(parents=True)
    (target / "road.g-20.py311.nbi").write_bytes(b"the user's index")          # compiled here: never replaced
    (target / "road.g-20.py311.1.nbc").write_bytes(b"the user's data")
    assert _jit.seed_cache(carried) == 3                                        # f's index and its two data files
    assert {p.name: p.read_bytes() for p in target.iterdir()} == {
        "tread.f-10.py311.nbi": b"index f", "tread.f-10.py311.1.nbc": b"f1", "tread.f-10.py311.2.nbc": b"f2",
        "road.g-20.py311.nbi": b"the user's index", "road.g-20.py311.1.nbc": b"the user's data"}
    assert _jit.seed_cache(carried) == 0                                        # seeded once; no temporary left


def test_seed_cache_of_another_build_or_into_an_unwritable_root_does_nothing(tmp_path, monkeypatch):
    from tire_fmu.numerics import _jit

    carried = _carried(tmp_path)
    (tmp_path / "file").write_text("not a folder")
    monkeypatch.setenv("TIRE_FMU_NUMBA_CACHE", str(tmp_path / "file" / "root"))  # cannot be created
    assert _jit.seed_cache(carried) == 0
    monkeypatch.setenv("TIRE_FMU_NUMBA_CACHE", str(tmp_path / "root"))
    other = tmp_path / "other"
    other.mkdir()
    (carried / _jit.package_digest()).rename(other / "0123456789abcdef0123")      # another build's entries
    assert _jit.seed_cache(other) == 0 and not (tmp_path / "root").exists()     # not this package's digest
    assert _jit.seed_cache(tmp_path / "missing") == 0
