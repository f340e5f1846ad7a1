"""Configuration of the coupled tire model: everything that is not a tire parameter.

The entries that a master can set are the interface's :data:`tire_fmu.interface.CONFIG` (their ranges and
choices are checked from there); ``contact_table``, ``gravity`` and ``max_penetration`` are settings of the
Python API only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Mapping

from ..interface import CONFIG

GRAVITY_DEFAULT = 0.0


@dataclass
class ModelConfig:
    """Configuration of :class:`~tire_fmu.models.coupled.CoupledTireModel`.

    Attributes:
        road_profile: obstacle profile along the road (see :func:`tire_fmu.roads.profiles.profile_from_spec`), or a
            :class:`~tire_fmu.roads.profiles.Profile`.
        rro_profile: radial run-out of the tread (see :mod:`tire_fmu.physics.runout`); '' for a uniform tire.
        drum_radius: drum radius of a rig [m]; 0 = flat road.
        internal_step: integrator step h [s], 1e-5..5e-3.
        road_height_mode: "uniform" or "preview" (see :mod:`tire_fmu.models.coupled`).
        preview_distance: distance ahead of the axle at which the preview input is measured [m], >= 0.
        contact_mode: "flexible" (the flexible-ring footprint samples the road at every node) or
            "single_point" (the road height under the belt centre only, for comparison).
        contact_table: evaluate the flexible ring on flat stretches from a lazily built table of the exact
            flat-road solution versus loaded radius (linear interpolation, 0.025 mm spacing; error below
            0.1 N) instead of a full solve at every step. Obstacles and run-out always use full solves.
        gravity: gravity acting on the belt mass [m/s^2] (default 0: the vehicle's unsprung mass owns it).
        spin_mode: "torque" (the model integrates the rim spin with I_ay from drive_torque) or "speed" (the rim
            spin is prescribed by :meth:`~tire_fmu.models.coupled.CoupledTireModel.set_spin_speed`; issue 22).
        table_prefill: half-width [m] of the loaded-radius band about the static loaded radius whose flat-road table
            points are solved at :meth:`~tire_fmu.models.coupled.CoupledTireModel.initialise` (0: all lazily, on first
            use; the table's content, and every result, does not depend on when a point was solved).
        max_penetration: largest allowed compression of the tire (free radius minus loaded radius) [m]
            before a step is rejected as a deep penetration.
    """

    road_profile: object = ""
    rro_profile: object = ""
    drum_radius: float = 0.0
    internal_step: float = 5e-4
    road_height_mode: str = "uniform"
    preview_distance: float = 0.0
    contact_mode: str = "flexible"
    contact_table: bool = True
    gravity: float = GRAVITY_DEFAULT
    max_penetration: float = 0.08
    spin_mode: str = "torque"
    table_prefill: float = 0.0

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> "ModelConfig":
        """Build from a mapping with (a subset of) the field names; unknown names raise ValueError."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown model setting(s) {unknown}; known: {sorted(known)}")
        return cls(**values)

    def validate(self) -> None:
        """Raise ValueError naming the setting and its value if any value is invalid."""
        for name in ("internal_step", "road_height_mode", "preview_distance", "contact_mode", "drum_radius",
                     "spin_mode", "table_prefill"):
            message = CONFIG[name].check(getattr(self, name))
            if message:
                raise ValueError(message)
        dr = self.drum_radius
        if 0 < dr < 0.3:
            raise ValueError(f"'drum_radius' = {dr!r} m must be 0 (flat road) or >= 0.3 m")
        g = self.gravity
        if not isinstance(g, (int, float)) or not math.isfinite(g) or not 0 <= g <= 100:
            raise ValueError(f"'gravity' = {g!r} m/s2 must be in [0, 100] m/s2")
        mp = self.max_penetration
        if not isinstance(mp, (int, float)) or not math.isfinite(mp) or not 0.005 <= mp <= 0.2:
            raise ValueError(f"'max_penetration' = {mp!r} m must be in [0.005, 0.2] m")
