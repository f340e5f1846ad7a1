"""Scenario pressure_sweep and the pressure-dependent sidewall (issue 24, item 4; tire_fmu/parameters/pressure.py)."""

import pytest
from validation_runs import run_cli_fmu, run_python, same_numbers, shortened

from tire_fmu.models.statics import ring_deflection_for_load
from tire_fmu.parameters import ParameterError
from tire_fmu.parameters.pressure import SIDEWALL_STIFFNESSES, at_inflation_pressure, sidewall_factor

THREE = {"pressure_factors = [0.8, 0.9, 1.0, 1.1, 1.2]": "pressure_factors = [0.8, 1.0, 1.2]"}
TENSION_ONLY = {**THREE, "sidewall_pressure_share = -1.0": "sidewall_pressure_share = 0.0"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("pressure_sweep")
    membrane = shortened("pressure_sweep", tmp, THREE)
    (tmp / "tension").mkdir()
    tension = shortened("pressure_sweep", tmp / "tension", TENSION_ONLY)
    return run_python(membrane, tmp / "python"), run_cli_fmu(membrane, tmp / "fmu"), run_python(tension, tmp / "t")


def test_fmu_run_writes_the_issue_keys_and_agrees_with_python(runs):
    py, fmu, _ = runs
    same_numbers(py, fmu, ("pressures_Pa", "stiffness_N_per_mm", "stiffness_change_at_plus_20pct"))
    assert fmu["pressures_Pa"] == pytest.approx([1.68e5, 2.1e5, 2.52e5], rel=1e-12)


def test_nominal_pressure_is_todays_tire(runs, params):
    # at p0 = p_ref the set is returned as it is (the same object): every figure at 2.1 bar unchanged, bit for bit;
    # the stiffness is the speed_stiffness scenario's 224.87 N/mm at 4 kN, 60 km/h (README, "Validation scenarios";
    # 224.7 before issue 24's R_e(F_z) and road-frame Coulomb limit moved the rolling contact)
    assert at_inflation_pressure(params) is params and sidewall_factor(params) == 1.0
    py, _, tension = runs
    assert py["stiffness_N_per_mm"][1] == tension["stiffness_N_per_mm"][1]
    assert py["stiffness_N_per_mm"][1] == pytest.approx(224.87, abs=0.05)


def test_stiffness_change_against_mf61_and_the_tension_alone(runs):
    # MF 6.1 (PFZ1 = 0.71 of its example set): +-14.2 % at +-20 %.  The membrane sidewall (share 1) gives +15.5 /
    # -16.4 % (measured); tolerance 2.5 points about MF 6.1's.  The ring tension alone (share 0, the thesis's model)
    # gives +4.2 / -4.9 % in the scenario's tangent stiffness (the review's +4.5 / -5.2 % is a 400 N secant at rest,
    # the next test); within 1 point of the review's.  The curve is piecewise smooth (nodes enter the footprint), so
    # a tangent and a secant differ by a few tenths of a point
    py, _, tension = runs
    assert py["mf61_stiffness_change_at_20pct"] == pytest.approx(0.142)
    assert py["stiffness_change_at_plus_20pct"] == pytest.approx(0.142, abs=0.025)
    assert py["stiffness_change_at_minus_20pct"] == pytest.approx(-0.142, abs=0.025)
    assert tension["stiffness_change_at_plus_20pct"] == pytest.approx(0.045, abs=0.01)
    assert tension["stiffness_change_at_minus_20pct"] == pytest.approx(-0.052, abs=0.01)
    assert py["contact_length_mm"][0] > py["contact_length_mm"][1] > py["contact_length_mm"][2]


def test_flexible_ring_alone_gives_the_same_change(runs, params):
    # second route: by modelling choice 2 the whole model's static stiffness is the flexible ring's, so the flexible
    # ring alone at rest with the sidewall at +-20 % (statics, a +-56 N difference at 4 kN, the force step of the
    # scenario's +-0.25 mm) changes by the same fraction: measured within 3e-4 of the FMU's tangent stiffness at
    # 60 km/h; tolerance 2e-3.  The ring's tension alone as a 400 N secant: the review's +4.5 / -5.2 % (within 0.1
    # point; measured +4.48 / -5.17 %)
    def k(p, load=4000.0, d=56.0):
        return 2 * d / (ring_deflection_for_load(p, load + d) - ring_deflection_for_load(p, load - d))
    py, _, _ = runs
    k0 = k(params)
    for f, key in ((1.2, "stiffness_change_at_plus_20pct"), (0.8, "stiffness_change_at_minus_20pct")):
        assert k(at_inflation_pressure(params.replace(p0=f * params.p_ref))) / k0 - 1 == pytest.approx(py[key], abs=2e-3)
    k0 = k(params, d=200.0)
    for f, review in ((1.2, 0.045), (0.8, -0.052)):
        tension = at_inflation_pressure(params.replace(p0=f * params.p_ref, sidewall_pressure_share=0.0))
        assert k(tension, d=200.0) / k0 - 1 == pytest.approx(review, abs=1e-3)


def test_sidewall_law_and_bad_pressure(params):
    q = at_inflation_pressure(params.replace(p0=2.52e5, sidewall_pressure_share=0.5))
    for name in SIDEWALL_STIFFNESSES:
        assert getattr(q, name) == pytest.approx(getattr(params, name) * 1.1, rel=1e-15)
    assert (q.c_bz, q.k_Es, q.k_tx, q.p0) == (params.c_bz, params.k_Es, params.k_tx, 2.52e5)
    with pytest.raises(ParameterError, match="'p0' = 0 Pa leaves no sidewall"):
        at_inflation_pressure(params.replace(p0=0.0))
