"""Build the FMUs (``TireRing.fmu``, ``QuarterCar.fmu``) and make them FMI 2.0 compliant.

Both FMUs are assembled here the same way (:func:`build_fmu`, :data:`MODELS`):

- ``binaries/linux64/<model>.so`` (and ``binaries/win64/<model>.dll`` when the mingw-w64 cross compiler is
  installed): the project's FMI 2.0 layer (``native/fmi2_python.c``), compiled with the host's C compiler; it
  embeds no Python and links no libpython (it finds the C API at run time);
- ``resources/<prefix>_<hash>/``: the code the model runs, renamed per build so that two different builds can
  share a process -- for TireRing the parts of ``tire_fmu`` it runs (interface, parameters, numerics, roads, physics, models),
  for QuarterCar ``quarter_car_model.py``, for Vehicle its model files and the parts of ``tire_fmu`` below the models
  (its step is a kernel of the physics) -- plus the adapter (``tire_slave.py`` or ``quarter_car_slave.py``,
  as ``fmu_slave.py``) and the state format (``fmu_state.py``), their absolute imports made relative;
  ``resources/fmu_bootstrap.py`` and ``resources/fmu_runtime.json`` (GUID, package, host requirements, and for
  TireRing the parameter set);
- TireRing and Vehicle: ``resources/numba_cache/<digest>/``, the numba compile cache of that renamed package, compiled
  here by :mod:`fmu_build.warm_kernels` (every kernel specialisation a master can reach), which the bootstrap
  copies into the user's cache on first use, so that a fresh process on a host like the build machine compiles
  nothing (:func:`_carried_compile_cache`); the quarter car has no kernels;
- ``modelDescription.xml``: written by pythonfmu from the model's declaration (``tire_ring_description.py``,
  ``quarter_car_description.py``) and completed by :mod:`fmu_build.model_description` (units, ranges,
  ModelStructure, log categories, content GUID).  pythonfmu is used for nothing else.

``--parameter-set NAME`` builds a TireRing FMU whose parameter start values are that built-in set's (and whose
``parameter_set`` start is NAME); the default build is the default set.  Archives are zipped deterministically
(sorted entries, fixed timestamps), so building twice from the same sources gives identical bytes.
``canGetAndSetFMUstate``/``canSerializeFMUstate`` are declared true only if the caller's state probe
passes on the freshly built FMU.

Usage: ``tire-fmu build [--out dist/] [--model TireRing|QuarterCar|Vehicle|all] [--parameter-set NAME]``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable
from xml.etree import ElementTree as ET

from .model_description import BuildError, postprocess_model_description

HERE = Path(__file__).resolve().parent
NATIVE_SOURCE = HERE / "native" / "fmi2_python.c"
BOOTSTRAP = HERE / "native" / "fmu_bootstrap.py"
WARM_KERNELS = HERE / "warm_kernels.py"

#: Where the FMU carries its compile cache (under resources/), and the module of the package that seeds from it.
CARRIED_CACHE = "numba_cache"
SEED_MODULE = "numerics._jit"


@dataclass(frozen=True)
class ModelSpec:
    """What one FMU is built from.

    Attributes:
        description: the pythonfmu declaration of its variables (build time only: the raw modelDescription).
        slave: the adapter of the native layer's slave protocol, embedded as ``<package>/fmu_slave.py``.
        files: other files embedded beside the adapter.
        packages: (package, parts of it embedded in the renamed package).  The FMU carries only what it runs:
            for TireRing the interface, the parameter sets, the numerics, the roads, the physics and the models -- not the scenarios,
            studies, UQ, CLI or plots -- and only these parts feed the source hash.
        prefix: the embedded package is ``<prefix>_<hash of its code>``.
        requires: the Python packages the FMU needs in the host's environment (checked at fmi2Instantiate, with
            a message), with the version floors of pyproject.toml.
        kernels: it has numba kernels, whose compile cache the FMU carries (:func:`_carried_compile_cache`).
    """

    description: Path
    slave: Path
    files: tuple[Path, ...]
    packages: tuple[tuple[str, tuple[str, ...]], ...]
    prefix: str
    requires: tuple[str, ...]
    kernels: bool


#: TireRing's host requirements: numba compiles the model's kernels (issue 13).
HOST_REQUIREMENTS = ("numpy>=1.24", "scipy>=1.10", "numba>=0.60")

MODELS = {
    "TireRing": ModelSpec(HERE / "tire_ring_description.py", HERE / "tire_slave.py", (HERE / "fmu_state.py",),
                          (("tire_fmu", ("__init__.py", "interface.py", "parameters", "numerics", "roads", "physics", "models")),),
                          "tire_fmu", HOST_REQUIREMENTS, kernels=True),
    # the quarter car's discretisation is scipy.linalg.expm on numpy arrays; fmu_state.py needs numpy
    "QuarterCar": ModelSpec(HERE / "quarter_car_description.py", HERE / "quarter_car_slave.py",
                            (HERE / "quarter_car_model.py", HERE / "fmu_state.py"), (), "quarter_car",
                            ("numpy>=1.24", "scipy>=1.10"), kernels=False),
    # the vehicle body (issue 23): the quarter car's slave and model classes, subclassed; its step is the numba kernel
    # of tire_fmu/physics/vehicle_body.py (item 4), in the content-keyed cache of numerics/_jit.py, whose key covers
    # every kernel file: the FMU embeds the roads and the physics too; it carries the compiled body step
    "Vehicle": ModelSpec(HERE / "vehicle_description.py", HERE / "vehicle_slave.py",
                         (HERE / "vehicle_model.py", HERE / "quarter_car_slave.py", HERE / "quarter_car_model.py",
                          HERE / "fmu_state.py"),
                         (("tire_fmu", ("__init__.py", "interface.py", "parameters", "numerics", "roads", "physics")),),
                         "vehicle", HOST_REQUIREMENTS, kernels=True),
}

#: Files of embedded packages that belong in the FMU (code and package data only).
_EMBED_SUFFIXES = (".py", ".toml", ".csv", ".json")

#: Fixed zip timestamp (the earliest a zip can hold) for reproducible archives.
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)


# ---- sources and hashing --------------------------------------------------------------------------------------
def _package_dir(name: str) -> Path:
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        raise BuildError(f"package {name!r} to embed is not importable")
    return Path(list(spec.submodule_search_locations)[0]).resolve()


def _embedded_files(model: str) -> list[tuple[str, Path]]:
    """(archive path under resources/, source path) of every embedded package file, sorted."""
    spec = MODELS[model]
    files = [(path.name, path) for path in (spec.slave, *spec.files)]
    for package, parts in spec.packages:
        root = _package_dir(package)
        for path in sorted(root.rglob("*")):
            rel = path.relative_to(root)
            if rel.parts[0] not in parts:
                continue
            if (path.is_file() and path.suffix in _EMBED_SUFFIXES and "__pycache__" not in rel.parts
                    and not any(part.startswith(".") for part in rel.parts)):
                files.append((f"{package}/{rel.as_posix()}", path))
    return files


def source_hash(model: str = "TireRing", parameter_set: str | None = None) -> str:
    """Hash [hex sha256] of everything the FMU is built from: its declaration, build code, embedded files, the
    native layer and its bootstrap, the pythonfmu version (its description writer), the parameter set and the
    compilers (and, for TireRing, the kernel warm-up and the host its compile cache depends on). The FMU runner
    caches built FMUs under this key."""
    import pythonfmu

    from tire_fmu.interface import LOG_CATEGORIES

    spec = MODELS[model]
    digest = hashlib.sha256()
    parts = [("script", spec.description), ("build", Path(__file__).resolve()),
             ("model_description", HERE / "model_description.py"), ("native", NATIVE_SOURCE),
             ("bootstrap", BOOTSTRAP)]
    if spec.kernels:
        parts.append(("warm_kernels", WARM_KERNELS))
    parts += [(arc, path) for arc, path in _embedded_files(model)]
    for arc, path in parts:
        digest.update(arc.encode() + b"\0" + path.read_bytes() + b"\0")
    digest.update(pythonfmu.__version__.encode())
    digest.update(repr(sorted(LOG_CATEGORIES.items())).encode())  # the declaration's (QuarterCar embeds no interface)
    digest.update(f"parameter_set={parameter_set or ''}\0compiler={_compiler_id()}\0"
                  f"win64={shutil.which(WIN64_COMPILER) or ''}\0".encode())
    if spec.kernels:
        digest.update(f"{_compile_host()}\0".encode())
    return digest.hexdigest()


def fmu_file_name(model: str = "TireRing", parameter_set: str | None = None) -> str:
    """File name of a built FMU: ``TireRing.fmu`` for the default set, ``TireRing_<set>.fmu`` for another."""
    from tire_fmu.parameters import DEFAULT_SET

    if model == "TireRing" and parameter_set and parameter_set != DEFAULT_SET:
        return f"{model}_{parameter_set}.fmu"
    return f"{model}.fmu"


# ---- the compile cache the FMU carries ------------------------------------------------------------------------
def _compile_host() -> str:
    """What numba's cached code depends on besides the sources: numba, llvmlite, numpy, Python and the CPU (numba's
    index refuses entries of another numba version, CPU name or feature set; the file names carry the Python)."""
    try:
        import llvmlite
        import llvmlite.binding as ll
        import numba
        import numpy

        cpu = os.environ.get("NUMBA_CPU_NAME") or ll.get_host_cpu_name()
        features = os.environ.get("NUMBA_CPU_FEATURES") or ll.get_host_cpu_features().flatten()
        return (f"numba={numba.__version__} llvmlite={llvmlite.__version__} numpy={numpy.__version__} "
                f"python={sys.implementation.cache_tag} {sys.version} cpu={cpu} {features}")
    except Exception as exc:  # noqa: BLE001 - no numba: the warm-up will say so
        return f"no numba ({type(exc).__name__})"


def _carried_compile_cache(entries: dict[str, bytes], runtime: dict, quiet: bool) -> dict[str, bytes]:
    """The archive entries ``resources/numba_cache/<digest>/*`` of the FMU's package, compiled by
    :mod:`fmu_build.warm_kernels` in a subprocess on the staged resources (an empty temporary cache root).

    The result is kept in ``<numba cache root>/carried/<key>/`` (:func:`tire_fmu.numerics._jit.cache_root`), keyed
    by the staged code, the warm-up and :func:`_compile_host`: rebuilding the same sources on the same host reuses
    it (the warm-up compiles every kernel: 35-97 s on the 2-core build machine) and gives the same bytes.  The
    warm-up runs on the default parameter set whatever the build's set: kernels are specialised on argument types,
    not values, so every set's FMU carries the same cache.

    Raises:
        BuildError: the warm-up failed (its output is in the message); the build then carries no cache.
    """
    from tire_fmu.parameters import DEFAULT_SET
    from tire_fmu.numerics._jit import cache_root

    staged = {name: data for name, data in entries.items() if name.startswith("resources/")}
    staged["resources/fmu_runtime.json"] = _runtime_json({**runtime, "guid": "", "parameter_set": DEFAULT_SET})
    key = hashlib.sha256(WARM_KERNELS.read_bytes() + b"\0" + _compile_host().encode() + b"\0")
    for name in sorted(staged):
        key.update(name.encode() + b"\0" + hashlib.sha256(staged[name]).digest())
    store = cache_root() / "carried" / f"{runtime['package']}-{key.hexdigest()[:16]}"
    if not store.is_dir():
        try:                                        # the cache is written next to the store: renamed into it
            store.parent.mkdir(parents=True, exist_ok=True)
            work = Path(tempfile.mkdtemp(prefix=".warm-", dir=store.parent))
        except OSError:                             # unwritable cache root: compile for this build only
            work = Path(tempfile.mkdtemp(prefix="tire_fmu_warm_"))
        try:
            for name, data in staged.items():
                dest = work / name
                dest.parent.mkdir(parents=True, exist_ok=True)
                dest.write_bytes(data)
            out = work / "cache"
            env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_DISABLE_JIT", "NUMBA_CACHE_DIR")}
            env.update(TIRE_FMU_NUMBA_CACHE=str(out), PYTHONHASHSEED="0")
            if not quiet:
                print(f"[build] {runtime['model_identifier']}: compiling the kernels of {runtime['package']} for the "
                      "FMU's compile cache "
                      "(once per source version and host: about a minute)", file=sys.stderr)
            try:
                proc = subprocess.run([sys.executable, str(WARM_KERNELS), str(work / "resources")], cwd=work,
                                      env=env, capture_output=True, text=True, timeout=1800)
            except subprocess.TimeoutExpired as exc:
                raise BuildError(f"compiling the kernels ({WARM_KERNELS.name}) took more than {exc.timeout:g} s") from None
            if proc.returncode != 0 or not out.is_dir():
                raise BuildError(f"compiling the kernels for the FMU's compile cache ({WARM_KERNELS.name}) failed "
                                 f"(exit {proc.returncode}):\n{proc.stderr[-4000:]}")
            report = json.loads(proc.stdout.strip().splitlines()[-1])
            if not report.get("annotations_left_out") and not quiet:
                print(f"[build] {runtime['model_identifier']}: this numba's cache files keep their type annotations (paths, addresses): "
                      "two builds will not give identical bytes", file=sys.stderr)
            try:                                    # publish complete or not at all (concurrent builders)
                os.rename(out, store)
            except OSError:
                if not store.is_dir():              # not publishable: use this build's files once
                    return _cache_entries(out)
        finally:
            shutil.rmtree(work, ignore_errors=True)
    return _cache_entries(store)


def _cache_entries(root: Path) -> dict[str, bytes]:
    """``resources/numba_cache/<digest>/<file>`` -> bytes of the cache files under ``root`` (one digest folder)."""
    return {f"resources/{CARRIED_CACHE}/{path.relative_to(root).as_posix()}": path.read_bytes()
            for path in sorted(root.rglob("*")) if path.is_file() and path.suffix in (".nbi", ".nbc")}


def without_compile_cache(fmu: str | Path, dest: str | Path) -> Path:
    """A copy of ``fmu`` in the folder ``dest`` without the compile cache it carries (same GUID, same code): what a
    host that does not match the build machine uses, since numba refuses the carried entries there (benchmarks of
    the cold first use)."""
    fmu, out = Path(fmu), Path(dest) / Path(fmu).name
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            if not info.filename.startswith(f"resources/{CARRIED_CACHE}/"):
                dst.writestr(info, src.read(info))
    return out


# ---- the native FMI layer ------------------------------------------------------------------------------------
def _compiler() -> str:
    cc = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    if not cc:
        raise BuildError("building the FMUs needs a C compiler (gcc or $CC) for their FMI layer "
                         "(fmu_build/native/fmi2_python.c)")
    return cc


def _compiler_id() -> str:
    try:
        return subprocess.run([_compiler(), "--version"], capture_output=True, text=True,
                              timeout=30).stdout.splitlines()[0]
    except (BuildError, OSError, IndexError, subprocess.SubprocessError):
        return "none"


def _fmi_headers() -> Path:
    import fmpy

    path = Path(fmpy.__file__).parent / "c-code"
    if not (path / "fmi2Functions.h").is_file():
        raise BuildError(f"the FMI 2.0 headers are not in {path} (they come with fmpy)")
    return path


def _libpython() -> str:
    """The build's shared libpython, which the FMU tries when the host has none loaded ('' if static)."""
    name = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY") or ""
    path = Path(sysconfig.get_config_var("LIBDIR") or "") / name
    return str(path) if ".so" in name and path.is_file() else ""


def compile_native(model_identifier: str, work: Path) -> bytes:
    """Compile the FMI layer for linux64 and return the shared library's bytes."""
    if not sys.platform.startswith("linux"):
        raise BuildError("the FMUs are built on linux64 only (their FMI layer is compiled there)")
    out = work / f"{model_identifier}.so"
    # -ffp-contract=off: no fused multiply-add, so the layer's float checks (the one-call step's time check) round as
    # the slave's Python does on any compiler (clang fuses by default)
    cmd = [_compiler(), "-std=c99", "-O2", "-ffp-contract=off", "-fPIC", "-shared", "-fvisibility=hidden", "-Wall",
           "-Wno-format-truncation", f"-I{_fmi_headers()}", f'-DTIRE_FMU_LIBPYTHON="{_libpython()}"',
           f'-DTIRE_FMU_MODEL="{model_identifier}"',
           f"-ffile-prefix-map={HERE}=fmu_build", str(NATIVE_SOURCE), "-o", str(out), "-ldl", "-lpthread"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"compiling {NATIVE_SOURCE.name} failed:\n{' '.join(cmd)}\n{proc.stderr}")
    return out.read_bytes()


#: The cross compiler that builds the win64 binary when it is installed (Debian: gcc-mingw-w64-x86-64).
WIN64_COMPILER = "x86_64-w64-mingw32-gcc"


def compile_native_win64(model_identifier: str, work: Path) -> bytes | None:
    """Cross-compile the FMI layer for win64 if ``x86_64-w64-mingw32-gcc`` is installed (else None).

    The DLL links only KERNEL32 and msvcrt (python3X.dll is found at run time); no PE timestamp and a fixed
    image base (the default one hashes the output path), so the build stays reproducible.  It is compiled
    here but cannot be run-tested on this Linux build machine.
    """
    cc = shutil.which(WIN64_COMPILER)
    if cc is None:
        return None
    out = work / f"{model_identifier}.dll"
    cmd = [cc, "-std=c99", "-O2", "-ffp-contract=off", "-shared", "-Wall", "-Wno-format-truncation",
           f"-I{_fmi_headers()}",
           f'-DTIRE_FMU_MODEL="{model_identifier}"',
           f"-ffile-prefix-map={HERE}=fmu_build", str(NATIVE_SOURCE), "-o", str(out),
           "-Wl,--no-insert-timestamp,--disable-auto-image-base", "-static-libgcc"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"cross-compiling {NATIVE_SOURCE.name} for win64 failed:\n{' '.join(cmd)}\n{proc.stderr}")
    return out.read_bytes()


_ABSOLUTE_IMPORT = re.compile(r"^(\s*)from (tire_fmu|fmu_build)((?:\.\w+)*) import", re.M)


def embed_module_source(text: str) -> str:
    """The adapter's source with its ``tire_fmu``/``fmu_build`` imports made relative to the embedded package."""
    def repl(m):
        sub = m.group(3)
        if m.group(2) == "fmu_build":  # fmu_build.fmu_state -> .fmu_state (embedded next to the adapter)
            return f"{m.group(1)}from .{sub.lstrip('.')} import"
        return f"{m.group(1)}from .{sub.lstrip('.')} import" if sub else f"{m.group(1)}from . import"
    out = _ABSOLUTE_IMPORT.sub(repl, text)
    if re.search(r"^\s*(import|from)\s+(tire_fmu|fmu_build|pythonfmu)\b", out, re.M):
        raise BuildError("the embedded adapter imports tire_fmu/fmu_build/pythonfmu in a way the build cannot "
                         "make relative (use 'from tire_fmu.x import y')")
    return out


def _write_zip(path: Path, entries: dict[str, bytes]) -> None:
    """Write a reproducible zip: sorted entries, fixed timestamps and permissions."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=_ZIP_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3
            info.external_attr = (0o755 if name.startswith("binaries/") else 0o644) << 16
            zf.writestr(info, entries[name])
    os.replace(tmp, path)  # atomic: concurrent builders never see a half-written FMU


# ---- build ----------------------------------------------------------------------------------------------------
def build_fmu(out_dir: str | Path = "dist", model: str = "TireRing", *,
              probe: Callable[[Path], tuple[bool, str]], quiet: bool = False,
              parameter_set: str | None = None, compile_cache: bool = True) -> Path:
    """Build ``<out_dir>/<model>.fmu`` (``TireRing_<set>.fmu`` for another parameter set) and return its path.

    Args:
        out_dir: output directory (created if needed).
        model: ``"TireRing"`` (the tire) or ``"QuarterCar"`` (the quarter-car demo).
        probe: the FMU-state check run on the built FMU, returning (ok, detail); ``canGetAndSetFMUstate`` and
            ``canSerializeFMUstate`` are declared true only if it passes (the CLI and the build cache pass
            :func:`tire_fmu.simulation.validate.probe_state_capabilities`: save, step, restore, step again, and
            the same through serialise/deserialise, must give bit-identical outputs).
        quiet: do not print the capability probe result.
        parameter_set: TireRing only: the built-in parameter set whose values are the parameters' start values
            (default: :data:`tire_fmu.parameters.DEFAULT_SET`).
        compile_cache: TireRing only (the model with kernels): carry the compiled kernels
            (``resources/numba_cache``, see :func:`_carried_compile_cache`); False builds the FMU without them (its
            first use then compiles), as does a failed warm-up (with a warning saying why).

    Raises:
        BuildError: unknown model or parameter set, missing unit/description, no C compiler, pythonfmu failure.
    """
    if model not in MODELS:
        raise BuildError(f"unknown model {model!r}; known: {sorted(MODELS)}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if parameter_set and model != "TireRing":
        raise BuildError("--parameter-set applies to TireRing only")
    entries, xml, metadata, finish = _fmu_entries(model, parameter_set, compile_cache, quiet)

    def assemble(flags: dict) -> dict[str, bytes]:
        content = hashlib.sha256()
        for name in sorted(entries):
            content.update(name.encode() + b"\0" + hashlib.sha256(entries[name]).digest())
        out = dict(entries)
        out["modelDescription.xml"] = description = postprocess_model_description(xml, metadata, flags,
                                                                                  content.hexdigest())
        finish(out, ET.fromstring(description).get("guid"))
        return out

    target = out_dir / fmu_file_name(model, parameter_set)
    _write_zip(target, assemble({"canGetAndSetFMUstate": True, "canSerializeFMUstate": True}))
    ok, detail = probe(target)
    if not quiet:
        print(f"[build] {model}: FMU state round trip {'passed' if ok else 'FAILED'}: {detail}", file=sys.stderr)
    if not ok:  # honest capability flags: re-declare without state support
        _write_zip(target, assemble({"canGetAndSetFMUstate": False, "canSerializeFMUstate": False}))
    return target


def _declaration(model: str, parameter_set: str | None):
    """The model's pythonfmu declaration, the names of its slave's variable table (value-reference order), its
    variable metadata, and what ``fmu_runtime.json`` says besides the common keys."""
    spec = MODELS[model]
    slave = importlib.import_module(f".{spec.slave.stem}", __package__)
    declared = getattr(importlib.import_module(f".{spec.description.stem}", __package__), model)
    if model != "TireRing":
        return declared(), [v.name for v in slave.variable_table()], slave.fmi_metadata(), {}
    from tire_fmu.parameters import BUILTIN_SETS, DEFAULT_SET

    chosen = parameter_set or DEFAULT_SET
    if chosen not in BUILTIN_SETS:
        raise BuildError(f"unknown parameter set {chosen!r}; built-in sets: {', '.join(BUILTIN_SETS)} (a TOML "
                         "file can be chosen at run time with the 'parameter_set' parameter)")
    return (declared(parameter_set=chosen), [v.name for v in slave.variable_table(chosen)], slave.fmi_metadata(),
            {"model": "coupled", "parameter_set": chosen})


#: The embedded package's ``__init__.py`` when the model embeds no package of its own (QuarterCar).
_PACKAGE_INIT = b'"""The code of this FMU, under a per-build name (fmu_build/build.py)."""\n'


def _fmu_entries(model: str, parameter_set: str | None, compile_cache: bool = True, quiet: bool = False):
    """Archive entries (without modelDescription.xml), raw description, metadata and the GUID step of ``model``."""
    spec = MODELS[model]
    slave, names, metadata, runtime_extra = _declaration(model, parameter_set)
    # The embedded package, renamed after a hash of its code: a different build never reuses these modules.
    files: dict[str, bytes] = {}
    for arc, path in _embedded_files(model):
        if "/" in arc:                                      # a file of an embedded package
            files[arc.split("/", 1)[1]] = path.read_bytes()
        else:                                               # the adapter (as fmu_slave.py) and the files beside it
            name = "fmu_slave.py" if path == spec.slave else arc
            files[name] = embed_module_source(path.read_text(encoding="utf-8")).encode("utf-8")
    files.setdefault("__init__.py", _PACKAGE_INIT)
    code = hashlib.sha256()
    for rel in sorted(files):
        code.update(rel.encode() + b"\0" + hashlib.sha256(files[rel]).digest())
    package = f"{spec.prefix}_{code.hexdigest()[:12]}"
    entries = {f"resources/{package}/{rel}": data for rel, data in files.items()}
    entries["resources/fmu_bootstrap.py"] = BOOTSTRAP.read_bytes()
    runtime = {"format": 1, "model_identifier": model, "guid": "", "package": package,
               "slave_module": "fmu_slave", **runtime_extra, "requires": list(spec.requires), "python": ">=3.10"}
    entries["resources/fmu_runtime.json"] = _runtime_json(runtime)
    with tempfile.TemporaryDirectory(prefix="tire_fmu_build_") as tmp:
        entries[f"binaries/linux64/{model}.so"] = compile_native(model, Path(tmp))
        dll = compile_native_win64(model, Path(tmp))
        if dll is not None:
            entries[f"binaries/win64/{model}.dll"] = dll
    if spec.kernels and compile_cache:
        try:
            carried = _carried_compile_cache(entries, runtime, quiet)
        except BuildError as exc:
            # the FMU still works (its first use compiles): build it, and say loudly why it is slow to start
            message = f"the FMU carries no compile cache, its first use will compile every kernel: {exc}"
            print(f"[build] {model}: {message}", file=sys.stderr)
            warnings.warn(message, stacklevel=2)
            carried = {}
        if carried:
            entries.update(carried)
            runtime["compile_cache"] = {"path": CARRIED_CACHE, "module": SEED_MODULE}
            entries["resources/fmu_runtime.json"] = _runtime_json(runtime)

    options = {"needsExecutionTool": True, "canHandleVariableCommunicationStepSize": True,
               "canInterpolateInputs": False, "canBeInstantiatedOnlyOncePerProcess": False,
               "canGetAndSetFMUstate": True, "canSerializeFMUstate": True}
    xml = ET.tostring(slave.to_xml(options), encoding="utf-8")
    declared = ET.fromstring(xml).find("ModelVariables")
    if ([sv.get("name") for sv in declared] != names
            or [int(sv.get("valueReference")) for sv in declared] != list(range(len(names)))):
        raise BuildError(f"the declared value references of {model} do not match the slave's variable table")

    def finish(out: dict[str, bytes], guid: str) -> None:
        out["resources/fmu_runtime.json"] = _runtime_json({**runtime, "guid": guid})

    return entries, xml, metadata, finish


def _runtime_json(data: dict) -> bytes:
    return (json.dumps(data, indent=1, sort_keys=True) + "\n").encode("utf-8")
