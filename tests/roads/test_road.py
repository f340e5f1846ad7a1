import numpy as np
import pytest

from tire_fmu.roads.profiles import (RectangularCleat, Road, RoadError, Step, TabulatedProfile, TrapezoidalCleat,
                           HalfRoundCleat, Pothole, profile_from_spec)


def test_profiles_heights():
    x = np.array([0.99, 1.0, 1.01, 1.02, 1.03])
    assert RectangularCleat(0.01, 0.02, 1.0).height(x).tolist() == [0, 0.01, 0.01, 0.01, 0]
    assert Step(0.02, 1.0).height(x).tolist() == [0, 0.02, 0.02, 0.02, 0.02]
    assert Pothole(0.05, 0.02, 1.0).height(x).tolist() == [0, -0.05, -0.05, -0.05, 0]
    assert TrapezoidalCleat(0.01, 0.0, 0.01, 1.0).height(np.array([1.005, 1.01, 1.015])) == pytest.approx([0.005, 0.01, 0.005])
    assert HalfRoundCleat(0.01, 1.0).height(np.array([1.0, 1.01])) == pytest.approx([0.01, 0.0])


def test_segment_mean_of_rectangular_cleat_is_its_overlap():
    road = Road(RectangularCleat(0.01, 0.02, 1.0))
    # segments of 4 mm centred at x (cleat on [1.00, 1.02] m): fully on, half on, quarter on, off
    z = road.segment_height(1.0, np.array([0.01, 0.0, 0.021, -0.01]), 0.004)
    assert z == pytest.approx([0.01, 0.005, 0.0025, 0.0])


def test_box_and_step_means_are_the_closed_forms_bit_for_bit():
    # the compiled means (which the model's compiled step calls too) against the closed-form numpy expressions
    rng = np.random.default_rng(3)
    s0 = 1.0 + 0.06 * rng.standard_normal((7, 40))
    s1 = s0 + 0.004 * rng.random((7, 40)) + 1e-4
    cleat, pothole, step = RectangularCleat(0.01, 0.02, 1.0), Pothole(0.03, 0.05, 0.98), Step(-0.02, 1.01)
    for p, (a, b, h) in ((cleat, (1.0, 1.0 + 0.02, 0.01)), (pothole, (0.98, 0.98 + 0.05, -0.03))):
        overlap = np.clip(np.minimum(s1, b) - np.maximum(s0, a), 0.0, None)
        assert np.array_equal(p.mean_height(s0, s1), h * overlap / (s1 - s0))
        assert np.array_equal(p.height(s0), np.where((s0 >= a) & (s0 <= b), h, 0.0))
    assert np.array_equal(step.mean_height(s0, s1), -0.02 * np.clip((s1 - 1.01) / (s1 - s0), 0.0, 1.0))
    assert np.array_equal(step.height(s0), np.where(s0 >= 1.01, -0.02, 0.0))
    assert step.height(1.01).shape == () and step.mean_height(1.0, np.array([1.02, 1.03])).shape == (2,)


def test_drum_surface_falls_away_as_a_circle():
    road = Road(drum_radius=1.0)
    x = np.array([0.0, 0.1, 0.2])
    assert road.height(0.0, x) == pytest.approx(np.sqrt(1.0 - x ** 2) - 1.0)


def test_spec_strings_and_tables():
    p = profile_from_spec("rectangular_cleat:height=0.01,width=0.02,position=0.5")
    assert isinstance(p, RectangularCleat) and p.position == 0.5
    assert isinstance(profile_from_spec({"type": "step", "height": 0.01, "position": 2.0}), Step)


def test_csv_profile(tmp_path):
    f = tmp_path / "road.csv"
    f.write_text("s_m,z_m\n0,0\n1,0.01\n2,0\n")
    p = profile_from_spec(str(f))
    assert p.height(np.array([0.5, 1.5])) == pytest.approx([0.005, 0.005])


@pytest.mark.parametrize("s,z,msg", [
    ([0.0, 1.0, 0.5], [0, 0, 0], "strictly increasing"),
    ([0.0, np.nan], [0, 0], "non-finite"),
    ([0.0], [0.0], "at least 2"),
    ([0.0, 1.0], [0.0, np.inf], "non-finite"),
])
def test_bad_profiles_are_rejected(s, z, msg):
    with pytest.raises(RoadError, match=msg):
        TabulatedProfile(s, z)


def test_bad_specs_are_rejected(tmp_path):
    with pytest.raises(RoadError, match="unknown road type"):
        profile_from_spec({"type": "speed_bump"})
    with pytest.raises(RoadError, match="needs fields"):
        profile_from_spec({"type": "rectangular_cleat", "height": 0.01})
    with pytest.raises(RoadError, match="width"):
        profile_from_spec("rectangular_cleat:height=0.01,width=-0.02,position=0")
    (tmp_path / "empty.csv").write_text("s,z\n")
    with pytest.raises(RoadError, match="no data rows"):
        profile_from_spec(str(tmp_path / "empty.csv"))
    with pytest.raises(RoadError, match="does not exist"):
        profile_from_spec(str(tmp_path / "missing.csv"))
    with pytest.raises(RoadError, match="drum_radius"):
        Road(drum_radius=0.1)


def test_random_road_has_its_rms_and_band_and_is_reproducible():
    p = profile_from_spec("random:rms=0.004,seed=1,wavelength_min=0.05,wavelength_max=5,length=20,spacing=0.002")
    z = p.z[:-1]
    assert np.sqrt(np.mean(z * z)) == pytest.approx(0.004, rel=1e-12)
    assert abs(z.mean()) < 1e-15
    # spectrum: no energy outside [1/5, 1/0.05] cycles/m
    spec = np.abs(np.fft.rfft(z)) ** 2
    freq = np.arange(len(spec)) / 20.0
    outside = (freq < 1 / 5.0 - 1e-9) | (freq > 1 / 0.05 + 1e-9)
    assert spec[outside].sum() < 1e-20 * spec.sum()
    assert spec[(freq >= 0.2) & (freq <= 20.0)].min() > 0
    # displacement PSD ~ n^-2: the band [0.2, 2] cycles/m holds about log-uniform energy per decade of n^2 G_d
    lo = spec[(freq >= 0.2) & (freq < 2.0)] * freq[(freq >= 0.2) & (freq < 2.0)] ** 2
    hi = spec[(freq >= 2.0) & (freq <= 20.0)] * freq[(freq >= 2.0) & (freq <= 20.0)] ** 2
    assert 0.8 < lo.mean() / hi.mean() < 1.25
    # periodic, interpolated between samples, the same for the same seed, another for another seed
    assert p.height(np.array([0.001, 20.001, -19.999])) == pytest.approx([0.5 * (z[0] + z[1])] * 3, abs=1e-15)
    again = profile_from_spec({"type": "random", "rms": 0.004, "seed": 1, "wavelength_min": 0.05,
                               "wavelength_max": 5, "length": 20, "spacing": 0.002})
    assert np.array_equal(again.z, p.z)
    assert not np.array_equal(profile_from_spec("random:rms=0.004,seed=2,length=20").z[:100], z[:100])
    assert p.constant_on(0.0, 0.1) is None and p.max_height() == pytest.approx(z.max())
    # segment means stay within the samples' range
    m = Road(p).segment_height(3.0, np.linspace(-0.1, 0.1, 41), 0.005)
    assert np.all(np.abs(m) <= np.abs(z).max())


def test_random_road_segment_means_across_the_period_seam():
    # a footprint over road coordinate 0 of a periodic road: its rear segments wrap to the profile's end.  The
    # compiled mean (which bisects for the wrapped points instead of hunting through the whole profile) equals the
    # 8-point Gauss rule of Profile.mean_height on np.interp of the wrapped coordinates, bit for bit
    from tire_fmu.roads.profiles import Profile
    p = profile_from_spec("random:rms=0.004,seed=1,length=200,spacing=0.002")
    x = np.linspace(0.27, -0.27, 101)                 # front to rear, as the contact band orders its nodes
    for s_centre in (0.05, 0.0, 199.9, 1e-3):
        for order in (x, x[::-1]):
            s0, s1 = s_centre + order - 0.0027, s_centre + order + 0.0027
            assert np.array_equal(p.mean_height(s0, s1), Profile.mean_height(p, s0, s1))


@pytest.mark.parametrize("spec,msg", [
    ("random:rms=0.004", "needs fields"),
    ("random:rms=0.004,seed=1.5", "integer"),
    ("random:rms=0,seed=1", "rms"),
    ("random:rms=0.004,seed=1,wavelength_min=0.004", "wavelength_min"),
    ("random:rms=0.004,seed=1,length=1.0001", "whole number"),
    ("random:rms=0.004,seed=1,colour=2", "takes"),
])
def test_bad_random_roads_are_rejected(spec, msg):
    with pytest.raises(RoadError, match=msg):
        profile_from_spec(spec)
