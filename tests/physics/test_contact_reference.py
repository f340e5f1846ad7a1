"""The compiled contact solve against values stored from the numpy implementation it replaced (issue 13).

``data/contact_reference.json`` holds the results of :func:`sequence` computed with the pre-port numpy/LAPACK
solver (main at e2360b2 -- the physics with the centrifugal hoop tension -- plus the random road of 7d8c00f): flat-road solves warm-started along a deflection sweep, cold and warm solves of a
rolling ring, a cleat rolling through the footprint on a drum, a seeded rough road and a rotating run-out.
Regenerated from the compiled solve for issue 24 (the Coulomb limit of the tread shear moved from the tread's
frame to the road's, ``physics/tread.py``; before that change the compiled solve reproduced the numpy values to
1e-9), so from then on it is a change detector of the compiled solve.
The compiled solve must reproduce them to 1e-9 (forces relative to the vertical force, displacements relative
to their largest value), with the same contact sets.
Regenerate only deliberately: ``python tests/physics/test_contact_reference.py OUT.json``.
"""

import json
import sys
from pathlib import Path

import numpy as np

from tire_fmu.parameters import load_parameter_set
from tire_fmu.physics.contact import ContactSolver
from tire_fmu.roads.profiles import RectangularCleat, Road, profile_from_spec

DATA = Path(__file__).parent / "data" / "contact_reference.json"


def sequence():
    """The solves of the reference, as a list of dicts (Fz, Fx, My, L, nodes, p_sigma, p_tau, ring, gap)."""
    p = load_parameter_set()
    R0 = p.R + p.h0
    out = []

    def rec(r):
        out.append({"Fz": r.Fz, "Fx": r.Fx_nominal, "My": r.My, "L": r.contact_length,
                    "nodes": r.nodes.tolist(), "p_sigma": r.p_sigma.tolist(), "p_tau": r.p_tau.tolist(),
                    "ring": r.ring.ravel().tolist(), "gap": r.complementarity_gap})

    s = ContactSolver(p)
    for d in np.arange(0.002, 0.04, 0.0034):
        rec(s.solve(R0 - d))
    rolling = ContactSolver(p, omega=60.0)
    for d in (0.01, 0.03, 0.0005):
        rolling.reset_warm_start()
        rec(rolling.solve(R0 - d))
        rec(rolling.solve(R0 - d - 1e-4))
    drum = ContactSolver(p, omega=25.0)
    road = Road(RectangularCleat(0.01, 0.02, 0.0), 1.0)
    seg = drum.R_e * drum.dphi
    for k in range(0, 120, 3):
        sc = -0.12 + k * 0.002
        rec(drum.solve(R0 - 0.015, lambda x, sc=sc: road.segment_height(sc, x, seg), 0.01))
    rough = ContactSolver(p, omega=26.0)
    rr = Road(profile_from_spec("random:rms=0.004,seed=1,length=50"))
    for k in range(40):
        sc = 1.0 + k * 0.0042
        rec(rough.solve(R0 - 0.018 + 0.003 * np.sin(k / 7), lambda x, sc=sc: rr.segment_height(sc, x, seg),
                        rr.max_height()))
    runout = ContactSolver(p, omega=30.0)
    th = 2 * np.pi * np.arange(p.n_nodes) / p.n_nodes
    for k in range(8):
        runout.set_tread_offset(0.0005 * np.cos(th - 0.3 * k) + 0.0002 * np.cos(3 * th))
        rec(runout.solve(R0 - 0.02))
    rec(s.solve(R0 + 0.001))
    rec(s.solve(R0 - 0.02))
    return out


def test_compiled_contact_reproduces_the_numpy_solver():
    ref = json.loads(DATA.read_text())
    new = sequence()
    assert len(new) == len(ref)
    for a, b in zip(ref, new):
        assert a["nodes"] == b["nodes"]                      # the same contact sets
        scale = max(abs(a["Fz"]), 1.0)
        for k in ("Fz", "Fx", "My", "L"):
            tol = 1e-9 * (0.2 if k == "L" else scale)        # L against a 0.2 m footprint scale
            assert abs(a[k] - b[k]) <= tol, (k, a[k], b[k])
        for k in ("p_sigma", "p_tau"):
            assert np.allclose(b[k], a[k], rtol=0, atol=1e-9 * scale)
        if a["ring"]:
            # the displacements (u, v, beta) to 1e-9 of the largest of each kind, plus 1e-10 (m, rad): the stored
            # values are themselves only that accurate.  Newton stopped at an *estimated* error of 1e-12, and against
            # a solve at 1e-15 the stored reference is off by up to 8.7e-11 rad (entry 34, three nodes in contact,
            # beta up to 0.038 rad: 2.3e-9 of it), the compiled solve by at most 3.2e-12 (its bordered factors and
            # trial sets of issue 13 take another iteration path to the same solution)
            ra, rb = np.reshape(a["ring"], (-1, 3)), np.reshape(b["ring"], (-1, 3))
            assert np.all(np.abs(rb - ra) <= 1e-9 * np.abs(ra).max(axis=0) + 1e-10)
        assert abs(a["gap"] - b["gap"]) <= 1e-12


if __name__ == "__main__":
    Path(sys.argv[1]).write_text(json.dumps(sequence()))
