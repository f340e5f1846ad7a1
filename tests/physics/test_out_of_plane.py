"""Out-of-plane physics (issue 22): parameters from the 3D ring, the footprint brush, the rigid ring's dynamics.

Closed forms: Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Ch. 3 (brush, parabolic pressure: C_Falpha =
2 c_py a^2, t = a/3, Fiala's F_y and M_z), Ch. 5 (relaxation with carcass compliance); the thesis's Eqs.
(2.18)-(2.19), (2.27)-(2.29), (2.53) through :mod:`tire_fmu.ring3d`.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tire_fmu.parameters import load_parameter_set
from tire_fmu.parameters.out_of_plane import derive_out_of_plane, rotation_stiffness
from tire_fmu.parameters.ring3d import derived, load_parameters
from tire_fmu.physics import out_of_plane as op
from tire_fmu.physics.out_of_plane import (Footprint, OutOfPlaneRing, WheelInputs, footprint_forces,
                                           lateral_velocity, parabolic_footprint)
from tire_fmu.ring3d.frequencies import out_of_plane_frequencies
from tire_fmu.ring3d.response import HarmonicLoads, steady_state_response

A = 0.0512            # half contact length of the 205/55R16 at 4 kN [m] (2a = 102.4 mm, sets.py)
FZ = 4000.0
V60 = 60.0 / 3.6


@pytest.fixture(scope="module")
def q():
    return derive_out_of_plane()


def brush(fp, q, alpha, **kw):
    return footprint_forces(fp, alpha, mu=q.mu, c_py=q.c_py, c_px=q.c_px, w=q.w_tread, **kw)


# ---- parameters --------------------------------------------------------------------------------------------
def test_parameters_closed_forms(q):
    """K_y = 2 pi R k_w, K_rot = pi R^3 k_w + pi R k_u b_op^2/4, c_py = k_Gs 360 / (2 pi R): exact (1e-12)."""
    r3 = load_parameters().as_dict()
    tp = load_parameter_set("thesis_205_55R16_identified")
    R = tp.R
    assert q.K_y == pytest.approx(2 * math.pi * R * r3["k_w"], rel=1e-12)
    assert q.C_y == pytest.approx(2 * math.pi * R * r3["c_w"], rel=1e-12)
    assert q.K_gamma == q.K_psi == pytest.approx(math.pi * R ** 3 * r3["k_w"] + math.pi * R * r3["k_u"]
                                                 * r3["b_op"] ** 2 / 4, rel=1e-12)
    assert q.c_py == pytest.approx(tp.k_Gs_per_length, rel=1e-12)       # the in-plane reading of k_Gs
    assert q.c_py == pytest.approx(6.4458e7, rel=1e-4)                  # 3.60e5 N/m / (2 pi 0.32 m / 360)
    assert derive_out_of_plane(lateral_tread="k_tx").c_py == tp.k_tx


def test_rotation_stiffness_is_the_n1_rigid_mode_of_eq_2_53():
    """The rigid rotation (c, d) = (R, -1) beta of Eq. (2.53)'s n = 1 stiffness: its energy is the foundation's
    alone (EI_r, GI_p drop out), so pi R (v^T K v) = K_rot exactly (1e-12: rounding of the matrix product)."""
    p = load_parameters().as_dict()
    R = p["R"]
    k21 = p["EI_r"] / R ** 4 + p["GI_p"] / R ** 4 + p["k_w"]
    k22 = (p["EI_r"] + p["GI_p"]) / R ** 3
    k23 = (p["EI_r"] + p["GI_p"]) / R ** 2 + p["b_op"] ** 2 / 4 * p["k_u"]
    v = np.array([R, -1.0])
    K = np.array([[k21, k22], [k22, k23]])
    assert math.pi * R * v @ K @ v == pytest.approx(rotation_stiffness(R, p["k_w"], p["k_u"], p["b_op"]), rel=1e-9)


# ---- brush with a parabolic pressure, no carcass compliance --------------------------------------------------
def test_cornering_stiffness_and_trail_parabolic(q):
    """C_Falpha = 2 c_py a^2 and t = a/3 as alpha -> 0 (Pacejka Sec. 3.2.1).  alpha = 1e-7: the brush's own
    deviation is theta sigma = 2 c_py a^2 alpha / (3 mu F_z) = 3e-6 (F_y) and 3 theta sigma (t); the midpoint
    sums of 2000 nodes are exact for the linear F_y and within (1/n)^2 for t: tolerance 2e-5."""
    fp = parabolic_footprint(FZ, A, 2000)
    r = brush(fp, q, 1e-7)
    assert r.Fy / 1e-7 == pytest.approx(2 * q.c_py * A ** 2, rel=2e-5)
    assert -r.Mz / r.Fy == pytest.approx(A / 3, rel=2e-5)
    assert r.Fx == r.Fx_pure == 0.0 and r.longitudinal_reduction == 1.0


def fiala(alpha, q, Fz=FZ, a=A):
    """Pacejka (3.26)-(3.30): parabolic brush, F_y and M_z in theta_y sigma_y (sigma_y = tan alpha)."""
    theta = 2 * q.c_py * a ** 2 / (3 * q.mu * Fz)
    z = theta * math.tan(alpha)
    if abs(z) >= 1:
        return math.copysign(q.mu * Fz, alpha), 0.0
    Fy = 3 * q.mu * Fz * z * (1 - abs(z) + z * z / 3)
    Mz = -q.mu * Fz * a * z * (1 - abs(z)) ** 3
    return Fy, Mz


@pytest.mark.parametrize("alpha_deg", [-3.0, 0.2, 0.5, 1.0, 1.5, 2.0, 2.3, 4.0])
def test_fiala_closed_form(q, alpha_deg):
    """The per-element friction cap is the exact brush solution for pure side slip: F_y, M_z of Fiala's closed
    form with 4000 nodes.  The kink at the break-away point makes the midpoint sums O((1/n)^2) = 1e-7 of mu F_z;
    tolerance 1e-5 mu F_z (F_y) and 1e-5 mu F_z a (M_z)."""
    fp = parabolic_footprint(FZ, A, 4000)
    alpha = math.radians(alpha_deg)
    r = brush(fp, q, math.tan(alpha))
    Fy, Mz = fiala(alpha, q)
    assert r.Fy == pytest.approx(Fy, abs=1e-5 * q.mu * FZ)
    assert r.Mz == pytest.approx(Mz, abs=1e-5 * q.mu * FZ * A)


def test_full_sliding_and_combined_slip_inside_mu_fz(q):
    """Full sliding |F_y| = mu F_z (every element at its limit: exact to rounding, 1e-12); combined slip
    (kappa, alpha) stays inside the friction circle |(F_x, F_y)| <= mu F_z (+1e-12 rounding), and the
    longitudinal force falls with side slip (F_x / F_x^pure in (0, 1], = 1 at alpha = 0 exactly)."""
    fp = parabolic_footprint(FZ, A, 400)
    r = brush(fp, q, math.tan(math.radians(30)))
    assert abs(r.Fy) == pytest.approx(q.mu * FZ, rel=1e-12) and r.sliding == pytest.approx(1.0, rel=1e-12)
    last = None
    for kappa in (-0.2, -0.05, -0.01, 0.005, 0.02, 0.1, 0.3):
        pure = brush(fp, q, 0.0, kappa=kappa)
        assert pure.Fx == pure.Fx_pure and pure.longitudinal_reduction == 1.0 and pure.Fy == 0.0
        for deg in (2.0, 4.0, 8.0):
            r = brush(fp, q, math.tan(math.radians(deg)), kappa=kappa)
            assert math.hypot(r.Fx, r.Fy) <= q.mu * FZ * (1 + 1e-12)
            assert 0.0 < r.longitudinal_reduction <= 1.0 + 1e-12
            if last is not None and last[0] == kappa:
                assert abs(r.Fx) <= abs(last[1]) * (1 + 1e-12)      # more side slip, less F_x
            last = (kappa, r.Fx)


def test_camber_thrust_and_bore_moment_closed_forms(q):
    """Spin kappa_s = sin(gamma)/R_0 (tilted base line): F_y = -(2/3) c_py a^3 kappa_s and the two rows' bore
    moment M_z = -c_px a^2 w^2 / 6 kappa_s (Pacejka Sec. 3.2.2; rows at +-w/(2 sqrt 3) integrate y^2 exactly).
    Small spin (theta ~ 1e-6): midpoint sums of 2000 nodes, tolerance 2e-5."""
    fp = parabolic_footprint(FZ, A, 2000)
    ks = math.sin(1e-5) / q.R_0
    r = brush(fp, q, 0.0, kappa_s=ks)
    assert r.Fy == pytest.approx(-2 / 3 * q.c_py * A ** 3 * ks, rel=2e-5)
    assert r.Mz == pytest.approx(-q.c_px * A ** 2 * q.w_tread ** 2 / 6 * ks, rel=2e-5)
    # lateral pressure shift y_p: M_x^W = y_p F_z exactly (row weights are linear in y_p)
    r = brush(fp, q, 0.0, y_p=0.004)
    assert r.Mx == pytest.approx(0.004 * FZ, rel=1e-12)


# ---- rigid ring against the 3D ring ------------------------------------------------------------------------
def static_w_3d(params, orders, n_modes=30):
    """Static (Omega = 0, omega_f -> 0) lateral displacement per unit force at a lateral point load F
    (Q_w = F / R) on the 3D ring, from the orders +-``orders`` of the modal series (response.py)."""
    R = params["R"]
    resp = steady_state_response(params, [1e-9], HarmonicLoads(Q_w=1.0 / R), damping=False, n_modes=n_modes)
    return sum(resp.order_contribution(n)["w"][0].real for n in orders)


def test_static_lateral_compliance_against_3d_ring(q):
    """The rigid ring's lateral compliance at the foot point, 1/K_y + R^2/K_gamma, is the 3D ring's n = 0 + n = 1
    static response to a lateral point load (Eqs. 2.18-2.19, 2.53 via response.py, Omega = 0, omega_f -> 0):
    - with EI_r, GI_p x 1e6 (the rigid-belt limit) to 1e-5 (the remainder k_w R^4 / (EI_r + GI_p) ~ 1e-8);
    - with the thesis's EI_r, GI_p the n = 1 order flexes too: softer, by less than k_w R^4 / (EI_r + GI_p)
      (= 1.7 %), the bound of the rank-one structural part of the 2x2 n = 1 stiffness.
    Not comparable: the higher orders of the point load (local bending of the belt) that the rigid ring drops;
    their share is measured here and must be positive (the full series is softer)."""
    p = load_parameters().as_dict()
    R = p["R"]
    rigid = 1 / q.K_y + R ** 2 / q.K_gamma
    stiff = dict(p, EI_r=p["EI_r"] * 1e6, GI_p=p["GI_p"] * 1e6)
    assert static_w_3d(stiff, (0, 1)) == pytest.approx(rigid, rel=1e-5)
    w01 = static_w_3d(p, (0, 1))
    bound = p["k_w"] * R ** 4 / (p["EI_r"] + p["GI_p"])
    assert 0 < w01 / rigid - 1 < bound
    w_all = static_w_3d(p, range(0, 31))
    assert w_all > w01                     # orders n >= 2: local flexibility under a point load


def test_frequencies_against_eq_2_27(q):
    """n = 0 lateral translation: K_y / (2 pi R rho A) = k_w / (rho A), Eq. (2.29), exactly (1e-12); the rigid
    ring's own m_b gives Eq. (2.29)'s frequency times sqrt(2 pi R rho A / m_b) (1e-12).  The rigid ring's
    rotation (camber/yaw) is the n = 1 lower root of Eq. (2.27): the Rayleigh quotient of the rigid shape with
    the 3D ring's inertia is an upper bound within 0.1 % (measured 0.02 %).  The n = 0 torsion (cross-section
    roll, 318 Hz) is no rigid-ring DOF: it lies > 5x above the rigid ring's highest frequency (quasi-static)."""
    p = load_parameters().as_dict()
    d = derived(p)
    R = p["R"]
    M3 = 2 * math.pi * R * d["rho_A"]
    lo0, hi0 = out_of_plane_frequencies(p, 0, rotary_coupling=False)     # Eq. (2.27) as printed
    lat = min(float(lo0), float(hi0))
    tors = max(float(lo0), float(hi0))
    assert math.sqrt(q.K_y / M3) == pytest.approx(lat, rel=1e-12)
    assert math.sqrt(q.K_y / q.m_b) == pytest.approx(lat * math.sqrt(M3 / q.m_b), rel=1e-12)
    lo1, _ = out_of_plane_frequencies(p, 1, rotary_coupling=False)
    I3 = math.pi * R * (d["rho_A"] * R ** 2 + p["rho_I_p"])        # the rigid shape's inertia, m_22 = 0 as (2.25)
    w_rot = math.sqrt(q.K_gamma / I3)
    assert float(lo1) <= w_rot <= float(lo1) * 1.001
    # the rigid ring's own frequencies: eigenvalues of its Jacobian without contact and damping
    ring = OutOfPlaneRing(q.replace(C_y=0.0, C_psi=0.0, C_gamma=0.0))
    J = ring.rhs_and_jacobian(np.zeros(8), WheelInputs(V=0.0), None)[1][:6, :6]
    w_ring = np.sort(np.abs(np.linalg.eigvals(J).imag))[::2]
    expected = np.sort([math.sqrt(q.K_y / q.m_b), math.sqrt(q.K_psi / q.I_bz), math.sqrt(q.K_gamma / q.I_bx)])
    np.testing.assert_allclose(w_ring, expected, rtol=1e-12)
    assert tors > 5 * w_ring.max()


# ---- dynamics ----------------------------------------------------------------------------------------------
def simulate(ring, w, fp, t_end, y0=None, max_step=np.inf):
    """Integrate the ring (Radau with the kernel's Jacobian), projecting onto the sliding boundary."""
    def f(t, y):
        return ring.rhs_and_jacobian(y, w, fp)[0]

    def jac(t, y):
        return ring.rhs_and_jacobian(y, w, fp)[1]
    y0 = np.zeros(8) if y0 is None else y0
    return solve_ivp(f, (0.0, t_end), y0, method="Radau", jac=jac, rtol=1e-9, atol=1e-12, dense_output=True,
                     max_step=max_step)


def relaxation_length(ring, w, fp, t_end, n=20001):
    """Distance [m] travelled to 63.2 % of the steady F_y after a slip-angle step from rest (linear interpolation
    of a dense output on n points)."""
    sol = simulate(ring, w, fp, t_end)
    t = np.linspace(0, t_end, n)
    Fy = np.array([ring.rhs_and_jacobian(sol.sol(ti), w, fp)[2][op.O_FY] for ti in t])
    target = (1 - math.exp(-1)) * Fy[-1]
    k = int(np.argmax(Fy >= target))
    tk = t[k - 1] + (target - Fy[k - 1]) / (Fy[k] - Fy[k - 1]) * (t[k] - t[k - 1])
    return abs(w.V) * tk, Fy[-1]


def test_relaxation_length_closed_form(q):
    """Slip-angle step, carcass in lateral translation and roll only (yaw rigid, no camber spin: eps_gamma = 1,
    K_z = 0): quasi-statically one first-order lag, sigma_alpha = a + C_Falpha / C_cy with C_Falpha = 2 c_py a^2
    and the foot point's stiffness 1 / C_cy = 1 / K_y + R_l^2 / (K_gamma - R_l F_z) (Pacejka Sec. 5.3: brush
    + carcass spring).  V = 1 m/s keeps the belt's modes (>= 30 Hz) far faster than sigma / V ~ 1.5 s: their
    inertia and damping delay the lag by ~ C_y / C_cy / tau ~ 0.2 %; tolerance 1 %."""
    qq = q.replace(K_psi=1e8, eps_gamma=1.0)
    ring = OutOfPlaneRing(qq)
    fp = parabolic_footprint(FZ, A, 400)
    R_l = 0.3
    w = WheelInputs(V=1.0, V_y=lateral_velocity(1e-4, 1.0), Omega=1.0 / 0.32, R_l=R_l)
    sigma = A + 2 * qq.c_py * A ** 2 / ring.contact_lateral_stiffness(R_l, FZ)
    measured, _ = relaxation_length(ring, w, fp, 10 * sigma)
    assert measured == pytest.approx(sigma, rel=1e-2)


def test_standstill_push_is_the_series_of_sidewall_and_tread(q):
    """V = 0: no division by V; a lateral push of the rim ends at F_y = k Delta with 1/k = 1/C_cy + 1/(2 a c_py)
    (the footprint's lateral spring 2 a c_py, Sec. 5.3's standing string).  Eps_gamma = 1 and K_z = 0 keep the
    roll free of camber spin; the push (0.1 mm) keeps theta sigma ~ 1e-4 so that the brush's trailing-edge
    sliding stays below 1e-3; tolerance 2e-3."""
    qq = q.replace(K_psi=1e8, eps_gamma=1.0)
    ring = OutOfPlaneRing(qq)
    fp = parabolic_footprint(FZ, A, 400)
    R_l = 0.3
    push = WheelInputs(V=0.0, V_y=1e-3, R_l=R_l)                   # 0.1 s at 1 mm/s
    y = simulate(ring, push, fp, 0.1, max_step=1e-3).y[:, -1]
    rest = WheelInputs(V=0.0, R_l=R_l)
    y = simulate(ring, rest, fp, 2.0, y0=y).y[:, -1]
    Fy_rim = ring.rim_loads(y, rest)[0]
    k = 1 / (1 / ring.contact_lateral_stiffness(R_l, FZ) + 1 / (2 * A * qq.c_py))
    assert -Fy_rim == pytest.approx(k * 1e-4, rel=2e-3)
    assert np.all(np.isfinite(y))


def test_jacobian_against_finite_differences(q):
    """The kernel's Jacobian against central differences, in partial sliding with camber, spin, yaw and roll
    rates, a longitudinal slip and a nominal tread force (every footprint derivative in play).  Step 1e-5 of each
    state's scale: truncation ~(1e-5)^2, rounding ~eps |f| / h ~ 1e-9 where the rows cancel (measured <= 1.1e-8
    relative, in d(F_y)/d(gamma_b)); per entry |J - J_fd| <= 1e-6 |J| + 1e-8 of the row's largest entry (zeros
    of J included).  No element changes between adhesion and sliding inside the stencil (checked: the same
    sliding share at both ends, up to the row loads' continuous change)."""
    ring = OutOfPlaneRing(q)
    fp = parabolic_footprint(FZ, A, 60, K_z=2.5e5, x_c=0.002)
    fp = fp._replace(fx=np.linspace(-8.0, 3.0, 60))
    w = WheelInputs(V=12.0, V_y=-0.3, r_a=0.1, p_a=0.02, gamma_a=0.03, Omega=37.0, kappa=0.01, R_l=0.3)
    y = np.array([2e-3, -1.5e-3, 4e-3, -0.25, 0.12, 0.05, 3.0e3, -4.0e2])
    f0, J, fo = ring.rhs_and_jacobian(y, w, fp)
    assert 0.05 < fo[op.O_SLIDE] < 0.95                       # partial sliding
    scale = np.array([1e-3, 1e-3, 1e-3, 0.1, 0.1, 0.1, 1e3, 1e3])
    Jfd = np.empty_like(J)
    for k in range(8):
        h = 1e-5 * scale[k]
        yp, ym = y.copy(), y.copy()
        yp[k] += h
        ym[k] -= h
        # a switch would move the sliding share by a whole element's load (>= 4e-4 here); the row loads move it by
        # ~1e-9 continuously
        slide_p, slide_m = (ring.rhs_and_jacobian(s, w, fp)[2][op.O_SLIDE] for s in (yp, ym))
        assert abs(slide_p - slide_m) < 1e-6
        Jfd[:, k] = (ring.rhs_and_jacobian(yp, w, fp)[0] - ring.rhs_and_jacobian(ym, w, fp)[0]) / (2 * h)
    row = np.max(np.abs(J), axis=1, keepdims=True)
    assert np.all(np.abs(J - Jfd) <= 1e-6 * np.abs(J) + 1e-8 * row), np.abs(J - Jfd) / (np.abs(J) + row)


def test_zero_slip_leaves_in_plane_longitudinal_force_untouched(q):
    """alpha = gamma = 0, no yaw: every lateral output is 0 and F_x / F_x^pure = 1 exactly, so scaling the
    in-plane force by it keeps the in-plane figures bit-identical."""
    ring = OutOfPlaneRing(q)
    fp = parabolic_footprint(FZ, A, 40, K_z=2.5e5)._replace(fx=np.full(40, -3.0))
    w = WheelInputs(V=V60, Omega=V60 / 0.32, kappa=0.02, R_l=0.3)
    y = ring.steady_state(w, fp)
    f, J, fo = ring.rhs_and_jacobian(y, w, fp)
    assert fo[op.O_FY] == 0.0 and fo[op.O_MX] == 0.0 and fo[op.O_FX] == fo[op.O_FXP]
    assert ring.rim_loads(y, w) == (0.0, 0.0, 0.0)


# ---- field figures at 4 kN, 60 km/h, on the in-plane model's own footprint ------------------------------------
@pytest.fixture(scope="module")
def real_footprint():
    """The identified 205/55R16's footprint at 4 kN, 60 km/h (CoupledTireModel, models/footprint.py)."""
    from tire_fmu.models.coupled import CoupledTireModel
    from tire_fmu.models.footprint import model_footprint
    model = CoupledTireModel(load_parameter_set("thesis_205_55R16_identified"))
    z = model.axle_height_for_load(FZ, V60)
    model.initialise(axle_z=z, speed=V60)
    result, fp, R_l = model_footprint(model)
    assert result.Fz == pytest.approx(FZ, rel=1e-6)          # the contact carries the static load
    return fp, R_l


FIELD = {"CFa_per_Fz": (12.0, 20.0), "trail_m": (0.01, 0.05), "relaxation_m": (0.3, 0.7),
         "camber_per_Fz": (0.5, 1.5)}


@pytest.fixture(scope="module")
def field_figures(real_footprint):
    """Measured figures per lateral-tread choice: steady state at alpha = 1e-4 rad, gamma = 1e-3 rad; the
    relaxation length of a 1e-4 rad step (linear range)."""
    fp, R_l = real_footprint
    out = {}
    for choice in ("k_Gs", "k_tx"):
        ring = OutOfPlaneRing(derive_out_of_plane(lateral_tread=choice))
        Fz = fp.Fz

        def steady(alpha=0.0, gamma=0.0):
            w = WheelInputs(V=V60, V_y=lateral_velocity(alpha, V60), gamma_a=gamma, Omega=V60 / 0.32, R_l=R_l)
            y = ring.steady_state(w, fp)
            return y, ring.rhs_and_jacobian(y, w, fp)[2], ring.rim_loads(y, w)
        y, fo, rim = steady(alpha=1e-4)
        _, _, rim_c = steady(gamma=1e-3)
        w = WheelInputs(V=V60, V_y=lateral_velocity(1e-4, V60), Omega=V60 / 0.32, R_l=R_l)
        sigma, _ = relaxation_length(ring, w, fp, 1.0)
        out[choice] = dict(CFa_per_Fz=rim[0] / 1e-4 / Fz, trail_m=-rim[2] / rim[0], relaxation_m=sigma,
                           camber_per_Fz=-rim_c[0] / 1e-3 / Fz, y=y, fo=fo, rim=rim, ring=ring)
        print(f"\n{choice}: " + ", ".join(f"{k} = {out[choice][k]:.4g}" for k in FIELD))
    return out


def test_field_figures_steady_balance(field_figures, real_footprint):
    """In steady state the rim carries the contact's loads: F_y and M_z exactly (1e-9, the root's xtol), and
    M_x = M_x^W + R_l F_y + R_l gamma_b F_z (the foot point below the rolled belt); the yaw compliance lowers
    C_Falpha below the rigid-carcass footprint value and the roll/camber feedback too (both must reduce it)."""
    fp, R_l = real_footprint
    for choice, fig in field_figures.items():
        y, fo, rim = fig["y"], fig["fo"], fig["rim"]
        assert rim[0] == pytest.approx(fo[op.O_FY], rel=1e-9)
        assert rim[2] == pytest.approx(fo[op.O_MZ], rel=1e-9)
        assert rim[1] == pytest.approx(fo[op.O_MX] + R_l * fo[op.O_FY] + R_l * y[op.GAM_B] * fp.Fz, rel=1e-9)
        q = fig["ring"].params
        rigid = footprint_forces(fp, 1e-7, mu=q.mu, c_py=q.c_py, c_px=q.c_px, w=q.w_tread).Fy / 1e-7 / fp.Fz
        # the 19-node footprint against 2 c_py a^2: the node sums differ by O(dx / a) = 0.11
        assert rigid == pytest.approx(2 * q.c_py * fp.a ** 2 / fp.Fz, rel=fp.node_length / fp.a)
        assert fig["CFa_per_Fz"] < rigid


# k_Gs (isotropic tread rubber with Table 3.3's shear stiffness, the default) is ~4x stiffer laterally than a
# passenger tire's tread: c_py = 6.45e7 N/m^2 gives 2 c_py a^2 = 85 F_z before carcass compliance, the same
# excess the in-plane model met for C_x (86 F_z, sets.py).  The carcass (K_y, K_gamma, K_psi from the 3D
# ring) brings it to ~51 F_z; the relaxation length a + C_Falpha / C_cy and the camber thrust (2/3) c_py a^3 / R_0
# scale with c_py and land outside as well.  Not tuned: the lead chooses between k_Gs and k_tx (report).
_KGS_OUT = {"CFa_per_Fz": "k_Gs tread is ~4x too stiff (C_Falpha 51 F_z)",
            "relaxation_m": "sigma ~ a + C_Falpha / C_cy grows with the stiff k_Gs tread (1.6 m)",
            "camber_per_Fz": "camber thrust (2/3) c_py a^3 / R_0 scales with the stiff k_Gs tread (4.4 F_z)"}


@pytest.mark.parametrize("choice,figure", [
    pytest.param(c, f, marks=pytest.mark.xfail(strict=True, reason=_KGS_OUT[f]) if c == "k_Gs" and f in _KGS_OUT
                 else ()) for c in ("k_Gs", "k_tx") for f in FIELD])
def test_field_figures_ranges(field_figures, choice, figure):
    """Field figures of a 205/55R16 at 4 kN (issue 22): C_Falpha/F_z 12-20 /rad, pneumatic trail a few cm
    (1-5 cm), relaxation length 0.3-0.7 m, camber stiffness 0.5-1.5 F_z /rad.  Reported, not tuned; where the
    default k_Gs tread lands outside, the case is an expected (strict) failure with the reason."""
    lo, hi = FIELD[figure]
    assert lo <= field_figures[choice][figure] <= hi


def test_model_footprint_is_read_only():
    """models/footprint.py restores the solver's warm start: the model's steps after the call are bit-identical
    to those of a twin that never called it (issue 22: in plane unchanged), here over a cleat."""
    from tire_fmu.models.coupled import CoupledTireModel, ModelConfig
    from tire_fmu.models.footprint import model_footprint
    params = load_parameter_set("thesis_205_55R16_identified")
    runs = []
    for call in (False, True):
        model = CoupledTireModel(params, ModelConfig(road_profile="rectangular_cleat:height=0.01,width=0.02,position=0.25"))
        z = model.axle_height_for_load(FZ, 10.0)
        model.initialise(axle_z=z, speed=10.0)
        out = []
        for k in range(40):
            if call and k in (0, 20):
                model_footprint(model)
            model.step(1e-3, 0.0, 10.0 * (k + 1) * 1e-3, z, 10.0)
            out.append(model.output_vector.tobytes())
        runs.append(out)
    assert runs[0] == runs[1]
