"""The cleat scenario's static window (issue 24, item 7): it ends before the tire first touches the cleat."""

import pytest

from tire_fmu.scenarios import ScenarioError
from validation_runs import run_python, shortened

SLOW = {"speed_kmh = 30.0": "speed_kmh = 3.0", "duration_s = 0.30": "duration_s = 0.18"}


def test_low_speed_cleat_without_a_static_window_is_refused(tmp_path):
    # at 3 km/h the 10 mm cleat is touched 114 mm (0.136 s) ahead of its arrival below the axle: with the
    # default arrival_s = 0.05 s the run starts on the cleat; before the fix it reported 2778 N for the 2471 N load
    path = shortened("cleat_0p4LI_30kmh", tmp_path, SLOW)
    with pytest.raises(ScenarioError,
                       match=r"arrival_s = 0.05 s leaves no static window at 3 km/h.*arrival_s >= 0\.14"):
        run_python(path, tmp_path / "out")


def test_low_speed_cleat_static_force_is_the_load(tmp_path):
    # with the arrival the error names, the static window sees the tire alone: F_z = the load the axle height was
    # searched for (to the search's tolerance)
    path = shortened("cleat_0p4LI_30kmh", tmp_path, {**SLOW, "arrival_s = 0.05 ": "arrival_s = 0.16 "})
    s = run_python(path, tmp_path / "out")
    assert s["Fz_static_N"] == pytest.approx(2471.0, rel=1e-9)
    assert s["Fz_max_N"] > 2471.0 + 500.0                   # and the cleat arrives within the run
