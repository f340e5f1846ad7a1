"""The compiled step of the vehicle body (tire_fmu/physics/vehicle_body.py, issue 23 item 4) against the Python
formulation it replaced (kept below, as it was in fmu_build/vehicle_model.py), and the Vehicle slave's fast paths
(fmi2SetReal into the array, fmi2GetReal from it, the values handed to the native layer after a step).

Tolerance of the comparison: the kernel sums the ride's products Phi x and Gamma w in plain loops, the Python
formulation in BLAS (dgemv, its own order); with 14 and 6 terms the two differ by a few ulp of the terms per step,
and Phi is stable (the ride is damped), so the difference stays at that level: 1e-12 of each quantity's largest
magnitude over the run (measured 7e-15; the planar, spin and driver states and their outputs came out bit-identical).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmu_build.vehicle_model import (INPUTS, OK, OUTPUTS, REAL_NAMES, RIDE, SPIN, DRIVER, PLANAR, WHEELS, VehicleModel,
                                     corner_geometry, discretise, ride_matrices, static_loads)
from fmu_build.vehicle_slave import VehicleSlave


# ---- the Python formulation of the step before it was compiled (fmu_build/vehicle_model.py, commit e069204) ----
def _planar_rates(s, fx, fy, mz, p):
    _, _, psi, u, v, r = s
    m = p["m_s"] + 2 * p["m_u_front"] + 2 * p["m_u_rear"]
    drag = 0.5 * p["air_density"] * p["cd_area"] * u * abs(u)
    c, sn = math.cos(psi), math.sin(psi)
    return (u * c - v * sn, u * sn + v * c, r, (fx - drag) / m + v * r, fy / m - u * r, mz / p["I_zz"])


def _rk4(f, s, h):
    k1 = f(s)
    k2 = f([a + 0.5 * h * b for a, b in zip(s, k1)])
    k3 = f([a + 0.5 * h * b for a, b in zip(s, k2)])
    k4 = f([a + h * b for a, b in zip(s, k3)])
    return [a + h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4) for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4)]


def _spin_step(omega, drive, tire, brake, inertia, h):
    free = drive + tire
    if omega == 0.0 and abs(free) <= brake:
        return 0.0
    direction = math.copysign(1.0, omega if omega != 0.0 else free)
    new = omega + h * (free - brake * direction) / inertia
    return 0.0 if omega != 0.0 and new * omega < 0.0 else new


class _Reference:
    """The body's step and outputs as Python code on the parameter and input values ``v`` (a name -> value map)."""

    def __init__(self, v):
        self.v = v
        xc, yc = corner_geometry(v)
        self.x, self.y, self.fz0 = xc.tolist(), yc.tolist(), static_loads(v)[1].tolist()
        self.mass = v["m_s"] + 2 * v["m_u_front"] + 2 * v["m_u_rear"]
        self.moment, self.drag = v["m_s"] * v["h_cg"] / self.mass, 0.5 * v["air_density"] * v["cd_area"]
        self.a, self.b = ride_matrices(v)

    def wheel(self, name):
        return [self.v[f"{name}_{w}"] for w in WHEELS]

    def driver(self, t, x):
        v = self.v
        steer = v["steering_wheel_angle"] + x[DRIVER.start + 1]
        steer += v["steer_step"] * min(max((t - v["steer_start"]) / v["steer_ramp"], 0.0), 1.0)
        drive, brake = self.wheel("drive_torque"), self.wheel("brake_torque")
        braking = min(max((t - v["brake_start"]) / v["brake_ramp"], 0.0), 1.0)
        if v["driver_speed"] > 0 and braking == 0.0:
            error = v["driver_speed"] + v["driver_acceleration"] * t - x[PLANAR.start + 3]
            half = 0.5 * (v["driver_speed_gain"] * error + v["driver_speed_integral"] * x[DRIVER.start])
            drive[0] += half
            drive[1] += half
        if braking > 0.0:
            front, rear = braking * v["brake_torque_front"], braking * v["brake_torque_rear"]
            brake = [brake[0] + front, brake[1] + front, brake[2] + rear, brake[3] + rear]
        return steer, drive, brake

    def body_forces(self, steer_front):
        c, s = math.cos(steer_front), math.sin(steer_front)
        fx_sum = fy_sum = mz = 0.0
        for i, (fxw, fyw, mzw) in enumerate(zip(self.wheel("Fx"), self.wheel("Fy"), self.wheel("Mz"))):
            fx, fy = (c * fxw - s * fyw, s * fxw + c * fyw) if i < 2 else (fxw, fyw)
            fx_sum, fy_sum = fx_sum + fx, fy_sum + fy
            mz += self.x[i] * fy - self.y[i] * fx + mzw
        return fx_sum, fy_sum, mz

    def ride_input(self, fx, fy, u):
        return np.array([f - f0 for f, f0 in zip(self.wheel("Fz"), self.fz0)]
                        + [-self.moment * (fx - self.drag * u * abs(u)), self.moment * fy])

    def advance(self, x0, t, h):
        v = self.v
        phi, gamma = discretise(self.a, self.b, h)
        steer, drive, brake = self.driver(t, x0)
        fx, fy, mz = self.body_forces(steer / v["steering_ratio"])
        x = x0.copy()
        x[RIDE] = phi @ x0[RIDE] + gamma @ self.ride_input(fx, fy, float(x0[PLANAR.start + 3]))
        x[PLANAR] = _rk4(lambda s: _planar_rates(s, fx, fy, mz, v), x0[PLANAR].tolist(), h)
        if v["spin_in_body"] > 0.5:
            x[SPIN] = [_spin_step(w, d, t_, b, v["I_wheel"], h)
                       for w, d, t_, b in zip(x0[SPIN].tolist(), drive, self.wheel("My"), brake)]
        else:
            x[SPIN] = self.wheel("omega")
        if v["driver_speed"] > 0:
            x[DRIVER.start] += h * (v["driver_speed"] + v["driver_acceleration"] * t - x0[PLANAR][3])
        if v["path_curvature"] != 0.0:
            curvature = x0[PLANAR][5] / max(abs(x0[PLANAR][3]), 1.0)
            x[DRIVER.start + 1] += h * v["path_gain"] * (v["path_curvature"] - curvature)
        return x

    def outputs(self, x_array, t):
        v, x, out = self.v, x_array.tolist(), {}
        X, Y, psi, u, vy, r = x[PLANAR]
        steer, drive, brake = self.driver(t, x)
        delta = steer / v["steering_ratio"]
        cd, sd, c, s = math.cos(delta), math.sin(delta), math.cos(psi), math.sin(psi)
        z0 = (v["axle_z0_front"],) * 2 + (v["axle_z0_rear"],) * 2
        for i, w in enumerate(WHEELS):
            xc, yc = self.x[i], self.y[i]
            vx_w, vy_w = u - r * yc, vy + r * xc
            if i < 2:
                vx_w, vy_w = cd * vx_w + sd * vy_w, -sd * vx_w + cd * vy_w
            out.update({f"axle_x_{w}": X + c * xc - s * yc, f"axle_y_{w}": Y + s * xc + c * yc,
                        f"axle_z_{w}": z0[i] + x[3 + i], f"speed_{w}": vx_w, f"lateral_velocity_{w}": vy_w,
                        f"camber_{w}": v["roll_camber"] * x[2], f"yaw_rate_{w}": r, f"spin_speed_{w}": x[20 + i],
                        f"heading_{w}": psi + delta if i < 2 else psi,
                        f"wheel_torque_{w}": drive[i] - brake[i] * min(max(v[f"omega_{w}"]
                                                                           / v["brake_smoothing_speed"], -1.0), 1.0)})
        fx, fy, _mz = self.body_forces(delta)
        acc = float(self.a[7] @ x_array[RIDE] + self.b[7] @ self.ride_input(fx, fy, u))
        out.update({"x": X, "y": Y, "yaw": psi, "vx": u, "vy": vy, "r": r,
                    "ax": (fx - self.drag * u * abs(u)) / self.mass, "ay": fy / self.mass, "heave": x[0], "pitch": x[1], "roll": x[2], "body_acc_z": acc,
                    "steer_angle": delta, "steering_wheel": steer})
        return out


# ---- the compiled step against the reference ------------------------------------------------------------------
#: configurations covering every branch of the step: PI speed control with a target ramp; a brake step with the spin
#: in the body (Coulomb clamp); a steering-wheel step (ISO 7401); the path-curvature controller (ISO 4138)
CONFIGS = {
    "cruise": {"driver_speed": 20.0, "driver_acceleration": 0.5},
    "brake": {"driver_speed": 16.0, "brake_start": 0.1, "brake_torque_front": 900.0, "brake_torque_rear": 400.0,
              "spin_in_body": 1.0},
    "steer": {"steer_start": 0.05, "steer_step": 0.6, "spin_in_body": 1.0},
    "path": {"path_curvature": 0.02, "driver_speed": 15.0},
}


def _random_inputs(m, rng, fz0):
    for i, w in enumerate(WHEELS):
        m.set(f"Fz_{w}", fz0[i] + 300.0 * rng.standard_normal())
        m.set(f"Fx_{w}", 200.0 * rng.standard_normal())
        m.set(f"Fy_{w}", 800.0 * rng.standard_normal())
        m.set(f"Mz_{w}", 20.0 * rng.standard_normal())
        m.set(f"My_{w}", 50.0 * rng.standard_normal())
        m.set(f"omega_{w}", 50.0 + rng.standard_normal())
    m.set("steering_wheel_angle", 0.01 * rng.standard_normal())


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_the_compiled_step_equals_the_python_formulation(config):
    m = VehicleModel()
    for name, value in CONFIGS[config].items():
        m.set(name, value)
    m.enter_initialisation()
    fz0 = static_loads(m._values)[1]
    for w, fz in zip(WHEELS, fz0):
        m.set(f"Fz_{w}", fz)
    assert m.exit_initialisation() == OK
    ref, x_ref, rng = _Reference(m._values), m._x.copy(), np.random.default_rng(7)
    states, ref_states, outs, ref_outs = [], [], [], []
    for _ in range(300):
        _random_inputs(m, rng, fz0)
        t = m.time
        assert m.do_step(t, 1e-3) == OK, m.get("error_message")
        x_ref = ref.advance(x_ref, t, 1e-3)
        ref_out = ref.outputs(x_ref, t)                 # the outputs of the new state with the driver at t
        states.append(m._x.copy())
        ref_states.append(x_ref)
        outs.append([m.get(name) for name in OUTPUTS])
        ref_outs.append([ref_out[name] for name in OUTPUTS])
    for got, want in ((np.array(states), np.array(ref_states)), (np.array(outs), np.array(ref_outs))):
        scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
        worst = (np.abs(got - want).max(axis=0) / scale).max()
        assert worst <= 1e-12, (config, worst)


def test_the_input_and_output_order_is_the_kernels():
    """vehicle_model checks it at import; this keeps the check itself from being dropped."""
    from tire_fmu.physics import vehicle_body

    assert len(INPUTS) == vehicle_body.N_INPUTS and len(OUTPUTS) == vehicle_body.N_OUTPUTS
    assert list(INPUTS)[1:10] == [f"{n}_fl" for n in vehicle_body.WHEEL_INPUTS]


# ---- the slave's fast paths -------------------------------------------------------------------------------------
def _slave():
    slave = VehicleSlave("body", {"guid": "", "package": "test"})
    assert slave.enter_initialization_mode() == OK and slave.exit_initialization_mode() == OK
    return slave


def test_fast_set_and_get_equal_the_general_path():
    fast, general = _slave(), _slave()
    names = [v.name for v in fast.variables]
    vrs = tuple(names.index(f"{n}_{w}") for w in WHEELS for n in ("Fx", "Fy", "Fz", "Mx", "My", "Mz", "omega"))
    values = tuple(float(100 + i) for i in range(len(vrs)))
    assert fast.set_real(vrs, values) == OK
    assert fast._positions(vrs, True) is not None          # the tuple took the fast path
    for vr, value in zip(vrs, values):                                   # the general path, one by one (a list)
        assert general.set_real([vr], [value]) == OK
    every = tuple(range(len(REAL_NAMES)))
    assert fast.get_real(every) == general.get_real(list(every))
    status, cached = fast.do_step_cached(0.0, 1e-3, False)
    assert status == OK and general.do_step(0.0, 1e-3, False) == OK
    assert fast.get_real(every) == general.get_real(list(every))
    # the native layer keeps the outputs (and keeps them across an fmi2SetReal: only inputs can be set now)
    assert [fast.variables[vr].causality for vr in fast.cached_real_refs] == ["output"] * len(OUTPUTS)
    assert cached == general.get_real(list(fast.cached_real_refs))[1]
    assert fast.set_real(vrs, values[::-1]) == OK and fast.set_real((0,), (1.0,)) == 1   # a parameter: ignored
    assert fast.get_real(fast.cached_real_refs)[1] == cached and fast.set_real_keeps_cache


def test_fast_set_of_an_output_is_refused_with_a_message():
    slave = _slave()
    vr = [v.name for v in slave.variables].index("axle_z_fl")
    assert slave.set_real((vr,), (0.3,)) == 3
    assert "'axle_z_fl'" in slave.model.get("error_message") and "cannot be set" in slave.model.get("error_message")
    assert slave.set_real((len(slave.variables) + 5,), (0.3,)) == 3    # an unknown reference: the general message
    assert "unknown value reference" in slave.model.get("error_message")


def test_a_restored_state_restores_the_array_and_the_constants():
    """fmi2SetFMUstate through the model: the values land in the array the compiled step reads (same outputs after
    the same steps), and a state of other parameters brings their constants."""
    m = VehicleModel()
    m.set("driver_speed", 18.0)
    m.enter_initialisation()
    assert m.exit_initialisation() == OK
    saved = m.get_state()
    for _ in range(20):
        assert m.do_step(m.time, 1e-3) == OK
    after = [m.get(name) for name in OUTPUTS]
    other = VehicleModel()
    other.set("m_s", 1500.0)
    other.enter_initialisation()
    assert other.exit_initialisation() == OK
    other.set_state(saved)
    assert other.get("m_s") == 1245.0 and other.real_array is other._values.array
    for _ in range(20):
        assert other.do_step(other.time, 1e-3) == OK
    assert [other.get(name) for name in OUTPUTS] == after


# ---- the Vehicle FMU carries the compiled step ------------------------------------------------------------------
FRESH = r"""
import json, os, sys, tempfile
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
import numba.core.registry as registry
md = read_model_description(sys.argv[1])
unzip = str(extract(sys.argv[1], unzipdir=tempfile.mkdtemp()))
vr = {v.name: v.valueReference for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="Vehicle", instanceName="fresh")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
for k in range(5):
    fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
z = fmu.getReal([vr["axle_z_fl"]])[0]
package = json.load(open(os.path.join(unzip, "resources", "fmu_runtime.json")))["package"]
ds = {id(o): o for n, m in list(sys.modules.items()) if n.startswith(package + ".")
      for o in vars(m).values() if isinstance(o, registry.CPUDispatcher)}.values()
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"axle_z_fl": z, "hits": sum(sum(d.stats.cache_hits.values()) for d in ds),
                  "misses": sum(sum(d.stats.cache_misses.values()) for d in ds)}))
"""


def test_a_fresh_process_loads_the_carried_body_step(tmp_path):
    """As TireRing's (tests/simulation/test_fmu_build.py): Vehicle.fmu carries its compiled step
    (fmu_build/warm_kernels.py, VEHICLE_SCENARIOS) and a process with empty caches loads it, compiling nothing
    (measured: about 2.5 s of compilation without the carried cache)."""
    import json
    import os
    import subprocess
    import sys

    from tire_fmu.simulation.fmu_cache import ensure_fmu

    env = {k: v for k, v in os.environ.items() if k not in ("TIRE_FMU_NUMBA_CACHE", "NUMBA_DISABLE_JIT")}
    env.update(HOME=str(tmp_path / "home"), XDG_CACHE_HOME=str(tmp_path / "xdg"),
               TIRE_FMU_CACHE=str(tmp_path / "cache"))
    p = subprocess.run([sys.executable, "-c", FRESH, str(ensure_fmu("Vehicle"))], env=env, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["misses"] == 0 and out["hits"] >= 2, out       # the outputs and the step kernels, loaded
    assert 0.25 < out["axle_z_fl"] < 0.35, out
