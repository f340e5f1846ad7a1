"""Flat-road contact tables and their process-wide cache."""

import numpy as np
import pytest

from tire_fmu.models.coupled import n1_stiffness_increment
from tire_fmu.models.tables import TABLE_SPACING, FlatTable, quantised_speed, shared_table
from tire_fmu.physics.contact import ContactSolver
from tire_fmu.roads.profiles import Road


def test_table_interpolates_exact_solves_and_is_history_free(params):
    solver = ContactSolver(params)
    table = FlatTable(ContactSolver(params), Road())
    R0 = params.R + params.h0
    i = int((R0 - 0.015) / TABLE_SPACING)
    at_grid = table(i * TABLE_SPACING)
    exact = solver.solve(i * TABLE_SPACING)
    assert at_grid.Fz == pytest.approx(exact.Fz, rel=1e-9) and at_grid.n == exact.n_contact
    # between grid points: linear in R_l, K the slope dFz/dR_l (< 0)
    mid = table((i + 0.5) * TABLE_SPACING)
    nxt = table((i + 1) * TABLE_SPACING)
    assert mid.Fz == pytest.approx(0.5 * (at_grid.Fz + nxt.Fz), rel=1e-12)
    assert mid.K == pytest.approx((nxt.Fz - at_grid.Fz) / TABLE_SPACING, rel=1e-12) and mid.K < 0
    # a point does not depend on what the table solved before
    fresh = FlatTable(ContactSolver(params), Road())
    assert fresh((i + 0.5) * TABLE_SPACING) == mid


def test_shared_table_is_one_per_parameters_speed_and_drum(params):
    dk1 = n1_stiffness_increment(params)
    a = shared_table(params, quantised_speed(10.01), Road(), params.R, dk1)
    assert shared_table(params, quantised_speed(9.99), Road(), params.R, dk1) is a
    assert shared_table(params, quantised_speed(10.1), Road(), params.R, dk1) is not a
    assert shared_table(params, quantised_speed(10.0), Road(None, 1.0), params.R, dk1) is not a
    assert np.isclose(quantised_speed(10.01), 10.0)


def test_table_points_solved_from_two_threads_are_the_sequential_ones(params):
    # the contact kernels run without the GIL: a table shared by models in two threads solves each point
    # under its lock, so the points are those of a table filled from one thread (bit for bit)
    import threading

    R0 = params.R + params.h0
    grid = [int((R0 - 0.02) / TABLE_SPACING) + k for k in range(0, 96, 3)]
    sequential = FlatTable(ContactSolver(params), Road())
    expected = [sequential._point(i) for i in grid]
    shared = FlatTable(ContactSolver(params), Road())
    results = [None, None]

    def fill(slot, order):
        results[slot] = {i: shared._point(i) for i in order}

    threads = [threading.Thread(target=fill, args=(0, grid)), threading.Thread(target=fill, args=(1, grid[::-1]))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [results[0][i] for i in grid] == expected and [results[1][i] for i in grid] == expected
