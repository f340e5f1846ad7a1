"""The bad-input matrix: every case gives its documented status and a message naming variable and value."""

from __future__ import annotations

import pytest

from tire_fmu.simulation import validate as fv
from tire_fmu.simulation.fmu_runner import FmuRunner


@pytest.fixture(scope="module")
def tire_instance(tire_fmu_path):
    with FmuRunner(tire_fmu_path, "bad_inputs") as inst:
        yield inst


@pytest.fixture(scope="module")
def qc_instance(quarter_car_fmu_path):
    with FmuRunner(quarter_car_fmu_path, "bad_inputs_qc") as inst:
        yield inst


@pytest.mark.parametrize("case", fv.tire_bad_input_matrix(), ids=lambda c: c.name)
def test_tire_bad_input(case, tire_fmu_path, tire_instance):
    ok, detail = fv.run_bad_case(tire_fmu_path, "TireRing", case, tire_instance)
    assert ok, detail


@pytest.mark.parametrize("case", fv.qc_bad_input_matrix(), ids=lambda c: c.name)
def test_quarter_car_bad_input(case, quarter_car_fmu_path, qc_instance):
    ok, detail = fv.run_bad_case(quarter_car_fmu_path, "QuarterCar", case, qc_instance)
    assert ok, detail


def test_errors_reach_the_logger_with_logging_off_and_error_message_is_readable(tire_fmu_path):
    """A bad input is fmi2Error: logged even with loggingOn = false; ``error_message`` holds it as well."""
    with FmuRunner(tire_fmu_path, "quiet", logging_on=False) as inst:
        inst.initialise({"n_nodes": 120, "n_modes": 20}, {"axle_z": 0.31, "speed": 8.0})
        inst.set({"speed": -250.0})
        with pytest.raises(Exception) as err:
            inst.step(1e-3)
        assert getattr(err.value, "status", None) == 3
        assert [(s, c) for s, c, _ in inst.messages] == [(3, "logStatusError")]
        assert "speed" in inst.messages[0][2] and "-250" in inst.messages[0][2]
        message = inst.get(["error_message"])["error_message"]
        assert "speed" in message and "-250" in message


def test_fixed_parameter_after_initialisation_is_ignored_with_warning(tire_fmu_path):
    with FmuRunner(tire_fmu_path, "fixed") as inst:
        inst.initialise({"n_nodes": 120, "n_modes": 20}, {"axle_z": 0.31, "speed": 8.0})
        inst.step(1e-3)
        inst.set({"k_u": 5.0e5})
        assert inst.get(["k_u"])["k_u"] != 5.0e5
        assert any(status == 1 and "k_u" in text for status, _c, text in inst.messages)
        inst.step(1e-3)


def test_matrix_covers_every_input_with_every_bad_value():
    """The matrix is generated from the interface: each input of INPUTS x {NaN, +inf, -inf, below its minimum,
    above its maximum}, before a step and at initialisation, each expecting fmi2Error and a message that names the
    variable and the value (so an input added to the interface is covered without an edit here)."""
    import math

    from tire_fmu.interface import INPUTS

    cases = {c.name: c for c in fv.tire_bad_input_matrix()}
    for name, var in INPUTS.items():
        values = [v for _label, v in fv.bad_input_values(name)]
        assert len(values) == 5 and math.isnan(values[0]) and values[1:3] == [math.inf, -math.inf]
        assert values[3] < var.minimum and values[4] > var.maximum
        for label, value in fv.bad_input_values(name):
            for where, field in (("", "step_inputs"), (" at initialisation", "init_inputs")):
                case = cases[f"{name} {label}{where}"]
                assert case.status == "Error" and case.must_contain == (name, repr(value))
                (given,) = getattr(case, field).items()
                assert given[0] == name and repr(given[1]) == repr(value)
