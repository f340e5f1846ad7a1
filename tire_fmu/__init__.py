"""tire-fmu: the coupled rigid-flexible ring tire model of the 205/55R16 thesis as an FMI 2.0 co-simulation FMU.

Packages, in the order the data flows (each imports only those above it in this list):

- ``interface``   -- the I/O contract (inputs, outputs, configuration, status codes); ``parameters`` -- sets as data
- ``physics``     -- flexible ring, tread, contact, rigid ring, road, run-out (the thesis's equations)
- ``models``      -- the coupled model (Fig. 3.6), statics, registry, and the FMI-free model instance
- ``simulation``  -- the Python and FMU runners, validation, co-simulation, the parallel executor
- ``scenarios``   -- scenario files (TOML) -> runs -> CSV / PNG / JSON
- ``studies``     -- identification, stochastic LSU (Ch. 7), 3D-ring UQ (Ch. 6), benchmarks
- ``uq``          -- model-agnostic uncertainty quantification (gPC / PCM / Pearson / Monte Carlo)
- ``ring3d``      -- the 3D ring model of Ch. 2
- ``cli``         -- ``tire-fmu`` and its subcommands

Top-level API: :func:`axle_height_for_load` (the axle height at which the tire carries a load, the start value of
the FMU's ``axle_z`` for a run at that load).  The runners are in ``tire_fmu.simulation`` (``PythonRunner``,
``FmuRunner``; ``fmu_cache.ensure_fmu()`` is the path of the FMU built from the installed sources).
"""

__version__ = "0.1.0"


def axle_height_for_load(load: float, speed: float = 0.0, parameter_set: str | None = None,
                         **parameters) -> float:
    """Axle height [m] at which the tire's static vertical force ``Fz`` equals ``load``.

    This is the value to give the FMU's ``axle_z`` input for a run that starts at that load: the root of the
    static equilibrium that the FMU computes when it leaves initialisation mode (its outputs are initial
    unknowns), found by bracketing on the monotone curve ``axle_z -> Fz`` and Brent's method to 1e-12 m
    (:func:`tire_fmu.models.statics.axle_height_for_load`).  It runs the model instance the FMU wraps, in this
    process, so the FMU at this height and speed starts with ``Fz = load`` (bit for bit, on the same host, as
    ``FmuRunner.axle_height_for_load`` and ``PythonRunner.axle_height_for_load``).  A master without Python does
    the same search in initialisation mode: set ``axle_z``, read ``Fz``, root-find, then leave it (README, "Use
    the FMU").

    Args:
        load: static vertical load [N], > 0 (e.g. 4000.0).
        speed: the run's rolling speed, the FMU's ``speed`` input [m/s], >= 0: the equilibrium is that of steady
            rolling (at 4 kN on a flat road the height rises by 28 um from 0 to 120 km/h).
        parameter_set: a built-in set (:data:`tire_fmu.parameters.BUILTIN_SETS`) or a parameter-set TOML or .tir path;
            None: the FMU's default set.
        **parameters: FMU parameters by name, each overriding the set: tire parameters (e.g. ``k_bz`` [N/m]) and
            configuration (e.g. ``n_nodes``, ``drum_radius`` [m] -- the height is then above the drum top).

    Returns:
        Axle height [m], the wheel centre above the road reference plane (below the free radius ``R + h0``,
        0.3325 m for the default set).

    Raises:
        ValueError: a load that is not finite and > 0, one that needs more than 70 mm of compression, an unknown
            parameter name, or a parameter the model rejects (the message names it).
    """
    # Imported here, not at the top: ``import tire_fmu`` stays free of numerical code (the CLI's start time), and
    # this module is embedded in the FMU, which carries only the model layers used here.
    from .interface import CONFIG
    from .models import statics
    from .models.instance import TireInstance
    from .parameters import DEFAULT_SET, PARAMETER_SPECS, load_parameter_set

    values = {"parameter_set": parameter_set or DEFAULT_SET, **parameters}
    unknown = sorted(set(values) - set(CONFIG) - set(PARAMETER_SPECS))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown}; parameters: {sorted(CONFIG) + sorted(PARAMETER_SPECS)}")
    instance = TireInstance()
    for name, value in values.items():
        instance.set(name, value)
    instance.setup_experiment(0.0)
    instance.enter_initialisation()

    def static_fz(axle_z: float) -> float:
        for name, value in (("axle_x", 0.0), ("axle_z", float(axle_z)), ("speed", float(speed)),
                            ("road_height", 0.0), ("drive_torque", 0.0)):
            instance.set(name, value)
        fz = instance.get("Fz")          # an initial unknown: computes the static equilibrium
        message = instance.get("error_message")
        if message:
            raise ValueError(message)
        return fz

    tire = load_parameter_set(values["parameter_set"], **{k: v for k, v in values.items() if k in PARAMETER_SPECS})
    return statics.axle_height_for_load(static_fz, load, tire.R + tire.h0)

# The model's linear algebra is small (contact blocks of at most a few hundred unknowns, 9x9 integrator
# systems), where BLAS threads only add synchronisation; on a loaded 2-core machine multi-threaded OpenBLAS
# made a 60x60 solve 100x slower (3 ms instead of 30 us).  Pin BLAS to one thread for the process unless
# the user asked otherwise; parallel work in this project uses processes.
import os as _os
import sys as _sys

if "OPENBLAS_NUM_THREADS" not in _os.environ and "OMP_NUM_THREADS" not in _os.environ:
    if "numpy" not in _sys.modules:
        # No BLAS library is loaded yet: OpenBLAS reads its thread count from the environment when it loads, so
        # numpy's and scipy's own OpenBLAS (loaded later, whenever the model first needs them) both start with
        # one thread.  Importing numpy and scipy.linalg here instead cost ~0.3 s on every import of the package,
        # the CLI's --version and --help included (issue 21).  Worker processes inherit the setting, as they
        # would pin themselves on importing tire_fmu anyway.
        _os.environ["OPENBLAS_NUM_THREADS"] = "1"
    else:
        try:
            # numpy is loaded already (its OpenBLAS has read the environment): limit the loaded libraries now.
            # Load scipy's own OpenBLAS first so that threadpoolctl finds it too (scipy.linalg, loaded later, kept
            # 2 threads, and its multi-threaded rounding made a result depend on which process ran it: FMU and
            # Python backends differed by 3e-15 at the static deflection)
            import scipy.linalg as _scipy_linalg  # noqa: F401
            from threadpoolctl import threadpool_limits as _limits

            _BLAS_LIMIT = _limits(1, user_api="blas")
        except Exception:  # pragma: no cover - threadpoolctl missing or no BLAS found
            pass
