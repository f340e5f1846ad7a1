"""The five full-vehicle manoeuvres of :mod:`.vehicle`: their settings (body driver parameters, the road) and their
figures and physical checks (each with its tolerance and where it comes from).

Conventions: ISO 8855 axes (x forward, y left, z up), SI units; the recorded signals are the ones of
:data:`tire_fmu.scenarios.vehicle.SIGNALS` (``body.*``, ``tire_<w>.*``), sample 0 after initialisation.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from . import schema as sc
from .output import round_sig

WHEELS = ("fl", "fr", "rl", "rr")
MANOEUVRES = ("bump", "braking", "step_steer", "steady_circle", "rough_road")

#: body parameters a manoeuvre sets (not in the scenario's [body] table)
SET_BY_MANOEUVRE = ("initial_speed", "driver_speed", "driver_acceleration", "brake_start", "brake_torque_front",
                    "brake_torque_rear", "steer_start", "steer_step", "path_curvature", "axle_z0_front",
                    "axle_z0_rear", "rolling_radius", "spin_in_body")

MANOEUVRE_KEYS = {
    # bump
    "cleat_height_m": sc.number("bump: cleat height (left wheels only)", "m", 0.02, gt=0.0, le=0.1),
    "cleat_width_m": sc.number("bump: cleat width", "m", 0.05, gt=0.0, le=1.0),
    "cleat_distance_m": sc.number("bump: cleat's leading edge ahead of the front axle at t = 0", "m", 1.5,
                                  gt=0.3, le=100.0),
    "settle_window_s": sc.number("bump / rough road: final window of the total-Fz check", "s", 0.3, gt=0.0),
    # braking
    "target_deceleration_g": sc.number("braking: deceleration the brake torques are sized for (ideal "
                                       "distribution)", "g", 0.8, gt=0.0, le=1.5),
    "brake_start_s": sc.number("braking: time of the brake step", "s", 0.1, ge=0.0),
    # step steer
    "steering_wheel_deg": sc.number("step steer: steering-wheel angle of the step", "deg", 19.0, gt=-360.0,
                                    le=360.0),
    "steer_start_s": sc.number("step steer: start of the steering ramp", "s", 0.2, ge=0.0),
    # steady circle
    "radius_m": sc.number("steady circle: path radius (> 0 turns left)", "m", 40.0, gt=5.0, le=1000.0),
    "speed_rate_m_s2": sc.number("steady circle: rate of the target speed (quasi-steady ramp)", "m/s2", 0.3,
                                 ge=0.0, le=3.0),
    "fit_from_s": sc.number("steady circle: start of the understeer fit (after the path controller settles)",
                            "s", 2.0, ge=0.0),
    # rough road
    "rms_m": sc.number("rough road: RMS height of the random road", "m", 0.004, gt=0.0, le=0.05),
    "seed": sc.integer("rough road: seed of the random road", 1, ge=0),
}


def body_defaults() -> dict[str, float]:
    """The Vehicle FMU's parameter start values."""
    from fmu_build.vehicle_model import PARAMETERS

    return {name: spec[1] for name, spec in PARAMETERS.items()}


def corner_loads(body: Mapping[str, Any]) -> np.ndarray:
    """Static tire loads F_z0 [N] (fl, fr, rl, rr) of the body parameters (closed-form statics)."""
    from fmu_build.vehicle_model import static_loads

    return static_loads({**body_defaults(), **body})[1]


def total_mass(body: Mapping[str, Any]) -> float:
    """m_s + 2 m_u,front + 2 m_u,rear [kg]."""
    b = {**body_defaults(), **body}
    return b["m_s"] + 2 * b["m_u_front"] + 2 * b["m_u_rear"]


def _mu(tire: Mapping[str, Any]) -> float:
    from ..parameters import DEFAULT_SET, PARAMETER_SPECS, load_parameter_set

    p = load_parameter_set(tire.get("parameter_set") or DEFAULT_SET,
                           **{k: v for k, v in tire.items() if k in PARAMETER_SPECS})
    return float(p.mu)


# ---- settings per manoeuvre: (body parameters, tire parameters) ------------------------------------------------
def _setup_bump(man, body, tire, settings):
    """A grid road (README "World road"): the cleat on the left half (y > 0.05 m), flat on the right; its edges
    ramp over 0.1 mm (the grid's bilinear interpolation in x)."""
    h, w, x0 = man["cleat_height_m"], man["cleat_width_m"], man["cleat_distance_m"]
    rows = [(-50.0, 0.0), (x0 - 1e-4, 0.0), (x0, h), (x0 + w, h), (x0 + w + 1e-4, 0.0), (1e4, 0.0)]
    folder = Path(settings.get("road_dir", ".")).resolve()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"left_cleat_{h:g}x{w:g}_at_{x0:g}.csv"
    lines = ["x\\y,-10.0,0.05,0.1,10.0"] + [f"{x!r},0.0,0.0,{z!r},{z!r}" for x, z in rows]
    path.write_text("\n".join(lines) + "\n")
    settings["cleat_position"] = x0
    return {"driver_speed": settings["speed"]}, {"road_profile": f"grid:path={path}"}


def _setup_braking(man, body, tire, settings):
    """Brake torques of the ideal distribution for the target deceleration z g: axle loads m g (b + z h) / L
    front, m g (a - z h) / L rear (Gillespie, Sec. 3 "Braking performance"), torque = share x z x radius."""
    z, m, g = man["target_deceleration_g"], total_mass(body), body["g"]
    L, a, h = body["wheelbase"], body["a_front"], body["h_cg"]
    radius = body.get("rolling_radius", 0.32)
    front = m * g * (L - a + z * h) / L * z / 2 * radius
    rear = m * g * (a - z * h) / L * z / 2 * radius
    settings["brake_start"] = man["brake_start_s"]
    return ({"brake_start": man["brake_start_s"], "brake_torque_front": front, "brake_torque_rear": rear,
             "driver_speed": settings["speed"]}, {})


def _setup_step_steer(man, body, tire, settings):
    settings["steer_start"] = man["steer_start_s"]
    return ({"steer_start": man["steer_start_s"], "steer_step": math.radians(man["steering_wheel_deg"]),
             "driver_speed": settings["speed"]}, {})


def _setup_circle(man, body, tire, settings):
    """Constant radius (ISO 4138, slowly increasing speed): the path controller holds r / u at 1 / R."""
    return ({"path_curvature": 1.0 / man["radius_m"], "driver_speed": settings["speed"],
             "driver_acceleration": man["speed_rate_m_s2"], "path_gain": 100.0}, {})


def _setup_rough(man, body, tire, settings):
    """The random road of the benchmarks ('random:rms=0.004,seed=1', ISO 8608 waviness 2, 0.05-5 m), the same at
    every y (both tracks see it: heave and pitch, no roll excitation)."""
    return {"driver_speed": settings["speed"]}, {"road_profile": f"random:rms={man['rms_m']!r},seed={man['seed']}"}


SETUP: dict[str, Callable] = {"bump": _setup_bump, "braking": _setup_braking, "step_steer": _setup_step_steer,
                              "steady_circle": _setup_circle, "rough_road": _setup_rough}


# ---- figures and checks ------------------------------------------------------------------------------------------
def _total_fz(rec) -> np.ndarray:
    return sum(rec[f"tire_{w}.Fz"] for w in WHEELS)


def _onset(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time |y - y[0]| exceeds ``level``, linearly interpolated between samples (nan if never)."""
    dev = np.abs(y - y[0])
    idx = np.flatnonzero(dev > level)
    if not len(idx) or idx[0] == 0:
        return math.nan
    i = idx[0]
    return float(t[i - 1] + (level - dev[i - 1]) / (dev[i] - dev[i - 1]) * (t[i] - t[i - 1]))


def evaluate_bump(rec, settings, body) -> dict:
    """Static corner loads: after initialisation (sample 0) the closed-form statics within 1e-6 (the load search
    solves the axle height to 1e-12 m), and until the cleat within 1e-4 (the tires' brush states settle by ~0.01 N
    in F_x over the first 70 ms, which moves load between the axles through the pitch moment); the rear delay =
    wheelbase / speed (tolerance two communication steps, 2 ms at 1 ms: the onset detection through the two
    Jacobi exchanges, plus the front/rear reach difference of the two loaded radii, < 0.2 ms); the total Fz = m g
    after the event (mean over the final window; 1 %: the residual ride motion's mean acceleration)."""
    t, loads, dt = rec["time"], corner_loads(body), settings["dt"]
    weight = total_mass(body) * body["g"]
    reach = 0.35                                    # beyond any contact half-length + the cleat's reach [m]
    before = t < (settings["cleat_position"] - reach) / settings["speed"]
    static_err = max(float(np.max(np.abs(rec[f"tire_{w}.Fz"][before] / loads[i] - 1.0)))
                     for i, w in enumerate(WHEELS))
    start_err = max(abs(float(rec[f"tire_{w}.Fz"][0]) / loads[i] - 1.0) for i, w in enumerate(WHEELS))
    level = 100.0                                   # N: an onset well above the flat-road drift (< 1 N)
    t_front, t_rear = _onset(t, rec["tire_fl.Fz"], level), _onset(t, rec["tire_rl.Fz"], level)
    speed = float(np.mean(rec["body.vx"][(t >= t_front) & (t <= t_rear)])) if t_rear > t_front else math.nan
    expected = body["wheelbase"] / speed
    window = t >= t[-1] - settings["man"]["settle_window_s"]
    total_err = float(np.mean(_total_fz(rec)[window]) / weight - 1.0)
    return {"static_corner_loads_N": [round_sig(x) for x in loads], "static_start_rel_error": start_err,
            "static_max_rel_error": static_err, "static_ok": bool(start_err <= 1e-6 and static_err <= 1e-4),
            "front_left_onset_s": t_front, "rear_left_onset_s": t_rear, "rear_delay_s": t_rear - t_front,
            "wheelbase_over_speed_s": expected,
            "rear_delay_ok": bool(abs(t_rear - t_front - expected) <= 2 * dt),
            "weight_N": weight, "total_Fz_final_rel_error": total_err, "total_Fz_ok": bool(abs(total_err) <= 0.01),
            "Fz_fl_peak_N": float(np.max(rec["tire_fl.Fz"])), "Fz_fr_peak_N": float(np.max(rec["tire_fr.Fz"])),
            "body_acc_peak_m_s2": float(np.max(np.abs(rec["body.body_acc_z"])))}


def evaluate_braking(rec, settings, body) -> dict:
    """Stopping distance and decelerations from the brake step to standstill (u < 0.05 m/s). The mean fully
    developed deceleration MFDD = (v_b^2 - v_e^2) / (2 (s_e - s_b)) between 0.8 v_0 and 0.1 v_0 (UN ECE R13-H,
    Annex 3). Checks: MFDD <= mu g + the drag's share at v_0 (a friction-limited car cannot brake harder), MFDD
    within 10 % of the deceleration the brakes were sized for (the ideal distribution, a second route), and once at
    rest the car stays there (|u| <= 0.05 m/s to the end)."""
    t, u, x = rec["time"], rec["body.vx"], rec["body.x"]
    t0 = settings["brake_start"]
    k0 = int(np.searchsorted(t, t0))
    v0 = float(u[k0])
    stopped = np.flatnonzero((t > t0) & (u < 0.05))
    k1 = int(stopped[0]) if len(stopped) else len(t) - 1
    mu, g, m = _mu(settings["tire"]), body["g"], total_mass(body)
    drag = 0.5 * body["air_density"] * body["cd_area"] * v0 ** 2 / m
    kb = k0 + int(np.argmax(u[k0:] <= 0.8 * v0))
    ke = k0 + int(np.argmax(u[k0:] <= 0.1 * v0))
    mfdd = (u[kb] ** 2 - u[ke] ** 2) / (2 * (x[ke] - x[kb])) if ke > kb else math.nan
    target = settings["man"]["target_deceleration_g"] * g
    return {"brake_start_s": t0, "brake_speed_m_s": v0, "stopped": bool(len(stopped)),
            "stopping_time_s": float(t[k1] - t0),
            "stopping_distance_m": float(x[k1] - x[k0]), "mean_deceleration_m_s2": v0 / float(t[k1] - t0),
            "mfdd_m_s2": float(mfdd), "target_deceleration_m_s2": target, "mu": mu,
            "friction_limit_m_s2": mu * g + drag,
            "deceleration_bound_ok": bool(mfdd <= mu * g + drag),
            "deceleration_target_ok": bool(abs(mfdd / target - 1.0) <= 0.10),
            "stopped_ok": bool(len(stopped)),
            "standstill_max_speed_m_s": float(np.max(np.abs(u[k1:]))),
            "held_ok": bool(len(stopped) and np.max(np.abs(u[k1:])) <= 0.05),
            "peak_slip_ratio": float(np.min([np.min(rec[f"tire_{w}.slip_ratio"][k0:k1 + 1]) for w in WHEELS]))}


def _steady(y: np.ndarray, t: np.ndarray, window: float) -> float:
    return float(np.mean(y[t >= t[-1] - window]))


def evaluate_step_steer(rec, settings, body) -> dict:
    """ISO 7401 step steer: response time (50 % of the steering-wheel step to 90 % of the steady yaw rate), peak
    response time, overshoot of the yaw rate, steady yaw-rate gain. Checks: the steady yaw rate equals a_y / u
    (steady turning, v' = 0; 2 %: the residual transients of the final 0.3 s), and the linear 2-DOF bicycle
    model with the axles' cornering stiffness measured in this run (F_y / alpha at steady state) gives the same
    steady yaw rate within 10 % (it has no roll and no tire lag; Genta, Motor Vehicle Dynamics, Sec. 5.8)."""
    t, r, sw = rec["time"], rec["body.r"], rec["body.steering_wheel"]
    window = 0.3
    r_ss, ay_ss, u_ss = _steady(r, t, window), _steady(rec["body.ay"], t, window), _steady(rec["body.vx"], t, window)
    sw_ss = _steady(sw, t, window)
    t50 = float(t[np.argmax(np.abs(sw) >= 0.5 * abs(sw_ss))])
    t90 = float(t[np.argmax(np.abs(r) >= 0.9 * abs(r_ss))])
    k_peak = int(np.argmax(np.abs(r)))
    c_f, c_r = (_axle_cornering_stiffness(rec, t, ("fl", "fr"), window),
                _axle_cornering_stiffness(rec, t, ("rl", "rr"), window))
    delta = sw_ss / body["steering_ratio"]
    r_bicycle = _bicycle_yaw_rate(delta, u_ss, c_f, c_r, body)
    return {"steady_yaw_rate_deg_s": math.degrees(r_ss), "steady_lateral_acc_m_s2": ay_ss,
            "response_time_s": t90 - t50, "peak_response_time_s": float(t[k_peak]) - t50,
            "yaw_rate_overshoot": float(np.abs(r[k_peak]) / abs(r_ss) - 1.0),
            "yaw_rate_gain_1_s": r_ss / delta, "cornering_stiffness_front_N_rad": c_f,
            "cornering_stiffness_rear_N_rad": c_r, "bicycle_yaw_rate_deg_s": math.degrees(r_bicycle),
            "steady_turn_ok": bool(abs(r_ss * u_ss / ay_ss - 1.0) <= 0.02),
            "bicycle_ok": bool(abs(r_ss / r_bicycle - 1.0) <= 0.10)}


def _axle_cornering_stiffness(rec, t, wheels, window) -> float:
    """Cornering stiffness of an axle [N/rad]: sum F_y / mean alpha over the final window."""
    fy = sum(_steady(rec[f"tire_{w}.Fy"], t, window) for w in wheels)
    alpha = np.mean([_steady(rec[f"tire_{w}.slip_angle"], t, window) for w in wheels])
    return float(fy / alpha)


def _bicycle_yaw_rate(delta: float, u: float, c_f: float, c_r: float, body) -> float:
    """Steady yaw rate of the linear bicycle model r = u delta / (L + K u^2), K = (m / L)(b / C_f - a / C_r)."""
    m, L, a = total_mass(body), body["wheelbase"], body["a_front"]
    k = m / L * ((L - a) / c_f - a / c_r)
    return u * delta / (L + k * u ** 2)


def evaluate_circle(rec, settings, body) -> dict:
    """ISO 4138 constant radius: the front steer angle delta_f against a_y / g from ``fit_from_s`` on. The path
    controller holds the radius within ~0.5 % (an integral loop lags a ramp), so the Ackermann angle is taken at
    the actual radius R = u / r of each sample: K = d(delta_f - L / R) / d(a_y / g) [deg/g] (at exactly constant
    radius the same as ISO 4138's steer-angle gradient over the steering ratio), whose intercept must be 0
    (checked within 0.05 deg). Second route: the steady-state bicycle identity delta_f - L / R = alpha_f - alpha_r
    (Gillespie, Fundamentals of Vehicle Dynamics, Eq. 6-13, small angles) with the axles' mean slip angles out of
    the tires, sample by sample within 0.02 deg. The linear bicycle formula K = (m / L)(b / C_f - a / C_r) g with
    the axles' F_y / alpha slopes is reported beside it: it leaves out the drive force's lateral share F_x sin
    delta, the aligning moments and the roll camber's thrust, which move the axles' force shares off m b / L."""
    t, man = rec["time"], settings["man"]
    sel = t >= man["fit_from_s"]
    ay_g = rec["body.ay"][sel] / body["g"]
    delta = np.degrees(rec["body.steer_angle"][sel])
    radius = rec["body.vx"][sel] / np.maximum(np.abs(rec["body.r"][sel]), 1e-9)
    ackermann = np.degrees(body["wheelbase"] / radius)
    slope, intercept = np.polyfit(ay_g, delta - ackermann, 1)
    raw_slope, raw_intercept = np.polyfit(ay_g, delta, 1)
    alpha = {ax: np.degrees(np.mean([rec[f"tire_{w}.slip_angle"][sel] for w in ws], axis=0))
             for ax, ws in (("front", ("fl", "fr")), ("rear", ("rl", "rr")))}
    identity = float(np.max(np.abs(delta - ackermann - (alpha["front"] - alpha["rear"]))))
    c_f, c_r = (_fit_stiffness(rec, sel, ("fl", "fr")), _fit_stiffness(rec, sel, ("rl", "rr")))
    m, L, a = total_mass(body), body["wheelbase"], body["a_front"]
    return {"understeer_gradient_deg_per_g": float(slope), "intercept_deg": float(intercept),
            "steer_gradient_nominal_radius_deg_per_g": float(raw_slope), "steer_intercept_deg": float(raw_intercept),
            "ackermann_deg": math.degrees(L / man["radius_m"]),
            "lateral_acc_range_m_s2": [float(ay_g.min() * body["g"]), float(ay_g.max() * body["g"])],
            "path_radius_range_m": [float(radius.min()), float(radius.max())],
            "bicycle_identity_max_error_deg": identity,
            "cornering_stiffness_front_N_rad": c_f, "cornering_stiffness_rear_N_rad": c_r,
            "bicycle_understeer_gradient_deg_per_g": math.degrees(m / L * ((L - a) / c_f - a / c_r) * body["g"]),
            "ackermann_ok": bool(abs(intercept) <= 0.05), "bicycle_identity_ok": bool(identity <= 0.02)}


def _fit_stiffness(rec, sel, wheels) -> float:
    fy = sum(rec[f"tire_{w}.Fy"][sel] for w in wheels)
    alpha = np.mean([rec[f"tire_{w}.slip_angle"][sel] for w in wheels], axis=0)
    return float(np.polyfit(alpha, fy, 1)[0])


def quarter_car_frequencies(body: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form body and wheel-hop frequencies [Hz] of each corner's two-mass quarter car (fl, fr, rl, rr):
    f_body = sqrt(k_s k_t / ((k_s + k_t) m_s,i)) / 2 pi, f_hop = sqrt((k_s + k_t) / m_u) / 2 pi (Gillespie,
    Sec. 5), with the tire's vertical stiffness k_t the secant between the two static points of the package
    (front and rear corner load at their wheel-centre heights) and m_s,i the sprung corner load / g."""
    from fmu_build.vehicle_model import static_loads

    b = {**body_defaults(), **body}
    spring, tire = static_loads(b)
    k_t = (tire[0] - tire[2]) / (b["axle_z0_rear"] - b["axle_z0_front"])
    k_s = np.array([b["k_front"]] * 2 + [b["k_rear"]] * 2)
    m_u = np.array([b["m_u_front"]] * 2 + [b["m_u_rear"]] * 2)
    f_body = np.sqrt(k_s * k_t / (k_s + k_t) / (spring / b["g"])) / (2 * math.pi)
    return f_body, np.sqrt((k_s + k_t) / m_u) / (2 * math.pi)


def evaluate_rough(rec, settings, body) -> dict:
    """Body vertical acceleration: RMS and PSD (scipy.signal.welch, Hann, 4 s segments, half overlap; the whole run
    when shorter). On a road of displacement PSD ~ n^-2 the acceleration PSD ~ omega^2 |H|^2 has two peaks, the
    body mode and the wheel hop (here the hop's is the larger); checked against the corners' closed-form
    quarter-car frequencies (:func:`quarter_car_frequencies`) when the run resolves them (>= 8 s: 0.25 Hz bins):
    the body-band (0.5-3 Hz) peak within [0.8 min, 1.2 max] of the corners' f_body (pitch and heave couple the
    corners), the hop-band (6-25 Hz) peak within [0.85 min, 1.15 max] of f_hop. And the mean total Fz = m g (1 %:
    the road has zero mean)."""
    from scipy.signal import welch

    t, dt = rec["time"], settings["dt"]
    acc = rec["body.body_acc_z"]
    freq, psd = welch(acc, fs=1.0 / dt, nperseg=min(len(acc), int(round(4.0 / dt))))
    peaks = {}
    for band, (lo, hi) in (("body", (0.5, 3.0)), ("hop", (6.0, 25.0))):
        sel = (freq >= lo) & (freq <= hi)
        peaks[band] = float(freq[sel][np.argmax(psd[sel])]) if sel.any() else math.nan
    f_body, f_hop = quarter_car_frequencies(body)
    weight = total_mass(body) * body["g"]
    total_err = float(np.mean(_total_fz(rec)) / weight - 1.0)
    keep = freq <= 30.0
    out = {"body_acc_rms_m_s2": float(np.sqrt(np.mean((acc - np.mean(acc)) ** 2))),
           "psd_peak_hz": float(freq[1:][np.argmax(psd[1:])]), "psd_body_peak_hz": peaks["body"],
           "psd_hop_peak_hz": peaks["hop"], "quarter_car_body_hz": [round_sig(f) for f in f_body],
           "quarter_car_hop_hz": [round_sig(f) for f in f_hop],
           "psd_frequency_hz": [round_sig(f) for f in freq[keep]],
           "psd_m2_s4_per_hz": [round_sig(p) for p in psd[keep]],
           "weight_N": weight, "total_Fz_mean_rel_error": total_err, "total_Fz_ok": bool(abs(total_err) <= 0.01),
           "Fz_fl_rms_dev_N": float(np.std(rec["tire_fl.Fz"]))}
    if t[-1] >= 8.0:
        out["psd_body_peak_ok"] = bool(0.8 * f_body.min() <= peaks["body"] <= 1.2 * f_body.max())
        out["psd_hop_peak_ok"] = bool(0.85 * f_hop.min() <= peaks["hop"] <= 1.15 * f_hop.max())
    return out


EVALUATE: dict[str, Callable] = {"bump": evaluate_bump, "braking": evaluate_braking,
                                 "step_steer": evaluate_step_steer, "steady_circle": evaluate_circle,
                                 "rough_road": evaluate_rough}
PLOT_FORCE = {"bump": "Fz", "braking": "Fx", "step_steer": "Fy", "steady_circle": "Fy", "rough_road": "Fz"}
PLOT_MARKS: dict[str, Callable] = {
    "bump": lambda s: [(s["front_left_onset_s"], "front left"), (s["rear_left_onset_s"], "rear left")],
    "braking": lambda s: [(s.get("brake_start_s", 0.0), "brake")],
}
#: figure -> its check (summary lines)
REPORTED = {
    "static_start_rel_error": "static_ok", "static_max_rel_error": "static_ok", "rear_delay_s": "rear_delay_ok",
    "wheelbase_over_speed_s": None, "total_Fz_final_rel_error": "total_Fz_ok", "stopping_distance_m": "stopped_ok",
    "standstill_max_speed_m_s": "held_ok",
    "mean_deceleration_m_s2": None, "mfdd_m_s2": "deceleration_bound_ok", "friction_limit_m_s2": None, "mu": None,
    "response_time_s": None, "peak_response_time_s": None, "yaw_rate_overshoot": None,
    "steady_yaw_rate_deg_s": "steady_turn_ok", "bicycle_yaw_rate_deg_s": "bicycle_ok",
    "understeer_gradient_deg_per_g": "bicycle_identity_ok", "bicycle_understeer_gradient_deg_per_g": None,
    "intercept_deg": "ackermann_ok", "bicycle_identity_max_error_deg": "bicycle_identity_ok",
    "body_acc_rms_m_s2": None, "psd_body_peak_hz": "psd_body_peak_ok", "psd_hop_peak_hz": "psd_hop_peak_ok",
    "total_Fz_mean_rel_error": "total_Fz_ok",
}
