"""Schema keys shared by the scenario kinds: settings of the model with the interface's units and ranges.

The ranges come from :mod:`tire_fmu.interface` and :data:`tire_fmu.parameters.PARAMETER_SPECS`, so a scenario
file and the FMU accept the same values.
"""

from __future__ import annotations

from ..interface import CONFIG, parameter_variables
from ..parameters import PARAMETER_SPECS
from ..simulation.cosim import DEFAULT_VEHICLE
from . import schema as sc

#: The largest static load of a scenario [N] (the static search allows 70 mm of tire compression; the
#: 205/55R16 tire needs about 28 mm at 1.2 x its load index, 7414 N).
MAX_LOAD = 20000.0

#: The tire model's mesh: ``n_nodes``, ``n_modes`` (integers with the parameter specifications' ranges).
MESH_KEYS = sc.variable_keys({k: PARAMETER_SPECS[k] for k in ("n_nodes", "n_modes")})

#: ``parameter_set`` of the interface.
PARAMETER_SET_DESCRIPTION = "built-in parameter set name or path to a parameter-set TOML or .tir file"


def parameter_set(default: str = "thesis_205_55R16_identified") -> sc.Key:
    """The top-level ``parameter_set`` key."""
    return sc.string(PARAMETER_SET_DESCRIPTION, default)


def internal_step(default=None) -> sc.Key:
    """``internal_step_s``: the model's integration step [s] in the interface's range."""
    v = CONFIG["internal_step"]
    return sc.number("internal integration step of the model", "s", default, ge=v.minimum, le=v.maximum)


def contact_mode(default: str = "flexible") -> sc.Key:
    """``contact_mode``: one of the interface's contact modes."""
    return sc.string("contact model: flexible (every node samples the road) or single_point", default,
                     choices=CONFIG["contact_mode"].choices)


def load(default=sc.REQUIRED, description: str = "static load on the axle") -> sc.Key:
    """A static load [N] in (0, :data:`MAX_LOAD`]."""
    return sc.number(description, "N", default, gt=0.0, le=MAX_LOAD)


def drum_diameter(default) -> sc.Key:
    """A drum diameter [m] (the interface's drum radius is >= 0.3 m)."""
    return sc.number("drum diameter", "m", default, ge=0.6, le=20.0)


def model_settings(exclude: tuple = ()) -> dict[str, sc.Key]:
    """Keys of every FMU parameter (tire parameters and configuration) with unit and range, for tables that
    pass model settings through (``[tire]`` of the quarter car, ``[settings]`` of the radial test)."""
    return sc.variable_keys({**parameter_variables(), **CONFIG}, exclude=exclude)


def quarter_car() -> sc.Key:
    """The ``[vehicle]`` table of the quarter-car kinds (masses, suspension, gravity; defaults of the QuarterCar FMU's
    :data:`~tire_fmu.simulation.cosim.DEFAULT_VEHICLE`)."""
    v = DEFAULT_VEHICLE
    return sc.table("the quarter car", {
        "m_s": sc.number("sprung mass", "kg", v["m_s"], gt=0.0, le=1e4),
        "m_u": sc.number("unsprung mass", "kg", v["m_u"], gt=0.0, le=1e3),
        "k_s": sc.number("suspension stiffness", "N/m", v["k_s"], gt=0.0, le=1e8),
        "c_s": sc.number("suspension damping", "N.s/m", v["c_s"], ge=0.0, le=1e7),
        "g": sc.number("gravitational acceleration", "m/s2", v["g"], gt=0.0, le=100.0),
    })
