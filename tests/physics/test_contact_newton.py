"""Newton's method on one contact set, its LU factorisation and the band block's generator."""

import numpy as np
from scipy.linalg import lu_factor as scipy_lu_factor

from tire_fmu.numerics._jit import LAPACK_INT
from tire_fmu.physics.contact import ContactSolver
from tire_fmu.physics.contact_newton import (
    PIVOT_BASE,
    ComplianceBlocks,
    factorise,
    lu_factor,
    lu_solve,
    solve_on_set,
)


def test_newton_on_a_set_solves_the_compatibility_conditions(params):
    solver = ContactSolver(params)
    R_l = params.R + params.h0 - 0.015
    r = solver.solve(R_l)
    band = solver.candidate_nodes(R_l, 0.0)
    T_bb = solver.compliance.block(band, band)
    a = np.flatnonzero(np.isin(band, r.nodes))
    rows = (3 * a[:, None] + np.arange(3)).reshape(-1)
    T_aa = T_bb[np.ix_(rows, rows)]
    geom = solver.geometry(band[a], R_l, np.zeros(len(a)))
    out = solve_on_set(solver.tread, geom, np.zeros((len(a), 3)), T_aa, None, R_l)
    assert out.converged and out.lu is not None
    q = solver.tread.forces(geom, out.y).q
    assert np.abs(out.y.reshape(-1) - T_aa @ q.reshape(-1)).max() < 1e-10        # U = T Q(U)
    assert np.allclose(out.y, r.ring, atol=1e-10)
    # chord iterations from the stored factors converge to the same solution
    again = solve_on_set(solver.tread, geom, out.y, T_aa, out.lu, R_l)
    assert again.converged and np.allclose(again.y, out.y, atol=1e-10)


def test_band_generator_holds_every_column_of_the_band_block(params):
    # the compiled solve reads T_bb through its block-Toeplitz generator (the ring's compliance is block-circulant
    # and a band's nodes are consecutive): column 3 j + q of T_bb is G[q, 3 (nb - 1 - j):][:3 nb], bit for bit
    from tire_fmu.physics.contact_kernel import _band_column

    solver = ContactSolver(params, omega=60.0)                    # rolling: the kernel is not symmetric
    blocks = ComplianceBlocks(solver.compliance)
    for m in (3, 36, params.n_nodes // 2 + 5):                    # the last band wraps around the ring
        nodes = np.arange(-m, m + 1) % params.n_nodes
        nb = len(nodes)
        T_bb, G = solver.compliance.block(nodes, nodes), blocks.generator(nb)
        assert G.shape == (3, 3 * (2 * nb - 1)) and G.flags.c_contiguous and blocks.generator(nb) is G
        columns = np.column_stack([_band_column(G, nb, c) for c in range(3 * nb)])
        assert np.array_equal(columns, T_bb)
        assert G.nbytes == 8 * 9 * (2 * nb - 1)


def test_lu_factorisations_match_lapack_and_solve():
    rng = np.random.default_rng(3)
    n = 45
    A = rng.normal(size=(n, n)) + 3 * np.eye(n)
    lu_ref, piv_ref = scipy_lu_factor(A)          # LAPACK getrf through scipy
    b = rng.normal(size=n)
    for fn in (factorise, lu_factor):             # the kernels' LU, and the fallback without a LAPACK binding
        flat = A.ravel(order="F").copy()
        piv = np.empty(n, dtype=LAPACK_INT)
        assert fn(flat, n, piv) == 0
        assert np.array_equal(piv - PIVOT_BASE, piv_ref)
        assert np.allclose(flat.reshape(n, n, order="F"), lu_ref, rtol=1e-12, atol=1e-12)
        x = b.copy()
        lu_solve(flat, n, piv, x)
        assert np.allclose(A @ x, b, rtol=1e-12, atol=1e-12)
        assert fn(np.zeros(n * n), n, piv) == 1   # singular: the first zero pivot
