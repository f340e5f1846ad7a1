"""The vehicle body of the full-vehicle co-simulation (issue 23): no FMI code; numpy, scipy, and the compiled step of
``tire_fmu/physics/vehicle_body.py`` (numba; the Vehicle FMU embeds that part of ``tire_fmu``).

A C-segment car on four tire FMUs. Degrees of freedom (SI units, ISO 8855 vehicle axes: x forward, y left, z up):

- **planar handling** of the whole car (mass m = m_s + sum m_u): world position X, Y, yaw psi and the body-frame
  velocities u, v, r,

      m (du/dt - v r) = sum F_x,i - F_aero,      m (dv/dt + u r) = sum F_y,i,
      I_zz dr/dt = sum (x_i F_y,i - y_i F_x,i) + sum M_z,i,

  with the tire forces F_x, F_y of the wheel frame rotated by the wheel's steer angle delta_i into the body frame;
- **ride**, linear about the static equilibrium: heave z, pitch theta (about +y, nose down > 0), roll phi (about +x,
  left side up > 0) of the sprung mass and the heights z_u,i of the four unsprung masses. Corner deflection
  Delta_i = z_u,i - (z - x_i theta + y_i phi); suspension force on the body F_i = k_i Delta_i + c_i dDelta_i/dt
  (+ the axle's anti-roll bar k_arb (Delta_left - Delta_right), opposite on the right):

      m_s d2z/dt2 = sum F_i,   I_yy d2theta/dt2 = -sum x_i F_i + m_s g h theta - m_s h a_x,
      I_xx d2phi/dt2 = sum y_i F_i + m_s g h phi + m_s h a_y,   m_u,i d2z_u,i/dt2 = F_z,i - F_z0,i - F_i.

  Modelling choice (the standard 14-DOF ride-handling model, e.g. Genta & Morello, "The Automotive Chassis" Vol. 2,
  Ch. 25; Gillespie, "Fundamentals of Vehicle Dynamics", Ch. 7-8): roll and pitch axes at the ground (no
  anti-dive/anti-squat, no geometric load transfer: all load transfer goes through the springs), the horizontal
  tire forces reach the sprung mass through the d'Alembert moments m_s h a_x, m_s h a_y with a = (sum F)/m; the
  tires' M_x and the M_y of the wheel carrier are taken by the links (not in the body), the unsprung masses'
  own inertial load transfer (m_u a R) is neglected (about 5 % of the total);
- **wheel spin** omega_i (the tires run in spin_mode = 'speed', their rim inertia unused):
  I_w domega_i/dt = T_drive,i + spin_torque_i - T_brake,i sgn(omega_i), the brake a Coulomb friction that holds a
  wheel at rest (clamped at omega = 0) while the other torques stay below it;
- **driver** (optional, parameters ``driver_*``): a PI speed controller on the front (driven) wheels, a brake step
  at ``brake_start`` with the torques ``brake_torque_front/rear``, a steering-wheel step (ISO 7401) or a path
  curvature controller (ISO 4138 constant radius: the steer integrates the error of the path curvature r / u).

Integration per communication step with the tire forces held (zero-order hold, as FMI inputs): the ride exactly
(matrix exponential of the augmented linear system, cached per step size), the planar motion by one classical RK4
step (time constants >= 50 ms at the 1 ms step), the wheel spin exactly (constant torques) with the brake clamp, the
driver's two integrators (speed error, path curvature error) by one Euler step. This module builds the constants
and the ride's step matrices (Python, once); the per-step arithmetic is :func:`tire_fmu.physics.vehicle_body.body_step`
(numba, on the array of the Real variables: a step costs a few microseconds, issue 23 item 4). The outputs after a
step are those of the new state with the driver evaluated at the step's start time.

Outputs per wheel (fl, fr, rl, rr) are the TireRing inputs of issue 22 (``tire_fmu/interface.py``): ``axle_x``,
``axle_y`` (world position of the wheel centre), ``axle_z`` (its height), ``speed`` and ``lateral_velocity`` (its
velocity in the wheel frame), ``camber`` (the part ``roll_camber`` of the body roll the wheel follows, same sign as
the tire's camber: both rotations about +x), ``yaw_rate`` (the body's), ``spin_speed`` and ``heading`` (the wheel
plane's yaw in the world: body yaw psi + steer delta at the front, psi at the rear; appended after every output). Inputs per wheel: the
six tire loads on the rim Fx, Fy, Fz, Mx, My (= spin_torque in spin mode 'speed'), Mz (C-axis, wheel frame).

Status contract as :mod:`quarter_car_model` (0 OK, 1 Warning, 3 Error; no step is ever discarded).
"""

from __future__ import annotations

from collections.abc import MutableMapping

import numpy as np

from tire_fmu.physics import vehicle_body
from tire_fmu.physics.vehicle_body import spin_step  # noqa: F401 - the spin step, part of this module's API

from .quarter_car_model import (ERROR, MAX_STEP, MIN_STEP, OK, TIME_TOLERANCE, WARNING,  # noqa: F401
                                QuarterCarModel)

WHEELS = ("fl", "fr", "rl", "rr")

#: Parameters: name -> (unit, start, min, max, description with the source of the value). A C-segment hatchback
#: of the VW Golf VII class (205/55 R16 tires, the project's identified tire size).
PARAMETERS = {
    "m_s": ("kg", 1245.0, 1.0, 1e5, "Sprung mass: curb mass 1320 kg (VW Golf VII 1.4 TSI, VW technical data "
            "2013) + 75 kg driver (EU 2007/46/EC mass in running order) minus the unsprung masses"),
    "m_u_front": ("kg", 40.0, 1.0, 1e3, "Unsprung mass per front corner (MacPherson strut: wheel, tire, brake, "
                  "knuckle, half shaft part); estimate, Heissing & Ersoy, Chassis Handbook (2011) Sec. 3.2 range "
                  "35-45 kg"),
    "m_u_rear": ("kg", 35.0, 1.0, 1e3, "Unsprung mass per rear corner (multi-link); estimate, same source, 30-40 kg"),
    "wheelbase": ("m", 2.637, 0.5, 10.0, "Wheelbase L (VW Golf VII technical data)"),
    "a_front": ("m", 1.028, 0.05, 9.0, "CG to front axle a = 0.39 L: 61 % of the weight on the front axle, the "
                "front-engine front-drive C-segment split (Golf VII 1.4 TSI axle loads ~ 790/530 kg)"),
    "track_front": ("m", 1.549, 0.5, 3.0, "Front track (VW Golf VII technical data)"),
    "track_rear": ("m", 1.520, 0.5, 3.0, "Rear track (VW Golf VII technical data)"),
    "h_cg": ("m", 0.55, 0.1, 2.0, "Height of the sprung mass's CG above the road; estimate for a hatchback "
             "(Heydinger et al., SAE 1999-01-1336, passenger cars 0.50-0.60 m)"),
    "I_xx": ("kg.m2", 450.0, 1.0, 1e5, "Roll inertia of the sprung mass about its CG; estimate (SAE 1999-01-1336, "
             "C-segment cars 400-550 kg.m2)"),
    "I_yy": ("kg.m2", 1900.0, 1.0, 1e6, "Pitch inertia of the sprung mass; estimate (same source, 1700-2200 kg.m2)"),
    "I_zz": ("kg.m2", 2150.0, 1.0, 1e6, "Yaw inertia of the whole car; I_zz = m a b (dynamic index 1, Milliken & "
             "Milliken, Race Car Vehicle Dynamics, Sec. 5.4) = 1395 x 1.028 x 1.609 = 2307, less 7 % (index 0.93)"),
    "k_front": ("N/m", 25000.0, 1.0, 1e7, "Front wheel rate (spring at the wheel): 1.29 Hz ride frequency of the "
                "front corner, Gillespie, Fundamentals of Vehicle Dynamics, Sec. 6 (1-1.5 Hz, rear higher)"),
    "k_rear": ("N/m", 22000.0, 1.0, 1e7, "Rear wheel rate: 1.52 Hz of the rear corner (Gillespie's flat-ride rule)"),
    "c_front": ("N.s/m", 1850.0, 0.0, 1e6, "Front damping at the wheel: damping ratio 0.3 of the corner "
                "(Gillespie, Sec. 6: 0.2-0.4)"),
    "c_rear": ("N.s/m", 1400.0, 0.0, 1e6, "Rear damping at the wheel: damping ratio 0.3 of the corner"),
    "k_arb_front": ("N/m", 12000.0, 0.0, 1e7, "Front anti-roll bar as a wheel rate on the left-right deflection "
                    "difference; estimate giving 60 % of the roll stiffness at the front (roll gradient ~ 5 deg/g)"),
    "k_arb_rear": ("N/m", 3000.0, 0.0, 1e7, "Rear anti-roll bar (wheel rate); estimate"),
    "roll_camber": ("1", 0.8, 0.0, 1.0, "Part of the body roll the wheel planes follow (camber to the road = "
                    "roll_camber x roll): 1 = wheels fixed to the body; 0.8 for a MacPherson strut's camber "
                    "gain (estimate, Reimpell et al., The Automotive Chassis, 2nd ed., Sec. 3.6)"),
    "I_wheel": ("kg.m2", 0.9, 1e-3, 100.0, "Spin inertia of wheel + tire + brake disc per wheel (205/55 R16 on a "
                "16 inch steel rim; estimate, 0.8-1.0 kg.m2)"),
    "steering_ratio": ("1", 15.3, 1.0, 100.0, "Steering-wheel angle over the front wheels' steer angle (parallel "
                       "steer, no Ackermann; Golf VII standard rack, VW technical data)"),
    "cd_area": ("m2", 0.60, 0.0, 20.0, "Drag area C_d A = 0.27 x 2.19 m2 (VW Golf VII)"),
    "air_density": ("kg/m3", 1.2, 0.0, 10.0, "Air density"),
    "g": ("m/s2", 9.81, 0.0, 100.0, "Gravitational acceleration"),
    "axle_z0_front": ("m", 0.3045, 0.05, 2.0, "Static wheel-centre height of the front wheels: set it to the "
                      "tire's loaded radius at the static front corner load for an equilibrium start"),
    "axle_z0_rear": ("m", 0.3065, 0.05, 2.0, "Static wheel-centre height of the rear wheels (loaded radius at the "
                     "static rear corner load)"),
    "x0": ("m", 0.0, -1e6, 1e6, "Initial world x of the front axle (the rear axle starts at x0 - wheelbase)"),
    "y0": ("m", 0.0, -1e6, 1e6, "Initial world y of the car's centre line"),
    "initial_speed": ("m/s", 16.6667, 0.0, 100.0, "Initial forward speed u (wheels free rolling at speed / "
                      "rolling_radius)"),
    "rolling_radius": ("m", 0.32, 0.05, 2.0, "Radius whose spin speed x radius is the wheel centre's speed at the "
                       "start (the tire's R_e = R, tire_fmu/interface.py slip_ratio)"),
    "tread_lever": ("m", 0.32, 0.05, 2.0, "Lever arm of the tires' tread force about the wheel centre (the tire's "
                    "R_e of Eq. 3.112, not its R_e(F_z) of the brush slip): in steady spin F_x = drive torque / this "
                    "+ F_x,free; the cruise torque of initialisation uses it"),
    "spin_in_body": ("1", 0.0, 0.0, 1.0, "1: the body integrates the wheel spin (tires in spin_mode 'speed', "
                     "spin_speed_w out, My_w in); 0: the tires do (spin_mode 'torque', their rim inertia I_ay; "
                     "wheel_torque_w out, omega_w in). 0 is the default: with a Jacobi master at 1 ms the spin held "
                     "over the step against the tire's rim-belt torsion spring grows a 40 Hz oscillation (measured, "
                     "e-fold ~ 30 ms; stable with Gauss-Seidel, body first)"),
    "brake_smoothing_speed": ("rad/s", 5.0, 1e-3, 100.0, "spin_in_body = 0: the brake torque is -T_b "
                              "clip(omega / this, -1, 1) on the tire's rim spin omega of the last exchange, a "
                              "viscous rim brake below it. Explicit stability of that feedback through the rim "
                              "inertia needs h T_b / (this I_ay) < 1 (h = 1 ms, T_b <= 1500 N.m, I_ay = 0.455 "
                              "kg.m2: > 3.3 rad/s); the car then creeps to rest from ~ this x R (1.6 m/s) with a "
                              "time constant ~ this R / a (0.2 s). On the wheel-centre speed instead, the brake "
                              "drives the rim at standstill and the rim on the tread spring oscillates (measured: "
                              "+-8 kN after the stop); a Coulomb brake on the rim belongs in the tire"),
    "driver_speed": ("m/s", 0.0, 0.0, 100.0, "Driver: target speed at t = 0 (0 = no speed control)"),
    "driver_acceleration": ("m/s2", 0.0, -10.0, 10.0, "Driver: rate of the target speed (ISO 4138 slow ramp)"),
    "driver_speed_gain": ("N.m.s/m", 600.0, 0.0, 1e5, "Driver: proportional gain, front-axle torque per m/s"),
    "driver_speed_integral": ("N.m/m", 1200.0, 0.0, 1e6, "Driver: integral gain, front-axle torque per m"),
    "brake_start": ("s", 1e9, 0.0, 1e9, "Driver: time of the brake step (drive torque then 0)"),
    "brake_ramp": ("s", 0.15, 1e-3, 10.0, "Driver: rise time of the brake torques"),
    "brake_torque_front": ("N.m", 0.0, 0.0, 1e5, "Driver: brake torque per front wheel after the ramp"),
    "brake_torque_rear": ("N.m", 0.0, 0.0, 1e5, "Driver: brake torque per rear wheel after the ramp"),
    "steer_start": ("s", 1e9, 0.0, 1e9, "Driver: start of the steering-wheel step (ISO 7401)"),
    "steer_ramp": ("s", 0.1, 1e-3, 10.0, "Driver: rise time of the steering-wheel step (ISO 7401: <= 0.15 s)"),
    "steer_step": ("rad", 0.0, -10.0, 10.0, "Driver: steering-wheel angle of the step"),
    "path_curvature": ("m-1", 0.0, -1.0, 1.0, "Driver: target path curvature 1/R (0 = no path control)"),
    "path_gain": ("rad.m.s", 30.0, 0.0, 1e4, "Driver: integral gain of the steering-wheel angle on the curvature "
                  "error (1/R - r/u); the steer starts at steering_ratio x wheelbase / R (Ackermann)"),
}

_WHEEL_IN = {"Fx": ("N", "Longitudinal tire force on the rim (wheel frame, the tire's Fx)"),
             "Fy": ("N", "Lateral tire force on the rim (wheel frame, the tire's Fy)"),
             "Fz": ("N", "Vertical tire force on the rim, up positive (the tire's Fz)"),
             "Mx": ("N.m", "Overturning moment of the tire (the tire's Mx; taken by the links, not used)"),
             "My": ("N.m", "Torque of the tire on the rim about +y (the tire's My = spin_torque): drives the spin"),
             "Mz": ("N.m", "Aligning moment of the tire (the tire's Mz): enters the yaw balance")}
_WHEEL_OUT = {"axle_x": ("m", "World x of the wheel centre (to the tire's axle_x)"),
              "axle_y": ("m", "World y of the wheel centre (to the tire's axle_y)"),
              "axle_z": ("m", "Height of the wheel centre above the road plane (to the tire's axle_z)"),
              "speed": ("m/s", "Wheel-centre velocity along the wheel heading (to the tire's speed)"),
              "lateral_velocity": ("m/s", "Wheel-centre velocity across the wheel heading, +y (to the tire's "
                                   "lateral_velocity)"),
              "camber": ("rad", "Camber of the wheel plane about +x (to the tire's camber)"),
              "yaw_rate": ("rad/s", "Yaw rate of the wheel (to the tire's yaw_rate)"),
              "spin_speed": ("rad/s", "Wheel spin about +y (to the tire's spin_speed, spin_mode 'speed')"),
              "wheel_torque": ("N.m", "Drive minus brake torque on the rim (to the tire's drive_torque, spin_mode "
                               "'torque')")}

_START_FZ = {"fl": 4170.0, "fr": 4170.0, "rl": 2670.0, "rr": 2670.0}
INPUTS = {"steering_wheel_angle": ("rad", 0.0, -10.0, 10.0, "Steering-wheel angle, > 0 turns left (added to the "
                                   "driver's)")}
for _w in WHEELS:
    INPUTS[f"drive_torque_{_w}"] = ("N.m", 0.0, -1e5, 1e5, f"Drive torque on wheel {_w} about +y (added to the "
                                    "driver's)")
    INPUTS[f"brake_torque_{_w}"] = ("N.m", 0.0, 0.0, 1e5, f"Brake torque on wheel {_w} (>= 0, added to the driver's)")
    for _n, (_u, _d) in _WHEEL_IN.items():
        INPUTS[f"{_n}_{_w}"] = (_u, _START_FZ[_w] if _n == "Fz" else 0.0, -1e7, 1e7, f"{_d} [{_u}], wheel {_w}")
    INPUTS[f"omega_{_w}"] = ("rad/s", 52.0, -1e4, 1e4, f"Spin of the tire's rim (the tire's omega; spin_in_body = "
                             f"0) [rad/s], wheel {_w}")

OUTPUTS = {}
for _w in WHEELS:
    for _n, (_u, _d) in _WHEEL_OUT.items():
        OUTPUTS[f"{_n}_{_w}"] = (_u, f"{_d} [{_u}], wheel {_w}")
OUTPUTS.update({
    "x": ("m", "World x of the CG [m]"), "y": ("m", "World y of the CG [m]"), "yaw": ("rad", "Yaw angle psi [rad]"),
    "vx": ("m/s", "Forward velocity u of the body [m/s]"), "vy": ("m/s", "Lateral velocity v of the body [m/s]"),
    "r": ("rad/s", "Yaw rate [rad/s]"),
    "ax": ("m/s2", "Longitudinal acceleration (sum F_x - drag) / m [m/s2]"),
    "ay": ("m/s2", "Lateral acceleration sum F_y / m [m/s2]"),
    "heave": ("m", "Heave of the sprung CG from the static position [m]"),
    "pitch": ("rad", "Pitch angle, nose down > 0 [rad]"), "roll": ("rad", "Roll angle, left up > 0 [rad]"),
    "body_acc_z": ("m/s2", "Vertical acceleration of the sprung CG [m/s2], gravity not included"),
    "steer_angle": ("rad", "Steer angle of the front wheels [rad]"),
    "steering_wheel": ("rad", "Steering-wheel angle, driver + input [rad]"),
})
# the wheel's heading in the world (to the tire's heading input), appended after every output so that no value
# reference of the Vehicle FMU moves
for _w in WHEELS:
    OUTPUTS[f"heading_{_w}"] = ("rad", f"Heading of the wheel plane's forward axis in the world, from +x about +z "
                                f"(counter-clockwise positive; body yaw + steer at the front, body yaw at the rear; "
                                f"to the tire's heading) [rad], wheel {_w}")
ERROR_MESSAGE_DESCRIPTION = "Last error reported by the FMU (empty if none); also sent to the FMI logger"


def corner_geometry(p) -> tuple[np.ndarray, np.ndarray]:
    """(x_i, y_i) [m] of the wheel centres relative to the CG, order fl, fr, rl, rr; shape (4,) each."""
    b = p["wheelbase"] - p["a_front"]
    x = np.array([p["a_front"], p["a_front"], -b, -b])
    y = np.array([p["track_front"] / 2, -p["track_front"] / 2, p["track_rear"] / 2, -p["track_rear"] / 2])
    return x, y


def static_loads(p) -> tuple[np.ndarray, np.ndarray]:
    """(sprung load F_s0,i on each spring, tire load F_z0,i) [N], shape (4,): the statics of a rigid body on four
    corners symmetric about x (sum = m_s g, moment balance about y: front share b / L)."""
    b = p["wheelbase"] - p["a_front"]
    front = p["m_s"] * p["g"] * b / p["wheelbase"] / 2
    rear = p["m_s"] * p["g"] * p["a_front"] / p["wheelbase"] / 2
    spring = np.array([front, front, rear, rear])
    mu = np.array([p["m_u_front"]] * 2 + [p["m_u_rear"]] * 2)
    return spring, spring + mu * p["g"]


def ride_matrices(p) -> tuple[np.ndarray, np.ndarray]:
    """Continuous ride system dx/dt = A x + B u: x = (z, theta, phi, z_u1..4, and their rates) (14,), u = (Fz_i -
    Fz0_i (4), pitch moment, roll moment) (6,); see the module docstring."""
    x, y = corner_geometry(p)
    t = np.zeros((4, 7))                                   # Delta = T q
    t[:, 0], t[:, 1], t[:, 2] = -1.0, x, -y
    t[:, 3:] = np.eye(4)
    k = np.diag([p["k_front"], p["k_front"], p["k_rear"], p["k_rear"]])
    for (i, j), ka in (((0, 1), p["k_arb_front"]), ((2, 3), p["k_arb_rear"])):
        k[np.ix_([i, j], [i, j])] += ka * np.array([[1.0, -1.0], [-1.0, 1.0]])
    c = np.diag([p["c_front"], p["c_front"], p["c_rear"], p["c_rear"]])
    stiff = t.T @ k @ t
    stiff[1, 1] -= p["m_s"] * p["g"] * p["h_cg"]           # gravity's destabilising pitch and roll moments
    stiff[2, 2] -= p["m_s"] * p["g"] * p["h_cg"]
    mass = np.diag([p["m_s"], p["I_yy"], p["I_xx"], p["m_u_front"], p["m_u_front"], p["m_u_rear"], p["m_u_rear"]])
    force = np.zeros((7, 6))
    force[3:, :4] = np.eye(4)
    force[1, 4] = force[2, 5] = 1.0
    minv = np.linalg.inv(mass)
    a = np.zeros((14, 14))
    a[:7, 7:] = np.eye(7)
    a[7:, :7] = -minv @ stiff
    a[7:, 7:] = -minv @ (t.T @ c @ t)
    bm = np.zeros((14, 6))
    bm[7:] = minv @ force
    return a, bm


def discretise(a: np.ndarray, b: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold (Phi, Gamma) of dx/dt = A x + B u for the step h [s]."""
    from scipy.linalg import expm

    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = a, b
    e = expm(aug * h)
    return e[:n, :n], e[:n, n:]


#: the Real variables in value-reference order (parameters, inputs, outputs: the order of the slave's variable table)
REAL_NAMES = (*PARAMETERS, *INPUTS, *OUTPUTS)
#: the inputs' and the outputs' positions in :data:`REAL_NAMES` (= their value references)
INPUT_POSITIONS = slice(len(PARAMETERS), len(PARAMETERS) + len(INPUTS))
OUTPUT_POSITIONS = slice(INPUT_POSITIONS.stop, len(REAL_NAMES))
if (list(INPUTS) != ["steering_wheel_angle", *(f"{n}_{w}" for w in WHEELS for n in vehicle_body.WHEEL_INPUTS)]
        or list(OUTPUTS) != [*(f"{n}_{w}" for w in WHEELS for n in vehicle_body.WHEEL_OUTPUTS),
                             *vehicle_body.BODY_OUTPUTS, *(f"heading_{w}" for w in WHEELS)]):
    raise ImportError("the Vehicle FMU's inputs or outputs are not in the order of tire_fmu/physics/vehicle_body.py")

# state vector layout: ride (14: q = z, theta, phi, z_u1..4 deviations, then their rates), planar (6: X, Y, psi, u,
# v, r), wheel spin (4), driver (2: integral of the speed error [m], steering-wheel angle of the path control [rad])
RIDE, PLANAR, SPIN, DRIVER = slice(0, 14), slice(14, 20), slice(20, 24), slice(24, 26)


class RealValues(MutableMapping):
    """name -> value of every variable of the body, the Real ones held in one float64 array in value-reference order
    (:data:`REAL_NAMES`; the compiled step reads the inputs and writes the outputs there, the slave sets and gets
    value references there), ``error_message`` beside it. Names cannot be added or removed."""

    def __init__(self):
        self.array = np.zeros(len(REAL_NAMES))
        self.index = {name: i for i, name in enumerate(REAL_NAMES)}
        self.error_message = ""

    def __getitem__(self, name: str):
        i = self.index.get(name)
        if i is None:
            if name == "error_message":
                return self.error_message
            raise KeyError(name)
        return float(self.array[i])

    def __setitem__(self, name: str, value) -> None:
        if name == "error_message":
            self.error_message = str(value)
        else:
            self.array[self.index[name]] = value

    def __delitem__(self, name: str) -> None:
        raise TypeError(f"the body's variables are fixed: {name!r} cannot be removed")

    def __iter__(self):
        yield from self.index
        yield "error_message"

    def __len__(self) -> int:
        return len(self.index) + 1


class VehicleModel(QuarterCarModel):
    """The vehicle body (module docstring) with the calls of :class:`quarter_car_model.QuarterCarModel`.

    The step is compiled (:func:`tire_fmu.physics.vehicle_body.body_step`, numba): it reads the inputs from and
    writes the outputs to the array of :class:`RealValues`, so a step costs a few microseconds (issue 23 item 4).
    """

    PARAMETERS, INPUTS, OUTPUTS = PARAMETERS, INPUTS, OUTPUTS
    STATE_SHAPE = (26,)

    def _new_values(self) -> RealValues:
        values = RealValues()
        # views of the array the compiled step reads and writes: the array lives as long as the instance
        self._inputs, self._outputs = values.array[INPUT_POSITIONS], values.array[OUTPUT_POSITIONS]
        return values

    @property
    def real_array(self) -> np.ndarray:
        """The values of the Real variables in value-reference order (:data:`REAL_NAMES`), shape (136,); a view."""
        return self._values.array

    def _wheel(self, name: str) -> list[float]:
        v = self._values
        return [v[f"{name}_{w}"] for w in WHEELS]

    def _constants(self) -> tuple[np.ndarray, np.ndarray, tuple]:
        """What the step needs of the parameters (fixed from exit_initialisation on): the constants ``k`` and the
        heave acceleration row ``acc`` of :mod:`tire_fmu.physics.vehicle_body`, and the continuous (A, B)."""
        v = self._values
        k = np.empty(vehicle_body.N_CONSTANTS)
        k[vehicle_body.K_X:vehicle_body.K_X + 4], k[vehicle_body.K_Y:vehicle_body.K_Y + 4] = corner_geometry(v)
        k[vehicle_body.K_FZ0:vehicle_body.K_FZ0 + 4] = static_loads(v)[1]
        k[vehicle_body.K_Z0:vehicle_body.K_Z0 + 4] = (v["axle_z0_front"],) * 2 + (v["axle_z0_rear"],) * 2
        k[vehicle_body.K_MASS] = mass = v["m_s"] + 2 * v["m_u_front"] + 2 * v["m_u_rear"]
        k[vehicle_body.K_MOMENT] = v["m_s"] * v["h_cg"] / mass
        k[vehicle_body.K_DRAG] = 0.5 * v["air_density"] * v["cd_area"]
        for index, name in vehicle_body.PARAMETER_CONSTANTS:
            k[index] = v[name]
        a, b = ride_matrices(v)
        return k, np.concatenate([a[7], b[7]]), (a, b)

    def _ride_step(self, step_size: float) -> np.ndarray:
        """[Phi | Gamma] (14, 20) of the ride for ``step_size`` [s], cached per step size."""
        ride = self._cache.get(step_size)
        if ride is None:
            if len(self._cache) > 64:
                self._cache.clear()
            ride = self._cache[step_size] = np.ascontiguousarray(np.hstack(discretise(*self._continuous, step_size)))
        return ride

    def initial_state(self) -> np.ndarray:
        """Static equilibrium, at ``initial_speed`` straight ahead, wheels spinning at speed / rolling_radius; a path
        controller starts at the Ackermann steer."""
        v = self._values
        self._cache = {}                    # the parameters are fixed from here on
        self._k, self._acc, self._continuous = self._constants()
        x = np.zeros(self.STATE_SHAPE)
        x[PLANAR] = [v["x0"] - v["a_front"], v["y0"], 0.0, v["initial_speed"], 0.0, 0.0]
        x[SPIN] = v["initial_speed"] / v["rolling_radius"]
        x[DRIVER.start + 1] = v["steering_ratio"] * v["wheelbase"] * v["path_curvature"]
        if v["driver_speed"] > 0 and v["driver_speed_integral"] > 0:
            x[DRIVER.start] = self._cruise_torque(v["initial_speed"]) / v["driver_speed_integral"]
        return x

    def _cruise_torque(self, speed: float) -> float:
        """Front-axle torque [N.m] of a steady cruise at ``speed`` [m/s] on the tire loads of initialisation: drag
        plus the tires' free-rolling resistance, sum (F_x,i + M_y,i / R) (steady state: M_y = -drive torque and
        F_x = drive torque / R + F_x,free), times R = tread_lever, the tread force's lever arm; the same for any
        torque the tires were initialised with, so the master's exchange in initialisation mode reaches it in one
        pass. (With the rolling_radius speed / omega instead, R_e(F_z) of the brush slip, 0.32395 m against the
        lever's 0.32 m, each pass only shrinks the error by 1 - R / lever = -0.012: measured, the front F_z started
        2.4e-6 off the closed-form statics.)"""
        v = self._values
        radius = v["tread_lever"]
        resistance = sum(fx + my / radius for fx, my in zip(self._wheel("Fx"), self._wheel("My")))
        return (0.5 * v["air_density"] * v["cd_area"] * speed * abs(speed) - resistance) * radius

    def set(self, name: str, value) -> int:
        """As the quarter car's; in initialisation an input (a tire load) also updates the initial outputs."""
        status = super().set(name, value)
        if self.variables[name] == "input" and self._mode in ("instantiated", "initialization"):
            self._update_outputs()
        return status

    def set_inputs(self, names, values) -> bool:
        """As the quarter car's (a master's every-step fmi2SetReal), into the array of the Real variables."""
        if self._mode != "stepping" or not self._input_names.issuperset(names):
            return False
        index = self._values.index
        self._values.array[[index[name] for name in names]] = [float(value) for value in values]
        return True

    def set_real_inputs(self, positions, values) -> bool:
        """Set the Real variables at ``positions`` (value references, an int array; the caller checked that they are
        inputs) to ``values`` while stepping: True when done; False, and nothing set, when not stepping."""
        if self._mode != "stepping":
            return False
        self._values.array[positions] = values
        return True

    def advance(self, step_size: float) -> np.ndarray:
        """The state after one communication step with the tire loads held (module docstring); the outputs are not
        touched (:meth:`do_step` runs the compiled step and the outputs in one call)."""
        x = np.empty(self.STATE_SHAPE)
        vehicle_body.advance(self._inputs, self._x, self._k, self._ride_step(float(step_size)), float(step_size),
                             self.time, x)
        return x

    def do_step(self, current_time, step_size) -> int:
        """As the quarter car's (same checks, messages and error state), with the step and the outputs compiled."""
        refused = self._refusal(current_time, step_size)
        if refused is not None:
            return refused
        x = np.empty(self.STATE_SHAPE)
        try:
            h = float(step_size)
            result = vehicle_body.body_step(self._inputs, self._x, self._k, self._ride_step(h), self._acc, h,
                                            self.time, x, self._outputs)
        except Exception as exc:  # a model failure is an error of the step, never an exception
            return self._fail(f"doStep at t={current_time!r} s: {type(exc).__name__}: {exc}")
        if result == vehicle_body.INPUT_NOT_FINITE:
            return self._fail(super()._check_inputs(current_time))
        if result != vehicle_body.STEP_OK:
            return self._fail(f"doStep at t={current_time!r} s: the state became non-finite")
        self._x = x
        self.time = current_time + step_size
        return OK

    def _update_outputs(self):
        if self._mode not in ("stepping", "failed"):
            # before stepping the outputs are the initial state's for the parameters set so far (the initial
            # unknowns a master reads in initialisation mode to start the tires in the same equilibrium)
            if self._check_parameters():
                return
            self._x = self.initial_state()
        vehicle_body.outputs(self._inputs, self._x, self._k, self._acc, self.time, self._outputs)

    def set_state(self, state):
        """As the quarter car's, into the array of the Real variables (a state of other parameters brings its own
        constants)."""
        values = self._values
        super().set_state(state)
        restored, self._values = self._values, values
        for name, value in restored.items():
            values[name] = value
        if self._mode in ("stepping", "failed"):
            self._k, self._acc, self._continuous = self._constants()
