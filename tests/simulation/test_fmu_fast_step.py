"""The FMU's one-call step in the native layer (issue 23; fmu_build/native/fmi2_python.c, tire_fmu/models/fast_step.py):
fmi2SetReal of the step's inputs and fmi2DoStep without Python, the slave told what it missed at its next call.

Through fmpy, in fresh processes with the one-call step on and off ($TIRE_FMU_FAST_STEP): the outputs of every step
bit for bit the same, and so are an FMU state saved mid-run and restored (fmi2GetFMUstate / fmi2SetFMUstate), a
string read and a parameter refused in between (calls into Python), and a NaN input at the end (refused with
fmi2Error naming it, by the Python step).  Two instances stepped in two threads give the sequential outputs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

SCRIPT = r"""
import ctypes, json, sys, threading
import numpy as np
sys.path.insert(0, {models!r})
from recorded_tire import DATA
from tire_fmu.simulation.fmu_runner import FmuRunner, RunError

d = np.load(DATA)
OUT = ["Fx", "Fy", "Fz", "My", "Mz", "Mx", "omega", "contact_point_x", "contact_point_y", "contact_point_z",
       "belt_x", "slip_angle"]
IN = ["axle_x", "axle_z", "speed", "drive_torque", "heading", "axle_y", "lateral_velocity"]


def inputs(k):
    return [float(d["axle_x"][k]), float(d["axle_z"][k]), float(d["speed"][k]), float(d["drive_torque"][k]),
            1e-4 * k, 0.77, 0.02]


def runner(name):
    r = FmuRunner({fmu!r}, instance_name=name)
    r.enter_initialisation({{"n_nodes": 180, "road_profile": "random:rms=0.004,seed=1", "table_prefill": 0.015}})
    r.set(dict(zip(IN, inputs(0))))
    r.exit_initialisation()
    return r


def steps(r, k0, k1, t0):
    vin = (ctypes.c_uint * len(IN))(*[r.var(n).vr for n in IN])
    vout = (ctypes.c_uint * len(OUT))(*[r.var(n).vr for n in OUT])
    buf = (ctypes.c_double * len(OUT))()
    rows, t = [], t0
    for k in range(k0, k1):
        assert r.fmu.dll.fmi2SetReal(r.fmu.component, vin, len(IN), (ctypes.c_double * len(IN))(*inputs(k))) == 0
        assert r.fmu.dll.fmi2DoStep(r.fmu.component, ctypes.c_double(t), ctypes.c_double(1e-3), 1) == 0
        t += 1e-3
        assert r.fmu.dll.fmi2GetReal(r.fmu.component, vout, len(OUT), buf) == 0
        rows.append(list(buf))
    return rows, t


r = runner("a")
rows, t = steps(r, 1, 301, 0.0)
state = r.fmu.getFMUstate()
msg = r.get(["error_message"])["error_message"]                 # a call into Python between fast steps
refused = r.fmu.dll.fmi2SetReal(r.fmu.component, (ctypes.c_uint * 1)(r.var("n_nodes").vr), 1,
                                (ctypes.c_double * 1)(3.0))   # not a Real: refused by the slave
more, t1 = steps(r, 301, 401, t)
r.fmu.setFMUstate(state)
again, t2 = steps(r, 301, 401, t)
r.set({{"axle_z": float("nan")}})
r.time = t2
try:
    r.step(1e-3)
    nan = "accepted"
except RunError as exc:
    nan = str(exc)
# two instances in two threads, then the same two sequentially
pair = [runner("p"), runner("q")]
out = {{}}
def go(i):
    out[i] = steps(pair[i], 1, 201, 0.0)[0]
threads = [threading.Thread(target=go, args=(i,)) for i in range(2)]
[th.start() for th in threads]
[th.join() for th in threads]
single = runner("s")
seq = steps(single, 1, 201, 0.0)[0]
for each in (r, *pair, single):      # fmi2FreeInstance writes the native layer's profile ($TIRE_FMU_PROFILE)
    each.close()
np.savez({out!r}, rows=np.array(rows + more), again=np.array(again), threaded0=np.array(out[0]),
         threaded1=np.array(out[1]), seq=np.array(seq))
print(json.dumps({{"nan": nan, "refused": refused, "msg": msg}}))
"""


def _run(tmp_path, fmu, fast: bool):
    out = tmp_path / f"fast{int(fast)}.npz"
    code = textwrap.dedent(SCRIPT.format(models=os.path.join(os.path.dirname(__file__), "..", "models"), fmu=str(fmu),
                                         out=str(out)))
    profile = tmp_path / f"profile{int(fast)}.jsonl"
    env = {**os.environ, "TIRE_FMU_FAST_STEP": "1" if fast else "0", "TIRE_FMU_PROFILE": str(profile)}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900, env=env)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    # the native layer's profile: fmi2SetReal calls it served without Python (its "cached" count), instance "a"
    first = next(json.loads(line) for line in profile.read_text().splitlines() if '"instance": "a"' in line)
    info["fast_sets"], info["sets"] = first["fmi2SetReal"]["cached"], first["fmi2SetReal"]["calls"]
    return dict(np.load(out)), info


@pytest.fixture(scope="module")
def runs(tire_fmu_path, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fast_step")
    return _run(tmp, tire_fmu_path, True), _run(tmp, tire_fmu_path, False)


def test_the_native_one_call_step_gives_the_python_steps_outputs_bit_for_bit(runs):
    (fast, info), (slow, slow_info) = runs
    for key in ("rows", "again", "threaded0", "threaded1", "seq"):
        assert fast[key].tobytes() == slow[key].tobytes(), key
    assert np.ptp(fast["rows"][:, 2]) > 500.0                  # F_z moves on the rough road: the steps did something
    assert info["refused"] == 3 and slow_info["refused"] == 3    # fmi2Error (a caller error), between the fast steps
    # the one-call step really ran: most inputs were set, and so stepped, without Python; none with it off
    assert info["fast_sets"] > 0.8 * info["sets"] and slow_info["fast_sets"] == 0


def test_a_restored_state_and_threads_repeat_the_steps(runs):
    (fast, _), _ = runs
    assert fast["again"].tobytes() == fast["rows"][300:400].tobytes()
    assert fast["threaded0"].tobytes() == fast["seq"].tobytes() == fast["threaded1"].tobytes()


def test_a_nan_input_after_fast_steps_is_refused_naming_it(runs):
    (_, info), (_, slow_info) = runs
    assert "axle_z" in info["nan"] and "nan" in info["nan"].lower()
    assert info["nan"] == slow_info["nan"]


def test_a_plan_that_cannot_be_built_leaves_the_step_done_and_runs_python(monkeypatch):
    """The slave's plan comes after its step: a failure to build it (here: the C entry) is no plan, said once in the
    log, never an error of the step that went through."""
    from fmu_build.tire_slave import TireSlave
    from tire_fmu.models import instance as instance_module

    slave = TireSlave("plan", {"guid": "-", "package": "tire_fmu"})
    vr = {v.name: k for k, v in enumerate(slave.variables)}
    assert slave.enter_initialization_mode() == 0
    slave.set_string((vr["road_profile"],), ["random:rms=0.004,seed=1"])
    slave.set_real((vr["axle_z"], vr["speed"]), [0.31, 10.0])
    assert slave.exit_initialization_mode() == 0
    status, _values, plan = slave.do_step_cached(0.0, 1e-3, True)
    assert status == 0 and plan is not None

    def broken(*_args, **_kwargs):
        raise RuntimeError("no locator for the entry")
    monkeypatch.setattr(instance_module, "FastStep", broken)
    slave.messages.clear()
    for k in range(1, 3):
        status, values, plan = slave.do_step_cached(k * 1e-3, 1e-3, True)
        assert status == 0 and values and plan is None
    assert [m for _s, _c, m in slave.messages if "one-call step is off" in m and "no locator" in m] and \
        len(slave.messages) == 1
