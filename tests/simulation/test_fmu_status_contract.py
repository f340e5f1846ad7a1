"""The FMI status contract of TireRing.fmu, item by item, through the raw FMI 2.0 C functions (fmpy's ctypes).

Each test drives ``fmi2*`` directly and reads the returned fmi2Status, as a C master would: fmi2Error for a
bad parameter at ``fmi2ExitInitializationMode``, fmi2Error for a bad input, a bad step size or a communication
point that does not continue the last step (with fmi2SetFMUstate or fmi2Reset as the way back), no step after
``fmi2Terminate``, fmi2Error (never fmi2Fatal) for caller errors, GUID and fmuType checked at
instantiation, log categories, and the serialised-state format.
"""

from __future__ import annotations

import ctypes
import pickle
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from tire_fmu.interface import LOG_CATEGORIES
from tire_fmu.simulation.fmu_runner import FmuRunner
from tire_fmu.simulation.python_runner import PythonRunner
from tire_fmu.simulation.runner import RunError

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
SMALL = {"n_nodes": 120, "n_modes": 20}
NATIVE_SOURCE = Path(__file__).resolve().parents[2] / "fmu_build" / "native" / "fmi2_python.c"


def raw(inst: FmuRunner, name: str, *args) -> int:
    """Call an FMI function of the instance and return its fmi2Status (no exception, unlike fmpy's wrappers)."""
    return getattr(inst.fmu.dll, name)(inst.fmu.component, *args)


def vrs(*refs):
    return (ctypes.c_uint * len(refs))(*refs)


def reals(*values):
    return (ctypes.c_double * len(values))(*values)


def get_real(inst, name):
    out = reals(0.0)
    assert raw(inst, "fmi2GetReal", vrs(inst.var(name).vr), 1, out) == OK
    return out[0]


def terminated(inst) -> bool:
    value = ctypes.c_int(-1)
    assert raw(inst, "fmi2GetBooleanStatus", 3, ctypes.byref(value)) == OK  # 3 = fmi2Terminated
    return bool(value.value)


def last_successful_time(inst) -> float:
    value = ctypes.c_double(-1.0)
    assert raw(inst, "fmi2GetRealStatus", 2, ctypes.byref(value)) == OK  # 2 = fmi2LastSuccessfulTime
    return value.value


@pytest.fixture
def inst(tire_fmu_path):
    with FmuRunner(tire_fmu_path, "contract") as runner:
        yield runner


def python_fz(n: int, axle_z: float = 0.31) -> float:
    """Fz [N] of the Python backend after n steps of 1 ms with the inputs of :func:`start`."""
    out = PythonRunner().run({"axle_z": np.full(n, axle_z), "speed": np.full(n, 8.0)}, 1e-3, SMALL, ["Fz"])
    return float(out["Fz"][-1])


def start(inst, parameters=None, axle_z=0.31):
    inst.enter_initialisation({**SMALL, **(parameters or {})})
    inst.set({"axle_z": axle_z, "speed": 8.0})


# ---- item 3: a bad parameter fails initialisation --------------------------------------------------------------
@pytest.mark.parametrize("parameters,needle", [({"k_bz": -5.0}, "k_bz"), ({"parameter_set": "no_such_set"},
                                                                          "no_such_set")])
def test_bad_parameter_fails_exit_initialisation_with_error(inst, parameters, needle):
    start(inst, parameters)
    assert raw(inst, "fmi2ExitInitializationMode") == ERROR
    assert any(s == ERROR and c == "logStatusError" and needle in m for s, c, m in inst.messages), inst.messages
    assert needle in inst.get(["error_message"])["error_message"]
    assert terminated(inst)
    # The error state: no step (fmi2Error, not a string of Discards with zero forces), reset recovers.
    assert raw(inst, "fmi2DoStep", 0.0, 1e-3, 1) == ERROR
    assert raw(inst, "fmi2Reset") == OK
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    assert raw(inst, "fmi2DoStep", 0.0, 1e-3, 1) == OK
    assert get_real(inst, "Fz") == pytest.approx(python_fz(1), rel=1e-9)     # as a fresh instance


# ---- issue 21, items 1-2: a bad input is the master's error; the way back is fmi2SetFMUstate or fmi2Reset ------------
def test_bad_input_is_an_error_and_set_fmu_state_is_the_way_back(inst):
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    assert raw(inst, "fmi2DoStep", 0.0, 1e-3, 1) == OK
    fz = get_real(inst, "Fz")
    saved = ctypes.c_void_p()
    assert raw(inst, "fmi2GetFMUstate", ctypes.byref(saved)) == OK
    inst.messages.clear()
    assert raw(inst, "fmi2SetReal", vrs(inst.var("axle_z").vr), 1, reals(float("nan"))) == OK
    assert raw(inst, "fmi2DoStep", 1e-3, 1e-3, 1) == ERROR
    assert terminated(inst)
    assert last_successful_time(inst) == pytest.approx(1e-3)
    assert get_real(inst, "Fz") == fz                                  # the outputs of the last good step
    assert [(s, c) for s, c, _ in inst.messages] == [(ERROR, "logStatusError")]
    assert "'axle_z' = nan" in inst.messages[-1][2]
    # fixing the input is not enough: the instance is in error, and says once why (a master that ignores
    # statuses is not flooded)
    assert raw(inst, "fmi2SetReal", vrs(inst.var("axle_z").vr), 1, reals(0.31)) == ERROR   # not settable in error
    assert raw(inst, "fmi2DoStep", 1e-3, 1e-3, 1) == ERROR
    assert "refused" in inst.messages[-1][2] and "'axle_z' = nan" in inst.messages[-1][2]
    count = len(inst.messages)
    assert raw(inst, "fmi2DoStep", 1e-3, 1e-3, 1) == ERROR
    assert len(inst.messages) == count
    # the state saved before the error: the step then goes on as in a clean run
    assert raw(inst, "fmi2SetFMUstate", saved) == OK
    assert not terminated(inst)
    assert raw(inst, "fmi2SetReal", vrs(inst.var("axle_z").vr), 1, reals(0.31)) == OK
    assert raw(inst, "fmi2DoStep", 1e-3, 1e-3, 1) == OK
    assert last_successful_time(inst) == pytest.approx(2e-3)
    assert get_real(inst, "Fz") == pytest.approx(python_fz(2), rel=1e-9)
    # and a second error is reported again (the refusal counter starts anew)
    inst.messages.clear()
    assert raw(inst, "fmi2DoStep", 2e-3, 2.0, 1) == ERROR
    assert "communication step size = 2.0 s" in inst.messages[-1][2]
    assert raw(inst, "fmi2DoStep", 2e-3, 1e-3, 1) == ERROR
    assert "refused" in inst.messages[-1][2] and "2.0 s" in inst.messages[-1][2]
    assert raw(inst, "fmi2FreeFMUstate", ctypes.byref(saved)) == OK
    assert raw(inst, "fmi2Reset") == OK


@pytest.mark.parametrize("label,point", [("forward jump", 0.5), ("backward step", 0.0), ("rounding-sized", None)])
def test_communication_point_must_continue_the_last_step(inst, label, point):
    """FMI 2.0: currentCommunicationPoint is the end of the last step (or the restored state's time)."""
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    for k in range(12):
        assert raw(inst, "fmi2DoStep", k * 1e-3, 1e-3, 1) == OK
    inst.messages.clear()
    if point is None:     # t_k + h against the master's k h: a few ulp apart, accepted
        t = 12 * 1e-3
        assert raw(inst, "fmi2DoStep", np.nextafter(t, 1.0), 1e-3, 1) == OK
        assert raw(inst, "fmi2DoStep", 13 * 1e-3, 1e-3, 1) == OK
        return
    assert raw(inst, "fmi2DoStep", point, 1e-3, 1) == ERROR
    message = inst.messages[-1][2]
    assert f"currentCommunicationPoint = {point!r} s" in message and "0.012" in message, message
    assert last_successful_time(inst) == pytest.approx(12e-3)


def test_communication_point_after_set_fmu_state_is_the_restored_time(inst):
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    assert raw(inst, "fmi2DoStep", 0.0, 1e-3, 1) == OK
    saved = ctypes.c_void_p()
    assert raw(inst, "fmi2GetFMUstate", ctypes.byref(saved)) == OK
    for k in range(1, 5):
        assert raw(inst, "fmi2DoStep", k * 1e-3, 1e-3, 1) == OK
    assert raw(inst, "fmi2SetFMUstate", saved) == OK
    assert raw(inst, "fmi2DoStep", 5e-3, 1e-3, 1) == ERROR        # the restored time is 1 ms
    assert raw(inst, "fmi2SetFMUstate", saved) == OK
    assert raw(inst, "fmi2DoStep", 1e-3, 1e-3, 1) == OK
    assert raw(inst, "fmi2FreeFMUstate", ctypes.byref(saved)) == OK


def test_failed_model_is_an_error_and_refuses_further_steps(inst, tire_fmu_path):
    """A model failure that is not an input error: fmi2Error with fmi2Terminated = true, then refused steps.

    The failure is put in through the documented state format (an instance state whose mode is 'failed').
    """
    import json

    from fmu_build.fmu_state import decode_state, encode_state

    with zipfile.ZipFile(tire_fmu_path) as zf:
        package = json.loads(zf.read("resources/fmu_runtime.json"))["package"]
    start(inst)
    inst.exit_initialisation()
    inst.step(1e-3)
    state = inst.get_state()
    snapshot = decode_state(inst.serialize_state(state), inst.md.guid, package)
    inst.free_state(state)
    snapshot["instance"]["mode"], snapshot["instance"]["failure"] = "failed", "a simulated model failure"
    failed = inst.deserialize_state(encode_state(snapshot, inst.md.guid, package))
    inst.set_state(failed)
    inst.free_state(failed)
    inst.messages.clear()
    assert raw(inst, "fmi2DoStep", 1e-3, 1e-3, 1) == ERROR
    assert "a simulated model failure" in inst.messages[-1][2]
    assert terminated(inst)
    assert raw(inst, "fmi2DoStep", 1e-3, 1e-3, 1) == ERROR  # refused, not logged again
    assert raw(inst, "fmi2Terminate") == OK


# ---- item 6: the calling sequence is enforced ------------------------------------------------------------------
def test_no_step_after_terminate(inst):
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    assert raw(inst, "fmi2DoStep", 0.0, 1e-3, 1) == OK
    fz = get_real(inst, "Fz")
    assert raw(inst, "fmi2Terminate") == OK
    inst.messages.clear()
    assert raw(inst, "fmi2DoStep", 1e-3, 1e-3, 1) == ERROR
    assert any("not allowed in state Terminated" in m for _, _, m in inst.messages)
    assert get_real(inst, "Fz") == fz and last_successful_time(inst) == pytest.approx(1e-3)
    assert raw(inst, "fmi2ExitInitializationMode") == ERROR
    assert raw(inst, "fmi2Reset") == OK  # and back to a usable instance
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    inst.state = "stepping"


def test_calling_sequence_errors(inst):
    assert raw(inst, "fmi2DoStep", 0.0, 1e-3, 1) == ERROR  # before initialisation
    assert raw(inst, "fmi2ExitInitializationMode") == ERROR  # not in initialisation mode
    assert raw(inst, "fmi2EnterInitializationMode") == OK
    assert raw(inst, "fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == ERROR  # only before initialisation
    assert raw(inst, "fmi2CancelStep") == ERROR
    inst.state = "initialization"


# ---- item 5: caller errors are fmi2Error, never fmi2Fatal, and change nothing --------------------------------------
def test_caller_errors_return_error_and_leave_the_instance_usable(inst):
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    inst.state = "stepping"
    fz_vr, axle_vr, set_vr = inst.var("Fz").vr, inst.var("axle_z").vr, inst.var("parameter_set").vr
    n_nodes_vr = inst.var("n_nodes").vr
    inst.messages.clear()
    cases = [
        ("fmi2SetReal", (vrs(99999), 1, reals(1.0)), "unknown value reference 99999"),
        ("fmi2GetReal", (vrs(99999), 1, reals(0.0)), "unknown value reference 99999"),
        ("fmi2SetReal", (vrs(fz_vr), 1, reals(1.0)), "'Fz'"),  # an output
        ("fmi2SetReal", (vrs(axle_vr, fz_vr), 2, reals(0.2, 1.0)), "cannot be set"),  # all or nothing
        ("fmi2SetInteger", (vrs(axle_vr), 1, (ctypes.c_int * 1)(3)), "of type Real, not Integer"),
        ("fmi2GetReal", (vrs(n_nodes_vr), 1, reals(0.0)), "of type Integer, not Real"),
        ("fmi2SetString", (vrs(axle_vr), 1, (ctypes.c_char_p * 1)(b"x")), "not String"),
        ("fmi2SetReal", (vrs(set_vr), 1, reals(1.0)), "of type String, not Real"),
        ("fmi2SetBoolean", (vrs(axle_vr), 1, (ctypes.c_int * 1)(1)), "not Boolean"),
    ]
    for name, args, needle in cases:
        assert raw(inst, name, *args) == ERROR, name
        assert needle in inst.messages[-1][2], (name, inst.messages[-1])
        assert inst.messages[-1][:2] == (ERROR, "logStatusError")
    garbage = b"\x80\x04K\x01." + bytes(100)
    state = ctypes.c_void_p()
    for data in (garbage, pickle.dumps({"x": 1}), b""):
        buf = (ctypes.c_char * max(len(data), 1)).from_buffer_copy(data or b"\0")
        assert raw(inst, "fmi2DeSerializeFMUstate", buf, len(data), ctypes.byref(state)) == ERROR
    assert "wrong magic bytes" in inst.messages[-1][2]
    assert get_real(inst, "loaded_radius") == pytest.approx(0.31)  # the failed set changed nothing
    # after all these errors the instance still works
    for k in range(4):
        assert raw(inst, "fmi2DoStep", k * 1e-3, 1e-3, 1) == OK
    assert get_real(inst, "Fz") == pytest.approx(python_fz(4), rel=1e-9)     # the errors changed nothing


# ---- item 7: fmi2Instantiate checks GUID and fmuType -----------------------------------------------------------
def _instantiate(inst, fmu_type: int, guid: bytes):
    """A second fmi2Instantiate through the loaded library; the handle or None."""
    fn = inst.fmu.dll.fmi2Instantiate
    fn.restype = ctypes.c_void_p
    resources = Path(inst._unzip_dir, "resources").as_uri().encode()
    return fn(b"probe", fmu_type, guid, resources, ctypes.byref(inst._callbacks), 0, 0)


def test_instantiate_checks_guid_and_fmu_type(inst):
    inst.messages.clear()
    assert _instantiate(inst, 1, b"{00000000-0000-5000-8000-000000000000}") is None
    assert "is not this FMU's" in inst.messages[-1][2] and inst.messages[-1][0] == ERROR
    assert _instantiate(inst, 0, inst.md.guid.encode()) is None  # fmi2ModelExchange
    assert "only FMI 2.0 Co-Simulation" in inst.messages[-1][2]
    handle = _instantiate(inst, 1, inst.md.guid.encode())
    assert handle
    inst.fmu.dll.fmi2FreeInstance(ctypes.c_void_p(handle))


# ---- item 10: log categories ----------------------------------------------------------------------------------
def test_log_categories_declared_and_used(inst, tire_fmu_path):
    with zipfile.ZipFile(tire_fmu_path) as zf:
        root = etree.fromstring(zf.read("modelDescription.xml"))
    declared = [c.get("name") for c in root.findall("LogCategories/Category")]
    assert declared == list(LOG_CATEGORIES)
    table = re.search(r"CATEGORIES\[\] = \{([^}]*)\}", NATIVE_SOURCE.read_text()).group(1)
    assert re.findall(r'"(\w+)"', table) == declared  # the native layer filters by the same table
    categories = (ctypes.c_char_p * 1)(b"logNoSuchThing")
    assert raw(inst, "fmi2SetDebugLogging", 1, 1, categories) == ERROR
    # only Discard messages on (none are sent): a Warning is not logged, an Error always is
    assert raw(inst, "fmi2SetDebugLogging", 0, 0, None) == OK
    assert raw(inst, "fmi2SetDebugLogging", 1, 1, (ctypes.c_char_p * 1)(b"logStatusDiscard")) == OK
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    inst.state = "stepping"
    inst.messages.clear()
    assert raw(inst, "fmi2SetReal", vrs(inst.var("k_u").vr), 1, reals(5e5)) == WARNING
    assert raw(inst, "fmi2SetReal", vrs(99999), 1, reals(1.0)) == ERROR
    assert raw(inst, "fmi2DoStep", 0.0, 0.0, 1) == ERROR  # step size 0
    assert [(s, c) for s, c, _ in inst.messages] == [(ERROR, "logStatusError"), (ERROR, "logStatusError")]
    # with the Warning category on, the Warning is logged too
    assert raw(inst, "fmi2Reset") == OK
    assert raw(inst, "fmi2SetDebugLogging", 1, 1, (ctypes.c_char_p * 1)(b"logStatusWarning")) == OK
    start(inst)
    assert raw(inst, "fmi2ExitInitializationMode") == OK
    inst.messages.clear()
    assert raw(inst, "fmi2SetReal", vrs(inst.var("k_u").vr), 1, reals(5e5)) == WARNING
    assert [(s, c) for s, c, _ in inst.messages] == [(WARNING, "logStatusWarning")]
    assert all(c in declared for _, c, _ in inst.messages)


def test_logging_off_still_reports_errors(tire_fmu_path):
    with FmuRunner(tire_fmu_path, "quiet", logging_on=False) as inst:
        start(inst, {"k_bz": -5.0})
        with pytest.raises(RunError) as err:
            inst.exit_initialisation()
        assert err.value.status == ERROR
        assert [s for s, _, _ in inst.messages] == [ERROR]


# ---- state format (item 8) -----------------------------------------------------------------------------------
def test_serialised_state_format_and_rejections(inst, tire_fmu_path):
    start(inst)
    inst.exit_initialisation()
    for k in range(3):
        inst.step(1e-3)
    state = inst.get_state()
    data = inst.serialize_state(state)
    assert data.startswith(b"TIRE-FMU-STATE\0\0") and int.from_bytes(data[16:20], "little") == 1
    assert inst.md.guid.encode() in data[:80] and b"pickle" not in data
    ok = inst.deserialize_state(data)
    inst.free_state(ok)
    inst.messages.clear()
    broken = {
        "truncated": data[:-10],
        "flipped payload byte": data[:-3] + bytes([data[-3] ^ 0xFF]) + data[-2:],
        "another build": data.replace(inst.md.guid.encode(), b"{11111111-1111-5111-8111-111111111111}"),
        "newer format": data[:16] + (2).to_bytes(4, "little") + data[20:],
    }
    expected = {"truncated": "truncated", "flipped payload byte": "checksum", "another build": "another FMU build",
                "newer format": "format version 2"}
    for label, blob in broken.items():
        with pytest.raises(RunError) as err:
            inst.deserialize_state(blob)
        assert err.value.status == ERROR and expected[label] in inst.messages[-1][2], (label, inst.messages[-1])
    inst.free_state(state)
    inst.step(1e-3)  # still usable


# ---- items 9 and 11: start values -----------------------------------------------------------------------------
def _all_start_values(md, **overrides):
    values = {v.name: v.start for v in md.modelVariables if v.causality in ("parameter", "input")}
    for name, v in list(values.items()):
        typ = next(x.type for x in md.modelVariables if x.name == name)
        values[name] = {"Real": float, "Integer": int, "String": str}[typ](v)
    values.update(overrides)
    return values


def test_writing_every_start_value_keeps_the_chosen_set(tire_fmu_path, tire_fmu_ga_path):
    """Item 9: a master writing every start value, then parameter_set = GA, gets exactly the GA tire."""
    n = 30
    inputs = {"axle_z": np.full(n, 0.31), "speed": np.full(n, 8.0)}
    ga = "thesis_205_55R16_ga"
    with FmuRunner(tire_fmu_path, "all_starts") as inst:
        params = _all_start_values(inst.md, **SMALL, parameter_set=ga)
        params.pop("axle_z"), params.pop("speed")
        a = inst.run(inputs, 1e-3, params, ["Fz"])["Fz"]
    with FmuRunner(tire_fmu_ga_path, "ga_build") as inst:
        assert inst.var("parameter_set").start == ga
        params = _all_start_values(inst.md, **SMALL)
        params.pop("axle_z"), params.pop("speed")
        b = inst.run(inputs, 1e-3, params, ["Fz"])["Fz"]
    c = PythonRunner().run(inputs, 1e-3, {**SMALL, "parameter_set": ga}, ["Fz"])["Fz"]
    d = PythonRunner().run(inputs, 1e-3, SMALL, ["Fz"])["Fz"]
    assert np.array_equal(a, c) and np.array_equal(b, c)
    assert not np.array_equal(c, d)  # the sets differ, so the test is not vacuous


def test_per_set_build_start_values(tire_fmu_ga_path):
    from tire_fmu.parameters import load_parameter_set

    ga = load_parameter_set("thesis_205_55R16_ga")
    with FmuRunner(tire_fmu_ga_path, "ga_starts") as inst:
        for name in ("k_u", "k_bz", "EI", "m_b"):
            assert float(inst.var(name).start) == getattr(ga, name), name
        assert float(inst.var("axle_z").start) > ga.R + ga.h0


def test_default_axle_height_means_no_load(inst):
    """Item 11: a master that never sets axle_z gets an unloaded tire."""
    inst.enter_initialisation(SMALL)
    inst.exit_initialisation()
    for _ in range(20):
        inst.step(1e-3)
    out = inst.get(["Fz", "contact_length"])
    assert abs(out["Fz"]) < 1e-6 and out["contact_length"] == 0.0
