"""The interface is the one definition of the FMU's variables: the slave, the model description and the
README table derive from it."""

from __future__ import annotations

import math
from pathlib import Path

from tire_fmu.interface import (APPENDED, CONFIG, INPUTS, LEGACY_INPUTS, LEGACY_OUTPUTS, OUTPUTS, all_variables,
                                variables_markdown)
from tire_fmu.parameters import APPENDED_PARAMETERS, PARAMETER_SPECS, load_parameter_set

REPO = Path(__file__).resolve().parents[1]


def test_every_variable_has_a_unit_description_and_range():
    for v in all_variables().values():
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, v.name
        if v.causality == "input":
            assert v.minimum is not None and v.maximum is not None and v.minimum <= v.start <= v.maximum


def test_variable_order_and_sets():
    names = list(all_variables())
    assert names[:len(LEGACY_INPUTS)] == list(LEGACY_INPUTS) == list(INPUTS)[:len(LEGACY_INPUTS)]
    assert set(PARAMETER_SPECS) <= set(names) and set(CONFIG) <= set(names) and set(OUTPUTS) <= set(names)
    assert set(INPUTS) <= set(names)
    # issue 22: the out-of-plane inputs and outputs come after every variable of the interface before them, so the
    # value references (index in this order) of today's variables are unchanged; error_message keeps its own
    new = [n for n in names if (n in INPUTS or n in OUTPUTS) and n not in APPENDED][len(LEGACY_INPUTS)
                                                                                    + len(LEGACY_OUTPUTS):]
    # and the variables appended after them (spin_mode, the contact point, ...: APPENDED) follow them in that order
    assert names[names.index("error_message") + 1:] == new + list(APPENDED)
    assert new == ([n for n in INPUTS if n not in LEGACY_INPUTS and n not in APPENDED]
                   + [n for n in OUTPUTS if n not in LEGACY_OUTPUTS and n not in APPENDED])
    assert names[len(LEGACY_INPUTS):len(LEGACY_INPUTS) + len(LEGACY_OUTPUTS)] == list(LEGACY_OUTPUTS)
    assert names.index("error_message") == len(names) - len(new) - len(APPENDED) - 1
    # issue 24's tire parameters are among them (after the contact point): no parameter before them moved
    assert set(APPENDED_PARAMETERS) <= set(APPENDED) and set(APPENDED_PARAMETERS) <= set(PARAMETER_SPECS)


def test_check_names_variable_value_and_range():
    assert INPUTS["speed"].check(8.0) == ""
    assert INPUTS["speed"].check(-101.0) == "'speed' = -101.0 m/s is outside its range [-100, 100] m/s"
    assert INPUTS["axle_z"].check(math.nan) == "'axle_z' = nan m is not finite"
    assert CONFIG["contact_mode"].check("glue") == "'contact_mode' = 'glue' must be one of flexible, single_point"


def test_readme_variable_table_is_generated_from_the_interface():
    table = variables_markdown(load_parameter_set())
    assert table in (REPO / "fmu_build" / "README.md").read_text()


def test_inputs_and_outputs_are_the_documented_si_contract():
    """The masters' contract (fmu_build/README.md variable table; TYDEX C-axis, SI units): causality, unit and
    range of every input and output, written out here rather than read from the interface, so that a unit or a
    range changed in ``interface.py`` is a failing test and not only a regenerated README table."""
    contract = {
        "road_height": ("input", "m", -10.0, 10.0), "axle_x": ("input", "m", -1e7, 1e7),
        "axle_z": ("input", "m", -10.0, 10.0), "speed": ("input", "m/s", -100.0, 100.0),
        "drive_torque": ("input", "N.m", -1e5, 1e5),
        "Fx": ("output", "N", None, None), "Fz": ("output", "N", None, None), "My": ("output", "N.m", None, None),
        "omega": ("output", "rad/s", None, None), "contact_length": ("output", "m", 0.0, None),
        "loaded_radius": ("output", "m", None, None), "belt_x": ("output", "m", None, None),
        "belt_z": ("output", "m", None, None),
        # out-of-plane (issue 22)
        "lateral_velocity": ("input", "m/s", -100.0, 100.0), "camber": ("input", "rad", -0.5, 0.5),
        "yaw_rate": ("input", "rad/s", -100.0, 100.0), "mu_scale": ("input", "1", 0.05, 5.0),
        "Fy": ("output", "N", None, None), "Mx": ("output", "N.m", None, None), "Mz": ("output", "N.m", None, None),
        "slip_angle": ("output", "rad", None, None), "slip_ratio": ("output", "1", None, None),
        "camber_contact": ("output", "rad", None, None),
        # the world road (issue 22)
        "axle_y": ("input", "m", -1e7, 1e7), "road_cross_slope": ("output", "1", None, None),
        # spin mode (issue 22)
        "spin_speed": ("input", "rad/s", -500.0, 500.0), "spin_torque": ("output", "N.m", None, None),
        "contact_point_x": ("output", "m", None, None), "contact_point_y": ("output", "m", None, None),
        "contact_point_z": ("output", "m", None, None),
        # the wheel's heading on the world road (issue 22)
        "heading": ("input", "rad", -1e4, 1e4),
    }
    got = {v.name: (v.causality, v.unit, v.minimum, v.maximum) for v in (*INPUTS.values(), *OUTPUTS.values())}
    assert got == contract
    assert all(v.type == "Real" for v in (*INPUTS.values(), *OUTPUTS.values()))
