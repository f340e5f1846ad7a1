"""What a user sees in each master when the tire FMU meets a bad input or a bad parameter (issue 21, item 1).

The status contract (``fmu_build/README.md``, "Status contract" and "Masters") was designed from what the
masters do with a status:

- fmpy's ``simulate_fmu`` retries a step for ever on fmi2Discard while fmi2Terminated is false: a bad input is
  therefore fmi2Error, on which it raises;
- fmpy's ``FMU2Slave`` raises on fmi2Error; fmi2SetFMUstate with a state saved before is the way back;
- libcosim stops on a failed step (``simulate_until`` returns False) and aborts the process when
  fmi2ExitInitializationMode returns fmi2Error (any FMU: libcosim's behaviour);
- ecospy and its Ecos command line ignore statuses and show FMU log messages at debug level only: the FMU
  writes the cause to stderr once when a step is requested after fmi2Error, and when fmi2Instantiate returns
  NULL (on which the Ecos command line crashes).

Every master runs in a subprocess (a crash or a hang shows as a return code or a timeout, never in the test
run), and each test asserts what the user of that master sees: the exception or return value, the message
naming the variable and the value, and the outputs.
"""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

from waits import HANG_TIMEOUT_S

SMALL = {"n_nodes": 120, "n_modes": 20}


def run_python(code: str, *args: str, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code), *args], capture_output=True, text=True,
                          timeout=HANG_TIMEOUT_S, env=env)


def result(proc) -> dict:
    lines = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")]
    assert lines, f"exit code {proc.returncode}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return json.loads(lines[-1][len("RESULT "):])


# ---- fmpy simulate_fmu: no endless retry; the exception, and the FMU's message from fmpy's default logger -------
SIMULATE_NAN = """
import json, sys, time
import numpy as np
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
t = np.arange(0.0, 0.03, 1e-3)
signal = np.zeros(t.size, dtype=[("time", float), ("axle_z", float)])
signal["time"], signal["axle_z"] = t, np.where(t >= 0.01 - 1e-12, np.nan, 0.31)
t0 = time.perf_counter()
try:
    simulate_fmu(sys.argv[1], stop_time=0.03, step_size=1e-3, input=signal, output=["Fz"],
                 start_values={"n_nodes": 120, "n_modes": 20, "speed": 8.0})
    outcome = "returned"
except FMICallException as exc:
    outcome = f"{type(exc).__name__}: {exc}"
print("RESULT " + json.dumps({"outcome": outcome, "elapsed_s": time.perf_counter() - t0}))
"""


def test_simulate_fmu_raises_on_a_nan_input_and_shows_the_message(tire_fmu_path):
    proc = run_python(SIMULATE_NAN, str(tire_fmu_path))
    res = result(proc)
    assert res["outcome"] == "FMICallException: fmi2DoStep failed with status 3 (error).", res
    # fmpy's default logger prints the FMU's fmi2Error messages (loggingOn is false: errors are always sent)
    assert "[ERROR] doStep at t=0.01 s: input 'axle_z' = nan m is not finite" in proc.stdout, proc.stdout
    # the whole call (extraction, instantiation, initialisation and 10 good steps) ends, not retries for ever
    assert res["elapsed_s"] < HANG_TIMEOUT_S


SIMULATE_NAN_QC = """
import json, sys, time
import numpy as np
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
t = np.arange(0.0, 0.03, 1e-3)
signal = np.zeros(t.size, dtype=[("time", float), ("Fz", float)])
signal["time"], signal["Fz"] = t, np.where(t >= 0.01 - 1e-12, np.nan, 3800.0)
t0 = time.perf_counter()
try:
    simulate_fmu(sys.argv[1], stop_time=0.03, step_size=1e-3, input=signal)
    outcome = "returned"
except FMICallException as exc:
    outcome = f"{type(exc).__name__}: {exc}"
print("RESULT " + json.dumps({"outcome": outcome, "elapsed_s": time.perf_counter() - t0}))
"""


def test_simulate_fmu_raises_on_a_nan_quarter_car_input_and_exits_cleanly(quarter_car_fmu_path):
    """QuarterCar has the tire's contract (it runs on the same native layer): pythonfmu's binary returned a
    truncated result silently here, and the process then aborted at exit ("corrupted double-linked list")."""
    proc = run_python(SIMULATE_NAN_QC, str(quarter_car_fmu_path))
    res = result(proc)
    assert res["outcome"] == "FMICallException: fmi2DoStep failed with status 3 (error).", res
    assert "[ERROR] doStep at t=0.01 s: input 'Fz' = nan N is not finite" in proc.stdout, proc.stdout
    assert proc.returncode == 0, proc.stderr[-3000:]                     # no heap corruption at exit


# ---- fmpy FMU2Slave: the exception, fmi2Terminated, and fmi2SetFMUstate as the way back --------------------------
FMU2SLAVE_NAN = """
import json, shutil, sys
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Terminated
fmu = sys.argv[1]
md = read_model_description(fmu)
vr = {v.name: v.valueReference for v in md.modelVariables}
messages = []
def logger(env, name, status, category, message):
    messages.append(message.decode())
folder = extract(fmu)
slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="tire")
slave.instantiate(loggingOn=False, callbacks=None)
slave.fmi2CallbackLogger = None
slave.setInteger([vr["n_nodes"], vr["n_modes"]], [120, 20])
slave.setupExperiment(startTime=0.0)
slave.enterInitializationMode()
slave.setReal([vr["axle_z"], vr["speed"]], [0.31, 8.0])
slave.exitInitializationMode()
t = 0.0
for k in range(10):
    slave.doStep(t, 1e-3); t += 1e-3
fz = slave.getReal([vr["Fz"]])[0]
saved = slave.getFMUstate()
slave.setReal([vr["axle_z"]], [float("nan")])
try:
    slave.doStep(t, 1e-3)
    status = 0
except FMICallException as exc:
    status = int(exc.status)
held = slave.getReal([vr["Fz"]])[0]
terminated = bool(slave.getBooleanStatus(fmi2Terminated))
message = slave.getString([vr["error_message"]])[0].decode()
slave.setFMUstate(saved)
slave.freeFMUstate(saved)
slave.setReal([vr["axle_z"]], [0.31])
slave.doStep(t, 1e-3)
after = slave.getReal([vr["Fz"]])[0]
slave.terminate(); slave.freeInstance(); shutil.rmtree(folder, ignore_errors=True)
print("RESULT " + json.dumps({"status": status, "fz": fz, "held": held, "terminated": terminated,
                              "message": message, "after": after}))
"""


def test_fmu2slave_raises_and_set_fmu_state_goes_on(tire_fmu_path):
    proc = run_python(FMU2SLAVE_NAN, str(tire_fmu_path))
    res = result(proc)
    assert res["status"] == 3 and res["terminated"] is True
    assert res["held"] == res["fz"]                              # outputs of the last good step
    assert "input 'axle_z' = nan m is not finite" in res["message"]
    assert "[ERROR] doStep at t=0.01" in proc.stdout            # fmpy's default logger
    assert abs(res["after"] - res["fz"]) < 1e-6 * res["fz"]      # the restored run goes on at the same load


# ---- libcosim: the step fails, the message is in libcosim's log; a bad parameter aborts libcosim ------------------
LIBCOSIM = """
import json, sys
from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave
fmu, case = sys.argv[1], sys.argv[2]
log_output_level(CosimLogLevel.WARNING)
vr = {v.name: v.valueReference for v in read_model_description(fmu).modelVariables}
ex = CosimExecution.from_step_size(step_size=1_000_000)
observer = CosimObserver.create_last_value()
ex.add_observer(observer)
override = CosimManipulator.create_override()
ex.add_manipulator(override)
s = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="tire"))
ex.integer_initial_value(s, vr["n_nodes"], 120)
ex.integer_initial_value(s, vr["n_modes"], 20)
ex.real_initial_value(s, vr["axle_z"], 0.31)
ex.real_initial_value(s, vr["speed"], 8.0)
if case == "bad_parameter":
    ex.real_initial_value(s, vr["k_bz"], -5.0)
first = ex.simulate_until(target_time=10_000_000)
fz = observer.last_real_values(s, [vr["Fz"]])[0]
override.slave_real_values(s, [vr["axle_z"]], [float("nan")])
second = ex.simulate_until(target_time=20_000_000)
print("RESULT " + json.dumps({"first": first, "second": second, "fz": fz,
                              "held": observer.last_real_values(s, [vr["Fz"]])[0],
                              "time_ns": ex.status().current_time}), flush=True)
"""


def test_libcosim_stops_on_a_nan_input_with_the_message(tire_fmu_path):
    pytest.importorskip("libcosimpy")
    proc = run_python(LIBCOSIM, str(tire_fmu_path), "nan")
    res = result(proc)
    assert res["first"] is True and res["second"] is False       # simulate_until reports the failed step
    assert res["time_ns"] == 10_000_000 and res["held"] == res["fz"]
    out = proc.stdout + proc.stderr
    assert "[FMI status=error, category=logStatusError] doStep at t=0.01 s: input 'axle_z' = nan" in out, out


def test_libcosim_bad_parameter_shows_the_message_before_libcosim_aborts(tire_fmu_path):
    """libcosim calls std::terminate when fmi2ExitInitializationMode returns fmi2Error (any FMU does this: see
    fmu_build/README.md, Masters; ``tire-fmu validate --parameters`` checks a set before such a run).  If this
    libcosim ever returns instead, the Masters table must be updated: hence the return-code assertion."""
    pytest.importorskip("libcosimpy")
    proc = run_python(LIBCOSIM, str(tire_fmu_path), "bad_parameter")
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "RESULT" not in proc.stdout, out
    assert "initialisation failed" in out and "parameter 'k_bz' = -5.0 N/m is outside the allowed range" in out, out


# ---- ecospy and the Ecos command line: statuses ignored; the cause on stderr ----------------------------------------
ECOSPY = """
import json, sys
from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
fmu, case = sys.argv[1], sys.argv[2]
EcosLib.set_log_level("info")      # ecos shows FMU log messages at debug level only
with EcosSimulationStructure() as ss:
    ss.add_model("tire", fmu)
    params = {"tire::axle_z": 0.31, "tire::speed": 8.0, "tire::n_nodes": 120, "tire::n_modes": 20}
    if case == "bad_parameter":
        params["tire::parameter_set"] = "no_such_set"
    ss.add_parameter_set("init", params)
    with EcosSimulation(structure=ss, step_size=1e-3) as sim:
        init = sim.init(parameter_set="init")
        fz = []
        for k in range(20):
            if case == "nan" and k == 10:
                sim.set_real("tire::axle_z", float("nan"))
            sim.step()
            fz.append(sim.get_real("tire::Fz"))
        message = sim.get_string("tire::error_message")
        sim.terminate()
print("RESULT " + json.dumps({"init": init, "fz": fz, "message": message}), flush=True)
"""


def _ecospy():
    """ecospy is a test dependency (``.ci/run`` installs its libtbb12): a failed import fails, it is not skipped."""
    import ecospy  # noqa: F401


def test_ecospy_nan_input_the_cause_goes_to_stderr_once_and_outputs_are_held(tire_fmu_path):
    _ecospy()
    proc = run_python(ECOSPY, str(tire_fmu_path), "nan")
    res = result(proc)
    assert res["init"] is True
    assert res["fz"][10:] == [res["fz"][9]] * 10                 # held at the last valid value, never garbage
    assert "input 'axle_z' = nan m is not finite" in res["message"]
    lines = [x for x in proc.stderr.splitlines() if "after fmi2Error (the master ignored the status" in x]
    assert len(lines) == 1 and "input 'axle_z' = nan m is not finite" in lines[0], proc.stderr


def test_ecospy_bad_parameter_the_cause_goes_to_stderr(tire_fmu_path):
    _ecospy()
    proc = run_python(ECOSPY, str(tire_fmu_path), "bad_parameter")
    res = result(proc)
    assert res["init"] is True and res["fz"] == [0.0] * 20        # ecospy ignores fmi2ExitInitializationMode's Error
    assert "parameter 'parameter_set' = 'no_such_set'" in proc.stderr, proc.stderr
    assert "no_such_set" in res["message"]


def _unusable_copy(fmu: Path, folder: Path) -> Path:
    """A copy of the FMU whose runtime requirements cannot be met, so that fmi2Instantiate returns NULL."""
    out = folder / "TireRing.fmu"
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "resources/fmu_runtime.json":
                config = json.loads(data)
                config["requires"] = [*config["requires"], "no_such_pkg_xyz>=1.0"]
                data = json.dumps(config).encode()
            dst.writestr(item, data)
    return out


def test_ecos_command_line_null_instance_prints_the_reason(tire_fmu_path, tmp_path):
    """The Ecos command line (C++, no Python) dereferences a NULL instance; the FMU's reason is on stderr first."""
    _ecospy()
    import ecospy

    binary = Path(ecospy.__file__).parent / "binaries" / "ecos"
    if not binary.is_file():
        pytest.skip("this ecospy has no ecos command-line binary")
    exe = tmp_path / "ecos"
    shutil.copy(binary, exe)                  # the wheel ships it without the executable bit
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    fmu = _unusable_copy(tire_fmu_path, tmp_path)
    env = dict(os.environ)
    proc = subprocess.run([str(exe), "simulate", "--path", str(fmu), "--stepSize", "1e-3", "--stopTime", "0.01",
                           "--noCsv"], capture_output=True, text=True, timeout=HANG_TIMEOUT_S, env=env, cwd=tmp_path)
    line = next((x for x in proc.stderr.splitlines() if x.endswith("(fmi2Instantiate returns NULL)")), "")
    assert "fmi2Instantiate: TireRing needs the Python packages" in line, proc.stderr
    assert "no_such_pkg_xyz (ModuleNotFoundError" in line and "pip install" in line
