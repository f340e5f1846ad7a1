"""The one-call step (tire_fmu/models/fast_step.py, issue 23): the out-of-plane tire's whole communication step in one
compiled C-callable function gives the Python step's outputs and state bit for bit -- on the vehicle's recorded
rough-road tire, on a turning heading, across table points and band sizes the Python step must add (its requests) and
across speed quanta (another route: not taken) -- leaves everything untouched when it does not take a step, and exists
only for the configurations whose glue it mirrors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from recorded_tire import DATA
from tire_fmu.models import tables
from tire_fmu.models.fast_step import FAST_DONE, FAST_INPUTS, FAST_NOT_TAKEN, FAST_PENDING, IO_IN
from tire_fmu.models.instance import TireInstance

STEPS = 600
_D = np.load(DATA)


def _instance(**settings) -> TireInstance:
    inst = TireInstance("coupled", parameter_set="thesis_205_55R16_identified")
    for name, value in {"n_nodes": 180, "road_profile": "random:rms=0.004,seed=1", **settings}.items():
        if name != "spin_speed":
            inst.set(name, value)
    if "spin_speed" in settings:
        inst.set_many(("spin_speed",), (settings["spin_speed"],))
    inst.enter_initialisation()
    inst.set_many(("axle_x", "axle_z", "speed", "drive_torque", "axle_y"),
                  (float(_D["axle_x"][0]), float(_D["axle_z"][0]), float(_D["speed"][0]), float(_D["drive_torque"][0]),
                   0.77))
    assert inst.exit_initialisation() == 0
    return inst


def _inputs(k: int) -> dict:
    """The recorded tire's inputs at step k, with a heading turning by 2e-4 rad per step and a lateral drift (the
    path's projection and the world contact point), and a speed crossing a speed quantum's edge (another route)."""
    return {"axle_x": float(_D["axle_x"][k]), "axle_z": float(_D["axle_z"][k]),
            "speed": float(_D["speed"][k]) + (0.03 if 200 <= k < 260 else 0.0),
            "drive_torque": float(_D["drive_torque"][k]), "heading": 2e-4 * k, "axle_y": 0.77 + 1e-4 * k,
            "lateral_velocity": 0.05 * math.sin(0.01 * k)}


def _run(fast: bool, steps: int = STEPS, inputs=_inputs, **settings):
    """(output vectors per step, the codes of the one-call calls, the instance) with a fresh table cache, the inputs
    ``inputs(k)`` at step k and the instance's ``settings``: the Python step at every step, or the one-call step
    wherever it takes one (as the FMU's C layer runs it; a Python step must leave a plan)."""
    tables._SHARED_TABLES.clear()
    inst = _instance(**settings)
    t, rows, codes, fs = 0.0, [], {}, None
    for k in range(steps):
        u = inputs(k)
        if fs is not None:
            for name, value in u.items():
                fs.io[IO_IN + FAST_INPUTS.index(name)] = value
            code = fs(t, 1e-3)
            codes[code] = codes.get(code, 0) + 1
            if code == FAST_DONE:
                t += 1e-3
                rows.append(inst.model.output_vector.copy())
                continue
            inst.fast_sync(t, fs.io[IO_IN:IO_IN + len(FAST_INPUTS)])
        inst.set_many(tuple(u), tuple(u.values()))
        assert inst.do_step(t, 1e-3) == 0, inst.values["error_message"]
        t += 1e-3
        rows.append(inst.model.output_vector.copy())
        fs = inst.fast_step() if fast else None
        assert not fast or fs is not None
    return np.array(rows), codes, inst


def test_the_one_call_step_gives_the_python_steps_outputs_and_state_bit_for_bit():
    ref, _, ref_inst = _run(False)
    got, codes, inst = _run(True)
    # most steps in the compiled call; some handed on to Python: table points and band sizes it had to add
    # (pending), the other speed quantum's route (not taken)
    # (the table fills lazily here: in the first 0.6 s a third of the steps meet a new table point)
    assert codes[FAST_DONE] > 0.5 * STEPS and codes.get(FAST_PENDING, 0) > 0 and codes.get(FAST_NOT_TAKEN, 0) > 0
    assert got.tobytes() == ref.tobytes()
    a, b = ref_inst.model.get_state(), inst.model.get_state()
    for key in ("y", "u", "fo", "x", "fz", "lay", "out"):
        assert a[key].tobytes() == b[key].tobytes(), key
    assert a["inputs"] == b["inputs"]
    for key in ("st", "out"):
        assert a["in_plane"][key].tobytes() == b["in_plane"][key].tobytes(), key
    assert a["in_plane"]["heading"] == b["in_plane"]["heading"] and a["in_plane"]["axle_y"] == b["in_plane"]["axle_y"]
    # the turning heading moved the world contact point off the in-plane belt_x (the path's branch was exercised)
    k_cp = inst.model.output_fields.index("contact_point_x")
    assert abs(got[-1, k_cp + 1] - 0.77 - 1e-4 * (STEPS - 1)) < 0.05 and inst.model.inner.turned


@pytest.mark.parametrize("name, value", [("axle_z", float("nan")), ("speed", 1e3), ("heading", float("inf")),
                                         ("mu_scale", 0.7)])
def test_a_step_it_does_not_take_changes_nothing(name, value):
    """A bad input (the Python step words it), or a new friction (Python sets it): nothing written."""
    inst = _instance()
    u = _inputs(0)
    inst.set_many(tuple(u), tuple(u.values()))
    assert inst.do_step(0.0, 1e-3) == 0
    fs = inst.fast_step()
    model = inst.model
    arrays = [a.copy() for a in fs.arrays[1:]]
    fs.io[IO_IN + FAST_INPUTS.index(name)] = value
    assert fs(1e-3, 1e-3) == FAST_NOT_TAKEN
    assert all(a.tobytes() == b.tobytes() for a, b in zip(arrays, fs.arrays[1:]))
    assert model.inner.pending[0] == 0.0 and model.pending_before[0] == 0.0


@pytest.mark.parametrize("settings", [{"road_height_mode": "preview"}, {"spin_mode": "speed", "spin_speed": 52.0},
                                      {"contact_mode": "single_point"}, {"road_profile": "flat:cross_slope=0.02"},
                                      {"road_profile": "trapezoidal_cleat:height=0.01,top_width=0.02,"
                                                       "ramp_length=0.01,position=3.0"}])
def test_configurations_whose_glue_it_does_not_mirror_have_no_one_call_step(settings):
    inst = _instance(**settings)
    assert inst.do_step(0.0, 1e-3) == 0
    assert inst.fast_step() is None
    assert _instance().fast_step() is None                 # nor before a first (Python) step


def test_a_csv_road_takes_the_one_call_step_bit_for_bit(tmp_path):
    """A tabulated road from a CSV file (its samples column views of one array: the contact arrays hold contiguous
    copies) is eligible, and its steps equal the Python step's."""
    s = np.arange(0.0, 40.0, 0.002)
    road = tmp_path / "road.csv"
    np.savetxt(road, np.column_stack([s, 0.004 * np.sin(2 * np.pi * s / 0.7) * (s > 1.0)]), delimiter=",")

    def inputs(k):
        return {"axle_x": float(_D["axle_x"][k]), "axle_z": float(_D["axle_z"][k]), "speed": float(_D["speed"][k]),
                "drive_torque": float(_D["drive_torque"][k])}
    ref, _, _ = _run(False, 300, inputs, road_profile=str(road))
    got, codes, _ = _run(True, 300, inputs, road_profile=str(road))
    assert codes[FAST_DONE] > 100 and got.tobytes() == ref.tobytes()
