"""The one real-time factor (issue 21, item 6): the stepping loop's wall time over the simulated time, with
instantiation and initialisation reported beside it in seconds (tire_fmu/simulation/runner.py, "Timing")."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest

from tire_fmu.scenarios import run_scenario
from tire_fmu.simulation.python_runner import PythonRunner

#: a coarse mesh: the attribution of the wall times is checked, not the tire
SMALL = {"n_nodes": 60, "n_modes": 8}

CLEAT = """
kind = "cleat_drum"
[rig]
load_N = 2872
speed_kmh = 30
[cleat]
height_m = 0.01
width_m = 0.02
arrival_s = 0.03
[simulation]
duration_s = 0.06
n_nodes = 60
n_modes = 8
"""


def test_run_timing_separates_initialisation_from_the_steps(monkeypatch):
    """A slow initialisation (0.2 s of sleep in leaving initialisation mode) lands in ``initialise_s`` and not in
    the stepping loop, and a slow step (2 ms of sleep in each) lands in ``stepping_s``."""
    runner = PythonRunner()
    n, dt = 20, 1e-3
    inputs = {"axle_z": np.full(n, 0.31), "speed": np.full(n, 8.0)}
    runner.run(inputs, dt, SMALL, ["Fz"])         # warm-up: a fresh compile cache compiles the kernels here
    exit_init, do_step = runner.instance.exit_initialisation, runner.instance.do_step

    def slow_exit():
        time.sleep(0.2)
        return exit_init()

    def slow_step(t, dt):
        time.sleep(2e-3)
        return do_step(t, dt)

    monkeypatch.setattr(runner.instance, "exit_initialisation", slow_exit)
    monkeypatch.setattr(runner.instance, "do_step", slow_step)
    runner.run(inputs, dt, SMALL, ["Fz"])
    timing = runner.last_timing
    assert timing.n_steps == n and timing.dt == dt and timing.simulated_s == pytest.approx(n * dt)
    assert timing.initialise_s >= 0.2
    assert n * 2e-3 <= timing.stepping_s < 0.2
    assert timing.real_time_factor == timing.stepping_s / (n * dt)
    assert runner.instantiate_s > 0.0


def test_cleat_json_reports_instantiation_initialisation_and_the_steps_real_time_factor(tmp_path):
    path = tmp_path / "cleat_short.toml"
    path.write_text(CLEAT)
    summary = run_scenario(path, tmp_path / "out", backend="python")
    on_disk = json.loads((tmp_path / "out" / "cleat_short.json").read_text())
    for s in (summary, on_disk):
        for key in ("instantiate_s", "initialise_s", "stepping_s", "simulated_s", "real_time_factor", "wall_s"):
            assert isinstance(s[key], float) and math.isfinite(s[key]) and s[key] >= 0.0, key
        # 120 steps of the schema's default 0.5 ms
        assert s["simulated_s"] == pytest.approx(0.06)
        assert 0.0 < s["stepping_s"] < s["wall_s"]
        # the parts are disjoint intervals of the scenario run that wall_s times
        assert s["instantiate_s"] + s["initialise_s"] + s["stepping_s"] < s["wall_s"]
        assert s["real_time_factor"] == s["stepping_s"] / s["simulated_s"]
    assert on_disk["real_time_factor"] == summary["real_time_factor"]
    # the Python backend makes a new instance for each run: its instantiation is this run's
    assert summary["instantiate_s"] > 0.0
