"""Full-vehicle manoeuvres (issue 23): the Vehicle body FMU on four TireRing FMUs as an SSP 1.0 package, run through
the project's master (and libcosim / ecospy in tests/simulation/test_vehicle_masters.py); short settings, each a
few seconds of FMU time at most. Each test asserts the manoeuvre's physical checks (their tolerances and sources
are in tire_fmu/scenarios/vehicle_manoeuvres.py) and the figures' own consistency."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tire_fmu.scenarios import run_scenario
from tire_fmu.scenarios.vehicle_manoeuvres import corner_loads, quarter_car_frequencies, total_mass


def _write(tmp_path, name, manoeuvre, duration, extra=""):
    lines = [f'name = "{name}"', 'kind = "vehicle"', "[manoeuvre]"]
    lines += [f"{k} = {json.dumps(v)}" for k, v in manoeuvre.items()]
    lines += ["[simulation]", f"duration_s = {duration}", extra]
    path = tmp_path / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_vehicle_bump_static_loads_rear_delay_and_weight(tmp_path):
    path = _write(tmp_path, "bump", {"type": "bump", "speed_kmh": 60.0, "cleat_distance_m": 0.8,
                                     "settle_window_s": 0.3}, 1.2)
    s = run_scenario(path, tmp_path / "out")
    loads = corner_loads({})
    # closed-form statics: front corners m_s g b / (2 L) + m_u,f g, sum = m g
    assert s["static_corner_loads_N"] == pytest.approx(list(loads), rel=1e-9)
    assert sum(loads) == pytest.approx(total_mass({}) * 9.81, rel=1e-12)
    assert s["static_start_rel_error"] <= 1e-6 and s["static_max_rel_error"] <= 1e-4
    # the rear left wheel meets the cleat wheelbase / speed after the front left (2 communication steps)
    assert abs(s["rear_delay_s"] - 2.637 / (60 / 3.6)) <= 2e-3 + 1e-4
    assert s["rear_delay_ok"] and s["static_ok"]
    assert abs(s["total_Fz_final_rel_error"]) <= 0.01 and s["total_Fz_ok"]
    # only the left wheels cross the cleat: the left front peak is far above the right front's
    assert s["Fz_fl_peak_N"] > 1.3 * loads[0] and s["Fz_fr_peak_N"] < 1.1 * loads[1]
    assert s["checks_passed"] and s["real_time_factor"] > 0
    csv = (tmp_path / "out" / "bump.csv").read_text().splitlines()
    assert len(csv) == 1 + 1201 and csv[0].startswith("time [s],x [m]")


def test_vehicle_braking_to_standstill_bounded_by_mu_g(tmp_path):
    # 40 km/h (the scenario file brakes from 100 km/h): 1.4 s of braking at 0.8 g, the creep to rest, the hold
    path = _write(tmp_path, "braking", {"type": "braking", "speed_kmh": 40.0, "target_deceleration_g": 0.8,
                                        "brake_start_s": 0.1}, 2.3)
    s = run_scenario(path, tmp_path / "out")
    g, v0 = 9.81, 40 / 3.6
    assert s["mu"] == 1.0 and s["stopped"]
    # a friction-limited car cannot brake harder than mu g (+ the drag's share, 0.02 m/s2 at 40 km/h)
    assert s["mfdd_m_s2"] <= s["mu"] * g + 0.05 and s["mean_deceleration_m_s2"] <= s["mu"] * g
    # the brakes are sized for 0.8 g (ideal distribution): within 10 %
    assert abs(s["mfdd_m_s2"] / (0.8 * g) - 1.0) <= 0.10
    # second route: a stop at the fully developed deceleration after a linear build-up of t_b = 0.15 s (the body's
    # brake_ramp), s = v0 t_b / 2 + v0^2 / (2 MFDD) (ISO 611 braking distance with build-up time); 5 % for the
    # pitch transient and the viscous creep below omega = 5 rad/s (brake_smoothing_speed)
    assert s["stopping_distance_m"] == pytest.approx(v0 * 0.15 / 2 + v0 ** 2 / (2 * s["mfdd_m_s2"]), rel=0.05)
    assert s["held_ok"] and s["standstill_max_speed_m_s"] <= 0.05      # at rest it stays at rest
    assert s["peak_slip_ratio"] < 0 and s["checks_passed"]


def test_vehicle_step_steer_iso7401_response(tmp_path):
    path = _write(tmp_path, "step_steer", {"type": "step_steer", "speed_kmh": 80.0, "steering_wheel_deg": 19.0,
                                           "steer_start_s": 0.2}, 1.5)
    s = run_scenario(path, tmp_path / "out")
    # steady turning: r = a_y / u (2 %), and the linear bicycle model with the run's cornering stiffness (10 %)
    assert s["steady_turn_ok"] and s["bicycle_ok"]
    assert abs(s["steady_yaw_rate_deg_s"] / s["bicycle_yaw_rate_deg_s"] - 1.0) <= 0.10
    # a left step turns left with about 4 m/s2 (the step of the scenario file)
    assert 2.5 < s["steady_lateral_acc_m_s2"] < 5.0 and s["steady_yaw_rate_deg_s"] > 0
    # ISO 7401 figures exist and order: response time before the peak; overshoot small for this damped car
    assert 0.0 < s["response_time_s"] < s["peak_response_time_s"] < 1.0
    assert 0.0 <= s["yaw_rate_overshoot"] < 0.3


def test_vehicle_steady_circle_iso4138_understeer_gradient(tmp_path):
    # from 20 km/h: a_y 0.15-0.25 g over the fit, the tires' linear range, where ISO 4138's gradient is a constant
    # and the fitted line's intercept is the Ackermann angle (from 30 km/h, 0.29-0.44 g, the tires' falling
    # F_y / alpha bends the steer curve and the line's intercept is 0.1 deg: a secant, not the gradient)
    path = _write(tmp_path, "circle", {"type": "steady_circle", "speed_kmh": 20.0, "radius_m": 30.0,
                                       "speed_rate_m_s2": 1.0, "fit_from_s": 1.2}, 3.0)
    s = run_scenario(path, tmp_path / "out")
    # the path: within 1 % of the 30 m radius over the fit
    lo, hi = s["path_radius_range_m"]
    assert 29.7 < lo <= hi < 30.3
    # at the actual radius the steer is the Ackermann angle plus K a_y / g: intercept 0 (0.05 deg), and the
    # steady-state identity delta_f - L / R = alpha_f - alpha_r holds with the tires' own slip angles (0.02 deg)
    assert abs(s["intercept_deg"]) <= 0.05 and s["bicycle_identity_max_error_deg"] <= 0.02
    assert math.isfinite(s["understeer_gradient_deg_per_g"]) and abs(s["understeer_gradient_deg_per_g"]) < 5.0
    assert s["checks_passed"]


def test_vehicle_rough_road_psd_and_weight(tmp_path):
    path = _write(tmp_path, "rough", {"type": "rough_road", "speed_kmh": 60.0}, 1.0)
    s = run_scenario(path, tmp_path / "out")
    # the road has zero mean: the mean total Fz is the weight (1 %)
    assert abs(s["total_Fz_mean_rel_error"]) <= 0.01 and s["weight_N"] == pytest.approx(total_mass({}) * 9.81)
    f, p = np.array(s["psd_frequency_hz"]), np.array(s["psd_m2_s4_per_hz"])
    assert s["body_acc_rms_m_s2"] > 0 and s["real_time_factor"] > 0
    assert "psd_body_peak_ok" not in s       # a 1 s run cannot resolve the 1.3 Hz body mode: the file's 8 s does
    f_body, f_hop = quarter_car_frequencies(s["body"])          # closed form: 1.2-1.5 Hz and 12-14 Hz
    assert np.all((1.0 < f_body) & (f_body < 1.7)) and np.all((10.0 < f_hop) & (f_hop < 16.0))
    assert len(f) == len(p) > 0
