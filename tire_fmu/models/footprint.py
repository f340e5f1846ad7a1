"""Read-only access to the footprint (contact nodes and their forces) of a :class:`CoupledTireModel`'s state.

The model's step takes its flat-road contact from a table of lumped forces (:mod:`.tables`), which keeps no node
forces; the out-of-plane brush (:mod:`tire_fmu.physics.out_of_plane`) needs them.  :func:`model_footprint` solves
the contact once more at the belt's current height with the model's own full solver and puts the solver's warm
start back, so the model's later steps are the same numbers as without the call (issue 22: in plane stays
bit-identical).
"""

from __future__ import annotations

from ..physics.contact import ContactResult
from ..physics.out_of_plane import Footprint
from .coupled import CoupledTireModel


def model_footprint(model: CoupledTireModel) -> tuple[ContactResult, Footprint, float]:
    """The footprint at the model's current belt position on the level base road (flat or drum).

    Args:
        model: an initialised model (``initialise`` or a step done); uniform road-height mode.

    Returns:
        (contact result [nodes front to rear, belt-centre frame], :class:`Footprint` for the brush,
        loaded radius R_l [m] = belt centre height above the road).
    """
    grid = model.grid
    inputs = model.inputs
    solver, table = model.road_contact.solver_for(inputs["speed"])
    lift = inputs["road_height"] if model.preview is None else 0.0
    R_l = inputs["axle_z"] + float(grid.y[1]) - lift
    warm = solver.warm_state()
    try:
        result = solver.solve(R_l, table.road_fn)
    finally:
        solver.set_warm_state(warm)
    return result, Footprint.from_contact(result, grid.contact.K), R_l
