"""The package's top-level API: ``tire_fmu.axle_height_for_load`` (issue 21: how to reach a given load)."""

from __future__ import annotations

import pytest

import tire_fmu
from tire_fmu.models.config import ModelConfig
from tire_fmu.models.coupled import CoupledTireModel
from tire_fmu.parameters import load_parameter_set
from tire_fmu.simulation.python_runner import PythonRunner

#: a coarse mesh keeps the searches short (tire parameters n_nodes, n_modes, passed as a master would)
SMALL = {"n_nodes": 60, "n_modes": 8}


@pytest.mark.parametrize("load,speed,parameter_set", [(4000.0, 30 / 3.6, None), (2471.0, 0.0, "thesis_205_55R16_ga")])
def test_the_static_equilibrium_at_the_height_carries_the_load(load, speed, parameter_set):
    z = tire_fmu.axle_height_for_load(load, speed=speed, parameter_set=parameter_set, **SMALL)
    params = load_parameter_set(parameter_set or "thesis_205_55R16_identified", **SMALL)
    assert params.R + params.h0 - 0.07 < z < params.R + params.h0
    # a second route: the coupled model's own static equilibrium at that height, without the instance
    model = CoupledTireModel(params, ModelConfig())
    fz = model.initialise(axle_z=z, speed=speed).Fz
    # brentq stops at 1e-12 m of axle height: at the tire's ~2e5 N/m that is 2e-7 N
    assert fz == pytest.approx(load, abs=1e-6)


def test_it_is_the_runners_search_bit_for_bit():
    z = tire_fmu.axle_height_for_load(4000.0, speed=8.0, k_u=6.0e5, drum_radius=1.0, **SMALL)
    runner = PythonRunner().axle_height_for_load({"parameter_set": "thesis_205_55R16_identified", "k_u": 6.0e5,
                                                  "drum_radius": 1.0, **SMALL}, 4000.0, 8.0)
    assert z == runner
    # the overrides are applied: a stiffer radial foundation (k_u 6e5 instead of 4.54e5 N/m2) carries the load
    # with less deflection, on the drum as on the flat road
    assert z > tire_fmu.axle_height_for_load(4000.0, speed=8.0, drum_radius=1.0, **SMALL)
    assert z > tire_fmu.axle_height_for_load(4000.0, speed=8.0, **SMALL)


@pytest.mark.parametrize("kwargs,needle", [({"load": 0.0}, "load = 0.0 N"), ({"load": 4000.0, "k_zz": 1.0}, "k_zz"),
                                           ({"load": 4000.0, "k_bz": -5.0}, "k_bz")])
def test_bad_arguments_are_value_errors_naming_them(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        tire_fmu.axle_height_for_load(**kwargs, **SMALL)
