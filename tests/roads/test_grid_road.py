"""The world road's lateral variation in the road layer (issue 22 "One world road"): the grid road z(x, y) (CSV
format, bilinear interpolation, its section at a lateral position) and the cross slope of a profile spec."""

from __future__ import annotations

import numpy as np
import pytest

from tire_fmu.roads.profiles import (LINE_CAPACITY, GridProfile, RoadError, cross_slope_at, profile_from_spec,
                                     read_grid_csv)


def test_grid_csv_errors_name_the_file_row_and_column(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("x\\y,-1,1\n0,0,0\n1,0,oops\n")
    with pytest.raises(RoadError, match=r"bad.csv: row 3, column 3: z 'oops' is not a number"):
        read_grid_csv(bad)
    bad.write_text("x\\y,-1,1\n0,0,0\n0,0,0\n")
    with pytest.raises(RoadError, match=r"row 3, column 1: x = 0.0 m must be greater"):
        read_grid_csv(bad)
    bad.write_text("x\\y,1,1\n0,0,0\n1,0,0\n")
    with pytest.raises(RoadError, match=r"row 1, column 3: y = 1.0 m must be greater"):
        read_grid_csv(bad)
    bad.write_text("x\\y,-1,1\n0,0,0\n1,0\n")
    with pytest.raises(RoadError, match=r"row 3 has 2 columns, expected 3"):
        read_grid_csv(bad)
    with pytest.raises(RoadError, match="cross_slope"):
        profile_from_spec("flat:cross_slope=0.9")


def test_grid_road_is_bilinear_and_its_section_the_tabulated_profile():
    g = GridProfile([0.0, 1.0, 2.0], [-1.0, 1.0], np.array([[0.0, 0.0], [0.0, 0.04], [0.0, 0.0]]))
    assert g.height_slope(0.5, 0.5) == pytest.approx((0.015, 0.01), rel=1e-12)
    g.set_lateral_position(0.5)
    np.testing.assert_allclose(g.z[:3], [0.0, 0.03, 0.0], rtol=1e-12)
    # the section's unused capacity (room for a section along a heading) holds the last height
    assert len(g.z) == LINE_CAPACITY and np.all(g.z[3:] == g.z[2]) and np.all(np.diff(g.s) > 0)
    assert g.constant_regions() == (0.0, 1.0, 0.0, 2.0, 1.0, 0.0) and g.extent() == (0.0, 2.0)
    assert g.height(np.array([0.5]))[0] == pytest.approx(0.015, rel=1e-12)   # = the bilinear height


def test_cross_slope_is_an_option_of_any_profile_spec():
    p = profile_from_spec("rectangular_cleat:height=0.02,width=0.05,position=3.0,cross_slope=0.02")
    assert p.box() == (3.0, 3.05, 0.02) and p.cross_slope == 0.02
    assert cross_slope_at(p, 3.0, 1.0) == 0.02 and cross_slope_at(profile_from_spec("flat"), 0.0, 1.0) == 0.0
