"""The communication step of the vehicle body (issue 23), compiled: the equations of ``fmu_build/vehicle_model.py``.

The body's physics -- planar handling, the linear 14-state ride, wheel spin, the driver -- is documented in the
module docstring of ``fmu_build/vehicle_model.py`` (the Vehicle FMU's model, which builds the arrays below and calls
:func:`body_step`).  This module holds its per-step arithmetic as numba kernels (:func:`tire_fmu.numerics._jit.kernel`:
no Python objects, GIL released, cached by content) working on flat float64 arrays, so that a step of the body costs
a few microseconds beside the four tires' (issue 23 item 4: the full vehicle at 1 ms in real-time factor <= 0.5).
The operations and their order are those of the Python formulation it replaced (tests/simulation/
test_vehicle_body_kernel.py keeps that formulation and checks the two agree to rounding); the ride's two
matrix-vector products are plain loops here, BLAS's dgemv there, the only place the rounding may differ.

Arrays (float64, C order):

- ``u`` (:data:`N_INPUTS`,): the inputs in the Vehicle FMU's order, ``steering_wheel_angle`` then per wheel
  (fl, fr, rl, rr) the :data:`WHEEL_INPUTS` (``u[1 + 9 i + j]``);
- ``x`` (:data:`N_STATE`,): the state, ride (0-13: z, theta, phi, z_u1..4, their rates), planar (14-19: X, Y, psi,
  u, v, r), wheel spin (20-23), driver (24: integral of the speed error [m]; 25: the path control's steering-wheel
  angle [rad]);
- ``k`` (:data:`N_CONSTANTS`,): the constants of the parameters, indices ``K_*`` (wheel quantities 4 each);
- ``ride`` (14, 20): the zero-order-hold step [Phi | Gamma] of the ride for the step size;
- ``acc`` (20,): the row of the heave acceleration in [A | B] (the output ``body_acc_z``);
- ``y`` (:data:`N_OUTPUTS`,): the outputs in the Vehicle FMU's order, per wheel the :data:`WHEEL_OUTPUTS`
  (``y[9 i + j]``), then :data:`BODY_OUTPUTS`, then the wheels' ``heading``.
"""

from __future__ import annotations

import math

from ..numerics._jit import kernel

#: per-wheel inputs, in their order within each wheel's block of ``u``
WHEEL_INPUTS = ("drive_torque", "brake_torque", "Fx", "Fy", "Fz", "Mx", "My", "Mz", "omega")
#: per-wheel outputs, in their order within each wheel's block of ``y`` (``heading`` comes after BODY_OUTPUTS)
WHEEL_OUTPUTS = ("axle_x", "axle_y", "axle_z", "speed", "lateral_velocity", "camber", "yaw_rate", "spin_speed",
                 "wheel_torque")
BODY_OUTPUTS = ("x", "y", "yaw", "vx", "vy", "r", "ax", "ay", "heave", "pitch", "roll", "body_acc_z", "steer_angle",
                "steering_wheel")
N_INPUTS, N_OUTPUTS, N_STATE = 1 + 4 * len(WHEEL_INPUTS), 4 * len(WHEEL_OUTPUTS) + len(BODY_OUTPUTS) + 4, 26

# offsets in a wheel's input block, and of the body outputs and headings in y
_DRIVE, _BRAKE, _FX, _FY, _FZ, _MY, _MZ, _OMEGA = 1, 2, 3, 4, 5, 7, 8, 9
_Y_BODY, _Y_HEADING = 36, 50
# state offsets: ride 0-13 (q, then dq/dt), planar 14-19, spin 20-23, driver 24-25
_PLANAR, _SPEED, _SPIN, _SPEED_INTEGRAL, _PATH_STEER = 14, 17, 20, 24, 25

#: indices of ``k``: corner x_i, y_i [m], static tire loads F_z0,i [N], static axle heights [m] (4 each), then scalars
K_X, K_Y, K_FZ0, K_Z0 = 0, 4, 8, 12
K_MASS, K_MOMENT, K_DRAG = 16, 17, 18      # m [kg], m_s h / m [m], 0.5 rho C_d A [kg/m]
#: the constants taken as they are from the parameters: (index in k, parameter name)
PARAMETER_CONSTANTS = ((19, "I_zz"), (20, "I_wheel"), (21, "steering_ratio"), (22, "roll_camber"),
                       (23, "brake_smoothing_speed"), (24, "spin_in_body"), (25, "driver_speed"),
                       (26, "driver_acceleration"), (27, "driver_speed_gain"), (28, "driver_speed_integral"),
                       (29, "brake_start"), (30, "brake_ramp"), (31, "brake_torque_front"), (32, "brake_torque_rear"),
                       (33, "steer_start"), (34, "steer_ramp"), (35, "steer_step"), (36, "path_curvature"),
                       (37, "path_gain"))
(K_IZZ, K_IWHEEL, K_RATIO, K_CAMBER, K_EPS, K_SPIN_IN_BODY, K_DS, K_DA, K_GAIN, K_INTEGRAL, K_BRAKE_START,
 K_BRAKE_RAMP, K_BRAKE_FRONT, K_BRAKE_REAR, K_STEER_START, K_STEER_RAMP, K_STEER_STEP, K_CURVATURE,
 K_PATH_GAIN) = (i for i, _ in PARAMETER_CONSTANTS)
N_CONSTANTS = 38

#: :func:`body_step`'s results: the step is done, an input is not finite, the state became non-finite (in the last
#: two cases the new state is garbage and the outputs are unchanged)
STEP_OK, INPUT_NOT_FINITE, STATE_NOT_FINITE = 0, 1, 2


@kernel
def spin_step(omega: float, drive: float, tire: float, brake: float, inertia: float, h: float) -> float:
    """Exact step of I domega/dt = drive + tire - brake sgn(omega) with the torques held [N.m]: a wheel that reaches
    omega = 0 stops there, and a wheel at rest stays while |drive + tire| <= brake (Coulomb friction)."""
    free = drive + tire
    if omega == 0.0 and abs(free) <= brake:
        return 0.0
    direction = math.copysign(1.0, omega if omega != 0.0 else free)
    new = omega + h * (free - brake * direction) / inertia
    return 0.0 if omega != 0.0 and new * omega < 0.0 else new


@kernel
def driver(u, x, k, t: float):
    """(steering-wheel angle [rad], drive torques (4,), brake torques (4,) [N.m]) of the driver + inputs at t [s]."""
    steer = u[0] + x[_PATH_STEER]
    steer += k[K_STEER_STEP] * min(max((t - k[K_STEER_START]) / k[K_STEER_RAMP], 0.0), 1.0)
    d0, d1, d2, d3 = u[_DRIVE], u[9 + _DRIVE], u[18 + _DRIVE], u[27 + _DRIVE]
    b0, b1, b2, b3 = u[_BRAKE], u[9 + _BRAKE], u[18 + _BRAKE], u[27 + _BRAKE]
    braking = min(max((t - k[K_BRAKE_START]) / k[K_BRAKE_RAMP], 0.0), 1.0)
    if k[K_DS] > 0 and braking == 0.0:           # PI speed control on the front wheels
        error = k[K_DS] + k[K_DA] * t - x[_SPEED]
        half = 0.5 * (k[K_GAIN] * error + k[K_INTEGRAL] * x[_SPEED_INTEGRAL])
        d0 += half
        d1 += half
    if braking > 0.0:
        front, rear = braking * k[K_BRAKE_FRONT], braking * k[K_BRAKE_REAR]
        b0, b1, b2, b3 = b0 + front, b1 + front, b2 + rear, b3 + rear
    return steer, (d0, d1, d2, d3), (b0, b1, b2, b3)


@kernel
def body_forces(u, k, steer_front: float):
    """(sum F_x, sum F_y) [N] in the body frame and the yaw moment [N.m] of the held tire loads (front wheels
    steered by ``steer_front`` [rad])."""
    c, s = math.cos(steer_front), math.sin(steer_front)
    fx_sum = fy_sum = mz = 0.0
    for i in range(4):
        fxw, fyw, mzw = u[9 * i + _FX], u[9 * i + _FY], u[9 * i + _MZ]
        if i < 2:
            fx, fy = c * fxw - s * fyw, s * fxw + c * fyw
        else:
            fx, fy = fxw, fyw
        fx_sum, fy_sum = fx_sum + fx, fy_sum + fy
        mz += k[K_X + i] * fy - k[K_Y + i] * fx + mzw
    return fx_sum, fy_sum, mz


@kernel
def ride_input(u, k, fx: float, fy: float, speed: float):
    """(F_z,i - F_z0,i (4), pitch moment -m_s h a_x, roll moment m_s h a_y) with a = (tire forces - drag) / m."""
    return (u[_FZ] - k[K_FZ0], u[9 + _FZ] - k[K_FZ0 + 1], u[18 + _FZ] - k[K_FZ0 + 2], u[27 + _FZ] - k[K_FZ0 + 3],
            -k[K_MOMENT] * (fx - k[K_DRAG] * speed * abs(speed)), k[K_MOMENT] * fy)


@kernel
def planar_rates(s, fx: float, fy: float, mz: float, k):
    """d/dt of s = (X, Y, psi, u, v, r) with the body-frame tire force sums (fx, fy) [N] and yaw moment mz [N.m]."""
    psi, speed, v, r = s[2], s[3], s[4], s[5]
    drag = k[K_DRAG] * speed * abs(speed)
    c, sn = math.cos(psi), math.sin(psi)
    return (speed * c - v * sn, speed * sn + v * c, r, (fx - drag) / k[K_MASS] + v * r, fy / k[K_MASS] - speed * r,
            mz / k[K_IZZ])


@kernel
def _shifted(s, a: float, d):
    """s + a d for 6-tuples."""
    return (s[0] + a * d[0], s[1] + a * d[1], s[2] + a * d[2], s[3] + a * d[3], s[4] + a * d[4], s[5] + a * d[5])


@kernel
def planar_rk4(s, fx: float, fy: float, mz: float, k, h: float):
    """One classical Runge-Kutta step of :func:`planar_rates` over h [s], the forces held."""
    k1 = planar_rates(s, fx, fy, mz, k)
    k2 = planar_rates(_shifted(s, 0.5 * h, k1), fx, fy, mz, k)
    k3 = planar_rates(_shifted(s, 0.5 * h, k2), fx, fy, mz, k)
    k4 = planar_rates(_shifted(s, h, k3), fx, fy, mz, k)
    w = h / 6.0
    return (s[0] + w * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]), s[1] + w * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
            s[2] + w * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]), s[3] + w * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3]),
            s[4] + w * (k1[4] + 2 * k2[4] + 2 * k3[4] + k4[4]), s[5] + w * (k1[5] + 2 * k2[5] + 2 * k3[5] + k4[5]))


@kernel
def advance(u, x0, k, ride, h: float, t: float, x) -> None:
    """Write into ``x`` the state after one step h [s] from ``x0`` at t [s] with the inputs held: the ride exactly
    (``ride`` = [Phi | Gamma]), the planar motion by RK4, the spin exactly with the brake clamp, the driver's
    integrators by Euler (fmu_build/vehicle_model.py's docstring)."""
    steer, drive, brake = driver(u, x0, k, t)
    fx, fy, mz = body_forces(u, k, steer / k[K_RATIO])
    w = ride_input(u, k, fx, fy, x0[_SPEED])
    for j in range(14):                          # x_ride = Phi x0_ride + Gamma w
        free = 0.0
        for m in range(14):
            free += ride[j, m] * x0[m]
        forced = 0.0
        for n in range(6):
            forced += ride[j, 14 + n] * w[n]
        x[j] = free + forced
    s = planar_rk4((x0[14], x0[15], x0[16], x0[17], x0[18], x0[19]), fx, fy, mz, k, h)
    for j in range(6):
        x[_PLANAR + j] = s[j]
    for i in range(4):
        if k[K_SPIN_IN_BODY] > 0.5:
            x[_SPIN + i] = spin_step(x0[_SPIN + i], drive[i], u[9 * i + _MY], brake[i], k[K_IWHEEL], h)
        else:                                    # the tires integrate their spin: the body mirrors it
            x[_SPIN + i] = u[9 * i + _OMEGA]
    x[_SPEED_INTEGRAL], x[_PATH_STEER] = x0[_SPEED_INTEGRAL], x0[_PATH_STEER]
    if k[K_DS] > 0:
        x[_SPEED_INTEGRAL] += h * (k[K_DS] + k[K_DA] * t - x0[_SPEED])
    if k[K_CURVATURE] != 0.0:
        curvature = x0[_PLANAR + 5] / max(abs(x0[_SPEED]), 1.0)
        x[_PATH_STEER] += h * k[K_PATH_GAIN] * (k[K_CURVATURE] - curvature)


@kernel
def outputs(u, x, k, acc, t: float, y) -> None:
    """Write into ``y`` the outputs of the state ``x`` with the inputs ``u`` and the driver at t [s]."""
    steer, drive, brake = driver(u, x, k, t)
    delta = steer / k[K_RATIO]
    big_x, big_y, psi, speed, vy, r = x[14], x[15], x[16], x[17], x[18], x[19]
    cd, sd, c, s = math.cos(delta), math.sin(delta), math.cos(psi), math.sin(psi)
    camber = k[K_CAMBER] * x[2]
    for i in range(4):
        xc, yc = k[K_X + i], k[K_Y + i]
        vx_w, vy_w = speed - r * yc, vy + r * xc
        if i < 2:                                # the front wheels' frame is steered by delta
            vx_w, vy_w = cd * vx_w + sd * vy_w, -sd * vx_w + cd * vy_w
        o = 9 * i
        y[o], y[o + 1], y[o + 2] = big_x + c * xc - s * yc, big_y + s * xc + c * yc, k[K_Z0 + i] + x[3 + i]
        y[o + 3], y[o + 4], y[o + 5], y[o + 6], y[o + 7] = vx_w, vy_w, camber, r, x[_SPIN + i]
        y[o + 8] = drive[i] - brake[i] * min(max(u[9 * i + _OMEGA] / k[K_EPS], -1.0), 1.0)
        y[_Y_HEADING + i] = psi + delta if i < 2 else psi       # parallel steer (steering_ratio)
    fx, fy, _mz = body_forces(u, k, delta)
    w = ride_input(u, k, fx, fy, speed)
    free = 0.0
    for m in range(14):
        free += acc[m] * x[m]
    forced = 0.0
    for n in range(6):
        forced += acc[14 + n] * w[n]
    b = _Y_BODY
    y[b], y[b + 1], y[b + 2], y[b + 3], y[b + 4], y[b + 5] = big_x, big_y, psi, speed, vy, r
    y[b + 6], y[b + 7] = (fx - k[K_DRAG] * speed * abs(speed)) / k[K_MASS], fy / k[K_MASS]
    y[b + 8], y[b + 9], y[b + 10], y[b + 11] = x[0], x[1], x[2], free + forced
    y[b + 12], y[b + 13] = delta, steer


@kernel
def body_step(u, x0, k, ride, acc, h: float, t: float, x, y) -> int:
    """One communication step: :func:`advance` from ``x0`` into ``x``, then, if the inputs and the new state are
    finite, :func:`outputs` of ``x`` (at the step's start time t, as the Python formulation had it) into ``y``;
    returns STEP_OK, INPUT_NOT_FINITE or STATE_NOT_FINITE (then ``y`` is unchanged)."""
    for j in range(N_INPUTS):
        if not math.isfinite(u[j]):
            return INPUT_NOT_FINITE
    advance(u, x0, k, ride, h, t, x)
    for j in range(N_STATE):
        if not math.isfinite(x[j]):
            return STATE_NOT_FINITE
    outputs(u, x, k, acc, t, y)
    return STEP_OK
