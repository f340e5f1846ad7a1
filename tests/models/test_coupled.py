"""Coupled rigid-flexible ring model: statics against Table 3.2, integrator, inputs, cleat behaviour."""

import math

import numpy as np
import pytest

from tire_fmu.models.coupled import CoupledTireModel, ModelConfig, ModelInputError
from tire_fmu.models.statics import ring_deflection_for_load
from tire_fmu.physics.friction import friction_coefficient
from tire_fmu.scenarios.signals import amplitude_spectrum, peak_frequency
from regression_pins import check, pin

V30 = 30 / 3.6
CLEAT = {"type": "rectangular_cleat", "height": 0.01, "width": 0.02, "position": V30 * 0.05}


def cleat_model(params, load=2471.0, speed=V30, h=5e-4, **cfg):
    cfg.setdefault("road_profile", dict(CLEAT, position=speed * 0.05))
    cfg.setdefault("drum_radius", 1.0)
    m = CoupledTireModel(params, ModelConfig(internal_step=h, **cfg))
    z = m.axle_height_for_load(load, speed)
    return m, z


def run(m, z, speed, n, dt=5e-4):
    m.initialise(axle_z=z, speed=speed)
    return np.array([[o.time, o.Fz, o.Fx, o.contact_length] for o in
                     (m.step(dt, 0.0, 0.0, z, speed) for _ in range(n))])


def test_whole_model_static_stiffness_is_table_3_2(params):
    # choice 2 of coupled.py: sidewall spring + stiffened n = 1 mode in series reproduce the stand-alone
    # flexible ring, whose deflections are Table 3.2 (thesis simulated 8.50/13.07, 13.56/20.67, 18.36/27.73 mm)
    m = CoupledTireModel(params)
    R0 = params.R + params.h0
    sim = {3077: (8.50, 13.07), 5128: (13.56, 20.67), 7179: (18.36, 27.73)}
    for L, (d50, d80) in sim.items():
        for f, ref in ((0.5, d50), (0.8, d80)):
            d = (R0 - m.axle_height_for_load(f * L, 0.0)) * 1e3
            assert abs(d - ref) / ref < 0.003     # measured <= 0.13 %


def test_static_equilibrium_no_startup_bounce(params):
    m = CoupledTireModel(params, ModelConfig())
    z = m.axle_height_for_load(4000.0, 10.0)
    out0 = m.initialise(axle_z=z, speed=10.0)
    assert out0.Fz == pytest.approx(4000.0, rel=1e-9)
    fz = [m.step(1e-3, 0.0, 0.0, z, 10.0).Fz for _ in range(100)]
    assert max(abs(f - 4000.0) for f in fz) < 1e-3 * 4000.0 * 1e-3  # below 4 mN over 0.1 s


def test_free_rolling_resistance_and_drive_torque(params):
    m = CoupledTireModel(params)
    z = m.axle_height_for_load(4000.0, 10.0)
    out = m.initialise(axle_z=z, speed=10.0)
    assert out.Fx < 0 and abs(out.My) < 1e-9          # rolling resistance, no torque on a free rim
    # the spin of free rolling: V / R_e(F_z), the footprint's effective rolling radius (issue 24,
    # models/rolling_radius.py), to the slip that balances the rolling moments (kappa ~ 1e-3)
    assert out.omega == pytest.approx(10.0 / m.ring.effective_radius(m.grid.contact.Fz), rel=1e-3)
    # a drive torque of 100 N.m: steady traction ~ T / R_e and the spindle moment reacts -T
    m.initialise(axle_z=z, speed=10.0)
    for _ in range(600):
        o = m.step(1e-3, 0.0, 0.0, z, 10.0, 100.0)
    assert o.Fx == pytest.approx(100.0 / params.R + out.Fx, rel=0.02)
    assert o.My == pytest.approx(-100.0, rel=0.02)
    assert o.omega > out.omega


def test_internal_step_halving_changes_peak_by_less_than_half_percent(params):
    # the hardest case is the fastest drum speed (90 km/h): halving the default internal step (5e-4 s)
    # changes the peak by 0.23 %; the 1e-3 s step is stable and within 1.2 % of it
    V = 90 / 3.6
    peaks = {}
    for h in (1e-3, 5e-4, 2.5e-4):
        m, z = cleat_model(params, speed=V, h=h)
        res = run(m, z, V, 800, dt=2.5e-4)
        assert np.all(np.isfinite(res[:, 1]))
        assert abs(res[-50:, 1].mean() - 2471.0) < 0.01 * 2471.0      # settles back: stable
        peaks[h] = res[:, 1].max()
    assert abs(peaks[5e-4] - peaks[2.5e-4]) / peaks[2.5e-4] < 0.005
    assert abs(peaks[1e-3] - peaks[5e-4]) / peaks[5e-4] < 0.02


def test_communication_step_split_does_not_change_results(params):
    traces = {}
    for dt in (1e-4, 1e-3, 1e-2):
        m, z = cleat_model(params)
        n = int(round(0.1 / dt))
        res = run(m, z, V30, n, dt)
        traces[dt] = res
    ref = traces[1e-4]
    for dt in (1e-3, 1e-2):
        r = traces[dt]
        fz_ref = np.interp(r[:, 0], ref[:, 0], ref[:, 1])
        # same internal grid: sampled values agree to rounding at common instants
        assert np.max(np.abs(r[:, 1] - fz_ref)) < 1e-6 * ref[:, 1].max()


def test_cleat_response_and_enveloping(params):
    m, z = cleat_model(params)
    res = run(m, z, V30, 400)
    t, fz = res[:, 0], res[:, 1]
    assert fz[t < 0.02] == pytest.approx(2471.0, rel=0.01)   # static before the cleat, within 1 %
    assert fz.max() > 1.3 * 2471.0                            # the cleat raises Fz
    assert abs(fz[-20:].mean() - 2471.0) < 0.01 * 2471.0      # and it returns to static after
    # enveloping: the flexible footprint spreads the cleat over about the contact length, a single point
    # contact feels it only while the belt centre is over it
    mp, zp = cleat_model(params, contact_mode="single_point")
    rp = run(mp, zp, V30, 400)

    def pulse(r):
        """Start and end [s] of the first stretch with Fz more than 50 N above the static load."""
        idx = np.flatnonzero(r[:, 1] > 2471 + 50)
        ends = np.flatnonzero(np.diff(idx) > 1)
        last = idx[ends[0]] if ends.size else idx[-1]
        return r[idx[0], 0], r[last, 0]

    (a0, a1), (b0, b1) = pulse(res), pulse(rp)
    assert a0 < b0 - 0.5 * res[0, 3] / V30                   # flexible contact feels the cleat earlier
    # and for longer: at least while the cleat crosses the static footprint, (2a + w) / V = 9.8 ms, while the
    # single point feels it for less (measured 17.5 ms against 7.0 ms)
    crossing = (res[0, 3] + CLEAT["width"]) / V30
    assert a1 - a0 > crossing > b1 - b0


def test_two_peak_vertical_force_at_high_load(params):
    m, z = cleat_model(params, load=7414.0)
    res = run(m, z, V30, 300)
    fz = res[:, 1] - 7414.0
    from scipy.signal import find_peaks
    peaks, props = find_peaks(fz, height=0.5 * fz.max())
    assert len(peaks) >= 2
    top2 = np.sort(props["peak_heights"])[-2:]
    assert top2[0] > 0.7 * top2[1]      # two peaks of almost the same magnitude (Sec. 3.4.3)


@pytest.mark.parametrize("set_name", ["params", "params_ga", "params_cleat_peaks"])
def test_spectral_peaks_at_the_damped_linearised_modes(set_name, request):
    # two routes to the cleat rig's frequencies (0.4 LI, 30 km/h, 2 m drum, axle held): the peaks of the
    # simulated Fz / Fx spectra and the damped frequencies of the rigid ring linearised about the static
    # state.  Measured (Table 3.4 / GA / cleat-peak set, with the contact damper c_cz of issue 24: 150 / 0 / 150
    # N.s/m): Fz peak 70.86 / 60.97 / 91.61 Hz against the vertical mode's 72.18 / 62.68 / 92.86 Hz (-1.8 / -2.7 /
    # -1.3 %; without the damper 71.47 / 60.97 / 91.98 Hz, -1.2 / -2.7 / -1.1 %), Fx peak 18.37 / 26.18 / 28.99 Hz
    # against the rotation mode's 18.35 / 26.08 / 28.90 Hz (+0.1 / +0.4 / +0.3 %); tolerances 3.5 % and 1 %
    params = request.getfixturevalue(set_name)
    m, z = cleat_model(params)
    modes = m.linearised_modes(z, V30, rim="fixed")
    vertical = next(x["damped_frequency_Hz"] for x in modes if x["dominant"] == "vertical")
    rot = next(x["damped_frequency_Hz"] for x in modes if x["dominant"] == "rotation_belt")
    res = run(m, z, V30, 600)
    after = res[:, 0] > 0.04
    f, a = amplitude_spectrum(res[after, 1], 5e-4)
    assert peak_frequency(f, a, 40, 150) == pytest.approx(vertical, rel=0.035)
    f, a = amplitude_spectrum(res[after, 2], 5e-4)
    assert peak_frequency(f, a, 10, 60) == pytest.approx(rot, rel=0.01)


# Sec. 3.4.3: the measured cleat tests' vertical-force peak "approximately 92Hz, matching the results from the
# modal test", and the longitudinal force's "peak at 29Hz" (the 0th-order rotation mode of tire and rim)
THESIS_VERTICAL_HZ, THESIS_LONGITUDINAL_HZ = 92.0, 29.0


def rig_modes(params, rim):
    m = CoupledTireModel(params, ModelConfig(drum_radius=1.0))
    return m.linearised_modes(m.axle_height_for_load(2471.0, V30), V30, rim=rim)


def test_table_3_4_reaches_the_thesis_92_hz_only_with_the_rim_free(params):
    # Table 3.4's vertical rim-belt mode with the rim free under a constant load (Eq. 3.113): 93.41 Hz, +1.5 %
    # from the thesis's 92 Hz (tolerance 2.5 %).  The cleat rig holds the axle, and there the same rigid ring
    # gives 72.50 Hz (-21 %): Table 3.4 and the thesis's cleat peak belong to different boundary conditions
    free = next(x["frequency_Hz"] for x in rig_modes(params, "free") if x["dominant"] == "vertical")
    held = next(x["frequency_Hz"] for x in rig_modes(params, "fixed") if x["dominant"] == "vertical")
    assert free == pytest.approx(THESIS_VERTICAL_HZ, rel=0.025)
    assert held / THESIS_VERTICAL_HZ - 1 == pytest.approx(-0.212, abs=0.005)


def test_ga_set_rotation_mode_is_7_percent_below_the_thesis_29_hz(params_ga):
    # the GA set (Table 4.2) with the axle held: in-phase rotation mode 26.89 Hz, -7.3 % from the thesis's
    # 29 Hz peak.  It was 29.6 Hz (+2 %) with the former k_tx = k_Gs (C_x = 86 F_z); the tread's C_tx = k_tx 2a
    # is part of the mode's spring, and k_tx now gives the literature slip stiffness C_x = 20 F_z (issue 12).
    # The gap is stated in README ("Modes"); thesis_205_55R16_cleat_peaks closes it.  Tolerance: 0.5 % on the gap
    rot = next(x["frequency_Hz"] for x in rig_modes(params_ga, "fixed") if x["dominant"] == "rotation_belt")
    # issue 24: the brush slip's R_e(F_z) = 324.5 mm (was R = 320 mm) stiffens the tread's part of the rotation
    # spring (C_tx R_e R): -7.3 % -> -6.7 % (27.06 Hz)
    assert rot / THESIS_LONGITUDINAL_HZ - 1 == pytest.approx(-0.067, abs=0.005)


def test_cleat_peaks_set_has_the_thesis_peaks_with_the_axle_held(params, params_cleat_peaks):
    # the set identified from the thesis's measured peaks (tire-fmu identify modes, spectrum target): with the
    # axle held its damped modes are 92.97 Hz (vertical, +1.1 %) and 28.90 Hz (rotation, -0.3 %), tolerances
    # 2 % and 1 % (its spectrum peaks are 91.98 / 28.99 Hz, tests/scenarios/test_scenarios.py); undamped
    # 93.11 / 29.99 Hz.  The static stiffness is Table 3.4's: by choice 2 the rigid ring does not change it
    modes = rig_modes(params_cleat_peaks, "fixed")
    vertical = next(x["damped_frequency_Hz"] for x in modes if x["dominant"] == "vertical")
    rot = next(x["damped_frequency_Hz"] for x in modes if x["dominant"] == "rotation_belt")
    assert vertical == pytest.approx(THESIS_VERTICAL_HZ, rel=0.02)
    assert rot == pytest.approx(THESIS_LONGITUDINAL_HZ, rel=0.01)
    R0 = params.R + params.h0
    for load in (1538.5, 4102.4, 5743.2):
        a = CoupledTireModel(params).axle_height_for_load(load, 0.0)
        b = CoupledTireModel(params_cleat_peaks).axle_height_for_load(load, 0.0)
        assert (R0 - b) == pytest.approx(R0 - a, rel=1e-6)


@pytest.mark.parametrize("name,value", [("road_height", math.nan), ("axle_z", math.inf), ("speed", -101.0),
                                        ("axle_x", math.nan), ("drive_torque", math.inf)])
def test_bad_inputs_raise_and_keep_state(params, name, value):
    m = CoupledTireModel(params)
    z = m.axle_height_for_load(3000.0, 5.0)
    m.initialise(axle_z=z, speed=5.0)
    before = m.get_state()
    kw = dict(road_height=0.0, axle_x=0.0, axle_z=z, speed=5.0, drive_torque=0.0)
    kw[name] = value
    with pytest.raises(ModelInputError) as exc:
        m.step(1e-3, **kw)
    assert exc.value.variable == name
    o = m.step(1e-3, 0.0, 0.0, z, 5.0)
    m2 = CoupledTireModel(params)
    m2.set_state(before)
    assert m2.step(1e-3, 0.0, 0.0, z, 5.0).Fz == o.Fz


def test_airborne_and_deep_penetration(params):
    m = CoupledTireModel(params)
    m.initialise(axle_z=0.5, speed=10.0)
    o = m.step(1e-3, 0.0, 0.0, 0.5, 10.0)
    assert o.Fz == 0.0 and o.Fx == 0.0 and o.contact_length == 0.0
    with pytest.raises(ModelInputError, match="max_penetration") as exc:
        m.step(1e-3, 0.0, 0.0, params.R + params.h0 - 0.1, 10.0)
    assert exc.value.variable == "axle_z"
    # drop from the air onto the road: contact builds up, no crash
    z = m.axle_height_for_load(3000.0, 10.0)
    m.initialise(axle_z=z + 0.02, speed=10.0)
    fz = [m.step(1e-3, 0.0, 0.0, z + 0.02 - 0.02 * min(k / 50, 1), 10.0).Fz for k in range(200)]
    assert abs(fz[0]) < 1e-6 and fz[-1] == pytest.approx(3000.0, rel=0.02)


@pytest.mark.parametrize("dt", [1e-6, 1e-3, 1.0])
def test_communication_step_range(params, dt):
    m = CoupledTireModel(params)
    z = m.axle_height_for_load(3000.0, 5.0)
    m.initialise(axle_z=z, speed=5.0)
    o = m.step(dt, 0.0, 0.0, z, 5.0)
    assert o.Fz == pytest.approx(3000.0, rel=1e-4)
    for bad in (0.0, -1e-3, 2.0, math.nan):
        with pytest.raises(ModelInputError, match="dt"):
            m.step(bad, 0.0, 0.0, z, 5.0)


def test_state_roundtrip_bit_identical(params):
    m, z = cleat_model(params)
    m.initialise(axle_z=z, speed=V30)
    for _ in range(60):
        m.step(5e-4, 0.0, 0.0, z, V30)
    s = m.get_state()
    a = [m.step(5e-4, 0.0, 0.0, z, V30).Fz for _ in range(40)]
    m.set_state(s)
    b = [m.step(5e-4, 0.0, 0.0, z, V30).Fz for _ in range(40)]
    assert a == b



class _Counting:
    """Wraps ``RoadContact.contact`` to count the contacts solved on the Python route."""

    def __init__(self, contact):
        self.contact, self.calls = contact, 0

    def __call__(self, *args):
        self.calls += 1
        return self.contact(*args)


def _outputs(o):
    return tuple(o.as_dict().values())


def _state_round_trip(m, inputs, n_save, n_after):
    """Step ``inputs(k)`` n_save times, save the state, step n_after more (A); restore and step again (B); restore
    the pickled state and step again (C).  A, B and C must be bit-identical (every output field).

    Returns (A, the saved state, the solvers' warm starts at the end of A, Python-route contacts during A)."""
    import copy
    import pickle

    for k in range(n_save):
        m.step(*inputs(k))
    saved = m.get_state()
    blob = pickle.dumps(saved)
    counter = _Counting(m.road_contact.contact)
    m.road_contact.contact = counter
    a = [_outputs(m.step(*inputs(k))) for k in range(n_save, n_save + n_after)]
    del m.road_contact.contact
    warm_after = copy.deepcopy(m.road_contact.warm_states())
    m.set_state(saved)
    b = [_outputs(m.step(*inputs(k))) for k in range(n_save, n_save + n_after)]
    m.set_state(pickle.loads(blob))
    c = [_outputs(m.step(*inputs(k))) for k in range(n_save, n_save + n_after)]
    assert a == b, "get/set: the continuation differs"
    assert a == c, "pickled state: the continuation differs"
    return a, saved, warm_after, counter.calls


def _stale_warm_start_changes_the_replay(m, inputs, saved, warm_after, a, n_save):
    """The regime's continuation depends on the contact solvers' warm starts: restored with the warm starts of
    the end of A instead of those saved, it is not bit-identical (the defect of issue 26, item 1, which the
    round trip must not hide)."""
    stale = dict(saved, warm=warm_after)
    m.set_state(stale)
    d = [_outputs(m.step(*inputs(k))) for k in range(n_save, n_save + len(a))]
    return d != a


def test_state_round_trip_on_the_flat_road_table(params):
    # flat road, a uniform road-height undulation: every contact from the flat-road table (no solve, no warm start)
    m = CoupledTireModel(params)
    z = m.axle_height_for_load(3000.0, V30)
    m.initialise(axle_z=z, speed=V30)
    inputs = lambda k: (5e-4, 0.002 * math.sin(2 * math.pi * 15 * k * 5e-4), 0.0, z, V30)   # noqa: E731
    a, saved, _warm, python_calls = _state_round_trip(m, inputs, 60, 40)
    assert python_calls == 0
    assert max(o[2] for o in a) - min(o[2] for o in a) > 100.0          # Fz moves: a dynamic continuation


def test_state_round_trip_on_a_cleat_compiled_contact_solve(params):
    # rectangular cleat on the drum: the compiled step solves the contact itself (no Python-route call) while the
    # footprint is on the cleat; saved with the cleat under the footprint, A rolls over it
    m, z = cleat_model(params)
    m.initialise(axle_z=z, speed=V30)
    inputs = lambda k: (5e-4, 0.0, 0.0, z, V30)                                               # noqa: E731
    n_save = 92                                              # the axle reaches the cleat at step 100
    a, saved, warm_after, python_calls = _state_round_trip(m, inputs, n_save, 40)
    assert python_calls == 0                                 # the compiled route solved every contact
    assert max(o[2] for o in a) > 2471.0 * 1.2               # on the cleat
    assert _stale_warm_start_changes_the_replay(m, inputs, saved, warm_after, a, n_save)


def test_state_round_trip_on_the_python_route(params):
    # a trapezoidal cleat is solved on the Python route (RoadContact.contact, via NEED_CONTACT)
    m, z = cleat_model(params, road_profile={"type": "trapezoidal_cleat", "height": 0.01, "top_width": 0.01,
                                             "ramp_length": 0.01, "position": V30 * 0.05})
    m.initialise(axle_z=z, speed=V30)
    inputs = lambda k: (5e-4, 0.0, 0.0, z, V30)                                               # noqa: E731
    n_save = 92
    a, saved, warm_after, python_calls = _state_round_trip(m, inputs, n_save, 40)
    assert python_calls > 0 and max(o[2] for o in a) > 2471.0 * 1.2
    assert _stale_warm_start_changes_the_replay(m, inputs, saved, warm_after, a, n_save)


def test_state_round_trip_on_a_preview_road(params):
    # preview mode: road_height is the elevation preview_distance ahead, buffered; a 5 mm step in it reaches the
    # footprint after ~0.1 m of travel; the buffer and the Python-route solves over it are part of the state
    m = CoupledTireModel(params, ModelConfig(road_height_mode="preview", preview_distance=0.3))
    z = m.axle_height_for_load(3000.0, V30)
    m.initialise(axle_z=z, speed=V30)
    inputs = lambda k: (5e-4, 0.005 if k >= 10 else 0.0, 0.0, z, V30)                         # noqa: E731
    n_save = int(0.3 / V30 / 5e-4)                           # the step reaches the axle at ~step 46
    a, saved, warm_after, python_calls = _state_round_trip(m, inputs, n_save, 40)
    assert python_calls > 0 and max(o[2] for o in a) > 3000.0 * 1.2
    assert len(saved["preview"]["s"]) > 10                   # the buffer is saved with the state
    assert _stale_warm_start_changes_the_replay(m, inputs, saved, warm_after, a, n_save)

def test_bad_configuration(params):
    with pytest.raises(ValueError, match="internal_step"):
        CoupledTireModel(params, ModelConfig(internal_step=0.1))
    with pytest.raises(ValueError, match="road_height_mode"):
        CoupledTireModel(params, ModelConfig(road_height_mode="magic"))
    with pytest.raises(ValueError, match="k_bz"):
        CoupledTireModel(params.replace(k_bz=1e5))


def test_preview_road_input_matches_the_same_profile_as_a_road(params):
    # 'preview': road_height is the elevation preview_distance ahead of the axle; buffered over travelled
    # distance, the footprint later rolls over it exactly as over the same step given as a road profile
    V, dt, preview, step_at = 10.0, 5e-4, 1.0, 1.5
    ref = CoupledTireModel(params, ModelConfig(road_profile={"type": "trapezoidal_cleat", "height": 0.01,
                                                             "top_width": 0.05, "ramp_length": 0.05,
                                                             "position": step_at}))
    z = ref.axle_height_for_load(3000.0, V)
    prev = CoupledTireModel(params, ModelConfig(road_height_mode="preview", preview_distance=preview))
    ref.initialise(axle_z=z, speed=V)
    prev.initialise(axle_z=z, speed=V)
    road = ref.road.profile
    fz_ref, fz_prev = [], []
    for k in range(500):
        s = k * dt * V
        fz_ref.append(ref.step(dt, 0.0, 0.0, z, V).Fz)
        fz_prev.append(prev.step(dt, float(road.height(np.array([s + preview]))[0]), 0.0, z, V).Fz)
    fz_ref, fz_prev = np.array(fz_ref), np.array(fz_prev)
    assert fz_ref.max() > 3500.0                                  # the obstacle is felt
    # the preview buffer samples the profile every V dt = 5 mm and interpolates linearly
    assert np.max(np.abs(fz_ref - fz_prev)) < 0.02 * (fz_ref.max() - 3000.0)


def test_deflection_does_not_soften_with_speed(params):
    # Eq. (2.11): with the centrifugal hoop tension the rotating ring deflects under a fixed load as at rest
    # (tests/physics/test_flexible_ring.py); only the ring damping C_n = n c_n Omega changes the footprint.
    # Before the term was restored: 20.21 / 20.97 / 22.05 mm and 102 -> 115 mm contact length at 4 kN.
    # Measured now: 20.214 / 20.206 / 20.197 mm, 102.44 / 102.46 / 102.49 mm (<= 0.09 %); tolerance 0.25 %.
    m = CoupledTireModel(params)
    R0 = params.R + params.h0
    ref = None
    for kmh in (0.0, 60.0, 90.0):
        V = kmh / 3.6
        z = m.axle_height_for_load(4000.0, V)
        out = m.initialise(axle_z=z, speed=V)
        d, length = R0 - z, out.contact_length
        if ref is None:
            ref = (d, length)
            # at rest the whole model's deflection is the stand-alone flexible ring's (coupled.py, choice 2)
            assert d == pytest.approx(ring_deflection_for_load(params, 4000.0), rel=1e-6)
        assert d == pytest.approx(ref[0], rel=2.5e-3)
        assert length == pytest.approx(ref[1], rel=2.5e-3)


def test_slip_stiffness_and_small_slip_limit(params):
    # steady driving at 10 m/s, 4 kN: the slip force F_x - F_cx = brush(C_x kappa), C_x = k_tx 2 a^2 (3.107)
    # = 20 Fz at 4 kN by the identification of k_tx (parameters/sets.py); small slip: F -> C_x kappa with
    # the brush's first-order error |z| = C_x kappa / (3 F_max), F_max = mu Fz - sgn(kappa) F_cx.
    # Measured: C_x / Fz = 19.94; at T = 30 N.m F_slip = 158.4 N vs C_x kappa = 160.5 N (1.3 %, z = 1.3 %)
    m = CoupledTireModel(params)
    V = 10.0
    z = m.axle_height_for_load(4000.0, V)
    for T in (0.0, 30.0, -30.0, 300.0):
        out = m.initialise(axle_z=z, speed=V, drive_torque=T)
        c = m.grid.contact
        a = 0.5 * c.length
        C_x = params.k_tx * 2 * a * a
        assert C_x / c.Fz == pytest.approx(20.0, rel=0.01)
        # the brush's slip with its effective rolling radius R_e(F_z) (issue 24) and the friction law's mu at the
        # steady slip velocity v_s = -kappa V (physics/friction.py)
        kappa = (m.ring.effective_radius(c.Fz) * out.omega - V) / V
        F_cx = m.grid.y[7]
        F_slip = out.Fx_contact - F_cx
        mu = friction_coefficient(params.mu, params.mu_kinetic_ratio, params.mu_decay_speed, params.mu_load_slope,
                                  params.F_z0, c.Fz, -kappa * V).mu
        zz = C_x * kappa / (3 * (mu * c.Fz - np.sign(kappa) * F_cx))
        assert F_slip == pytest.approx(C_x * kappa * (1 - abs(zz) + zz * zz / 3), rel=1e-9)
        assert abs(F_slip / (C_x * kappa) - 1) <= abs(zz)
        # Fx = (T + My) / R_e, My the contact's rolling moment (3.109) plus the hysteresis M_rr
        M_rr = -params.C_rr * c.Fz * params.R * math.tanh(params.R * out.omega / 0.1)
        assert out.Fx == pytest.approx((T + c.My + M_rr) / params.R, rel=1e-9)


def test_large_slip_limit_is_mu_fz(params):
    # issue 12: T = 3000 N.m used to give Fx = 2.3 Fz at 2.7 % slip.  Now there is no steady state beyond the
    # friction limit (initialise refuses it), and stepping with it the wheel spins up while the tread force
    # F_cx + F_slip sits at mu Fz_contact (to rounding) and never exceeds it; mu of the friction law (issue 24) at
    # the contact's slip velocity v_s = V + vx - R_e(F_z) omega_b: the kinetic mu once the wheel slides fast
    m = CoupledTireModel(params)
    V = 10.0
    z = m.axle_height_for_load(4000.0, V)
    with pytest.raises(ModelInputError, match="friction limit"):
        m.initialise(axle_z=z, speed=V, drive_torque=3000.0)
    m.initialise(axle_z=params.R + params.h0 + 0.002, speed=V, drive_torque=3000.0)   # airborne: no tread force
    assert m.grid.y[8] == 0.0
    for T, sign in ((3000.0, 1.0), (-3000.0, -1.0)):
        m.initialise(axle_z=z, speed=V)
        ratio, static = [], []
        for _ in range(200):
            o = m.step(5e-4, 0.0, 0.0, z, V, T)
            y = m.grid.y
            v_s = V + y[2] - m.ring.effective_radius(o.Fz_contact) * y[5]
            law = [friction_coefficient(params.mu, params.mu_kinetic_ratio, params.mu_decay_speed,
                                        params.mu_load_slope, params.F_z0, o.Fz_contact, v).mu for v in (v_s, 0.0)]
            ratio.append(o.Fx_contact / (law[0] * o.Fz_contact))
            static.append(o.Fx_contact / (law[1] * o.Fz_contact))
        ratio = np.array(ratio)
        assert np.all(sign * np.array(static) <= 1.0 + 1e-12)     # never beyond the static limit
        assert np.all(np.abs(ratio[-100:] - sign) < 1e-12)
        assert abs(params.R * o.omega - V) / V > 0.5           # the wheel spins up (or locks)
        if T < 0:
            assert o.omega == pytest.approx(0.0, abs=1e-6) or o.omega < 0.5 * V / params.R


def test_spun_up_wheel_at_standstill_does_not_wind_the_tread_up(params):
    # V = 0 (no relaxation): a torque beyond the friction limit spins the wheel on the spot; the sliding
    # tread holds at the boundary (|F_s| <= 3 F_max); when the torque is removed the wheel stops, springs back
    # by the tread's elastic deflection and rings down on it (the ~20 Hz rotation mode), but it does not
    # unwind its spin.  Measured: 5.51 rad spun, 0.070 rad back: 2.9 x the deflection at the sliding boundary,
    # 3 F_max / (C_tx R) = 0.024 rad, since the stop releases it and overshoots (the lumped brush state stores
    # more elastic energy than a distributed brush would).  Without the sliding hold the state would reach
    # C_tx R x 5.4 rad ~ 2.7e6 N and turn the wheel back by about as much as it spun.
    m = CoupledTireModel(params)
    z = m.axle_height_for_load(4000.0, 0.0)
    m.initialise(axle_z=z, speed=0.0)
    angle = spun = 0.0
    for i in range(2000):
        o = m.step(5e-4, 0.0, 0.0, z, 0.0, 2000.0 if i < 200 else 0.0)
        angle += 5e-4 * o.omega
        spun = max(spun, angle)
        c = m.grid.contact
        bound = 3 * (params.mu * c.Fz - np.sign(m.grid.y[8]) * m.grid.y[7])
        assert abs(m.grid.y[8]) <= bound * (1 + 1e-12)
    assert spun > 5.0                                          # it spun
    C_tx = params.k_tx * c.length
    springback = 3 * params.mu * c.Fz / C_tx / params.R       # rad of belt travel at the sliding boundary
    assert abs(o.omega) < 0.01                                # at rest again after 0.9 s
    assert spun - 4 * springback < angle < spun


def test_rolling_resistance_iso_28580_default(params, params_ga):
    # the default C_rr (0.0069 / 0.0068) gives the ISO 28580 coefficient C_r = 0.010 at the standard's
    # condition: 80 km/h, 0.8 LI = 4942 N, 210 kPa (p0), 2 m drum.  Measured: 0.00998 / 0.00999 (tolerance 1 %).
    # On a flat road at 4 kN (0.0102) and with C_rr = 0 (the thesis: the ring's viscous part, 0.00308 on the
    # drum) the values are regression pins (tests/regression_pins.py): no outside reference gives them.
    V = 80 / 3.6
    for p, C_rr in ((params, 0.0069), (params_ga, 0.0068)):
        assert p.C_rr == C_rr
        m = CoupledTireModel(p, ModelConfig(drum_radius=1.0))
        out = m.initialise(axle_z=m.axle_height_for_load(4942.0, V), speed=V)
        assert -out.Fx / out.Fz == pytest.approx(0.010, rel=0.01)
    m = CoupledTireModel(params)
    out = m.initialise(axle_z=m.axle_height_for_load(4000.0, V), speed=V)
    m0 = CoupledTireModel(params.replace(C_rr=0.0), ModelConfig(drum_radius=1.0))
    out0 = m0.initialise(axle_z=m0.axle_height_for_load(4942.0, V), speed=V)
    check("coupled.rolling_resistance_coefficient", {"flat_4kN": -out.Fx / out.Fz,
                                                     "viscous_drum_0p8LI": -out0.Fx / out0.Fz})
    # C_rr of parameters/sets.py is 0.010 less that viscous part, rounded to 1e-4
    assert params.C_rr == pytest.approx(0.010 - pin("coupled.rolling_resistance_coefficient")["viscous_drum_0p8LI"],
                                        abs=5e-5)


def test_rolling_resistance_vanishes_continuously_at_standstill(params):
    # no jump at V -> 0: -Fx/Fz is continuous and linear near 0 (the tanh regularisation below 0.1 m/s),
    # and a tire at rest or rolled to rest does not creep
    m = CoupledTireModel(params)
    z = m.axle_height_for_load(4000.0, 0.0)
    rr = {}
    for V in (0.0, 1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0):
        out = m.initialise(axle_z=z, speed=V)
        rr[V] = -out.Fx / out.Fz
    assert abs(rr[0.0]) < 1e-14
    assert all(a < b for a, b in zip(list(rr.values())[1:], list(rr.values())[2:]))
    assert rr[1e-4] / 1e-4 == pytest.approx(rr[1e-3] / 1e-3, rel=0.01)      # linear through 0
    assert rr[1e-3] == pytest.approx(params.C_rr * 1e-3 / 0.1, rel=0.02)      # C_rr V / V_RR
    m0 = CoupledTireModel(params.replace(C_rr=0.0))
    out0 = m0.initialise(axle_z=z, speed=10.0)
    assert rr[10.0] - (-out0.Fx / out0.Fz) == pytest.approx(params.C_rr, rel=1e-3)   # on the viscous part
    # at rest for 1 s: no rotation
    m.initialise(axle_z=z, speed=0.0)
    for _ in range(1000):
        o = m.step(1e-3, 0.0, 0.0, z, 0.0)
    assert abs(o.omega) < 1e-20 and abs(o.Fx) < 1e-9
    # rolled down from 2 m/s to rest in 0.5 s: after the stop's ring-down the wheel stays where it stopped
    m.initialise(axle_z=z, speed=2.0)
    angle = []
    a = 0.0
    for i in range(2000):
        V = max(2.0 * (1 - (i + 1) * 1e-3 / 0.5), 0.0)
        o = m.step(1e-3, 0.0, 0.0, z, V)
        a += 1e-3 * o.omega
        angle.append(a)
    assert abs(angle[-1] - angle[999]) < 1e-6 and abs(o.omega) < 1e-9
