"""The shipped vehicle scenario files (issue 23) pass their own physical checks when run whole, as a user runs them
(``tire-fmu run scenarios/vehicle_*.toml``): their settings are data that a model change can leave behind (the
braking file's 0.8 g from 100 km/h failed two checks after issue 24's friction law, unnoticed by the short tests of
``test_vehicle.py``). The four manoeuvres here take about 20 s together; vehicle_rough_road (8 s of a rough road) is
checked by its short version in ``test_vehicle.py`` and its mesh by ``tests/models/test_mesh_convergence.py``."""

from __future__ import annotations

import pytest

from tire_fmu.scenarios import run_scenario

FILES = ("vehicle_bump", "vehicle_braking", "vehicle_step_steer", "vehicle_steady_circle")


@pytest.mark.parametrize("name", FILES)
def test_shipped_vehicle_file_passes_its_checks(name, tmp_path):
    s = run_scenario(name, tmp_path / "out")
    failed = [k for k, v in s.items() if k.endswith("_ok") and v is False]
    assert s["checks_passed"] and not failed, failed
