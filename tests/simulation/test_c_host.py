"""A plain C master loads TireRing.fmu (dlopen, libpython preloaded) and runs it through the FMI 2.0 C API."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

import fmpy
import numpy as np

from tire_fmu.simulation.python_runner import PythonRunner
from waits import HANG_TIMEOUT_S

HOST_SRC = Path(__file__).resolve().parents[2] / "fmu_build" / "c_host" / "tire_host.c"


def libpython() -> str:
    name = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    path = Path(sysconfig.get_config_var("LIBDIR")) / name
    if not path.is_file():
        pytest.skip(f"no shared libpython at {path} (Python built without --enable-shared)")
    return str(path)


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not available")
@pytest.mark.parametrize("preload", [True, False], ids=["libpython loaded by the host", "loaded by the FMU"])
def test_c_host_runs_tire_fmu(tmp_path, tire_fmu_path, preload):
    exe = tmp_path / "tire_host"
    include = Path(fmpy.__file__).parent / "c-code"  # the FMI 2.0 headers shipped with fmpy
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Werror", f"-I{include}", str(HOST_SRC), "-o", str(exe),
                    "-ldl", "-lm"], check=True, capture_output=True, text=True)
    fmu_dir = tmp_path / "TireRing"
    with zipfile.ZipFile(tire_fmu_path) as zf:
        zf.extractall(fmu_dir)
    env = dict(os.environ)
    env["PYTHONHOME"] = sys.base_prefix  # the interpreter's installation ...
    env["PYTHONPATH"] = sysconfig.get_paths()["purelib"]  # ... and the environment with numpy/scipy
    proc = subprocess.run([str(exe), str(fmu_dir), libpython() if preload else "", "20", "1e-3"], env=env,
                          capture_output=True, text=True, timeout=HANG_TIMEOUT_S)
    print(proc.stdout, proc.stderr)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "C host: OK" in proc.stdout
    # the host's numbers are the model's: the Python backend with the host's inputs (120 nodes, 20 modes,
    # axle 0.31 m, 30 km/h, static equilibrium and after 20 steps of 1 ms: 4524.448052 N); 6 decimals printed
    out = PythonRunner().run({"axle_z": np.full(20, 0.31), "speed": np.full(20, 30.0 / 3.6)}, 1e-3,
                             {"n_nodes": 120, "n_modes": 20}, ["Fz"], include_initial=True)["Fz"]
    fz0, fz = (float(proc.stdout.split("Fz = ")[k].split()[0]) for k in (1, 2))
    assert fz0 == pytest.approx(out[0], abs=1e-6) and fz == pytest.approx(out[-1], abs=1e-6)
    assert "status 3 (3 = fmi2Error)" in proc.stdout and "'axle_z' = nan" in proc.stdout
    assert "fmi2Terminated = 1" in proc.stdout and "the step again returned fmi2OK" in proc.stdout
    assert "after fmi2Terminate: status 3" in proc.stdout
    assert "is not this FMU's" in proc.stdout  # the wrong GUID was refused with a message
    assert "not allowed in state Terminated" in proc.stdout
