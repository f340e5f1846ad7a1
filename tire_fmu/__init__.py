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
