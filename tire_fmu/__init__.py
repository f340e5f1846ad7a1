"""tire-fmu: the coupled rigid-flexible ring tire model of the 205/55R16 thesis as an FMI 2.0 co-simulation FMU.

Sub-modules (one job each):

- ``parameters``    -- parameter sets as data (thesis Tables 3.1-3.4, 4.1-4.2), with units and validation
- ``flexible_ring`` -- modal compliance of the rotating inextensible ring, Eqs. (3.67)-(3.87), App. B.1
- ``contact``       -- tread/road geometric compatibility and contact solve, Eqs. (3.88)-(3.104), (3.109)
- ``road``          -- road surfaces sampled at contact-node x positions
- ``rigid_ring``    -- rigid ring (belt + rim) equations of motion, Eqs. (3.110)-(3.114)
- ``coupled``       -- coupled rigid-flexible stepping (Fig. 3.6): the model the FMU wraps
- ``scenarios``     -- scenario files (TOML) -> runs -> CSV / PNG / JSON
- ``uq``            -- model-agnostic uncertainty quantification (gPC / PCM / Pearson / Monte Carlo)
- ``ring3d``        -- the 3D ring model of Ch. 2
"""

__version__ = "0.1.0"

# The model's linear algebra is small (contact blocks of at most a few hundred unknowns, 9x9 integrator
# systems), where BLAS threads only add synchronisation; on a loaded 2-core machine multi-threaded OpenBLAS
# made a 60x60 solve 100x slower (3 ms instead of 30 us).  Pin BLAS to one thread for the process unless
# the user asked otherwise; parallel work in this project uses processes.
import os as _os

if "OPENBLAS_NUM_THREADS" not in _os.environ and "OMP_NUM_THREADS" not in _os.environ:
    try:
        import numpy as _np  # noqa: F401  (load BLAS first so that threadpoolctl can find it)
        from threadpoolctl import threadpool_limits as _limits

        _BLAS_LIMIT = _limits(1, user_api="blas")
    except Exception:  # pragma: no cover - threadpoolctl missing or no BLAS found
        pass
