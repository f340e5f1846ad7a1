"""Effective rolling radius from the footprint's belt kinematics (tire_fmu/models/rolling_radius.py, issue 24)."""

import math

import numpy as np
import pytest

from tire_fmu.models.rolling_radius import (FIT_DEFLECTIONS, kinematic_points, kinematic_radius, law,
                                            rolling_radius_law)
from tire_fmu.scenarios import load_scenario, runner_module
from tire_fmu.scenarios.output import jsonable


def test_radial_spokes_give_the_textbook_radius():
    # an undeformed ring (u = v = beta = 0): the tips stand on radial spokes, x* = R_l tan(phi), and the brush's
    # zero-force radius of a symmetric footprint is the chord R_l tan(phi_c) / phi_c (closed form, exact) ...
    R, R_l, phi_c = 0.32, 0.3235, math.radians(8.0)
    phi = np.linspace(-phi_c, phi_c, 17)
    R_e = kinematic_radius(phi, np.zeros((17, 3)), R, R_l)
    assert R_e == pytest.approx(R_l * math.tan(phi_c) / phi_c, rel=1e-14)
    # ... which is R_0 - rho / 3 to O(phi_c^4) for a rigid wheel of radius R_0 pressed by rho (Pacejka, Tire and
    # Vehicle Dynamics, 3rd ed., Sec. 7.2.1): R_0 = R_l / cos(phi_c)
    R_0 = R_l / math.cos(phi_c)
    assert R_e - (R_0 - (R_0 - R_l) / 3) == pytest.approx(0.0, abs=R_0 * phi_c ** 4)
    with pytest.raises(ValueError, match=">= 2 contact nodes"):
        kinematic_radius(phi[:1], np.zeros((1, 3)), R, R_l)


def test_the_law_describes_the_model_kinematics(params):
    Fz, Re = kinematic_points(params)
    coeffs = rolling_radius_law(params)
    assert coeffs[0] == params.R + params.h0 and law(0.0, *coeffs) == params.R + params.h0   # R_e(0) = R_0
    # the node sums jump by about +-0.4 mm as nodes enter the footprint (1 degree spacing); the smooth law stays
    # within that of every point (measured: rms 0.27 mm, largest 0.50 mm)
    assert len(Fz) >= len(FIT_DEFLECTIONS) - 2
    assert np.max(np.abs(Re - law(Fz, *coeffs))) < 0.6e-3
    # between the loaded and the free radius at 2-7 kN (the field's expectation, Pacejka Sec. 7.2.1)
    R_0 = params.R + params.h0
    for F, rho in zip(Fz, FIT_DEFLECTIONS):
        if 2000.0 <= F <= 7000.0:
            assert R_0 - rho < law(F, *coeffs) < R_0


def test_full_model_free_rolling_spin_agrees_with_the_law(tmp_path):
    # the second route: the full model's steady free rolling (V / omega of its static state, the spin the brush,
    # the rolling moments and the sidewall settle to) against the law the brush uses; they differ by the slip
    # that balances the rolling moments, kappa = F_slip / C_x ~ 1e-3 (V / omega = R_e / (1 + kappa))
    path = tmp_path / "rr.toml"
    path.write_text("name = 'rr'\nkind = 'rolling_radius'\n[rig]\nloads_N = [2000.0, 7000.0]\nspeed_kmh = 60.0\n")
    spec = load_scenario(path)
    s = jsonable(runner_module(spec["kind"]).run(spec, tmp_path, "rr", backend="python"))
    for key in ("loads_N", "effective_radius_m", "loaded_radius_m", "free_radius_m"):
        assert key in s
    for e, k, r in zip(s["effective_radius_m"], s["kinematic_radius_m"], s["loaded_radius_m"]):
        assert abs(e / k - 1.0) < 1.5e-3          # measured: 1.2e-3 at 2 kN, 0.8e-3 at 7 kN
        assert e < k                               # free rolling brakes a little (rolling resistance): kappa < 0
        assert r < e < s["free_radius_m"]
