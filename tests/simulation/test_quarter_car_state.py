"""QuarterCar.fmu's serialised state: the project's format (no pickle), bit-exact restart, foreign bytes refused."""

from __future__ import annotations

import subprocess
import sys
import textwrap


SCRIPT = textwrap.dedent("""
    import pickle, shutil, sys
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmu_build.fmu_state import MAGIC
    path = sys.argv[1]
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="qc")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()

    def run(n, t):
        out = []
        for k in range(n):
            fmu.setReal([vr["Fz"]], [3825.9 + 500.0 * (k % 7)])
            fmu.doStep(t, 1e-3)
            t += 1e-3
            out.append(fmu.getReal([vr["axle_z"], vr["body_acc"]]))
        return out, t

    _, t = run(20, 0.0)
    data = bytes(fmu.serializeFMUstate(fmu.getFMUstate()))
    first, _ = run(30, t)
    fmu.setFMUstate(fmu.deSerializeFMUstate(data))
    again, _ = run(30, t)
    print("MAGIC", data.startswith(MAGIC), "GUID", md.guid.encode() in data[:120],
          "PICKLE", data.startswith(b"QuarterCar-FMUstate") or b"pickle" in data, "SAME", first == again)
    try:
        fmu.deSerializeFMUstate(pickle.dumps({"x": 1}))
        print("FOREIGN accepted")
    except Exception as exc:
        print("FOREIGN refused", exc)
    # the refusal is fmi2Error, the instance is unchanged and goes on where it was
    before = fmu.getReal([vr["axle_z"]])
    fmu.setReal([vr["Fz"]], [3825.9])
    fmu.doStep(t + 0.03, 1e-3)
    print("AFTER", before != fmu.getReal([vr["axle_z"]]))
    sys.stdout.flush()
    shutil.rmtree(folder, ignore_errors=True)
""")


def test_serialised_state_is_the_project_format_and_restarts_bit_exactly(quarter_car_fmu_path, tmp_path):
    # in a subprocess, as a user's script would run it
    script = tmp_path / "qc_state.py"
    script.write_text(SCRIPT)
    res = subprocess.run([sys.executable, str(script), str(quarter_car_fmu_path)],
                         capture_output=True, text=True)
    line = next((ln for ln in res.stdout.splitlines() if ln.startswith("MAGIC")), res.stdout + res.stderr)
    assert line == "MAGIC True GUID True PICKLE False SAME True", line
    refused = "FOREIGN refused fmi2DeSerializeFMUstate failed with status 3 (error)."
    assert refused in res.stdout, res.stdout + res.stderr
    assert "AFTER True" in res.stdout and res.returncode == 0, res.stdout + res.stderr
