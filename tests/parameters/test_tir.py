"""TeimOrbit .tir property files (tire_fmu/parameters/tir.py): round trip, units, the MF file's report, bad input."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tire_fmu.parameters import BUILTIN_SETS, PARAMETER_SPECS, load_parameter_set
from tire_fmu.parameters.tir import TirError, read_tir, tir_parameters, write_tir

DATA = Path(__file__).parent / "data"
MF_EXAMPLE = DATA / "mf61_205_55R16_example.tir"


@pytest.mark.parametrize("name", BUILTIN_SETS)
def test_every_shipped_set_reads_back_from_its_export_bit_for_bit(name, tmp_path):
    """The export is the same tire: every parameter's float identical (hex), the set equal, as the loader of
    scenario files and of the FMU's parameter_set (load_parameter_set) reads it."""
    p = load_parameter_set(name)
    path = write_tir(p, tmp_path / f"{name}.tir", {"FNOMIN": 4000.0, "LONGVL": 16.7, "VERTICAL_STIFFNESS": 2.1e5})
    q = load_parameter_set(str(path))
    assert q == p and q.name == p.name
    for key in PARAMETER_SPECS:
        a, b = getattr(p, key), getattr(q, key)
        assert type(a) is type(b) and float(a).hex() == float(b).hex(), key


def test_export_report_uses_mf_swift_names_and_checks_the_derived_entries(tmp_path):
    p = load_parameter_set()
    _, rep = tir_parameters(write_tir(p, tmp_path / "a.tir"))
    used = {u["entry"]: u["parameter"] for u in rep.used}
    assert used["[DIMENSION] WIDTH"] == "b" and used["[INERTIA] BELT_MASS"] == "m_b"
    assert used["[OPERATING_CONDITIONS] NOMPRES"] == "p0" and used["[INERTIA] BELT_IYY"] == "I_by"
    assert {c["entry"] for c in rep.checked} == {"[DIMENSION] UNLOADED_RADIUS", "[INERTIA] BELT_IXX",
                                                  "[STRUCTURAL] FREQ_LONG", "[STRUCTURAL] FREQ_WINDUP"}
    assert rep.from_base == {} and rep.mapped == [] and rep.format == "ring"


def test_units_block_converts_to_si(tmp_path):
    """mm / kN / g / ms: each value converted by its dimension (the reference values in SI by hand)."""
    text = """[UNITS]
LENGTH = 'mm'
FORCE = 'kN'
MASS = 'gram'
TIME = 'millisecond'
ANGLE = 'degree'
[DIMENSION]
UNLOADED_RADIUS = 316.5
WIDTH = 205.0
[OPERATING_CONDITIONS]
NOMPRES = 2.2e-4        $ kN/mm^2 (no PRESSURE entry: force / length^2)
[VERTICAL]
VERTICAL_DAMPING = 0.05 $ kN ms / mm = 50 N s/m
[INERTIA]
BELT_MASS = 7250.0
BELT_IYY = 6.0e8        $ g mm^2 = 0.6 kg m^2
[STRUCTURAL]
FREQ_LONG = 0.077       $ 1/ms = 77 Hz
"""
    (tmp_path / "u.tir").write_text(text)
    p, rep = tir_parameters(tmp_path / "u.tir")
    base = load_parameter_set()
    assert p.b == pytest.approx(0.205, rel=1e-14) and p.p0 == pytest.approx(2.2e5, rel=1e-14)
    assert p.c_bz == pytest.approx(50.0, rel=1e-14) and p.m_b == pytest.approx(7.25, rel=1e-14)
    assert p.I_by == pytest.approx(0.6, rel=1e-14)
    assert p.R == pytest.approx(0.3165 - base.h0, rel=1e-14)
    assert p.k_bx == pytest.approx(7.25 * (2 * math.pi * 77.0) ** 2, rel=1e-12)


def test_mf_file_report_says_what_was_used_mapped_and_ignored():
    p, rep = tir_parameters(MF_EXAMPLE)
    assert rep.format == "MF 6.1 (MF-Swift)"
    used = {u["entry"] for u in rep.used}
    assert used == {"[DIMENSION] WIDTH", "[OPERATING_CONDITIONS] NOMPRES", "[VERTICAL] VERTICAL_DAMPING",
                    "[INERTIA] BELT_MASS", "[INERTIA] BELT_IYY"}
    mapped = {m["entry"]: m["parameter"] for m in rep.mapped}
    assert mapped["[DIMENSION] UNLOADED_RADIUS"] == "R" and mapped["[STRUCTURAL] FREQ_LONG"] == "k_bx"
    assert p.k_btheta == pytest.approx(0.60 * (2 * math.pi * 58.0) ** 2, rel=1e-14)    # FREQ_WINDUP = 58 Hz
    targets = {t["entry"] for t in rep.targets}
    assert {"[LATERAL_COEFFICIENTS] PKY1", "[LONGITUDINAL_COEFFICIENTS] PKX1", "[VERTICAL] FNOMIN"} <= targets
    ignored = {i["entry"] for i in rep.ignored}
    assert {"[LONGITUDINAL_COEFFICIENTS] PCX1", "[DIMENSION] RIM_RADIUS", "[SHAPE] table (4 rows)"} <= ignored
    assert "k_Es" in rep.from_base and "m_b" not in rep.from_base
    every = len(rep.used) + len(rep.mapped) + len(rep.targets) + len(rep.ignored) - 1      # the table row
    assert every == sum(1 for (s, k) in read_tir(MF_EXAMPLE).entries if s not in ("UNITS", "MDI_HEADER")
                        and k not in ("FILE_TYPE", "FILE_VERSION", "FILE_FORMAT"))


def _ring_file(tmp_path, edit) -> Path:
    path = write_tir(load_parameter_set(), tmp_path / "set.tir")
    path.write_text(edit(path.read_text()))
    return path


@pytest.mark.parametrize("edit, expected", [
    (lambda t: t.replace("\nk_bz ", "\nk_bzz"), r"set\.tir:\d+: \[RING_MODEL\] K_BZZ: unknown ring parameter "
                                               r"'K_BZZ'; did you mean 'k_bz'\?"),
    (lambda t: t.replace("BELT_MASS ", "BELT_MAS  "), r"set\.tir:\d+: \[INERTIA\] BELT_MAS: unknown entry "
                                                      r"'BELT_MAS'; did you mean 'BELT_MASS'\?"),
    (lambda t: t.replace("'meter'", "'milimeter'"), r"set\.tir:\d+: \[UNITS\] LENGTH = 'milimeter' is not a known "
                                                    r"length unit .*did you mean 'millimeter'\?"),
    (lambda t: t.replace("[RING_MODEL]\n", "[RING_MODEL]\nmu = 0.9\n"), r"set\.tir:\d+: \[RING_MODEL\] MU is given "
                                                                        r"twice \(first on line \d+\)"),
    (lambda t: t.replace("UNLOADED_RADIUS          = 0.3325", "UNLOADED_RADIUS          = 0.34"),
     r"set\.tir:\d+: \[DIMENSION\] UNLOADED_RADIUS = 0.34 m disagrees with the \[RING_MODEL\] parameters"),
    (lambda t: t.replace("BELT_MASS                = 6.9", "BELT_MASS                = -6.9"),
     r"set\.tir:\d+: \[INERTIA\] BELT_MASS: parameter 'm_b' = -6.9 kg is outside the allowed range"),
    (lambda t: t.replace("[RING_MODEL]\n", "[RING_MODEL]\nthis line is wrong\n"),
     r"set\.tir:\d+: \[RING_MODEL\] 'this line is wrong' is not an entry 'KEY = value'"),
    (lambda t: t.replace("\nk_u ", "\n$k_u "), r"set\.tir: missing parameter\(s\): k_u"),
])
def test_a_bad_file_names_file_line_entry_and_a_close_name(tmp_path, edit, expected):
    path = _ring_file(tmp_path, edit)
    with pytest.raises(TirError, match=expected):
        load_parameter_set(str(path))


def test_missing_file_names_the_absolute_path(tmp_path):
    with pytest.raises(TirError, match=r"does not exist .*relative to the current working directory"):
        load_parameter_set(str(tmp_path / "nope.tir"))


def test_a_tir_path_works_where_a_parameter_set_is_named(tmp_path):
    """The model's load search takes a .tir path like a TOML or a built-in name (the same loader as scenario files
    and the FMU's parameter_set: load_parameter_set)."""
    import tire_fmu

    path = write_tir(load_parameter_set("thesis_205_55R16_ga"), tmp_path / "ga.tir")
    z_tir = tire_fmu.axle_height_for_load(4000.0, speed=10.0, parameter_set=str(path))
    z_set = tire_fmu.axle_height_for_load(4000.0, speed=10.0, parameter_set="thesis_205_55R16_ga")
    assert z_tir == z_set


def test_the_fmus_initialisation_takes_a_tir_path(tmp_path):
    """The checks of fmi2ExitInitializationMode (the FMU's TireInstance) on a .tir path: the same static state as
    the set it was exported from, and a missing file is a clear failure."""
    from tire_fmu.simulation.validate import check_parameters

    path = write_tir(load_parameter_set("thesis_205_55R16_ga"), tmp_path / "ga.tir")
    ok, message, _ = check_parameters(str(path))
    ok_set, message_set, _ = check_parameters("thesis_205_55R16_ga")
    assert ok and ok_set and message.split("initialises:")[1] == message_set.split("initialises:")[1]
    ok, message, _ = check_parameters(str(tmp_path / "missing.tir"))
    assert not ok and "does not exist" in message


@pytest.mark.slow
def test_fmu_parameter_set_string_takes_a_tir_path(tmp_path):
    """Through the FMU (fmpy): parameter_set = a .tir path gives the outputs of the set it came from, bit for bit."""
    from fmpy import simulate_fmu

    import tire_fmu
    from tire_fmu.simulation.fmu_cache import ensure_fmu

    path = write_tir(load_parameter_set("thesis_205_55R16_ga"), tmp_path / "ga.tir")
    z = tire_fmu.axle_height_for_load(4000.0, speed=10.0, parameter_set="thesis_205_55R16_ga")
    runs = [simulate_fmu(str(ensure_fmu()), stop_time=0.02, output_interval=1e-3, output=["Fz", "Fx"],
                         start_values={"axle_z": z, "speed": 10.0, "parameter_set": ps})
            for ps in (str(path), "thesis_205_55R16_ga")]
    assert runs[0]["Fz"][-1] == pytest.approx(4000.0, rel=1e-3)
    assert (runs[0]["Fz"] == runs[1]["Fz"]).all() and (runs[0]["Fx"] == runs[1]["Fx"]).all()


def test_every_parameter_unit_has_its_dimensions():
    """A .tir file converts every ring parameter by its unit's dimensions: a parameter added with a unit the reader
    does not know (issue 24's kg.m and rad did) would fail to export."""
    from tire_fmu.parameters import PARAMETER_SPECS
    from tire_fmu.parameters.tir import DIMENSIONS
    assert {s.unit for s in PARAMETER_SPECS.values()} <= set(DIMENSIONS)
