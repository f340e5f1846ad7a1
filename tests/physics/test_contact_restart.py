"""The contact solve's cold restart after a failed warm start (issue 23's rough road, the front-left tire at
t = 1.537 s, 0.5 ms internal step; the model-level replay is ``tests/models/test_rough_road_restart.py``).

Data (``data/rough_road_warm_start.npz``, recorded from that run): the solver's warm state before the failing solve
(the previous grid interval's solution on the 71-node band and its contact set, positions 23-48), the loaded radius
R_l = 0.313547 m and the road under the band (``Road.segment_height``) at the failing road position and at 15 positions
in 0.52 mm steps between the previous interval's and it.  From that warm start Newton on the start set (24 nodes)
cycled for 40 iterations between the footprint sliding forwards and backwards: most start nodes are in tension or
in full slip under the moved road, so the Jacobian has almost no tread shear stiffness.
"""

from pathlib import Path

import numpy as np
import pytest

from tire_fmu.parameters import load_parameter_set
from tire_fmu.physics.contact import ContactSolver
from tire_fmu.physics.contact_kernel import KEY_LAST, N_KEY, STATE_HAS_WARM, STATE_SET_MOVED, STATE_WARM_NB

DATA = np.load(Path(__file__).parent / "data" / "rough_road_warm_start.npz")


def solver_with_warm_start() -> ContactSolver:
    """The route's solver at the run's speed (omega, R_e, the n = 1 stiffness increment of the model) with the
    recorded warm state (no factorised set: the failure does not depend on it)."""
    params = load_parameter_set("thesis_205_55R16_identified")
    solver = ContactSolver(params, float(DATA["omega"]), float(DATA["R_e"]), n1_stiffness_increment=float(DATA["dk1"]))
    st, _, key, key_d, lu_m, piv = solver.warm_state()
    warm_y = DATA["warm_y"]
    nb = len(warm_y)
    st[STATE_HAS_WARM], st[STATE_WARM_NB], st[STATE_SET_MOVED] = 1, nb, int(DATA["set_moved"])
    last = KEY_LAST * (len(key) // N_KEY)
    key[last:last + nb] = DATA["last_set"]
    solver.set_warm_state((st, warm_y, key, key_d, lu_m, piv))
    return solver


def test_the_recorded_warm_start_solves_to_the_continuations_solution():
    """Before the cold restart this solve raised ContactError.  Since the Coulomb limit is applied in the road frame
    (issue 24: the friction cone turned by the tread tilt) Newton converges from this warm start itself (measured:
    no restart, the same 28-node solution); with the tread-frame cone it needed the restart.  Either way the solve
    must reach the continuation's solution."""
    solver = solver_with_warm_start()
    band = solver.band_of(int(DATA["m"]))
    na = solver.solve_band(float(DATA["R_l"]), band, DATA["z_band"][-1])
    assert solver.cold_restarts <= 1
    Fz, Fx, My, length, n = solver.forces()
    assert n == na == 28 and Fz > 0
    # a second route to the same solution: continuation from the same warm start in 16 road steps of 0.52 mm, each
    # solve warm-started by the last (no restart needed).  The two agree to the solves' tolerance: Newton stops at
    # 1e-13 m (NEWTON_TOL) of displacement, x the tread stiffness k_E = 4.6e5 N/m of a node, over 28 nodes: 1.3e-6 N
    # (measured 2e-9 N in Fz, 1.6e-8 N in Fx)
    cont = solver_with_warm_start()
    for z in DATA["z_band"]:
        cont.solve_band(float(DATA["R_l"]), cont.band_of(int(DATA["m"])), z)
        assert cont.cold_restarts == 0
    Fz_c, Fx_c, My_c, length_c, n_c = cont.forces()
    assert n_c == n
    assert Fz == pytest.approx(Fz_c, abs=1.3e-6) and Fx == pytest.approx(Fx_c, abs=1.3e-6)
    assert My == pytest.approx(My_c, abs=1.3e-6 * 0.32) and length == pytest.approx(length_c, abs=1e-9)


def test_a_warm_start_that_converges_is_not_restarted():
    # the first continuation step converges from the warm start: no restart, and the solver keeps warm-starting
    solver = solver_with_warm_start()
    solver.solve_band(float(DATA["R_l"]), solver.band_of(int(DATA["m"])), DATA["z_band"][0])
    assert solver.cold_restarts == 0 and solver.warm_state()[0][STATE_HAS_WARM] == 1


def test_a_warm_state_far_from_the_input_is_not_taken_for_a_lift_off():
    """A warm state far from the input (the recorded one scaled by 30: tens of mm of ring displacement) empties the
    contact set in the active-set loop; the undeformed ring still penetrates the road there, so an empty set is not
    the solution: the solve is solved again from the undeformed ring and reaches the 28-node contact (before: it
    ended 'clear', F_z = 0)."""
    ref = solver_with_warm_start()
    ref.solve_band(float(DATA["R_l"]), ref.band_of(int(DATA["m"])), DATA["z_band"][-1])
    solver = solver_with_warm_start()
    st, y, key, key_d, lu, piv = solver.warm_state()
    solver.set_warm_state((st, 30.0 * y, key, key_d, lu, piv))
    na = solver.solve_band(float(DATA["R_l"]), solver.band_of(int(DATA["m"])), DATA["z_band"][-1])
    assert solver.cold_restarts == 1 and na == 28
    assert solver.forces()[0] == pytest.approx(ref.forces()[0], abs=1.3e-6)
