"""``tire-fmu validate --parameters``: the FMU's initialisation checks without an FMU (issue 21, Masters).

libcosim aborts the process when fmi2ExitInitializationMode returns fmi2Error, so a team checks a parameter set
before such a run; the check must say exactly what the FMU would say, and accept exactly what the FMU accepts.
"""

from __future__ import annotations

import pytest

from tire_fmu.cli.main import main
from tire_fmu.simulation.fmu_runner import FmuRunner
from tire_fmu.simulation.runner import RunError
from tire_fmu.simulation.validate import check_parameters

SMALL = {"n_nodes": "120", "n_modes": "20"}


@pytest.mark.parametrize("assignments", [{"k_bz": "-5"}, {"road_profile": "bogus_road"}, {"n_modes": "70"},
                                         {"axle_z": "nan"}])
def test_a_rejected_set_is_rejected_by_the_fmu_with_the_same_message(tire_fmu_path, assignments):
    ok, message, outputs = check_parameters("thesis_205_55R16_ga", {**SMALL, **assignments})
    assert not ok and outputs == {}
    name = next(iter(assignments))
    assert f"'{name}'" in message
    with FmuRunner(tire_fmu_path, "check") as inst:
        parameters = {"parameter_set": "thesis_205_55R16_ga", "n_nodes": 120, "n_modes": 20}
        inputs = {}
        for key, text in assignments.items():
            var = inst.var(key)
            value = {"Real": float, "Integer": int, "String": str}[var.type](text)
            (inputs if var.causality == "input" else parameters)[key] = value
        inst.enter_initialisation(parameters)
        inst.set(inputs)
        with pytest.raises(RunError) as err:
            inst.exit_initialisation()
    assert err.value.status == 3 and err.value.messages[-1][2] == message


def test_an_accepted_set_gives_the_fmus_static_load(tire_fmu_path):
    ok, message, outputs = check_parameters("thesis_205_55R16_ga", {**SMALL, "axle_z": "0.31", "speed": "8"})
    assert ok and "initialises" in message
    with FmuRunner(tire_fmu_path, "check") as inst:
        fz = inst.static({"parameter_set": "thesis_205_55R16_ga", "n_nodes": 120, "n_modes": 20}, 0.31, 8.0)["Fz"]
    assert outputs["Fz"] == pytest.approx(fz, rel=1e-12) and fz > 1000.0


def test_cli_exit_codes_and_messages(capsys):
    assert main(["validate", "--parameters", "thesis_205_55R16_ga", "--set", "k_bz=-5"]) == 1
    assert "FAIL: initialisation failed" in capsys.readouterr().out
    assert main(["validate", "--parameters", "no_such_set"]) == 1
    assert "'no_such_set'" in capsys.readouterr().out
    assert main(["validate", "--parameters", "thesis_205_55R16_ga", "--set", "k_bzz=3"]) == 2
    assert "did you mean 'k_bz'" in capsys.readouterr().err
    assert main(["validate", "--parameters", "thesis_205_55R16_ga", "--set", "Fz=3"]) == 2
    assert "only parameters and inputs" in capsys.readouterr().err
