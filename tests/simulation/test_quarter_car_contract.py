"""QuarterCar.fmu's status contract, the tire's (``fmu_build/README.md``, "Status contract"): it runs on the
project's native FMI layer, so a bad input, step size or communication point is fmi2Error with a message, the
instance stays in error until fmi2Reset or fmi2SetFMUstate, and two instances do not share a state."""

from __future__ import annotations

import shutil
import subprocess

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Terminated

from tire_fmu.simulation.fmu_runner import FmuRunner
from waits import HANG_TIMEOUT_S

LOAD = 3825.9


def _ready(inst: FmuRunner, **parameters) -> None:
    inst.initialise(parameters, {"Fz": LOAD})


def _step(inst: FmuRunner, t: float, fz: float, dt: float = 1e-3) -> None:
    inst.fmu.setReal([inst.var("Fz").vr], [fz])
    inst.fmu.doStep(t, dt)


def _axle(inst: FmuRunner) -> float:
    return inst.fmu.getReal([inst.var("axle_z").vr])[0]


def test_time_tolerance_is_the_tires():
    """quarter_car_model.py is embedded without tire_fmu, so it carries its own copy of the tolerance."""
    from fmu_build import quarter_car_model
    from tire_fmu import interface

    assert quarter_car_model.TIME_TOLERANCE == interface.TIME_TOLERANCE
    assert (quarter_car_model.MIN_STEP, quarter_car_model.MAX_STEP) == (interface.MIN_STEP, interface.MAX_STEP)


def test_wrong_communication_point_is_an_error_until_reset(quarter_car_fmu_path):
    with FmuRunner(quarter_car_fmu_path, "qc_time") as inst:
        _ready(inst)
        _step(inst, 0.0, LOAD + 100.0)
        z = _axle(inst)
        with pytest.raises(FMICallException) as err:
            _step(inst, 0.005, LOAD)                         # the last step ended at 0.001 s
        assert err.value.status == 3
        logged = " | ".join(m[2] for m in inst.messages)
        assert "currentCommunicationPoint = 0.005 s is not the end of the last step, 0.001 s" in logged, logged
        assert _axle(inst) == z and inst.fmu.getBooleanStatus(fmi2Terminated) is True
        with pytest.raises(FMICallException):                # in error: the right time is refused too
            _step(inst, 1e-3, LOAD)
        inst.fmu.reset()                                     # fmi2Reset: the way back, as after instantiation
        inst.state = "instantiated"
        _ready(inst)
        _step(inst, 0.0, LOAD + 100.0)
        assert _axle(inst) == z


def test_bad_parameter_is_an_error_at_exit_initialisation(quarter_car_fmu_path):
    with FmuRunner(quarter_car_fmu_path, "qc_param") as inst:
        inst.enter_initialisation({"c_s": -5.0})
        inst.set({"Fz": LOAD})
        with pytest.raises(Exception) as err:
            inst.exit_initialisation()
        assert getattr(err.value, "status", None) == 3
        assert any("'c_s' = -5.0" in text for status, _c, text in inst.messages if status == 3), inst.messages


def test_two_instances_do_not_share_a_state(quarter_car_fmu_path):
    with FmuRunner(quarter_car_fmu_path, "qc_a") as a, FmuRunner(quarter_car_fmu_path, "qc_b") as b:
        _ready(a)
        _ready(b, m_s=300.0)
        for k in range(20):
            _step(a, k * 1e-3, LOAD + 400.0)
            _step(b, k * 1e-3, LOAD)
        assert _axle(b) == pytest.approx(b.get(["axle_z"])["axle_z"]) and _axle(a) != _axle(b)
        with FmuRunner(quarter_car_fmu_path, "qc_alone") as alone:
            _ready(alone)
            for k in range(20):
                _step(alone, k * 1e-3, LOAD + 400.0)
            assert _axle(alone) == _axle(a)


def test_fmu_manipulation_toolbox_check(quarter_car_fmu_path):
    exe = shutil.which("fmutool")
    if exe is None:
        pytest.skip("fmu-manipulation-toolbox not installed")
    proc = subprocess.run([exe, "-input", str(quarter_car_fmu_path), "-check"], capture_output=True, text=True,
                          timeout=HANG_TIMEOUT_S)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "seems to be compliant with FMI-2.0" in out and "No semantic error" in out, out
    assert "WARNING" not in out.split("READING", 1)[1] and "ERROR" not in out, out
