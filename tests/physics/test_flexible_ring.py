import numpy as np
import pytest

from tire_fmu.physics.flexible_ring import RingCompliance, modal_coefficients


def test_modal_stiffness_eq_3_71(params):
    c = modal_coefficients(params, 0.0, 5)
    n = np.arange(1, 6)
    rhoA = params.rho * params.b * params.h
    sigA = params.p0 * params.b * params.R
    k = ((1 - n**2) ** 2 * (params.EI / params.R**4 * n**2 + sigA / params.R**2) + n**2 * params.k_u
         + params.k_v - (1 - n**2) * params.p0 * params.b / params.R)
    assert c.k_n == pytest.approx(k, rel=1e-12)
    assert c.m_n == pytest.approx((1 + n**2) * rhoA, rel=1e-12)
    assert np.all(c.phase == 0.0)  # no phase lag at rest


def test_static_compliance_is_symmetric_maxwell_betti(params):
    # at Omega = 0 the ring is a conservative elastic structure: T must be symmetric
    ring = RingCompliance(params, 0.0)
    nodes = np.array([0, 3, 7, 11, 355])
    T = ring.block(nodes, nodes)
    assert np.allclose(T, T.T, rtol=1e-10, atol=1e-16)


def test_rotation_breaks_symmetry_and_translation_mode(params):
    ring = RingCompliance(params, 30.0)
    nodes = np.array([0, 5, 355])
    T = ring.block(nodes, nodes)
    assert not np.allclose(T, T.T, rtol=1e-6)
    # n = 1: a rigid translation of the ring under a radial point load, compliance 1/(pi R k_1)
    ring0 = RingCompliance(params.replace(n_modes=1), 0.0)
    u = ring0.displacements(np.array([0]), np.array([[-1.0, 0.0, 0.0]]))
    expected = 1.0 / (np.pi * params.R * (params.k_u + params.k_v))
    # a unit upward (inward, -u) force at the bottom lifts the ring: u(phi) = -expected cos(phi)
    assert u[:, 0] == pytest.approx(-expected * np.cos(ring0.phi), rel=1e-12, abs=1e-18)
    assert ring0.translation_compliance() == pytest.approx(expected, rel=1e-12)


def test_inextensibility_u_equals_minus_dv_dphi(params):
    ring = RingCompliance(params, 12.0)
    d = ring.displacements(np.array([0, 1]), np.array([[-100.0, 20.0, 1.0], [-80.0, -10.0, 0.5]]))
    dphi = 2 * np.pi / params.n_nodes
    dv = (np.roll(d[:, 1], -1) - np.roll(d[:, 1], 1)) / (2 * dphi)
    # central difference of the truncated Fourier series: agreement to the O(n^2 dphi^2) error
    assert np.max(np.abs(d[:, 0] + dv)) < 0.01 * np.max(np.abs(d[:, 0]))


def test_hoop_tension_eq_2_11(params):
    from tire_fmu.parameters.ring3d import sigma_A as sigma_A_3d
    for omega in (0.0, 26.0, -78.1):
        expected = params.p0 * params.b * params.R + params.rho_A * params.R ** 2 * omega ** 2
        assert params.hoop_tension(omega) == pytest.approx(expected, rel=1e-15)
        assert params.hoop_tension(omega) == pytest.approx(sigma_A_3d(params.as_dict(), omega), rel=1e-15)
    assert params.hoop_tension(0.0) == params.sigma_A


@pytest.mark.parametrize("omega", [26.0, 52.1, 78.2, 150.0])
def test_centrifugal_tension_closed_form(params, omega):
    # Eq. (3.71) with sigma^0 A of Eq. (2.11): k_n(Omega) = k_n(0) + [(1 - n^2)^2 - (1 + n^2)] rho A Omega^2
    #                                                      = k_n(0) + n^2 (n^2 - 3) rho A Omega^2
    N = 30
    n = np.arange(1, N + 1, dtype=float)
    c0 = modal_coefficients(params, 0.0, N)
    c = modal_coefficients(params, omega, N)
    dk = n ** 2 * (n ** 2 - 3) * params.rho_A * omega ** 2
    assert c.k_n == pytest.approx(c0.k_n + dk, rel=1e-12)
    # standing response of a load fixed in space, Eq. (3.83): M_n - G_n = k_n - (n Omega)^2 m_n - n g_n Omega
    # = k_n(0) exactly -- the centrifugal tension cancels the centripetal and gyroscopic terms
    standing = c.k_n - (n * omega) ** 2 * c.m_n - n * c.g_n * omega
    assert standing == pytest.approx(c0.k_n, rel=1e-12)


def test_undamped_rotating_ring_deflects_under_a_fixed_load_as_at_rest(params):
    # the physical consequence of Eq. (2.11): without damping (C_n = 0) the space-fixed deflection of the
    # rotating ring under a fixed point load is the static one at every speed (to rounding)
    p = params.replace(c_u=0.0, c_v=0.0)
    loads = np.array([[-1000.0, 50.0, 2.0], [-800.0, -30.0, 1.0]])
    nodes = np.array([0, 2])
    d0 = RingCompliance(p, 0.0).displacements(nodes, loads)
    for omega in (26.0, 78.2, 150.0):
        d = RingCompliance(p, omega).displacements(nodes, loads)
        assert np.max(np.abs(d - d0)) < 1e-12 * np.max(np.abs(d0))
    # with the identified damping only the damping terms C_n = n c_n Omega remain: the radial deflection under
    # the load changes by 0.36 % at 90 km/h (a point load excites the high, strongly damped orders; the
    # spread tread load of the coupled model changes by 0.08 %, tests/models/test_coupled.py)
    u0 = RingCompliance(params, 0.0).displacements(nodes, loads)[0, 0]
    u90 = RingCompliance(params, 25.0 / params.R).displacements(nodes, loads)[0, 0]
    assert abs(u90 - u0) < 5e-3 * abs(u0)


@pytest.mark.parametrize("omega", [0.0, 26.0, 78.0])
def test_modal_mass_and_damping_are_the_mode_shapes_energies(params, omega):
    """Eq. (3.71)'s modal mass and damping from the inextensible mode shape itself (Rayleigh): with v = cos(n phi)
    and u = -dv/dphi = n sin(n phi) (Eq. 3.66), kinetic energy rho A (u'^2 + v'^2) / 2 and dissipation of the
    foundation's dampers (c_u u'^2 + c_v v'^2) / 2 per unit length, integrated over the ring (1024-point
    trapezoidal rule, exact for these trigonometric polynomials) and divided by the integral of v^2:
    m_n = (1 + n^2) rho A, c_n = n^2 c_u + c_v.  Rel. 1e-12: the quadrature's round-off.  And the phase of the
    steady response (3.83) is atan2(n Omega c_n, M_n - G_n).  (A mutation probe: c_n = n c_u + c_v passed.)"""
    c = modal_coefficients(params, omega, 8)
    phi = 2 * np.pi * np.arange(1024) / 1024
    rhoA = params.rho * params.b * params.h
    for i, n in enumerate(range(1, 9)):
        v, u = np.cos(n * phi), n * np.sin(n * phi)
        norm = np.sum(v * v)
        assert c.m_n[i] == pytest.approx(rhoA * np.sum(u * u + v * v) / norm, rel=1e-12)
        assert c.c_n[i] == pytest.approx(np.sum(params.c_u * u * u + params.c_v * v * v) / norm, rel=1e-12)
    M = -(c.n * omega) ** 2 * c.m_n + c.k_n
    assert np.allclose(c.phase, np.arctan2(c.n * c.c_n * omega, M - c.n * c.g_n * omega), rtol=1e-12, atol=0.0)
