"""``tire-fmu bench``'s out-of-plane rows (issue 22): cleat and rough road at 2 deg slip angle against 0 deg, with
the ratio figure carrying the 1.5x goal."""

from __future__ import annotations

import argparse

import pytest

from tire_fmu.studies import bench


def test_slip_angle_rows_give_the_ratio_against_0_deg_with_its_goal():
    figures = bench.slip_angle_figures(argparse.Namespace(quick=True))
    by_name = {f.name: f for f in figures}
    for road in ("cleat 0.4 LI / 30 km/h", "rough road"):
        t0 = by_name[f"{road}: wall time per step at 0 deg"]
        t2 = by_name[f"{road}: wall time per step at 2 deg"]
        ratio = by_name[f"{road}: step at 2 deg / step at 0 deg"]
        assert t0.value > 0.0 and t2.value > 0.0 and t0.unit == t2.unit == "us"
        assert ratio.value == pytest.approx(t2.value / t0.value, rel=1e-12)
        assert ratio.goal == 1.5 and ratio.comparison == "<=" and ratio.met is (ratio.value <= 1.5)
    assert "slip_angle_fmu" in bench.BENCHMARKS
