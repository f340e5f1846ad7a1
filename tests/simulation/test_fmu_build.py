"""Build: compliant, reproducible modelDescription.xml and archive."""

from __future__ import annotations

import hashlib
import json
import re
import zipfile

import pytest
from lxml import etree

from fmu_build.build import build_fmu
from fmu_build.model_description import BuildError, read_model_description_bytes, unit_exponents
from tire_fmu.simulation.validate import probe_state_capabilities


def test_unit_exponents():
    assert unit_exponents("N") == {"kg": 1, "m": 1, "s": -2}
    assert unit_exponents("N.m.s/rad") == {"kg": 1, "m": 2, "s": -1, "rad": -1}
    assert unit_exponents("kg/m3") == {"kg": 1, "m": -3}
    assert unit_exponents("N/m2") == {"kg": 1, "m": -1, "s": -2}
    assert unit_exponents("1") == {}
    with pytest.raises(BuildError):
        unit_exponents("furlong/fortnight")


@pytest.fixture(scope="module")
def two_builds(tmp_path_factory):
    a = build_fmu(tmp_path_factory.mktemp("a"), probe=probe_state_capabilities, quiet=True)
    b = build_fmu(tmp_path_factory.mktemp("b"), probe=probe_state_capabilities, quiet=True)
    return a, b


def test_build_is_reproducible(two_builds):
    a, b = two_builds
    assert read_model_description_bytes(a) == read_model_description_bytes(b)
    assert hashlib.sha256(a.read_bytes()).digest() == hashlib.sha256(b.read_bytes()).digest()


def test_model_description_content(tire_fmu_path):
    root = etree.fromstring(read_model_description_bytes(tire_fmu_path))
    assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-5[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}\}", root.get("guid"))
    assert root.get("generationDateAndTime") is None  # no clock in the build
    cs = root.find("CoSimulation")
    assert cs.get("modelIdentifier") == "TireRing"
    assert cs.get("canGetAndSetFMUstate") == "true" and cs.get("canSerializeFMUstate") == "true"
    assert cs.get("canBeInstantiatedOnlyOncePerProcess") == "false"
    de = root.find("DefaultExperiment")
    assert float(de.get("stepSize")) == 1e-3
    variables = root.findall("ModelVariables/ScalarVariable")
    names = [v.get("name") for v in variables]
    for name in ("road_height", "axle_x", "axle_z", "speed", "drive_torque", "Fx", "Fz", "My", "omega",
                 "contact_length", "loaded_radius", "belt_x", "belt_z", "parameter_set", "road_profile",
                 "rro_profile", "drum_radius", "n_nodes", "n_modes", "internal_step", "road_height_mode",
                 "preview_distance", "contact_mode", "k_u", "EI", "m_b"):
        assert name in names, name
    units = {u.get("name") for u in root.findall("UnitDefinitions/Unit")}
    for v in variables:
        assert v.get("description"), v.get("name")
        real = v.find("Real")
        if real is not None:
            assert real.get("unit") in units, v.get("name")
    by_name = {v.get("name"): v for v in variables}
    assert by_name["k_u"].find("Real").get("min") == "1000"
    assert by_name["n_nodes"].find("Integer").get("min") == "24"
    assert by_name["speed"].find("Real").get("min") == "-100"      # reversing (issue 22)
    assert by_name["k_u"].get("variability") == "fixed" and by_name["k_u"].get("initial") == "exact"
    assert by_name["Fz"].find("Real").get("unit") == "N"
    outputs = [i + 1 for i, v in enumerate(variables) if v.get("causality") == "output"]
    assert [int(u.get("index")) for u in root.findall("ModelStructure/Outputs/Unknown")] == outputs
    assert [int(u.get("index")) for u in root.findall("ModelStructure/InitialUnknowns/Unknown")] == outputs
    assert all(u.get("dependencies") == "" for u in root.findall("ModelStructure/Outputs/Unknown"))


def test_model_description_carries_the_heading_input_appended_last(tire_fmu_path):
    """Issue 22's heading: an input in rad, start 0, range [-1e4, 1e4] rad (a vehicle may turn many times), its
    description with the frame and sign; appended (no value reference before it moved), followed only by issue 23's
    table_prefill parameter (m, start 0, [0, 0.1])."""
    root = etree.fromstring(read_model_description_bytes(tire_fmu_path))
    variables = root.findall("ModelVariables/ScalarVariable")
    last = variables[-1]
    assert (last.get("name"), last.get("causality"), last.get("variability")) == ("table_prefill", "parameter", "fixed")
    real = last.find("Real")
    assert (real.get("unit"), float(real.get("start")), float(real.get("min")), float(real.get("max"))) == \
        ("m", 0.0, 0.0, 0.1)
    assert int(last.get("valueReference")) == max(int(v.get("valueReference")) for v in variables)
    var = variables[-2]
    assert var.get("name") == "heading" and var.get("causality") == "input"
    real = var.find("Real")
    assert (real.get("unit"), float(real.get("start")), float(real.get("min")), float(real.get("max"))) == \
        ("rad", 0.0, -1e4, 1e4)
    assert "world +x about world +z" in var.get("description") and "counter-clockwise positive" in var.get("description")
    assert int(var.get("valueReference")) == int(last.get("valueReference")) - 1


def test_model_description_lists_every_built_in_parameter_set(tire_fmu_path):
    """The description of ``parameter_set`` names the registry's built-in sets, all of them (issue 21)."""
    from tire_fmu.parameters import BUILTIN_SETS

    root = etree.fromstring(read_model_description_bytes(tire_fmu_path))
    (var,) = [v for v in root.findall("ModelVariables/ScalarVariable") if v.get("name") == "parameter_set"]
    listed = var.get("description").split("(", 1)[1].split(")", 1)[0]
    assert [name.strip() for name in listed.split(",")] == list(BUILTIN_SETS)


def test_archive_layout(tire_fmu_path):
    with zipfile.ZipFile(tire_fmu_path) as zf:
        names = zf.namelist()
        assert names == sorted(names)
        assert all(i.date_time == (1980, 1, 1, 0, 0, 0) for i in zf.infolist())
        assert "binaries/linux64/TireRing.so" in names
        runtime = json.loads(zf.read("resources/fmu_runtime.json"))
        package = runtime["package"]
        assert re.fullmatch(r"tire_fmu_[0-9a-f]{12}", package)  # renamed per build (code hash)
        assert runtime["guid"] == etree.fromstring(zf.read("modelDescription.xml")).get("guid")
        assert runtime["requires"] == ["numpy>=1.24", "scipy>=1.10", "numba>=0.60"]
        assert "resources/fmu_bootstrap.py" in names
        assert f"resources/{package}/fmu_slave.py" in names and f"resources/{package}/fmu_state.py" in names
        assert f"resources/{package}/models/coupled.py" in names
        assert not any(n.startswith(tuple(f"resources/{package}/{p}/" for p in ("uq", "studies", "cli")))
                       for n in names)
        assert f"resources/{package}/parameters/data/thesis_205_55R16_identified.toml" in names
        assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]
        assert not [n for n in names if n.startswith("resources/tire_fmu/") or "pythonfmu" in n]
        # the compile cache of this very package (issue 21): one folder, named by the digest its _jit computes
        assert runtime["compile_cache"] == {"path": "numba_cache", "module": "numerics._jit"}
        carried = [n for n in names if n.startswith("resources/numba_cache/")]
        digests = {n.split("/")[2] for n in carried}
        assert len(digests) == 1 and digests == {_kernel_digest(zf, package)}
        assert any("/ring_step.step_kernel-" in n and n.endswith(".nbi") for n in carried)  # the model's step
        assert all(n.endswith((".nbi", ".nbc")) for n in carried)
        slave = zf.read(f"resources/{package}/fmu_slave.py").decode()
        assert "from .interface import" in slave and "from .fmu_state import" in slave
        assert "tire_fmu." not in "".join(line for line in slave.splitlines(True) if line.startswith("from"))


def _kernel_digest(zf: zipfile.ZipFile, package: str) -> str:
    """The cache digest the FMU's package computes (``_jit._kernel_hash`` of its kernel files and its name)."""
    from tire_fmu.numerics._jit import KERNEL_FILES

    digest = hashlib.sha256(package.encode() + b"\0")
    for name in KERNEL_FILES:
        digest.update(name.encode() + b"\0" + zf.read(f"resources/{package}/{name}") + b"\0")
    return digest.hexdigest()[:20]


FRESH = r"""
import json, os, sys, tempfile
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
import numba.core.registry as registry
md = read_model_description(sys.argv[1])
unzip = str(extract(sys.argv[1], unzipdir=tempfile.mkdtemp()))
vr = {v.name: v.valueReference for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="TireRing", instanceName="fresh")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.setReal([vr["axle_z"], vr["speed"]], [0.30, 8.0])
fmu.exitInitializationMode()
for k in range(5):
    fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
fz = fmu.getReal([vr["Fz"]])[0]
package = json.load(open(os.path.join(unzip, "resources", "fmu_runtime.json")))["package"]
ds = {id(o): o for n, m in list(sys.modules.items()) if n.startswith(package + ".")
      for o in vars(m).values() if isinstance(o, registry.CPUDispatcher)}.values()
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"Fz": fz, "hits": sum(sum(d.stats.cache_hits.values()) for d in ds),
                  "misses": sum(sum(d.stats.cache_misses.values()) for d in ds)}))
"""


def test_a_fresh_process_with_empty_caches_compiles_nothing(tire_fmu_path, tmp_path):
    """First use (issue 21): the FMU seeds the empty user cache from the one it carries, and numba loads every
    kernel the first steps need from it -- no compilation (which takes 35-97 s), whatever the machine's load."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("TIRE_FMU_NUMBA_CACHE", "NUMBA_DISABLE_JIT")}
    env.update(HOME=str(tmp_path / "home"), XDG_CACHE_HOME=str(tmp_path / "xdg"),
               TIRE_FMU_CACHE=str(tmp_path / "cache"))
    p = subprocess.run([sys.executable, "-c", FRESH, str(tire_fmu_path)], env=env, capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["misses"] == 0 and out["hits"] >= 5, out        # loaded: the kernels Python calls (8), none compiled
    assert 5000 < out["Fz"] < 9000, out
    with zipfile.ZipFile(tire_fmu_path) as zf:
        carried = {n.split("/", 2)[2] for n in zf.namelist() if n.startswith("resources/numba_cache/")}
    seeded = {p.relative_to(tmp_path / "cache" / "numba").as_posix() for p in (tmp_path / "cache" / "numba").rglob("*")
              if p.is_file()}
    assert seeded == carried                     # nothing compiled or added beside the carried entries


CACHED_KERNEL = r"""
import sys
sys.path.insert(0, sys.argv[1])
if sys.argv[2] == "blank":
    sys.path.insert(0, sys.argv[3])
    from warm_kernels import _without_type_annotations
    assert _without_type_annotations()
import numpy as np
import kern
kern.f(np.arange(5.0), 2.5)
"""


@pytest.mark.slow
def test_the_carried_cache_files_do_not_depend_on_the_build_folder(tmp_path):
    """Reproducible builds: numba's cache files hold the type annotation (a text of the typed IR with the source
    path and memory addresses of ``repr``s); the build's warm-up leaves it out, so the files of the same code
    compiled in two folders (two builds' temporary folders) are byte-identical."""
    import os
    import subprocess
    import sys

    from fmu_build.build import WARM_KERNELS

    source = "import numba, numpy as np\n@numba.njit(cache=True)\ndef f(a, x):\n    return np.searchsorted(a, x)\n"

    def compiled(folder, mode):
        folder.mkdir(parents=True)
        (folder / "kern.py").write_text(source)
        subprocess.run([sys.executable, "-c", CACHED_KERNEL, str(folder), mode, str(WARM_KERNELS.parent)],
                       check=True, timeout=300, env={**os.environ, "PYTHONHASHSEED": "0"})
        # the data files (numba's own index holds the source file's modification time; the FMU's does not)
        return {p.name: p.read_bytes() for p in sorted((folder / "__pycache__").glob("kern.f-*.nbc"))}

    plain = compiled(tmp_path / "a", "plain"), compiled(tmp_path / "bb", "plain")
    blank = compiled(tmp_path / "c", "blank"), compiled(tmp_path / "dd", "blank")
    assert plain[0] != plain[1]                  # the annotation holds the folder
    assert blank[0] == blank[1] and len(blank[0]) == 1


def test_a_failed_warm_up_builds_the_fmu_without_the_cache_and_says_why(tmp_path, monkeypatch):
    import fmu_build.build as build

    def fail(*args, **kwargs):
        raise BuildError("compiling the kernels failed: forced")

    monkeypatch.setattr(build, "_carried_compile_cache", fail)
    with pytest.warns(UserWarning, match="no compile cache.*forced"):
        path = build_fmu(tmp_path, probe=lambda p: (True, "not probed"), quiet=True)
    with zipfile.ZipFile(path) as zf:
        assert not [n for n in zf.namelist() if n.startswith("resources/numba_cache/")]
        assert "compile_cache" not in json.loads(zf.read("resources/fmu_runtime.json"))


def test_failed_state_probe_declares_no_state_support(tmp_path):
    path = build_fmu(tmp_path, probe=lambda p: (False, "forced failure"), quiet=True)
    cs = etree.fromstring(read_model_description_bytes(path)).find("CoSimulation")
    assert cs.get("canGetAndSetFMUstate") == "false" and cs.get("canSerializeFMUstate") == "false"


def test_cli_build(tmp_path):
    from tire_fmu.cli.main import main

    assert main(["build", "--out", str(tmp_path), "--model", "QuarterCar"]) == 0
    assert (tmp_path / "QuarterCar.fmu").is_file()


def test_quarter_car_archive_layout_and_reproducibility(quarter_car_fmu_path, tmp_path):
    """QuarterCar is built like TireRing: the project's native layer (no pythonfmu binary or code), its own renamed
    package with the adapter, the model and the state format, numpy and scipy as host requirements, and no compile
    cache (it has no kernels); a second build gives the same bytes."""
    with zipfile.ZipFile(quarter_car_fmu_path) as zf:
        names = zf.namelist()
        runtime = json.loads(zf.read("resources/fmu_runtime.json"))
        package = runtime["package"]
        assert re.fullmatch(r"quarter_car_[0-9a-f]{12}", package)
        assert runtime["model_identifier"] == "QuarterCar" and runtime["slave_module"] == "fmu_slave"
        assert runtime["guid"] == etree.fromstring(zf.read("modelDescription.xml")).get("guid")
        assert runtime["requires"] == ["numpy>=1.24", "scipy>=1.10"] and "compile_cache" not in runtime
        assert "binaries/linux64/QuarterCar.so" in names and "resources/fmu_bootstrap.py" in names
        assert {n for n in names if n.startswith(f"resources/{package}/")} == {
            f"resources/{package}/{f}" for f in ("__init__.py", "fmu_slave.py", "fmu_state.py", "quarter_car_model.py")}
        assert not [n for n in names if "pythonfmu" in n or "numba_cache" in n or n.endswith(".pyc")]
        binary = zf.read("binaries/linux64/QuarterCar.so")   # its stderr messages carry its own model name
        assert b"QuarterCar FMU, instance" in binary and b"TireRing FMU, instance" not in binary
        slave = zf.read(f"resources/{package}/fmu_slave.py").decode()
        assert "from .quarter_car_model import" in slave and "from .fmu_state import" in slave
    again = build_fmu(tmp_path, "QuarterCar", probe=probe_state_capabilities, quiet=True)
    assert again.read_bytes() == quarter_car_fmu_path.read_bytes()


def test_win64_binary_exports_the_fmi_functions(tire_fmu_path):
    """With the mingw-w64 cross compiler installed, the FMU carries a win64 DLL exporting every fmi2 function."""
    import shutil
    import subprocess

    with zipfile.ZipFile(tire_fmu_path) as zf:
        names = zf.namelist()
        if "binaries/win64/TireRing.dll" not in names:
            if shutil.which("x86_64-w64-mingw32-gcc"):
                pytest.fail("the cross compiler is installed but the FMU has no win64 binary")
            pytest.skip("no x86_64-w64-mingw32-gcc: the FMU is linux64 only")
        dll = zf.read("binaries/win64/TireRing.dll")
        linux = zf.read("binaries/linux64/TireRing.so")
    objdump = shutil.which("x86_64-w64-mingw32-objdump")
    if objdump is None:
        pytest.skip("no x86_64-w64-mingw32-objdump")
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        path = f"{tmp}/TireRing.dll"
        with open(path, "wb") as fh:
            fh.write(dll)
        table = subprocess.run([objdump, "-p", path], capture_output=True, text=True, check=True).stdout
    exported = set(re.findall(r"\]\s+(fmi2\w+)", table))
    assert len(exported) == 34 and "fmi2Instantiate" in exported and "fmi2DoStep" in exported, sorted(exported)
    assert {n.decode() for n in re.findall(rb"\x00(fmi2[A-Za-z]+)\x00", linux)} <= exported  # as on linux64
    assert sorted(set(re.findall(r"DLL Name: (\S+)", table))) == ["KERNEL32.dll", "msvcrt.dll"]
