import numpy as np
import pytest
from scipy.optimize import brentq

from tire_fmu.physics.contact import ContactSolver
from tire_fmu.roads.profiles import RectangularCleat, Road

# Table 3.2: thesis simulated deflections (mm) at 50 % / 80 % of the test loads, measured stiffness
LOADS = [3077.0, 5128.0, 7179.0]
SIM_50 = [8.50, 13.56, 18.36]
SIM_80 = [13.07, 20.67, 27.73]
MEASURED_K = [194.33, 217.30, 230.60]


def deflection(solver, params, load):
    R0 = params.R + params.h0
    return (R0 - brentq(lambda r: solver.solve(r).Fz - load, R0 - 0.05, R0, xtol=1e-12)) * 1e3


@pytest.fixture(scope="module")
def table_3_2(params):
    solver = ContactSolver(params)
    d50 = [deflection(solver, params, 0.5 * L) for L in LOADS]
    d80 = [deflection(solver, params, 0.8 * L) for L in LOADS]
    k = [0.3 * L / (b - a) for L, a, b in zip(LOADS, d50, d80)]
    return d50, d80, k


def test_table_3_2_deflections_match_the_thesis_simulation(table_3_2):
    # Table 3.2's simulated deflections; measured with the unit reading of parameters/sets.py and mu = 1:
    # -0.13 .. +0.08 % of every value; tolerance 0.3 %
    d50, d80, _ = table_3_2
    for ours, ref in zip(d50 + d80, SIM_50 + SIM_80):
        assert abs(ours - ref) / ref < 0.003, (ours, ref)


def test_force_deflection_is_monotone(params):
    # with the Coulomb-limited tread shear a node enters the contact without a force jump
    s = ContactSolver(params)
    R0 = params.R + params.h0
    F = [s.solve(R0 - d).Fz for d in np.arange(0.010, 0.030, 0.0002)]
    assert np.all(np.diff(F) > 0)


def test_table_3_2_stiffness_against_the_measurement(table_3_2):
    # Table 3.2's measured stiffness: measured +3.6 % at 3077 N (the thesis's own simulation: +4.0 %), -0.26 %
    # and -0.23 % at 5128 and 7179 N; tolerances 4 %, 0.5 %, 0.5 %
    _, _, k = table_3_2
    for ours, ref, tol in zip(k, MEASURED_K, (0.04, 0.005, 0.005)):
        assert abs(ours - ref) / ref < tol, (ours, ref)


def test_node_convergence_fig_3_10(params):
    # vertical force at 10, 15, 20 mm deflection changes < 1 % from 360 to 720 nodes
    s360 = ContactSolver(params)
    s720 = ContactSolver(params.replace(n_nodes=720))
    R0 = params.R + params.h0
    for d in (0.010, 0.015, 0.020):
        f1, f2 = s360.solve(R0 - d).Fz, s720.solve(R0 - d).Fz
        assert abs(f1 - f2) / f2 < 0.01


def test_symmetric_footprint_at_rest(params):
    r = ContactSolver(params).solve(params.R + params.h0 - 0.02)
    assert r.n_contact > 10
    assert np.allclose(r.p_sigma, r.p_sigma[::-1], rtol=1e-9, atol=1e-9)
    assert abs(r.Fx_nominal) < 1e-6 * r.Fz and abs(r.My) < 1e-6 * r.Fz * params.R
    assert r.x[0] > 0 > r.x[-1]  # ordered front to rear


def test_rolling_moment_comes_from_the_ring_damping(params):
    """The rolling moment (Eq. 3.109) is the ring's viscous damping seen by the rotating ring, C_n = n c_n Omega
    (Eq. 3.71): it vanishes without damping (the gyroscopic and centrifugal terms are conservative and keep the
    footprint symmetric), depends on c and Omega only through their product, and is linear in it at this size.
    Measured at 20 mm, 60 rad/s: My = -3.493 N.m, pressure centre 0.89 mm ahead; without damping |My| = 3e-12 N.m;
    (c, Omega) and (c/2, 2 Omega) agree to 2e-13; halving c halves My to 0.016 %."""
    R_l = params.R + params.h0 - 0.02

    def solve(fac, omega):
        return ContactSolver(params.replace(c_u=fac * params.c_u, c_v=fac * params.c_v), omega=omega).solve(R_l)

    r = solve(1.0, 60.0)
    x_c = np.sum(r.x * -r.p_sigma) / np.sum(-r.p_sigma)
    assert x_c > 1e-4 and r.My < 0                        # pressure shifted forward; the moment opposes rolling
    undamped = solve(0.0, 60.0)
    assert abs(undamped.My) < 1e-9 * undamped.Fz * params.R
    assert np.allclose(undamped.p_sigma, undamped.p_sigma[::-1], rtol=1e-9, atol=1e-9 * undamped.Fz)
    assert solve(0.5, 120.0).My == pytest.approx(r.My, rel=1e-9)
    assert solve(0.5, 60.0).My == pytest.approx(0.5 * r.My, rel=1e-3)


def test_zero_force_when_clear_of_the_road(params):
    r = ContactSolver(params).solve(params.R + params.h0 + 0.001)
    assert r.Fz == 0.0 and r.n_contact == 0 and r.contact_length == 0.0


def test_cleat_raises_local_pressure(params):
    solver = ContactSolver(params)
    R_l = params.R + params.h0 - 0.015
    flat = solver.solve(R_l)
    road = Road(RectangularCleat(0.005, 0.02, -0.01))
    solver.reset_warm_start()
    r = solver.solve(R_l, lambda x: road.segment_height(0.0, x, solver.R_e * solver.dphi), 0.005)
    on = np.abs(r.x) < 0.008
    p_flat = np.interp(r.x[on], flat.x[::-1], flat.normal_pressure[::-1])
    assert np.all(r.normal_pressure[on] > 1.5 * p_flat)
    assert r.Fz > flat.Fz


def test_tread_offset_lambda_R_raises_force(params):
    solver = ContactSolver(params)
    R_l = params.R + params.h0 - 0.015
    f0 = solver.solve(R_l).Fz
    solver.set_tread_offset(np.full(params.n_nodes, 0.001))   # Eq. (4.119): 1 mm thicker tread
    f1 = solver.solve(R_l).Fz
    assert f1 > f0
    with pytest.raises(ValueError):
        solver.set_tread_offset(np.zeros(3))


def test_warm_state_restores_bit_identical_solves_on_a_rough_road(params):
    from tire_fmu.roads.profiles import profile_from_spec

    R_l = params.R + params.h0 - 0.018
    road = Road(profile_from_spec("random:rms=0.004,seed=1,length=50"))
    s = ContactSolver(params, omega=25.0)
    seg = s.R_e * s.dphi

    def run(solver, s0):
        return [solver.solve(R_l, lambda x, k=k: road.segment_height(s0 + 0.004 * k, x, seg), road.max_height())
                for k in range(15)]

    run(s, 1.0)
    state = s.warm_state()
    first = run(s, 2.0)
    other = ContactSolver(params, omega=25.0)
    other.set_warm_state(state)
    again = run(other, 2.0)
    assert [r.Fz for r in again] == [r.Fz for r in first]
    assert all(np.array_equal(a.p_sigma, b.p_sigma) and a.newton_iterations == b.newton_iterations
               for a, b in zip(first, again))
