"""The FMU's hot path (issue 23): fmi2GetReal served from the values the native layer keeps after a step, and a
lasting Python thread state for a master's own worker threads (libcosim), both without changing a value.

- after a successful step, fmi2GetReal of any Real variables returns exactly what the model instance holds (the
  reference: :meth:`TireInstance.get`, name by name, driven with the same calls) -- bit for bit;
- any other call into the slave drops the kept values: an input set after the step reads back as set;
- ``$TIRE_FMU_PROFILE`` (a file) records the calls: the reads after each step come from the kept values, and in
  libcosim (which steps its slaves from a thread pool and reads every variable after each step, through its
  last-value observer) the worker threads keep their Python thread state from one call to the next.
"""

from __future__ import annotations

import ctypes
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from fmpy import read_model_description

from tire_fmu.models.instance import TireInstance
from tire_fmu.simulation.fmu_runner import FmuRunner

SMALL = {"n_nodes": 120, "n_modes": 20}
#: a short rough road, so that the outputs move from step to step
ROAD = "random:rms=0.004,seed=3,wavelength_min=0.05,wavelength_max=2,length=20,spacing=0.002"


def real_names(runner: FmuRunner) -> list[str]:
    return [name for name, v in runner.variables.items() if v.type == "Real"]


def get_reals(runner: FmuRunner, names: list[str]) -> np.ndarray:
    refs = (ctypes.c_uint * len(names))(*[runner.var(n).vr for n in names])
    out = (ctypes.c_double * len(names))()
    assert runner.fmu.dll.fmi2GetReal(runner.fmu.component, refs, len(names), out) == 0
    return np.array(out[:])


def reference_instance(axle_z: float, speed: float) -> TireInstance:
    """The FMU's model instance, driven in Python as the slave drives it (FMI semantics: start_keeps_set)."""
    inst = TireInstance(start_keeps_set=True)
    inst.setup_experiment(0.0)
    inst.enter_initialisation()
    for name, value in {**SMALL, "road_profile": ROAD, "axle_z": axle_z, "speed": speed}.items():
        assert inst.set(name, value) == 0
    assert inst.exit_initialisation() == 0
    return inst


def test_reads_after_a_step_equal_the_instance_bit_for_bit(tire_fmu_path):
    axle_z, speed = 0.31, 10.0
    ref = reference_instance(axle_z, speed)
    with FmuRunner(tire_fmu_path, "hot_path") as fmu:
        fmu.enter_initialisation({**SMALL, "road_profile": ROAD})
        fmu.set({"axle_z": axle_z, "speed": speed})
        fmu.exit_initialisation()
        names = real_names(fmu)
        moved = 0
        last = None
        for k in range(40):
            fmu.step(1e-3)
            assert ref.do_step(k * 1e-3, 1e-3) == 0
            got = get_reals(fmu, names)                        # kept values (the profile test shows it)
            want = np.array([ref.get(n) for n in names])       # the instance, variable by variable
            assert got.tobytes() == want.tobytes(), [n for n, a, b in zip(names, got, want) if a != b]
            assert get_reals(fmu, names[::-1]).tobytes() == want[::-1].tobytes()   # any order, any subset
            moved += last is not None and not np.array_equal(got, last)
            last = got
        assert moved == 39                                     # the outputs changed at every step


def test_a_value_set_after_a_step_reads_back_as_set(tire_fmu_path):
    with FmuRunner(tire_fmu_path, "hot_path_set") as fmu:
        fmu.enter_initialisation(SMALL)
        fmu.set({"axle_z": 0.31, "speed": 8.0})
        fmu.exit_initialisation()
        fmu.step(1e-3)
        fz = get_reals(fmu, ["Fz"])[0]
        assert get_reals(fmu, ["axle_z"])[0] == 0.31
        fmu.set({"axle_z": 0.305})
        assert get_reals(fmu, ["axle_z", "Fz"]).tolist() == [0.305, fz]   # outputs held until the next step
        fmu.step(1e-3)
        assert get_reals(fmu, ["axle_z"])[0] == 0.305 and get_reals(fmu, ["Fz"])[0] > fz  # deeper: more load


PROFILED_RUN = """
import json, sys
fmu, master, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
from fmpy import read_model_description
vr = {v.name: v.valueReference for v in read_model_description(fmu).modelVariables}
reals = [v.valueReference for v in read_model_description(fmu).modelVariables if v.type == "Real"]
if master == "libcosim":
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=1_000_000)
    ex.add_observer(CosimObserver.create_last_value())          # reads every variable after each step
    s = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="tire"))
    ex.integer_initial_value(s, vr["n_nodes"], 120)
    ex.integer_initial_value(s, vr["n_modes"], 20)
    ex.real_initial_value(s, vr["axle_z"], 0.31)
    ex.real_initial_value(s, vr["speed"], 8.0)
    assert ex.step(n)
    del ex
else:
    from tire_fmu.simulation.fmu_runner import FmuRunner
    with FmuRunner(fmu, "tire") as r:
        r.enter_initialisation({"n_nodes": 120, "n_modes": 20})
        r.set({"axle_z": 0.31, "speed": 8.0})
        r.exit_initialisation()
        for k in range(n):
            r.step(1e-3)
            r.fmu.getReal(reals)
print("RESULT done", flush=True)
"""


@pytest.mark.parametrize("master", ["fmpy", "libcosim"])
def test_profile_shows_reads_from_the_kept_values_and_lasting_thread_states(tire_fmu_path, tmp_path, master):
    if master == "libcosim":
        pytest.importorskip("libcosimpy")
    profile = tmp_path / "profile.jsonl"
    n = 30
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(PROFILED_RUN), str(tire_fmu_path), master, str(n)],
                          capture_output=True, text=True, timeout=600,
                          env={**os.environ, "TIRE_FMU_PROFILE": str(profile)})
    assert "RESULT done" in proc.stdout, proc.stdout[-2000:] + proc.stderr[-3000:]
    rows = [json.loads(line) for line in profile.read_text().splitlines()]
    assert len(rows) == 1 and rows[0]["model"] == "TireRing"
    row = rows[0]
    assert row["fmi2DoStep"]["calls"] == n and row["fmi2DoStep"]["cached"] == n
    # every read after a step (libcosim: every Real variable at once) is served from the kept values; libcosim
    # reads once more before the first step (after fmi2ExitInitializationMode: nothing kept yet, read from Python)
    assert row["fmi2GetReal"]["cached"] == n and row["fmi2GetReal"]["calls"] == n + (master == "libcosim")
    n_real = sum(v.type == "Real" for v in read_model_description(str(tire_fmu_path)).modelVariables)
    assert row["fmi2GetReal"]["values"] == row["fmi2GetReal"]["calls"] * n_real
    # libcosim's worker threads are not Python's: before the lasting thread state every one of these calls found
    # none (n of n); now only a thread's first call can (the first ones were made in initialisation)
    assert row["fmi2DoStep"]["foreign"] <= 2 and row.get("fmi2GetInteger", {"foreign": 0})["foreign"] <= 2
