"""Rigid-ring equations of motion (3.110)-(3.112), (3.114): Jacobian, static state, loads on the rim."""

import math

import numpy as np
import pytest

from tire_fmu.physics.friction import friction_coefficient
from tire_fmu.physics.rigid_ring import N_STATES, ContactForces, RigidRing, jacobian_base

K = -2.0e5          # dFz/dR_l [N/m] of the model contact below


@pytest.fixture
def params(params):
    """The set with a constant friction coefficient (the friction law's neutral values r_k = 1, c_Fz = 0): these
    tests check the brush and sliding mechanics against closed forms in mu F_z; the law itself is tested in
    tests/physics/test_friction.py and through the slip sweep."""
    return params.replace(mu_kinetic_ratio=1.0, mu_load_slope=0.0)


def contact_of(dz, n=20):
    """A contact whose vertical force grows linearly as the belt moves down (dFz/d(dz) = K)."""
    return ContactForces(Fz=3000.0 + K * dz, Fxn=-15.0, My=-8.0, length=0.12, K=K, n=n)


def assert_jacobian_matches_finite_differences(ring, y, args, n=20, rel_step=1e-7, rtol=1e-5):
    """Each entry of the analytic Jacobian against central differences of the right-hand side (step
    eps_j = rel_step x max(|y_j|, 1)), entry by entry: |fd_ij - J_ij| <= rtol |J_ij| + r_ij.

    r_ij is the central difference's own round-off, 64 x machine epsilon x max |f_i(y +- eps_j)| / eps_j (the
    difference of two rounded values of f_i, with a margin for the rounding inside f_i); it is far below the
    small entries that matter (e.g. the tread couplings of 0.1-0.5 in rows 2 and 5: r < 1e-6), so a wrong sign or
    a factor on any non-zero entry fails, and a structural zero must stay a zero to round-off.  There is no
    absolute floor tied to the largest entry (1e-6 max |J| ~ 1.8 would hide those entries)."""
    J = ring.rhs_and_jacobian(y, *args, contact_of(y[1], n))[1]
    problems = []
    for j in range(N_STATES):
        eps = rel_step * max(abs(y[j]), 1.0)
        yp, ym = y.copy(), y.copy()
        yp[j] += eps
        ym[j] -= eps
        fp = ring.rhs_and_jacobian(yp, *args, contact_of(yp[1], n))[0]
        fm = ring.rhs_and_jacobian(ym, *args, contact_of(ym[1], n))[0]
        fd = (fp - fm) / (2 * eps)
        roundoff = 64 * np.finfo(float).eps * np.maximum(np.abs(fp), np.abs(fm)) / eps
        for i in np.nonzero(np.abs(fd - J[:, j]) > rtol * np.abs(J[:, j]) + roundoff)[0]:
            problems.append(f"J[{i}, {j}] = {J[i, j]:.6g}, finite difference {fd[i]:.6g}")
    assert not problems, "; ".join(problems)


@pytest.mark.parametrize("n", [20, 0])
def test_jacobian_matches_finite_differences(params, n):
    ring = RigidRing(params, params.R, gravity=9.81, airborne_time=5e-4)
    y = np.array([1e-4, -2e-3, 0.3, -0.1, 1e-3, 31.0, 30.5, -20.0, 40.0])
    args = (0.2, -0.05, 10.0, 50.0)                 # vxa, vza, V, T
    f0, J = ring.rhs_and_jacobian(y, *args, contact_of(y[1], n))
    assert f0.shape == (N_STATES,) and J.shape == (N_STATES, N_STATES)
    assert_jacobian_matches_finite_differences(ring, y, args, n, rel_step=1e-6, rtol=1e-6)


def test_jacobian_base_holds_the_parameter_only_entries(params):
    ring = RigidRing(params, params.R, gravity=0.0, airborne_time=5e-4)
    J = ring.rhs_and_jacobian(np.zeros(N_STATES), 0.0, 0.0, 0.0, 0.0, ContactForces.none())[1]
    base = jacobian_base(params, params.R)
    keep = np.ones_like(base, dtype=bool)
    keep[7, 7] = keep[8, 8] = False              # airborne decay of the tread forces
    keep[3, 1] = False                           # -k_bz + K: sidewall and contact stiffness
    keep[[2, 5], 7] = False                      # the tread force F_cx + brush(F_s) on the belt
    assert np.array_equal(J[keep], base[keep])
    assert base[2, 0] == -params.k_bx / params.m_b and base[5, 6] == params.c_btheta / params.I_by


def test_static_state_is_an_equilibrium(params):
    ring = RigidRing(params, params.R, gravity=9.81, airborne_time=5e-4)
    V, T = 8.0, 120.0
    y, c = ring.static_state(lambda dx, dz: contact_of(dz), V, T, dz_min=-0.02)
    f, _J = ring.rhs_and_jacobian(y, 0.0, 0.0, V, T, c)
    assert np.all(f[[0, 1, 4]] == 0.0) and y[5] == y[6]                     # at rest relative to the rim
    # forces and torques in balance to rounding (the rotating dampers see the rim spin with the steady slip,
    # which static_state iterates on; measured 3e-13 N)
    assert abs(f[2] * params.m_b) < 1e-9 * c.Fz and abs(f[3] * params.m_b) < 1e-9 * c.Fz
    assert abs(f[5] * params.I_by) < 1e-9 * T and abs(f[6] * params.I_ay) < 1e-9 * T
    assert abs(f[7]) < 1e-9 and abs(f[8]) < 1e-6                             # steady tread forces
    # the sidewall carries the contact force less the belt's weight, and passes the drive torque on
    Fx, Fz, My = ring.rim_loads(y, 0.0, 0.0)
    assert Fz == pytest.approx(c.Fz - params.m_b * 9.81, rel=1e-5)
    assert My == pytest.approx(-T, rel=1e-9)


def test_static_dz_from_a_guess_is_the_root_of_the_whole_range(params):
    # closed form for the linear contact above: k_bz dz + c_bz w dx - (3000 + K dz) + m_b g = 0
    ring = RigidRing(params, params.R, gravity=9.81, airborne_time=5e-4)
    dx, w = 2e-5, 30.0
    exact = (3000.0 - params.c_bz * w * dx - params.m_b * 9.81) / (params.k_bz - K)
    calls = []

    def contact_at(x, dz):
        calls.append(dz)
        return contact_of(dz)

    whole = ring._static_dz(contact_at, dx, w, -0.02)
    n_whole, calls[:] = len(calls), []
    near = ring._static_dz(contact_at, dx, w, -0.02, guess=exact + 3e-7)      # inside the guess's bracket
    evaluated = list(calls)
    far = ring._static_dz(contact_at, dx, w, -0.02, guess=exact + 1e-3)       # outside: the whole range again
    for dz in (whole, near, far):
        assert dz == pytest.approx(exact, rel=0, abs=1e-13)
    # the guessed search stays within the bracket around the guess, its ends included (warm contact solves)
    assert max(abs(dz - (exact + 3e-7)) for dz in evaluated) <= 1e-6 * (1 + 1e-9) and len(evaluated) <= n_whole


@pytest.mark.parametrize("Fs", [0.9 * 3 * 3000.0, 1.5 * 3 * 3000.0, -2.0 * 3 * 3000.0])
def test_jacobian_near_and_at_the_friction_limit(params, Fs):
    # near full sliding (|z| = 0.9) and in it (|z| > 1, slip input cut where it drives the state outward)
    ring = RigidRing(params, params.R, gravity=0.0, airborne_time=5e-4)
    y = np.array([1e-4, -2e-3, 0.3, -0.1, 1e-3, 40.0, 30.5, -20.0, Fs])
    args = (0.2, -0.05, 10.0, 50.0)
    assert_jacobian_matches_finite_differences(ring, y, args)


def test_slip_relaxation_length_and_small_slip_stiffness(params):
    # Eqs. (3.105)-(3.108) kept: at a constant small slip kappa the linear brush force relaxes as
    # F_s = C_x kappa (1 - exp(-s / sigma_t)) over the rolled distance s with sigma_t = a, and C_x = k_tx 2 a^2;
    # the transmitted force is then C_x kappa to the brush's first-order error |z| = C_x kappa / (3 mu Fz)
    from scipy.integrate import solve_ivp
    ring = RigidRing(params, params.R, gravity=0.0, airborne_time=5e-4)
    c = contact_of(0.0)
    a = 0.5 * c.length
    C_x, C_tx = ring.slip_stiffness(c)
    assert C_x == pytest.approx(params.k_tx * 2 * a * a, rel=1e-15) and C_x / C_tx == pytest.approx(a, rel=1e-15)
    V, kappa = 10.0, 2e-3
    wb = V * (1 + kappa) / params.R                      # V_sx = V - R_e omega_b = -kappa V
    y = np.zeros(N_STATES)
    y[5] = y[6] = wb

    def rhs(t, s):
        yy = y.copy()
        yy[8] = s[0]
        return [ring.rhs_and_jacobian(yy, 0.0, 0.0, V, 0.0, c)[0][8]]
    t_sigma = a / V                                       # time to roll one relaxation length
    sol = solve_ivp(rhs, (0.0, 10 * t_sigma), [0.0], rtol=1e-10, atol=1e-9, dense_output=True)
    F_ss = C_x * kappa
    assert sol.sol(t_sigma)[0] / F_ss == pytest.approx(1 - math.exp(-1), rel=1e-6)   # 63 % after sigma_t
    assert sol.y[0, -1] == pytest.approx(F_ss * (1 - math.exp(-10)), rel=1e-6)
    # the friction limit of the law (tire_fmu.physics.friction) at this load, static (tread_force's v_s = 0)
    mu = friction_coefficient(params.mu, params.mu_kinetic_ratio, params.mu_decay_speed, params.mu_load_slope,
                              params.F_z0, c.Fz, 0.0).mu
    z = F_ss / (3 * mu * c.Fz)
    F = ring.tread_force(0.0, F_ss, c).Fx
    assert F == pytest.approx(F_ss * (1 - z + z * z / 3), rel=1e-12) and abs(F / F_ss - 1) <= z


def test_sliding_does_not_wind_the_tread_up_at_standstill(params):
    # V = 0: no relaxation; a belt spinning on the spot feeds slip into F_s until full sliding (|z| = 1),
    # then no further: F_s stays at 3 mu Fz and the transmitted force at mu Fz
    ring = RigidRing(params, params.R, gravity=0.0, airborne_time=5e-4)
    c = contact_of(0.0)
    F_sat = 3 * params.mu * c.Fz
    y = np.zeros(N_STATES)
    y[5] = y[6] = 20.0                                    # spinning forward, V_sx = -R omega_b < 0
    f_in = ring.rhs_and_jacobian(y, 0.0, 0.0, 0.0, 0.0, c)[0][8]
    assert f_in == pytest.approx(ring.slip_stiffness(c)[1] * params.R * 20.0, rel=1e-15)   # adhesion: a spring
    y[8] = F_sat * (1 + 1e-9)
    f, J = ring.rhs_and_jacobian(y, 0.0, 0.0, 0.0, 0.0, c)
    assert f[8] == 0.0 and J[8, 5] == 0.0                 # sliding: the state holds
    assert ring.tread_force(0.0, y[8], c).Fx == params.mu * c.Fz
    y[5] = y[6] = -20.0                                   # reversing the slip unloads the tread at once
    assert ring.rhs_and_jacobian(y, 0.0, 0.0, 0.0, 0.0, c)[0][8] < 0.0


@pytest.mark.parametrize("wb", [0.2, -0.1, 31.0])
def test_jacobian_with_rolling_resistance_at_low_spin(params, wb):
    # the hysteresis moment's tanh regularisation is active below V_RR = 0.1 m/s of belt speed
    ring = RigidRing(params.replace(C_rr=0.01), params.R, gravity=0.0, airborne_time=5e-4)
    y = np.array([1e-4, -2e-3, 0.01, -0.01, 1e-3, wb, wb, -20.0, 40.0])
    args = (0.0, 0.0, 0.05, 5.0)
    assert_jacobian_matches_finite_differences(ring, y, args)


def test_zero_rolling_resistance_is_the_thesis_belt_equation_bit_for_bit(params):
    # C_rr = 0: the belt torque balance is Eq. (3.112) with the contact's rolling moment (3.109) alone, to the
    # last bit (no 0 * x term is added), and the hysteresis moment acts exactly as -C_rr Fz R_e when rolling
    p0 = params.replace(C_rr=0.0)
    ring = RigidRing(p0, p0.R, gravity=0.0, airborne_time=5e-4)
    y = np.array([1e-4, -2e-3, 0.3, -0.1, 1e-3, 31.0, 30.5, -20.0, 40.0])
    c = contact_of(y[1])
    f, J = ring.rhs_and_jacobian(y, 0.2, -0.05, 10.0, 50.0, c)
    Fx_c = ring.tread_force(y[7], y[8], c).Fx
    assert ring.rolling_resistance(c, y[5]) is None
    assert f[5] == (-p0.k_btheta * y[4] - p0.c_btheta * (y[5] - y[6]) + c.My - p0.R * Fx_c) / p0.I_by
    ring1 = RigidRing(params.replace(C_rr=0.008), p0.R, gravity=0.0, airborne_time=5e-4)
    f1, J1 = ring1.rhs_and_jacobian(y, 0.2, -0.05, 10.0, 50.0, c)
    assert (f1[5] - f[5]) * p0.I_by == pytest.approx(-0.008 * c.Fz * p0.R, rel=1e-9)
    keep = np.ones(N_STATES, dtype=bool)
    keep[5] = False
    assert np.array_equal(f1[keep], f[keep]) and np.array_equal(J1[keep], J[keep])
