"""Importing tire_fmu pins every BLAS library of the process to one thread (numpy's and scipy's own OpenBLAS).

Multi-threaded OpenBLAS rounds differently from single-threaded, so a library left at 2 threads made the same
model give different last bits depending on the process: the speed_stiffness scenario's static deflection at
0 km/h was 20.214206275234957 mm on the Python backend and ...904 through the FMU (3e-15 relative), and the
backends' bit-for-bit test passed only when an earlier test had happened to load scipy first.
"""

import json
import os
import subprocess
import sys

import pytest

PROBE = """
{first}import json, tire_fmu
import scipy.linalg  # as the model does later (brentq, solves): scipy's OpenBLAS is loaded after tire_fmu
from threadpoolctl import threadpool_info
print(json.dumps([(i["filepath"], i["num_threads"]) for i in threadpool_info() if i["user_api"] == "blas"]))
"""


# tire_fmu first: it pins through the environment before any OpenBLAS loads (no numpy import of its own);
# numpy first: its OpenBLAS has read the environment already, so tire_fmu limits the loaded libraries
@pytest.mark.parametrize("first", ["", "import numpy\n"], ids=["tire_fmu_first", "numpy_first"])
def test_import_pins_every_blas_library_to_one_thread(first):
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    out = subprocess.run([sys.executable, "-c", PROBE.format(first=first)], env=env, capture_output=True, text=True,
                         check=True)
    libs = json.loads(out.stdout.strip().splitlines()[-1])
    assert len(libs) >= 1 and all(n == 1 for _, n in libs), libs
