"""Issue 24 terms of the rigid ring: the contact's vertical damper and the belt's static imbalance.

Closed forms: the damper adds F_d = -c_cz (v_z - v_road) to the belt's vertical equation (Eq. 3.111), kept so that
the total contact force is >= 0; the imbalance adds its centrifugal force U omega_b^2 (sin, cos)(angle).  The
Jacobian of both against central differences (the helper of test_rigid_ring.py)."""

import math

import numpy as np
import pytest
from test_rigid_ring import assert_jacobian_matches_finite_differences, contact_of

from tire_fmu.physics.rigid_ring import RigidRing

Y = np.array([1e-4, -2e-3, 0.3, -0.1, 1e-3, 31.0, 30.5, -20.0, 40.0])
ARGS = (0.2, -0.05, 10.0, 50.0)                      # vxa, vza, V, T


class _With:
    """A ring whose right-hand side takes the road velocity and rim angle (the helper passes positional args)."""

    def __init__(self, ring, **kw):
        self.ring, self.kw = ring, kw

    def rhs_and_jacobian(self, y, *args):
        return self.ring.rhs_and_jacobian(y, *args, **self.kw)


def _ring(params, **changes):
    return RigidRing(params.replace(**changes), params.R, gravity=9.81, airborne_time=5e-4)


def test_contact_damper_is_minus_c_times_the_deflection_rate(params):
    # the difference of f[3] with and without the damper is -c_cz (v_z - v_road) / m_b (exact up to round-off)
    c = contact_of(Y[1])
    base = _ring(params, c_cz=0.0).rhs_and_jacobian(Y, *ARGS, c, vroad=0.03)[0]
    f = _ring(params, c_cz=400.0).rhs_and_jacobian(Y, *ARGS, c, vroad=0.03)[0]
    assert (f[3] - base[3]) * params.m_b == pytest.approx(-400.0 * (Y[3] - 0.03), rel=1e-9)
    assert np.array_equal(np.delete(f, 3), np.delete(base, 3))
    # airborne: no damper
    air = contact_of(Y[1], n=0)
    assert np.array_equal(_ring(params, c_cz=400.0).rhs_and_jacobian(Y, *ARGS, air)[0],
                          _ring(params, c_cz=0.0).rhs_and_jacobian(Y, *ARGS, air)[0])


def test_contact_damper_never_pulls_the_road(params):
    # the belt rising fast: -c (v_z - v_road) would exceed the elastic force; the total contact force is then 0
    y = Y.copy()
    y[3] = 50.0
    c = contact_of(y[1])
    f = _ring(params, c_cz=400.0).rhs_and_jacobian(y, *ARGS, c)[0]
    f_none = _ring(params, c_cz=0.0).rhs_and_jacobian(y, *ARGS, c)[0]
    assert (f[3] - f_none[3]) * params.m_b == pytest.approx(-c.Fz, rel=1e-9)


def test_imbalance_force_is_u_omega_squared_outward(params):
    U, psi, phase = 0.02, 0.7, 0.4
    c = contact_of(Y[1])
    f = _ring(params, imbalance=U, imbalance_angle=phase).rhs_and_jacobian(Y, *ARGS, c, psi=psi)[0]
    base = _ring(params).rhs_and_jacobian(Y, *ARGS, c, psi=psi)[0]
    angle = psi + Y[4] + phase                       # rim angle + theta_r + the imbalance's angle on the belt
    force = U * Y[5] ** 2 * np.array([math.sin(angle), math.cos(angle)])
    assert (f[2:4] - base[2:4]) * params.m_b == pytest.approx(force, rel=1e-9)
    # without a rim angle (the linearised modes): no forcing
    assert np.array_equal(_ring(params, imbalance=U).rhs_and_jacobian(Y, *ARGS, c)[0], base)


@pytest.mark.parametrize("vz", [-0.1, 50.0])        # in contact, and where the damper would pull (lift-off)
def test_jacobian_with_damper_and_imbalance(params, vz):
    y = Y.copy()
    y[3] = vz
    ring = _With(_ring(params, c_cz=400.0, imbalance=0.02, imbalance_angle=0.4), vroad=0.03, psi=0.7)
    assert_jacobian_matches_finite_differences(ring, y, ARGS, 20, rel_step=1e-6, rtol=1e-6)
