"""TireRing.fmu as a drop-in block, tried the way a vehicle engineer would: fresh processes and independent masters.

- fmpy's ``simulate_fmu`` three times in one process (each call extracts to a new folder and deletes it);
- libcosimpy (OSP libcosim C++): two executions in one process, two instances in one execution, Fz equal to
  fmpy's;
- two different builds in one process, each giving its own answer;
- a process that loads, steps, terminates and frees exits with code 0, 20 times out of 20;
- a host Python without scipy gets one clear message naming the package, the interpreter and the fix.

Every master runs in a subprocess, so that a crash shows as a return code instead of killing the test run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from tire_fmu.simulation.fmu_runner import FmuRunner
from waits import HANG_TIMEOUT_S

SMALL = {"n_nodes": 120, "n_modes": 20}


def run_python(code: str, *args: str, python: str = sys.executable, env=None):
    """Run ``code`` in a fresh interpreter and wait for it to exit (a hang guard only); the CompletedProcess."""
    return subprocess.run([python, "-c", textwrap.dedent(code), *args], capture_output=True, text=True,
                          timeout=HANG_TIMEOUT_S, env=env)


def result_line(proc) -> dict:
    assert proc.returncode == 0, f"exit code {proc.returncode}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    line = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")][-1]
    return json.loads(line[len("RESULT "):])


def fmpy_fz(fmu: Path, axle_z: float = 0.31, n: int = 20) -> float:
    with FmuRunner(fmu, "reference") as inst:
        out = inst.run({"axle_z": np.full(n, axle_z), "speed": np.full(n, 8.0)}, 1e-3, SMALL, ["Fz"])
    return float(out["Fz"][-1])


SIMULATE_3X = """
import json, sys
from fmpy import simulate_fmu
fz = []
for k in range(3):
    res = simulate_fmu(sys.argv[1], stop_time=0.02, output_interval=1e-3, output=["Fz"],
                       start_values={"n_nodes": 120, "n_modes": 20, "axle_z": 0.31, "speed": 8.0})
    fz.append(float(res["Fz"][-1]))
print("RESULT " + json.dumps(fz))
"""


def python_fz(n: int, axle_z: float = 0.31, speed: float = 8.0, parameters=SMALL) -> float:
    """Fz [N] of the Python backend after n communication steps of 1 ms at a fixed axle height and speed."""
    from tire_fmu.simulation.python_runner import PythonRunner

    out = PythonRunner().run({"axle_z": np.full(n, axle_z), "speed": np.full(n, speed)}, 1e-3, dict(parameters),
                             ["Fz"])
    return float(out["Fz"][-1])


def test_fmpy_simulate_fmu_three_times_in_one_process(tire_fmu_path):
    fz = result_line(run_python(SIMULATE_3X, str(tire_fmu_path)))
    # 20 steps of 1 ms (output_interval), the Python backend's value (the two agree to rounding)
    assert len(fz) == 3 and fz[0] == fz[1] == fz[2] and fz[0] == pytest.approx(python_fz(20), rel=1e-9)


LIBCOSIM = """
import json, sys
from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

fmu = sys.argv[1]
log_output_level(CosimLogLevel.WARNING)
vr = {v.name: v.valueReference for v in read_model_description(fmu).modelVariables}

def execution(axle_heights):
    ex = CosimExecution.from_step_size(step_size=1_000_000)  # 1 ms, in ns
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    slaves = []
    for k, z in enumerate(axle_heights):
        s = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name=f"tire{k}"))
        ex.integer_initial_value(s, vr["n_nodes"], 120)
        ex.integer_initial_value(s, vr["n_modes"], 20)
        ex.real_initial_value(s, vr["axle_z"], z)
        ex.real_initial_value(s, vr["speed"], 8.0)
        slaves.append(s)
    assert ex.simulate_until(target_time=20_000_000)
    return [observer.last_real_values(s, [vr["Fz"]])[0] for s in slaves]

first = execution([0.31])
second = execution([0.31, 0.305])  # a second execution in the same process, with two instances
print("RESULT " + json.dumps({"first": first, "second": second}))
"""


def test_libcosimpy_two_executions_two_instances_equal_fmpy(tire_fmu_path):
    pytest.importorskip("libcosimpy")
    res = result_line(run_python(LIBCOSIM, str(tire_fmu_path)))
    ref, ref_low = fmpy_fz(tire_fmu_path, 0.31), fmpy_fz(tire_fmu_path, 0.305)
    assert res["first"][0] == pytest.approx(ref, rel=1e-12)
    assert res["second"][0] == res["first"][0]
    assert res["second"][1] == pytest.approx(ref_low, rel=1e-12) and res["second"][1] > res["second"][0]


TWO_BUILDS = """
import json, sys
import numpy as np
from tire_fmu.simulation.fmu_runner import FmuRunner

def fz(path):
    with FmuRunner(path, "x") as inst:
        return float(inst.run({"axle_z": np.full(10, 0.31), "speed": np.full(10, 8.0)}, 1e-3,
                              {"n_nodes": 120, "n_modes": 20}, ["Fz"])["Fz"][-1])

a, b = sys.argv[1], sys.argv[2]
print("RESULT " + json.dumps([fz(a), fz(b), fz(a), fz(b)]))
"""


@pytest.fixture(scope="module")
def stiffer_build(tmp_path_factory):
    """A different build: the default set's vertical sidewall stiffness k_bz doubled in the embedded data."""
    import re

    import fmu_build.build as build
    from tire_fmu.parameters import load_parameter_set
    from tire_fmu.simulation.validate import probe_state_capabilities

    tmp = tmp_path_factory.mktemp("stiffer")
    original = build._embedded_files
    k_bz = 2 * load_parameter_set().k_bz

    def patched(model):
        files = []
        for arc, path in original(model):
            if arc.endswith("data/thesis_205_55R16_identified.toml"):
                text, n = re.subn(r"^(k_bz\s*=\s*\{\s*value\s*=\s*)[^,]+", rf"\g<1>{k_bz!r}", path.read_text(),
                                  flags=re.M)
                assert n == 1, "k_bz not found in the set's TOML"
                path = tmp / "identified.toml"
                path.write_text(text)
            files.append((arc, path))
        return files

    with pytest.MonkeyPatch.context() as mp:  # only for this build: the cached default build stays as it is
        mp.setattr(build, "_embedded_files", patched)
        path = build.build_fmu(tmp / "out", probe=probe_state_capabilities, quiet=True)
    return path, k_bz


def test_two_different_builds_in_one_process_each_give_their_own_answer(tire_fmu_path, stiffer_build):
    from tire_fmu.simulation.python_runner import PythonRunner

    other, k_bz = stiffer_build
    packages = []
    for path in (tire_fmu_path, other):
        with zipfile.ZipFile(path) as zf:
            packages.append(json.loads(zf.read("resources/fmu_runtime.json"))["package"])
    assert packages[0] != packages[1]  # different code, different module names
    a, b, a2, b2 = result_line(run_python(TWO_BUILDS, str(tire_fmu_path), str(other)))
    inputs = {"axle_z": np.full(10, 0.31), "speed": np.full(10, 8.0)}
    want_a = PythonRunner().run(inputs, 1e-3, SMALL, ["Fz"])["Fz"][-1]
    want_b = PythonRunner().run(inputs, 1e-3, {**SMALL, "k_bz": k_bz}, ["Fz"])["Fz"][-1]
    assert (a, a2) == (want_a, want_a) and (b, b2) == (want_b, want_b) and a != b


CLEAN_EXIT = """
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
import shutil, sys
path = sys.argv[1]
md = read_model_description(path)
d = extract(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
fmu.instantiate()
fmu.setInteger([vr["n_nodes"], vr["n_modes"]], [120, 20])
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.setReal([vr["axle_z"], vr["speed"]], [0.31, 8.0])
fmu.exitInitializationMode()
for k in range(5):
    fmu.doStep(k * 1e-3, 1e-3)
assert fmu.getReal([vr["Fz"]])[0] > 1000.0
fmu.terminate()
fmu.freeInstance()
shutil.rmtree(d, ignore_errors=True)
print("done")
"""


@pytest.mark.slow
def test_load_step_terminate_free_exits_cleanly_20_of_20(tire_fmu_path):
    def once(_):
        proc = run_python(CLEAN_EXIT, str(tire_fmu_path))
        return proc.returncode, proc.stdout.strip().splitlines()[-1:] , proc.stderr[-500:]

    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(once, range(20)))
    codes = [r[0] for r in results]
    print(f"clean exits: {codes.count(0)}/20")
    assert codes == [0] * 20, [r for r in results if r[0] != 0][:2]
    assert all(r[1] == ["done"] for r in results)


def _env_without_scipy(tmp_path: Path) -> tuple[str, dict]:
    """A fresh virtual environment that sees this one's packages except scipy (fmpy, numpy, ... only)."""
    import site
    import sysconfig

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=HANG_TIMEOUT_S)
    python = venv / "bin" / "python"
    view = tmp_path / "site"
    view.mkdir()
    source = Path(sysconfig.get_paths()["purelib"])
    for entry in source.iterdir():
        name = entry.name.lower()
        if name.startswith("scipy") or name.endswith(".pth") or name.startswith(("tire_fmu", "__editable__")):
            continue
        (view / entry.name).symlink_to(entry)
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    Path(purelib, "only_fmpy.pth").write_text(str(view) + "\n")
    del site
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    return str(python), env


NO_SCIPY = """
import sys
from fmpy import simulate_fmu
messages = []
def logger(*args):
    messages.append(args)
try:
    import scipy  # noqa: F401
    print("scipy is importable"); sys.exit(3)
except ImportError:
    pass
try:
    simulate_fmu(sys.argv[1], stop_time=0.01, start_values={"n_nodes": 120, "n_modes": 20})
    sys.exit(4)
except Exception as exc:
    print("raised:", exc)
"""


def test_host_without_scipy_gets_a_clear_message(tmp_path, tire_fmu_path):
    python, env = _env_without_scipy(tmp_path)
    proc = run_python(NO_SCIPY, str(tire_fmu_path), python=python, env=env)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "Failed to instantiate model" in out  # fmpy's own words ...
    # ... now preceded by the FMU's message (fmpy prints FMU log messages of level Error by default)
    assert "needs the Python packages numpy>=1.24, scipy>=1.10, numba>=0.60" in out, out
    assert "scipy (ModuleNotFoundError: No module named 'scipy')" in out
    assert python in out and "-m pip install" in out


def test_bootstrap_names_each_missing_package():
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "fmu_build" / "native"))
    try:
        import fmu_bootstrap
    finally:
        sys.path.pop(0)
    problems = fmu_bootstrap._missing_requirements(["numpy>=1.0", "no_such_pkg_xyz>=1.0", "numpy>=999"])
    assert len(problems) == 2 and "no_such_pkg_xyz" in problems[0] and "too old" in problems[1]
    text = fmu_bootstrap._requirements_message("TireRing", ["no_such_pkg_xyz>=1.0"], problems[:1])
    assert sys.prefix in text and "pip install" in text


def _readme_examples() -> list[str]:
    import re

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    section = text.split("## Use the FMU", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


@pytest.mark.parametrize("index", [0, 1, 2], ids=["fmpy", "libcosimpy", "initialisation_mode_search"])
def test_readme_use_the_fmu_examples_run_from_any_folder(index, tire_fmu_path, tmp_path):
    """README's examples as written, run in an empty folder (issue 21: they worked from the repository root only);
    they find the FMU through the build cache that ``tire_fmu_path`` has filled."""
    import tire_fmu

    examples = _readme_examples()
    assert len(examples) == 3
    if index == 1:
        pytest.importorskip("libcosimpy")
    proc = subprocess.run([sys.executable, "-c", examples[index]], capture_output=True, text=True, cwd=tmp_path,
                          timeout=HANG_TIMEOUT_S)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    axle_z = float(proc.stdout.split("axle_z = ")[1].split()[0])
    fz = float(proc.stdout.split("Fz = ")[1].split()[0])
    # every example: the height of the 4000 N equilibrium at 30 km/h (printed to 0.1 mm; the third searches it
    # through the FMU's initial unknowns), then 50 steps of 1 ms at it on the default mesh, Fz printed to 1 N
    z = tire_fmu.axle_height_for_load(4000.0, speed=30 / 3.6)
    assert axle_z == pytest.approx(z, abs=5e-5)
    assert fz == pytest.approx(python_fz(50, z, 30 / 3.6, {}), abs=0.5)
    # steady rolling keeps the static equilibrium's force: the example reaches the load it asked for
    assert fz == pytest.approx(4000.0, abs=0.5)


def test_two_instances_in_two_threads_equal_each_alone(tire_fmu_path):
    """The FMI layer takes the GIL per call: instances stepped from two threads give their single-thread results."""
    n = 200
    cases = [{"axle_z": np.full(n, 0.31), "speed": np.full(n, 8.0)},
             {"axle_z": np.full(n, 0.305), "speed": np.full(n, 12.0)}]

    def run(k):
        with FmuRunner(tire_fmu_path, f"thread{k}", logging_on=False) as inst:
            return inst.run(cases[k], 1e-3, SMALL, ["Fz", "Fx"])

    alone = [run(0), run(1)]
    with ThreadPoolExecutor(2) as pool:
        threaded = list(pool.map(run, [0, 1]))
    for a, b in zip(alone, threaded):
        assert all(np.array_equal(a[name], b[name]) for name in ("Fz", "Fx"))
    assert not np.array_equal(alone[0]["Fz"], alone[1]["Fz"])
