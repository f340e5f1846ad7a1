"""Reversing and standstill (issue 22): speed < 0 rolls backwards as the mirror of speed > 0 on a flat road, and
speed = 0 gives the static forces (the tread holds as a spring, no division by the speed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tire_fmu.interface import ModelInputError
from tire_fmu.models.config import ModelConfig
from tire_fmu.models.out_of_plane import OutOfPlaneTireModel
from tire_fmu.parameters import load_parameter_set
from tire_fmu.physics.out_of_plane import V_LOW

V = 10.0
Z = 0.3123          # ~4 kN on the default set
ALPHA = math.radians(2.0)


@pytest.fixture(scope="module")
def params():
    return load_parameter_set()


def _settle(params, speed, torque=0.0, vy=0.0, n=300):
    m = OutOfPlaneTireModel(params, ModelConfig())
    m.initialise(axle_z=Z, speed=speed, drive_torque=torque, lateral_velocity=vy)
    for _ in range(n):
        o = m.step(1e-3, 0.0, 0.0, Z, speed, torque, vy)
    return o


@pytest.fixture(scope="module")
def pairs(params):
    """(forward, reversing) outputs: free rolling, driving (+-40 N.m: the same wheel torque about the travel), and
    free rolling at the same kinematic slip angle 2 deg (V_y = -|V| tan 2 deg)."""
    vy = -V * math.tan(ALPHA)
    return {"free": (_settle(params, V), _settle(params, -V)),
            "drive": (_settle(params, V, 40.0), _settle(params, -V, -40.0)),
            "alpha": (_settle(params, V, vy=vy), _settle(params, -V, vy=vy))}


def test_reversing_mirrors_longitudinal(pairs):
    fwd, rev = pairs["free"]
    # rolling resistance opposes the travel: Fx < 0 forward, > 0 reversing, the same magnitude
    assert fwd.Fx < 0.0 < rev.Fx
    assert rev.Fx == pytest.approx(-fwd.Fx, rel=1e-9)
    assert rev.omega == pytest.approx(-fwd.omega, rel=1e-12)
    assert rev.Fz == pytest.approx(fwd.Fz, rel=1e-12)
    assert rev.slip_ratio == pytest.approx(-fwd.slip_ratio, rel=1e-9)
    fwd, rev = pairs["drive"]
    assert fwd.Fx > 0.0 > rev.Fx
    assert rev.Fx == pytest.approx(-fwd.Fx, rel=1e-9)
    assert rev.My == pytest.approx(-fwd.My, rel=1e-9)


def test_reversing_lateral_at_the_same_slip_angle(pairs):
    fwd, rev = pairs["alpha"]
    assert fwd.slip_angle == pytest.approx(ALPHA, rel=1e-12) and rev.slip_angle == pytest.approx(ALPHA, rel=1e-12)
    # the same kinematic slip angle gives the same side force and overturning moment (mirror about the y-z
    # plane); the aligning moment flips: the pneumatic trail lies behind the contact centre in the direction
    # of travel, which reverses
    assert fwd.Fy > 1000.0
    assert rev.Fy == pytest.approx(fwd.Fy, rel=1e-6)
    assert rev.Mx == pytest.approx(fwd.Mx, rel=1e-6)
    assert fwd.Mz < 0.0 < rev.Mz
    assert rev.Mz == pytest.approx(-fwd.Mz, rel=1e-6)


def test_standstill_with_drive_torque_is_static(params):
    o = _settle(params, 0.0, 200.0, n=200)
    values = np.array(list(o.as_dict().values()), dtype=float)
    assert np.all(np.isfinite(values))
    R = params.R
    # the standing tire holds the torque through its tread (a spring at V = 0): Fx R_e = T, below mu Fz
    assert o.Fx == pytest.approx(200.0 / R, rel=1e-6)
    assert 0.0 < o.Fx <= params.mu * o.Fz
    assert o.omega == pytest.approx(0.0, abs=1e-9)
    assert o.slip_ratio == pytest.approx(0.0, abs=1e-9)


def test_standstill_slips_use_the_low_speed_floor(params):
    # V_LOW (MF 6.1's VXLOW): a side velocity at standstill gives a finite slip angle -atan(V_y / V_LOW)
    o = _settle(params, 0.0, vy=-0.1, n=50)
    assert o.slip_angle == pytest.approx(math.atan(0.1 / V_LOW), rel=1e-12)
    assert math.isfinite(o.Fy) and abs(o.Fy) <= params.mu * o.Fz


def test_reversing_refused_at_initialisation_in_preview_mode(params):
    m = OutOfPlaneTireModel(params, ModelConfig(road_height_mode="preview", preview_distance=1.0))
    with pytest.raises(ModelInputError) as exc:
        m.initialise(axle_z=Z, speed=-1.0)
    assert exc.value.variable == "speed" and "preview" in str(exc.value)


# ---- reversing over the preview road (issue 22): the buffer keeps 2 m behind the furthest axle position ----------
BUMP = (0.65, 0.95, 0.012)          # a cosine bump [m]: start, end, height (12 mm over 0.3 m), beyond the sensor
#                                     (0.5 m ahead) at the start


def _bump(s):
    a, b, h = BUMP
    s = np.asarray(s, dtype=float)
    inside = (s > a) & (s < b)
    return np.where(inside, 0.5 * h * (1.0 - np.cos(2.0 * np.pi * (s - a) / (b - a))), 0.0)


def _there_and_back(params, mode, tmp_path, speeds, d=0.5, dt=1e-3):
    """F_z [N] of a tire driven over the bump with the speeds [m/s] of each step: the bump as the preview input
    (``mode = 'preview'``, the road under the sensor d ahead of the axle) or as the road profile (a CSV table at
    1 mm, the same heights)."""
    if mode == "preview":
        config = ModelConfig(road_height_mode="preview", preview_distance=d)
    else:
        xs = np.arange(-1.0, 4.0, 1e-3)
        path = tmp_path / "bump.csv"
        np.savetxt(path, np.column_stack([xs, _bump(xs)]), delimiter=",")
        config = ModelConfig(road_profile=f"csv:path={path}")
    m = OutOfPlaneTireModel(params, config)
    m.initialise(axle_z=Z, speed=float(speeds[0]), road_height=float(_bump(d)) if mode == "preview" else 0.0)
    s, fz = 0.0, []
    for v in speeds:
        rh = float(_bump(s + d)) if mode == "preview" else 0.0
        fz.append(m.step(dt, rh, 0.0, Z, float(v)).Fz)
        s += v * dt
    return np.array(fz)


def test_reversing_over_the_preview_road_sees_the_road_it_passed(params, tmp_path):
    """Forward over the bump, then back over it: the preview run (the road as it was buffered ahead) gives the F_z
    of the same motion on the road profile (the second route), within the buffer's sampling (2 mm at 2 m/s,
    linear between samples against the profile's 1 mm table): 0.1 % of the event (measured: 0.12 N of a 2351 N
    event, 5e-5)."""
    speeds = np.concatenate([np.full(600, 2.0), np.full(600, -2.0)])      # to 1.2 m and back to 0
    preview = _there_and_back(params, "preview", tmp_path, speeds)
    profile = _there_and_back(params, "profile", tmp_path, speeds)
    event = profile.max() - profile[:100].mean()
    assert event > 500.0                                    # the bump is felt both ways
    back = profile[600:]
    assert back.max() - profile[:100].mean() > 0.5 * event  # ... and on the way back
    assert np.max(np.abs(preview - profile)) <= 1e-3 * event


def test_reversing_beyond_the_preview_buffer_is_refused(params, tmp_path):
    """3 m forward, then back: past 2 m behind the furthest point the buffered road was dropped: the step is
    refused naming speed, and the model is as before it (the same step with a forward speed then succeeds)."""
    m = OutOfPlaneTireModel(params, ModelConfig(road_height_mode="preview", preview_distance=0.5))
    m.initialise(axle_z=Z, speed=5.0)
    for _ in range(600):                                    # 3 m at 5 m/s
        m.step(1e-3, 0.0, 0.0, Z, 5.0)
    refused = None
    for _ in range(600):
        before = m.get_state()
        try:
            m.step(1e-3, 0.0, 0.0, Z, -5.0)
        except ModelInputError as exc:
            refused = exc
            break
    assert refused is not None and refused.variable == "speed" and "no longer buffered" in str(refused)
    after = m.get_state()                                   # the refused step left the model as it was before it
    m.set_state(before)
    o_before = m.step(1e-3, 0.0, 0.0, Z, 5.0)
    m.set_state(after)
    o_after = m.step(1e-3, 0.0, 0.0, Z, 5.0)
    assert math.isfinite(o_after.Fz) and o_after.Fz > 0.0
    assert o_after.Fz == o_before.Fz and o_after.Fx == o_before.Fx and o_after.Fy == o_before.Fy


def test_preview_checks_in_single_point_mode_and_at_standstill(params):
    """The buffer's limit holds in the single-point contact too; and a refused step at standstill leaves the
    preview buffer as it was (the standing sensor's new height would replace the last sample in place)."""
    m = OutOfPlaneTireModel(params, ModelConfig(road_height_mode="preview", preview_distance=0.5,
                                                contact_mode="single_point"))
    m.initialise(axle_z=Z, speed=5.0)
    for _ in range(600):
        m.step(1e-3, 0.0, 0.0, Z, 5.0)
    with pytest.raises(ModelInputError) as exc:
        for _ in range(800):
            m.step(1e-3, 0.0, 0.0, Z, -5.0)
    assert exc.value.variable == "speed" and "no longer buffered" in str(exc.value)
    m = OutOfPlaneTireModel(params, ModelConfig(road_height_mode="preview", preview_distance=0.5))
    m.initialise(axle_z=Z, speed=0.0)
    z_before = m.road_contact.preview.z.copy()
    with pytest.raises(ModelInputError):
        m.step(1e-3, 0.05, 0.0, Z - 0.22, 0.0)               # 0.05 m at the sensor, the axle far into the road
    assert np.array_equal(m.road_contact.preview.z, z_before)
