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
"""

__version__ = "0.1.0"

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
