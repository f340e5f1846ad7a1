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
from tire_fmu.scenarios.vehicle_manoeuvres import corner_loads, total_mass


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
