"""The whole contact force in one friction circle (issue 22, ``rigid_ring.combined_tread_force_kernel``): the in-plane
tread force, nominal part included, takes the rest of the circle that the out-of-plane footprint's F_y leaves, at the
friction law's mu of the combined sliding speed hypot(v_s, V_y) (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012,
Sec. 3.3: one Coulomb limit on the resultant shear); zero lateral inputs leave it bit-identical; the Jacobian with the
clip active matches central differences; the footprint brush carries the nominal force as element shear."""

import math

import numpy as np
import pytest
from jacobian_checks import assert_jacobian_matches_differences

from tire_fmu.parameters import load_parameter_set
from tire_fmu.parameters.out_of_plane import derive_out_of_plane
from tire_fmu.physics.friction import friction_coefficient
from tire_fmu.physics.out_of_plane import footprint_forces, nominal_shear_kernel, parabolic_footprint
from tire_fmu.physics.rigid_ring import (P_FXS, P_FYL, P_VSY, ContactForces, RigidRing,
                                         combined_tread_force_kernel, tread_force_kernel)

V = 16.0


def _ring(p=None):
    p = p or load_parameter_set()
    return RigidRing(p, p.R, gravity=0.0, airborne_time=5e-4, rolling_radius=(0.3325, 0.0076, 1e-3, -4.5e-7))


def _mu(p, Fz, v):
    return friction_coefficient(p.mu, p.mu_kinetic_ratio, p.mu_decay_speed, p.mu_load_slope, p.F_z0, Fz, v).mu


@pytest.mark.parametrize("F_s", [-12000.0, -2500.0, 900.0, 15000.0])
def test_zero_lateral_inputs_are_the_pure_tread_force_bit_for_bit(F_s):
    pv = _ring().pv
    assert pv[P_FXS] == 1.0 and pv[P_FYL] == 0.0 and pv[P_VSY] == 0.0
    for v_s in (-3.0, -0.02, 0.0, 0.4):
        assert combined_tread_force_kernel(pv, -40.0, F_s, 3900.0, 20.0, v_s) == tread_force_kernel(
            pv, -40.0, F_s, 3900.0, 20.0, v_s)


@pytest.mark.parametrize("law", [True, False])
def test_resultant_is_clipped_to_the_circle_of_the_combined_sliding_speed(law):
    """|F_x| = sqrt((mu F_z)^2 - F_y^2) to rounding (1e-12 relative) where the scaled tread force would exceed the
    circle, with mu(F_z, hypot(v_s, V_y)); inside the circle F_x is s (F_cx + F_slip) of the pure force at that mu."""
    p = load_parameter_set() if law else load_parameter_set(mu_kinetic_ratio=1.0, mu_load_slope=0.0)
    pv = _ring(p).pv.copy()
    Fz, v_s, v_y, F_y = 3900.0, -2.2, -1.3, 2500.0
    pv[[P_FXS, P_FYL, P_VSY]] = (0.9, F_y, v_y)
    mu = _mu(p, Fz, math.hypot(v_s, v_y))
    for F_s in (-30000.0, -9000.0):                             # saturated: clipped to the circle
        Fx = combined_tread_force_kernel(pv, -40.0, F_s, Fz, 20.0, v_s)[0]
        assert Fx == pytest.approx(-math.sqrt((mu * Fz) ** 2 - F_y ** 2), rel=1e-12)
    F_s = -800.0                                                # small slip: the scaled pure force, inside
    Fx = combined_tread_force_kernel(pv, -40.0, F_s, Fz, 20.0, v_s)[0]
    pure = pv.copy()
    pure[[P_FXS, P_FYL, P_VSY]] = (1.0, 0.0, 0.0)
    assert Fx == 0.9 * tread_force_kernel(pure, -40.0, F_s, Fz, 20.0, math.hypot(v_s, v_y))[0]
    assert math.hypot(Fx, F_y) < mu * Fz


@pytest.mark.parametrize("Fs, slip, F_y, clipped", [(-9500.0, -0.3, 2600.0, True), (3000.0, 0.03, 2600.0, False),
                                                     (12000.0, 0.25, 2600.0, True), (1500.0, 0.01, 300.0, False)])
def test_rigid_ring_jacobian_with_the_friction_circle(Fs, slip, F_y, clipped):
    """The analytic Jacobian with the clip active (large slips at F_y = 2.6 kN) or the scaled force inside the circle,
    the combined sliding speed and the friction and rolling-radius laws, against central differences (the tolerance
    of test_friction.py)."""
    ring = _ring()
    ring.pv[[P_FXS, P_FYL, P_VSY]] = (0.85, F_y, -1.1)

    def contact(dz, K=-2.0e5):
        return ContactForces(Fz=3500.0 + K * dz, Fxn=-40.0, My=-9.0, length=0.11, K=K, n=19)

    y = np.array([1e-4, -2e-4, 0.01, 0.0, -1e-3, V * (1 + slip) / 0.324, V / 0.324, -40.0, Fs])
    J = assert_jacobian_matches_differences(ring, y, V, contact)
    assert (J[2, 8] == 0.0) == clipped                      # on the circle F_x does not follow the brush state F_s


def test_nominal_force_is_element_shear_of_the_footprint():
    """The nominal force spread in proportion to the pressure sums to F_cx (1e-12); pure longitudinal slip keeps
    F_x = F_x^pure exactly; in full sliding the footprint's |F_x| is mu F_z whatever F_cx (the in-plane budget
    mu F_z - sgn(F_s) F_cx, Eq. 3.104's force first), and under side slip the nominal shear takes its part of each
    element's circle: a resisting F_cx (rolling resistance, -300 N here) lowers F_y when braking or free rolling
    and raises it when driving (it cancels part of the elements' driving shear), and |(F_x, F_y)| <= mu F_z
    (1e-12)."""
    q = derive_out_of_plane()
    Fz, a = 4000.0, 0.0512
    fp = parabolic_footprint(Fz, a, 64)
    fx0 = np.empty(64)
    nominal_shear_kernel(-300.0, fp.fz, fx0)
    assert fx0.sum() == pytest.approx(-300.0, rel=1e-12)
    with_cx = fp._replace(fx=fx0)
    kw = dict(mu=q.mu, c_py=q.c_py, c_px=q.c_px, w=q.w_tread)
    r = footprint_forces(with_cx, 0.0, kappa=0.02, **kw)
    assert r.Fx == r.Fx_pure
    assert abs(footprint_forces(with_cx, 0.0, kappa=-1.0, **kw).Fx) == pytest.approx(q.mu * Fz, rel=1e-12)
    alpha = math.tan(math.radians(4.0))
    for kappa in (-0.05, 0.0, 0.03):
        r = footprint_forces(with_cx, alpha, kappa=kappa, **kw)
        r0 = footprint_forces(fp, alpha, kappa=kappa, **kw)
        assert (0.0 < r.Fy < r0.Fy) if kappa <= 0.0 else (r.Fy > r0.Fy > 0.0)
        assert math.hypot(r.Fx, r.Fy) <= q.mu * Fz * (1 + 1e-12)
