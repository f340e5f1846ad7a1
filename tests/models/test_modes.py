"""Modes of a linear system and the free-rim extension of the rigid ring."""

import cmath
import math

import numpy as np
import pytest

from tire_fmu.models.modes import free_rim_matrix, modes_of
from tire_fmu.physics.rigid_ring import ContactForces, RigidRing


def test_modes_of_a_damped_oscillator(params):
    # one vertical oscillator m_b z'' + c z' + k z = 0 in the states (1: dz, 3: vz), others decoupled
    k, c = 1.0e6, 300.0
    A = -np.eye(9)
    A[1, 1], A[1, 3], A[3, 1], A[3, 3] = 0.0, 1.0, -k / params.m_b, -c / params.m_b
    modes = modes_of(A, params)
    assert len(modes) == 1 and modes[0]["dominant"] == "vertical"
    wn = math.sqrt(k / params.m_b)
    assert modes[0]["frequency_Hz"] == pytest.approx(wn / (2 * math.pi), rel=1e-12)
    assert modes[0]["damping_ratio"] == pytest.approx(c / (2 * math.sqrt(k * params.m_b)), rel=1e-12)


def test_free_rim_matrix_couples_the_rim_translation(params):
    ring = RigidRing(params, params.R, gravity=0.0, airborne_time=5e-4)
    c = ContactForces(3000.0, 0.0, 0.0, 0.1, -2e5, 20)
    y = np.zeros(9)
    J = ring.rhs_and_jacobian(y, 0.0, 0.0, 10.0, 0.0, c)[1]
    A = free_rim_matrix(J, y, params, ring.contact_column(y, c))
    assert A.shape == (13, 13)
    assert A[12, 1] == params.k_bz / params.m_a and A[3, 10] == c.K / params.m_b
    assert A[10, 12] == 1.0 and A[1, 12] == -1.0
    assert A[8, 11] == pytest.approx(params.k_tx * c.length, rel=1e-15)     # C_tx of Eq. (3.108)


def test_vertical_free_decay_is_the_sidewall_damping(params):
    """The vertical damping seen in a decay rate, against a closed form that does not pass through the kernels'
    parameter vector.  At standstill the belt's vertical motion with the axle held is one oscillator,
    m_b dz'' = -(c_bz + c_cz) dz' - (k_bz - K) dz (Eq. 3.111, K = dFz/dR_l of the contact; c_cz the contact's damper,
    issue 24, in parallel with K: both dampers see the belt's velocity when axle and road are still), whose envelope
    decays at sigma = (c_bz + c_cz) / (2 m_b) = 42.61 s^-1 (identified set; 31.74 s^-1 with c_bz alone, c_cz = 0)
    whatever the contact stiffness.

    1. The linearised vertical mode (tire_fmu/models/modes.py) has exactly that decay rate (rel. 1e-9: an
       eigenvalue of the 9x9 Jacobian, round-off only).
    2. The time response: the axle lowered by 1 mm at t = 0, the belt height fitted with A e^(-sigma t)
       cos(w t + phi) + C over 0.1 s.  The implicit midpoint rule (internal step h) maps the eigenvalue lambda to
       mu = (1 + h lambda / 2) / (1 - h lambda / 2), i.e. a decay rate -ln|mu| / h = 31.33 s^-1 at h = 5e-4 s;
       the fit must give that, and the frequency arg(mu) / h, within 1 % (measured 0.1 % and 0.2 %: the contact
       is nonlinear over the +-0.2 mm of motion).
       c_bz off by 10 % in the step kernel's parameters moves it by 10 %.
    """
    from scipy.optimize import curve_fit

    from tire_fmu.models.coupled import CoupledTireModel

    m = CoupledTireModel(params)
    z = m.axle_height_for_load(3000.0, 0.0)
    sigma = (params.c_bz + params.c_cz) / (2 * params.m_b)
    vertical = next(x for x in m.linearised_modes(z, 0.0) if x["dominant"] == "vertical")
    assert vertical["damping_ratio"] * 2 * math.pi * vertical["frequency_Hz"] == pytest.approx(sigma, rel=1e-9)

    dt, n = 2.5e-4, 400
    m.initialise(axle_z=z, speed=0.0)
    belt = np.array([m.step(dt, 0.0, 0.0, z - 1e-3, 0.0).belt_z for _ in range(n)])
    t = dt * np.arange(1, n + 1)
    wd = 2 * math.pi * vertical["damped_frequency_Hz"]

    def response(t, A, s, w, phi, C):
        return A * np.exp(-s * t) * np.cos(w * t + phi) + C

    (A, s_fit, w_fit, _phi, _C), _cov = curve_fit(response, t, belt, p0=[2e-4, sigma, wd, 0.0, belt[-1]])
    assert np.sqrt(np.mean((belt - response(t, A, s_fit, w_fit, _phi, _C)) ** 2)) < 0.01 * abs(A)  # a clean fit
    h = m.h
    lam = complex(-sigma, wd)                          # the continuous eigenvalue of step 1
    mu = (1 + h * lam / 2) / (1 - h * lam / 2)
    assert s_fit == pytest.approx(-math.log(abs(mu)) / h, rel=0.01)
    assert w_fit == pytest.approx(cmath.phase(mu) / h, rel=0.01)


def test_free_rim_matrix_is_two_masses_on_the_sidewall_without_contact(params):
    """With no contact and at rest (y = 0) the rim-free system is, in each direction, the belt m_b and the rim m_a
    on the sidewall spring and damper (k_bx, c_bx; k_bz, c_bz): one rigid-body pair (lambda = 0) and one relative
    mode lambda = -sigma +- i sqrt(w0^2 - sigma^2) with w0^2 = k / mu, sigma = c / (2 mu), mu = m_a m_b / (m_a +
    m_b) (closed form).  Every entry of Eq. (3.113)'s rows enters these two eigenvalue pairs; rel. 1e-9 is
    eigenvalue round-off."""
    ring = RigidRing(params, params.R, gravity=0.0, airborne_time=5e-4)
    c = ContactForces.none()
    y = np.zeros(9)
    J = ring.rhs_and_jacobian(y, 0.0, 0.0, 0.0, 0.0, c)[1]
    A = free_rim_matrix(J, y, params, ring.contact_column(y, c))
    eig = np.linalg.eigvals(A)
    mu = params.m_a * params.m_b / (params.m_a + params.m_b)
    for k, cd in ((params.k_bx, params.c_bx), (params.k_bz, params.c_bz)):
        sigma = cd / (2 * mu)
        lam = complex(-sigma, math.sqrt(k / mu - sigma ** 2))
        assert np.min(np.abs(eig - lam)) < 1e-9 * abs(lam), (lam, eig)
