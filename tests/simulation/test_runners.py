"""Runners: run semantics, FMU and Python runners agree, instance reuse, statics, a generic master."""

from __future__ import annotations

import numpy as np
import pytest

from tire_fmu.simulation.fmu_cache import ensure_fmu, shared_runner
from tire_fmu.simulation.python_runner import PythonRunner
from tire_fmu.simulation.runner import RunError


def run_fmu(inputs, dt, parameters, outputs, fmu, include_initial=False):
    return shared_runner(fmu).run(inputs, dt, parameters, outputs, include_initial=include_initial)


def run_python(inputs, dt, parameters, outputs, include_initial=False):
    return PythonRunner().run(inputs, dt, parameters, outputs, include_initial=include_initial)

OUTPUTS = ["Fx", "Fz", "My", "omega", "contact_length", "loaded_radius", "belt_x", "belt_z"]
SMALL = {"n_nodes": 120, "n_modes": 20}


def cleat_inputs(n=300, dt=1e-3, speed=30 / 3.6):
    t = np.arange(n) * dt
    return {"axle_x": np.zeros(n), "axle_z": 0.31 + 0.001 * np.sin(2 * np.pi * 20 * t),
            "speed": np.full(n, speed), "road_height": np.zeros(n), "drive_torque": np.full(n, 5.0)}


def test_fmu_agrees_with_python_model(tire_fmu_path):
    params = {**SMALL, "road_profile": "rectangular_cleat:height=0.01,width=0.02,position=1.0"}
    a = run_fmu(cleat_inputs(), 1e-3, params, OUTPUTS, fmu=tire_fmu_path)
    b = run_python(cleat_inputs(), 1e-3, params, OUTPUTS)
    for name in OUTPUTS:
        assert a[name].shape == (300,)
        np.testing.assert_allclose(a[name], b[name], rtol=1e-9, atol=1e-9 * np.max(np.abs(b[name])), err_msg=name)
    assert np.ptp(a["Fz"]) > 100.0  # the cleat was hit: the comparison is not trivial


def test_reuse_and_reset_give_identical_runs(tire_fmu_path):
    inst = shared_runner(tire_fmu_path)
    a = run_fmu(cleat_inputs(50), 1e-3, SMALL, OUTPUTS, fmu=tire_fmu_path)
    b = run_fmu(cleat_inputs(50), 1e-3, {**SMALL, "parameter_set": "thesis_205_55R16_ga"}, OUTPUTS,
                fmu=tire_fmu_path)
    c = run_fmu(cleat_inputs(50), 1e-3, SMALL, OUTPUTS, fmu=tire_fmu_path)
    assert shared_runner(tire_fmu_path) is inst
    assert all(np.array_equal(a[k], c[k]) for k in OUTPUTS)
    assert not np.array_equal(a["Fz"], b["Fz"])  # parameters reach the model; reset forgets them


def test_include_initial_and_missing_inputs(tire_fmu_path):
    res = run_fmu({"axle_z": np.full(5, 0.31)}, 1e-3, SMALL, ["Fz", "omega"], fmu=tire_fmu_path,
                  include_initial=True)
    ref = run_python({"axle_z": np.full(5, 0.31)}, 1e-3, SMALL, ["Fz", "omega"], include_initial=True)
    assert res["Fz"].shape == (6,)
    assert np.array_equal(res["Fz"], ref["Fz"]) and np.array_equal(res["omega"], ref["omega"])
    assert res["omega"][0] > 0  # speed kept its start value (8.33 m/s)


def test_bad_input_raises_with_message(tire_fmu_path):
    inputs = cleat_inputs(10)
    inputs["axle_z"][6] = np.nan
    with pytest.raises(RunError) as err:
        run_fmu(inputs, 1e-3, SMALL, ["Fz"], fmu=tire_fmu_path)
    assert err.value.status == 3 and err.value.time == pytest.approx(6e-3)
    assert "axle_z" in str(err.value) and "nan" in str(err.value)
    # the cached instance survives an Error (the next run resets it)
    assert run_fmu(cleat_inputs(3), 1e-3, SMALL, ["Fz"], fmu=tire_fmu_path)["Fz"].shape == (3,)


def test_bad_signal_shapes(tire_fmu_path):
    with pytest.raises(ValueError):
        run_fmu({"axle_z": np.zeros(3), "speed": np.zeros(4)}, 1e-3, SMALL, ["Fz"], fmu=tire_fmu_path)
    with pytest.raises(ValueError):
        run_fmu({"Fz": np.zeros(3)}, 1e-3, SMALL, ["Fz"], fmu=tire_fmu_path)  # an output, not an input


def test_ensure_fmu_caches(tmp_path):
    first = ensure_fmu()
    stamp = first.stat().st_mtime_ns
    assert ensure_fmu() == first and first.stat().st_mtime_ns == stamp  # no rebuild for unchanged sources
    built = ensure_fmu("QuarterCar", directory=tmp_path)
    assert built.is_file() and ensure_fmu("QuarterCar", directory=tmp_path) == built


def test_fmu_runner_statics_and_simulate_match_python(tire_fmu_path):
    fmu, py = shared_runner(tire_fmu_path), PythonRunner()
    z = fmu.axle_height_for_load(SMALL, 2471.0, 8.0)
    assert z == pytest.approx(py.axle_height_for_load(SMALL, 2471.0, 8.0), abs=1e-12)
    assert fmu.static(SMALL, z, 8.0)["Fz"] == pytest.approx(2471.0, rel=1e-9)
    sig = {"axle_z": np.full(20, z), "speed": 8.0}
    a, b = fmu.simulate(SMALL, sig, 1e-3), PythonRunner().simulate(SMALL, sig, 1e-3)
    assert a["Fz"].shape == (21,) and np.array_equal(a["time"], b["time"])
    np.testing.assert_allclose(a["Fz"], b["Fz"], rtol=1e-9)
    with pytest.raises(ValueError, match="axle_z"):
        fmu.static(SMALL, 0.05, 8.0)  # deep penetration


def test_generic_master_fmpy_simulate_fmu(tire_fmu_path):
    """A generic FMI 2.0 master (fmpy.simulate_fmu, model description validated) runs the FMU unchanged."""
    from fmpy import simulate_fmu

    res = simulate_fmu(str(tire_fmu_path), stop_time=0.02, output_interval=1e-3, validate=True,
                       start_values={"n_nodes": 120, "n_modes": 20, "axle_z": 0.31, "speed": 8.0},
                       output=["Fz", "omega"])
    ref = run_python({"axle_z": np.full(20, 0.31), "speed": np.full(20, 8.0)}, 1e-3, SMALL, ["Fz", "omega"],
                     include_initial=True)
    assert len(res) == 21
    np.testing.assert_allclose(res["Fz"], ref["Fz"], rtol=1e-9)
    np.testing.assert_allclose(res["omega"], ref["omega"], rtol=1e-9)


def test_c_function_returns_the_status_and_check_raises_with_the_message(tire_fmu_path):
    """FmuRunner.c_function, the project master's hot-loop call (issue 23): the FMU's C function on ctypes
    arguments returns the fmi2Status and reads the same value as fmpy's getReal; check() turns a status worse than
    Warning into the RunError FmuRunner._call raises (status, time, the FMU's message: a NaN axle_z refused at the
    step); with an fmi_call_logger the call goes through fmpy's wrapper, so it is logged, and still returns the
    status instead of raising."""
    import ctypes

    from tire_fmu.simulation.fmu_runner import FmuRunner

    for logged in (False, True):
        calls: list[str] = []
        r = FmuRunner(tire_fmu_path, "c_function", fmi_call_logger=calls.append if logged else None)
        try:
            r.enter_initialisation(SMALL)
            r.set({"axle_z": 0.31, "speed": 8.0})
            r.exit_initialisation()
            comp, one = ctypes.c_void_p(r.fmu.component), ctypes.c_size_t(1)
            value = (ctypes.c_double * 1)()
            assert r.c_function("fmi2GetReal")(comp, (ctypes.c_uint * 1)(r.var("Fz").vr), one, value) == 0
            assert value[0] == r.get(["Fz"])["Fz"] and value[0] > 0
            nan = (ctypes.c_double * 1)(float("nan"))
            assert r.c_function("fmi2SetReal")(comp, (ctypes.c_uint * 1)(r.var("axle_z").vr), one, nan) == 0
            status = r.c_function("fmi2DoStep")(comp, ctypes.c_double(0.0), ctypes.c_double(1e-3), ctypes.c_int(1))
            assert status == 3
            r.check("fmi2DoStep", 1, 0.0)                      # Warning: no error
            with pytest.raises(RunError) as err:
                r.check("fmi2DoStep", status, 0.0)
            assert err.value.status == 3 and err.value.time == 0.0 and not r.fatal
            assert "axle_z" in str(err.value) and "nan" in str(err.value)
            assert any("fmi2DoStep" in line for line in calls) == logged
        finally:
            r.close()
