"""The rigid ring's Jacobian against central differences of its right-hand side (a shared check of the physics
tests)."""

from __future__ import annotations

import numpy as np

from tire_fmu.physics.rigid_ring import N_STATES


def assert_jacobian_matches_differences(ring, y: np.ndarray, V: float, contact) -> np.ndarray:
    """Every column of ``ring.rhs_and_jacobian``'s J at the state y (9,), speed V [m/s], against central differences
    of its f, with the contact forces of ``contact(dz)`` at the belt's dz (rtol 1e-5); returns J."""
    J = ring.rhs_and_jacobian(y, 0.0, 0.0, V, 0.0, contact(y[1]))[1]
    for j in range(N_STATES):
        eps = 1e-7 * max(abs(y[j]), 1.0)
        yp, ym = y.copy(), y.copy()
        yp[j] += eps
        ym[j] -= eps
        fd = (ring.rhs_and_jacobian(yp, 0.0, 0.0, V, 0.0, contact(yp[1]))[0]
              - ring.rhs_and_jacobian(ym, 0.0, 0.0, V, 0.0, contact(ym[1]))[0]) / (2 * eps)
        np.testing.assert_allclose(J[:, j], fd, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(fd).max()) * 1e-3,
                                   err_msg=f"column {j}")
    return J
