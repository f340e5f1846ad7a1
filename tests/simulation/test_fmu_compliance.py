"""FMI 2.0 compliance checks (the same functions as ``tire-fmu validate``) on the three FMUs."""

from __future__ import annotations

import pytest

from tire_fmu.simulation import validate as fv
from tire_fmu.simulation.fmu_runner import FmuRunner
from waits import HANG_TIMEOUT_S

STATIC = [fv.check_fmpy_validation, fv.check_xsd, fv.check_units]
DYNAMIC = [fv.check_all_calls_ok, fv.check_reset_rerun, fv.check_state_round_trip, fv.check_interleaved,
           fv.check_capability_flags]


@pytest.fixture(params=["TireRing", "QuarterCar", "Vehicle"])
def fmu(request, tire_fmu_path, quarter_car_fmu_path):
    if request.param == "Vehicle":
        from tire_fmu.simulation.fmu_cache import ensure_fmu

        return "Vehicle", ensure_fmu("Vehicle")
    return request.param, tire_fmu_path if request.param == "TireRing" else quarter_car_fmu_path


@pytest.mark.parametrize("check", STATIC, ids=lambda f: f.__name__)
def test_static(check, fmu):
    _model, path = fmu
    ok, detail = check(path)
    assert ok, detail


@pytest.mark.parametrize("check", DYNAMIC, ids=lambda f: f.__name__)
def test_dynamic(check, fmu):
    model, path = fmu
    ok, detail = check(path, model)
    assert ok, detail


def test_xsd_rejects_broken_description(tmp_path, tire_fmu_path):
    """The XSD check is not vacuous: an element out of schema order is reported."""
    import shutil
    import zipfile

    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(tire_fmu_path) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b"<ModelVariables>", b"<Bogus/><ModelVariables>")
            dst.writestr(item, data)
    ok, detail = fv.check_xsd(broken)
    assert not ok and "Bogus" in detail
    assert fv.check_fmpy_validation(broken)[0] is False
    shutil.rmtree(tmp_path, ignore_errors=True)


def test_validate_cli_reports_and_exit_code(tire_fmu_path, capsys):
    from tire_fmu.cli.main import main

    assert main(["validate", str(tire_fmu_path)]) == 0
    out = capsys.readouterr().out
    assert "checks passed" in out and "[FAIL]" not in out
    assert main(["validate", "/nonexistent.fmu"]) == 2


def test_fmu_manipulation_toolbox_check(tire_fmu_path):
    """An independent checker (fmu-manipulation-toolbox's ``fmutool -check``): conformity and semantics."""
    import shutil
    import subprocess

    exe = shutil.which("fmutool")
    if exe is None:
        pytest.skip("fmu-manipulation-toolbox not installed")
    proc = subprocess.run([exe, "-input", str(tire_fmu_path), "-check"], capture_output=True, text=True,
                          timeout=HANG_TIMEOUT_S)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "seems to be compliant with FMI-2.0" in out and "No semantic error" in out, out
    assert "WARNING" not in out.split("READING", 1)[1] and "ERROR" not in out, out


#: FMI 2.0 variability of each interface causality: the tire parameters and the configuration are fixed
#: parameters (interface.CONFIG / parameter_variables), inputs and outputs are continuous Reals, the one local
#: (``error_message``) is a discrete String.
VARIABILITY = {"parameter": "fixed", "input": "continuous", "output": "continuous", "local": "discrete"}


def test_model_description_matches_the_interface(tire_fmu_path):
    """Every ScalarVariable of the built FMU against ``tire_fmu.interface.all_variables`` (the default set's
    start values): the same names in the same order, and per variable its type, causality, variability, unit,
    min, max, start and description.  A unit, range or causality changed on one side only fails here."""
    import zipfile

    from lxml import etree

    from tire_fmu.interface import all_variables
    from tire_fmu.parameters import load_parameter_set

    expected = all_variables(load_parameter_set())
    with zipfile.ZipFile(tire_fmu_path) as zf:
        root = etree.fromstring(zf.read("modelDescription.xml"))
    variables = root.findall("ModelVariables/ScalarVariable")
    assert [sv.get("name") for sv in variables] == list(expected)
    problems = []
    for sv in variables:
        v = expected[sv.get("name")]
        typed = sv[0]
        got = {"type": typed.tag, "causality": sv.get("causality"), "variability": sv.get("variability"),
               "unit": typed.get("unit"), "description": sv.get("description"),
               "min": None if typed.get("min") is None else float(typed.get("min")),
               "max": None if typed.get("max") is None else float(typed.get("max"))}
        want = {"type": v.type, "causality": v.causality, "variability": VARIABILITY[v.causality],
                "unit": v.unit if v.type == "Real" else None, "description": v.description,
                "min": None if v.minimum is None else float(v.minimum),
                "max": None if v.maximum is None else float(v.maximum)}
        if v.causality in ("input", "parameter"):
            start = typed.get("start")
            got["start"] = {"Real": float, "Integer": int, "String": str}[v.type](start) if start is not None else None
            want["start"] = v.start
        for key in want:
            if got[key] != want[key]:
                problems.append(f"{v.name}.{key}: modelDescription {got[key]!r}, interface {want[key]!r}")
    assert not problems, "\n".join(problems)


def test_set_fmu_state_restores_the_last_successful_time(tire_fmu_path):
    """fmi2GetRealStatus(fmi2LastSuccessfulTime) after fmi2SetFMUstate is the time of the restored state (FMI 2.0:
    the state includes the time), after a plain get/set and after serialise/deserialise, not the time the instance
    had reached nor 0 (a mutation probe: the slave saving 0.0 as the state's time passed every other test)."""
    import ctypes

    from fmpy.fmi2 import fmi2LastSuccessfulTime

    def last_successful_time(inst) -> float:
        value = ctypes.c_double(-1.0)
        assert inst.fmu.dll.fmi2GetRealStatus(inst.fmu.component, fmi2LastSuccessfulTime, ctypes.byref(value)) == 0
        return value.value

    sc = fv.reference_scenario("TireRing", n_steps=10)
    with FmuRunner(tire_fmu_path, "last_time") as inst:
        fv._start(inst, sc)
        fv._steps(inst, sc, 0, 5)
        saved_time = last_successful_time(inst)
        assert saved_time == pytest.approx(5e-3, rel=1e-12)
        state = inst.get_state()
        restored = inst.deserialize_state(inst.serialize_state(state))
        fv._steps(inst, sc, 5, 10)
        assert last_successful_time(inst) == pytest.approx(10e-3, rel=1e-12)
        for s in (state, restored):
            inst.set_state(s, time=5e-3)
            assert last_successful_time(inst) == saved_time
            inst.free_state(s)


def test_one_call_per_type_reads_every_variable_in_order(tire_fmu_path):
    """fmi2GetReal / fmi2GetInteger / fmi2GetString with every variable of the type in one call give, vr by vr,
    the values set before (distinct per variable, so an order or a mapping mixed up shows) and the same values as
    one call per variable (a mutation probe: the slave's Integer/String getter reversing a list passed)."""
    from tire_fmu.interface import all_variables

    variables = all_variables()
    written = {"n_nodes": 120, "n_modes": 20, "parameter_set": "thesis_205_55R16_ga", "road_profile": "",
               "rro_profile": "harmonics:1=1e-4@0", "road_height_mode": "preview", "contact_mode": "single_point"}
    with FmuRunner(tire_fmu_path, "get_order") as inst:
        inst.enter_initialisation({})
        inst.set(written)
        for typ in ("Real", "Integer", "String"):
            names = [n for n, v in variables.items() if v.type == typ and v.causality != "output"]
            together = inst.get(names)
            assert together == {n: inst.get([n])[n] for n in names}, typ
            for name in names:
                if name in written:
                    assert together[name] == written[name], name
