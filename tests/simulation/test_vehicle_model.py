"""The Vehicle body model (fmu_build/vehicle_model.py) without FMI: statics, the exact ride step against a linear
solve, planar motion under held forces against closed forms, the wheel-spin clamp, bad inputs."""

from __future__ import annotations

import numpy as np
import pytest

from fmu_build.vehicle_model import (ERROR, OK, WHEELS, VehicleModel, ride_matrices, spin_step, static_loads)


def _model(**params):
    m = VehicleModel()
    for k, v in params.items():
        m.set(k, v)
    m.enter_initialisation()
    for w, fz in zip(WHEELS, static_loads(m._values)[1]):
        m.set(f"Fz_{w}", fz)
    assert m.exit_initialisation() == OK
    return m


def _steps(m, n, dt=1e-3):
    for k in range(n):
        assert m.do_step(m.time, dt) == OK, m.get("error_message")


def test_static_loads_balance_the_weight_and_the_moments():
    m = VehicleModel()
    spring, tire = static_loads(m._values)
    v = m._values
    mass = v["m_s"] + 2 * v["m_u_front"] + 2 * v["m_u_rear"]
    assert tire.sum() == pytest.approx(mass * v["g"], rel=1e-14)
    b = v["wheelbase"] - v["a_front"]
    assert spring[0] * 2 * v["a_front"] == pytest.approx(spring[2] * 2 * b, rel=1e-14)   # moments about the CG


def test_at_the_static_loads_the_body_stays_in_equilibrium():
    m = _model(cd_area=0.0, initial_speed=0.0)
    _steps(m, 500)
    assert max(abs(m.get(k)) for k in ("heave", "pitch", "roll", "body_acc_z")) <= 1e-12
    assert m.get("axle_z_fl") == pytest.approx(m.get("axle_z0_front"), abs=1e-14)


def test_exact_ride_step_matches_an_ode_solver():
    """A 500 N extra load on the front-left tire, held 0.2 s (the body alone has no ground spring: the tires are
    FMUs): the exact zero-order-hold ride steps equal scipy's solve_ivp of dx/dt = A x + B u (rtol 1e-10)."""
    from scipy.integrate import solve_ivp

    m = _model(cd_area=0.0, initial_speed=0.0)
    m.set("Fz_fl", m.get("Fz_fl") + 500.0)
    _steps(m, 200)
    a, b = ride_matrices(m._values)
    u = np.array([500.0, 0, 0, 0, 0, 0])
    ref = solve_ivp(lambda t, x: a @ x + b @ u, (0.0, 0.2), np.zeros(14), rtol=1e-10, atol=1e-13).y[:, -1]
    assert m._x[:14] == pytest.approx(ref, rel=1e-6, abs=1e-11)
    assert m.get("heave") > 0 and m.get("roll") > 0 and m.get("pitch") < 0  # left front pushed up: nose, left up


def test_planar_motion_under_a_held_lateral_force():
    """Sum F_y = F with no yaw moment (front/rear shares b / L, a / L): r stays 0 and v = F t / m exactly."""
    m = _model(cd_area=0.0, initial_speed=10.0)
    v = m._values
    b = v["wheelbase"] - v["a_front"]
    force = 1000.0
    for w, share in zip(WHEELS, (b, b, v["a_front"], v["a_front"])):
        m.set(f"Fy_{w}", force * share / v["wheelbase"] / 2)
    _steps(m, 1000)
    mass = v["m_s"] + 2 * v["m_u_front"] + 2 * v["m_u_rear"]
    assert abs(m.get("r")) <= 1e-12
    assert m.get("vy") == pytest.approx(force / mass * 1.0, rel=1e-9)
    assert m.get("ay") == pytest.approx(force / mass, rel=1e-12)
    assert m.get("y") == pytest.approx(0.5 * force / mass, rel=1e-6)


def test_wheel_spin_brake_is_a_coulomb_clamp():
    assert spin_step(1.0, 0.0, 0.0, 900.0, 0.9, 1e-3) == 0.0        # would reverse: stops at 0
    assert spin_step(0.0, 100.0, -50.0, 200.0, 0.9, 1e-3) == 0.0    # held while |drive + tire| <= brake
    assert spin_step(0.0, 300.0, 0.0, 200.0, 0.9, 1e-3) == pytest.approx(1e-3 * 100.0 / 0.9)
    assert spin_step(10.0, 50.0, -20.0, 0.0, 0.9, 1e-3) == pytest.approx(10.0 + 1e-3 * 30.0 / 0.9)


def test_a_nan_tire_load_is_an_error_naming_it():
    m = _model()
    m.set("Fy_rl", float("nan"))
    assert m.do_step(m.time, 1e-3) == ERROR
    assert m.get("error_message") == "doStep at t=0.0 s: input 'Fy_rl' = nan N is not finite"
    assert m.do_step(m.time, 1e-3) == ERROR                          # in error until reset
