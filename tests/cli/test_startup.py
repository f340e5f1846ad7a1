"""``tire-fmu --version`` / ``--help`` (and ``COMMAND --help``) build the parser without importing the model,
the UQ code or the numerical libraries (issue 21, item 5: they took 1.7-4.1 s because importing the CLI
imported the sweep, UQ and scipy.stats code).  This checks what is imported, not how long it takes: the timing
depends on the machine; the import set does not."""

import json
import os
import subprocess
import sys

import pytest

#: Modules whose import makes the CLI's start slow (numpy alone ~0.15 s, scipy.stats ~0.3 s, numba ~0.5 s).
HEAVY = ("numpy", "scipy", "numba", "matplotlib", "fmpy", "tire_fmu.uq", "tire_fmu.studies", "tire_fmu.models",
         "tire_fmu.physics", "tire_fmu.simulation", "tire_fmu.scenarios")

PROBE = """
import json, sys
from tire_fmu.cli.main import main
try:
    main(sys.argv[1:])
except SystemExit:      # argparse exits after printing the version or the help
    pass
heavy = sorted(m for m in sys.modules if any(m == h or m.startswith(h + ".") for h in {heavy!r}))
print(json.dumps(heavy))
"""

COMMANDS = ("run", "modes", "bench", "build", "validate", "identify", "sweep", "road-eval")


@pytest.mark.parametrize("argv", [["--version"], ["--help"]] + [[c, "--help"] for c in COMMANDS],
                         ids=lambda a: " ".join(a))
def test_version_and_help_import_no_heavy_module(argv):
    probe = PROBE.format(heavy=HEAVY)
    out = subprocess.run([sys.executable, "-c", probe, *argv], capture_output=True, text=True, check=True,
                         env={**os.environ, "COLUMNS": "100"})
    assert json.loads(out.stdout.strip().splitlines()[-1]) == [], out.stdout[-400:]
    # ... and it still printed what was asked for
    assert ("tire-fmu " in out.stdout) if argv == ["--version"] else ("usage: tire-fmu" in out.stdout)
