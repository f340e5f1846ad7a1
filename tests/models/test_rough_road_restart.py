"""Issue 23's rough-road failure: the full vehicle on the 4 mm random road at 60 km/h stopped at t = 1.537 s at the
tires' default internal step (0.5 ms), the front-left tire's contact Newton iteration not converging in 40 steps
(R_l = 0.313547 m, 24 contact nodes).

The data file holds that tire's inputs as the vehicle's project master gave them (``scenarios/vehicle_rough_road.toml``
with ``internal_step = 5e-4``, tire_fl, 1 ms communication steps, t = 0 .. 1.56 s; the other inputs were 0 or, for
the lateral ones, below 3e-16).  Cause: the warm start of that solve is the previous grid interval's solution, 8.3 mm of
road earlier; under the moved road most of its footprint nodes are in tension (no friction capacity) or in full slip
(tanh saturated), so the Jacobian has almost no tread shear stiffness and Newton cycles between the footprint sliding
forwards and backwards.  The fix (``physics/contact_kernel.py``, ``solve_kernel``) solves such a failed warm start
again from the undeformed ring.
"""

import numpy as np
import pytest
from recorded_tire import replay

T_FAIL = 1.537          # the step [t, t + 1 ms] that failed at 0.5 ms


@pytest.fixture(scope="module")
def runs():
    return {h: replay(h) for h in (5e-4, 2.5e-4, 1.25e-4)}


def test_default_step_passes_the_failing_solve_and_converges_at_second_order(runs):
    t, fz_h = runs[5e-4]
    _, fz_h2 = runs[2.5e-4]
    _, fz_h4 = runs[1.25e-4]
    assert t[-1] > T_FAIL + 0.02
    # Over the 20 ms from the failing step on (the tire from 4500 N of peak load down through 3800 N), the forces at
    # the default step differ from the halved step's as the integrator's order predicts: the linearly implicit
    # midpoint rule is second order (on a linear system it is the trapezoidal rule, tests/models/test_integrator.py),
    # so halving h again shrinks the difference by 4 (Richardson; 3-5 allowed for the higher-order terms and the
    # road, sampled at the grid intervals' midpoints, which move with h).  A solve that settled on another contact
    # state, or a force jump at the restarted solve, breaks that ratio.  Measured: max differences 31.5 N and 7.7 N,
    # ratio 4.08 (3.91 over the whole 1.56 s); the differences oscillate smoothly through the failing step.
    window = (t >= T_FAIL) & (t <= T_FAIL + 0.02)
    d1 = np.max(np.abs(fz_h[window] - fz_h2[window]))
    d2 = np.max(np.abs(fz_h2[window] - fz_h4[window]))
    assert 3.0 < d1 / d2 < 5.0, (d1, d2)
    # the default step's error (Richardson: 4/3 of its difference to the halved step) below 2 % of the load it
    # carries at every sample (measured at most 1.1 %)
    assert np.all(4 / 3 * np.abs(fz_h[window] - fz_h2[window]) < 0.02 * fz_h4[window])
    # physical: the tire carries its load (F_z within [0.5, 3] x the static corner load, 2626 N, over the window)
    assert np.all((fz_h[window] > 0.5 * 2626.0) & (fz_h[window] < 3 * 2626.0))
