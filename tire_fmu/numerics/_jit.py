"""Compilation of the contact kernels with numba, and a compile cache that survives FMU reloads.

The kernels (:mod:`~tire_fmu.physics.tread`, :mod:`~tire_fmu.physics.contact_newton`, :mod:`~tire_fmu.physics.contact`, the road sampling of :mod:`tire_fmu.roads.profiles`
(tabulated and random roads, boxes and steps), the rigid ring and its longitudinal terms of :mod:`.rigid_ring`
and :mod:`.longitudinal`, the model's communication step of :mod:`.ring_step`, and the vehicle body's step of
:mod:`.vehicle_body`, which the Vehicle FMU embeds) are compiled by numba on
first use with ``nogil=True`` (they run with the GIL released, so tire instances stepped from several threads run in
parallel), ``cache=True`` and ``error_model="numpy"`` (IEEE results for 0/0 as in the numpy code they replaced,
no exception branches in the loops).

Why a cache locator of our own: numba keys its cache directory by the *path* of the source file.  Inside an
FMU the package is extracted to a new temporary folder at every load (and the FMU builder renames the
embedded package per build), so numba's own locators would compile again at every instantiation (seconds).
:class:`_ContentCacheLocator` keys the cache by the *content* of the kernel files instead:

    <cache root>/<sha256 of the package name and the kernel files, 20 hex digits>/<module>.<function>-<line>.py3XY.{nbi,nbc}

where the root is ``$TIRE_FMU_NUMBA_CACHE``, else ``$TIRE_FMU_CACHE/numba``, else
``$XDG_CACHE_HOME/tire-fmu/numba`` (default ``~/.cache/tire-fmu/numba``).  The hash covers every file of
:data:`KERNEL_FILES` (numba inlines a called kernel into its caller's cached code, so a change in any of
them must invalidate all), and the package's name (numba's cached code imports its module by name when it is
loaded, so a renamed package needs entries of its own).  The same sources under the same package name at any
path -- every extraction of one FMU build -- hit the same entries, and an edited source never loads stale code.  numba's index also checks the file hash, the bytecode, the
numba version, the CPU and the Python version.  An unwritable root falls back to numba's own locators.
Directories of older sources are left in the root (a few MB each; delete the root to clean up).

Seeding (issue 21: first use fast): compiling every kernel takes 35-97 s on the 2-core build machine, so the FMU
build compiles them once for the FMU's own package (``fmu_build/warm_kernels.py``) and the FMU carries that cache
(``resources/numba_cache/<digest>/``).  :func:`seed_cache`, called by the FMU's bootstrap before any kernel runs,
copies the carried entries that the user's root lacks into it; numba then loads them like entries it wrote
itself.  Its index checks still apply, so on a host with another numba, Python or CPU the seeded entries are
simply not used, and numba compiles (and adds its own specialisations to the same index files).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import ClassVar

import numba

#: the files whose kernels call each other (relative to this folder); their joint hash keys the cache
KERNEL_FILES = ("numerics/_jit.py", "roads/profiles.py", "physics/tread.py", "physics/contact_newton.py",
                "physics/contact_kernel.py", "physics/longitudinal.py", "physics/friction.py", "physics/rigid_ring.py",
                "physics/ring_step.py", "physics/out_of_plane.py", "models/fast_step.py",
                "physics/vehicle_body.py")

#: the package root: KERNEL_FILES are paths relative to it
_ROOT = Path(__file__).resolve().parents[1]


def cache_root() -> Path:
    """Root of the persistent compile cache (see the module docstring)."""
    env = os.environ.get("TIRE_FMU_NUMBA_CACHE")
    if env:
        return Path(env)
    env = os.environ.get("TIRE_FMU_CACHE")
    if env:
        return Path(env) / "numba"
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "tire-fmu" / "numba"


def package_digest() -> str:
    """The cache directory name of this package's kernels (the key of :class:`_ContentCacheLocator`)."""
    return _kernel_hash(_ROOT, __name__.rsplit(".", 2)[0])


def _place(tmp: Path, final: Path) -> bool:
    """Move the complete file ``tmp`` to ``final`` unless ``final`` exists (atomic: a reader sees no file or the
    whole file, and an entry that numba or another process wrote first is never replaced); False if it existed."""
    try:
        os.link(tmp, final)                      # fails if final exists: no clobbering, no race
        return True
    except FileExistsError:
        return False
    except OSError:                              # no hard links on this file system: rename if still absent
        if final.exists():
            return False
        os.replace(tmp, final)
        return True
    finally:
        tmp.unlink(missing_ok=True)


def seed_cache(carried: str | os.PathLike) -> int:
    """Copy the compile-cache entries carried in ``carried/<digest>/`` (an FMU's ``resources/numba_cache``) that
    this package's directory of :func:`cache_root` lacks; return the number of files copied.

    An entry is a function's index (``.nbi``) with its data files (``.nbc``).  The data files go first and the
    index last, each written to a temporary name and then linked into place, so a process loading the cache at the
    same time sees either no index (and compiles, as without seeding) or a complete entry.  A function whose
    index is already there is left alone: it is the user's own, possibly with more specialisations or entries
    of another host.  Nothing carried for this digest (another build's cache), or an unwritable root: 0, and
    numba compiles as without seeding.  Never raises.
    """
    source = Path(carried) / package_digest()
    try:
        indexes = sorted(source.glob("*.nbi"))
        if not indexes:
            return 0
        target = cache_root() / source.name
        target.mkdir(parents=True, exist_ok=True)
        copied = 0
        for index in indexes:
            if (target / index.name).exists():
                continue
            stem = index.name[:-len("nbi")]
            for path in [*sorted(source.glob(stem + "*.nbc")), index]:
                final = target / path.name
                if final.exists():
                    continue
                tmp = target / f".{path.name}.{os.getpid()}.seed"
                try:
                    tmp.write_bytes(path.read_bytes())
                except OSError:                   # e.g. a full disk: leave no partial file behind
                    tmp.unlink(missing_ok=True)
                    raise
                copied += _place(tmp, final)
        return copied
    except OSError:                               # unwritable or full: numba compiles
        return 0


def _kernel_hash(folder: Path, package: str) -> str:
    """The content key of the kernel files under ``folder``; a file a package does not carry (an FMU that embeds only
    some layers: the Vehicle FMU has no ``models``) is hashed as absent, so the key is still the content's."""
    digest = hashlib.sha256(package.encode() + b"\0")
    for name in KERNEL_FILES:
        path = folder / name
        digest.update(name.encode() + b"\0" + (path.read_bytes() if path.is_file() else b"\0absent\0") + b"\0")
    return digest.hexdigest()[:20]


def _install_locator() -> bool:
    """Put :class:`_ContentCacheLocator` first in numba's locator list; False if numba's internals differ."""
    try:
        from numba.core import caching
        impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
        _CacheLocator = caching._CacheLocator
        classes = impl._locator_classes
    except (ImportError, AttributeError):        # pragma: no cover - another numba layout
        return False

    class _ContentCacheLocator(_CacheLocator):
        """Cache locator of the kernel files: keyed by their content, not by their path."""

        _hashes: ClassVar[dict[tuple[str, str], str]] = {}

        def __init__(self, py_func, py_file, digest):
            self._lineno = py_func.__code__.co_firstlineno
            self._digest = digest
            self._cache_path = str(cache_root() / digest)

        def get_cache_path(self):
            return self._cache_path

        def get_source_stamp(self):
            return self._digest

        def get_disambiguator(self):
            return str(self._lineno)

        @classmethod
        def from_function(cls, py_func, py_file):
            path = Path(py_file)
            root = path.parents[1] if len(path.parents) > 1 else path.parent
            if f"{path.parent.name}/{path.name}" not in KERNEL_FILES or not (root / "numerics" / "_jit.py").is_file():
                return None
            folder = str(root.resolve())
            # numba's cached code refers to its module by name (it imports it when loading): the package name
            # is part of the key, so a renamed package compiles once for its own name
            package = py_func.__module__.rsplit(".", 2)[0]
            digest = cls._hashes.get((folder, package))
            if digest is None:
                try:
                    digest = _kernel_hash(Path(folder), package)
                except OSError:
                    return None
                cls._hashes[(folder, package)] = digest
            self = cls(py_func, py_file, digest)
            try:
                self.ensure_cache_path()
            except OSError:
                return None                      # unwritable: numba's own locators take over
            return self

    if not any(getattr(c, "__name__", "") == "_ContentCacheLocator" for c in classes):
        classes.insert(0, _ContentCacheLocator)
    return True


CONTENT_CACHE = _install_locator()


def _lapack_getrf():
    """numba's bindings of LAPACK dgetrf and dgesv (scipy's LAPACK, through numba's helper library) and their
    integer type.

    Compiled code calls them by symbol, so it is cacheable and runs without the GIL.  (None, None, int64) when this
    numba has no such binding: the contact kernels then use their own LU factorisation (the rigid ring's 9 x 9
    solve needs dgesv; every numba since 0.50 has it).
    """
    try:
        from numba import types
        from numba.np import linalg

        lapack = linalg._LAPACK()
        return lapack.numba_xxgetrf(types.float64), lapack.numba_xgesv(types.float64), linalg.F_INT_nptype
    except (ImportError, AttributeError):        # pragma: no cover - another numba layout, no LAPACK
        import numpy as np

        return None, None, np.int64


LAPACK_GETRF, LAPACK_GESV, LAPACK_INT = _lapack_getrf()


def kernel(fn):
    """Compile ``fn`` with numba: nopython, GIL released, cached (see the module docstring)."""
    return numba.njit(nogil=True, cache=True, error_model="numpy")(fn)


def inline_kernel(fn):
    """:func:`kernel`, inlined into its callers by numba (``inline="always"``): a helper split out of a kernel
    for readability whose call would cost (e.g. one that passes the contact arrays' tuple on)."""
    return numba.njit(nogil=True, cache=True, error_model="numpy", inline="always")(fn)

