"""Bootstrap of the FMU's Python side, run by the native FMI layer (``fmi2_python.c``) in the host's interpreter.

The FMU carries it as ``resources/fmu_bootstrap.py``; the native layer executes it once per loaded copy of
its library and calls :func:`instantiate` for every ``fmi2Instantiate``.  It

- reads ``resources/fmu_runtime.json`` (written by the build: GUID, package name, requirements, model),
- refuses a wrong GUID,
- checks that the host's Python has the packages the model needs, and says clearly which are missing, in
  which interpreter, and what to install (the FMU brings its own code, not numpy, scipy or numba),
- imports the FMU's package under its per-build name (``tire_fmu_<hash>``): two different builds loaded
  in one process each run their own code, and a second load of the same build reuses the modules already
  imported, which read no file after import, so the first extraction folder may have been deleted;
- seeds the user's compile cache from the one the FMU carries (``resources/numba_cache``, compiled by the build
  for this package), before any kernel runs (:func:`_seed_compile_cache`);
- pins scipy's ``_uarray`` statics against a double release at the exit of a C host
  (:func:`_pin_scipy_uarray_statics`).

Nothing here may raise into the native layer: :func:`instantiate` returns ``(slave, "")`` or ``(None, why)``.
It touches ``sys.path`` not at all: the package is loaded from its file location.
"""

import importlib
import importlib.util
import json
import os
import re
import sys
import traceback

NONE = None  # handed to the slave by the native layer for "not defined" (it cannot name Py_None portably)

CONFIG_FILE = "fmu_runtime.json"

_PINNED = False  # scipy's _uarray statics pinned (once per loaded copy of the native library)


def _version_tuple(text):
    return tuple(int(x) for x in re.findall(r"\d+", text)[:3])


def _interpreter():
    """A description of the interpreter the FMU runs in, for messages about the host environment."""
    exe = sys.executable or "(none: embedded interpreter)"
    return (f"Python {sys.version.split()[0]} at {exe}, sys.prefix = {sys.prefix}, "
            f"sys.path = {[p for p in sys.path if p]}")


def _missing_requirements(requires):
    """Messages for each requirement ``name>=version`` that the host's Python does not satisfy."""
    problems = []
    for req in requires:
        match = re.fullmatch(r"\s*([A-Za-z0-9_.\-]+)\s*(?:>=\s*([0-9][0-9.]*))?\s*", req)
        if not match:
            continue
        name, minimum = match.group(1), match.group(2)
        module = name.replace("-", "_")
        try:
            mod = importlib.import_module(module)
        except Exception as exc:  # not installed, or broken (e.g. built for another Python)
            problems.append(f"{name} ({type(exc).__name__}: {exc})")
            continue
        version = getattr(mod, "__version__", "")
        if minimum and version and _version_tuple(version) < _version_tuple(minimum):
            problems.append(f"{name} {version} is too old (needs >= {minimum})")
    return problems


def _requirements_message(model, requires, problems):
    exe = sys.executable if sys.executable and "python" in os.path.basename(sys.executable).lower() else "python"
    quoted = " ".join(f'"{r}"' for r in requires)
    return (f"{model} needs the Python packages {', '.join(requires)} in the host's Python environment; "
            f"missing or unusable: {'; '.join(problems)}. The FMU runs in the interpreter of the host process: "
            f"{_interpreter()}. Install them into that environment ({exe} -m pip install {quoted}), or point "
            f"PYTHONPATH at a site-packages that has them.")


def _seed_compile_cache(resources, package, cache):
    """Seed the user's numba cache from the FMU's carried one: ``cache`` is ``fmu_runtime.json``'s
    ``compile_cache`` entry, ``{"path": folder under resources/, "module": the package's module with seed_cache}``.

    Why here: the kernels compile (35-97 s) or load at their first call, during instantiation and initialisation;
    the entries must be in place before that.  A cache is only an optimisation, so nothing here fails
    instantiation: on any problem numba compiles as it would without it.
    """
    if not cache:
        return
    try:
        module = importlib.import_module(package + "." + cache["module"])
        module.seed_cache(os.path.join(resources, cache["path"]))
    except Exception:  # noqa: BLE001 - e.g. an unreadable folder; the kernels then compile
        pass


def _import_package(resources, package, cache=None):
    """Import the FMU's package ``package`` from ``resources/<package>`` (or reuse it), and all its modules;
    seed the compile cache (``cache``: see :func:`_seed_compile_cache`) when the package is imported."""
    directory = os.path.join(resources, package)
    module = sys.modules.get(package)
    if module is None:
        spec = importlib.util.spec_from_file_location(package, os.path.join(directory, "__init__.py"),
                                                      submodule_search_locations=[directory])
        module = importlib.util.module_from_spec(spec)
        sys.modules[package] = module
        try:
            spec.loader.exec_module(module)
            _seed_compile_cache(resources, package, cache)
            # Import every module now: a lazy import inside a function would otherwise read a file later,
            # from a folder the master may have deleted by then.
            for root, dirs, files in os.walk(directory):
                dirs[:] = sorted(d for d in dirs if not d.startswith((".", "__")))
                rel = os.path.relpath(root, directory)
                prefix = package if rel == "." else package + "." + rel.replace(os.sep, ".")
                for name in sorted(files):
                    if name.endswith(".py") and name != "__init__.py":
                        importlib.import_module(prefix + "." + name[:-3])
                    elif name == "__init__.py" and rel != ".":
                        importlib.import_module(prefix)
        except BaseException:
            for name in [n for n in sys.modules if n == package or n.startswith(package + ".")]:
                del sys.modules[name]
            raise
    else:
        # The same build again (the name is a hash of the code): keep its modules, but let any import that
        # is still to come find the files of this extraction if the first one is gone.
        for name, mod in list(sys.modules.items()):
            if (name == package or name.startswith(package + ".")) and getattr(mod, "__path__", None):
                old = list(mod.__path__)
                if old and not os.path.isdir(old[0]):
                    rel = name[len(package) + 1:].replace(".", os.sep)
                    mod.__path__[:] = [os.path.join(directory, rel) if rel else directory]
    return module


def _pin_scipy_uarray_statics():
    """Give scipy's ``_uarray`` C++ module one extra reference to each object it holds in static storage.

    Why: when the interpreter is embedded and finalised from a C++ static destructor at process exit -- as
    pythonfmu does for an FMU loaded by a C master (``~PyState`` runs after the exit-time destructors of the
    libraries loaded later), e.g. a pythonfmu FMU beside this one -- ``_uarray``'s static ``py_ref`` destructors
    have already released those objects, without the GIL, and the interpreter's finalisation then frees them a
    second time: heap corruption, a crash after the master's last call (``tests/simulation/test_c_host.py``).
    scipy.fft (which scipy.optimize and scipy.interpolate import) registers them; the numba runtime of the
    kernels changes the order of the final garbage collection so that the double release hits (about one exit in
    two; none in 10 with the pins).  The pinned references are never released: a handful of module-lifetime
    objects.  It concerns only an embedded interpreter, so it is done here, when the FMU's package is loaded
    (it imports scipy), and not in a plain Python process that imports the package.
    """
    global _PINNED
    if _PINNED:
        return
    import ctypes

    try:
        from scipy._lib._uarray import _uarray
        from scipy.fft import _backend
    except ImportError:                          # no scipy.fft: nothing registered
        return
    pinned = [getattr(_uarray, "BackendNotImplementedError", None), getattr(_backend, "_ScipyBackend", None),
              *(sys.intern(name) for name in ("__ua_convert__", "__ua_domain__", "__ua_function__"))]
    for obj in pinned:
        if obj is not None:
            ctypes.pythonapi.Py_IncRef(ctypes.py_object(obj))
    _PINNED = True


def instantiate(resources, guid, instance_name, logging_on, visible):
    """Create the slave of one ``fmi2Instantiate`` call: ``(slave, "")``, or ``(None, message)`` on failure.

    Args:
        resources: file-system path of the FMU's ``resources`` folder.
        guid: the GUID the master passed (must equal this FMU's).
        instance_name: the instance's name.
        logging_on: ``loggingOn`` of the call.
        visible: ``visible`` of the call.
    """
    try:
        with open(os.path.join(resources, CONFIG_FILE), encoding="utf-8") as fh:
            config = json.load(fh)
    except Exception as exc:
        return None, f"cannot read the FMU's {CONFIG_FILE} in {resources}: {exc}"
    model = config.get("model_identifier", "the FMU")
    if guid != config.get("guid"):
        return None, (f"the GUID given to fmi2Instantiate, {guid}, is not this FMU's ({config.get('guid')}): the "
                      f"master read another build's modelDescription.xml")
    try:
        problems = _missing_requirements(config.get("requires", []))
        if problems:
            return None, _requirements_message(model, config.get("requires", []), problems)
        _import_package(resources, config["package"], config.get("compile_cache"))
        _pin_scipy_uarray_statics()
        slave_module = importlib.import_module(config["package"] + "." + config["slave_module"])
        slave = slave_module.create_slave(instance_name, resources, config, bool(logging_on))
    except BaseException as exc:  # noqa: B902 - nothing may escape into the native layer
        if isinstance(exc, KeyboardInterrupt):
            raise
        where = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)[-3:]).strip()
        return None, f"{model}: loading its Python package failed: {type(exc).__name__}: {exc}. {where}. {_interpreter()}"
    return slave, ""
