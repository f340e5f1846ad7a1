"""``tire-fmu identify tir``: the MF 6.1 evaluation of a property file and the ring fitted to it."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from tire_fmu.cli.main import main
from tire_fmu.parameters import load_parameter_set
from tire_fmu.parameters.tir import read_tir, tir_parameters
from tire_fmu.studies.identify.mf61 import MFFile
from tire_fmu.studies.identify.tir import _residuals, file_quantities, fit_tir, ring_quantities

MF_EXAMPLE = Path(__file__).parents[1] / "parameters" / "data" / "mf61_205_55R16_example.tir"


def test_mf61_quantities_by_hand():
    """Eqs. (4.E15), (4.E25) and the MF 6.1 relaxation lengths K / C, with the example's coefficients typed here
    (PKX1..3 = 21.0, 13.7, -0.41; PKY1, PKY2, PKY4 = -15.3, 1.72, 2.0; C_x = 358 kN/m, C_y = 152 kN/m; F_z0 = 4 kN;
    INFLPRES = NOMPRES): exact to rounding."""
    mf = MFFile(read_tir(MF_EXAMPLE))
    for fz in (2000.0, 4000.0, 6000.0):
        dfz = (fz - 4000.0) / 4000.0
        kx = fz * (21.0 + 13.7 * dfz) * math.exp(-0.41 * dfz)
        ky = 15.3 * 4000.0 * math.sin(2.0 * math.atan(fz / (1.72 * 4000.0)))
        assert mf.slip_stiffness(fz) == pytest.approx(kx, rel=1e-14)
        assert mf.cornering_stiffness(fz) == pytest.approx(ky, rel=1e-14)
        assert mf.relaxation_lengths(fz) == pytest.approx((kx / 358000.0, ky / 152000.0), rel=1e-14)
    assert mf.vertical_stiffness() == 210000.0


def test_mf61_pressure_terms(tmp_path):
    """dp_i = (INFLPRES - NOMPRES) / NOMPRES enters (4.E15) as 1 + PPX1 dp_i + PPX2 dp_i^2, (4.E25) through PPY1 and
    PPY2, and the vertical stiffness as 1 + PFZ1 dp_i (coefficients typed from the example file)."""
    text = MF_EXAMPLE.read_text().replace("INFLPRES                 = 220000", "INFLPRES                 = 264000")
    (tmp_path / "p.tir").write_text(text)
    mf, dpi = MFFile(read_tir(tmp_path / "p.tir")), 0.2
    assert mf.slip_stiffness(4000.0) == pytest.approx(4000.0 * 21.0 * (1 - 0.35 * dpi + 0.38 * dpi ** 2), rel=1e-14)
    ky = 15.3 * 4000.0 * (1 - 0.63 * dpi) * math.sin(2.0 * math.atan(1.0 / (1.72 * (1 - 0.065 * dpi))))
    assert mf.cornering_stiffness(4000.0) == pytest.approx(ky, rel=1e-14)
    assert mf.vertical_stiffness() == pytest.approx(210000.0 * (1 + 0.7 * dpi), rel=1e-14)


def test_a_missing_coefficient_names_itself_and_a_close_spelling(tmp_path):
    (tmp_path / "t.tir").write_text(MF_EXAMPLE.read_text().replace("PKY1    ", "PKY_1   "))
    with pytest.raises(ValueError, match=r"needs 'PKY1', which the file does not have; did you mean 'PKY_1' "
                                         r"\(line \d+\)\?"):
        MFFile(read_tir(tmp_path / "t.tir")).cornering_stiffness(4000.0)


def test_tir_read_prints_the_report(capsys):
    assert main(["tir", "read", str(MF_EXAMPLE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["report"]["format"] == "MF 6.1 (MF-Swift)" and out["parameters"]["m_b"] == 7.25


def test_tir_export_writes_a_loadable_file_with_the_rings_vertical_stiffness(tmp_path, capsys):
    path = tmp_path / "ga.tir"
    assert main(["tir", "export", "thesis_205_55R16_ga", str(path)]) == 0
    assert load_parameter_set(str(path)) == load_parameter_set("thesis_205_55R16_ga")
    k = read_tir(path).find("VERTICAL_STIFFNESS").value
    assert 1.5e5 < k < 3.0e5          # the ring's 200-230 N/mm of Table 3.2 (the GA set is a little softer)
    assert main(["tir", "export", "thesis_205_55R16_ga", str(tmp_path / "ga.toml")]) == 2


@pytest.mark.slow
def test_fit_to_the_mf61_example_is_a_least_squares_optimum_and_matches_the_fmu():
    """The fitted ring: the vertical stiffness at FNOMIN within 0.1 % (measured +0.010 %: its residual is weighted
    10x, VERTICAL_WEIGHT, and the foundation factor is free), BELT_MASS / BELT_IYY / FREQ_WINDUP exact (taken
    from the file), and an optimum of its cost: moving k_tx or k_bx by +-2 % raises the sum of squares.  Through
    the FMU the fitted set gives the Python route's C_Falpha and vertical stiffness bit for bit."""
    res = fit_tir(MF_EXAMPLE, fmu_check=True)
    r = res.report
    assert abs(r["vertical_stiffness_N_per_m"]["relative_error"]) < 1e-3
    for key in ("belt_mass_kg", "belt_iyy_kg_m2", "freq_windup_Hz"):
        assert r[key]["relative_error"] == pytest.approx(0.0, abs=1e-12)
    chk = r["fmu_check"]
    for key in ("cornering_stiffness_N_per_rad", "vertical_stiffness_N_per_m", "contact_length_m"):
        assert chk[key]["fmu"] == chk[key]["python"], key
    p = res.params
    mf = MFFile(read_tir(MF_EXAMPLE))
    loads = r["loads_N"]
    target = file_quantities(mf, loads)

    def cost(q):
        return float(np.sum(_residuals(ring_quantities(q, loads, r["speed_m_per_s"]), target) ** 2))

    best = cost(p)
    assert best == pytest.approx(float(np.sum(np.array(r["fit"]["residuals"]) ** 2)), rel=1e-9)
    for name in ("k_tx", "k_bx"):
        for f in (0.98, 1.02):
            assert cost(p.replace(**{name: getattr(p, name) * f})) > best, (name, f)
    # the fitted file is a loadable set: its .tir export reads back as the same tire
    start, _ = tir_parameters(MF_EXAMPLE)
    assert p.m_b == start.m_b and p.R == start.R


def test_ring_slip_stiffness_is_the_slip_sweeps():
    """The fit's C_Fkappa route (the brush closed form at free rolling) against the slip sweep scenario's measured
    figures for the identified set at 2 / 4 / 6 kN, 60 km/h (`tire-fmu run scenarios/slip_sweep.toml --backend
    python`: 33467.6 / 78747.1 / 134113.9 N).  Before issue 24 the two agreed to 3e-6; the closed form leaves out the
    friction law's slope d mu / d v_s (issue 24, physics/friction.py) at the free-rolling sliding speed, which moves
    F_max with kappa: measured -3.0e-4 / +2e-5 / +3.3e-4, so 5e-4 here."""
    from tire_fmu.studies.identify.tir import slip_stiffness

    p = load_parameter_set()
    for load, measured in ((2000.0, 33467.6), (4000.0, 78747.1), (6000.0, 134113.9)):
        assert slip_stiffness(p, load, 60 / 3.6) == pytest.approx(measured, rel=5e-4)


@pytest.mark.slow
def test_identify_tir_cli_writes_loadable_sets_and_the_json(tmp_path, capsys):
    """``tire-fmu identify tir FILE.tir``: the TOML and the .tir it writes are the same loadable set, and the JSON
    has every quantity beside the file's own value under the issue's keys."""
    out = tmp_path / "id"
    assert main(["identify", "tir", str(MF_EXAMPLE), "--out", str(out), "--no-fmu-check", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["tir"] == str(out / "identify_tir.tir")
    assert load_parameter_set(str(out / "identify_tir.tir")) == load_parameter_set(str(out / "identify_tir.toml"))
    report = json.loads((out / "identify_tir.json").read_text())
    for key in ("vertical_stiffness_N_per_m", "slip_stiffness_N", "cornering_stiffness_N_per_rad"):
        assert set(report[key]) == {"file", "ring", "relative_error"}
    assert set(report["relaxation_length_m"]) == {"longitudinal", "lateral"}
    assert report["loads_N"] == [2000.0, 4000.0, 6000.0]
    assert main(["identify", "static", str(MF_EXAMPLE)]) == 2          # a file only for tir
