"""Spin mode (issue 22): spin_mode 'speed' prescribes the rim spin (spin_speed) instead of integrating it with I_ay
from drive_torque; the sidewall torque on the rim (spin_torque = My) is the reaction on the master's driveline."""

from __future__ import annotations

import math

import pytest

from tire_fmu.interface import ModelInputError
from tire_fmu.models.config import ModelConfig
from tire_fmu.models.out_of_plane import OutOfPlaneTireModel
from tire_fmu.parameters import load_parameter_set

V = 10.0
Z = 0.3123          # ~4 kN on the default set
N = 300             # 0.3 s of 1 ms steps


@pytest.fixture(scope="module")
def params():
    return load_parameter_set()


def _run(model, torque=0.0, spin=None):
    if spin is not None:
        model.set_spin_speed(spin)
    model.initialise(axle_z=Z, speed=V, drive_torque=torque)
    for _ in range(N):
        o = model.step(1e-3, 0.0, 0.0, Z, V, torque)
    return o


@pytest.fixture(scope="module")
def free(params):
    return _run(OutOfPlaneTireModel(params, ModelConfig()))


def test_speed_mode_at_the_free_rolling_spin_is_free_rolling(params, free):
    o = _run(OutOfPlaneTireModel(params, ModelConfig(spin_mode="speed")), spin=free.omega)
    assert o.omega == free.omega                         # prescribed
    # the same steady state reached from the other side: Fx within 1e-6 N, no reaction torque beyond rounding
    assert o.Fx == pytest.approx(free.Fx, abs=1e-6)
    assert abs(o.spin_torque) < 1e-6 and o.spin_torque == o.My


def test_speed_mode_above_free_rolling_drives_and_the_reaction_balances(params, free):
    spin = 1.01 * free.omega
    model = OutOfPlaneTireModel(params, ModelConfig(spin_mode="speed"))
    o = _run(model, torque=123.0, spin=spin)             # drive_torque is unused in speed mode
    assert o.omega == spin and o.Fx > 500.0
    # steady belt torque balance (Eq. 3.112 at rest): the sidewall torque on the rim is M_y,c + M_rr - R_e F_x;
    # the rolling moment M_y,c + M_rr is the free-rolling R_e F_x,free (to the load's and spin's small change), so
    # spin_torque = -R_e (F_x - F_x,free), R_e = R (modelling choice 3), within 1e-3 of the torque
    closed = -params.R * (o.Fx - free.Fx)
    assert o.spin_torque < 0.0
    assert o.spin_torque == pytest.approx(closed, rel=1e-3)
    # the torque mode driven with the reaction's opposite reaches the same state
    t = _run(OutOfPlaneTireModel(params, ModelConfig()), torque=-o.spin_torque)
    assert t.Fx == pytest.approx(o.Fx, rel=1e-6)
    assert t.omega == pytest.approx(spin, rel=1e-9)


def test_torque_mode_reports_my_as_spin_torque(params):
    o = _run(OutOfPlaneTireModel(params, ModelConfig()), torque=50.0)
    assert o.spin_torque == o.My == pytest.approx(-50.0, rel=1e-6)


def test_spin_speed_errors_name_the_variable(params):
    model = OutOfPlaneTireModel(params, ModelConfig(spin_mode="speed"))
    for bad in (math.nan, math.inf, 1e4, "x"):
        with pytest.raises(ModelInputError) as exc:
            model.set_spin_speed(bad)
        assert exc.value.variable == "spin_speed"
    model.set_spin_speed(5.0)
    with pytest.raises(ModelInputError) as exc:     # a spinning rim at standstill has no static start
        model.initialise(axle_z=Z, speed=0.0)
    assert exc.value.variable == "spin_speed"
    with pytest.raises(ValueError, match="spin_mode"):
        OutOfPlaneTireModel(params, ModelConfig(spin_mode="omega"))
