"""The road under the belt and the flexible ring's contact with it: what the rigid ring is loaded with.

:class:`RoadContact` composes the road (base surface + obstacle profile), the road buffered from the
preview input (:class:`PreviewRoad`), the tread's radial run-out and the flexible-ring contact solvers
(one per quantised speed, with the shared flat-road tables of :mod:`.tables`) into one call,
:meth:`RoadContact.contact`: the contact forces on the belt for its position, with the cheapest exact
route -- the flat table where the footprint sees a level road, a full solve where it sees an obstacle.  The
compiled communication step (:mod:`tire_fmu.physics.ring_step`) takes this route itself where it can
(:meth:`RoadContact.route_for`: no preview road, the flexible contact with its table, and a flat, tabulated or
random profile, a rectangular cleat, a pothole or a step, with or without run-out; only the level stretches of
the other profiles) and asks :meth:`RoadContact.contact` for every other contact.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..interface import ModelInputError
from ..parameters import TireParameters
from ..physics.contact import ContactSolver
from ..physics.rigid_ring import ContactForces
from ..physics import ring_step as rs
from ..roads.profiles import (GAUSS8, FlatProfile, GridProfile, Pothole, Profile, RandomProfile, RectangularCleat, Road,
                            RoadError, Step, TabulatedProfile, piecewise_linear_mean, profile_from_spec, varies_across)
from .config import ModelConfig
from .tables import FlatTable, quantised_speed, shared_table

RUNOUT_TABLE = 7200         # samples per revolution of the tabulated run-out profile


class PreviewRoad(Profile):
    """Road profile built from the preview input, sampled over travelled distance (bounded memory).

    The buffer keeps the road from ``keep_behind`` behind the furthest axle position on, so a tire may reverse over
    road it has passed (issue 22): the samples are where the preview sensor saw the road, and a sensor moving back
    over buffered road adds nothing (at standstill the latest height at the sensor's place replaces the last
    sample).  Road before the first sample was never seen and is that sample's height (the start's convention,
    forward as when reversing behind the start); once samples were dropped, :attr:`exact_from` is where the
    buffered road begins, and a footprint behind it is refused by :meth:`RoadContact.contact`.
    """

    def __init__(self, keep_behind: float = 2.0):
        self.s = np.empty(0)
        self.z = np.empty(0)
        self.keep_behind = keep_behind
        #: road coordinate [m] from which the buffered road is the road seen (-inf until a sample was dropped)
        self.exact_from = -np.inf

    def add(self, s: float, z: float, s_now: float) -> None:
        """Record the road height z [m] at road coordinate s [m]; drop samples far behind s_now [m]."""
        if len(self.s) and s <= self.s[-1]:
            if s == self.s[-1] and z != self.z[-1]:
                # standing still: the latest height at that place replaces the sample, in a new array (a rejected
                # step restores the arrays it saved, CoupledTireModel._roll_back)
                self.z = self.z.copy()
                self.z[-1] = z
            return  # reversing: a sensor moving back over buffered road adds nothing
        self.s = np.append(self.s, s)
        self.z = np.append(self.z, z)
        keep = self.s >= s_now - self.keep_behind
        if not keep[0] and keep.sum() >= 2:
            first = max(int(np.argmax(keep)) - 1, 0)
            self.s = self.s[first:]
            self.z = self.z[first:]
            self.exact_from = float(self.s[0])

    def height(self, s):
        s = np.asarray(s, dtype=float)
        if len(self.s) == 0:
            return np.zeros_like(s)
        return np.interp(s, self.s, self.z)

    def mean_height(self, s0, s1):
        if len(self.s) < 2:
            return super().mean_height(s0, s1)
        return piecewise_linear_mean(s0, s1, self.s, self.z)

    def constant_on(self, s0, s1):
        if len(self.s) == 0:
            return 0.0
        return TabulatedProfile.constant_on(self, s0, s1)

    def max_height(self):
        return float(self.z.max()) if len(self.z) else 0.0


class RoadContact:
    """Contact forces on the belt from the road, the preview input and the run-out.

    Args:
        params: tire parameter set.
        config: model configuration (road profile, drum, road-height mode, contact mode and table).
        runout: radial run-out lambda_R(theta) [m] of the material angle theta [rad], or None.
        R_e: effective rolling radius [m].
        n1_stiffness_increment: dk_1 of the flexible ring's n = 1 mode [N/m^2] (modelling choice 2).

    Attributes:
        preview: the road buffered from the preview input (``road_height_mode = "preview"``), else None;
            part of the model's state (replaced by :meth:`reset_preview`).
    """

    def __init__(self, params: TireParameters, config: ModelConfig,
                 runout: Callable[[np.ndarray], np.ndarray] | None, R_e: float, n1_stiffness_increment: float):
        self.params = params
        self.config = config
        profile = config.road_profile
        if not isinstance(profile, Profile):
            profile = profile_from_spec(profile or None)
        self.road = Road(profile, config.drum_radius)
        if config.drum_radius and varies_across(profile):
            raise RoadError("a road varying across y (cross_slope, a grid road) needs the flat base "
                            f"(drum_radius = 0); the drum is its own surface, drum_radius = {config.drum_radius!r} m")
        self.preview = PreviewRoad() if config.road_height_mode == "preview" else None
        self.runout = runout
        self._runout_table = None
        self.R_e = R_e
        self.dk1 = n1_stiffness_increment
        self._solvers: dict[float, tuple[ContactSolver, FlatTable]] = {}
        self._routes: dict[float, Route] = {}
        self._last_route = (None, None)

    # ---- state ----------------------------------------------------------------------------------------
    def reset_preview(self, first_distance: float, first_height: float, s_now: float = 0.0) -> None:
        """Start a new preview buffer with one sample at road coordinate first_distance [m] (at initialisation, the
        axle over s_now [m]); no-op in uniform mode."""
        if self.preview is not None:
            self.preview = PreviewRoad()
            self.preview.add(first_distance, first_height, s_now)

    def set_lateral_position(self, y: float) -> None:
        """See the world road at the lateral position y [m]: a grid road's section at y (in place, so the compiled
        routes keep their arrays; their level regions follow).  A cross slope is the model's lift, not the road's."""
        profile = self.road.profile
        if isinstance(profile, GridProfile):
            profile.set_lateral_position(y)
            self._follow_regions(profile)

    def set_line(self, x_ref: float, y_ref: float, psi: float, s_ref: float, s_lo: float, s_hi: float,
                 y_lift: float) -> None:
        """See a grid road along the heading psi [rad]: the road coordinate s [m] at the world point
        (x_ref + (s - s_ref) cos psi, y_ref + (s - s_ref) sin psi) [m], tabulated on [s_lo, s_hi] in place
        (:meth:`GridProfile.set_line`, with the profile's cross slope as a ramp about y_lift [m], the lateral
        position of the model's uniform lift); the compiled routes keep their arrays and their level regions
        follow.  No-op on a road that is not a grid road."""
        profile = self.road.profile
        if isinstance(profile, GridProfile):
            profile.set_line(x_ref, y_ref, psi, s_ref, s_lo, s_hi, profile.cross_slope, y_lift)
            self._follow_regions(profile)
            if profile.cross_slope != 0.0:               # its ramp moves the bound of the contact search
                for route in self._routes.values():
                    route.rd[rs.R_ZMAX] = self.road.max_height() + self._preview_max()

    def _follow_regions(self, profile: Profile) -> None:
        """The profile's level regions into every compiled route (after its section changed in place)."""
        regions = profile.constant_regions()
        for route in self._routes.values():
            (route.rd[rs.R_LO_END], route.rd[rs.R_LO_CLOSED], route.rd[rs.R_LO_LEVEL], route.rd[rs.R_HI_START],
             route.rd[rs.R_HI_CLOSED], route.rd[rs.R_HI_LEVEL]) = regions

    def warm_states(self) -> dict:
        """{speed: (warm state, tread offset)} of the contact solvers (for bit-identical save/restore)."""
        return {vq: (s.warm_state(), s.tread_offset) for vq, (s, _t) in self._solvers.items()}

    def set_warm_states(self, warm: dict) -> None:
        """Restore :meth:`warm_states` (creating the solvers of speeds not seen yet)."""
        for vq, (w, off) in warm.items():
            if vq not in self._solvers:
                self.solver_for(vq)
            s, _t = self._solvers[vq]
            s.set_warm_state(w)
            s.set_tread_offset(off)          # with the band search radius that went with it

    # ---- contact --------------------------------------------------------------------------------------
    def solver_for(self, speed: float) -> tuple[ContactSolver, FlatTable]:
        """This model's contact solver and the shared flat table at the quantised speed."""
        vq = quantised_speed(speed)
        entry = self._solvers.get(vq)
        if entry is None:
            omega = vq / self.R_e
            compliance, table = shared_table(self.params, vq, self.road, self.R_e, self.dk1)
            full = ContactSolver(self.params, omega, self.R_e, compliance=compliance)
            entry = (full, table)
            self._solvers[vq] = entry
        return entry

    def route_for(self, speed: float) -> "Route":
        """The compiled step's route at the quantised speed (:class:`Route`, :mod:`tire_fmu.physics.ring_step`)."""
        last_speed, route = self._last_route
        if speed == last_speed:
            return route
        vq = quantised_speed(speed)
        route = self._routes.get(vq)
        if route is None:
            solver, table = self.solver_for(speed)
            route = Route(self, solver, table)
            self._routes[vq] = route
        self._last_route = (speed, route)
        return route

    def runout_table(self) -> tuple[np.ndarray, np.ndarray]:
        """(material angle [rad], lambda_R [m]) of the run-out on RUNOUT_TABLE + 1 points (built once)."""
        if self._runout_table is None:
            # tabulated once on 7200 points per revolution (linear interpolation error < 1e-4 of the
            # amplitude up to the 30th harmonic), instead of summing the profile at every step
            grid = 2 * np.pi * np.arange(RUNOUT_TABLE + 1) / RUNOUT_TABLE
            self._runout_table = (grid, np.asarray(self.runout(grid), dtype=float))
        return self._runout_table

    def contact(self, s_axle: float, dx: float, R_belt: float, lift: float, speed: float,
                psi: float) -> ContactForces:
        """Contact forces on the belt with its centre R_belt above the reference, s_axle under the axle.

        Args:
            s_axle: road coordinate under the axle [m]; dx: belt position ahead of the axle [m].
            R_belt: height of the belt centre above the road reference [m].
            lift: uniform road lift [m] (uniform road-height mode; 0 in preview mode).
            speed: rolling speed [m/s]; psi: belt rotation angle [rad] (for the run-out).
        """
        solver, table = self.solver_for(speed)
        s_belt = s_axle + dx
        R_l = R_belt - lift
        z_max = self.road.max_height() + self._preview_max()
        if R_l - self.params.R - self.params.h0 - 0.005 > z_max:
            return ContactForces.none()
        if self.config.contact_mode == "single_point":
            self._check_buffered(s_belt, speed)
            return self._flat(solver, table, R_l - self._level(s_belt))
        band = solver.band(R_l, z_max)
        if band is None:
            return ContactForces.none()
        half = (band.m + 1) * solver.R_e * solver.dphi          # solver.footprint_half_width(R_l, z_max)
        self._check_buffered(s_belt - half, speed)
        const = self._constant_level(s_belt - half, s_belt + half)
        if const is not None and self.runout is None:
            return self._flat(solver, table, R_l - const)
        if self.runout is not None:
            self._belt_angle_runout(solver, psi)
            band = solver.band(R_l, z_max)                      # the run-out widens the band's search
            if band is None:
                solver.solve(R_l, None, z_max)                  # clear: forget the warm start
                return ContactForces.none()
        # the road under the band, sampled once for the reachability test and the solve
        z_road = self._road_under(solver, s_belt, band.x_fwd)
        if self.runout is None and self.config.contact_table:
            level = self._unreachable_obstacle_level(solver, R_l, s_belt, band, z_road)
            if level is not None:
                return self._flat(solver, table, R_l - level)
        n = solver.solve_band(R_l, band, z_road)
        Fz, Fxn, My, length, n = solver.forces()
        # vertical tangent stiffness for the implicit integrator: from the flat table at the same R_l
        K = table(R_l).K if n else 0.0
        return ContactForces(Fz, Fxn, My, length, K, n)

    def _profile(self) -> Profile:
        return self.preview if self.preview is not None else self.road.profile

    def _check_buffered(self, s_rear: float, speed: float) -> None:
        """Refuse a contact whose rear end s_rear [m] lies on preview road that was buffered and dropped (a tire
        reversed more than the buffer keeps): ModelInputError naming speed, the step rejected with the state
        unchanged (``CoupledTireModel.advance``).  Road never sampled, before the first sample, is level at the first
        sample's height (the start's convention, forward as when reversing behind the start)."""
        if self.preview is not None and s_rear < self.preview.exact_from:
            raise ModelInputError("speed", speed, f"the tire reversed onto preview road no longer buffered: the "
                                  f"footprint reaches back to road coordinate {s_rear:.4f} m, the buffer starts at "
                                  f"{self.preview.exact_from:.4f} m (it keeps {self.preview.keep_behind:g} m behind "
                                  "the furthest axle position)")

    def height_at(self, s: float) -> float:
        """Road height [m] at road coordinate s [m] above the road's base level (the profile; in preview mode the
        preview road plus the profile), without the uniform lift of the ``road_height`` input: 0 on a flat road."""
        if self.preview is None and isinstance(self.road.profile, FlatProfile):
            return 0.0
        return self._level(s)

    def _level(self, s: float) -> float:
        """Road height [m] at road coordinate s (the preview road plus the profile in preview mode)."""
        z0 = float(self._profile().height(np.array([s]))[0])
        if self.preview is not None:
            z0 += float(self.road.profile.height(np.array([s]))[0])
        return z0

    def _constant_level(self, s0: float, s1: float) -> float | None:
        """The road's height if it is constant on [s0, s1], else None."""
        const = self._profile().constant_on(s0, s1)
        if const is not None and self.preview is not None:
            c2 = self.road.profile.constant_on(s0, s1)
            const = None if c2 is None else const + c2
        return const

    def _road_under(self, solver: ContactSolver, s_belt: float, x: np.ndarray) -> np.ndarray:
        """Mean road height [m] under the tread segments at forward offsets x [m] from the belt centre."""
        seg = solver.R_e * solver.dphi
        z = self.road.segment_height(s_belt, x, seg)
        if self.preview is not None:
            z = z + self.preview.mean_height(s_belt + x - 0.5 * seg, s_belt + x + 0.5 * seg)
        return np.asarray(z, dtype=float)

    def _belt_angle_runout(self, solver: ContactSolver, psi: float) -> None:
        # the run-out rotates with the belt: material angle theta = phi - psi (thesis frame, material
        # moves towards +phi when rolling forward)
        if self.runout is not None:
            grid, values = self.runout_table()
            solver.set_tread_offset(np.interp(np.mod(solver.phi - psi, 2 * np.pi), grid, values))

    def _unreachable_obstacle_level(self, solver, R_l, s_belt, band, z_road):
        """Road level under the belt if the obstacles in the search band cannot touch the tread, else None.

        The tread of the undeformed ring at node j is at R_l - (R + h0) cos(phi_j) above the reference; the
        ring bulges outward by less than a quarter of the deflection (plus 1 mm) next to the footprint.  If
        every node where the road differs from the level under the belt centre stays above the road by more
        than that margin, the full solve would find the flat-road contact: the table gives it.

        Args:
            solver: the contact solver; R_l: loaded radius [m]; s_belt: road coordinate under the belt [m].
            band: the solver's candidate band at R_l; z_road: the road height under its nodes [m], (nb,).
        """
        x = band.x_fwd
        level = self._level(s_belt)
        base = self.road.base(x) + level
        deviates = np.abs(z_road - base) > 1e-12
        if not deviates.any():
            return level
        r0 = self.params.R + self.params.h0
        margin = 0.25 * max(r0 - (R_l - level), 0.0) + 1e-3
        tread = R_l - r0 * band.cos_phi
        if np.any(deviates & (tread - margin < np.maximum(z_road, base))):
            return None
        return level

    def _flat(self, solver: ContactSolver, table: FlatTable, R_l: float) -> ContactForces:
        """Contact on the level base surface at loaded radius R_l [m]: from the table, or solved."""
        if self.config.contact_table:
            return table(R_l)
        r = solver.solve(R_l, table.road_fn)
        K = table(R_l).K if r.n_contact else 0.0
        return ContactForces(r.Fz, r.Fx_nominal, r.My, r.contact_length, K, r.n_contact)

    def _preview_max(self) -> float:
        return self.preview.max_height() if self.preview is not None else 0.0


class Route:
    """What the compiled step needs of one contact solver (one quantised speed): its route and arrays.

    Attributes:
        rd: the route vector (:data:`tire_fmu.physics.ring_step.R_ROUTE` ...).
        table: the shared flat-road table.
        solver: the model's contact solver.
    """

    def __init__(self, road_contact: RoadContact, solver: ContactSolver, table: FlatTable):
        rc = road_contact
        self.road = rc.road
        self.solver = solver
        self.table = table
        profile = rc.road.profile
        kind = {FlatProfile: rs.PROFILE_FLAT, TabulatedProfile: rs.PROFILE_TABULATED, GridProfile: rs.PROFILE_TABULATED,
                RandomProfile: rs.PROFILE_RANDOM, RectangularCleat: rs.PROFILE_BOX, Pothole: rs.PROFILE_BOX,
                Step: rs.PROFILE_STEP}.get(type(profile))
        rd = np.zeros(rs.N_ROUTE)
        if rc.preview is not None or rc.config.contact_mode != "flexible" or not rc.config.contact_table:
            rd[rs.R_ROUTE] = rs.ROUTE_CALLER
        elif kind is not None:
            rd[rs.R_ROUTE] = rs.ROUTE_SAMPLED
        else:
            # trapezoidal and half-round cleats: level stretches only (their segment means are the caller's)
            rd[rs.R_ROUTE] = rs.ROUTE_CALLER if rc.runout is not None else rs.ROUTE_LEVEL
        rd[rs.R_ZMAX] = rc.road.max_height() + rc._preview_max()
        rd[rs.R_DPHI], rd[rs.R_RE] = solver.dphi, solver.R_e
        (rd[rs.R_LO_END], rd[rs.R_LO_CLOSED], rd[rs.R_LO_LEVEL], rd[rs.R_HI_START], rd[rs.R_HI_CLOSED],
         rd[rs.R_HI_LEVEL]) = profile.constant_regions()
        rd[rs.R_RUNOUT] = 1.0 if rc.runout is not None else 0.0
        rd[rs.R_PROFILE] = rs.PROFILE_FLAT if kind is None else kind
        rd[rs.R_PERIOD] = profile.length if kind == rs.PROFILE_RANDOM else 0.0
        rd[rs.R_BAND_M] = -1
        rd[rs.R_TWO_PI] = 2 * np.pi
        if kind == rs.PROFILE_BOX:
            rd[rs.R_OB_START], rd[rs.R_OB_END], rd[rs.R_OB_HEIGHT] = profile.box()
        elif kind == rs.PROFILE_STEP:
            rd[rs.R_OB_START] = rd[rs.R_OB_END] = profile.position
            rd[rs.R_OB_HEIGHT] = profile.height_m
        self.rd = rd
        empty = np.zeros(0)
        # contiguous samples (a CSV road's are column views of one array): the kernels' one layout, and the one-call
        # step's (models/fast_step.py); a contiguous array is not copied
        self._profile = ((np.ascontiguousarray(profile.s, dtype=float), np.ascontiguousarray(profile.z, dtype=float))
                         if kind in (rs.PROFILE_TABULATED, rs.PROFILE_RANDOM) else (empty, empty))
        self._runout = rc.runout_table() if rc.runout is not None and rd[rs.R_ROUTE] == rs.ROUTE_SAMPLED \
            else (empty, empty)
        # a band's arrays (T_bb's generator, segment base, arcs, cos phi); none yet (a 2-d generator keeps one
        # signature)
        self._band = (np.zeros((3, 3)), empty, empty, empty, empty)
        self._bands: dict[int, tuple] = {}

    def set_band(self, m: int) -> None:
        """Take the arrays of the band of half-width m (the kernel's NEED_BAND; kept per size)."""
        arrays = self._bands.get(m)
        solver = self.solver
        band = solver.band_of(m)
        solver.ensure_band_capacity(band)
        if arrays is None:
            base, arc0, arc1 = self.road.segment_geometry(band.x_fwd, solver.R_e * solver.dphi)
            arrays = (band.T_gen, np.ascontiguousarray(base, dtype=float), np.ascontiguousarray(arc0, dtype=float),
                      np.ascontiguousarray(arc1, dtype=float), band.cos_phi)
            self._bands[m] = arrays
        self._band = arrays
        self.rd[rs.R_BAND_M] = m

    def arrays(self) -> tuple:
        """The contact arrays cx of the kernel (:data:`tire_fmu.physics.ring_step.CX_PHI` ...), as they are now."""
        return self.solver.kernel_buffers() + self._band + self._profile + self._runout + GAUSS8
