"""The friction law of the slip forces (tire_fmu/physics/friction.py, issue 24): closed-form values, derivatives,
the neutral law, and the rigid ring's Jacobian with the law and the rolling-radius law active."""

import math

import numpy as np
import pytest
from jacobian_checks import assert_jacobian_matches_differences

from tire_fmu.parameters import load_parameter_set
from tire_fmu.physics.friction import MIN_LOAD_FACTOR, friction_coefficient
from tire_fmu.physics.rigid_ring import ContactForces, RigidRing

LAW = dict(mu0=1.0, r_k=0.6, v_mu=6.0, c_fz=-0.05, Fz0=4000.0)


def mu(Fz, v, **kw):
    return friction_coefficient(**{**LAW, **kw}, Fz=Fz, v_s=v)


def test_closed_form_values():
    # the module docstring's law, term by term
    assert mu(4000.0, 0.0).mu == 1.0                                        # static at the nominal load
    assert mu(4000.0, 6.0).mu == pytest.approx(0.6 + 0.4 / math.e, rel=1e-15)   # one decay speed
    assert mu(4000.0, -6.0).mu == mu(4000.0, 6.0).mu                        # |v_s|
    assert mu(4000.0, 1e4).mu == pytest.approx(0.6, rel=1e-12)              # kinetic limit
    assert mu(8000.0, 0.0).mu == pytest.approx(0.95, rel=1e-15)             # dfz = 1: 1 + c_Fz
    assert mu(2000.0, 0.0).mu == pytest.approx(1.025, rel=1e-15)
    # a load slope steep enough to reach the floor keeps mu positive
    assert mu(1e5, 0.0, c_fz=-0.5).mu == pytest.approx(MIN_LOAD_FACTOR, rel=1e-15)


def test_derivatives_match_finite_differences():
    for Fz, v in ((3000.0, 2.0), (6000.0, -5.0), (4500.0, 20.0)):
        m = mu(Fz, v)
        e = 1e-3
        assert m.dFz == pytest.approx((mu(Fz + e, v).mu - mu(Fz - e, v).mu) / (2 * e), rel=1e-7)
        assert m.dv == pytest.approx((mu(Fz, v + e).mu - mu(Fz, v - e).mu) / (2 * e), rel=1e-7)


def test_neutral_law_is_the_constant_mu_bit_for_bit():
    for Fz, v in ((100.0, 0.0), (4000.0, 3.0), (9000.0, -30.0)):
        assert friction_coefficient(0.83, 1.0, 6.0, 0.0, 4000.0, Fz, v) == (0.83, 0.0, 0.0)


def _contact(dz, K=-2.0e5):
    return ContactForces(Fz=3500.0 + K * dz, Fxn=-40.0, My=-9.0, length=0.11, K=K, n=19)


@pytest.mark.parametrize("Fs, slip", [(2000.0, 0.02), (9000.0, 0.25), (-9500.0, -0.4)])
def test_rigid_ring_jacobian_with_the_friction_and_rolling_radius_laws(Fs, slip):
    # the analytic Jacobian (incl. the new dF/dv_s and dR_e/dF_z entries) against central differences
    p = load_parameter_set()
    ring = RigidRing(p, p.R, gravity=0.0, airborne_time=5e-4, rolling_radius=(0.3325, 0.0076, 1e-3, -4.5e-7))
    V = 16.0
    y = np.array([1e-4, -2e-4, 0.01, 0.0, -1e-3, V * (1 + slip) / 0.324, V / 0.324, -40.0, Fs])
    J = assert_jacobian_matches_differences(ring, y, V, _contact)
