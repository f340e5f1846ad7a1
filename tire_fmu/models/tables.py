"""Flat-road contact tables and the process-wide cache that shares them between models.

On a flat stretch (no obstacle under the footprint, no run-out) the contact of the flexible ring depends on
the loaded radius only: :class:`FlatTable` tabulates the exact solution lazily on a fine grid and
interpolates it linearly (error below 0.1 N at 0.025 mm spacing), which is also where the integrator's
vertical tangent stiffness comes from.  The ring compliance and the table depend only on the parameters,
the (quantised) speed and the drum, so :func:`shared_table` keeps them for every model of the process.

The table's points are also kept as one array (:attr:`FlatTable.tab`, the layout of
:func:`tire_fmu.physics.ring_step.table_lookup`) that the compiled communication step interpolates without the
GIL.  It is *published*, never written in place: a new point is solved under the table's lock into a copy that
then replaces the array, so a kernel running in another thread reads an array no one writes (no torn rows, on any
memory model), and a point, once published, never changes.  Each point is solved from a fixed anchor, so the
table's content -- and every result -- does not depend on the order or the thread in which points were asked for.
"""

from __future__ import annotations

import threading

import numpy as np

from ..parameters import TireParameters
from ..physics.contact import ContactSolver
from ..physics.flexible_ring import RingCompliance
from ..physics.rigid_ring import ContactForces
from ..physics.out_of_plane import node_shape_kernel
from ..physics.contact_kernel import RESULT_FRONT
from ..physics.ring_step import (CX_OUT_A, CX_OUT_NODE, CX_PHI, CX_RES, N_TAB, N_TAB_SHAPE, TAB_SHAPE, TAB_XC,
                                  table_lookup)
from ..roads.profiles import Road

SPEED_QUANTUM = 0.05        # m/s: the ring compliance is evaluated at the speed rounded to this step
TABLE_SPACING = 2.5e-5      # m: grid of the flat-road contact table (linear interpolation)
SHARED_TABLES_MAX = 32      # (parameters, speed, drum) entries kept by shared_table
TABLE_MARGIN = 128          # grid points the published array grows by beyond a new point (fewer regrowths)

_SHARED_TABLES: dict = {}


def quantised_speed(speed: float) -> float:
    """The speed [m/s] rounded to :data:`SPEED_QUANTUM` at which the ring compliance is evaluated."""
    return round(speed / SPEED_QUANTUM) * SPEED_QUANTUM


def quantum_interval(speed: float) -> tuple[float, float]:
    """An open interval of speeds [m/s] about ``speed`` that :func:`quantised_speed` maps where it maps ``speed``
    (its quantum's edges, 1e-9 of a quantum inside them: a speed there is never rounded to the neighbour)."""
    q = round(speed / SPEED_QUANTUM)
    return (q - 0.5 + 1e-9) * SPEED_QUANTUM, (q + 0.5 - 1e-9) * SPEED_QUANTUM


class FlatTable:
    """Lazily built table of the exact flat-road contact solution versus loaded radius.

    Args:
        solver: the contact solver the table points are solved with (owned by the table).
        road: the road; only its base surface (flat or drum, without obstacles) is used.
        spacing: grid spacing of the loaded radius [m].
    """

    ANCHOR = 16

    def __init__(self, solver: ContactSolver, road: Road, spacing: float = TABLE_SPACING):
        self.solver = solver
        self.h = spacing
        self.points: dict[int, tuple[float, float, float, float, int]] = {}
        self.anchors: dict[int, object] = {}
        #: the published points (see the module docstring): row 0 (index of row 1, spacing), then one row per
        #: grid index (Fz, Fxn, My, length, n, 1 if solved, then the solve's node shape: :meth:`_node_shape`)
        self.tab = np.zeros((1, N_TAB))
        self.tab[0, 1] = spacing
        # the table is shared by every model of the process (shared_table) and its solver runs without the
        # GIL: models stepped from several threads must not solve points on it at the same time
        self._lock = threading.Lock()
        # the base surface (flat, or the drum's curvature, centred under the belt) without obstacles
        seg = solver.R_e * solver.dphi
        if road.drum_radius:
            base = Road(None, road.drum_radius)
            self.road_fn = lambda x: base.segment_height(0.0, x, seg)  # noqa: E731
        else:
            self.road_fn = None

    def _point(self, i: int):
        p = self.points.get(i)
        if p is None:
            with self._lock:
                p = self._solve_point(i)
        return p

    def _solve_point(self, i: int, shapes: dict | None = None):
        """Solve grid point i (under the table's lock: the solver's state is not shared between threads); published
        at once, or, given ``shapes``, kept in :attr:`points` and its shape in ``shapes[i]`` for :meth:`fill_range`'s
        one publication."""
        p = self.points.get(i)
        if p is None:
            # A table point must not depend on the history of solves (bit-identical results for the same
            # inputs whatever was computed before): it is warm-started from a fixed anchor point (every
            # ANCHOR-th grid point, itself solved cold), never from whatever was solved last.
            a = (i // self.ANCHOR) * self.ANCHOR
            warm = self.anchors.get(a)
            if warm is None:
                self.solver.reset_warm_start()
                self.solver.solve(a * self.h, self.road_fn)
                warm = self.solver.warm_state()
                self.anchors[a] = warm
            self.solver.set_warm_state(warm)
            r = self.solver.solve(i * self.h, self.road_fn)
            p = (r.Fz, r.Fx_nominal, r.My, r.contact_length, r.n_contact)
            shape = self._node_shape(r, i * self.h)
            if shapes is None:
                self._publish(i, p, shape)
            else:
                shapes[i] = shape
            self.points[i] = p
        return p

    def _node_shape(self, r, R_l: float) -> np.ndarray:
        """The last solve's footprint for the lateral brush (issue 22): its contact nodes resampled on
        :data:`~tire_fmu.physics.ring_step.N_TAB_SHAPE` segments (:func:`~tire_fmu.physics.out_of_plane.
        node_shape_kernel`, as where the step solves the contact; r the solve's result at loaded radius R_l [m]) as
        segment force / F_z, then the centre / length;
        zeros without contact.  Read only by the out-of-plane layer (the in-plane columns are unchanged)."""
        shape = np.zeros(N_TAB - TAB_SHAPE)
        na = int(r.n_contact)
        if na < 1 or not r.contact_length > 0.0:
            return shape
        solver = self.solver
        b = solver.kernel_buffers()
        x, fz = np.zeros(N_TAB_SHAPE), np.zeros(N_TAB_SHAPE)
        x_c = node_shape_kernel(float(r.contact_length), float(b[CX_RES][RESULT_FRONT]), na,
                                int(solver.band(R_l, 0.0).m), float(solver.R_e), b[CX_OUT_A], b[CX_OUT_NODE], b[CX_PHI],
                                x, fz)
        shape[:N_TAB_SHAPE] = fz / fz.sum()
        shape[TAB_XC - TAB_SHAPE] = x_c / r.contact_length
        return shape

    def _publish(self, i: int, p: tuple, shape: np.ndarray) -> None:
        """Publish point i (under the lock): a copy of :attr:`tab` with the point, grown if i is outside it."""
        tab = self.tab
        first, rows = int(tab[0, 0]), tab.shape[0] - 1
        if rows and first <= i < first + rows:
            new = tab.copy()
        else:
            lo = i - TABLE_MARGIN if not rows else min(first, i - TABLE_MARGIN)
            hi = i + TABLE_MARGIN + 1 if not rows else max(first + rows, i + TABLE_MARGIN + 1)
            new = np.zeros((hi - lo + 1, N_TAB))
            new[0] = tab[0]
            new[0, 0] = lo
            if rows:
                new[first - lo + 1:first - lo + 1 + rows] = tab[1:]
        row = new[i - int(new[0, 0]) + 1]
        row[:TAB_SHAPE] = (*p, 1.0)
        row[TAB_SHAPE:] = shape
        self.tab = new              # one reference assignment: readers see the old array or the new one

    def fill_range(self, lo: int, hi: int) -> None:
        """Solve the grid points lo..hi (inclusive) not in the table yet and publish them in one new array (issue 23:
        a real-time run solves the band its ride reaches at initialisation, not one point per step).  The points are
        those :meth:`fill` would solve one by one (each from its fixed anchor), so results do not change."""
        with self._lock:
            shapes: dict[int, np.ndarray] = {}
            for i in range(lo, hi + 1):
                self._solve_point(i, shapes)
            if not shapes:
                return
            # the table grown to the band by publishing its two end points, then one copy with the others written in
            for end in {min(shapes), max(shapes)}:
                self._publish(end, self.points[end], shapes.pop(end))
            tab = self.tab.copy()
            first = int(tab[0, 0])
            for i, shape in shapes.items():
                row = tab[i - first + 1]
                row[:TAB_SHAPE] = (*self.points[i], 1.0)
                row[TAB_SHAPE:] = shape
            self.tab = tab          # published as _publish does: one reference assignment

    def fill(self, i: int) -> None:
        """Solve grid point i if it is not in the table yet (what :func:`table_lookup` reported missing)."""
        self._point(i)

    def __call__(self, R_l: float) -> ContactForces:
        """Interpolated contact forces at loaded radius R_l [m]; K is the slope of Fz between the grid points
        (:func:`tire_fmu.physics.ring_step.table_lookup`)."""
        c = np.empty(6)
        R_l = float(R_l)
        while True:
            missing = table_lookup(self.tab, R_l, c)
            if missing < 0:
                return ContactForces(float(c[0]), float(c[1]), float(c[2]), float(c[3]), float(c[4]), int(c[5]))
            self.fill(missing)


def shared_table(params: TireParameters, speed_q: float, road: Road, R_e: float,
                 n1_stiffness_increment: float) -> tuple[RingCompliance, FlatTable]:
    """The ring compliance and flat-road table of (params, speed_q, drum), shared by every model of the process.

    Table points are solved cold (from fixed anchors), so sharing them cannot change any result, e.g.
    across FMU resets and sweep runs.  The cache keeps the :data:`SHARED_TABLES_MAX` newest entries.

    Args:
        params: tire parameter set.
        speed_q: quantised rolling speed [m/s] (:func:`quantised_speed`).
        road: the road (its drum radius is part of the key).
        R_e: effective rolling radius [m] (a function of params).
        n1_stiffness_increment: dk_1 of the n = 1 mode [N/m^2] (a function of params).
    """
    key = (tuple(sorted(params.as_dict().items())), speed_q, road.drum_radius)
    shared = _SHARED_TABLES.get(key)
    if shared is None:
        omega = speed_q / R_e
        compliance = RingCompliance(params, omega, n1_stiffness_increment)
        flat = ContactSolver(params, omega, R_e, compliance=compliance)
        shared = (compliance, FlatTable(flat, road))
        if len(_SHARED_TABLES) >= SHARED_TABLES_MAX:
            _SHARED_TABLES.pop(next(iter(_SHARED_TABLES)))
        _SHARED_TABLES[key] = shared
    return shared
