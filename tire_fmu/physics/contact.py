"""Tread-road contact of the flexible ring: geometric compatibility and contact pressures (Sec. 3.2.2).

Frame (thesis, Fig. 3.2): origin at the ring centre, z downward, x in the direction of the road's velocity
relative to the axle (i.e. *backwards* for a vehicle driving forward), phi measured from the downward z-axis
towards +x.  The ring's material moves in +phi, so tread enters the footprint at phi < 0 (the leading
edge, in front of the axle) and leaves at phi > 0.  Public results are converted to the TYDEX-like frame of
the package (x forward, z up) in :class:`ContactResult`.

For a contact node i at angle phi_i the tread surface point B is placed on the road (full adhesion):

    x_B = R_e phi_i                                                       Eq. (3.94) (printed "R_e Omega", a
                                                                          typo: (3.96)-(3.97) use R_e phi)
    z_B = R_l - z_w(x_B)                                                  Eq. (3.95)

which gives the tread's normal and tangential deformation (exact, Eqs. 3.96-3.97)

    u_s = -(R+u) cos(beta) - v sin(beta) + x_B sin(eta) + z_B cos(eta)
    v_s =  (R+u) sin(beta) - v cos(beta) + x_B cos(eta) - z_B sin(eta),    eta = phi + beta  (3.89, 3.93)

the tread forces F_ns = k_E (u_s - (h0 + lambda_R)) (Eqs. 3.98, 4.119), F_ts = k_G v_s (3.99) limited by
Coulomb friction (see :meth:`tire_fmu.physics.tread.Tread.forces`: the one addition to the thesis's contact
model), the generalised forces on the ring (3.100) and the contact pressures in the road frame (3.101).
The tread's kinematics and forces are in :mod:`.tread`, Newton's method on one contact set in
:mod:`.contact_newton`; this module holds the warm-start policy, the active-set loop and the result.

Solution method.  The thesis linearises (3.96)-(3.100) about U = 0 into Q = F + H U (3.102, App. B.2) and
then iterates by successive substitution into the exact conditions.  We solve the same exact equations
U = T Q(U) by Newton's method: its first iterate from U = 0 *is* the linearised system (I - T H) U = T F,
and each further iterate re-linearises the exact conditions about the current U, which converges
quadratically where plain substitution converges linearly.  H is derived analytically from (3.96)-(3.100)
(the printed coefficients (B.165)-(B.170) contain evident typos, e.g. terms R_e phi^2 cos(phi) that are not
the derivative of any term of (3.96)); ``tests/physics/test_tread.py`` checks our H against finite differences.
Convergence: Newton stops after a step max |dU| < 1e-9 (m or rad); with quadratic convergence the
remaining error is of the order of that step squared (< 1e-15), far below 1e-9 N of contact force.

The set of nodes in contact is found by an active-set loop: nodes whose undeformed tread penetrates the
road start active; after each converged Newton solve, nodes with a tensile normal force leave and nodes
whose tread surface penetrates the road join, until the set is stable.

Tread stiffness per node: ``k_Es_per_length * R * dphi`` (see ``parameters/sets.py`` for the unit reading).

Compiled: the whole solve for one input -- band geometry, warm start, active-set loop, Newton with its LU
factorisation, tread forces, compliance gathers and the result quantities -- is one numba kernel
(:func:`~.contact_kernel.solve_kernel`, GIL released, cached across processes and FMU loads, see :mod:`._jit`).
:class:`ContactSolver` keeps what is not per solve: the band's compliance block per band size, the buffers the
kernel keeps its warm state in, and the result objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..numerics._jit import LAPACK_INT
from .contact_kernel import (ACTIVE_SET_MAX_ITER, KEY_POS, N_KEY, N_RESULTS, N_STATE, OUT_B, OUT_FN, OUT_FT, OUT_PS,
                             OUT_PT, OUT_U, RESULT_DETAIL, RESULT_FX, RESULT_FZ, RESULT_GAP, RESULT_ITERATIONS,
                             RESULT_LENGTH, RESULT_MY, RESULT_NA, RESULT_RESTARTS, RESULT_STATUS, STATE_HAS_KEY,
                             STATE_HAS_WARM, STATE_HAVE_LU, STATE_KEY_N, STATE_KEY_NB, STATE_WARM_NB, STATUS_CLEAR,
                             STATUS_NEWTON_FAILED, STATUS_NOT_FINITE, STATUS_SETTLED, STATUS_SINGULAR,
                             band_half_width, gather_set_block, solve_kernel)
from .contact_newton import ComplianceBlocks, ContactError
from .flexible_ring import RingCompliance
from .tread import Tread, TreadGeometry
from ..parameters import TireParameters

__all__ = ["ACTIVE_SET_MAX_ITER", "ContactError", "ContactResult", "ContactSolver", "RoadHeightFn"]

RoadHeightFn = Callable[[np.ndarray], np.ndarray]
"""Road height [m] (up positive) at forward offsets x [m] from the axle."""




@dataclass
class ContactResult:
    """Result of one steady-state contact solve.

    All forces are those the road exerts on the tire, in the package frame (x forward, z up).

    Attributes:
        nodes: indices of the nodes in contact, shape (Nc,), ordered front (leading edge) to rear.
        phi: their angles in the thesis frame [rad], shape (Nc,) (negative = in front of the axle).
        x: their forward positions relative to the axle [m], shape (Nc,).
        normal_force, shear_force: nodal tread forces F_ns, F_ts (Eqs. 3.98-3.99) [N], shape (Nc,);
            F_ns < 0 in compression.
        p_sigma, p_tau: nodal contact forces in the road frame, Eq. (3.101) [N], thesis signs.
        Fz: vertical force -sum(p_sigma) [N] (Eq. 3.103), > 0 when the tire carries load.
        Fx_nominal: nominal longitudinal force [N] (Eq. 3.104, converted to x forward).
        My: rolling moment about the axle [N.m], Eq. (3.109), about +y (y to the left): < 0 opposes
            forward rolling.
        contact_length: footprint length [m], edges interpolated where the tread gap closes.
        ring: ring displacements (u, v, beta) at the contact nodes, shape (Nc, 3).
        newton_iterations: total Newton iterations used.
        complementarity_gap: largest penetration [m] of a node left out of contact (0 unless the
            active set had to be settled by taking the common part of a cycling pair of sets).
    """

    nodes: np.ndarray
    phi: np.ndarray
    x: np.ndarray
    normal_force: np.ndarray
    shear_force: np.ndarray
    p_sigma: np.ndarray
    p_tau: np.ndarray
    Fz: float
    Fx_nominal: float
    My: float
    contact_length: float
    ring: np.ndarray
    newton_iterations: int
    node_length: float
    width: float
    complementarity_gap: float = 0.0

    @property
    def n_contact(self) -> int:
        """Number of nodes in contact."""
        return int(len(self.nodes))

    @property
    def normal_pressure(self) -> np.ndarray:
        """Normal contact pressure [Pa] (compression positive) at the contact nodes, nodal force / (dx b)."""
        return -self.p_sigma / (self.node_length * self.width)

    @property
    def shear_pressure(self) -> np.ndarray:
        """Shear contact pressure [Pa] at the contact nodes, forward positive on the tire."""
        return -self.p_tau / (self.node_length * self.width)


class _Band:
    """The candidate band of 2m + 1 nodes centred on node 0 and what depends on its size only."""

    __slots__ = ("T_gen", "cos_phi", "m", "nodes", "x_fwd")

    def __init__(self, m: int, nodes: np.ndarray, phi: np.ndarray, R_e: float, T_gen: np.ndarray):
        self.m = m
        self.nodes = nodes          # node indices, front to rear, (nb,)
        self.x_fwd = -R_e * phi     # forward positions -R_e phi [m], (nb,)
        self.cos_phi = np.cos(phi)  # (nb,)
        self.T_gen = T_gen          # compliance among the band nodes: T_bb's generator (ComplianceBlocks.generator)


class ContactSolver:
    """Steady-state contact of the rotating flexible ring with a road (Eqs. 3.88-3.104, 3.109).

    Args:
        params: tire parameter set.
        omega: ring rotation speed [rad/s] (0 for a static test).
        effective_radius: R_e of Eqs. (3.94)-(3.97) [m]; default: the ring mean radius R. For an
            inextensible belt the mid-line keeps its arc length, so in a flat footprint the node at phi lies
            at x = R phi and R_e = R makes the free-rolling tread shear-free in the flat part.
        n1_stiffness_increment: see :func:`tire_fmu.physics.flexible_ring.modal_coefficients`.
        compliance: a precomputed :class:`RingCompliance` (must match params/omega) to share between solvers.
    """

    def __init__(self, params: TireParameters, omega: float = 0.0, effective_radius: float | None = None,
                 n1_stiffness_increment: float = 0.0, compliance: RingCompliance | None = None):
        self.params = params
        self.compliance = compliance or RingCompliance(params, omega, n1_stiffness_increment)
        self.omega = self.compliance.omega
        self.R = params.R
        self.R_e = float(params.R if effective_radius is None else effective_radius)
        N = params.n_nodes
        self.n_nodes = N
        self.dphi = 2.0 * np.pi / N
        # tread stiffness per node: the per-length stiffness times the node's arc length
        self.tread = Tread(self.R, params.k_Es_per_length * params.R * self.dphi,
                           params.k_Gs_per_length * params.R * self.dphi, params.mu)
        self.phi = np.ascontiguousarray(self.compliance.phi, dtype=float)
        self.tread_offset = np.zeros(N)                               # lambda_R per node, Eq. (4.119)
        # outer radius bound of the band search, in an array the model's compiled step updates with the run-out
        self._r_out_cell = np.array([self.R + params.h0 + 0.02])
        self._bands: dict[int, _Band] = {}
        self._blocks = ComplianceBlocks(self.compliance)
        self._consts = self.tread.constants()
        self._geo = np.array([self.R_e, params.h0, float(N)])
        # the kernel's state (warm start, factorised set) and outputs, sized for the widest band
        nb_max = 2 * (N // 4 + 2) + 1
        self._st = np.zeros(N_STATE, dtype=np.int64)
        self._warm_y = np.zeros((nb_max, 3))
        self._nb_max = nb_max
        self._key = np.zeros(N_KEY * nb_max, dtype=np.int64)        # sections KEY_POS, KEY_LAST of solve_kernel
        self._key_d = np.zeros(9 * nb_max)
        self._lu_piv = np.zeros(3 * nb_max, dtype=LAPACK_INT)
        self._lu_taa = np.zeros(0)
        self._lu_m = np.zeros(0)
        self._res = np.zeros(N_RESULTS)
        self._out_a = np.zeros(nb_max, dtype=np.int64)
        self._out_node = np.zeros((nb_max, 7))
        self._band = None                                             # band of the last solve

    # ---- configuration --------------------------------------------------------------------------------
    def set_tread_offset(self, offset: np.ndarray) -> None:
        """Set the radial run-out lambda_R [m] at each spatial node (Eq. 4.119), shape (n_nodes,)."""
        offset = np.ascontiguousarray(offset, dtype=float)
        if offset.shape != (self.n_nodes,) or not np.all(np.isfinite(offset)):
            raise ValueError(f"tread offset must be {self.n_nodes} finite values [m]")
        self.tread_offset = offset
        self._r_out = self.R + self.params.h0 + max(float(offset.max()), 0.0) + 0.02

    @property
    def _r_out(self) -> float:
        """Outer radius bound of the band search [m]: R + h0 + the largest run-out (>= 0) + 20 mm."""
        return float(self._r_out_cell[0])

    @_r_out.setter
    def _r_out(self, value: float) -> None:
        self._r_out_cell[0] = value

    def reset_warm_start(self) -> None:
        """Forget the previous solution and factorisation (next solve starts cold)."""
        self._st[:] = 0

    def warm_state(self):
        """Everything a solve depends on besides its inputs (a copy, for bit-identical state save/restore).

        The factorised set's T_aa is not part of it (:meth:`set_warm_state` gathers it again from the band
        block): flat tables keep one state per anchor point.
        """
        st = self._st.copy()
        nk = int(st[STATE_KEY_N]) if st[STATE_HAS_KEY] else 0
        n3_lu = 3 * nk if st[STATE_HAVE_LU] else 0
        return (st, self._warm_y[:st[STATE_WARM_NB]].copy(), self._key.copy(), self._key_d[:9 * nk].copy(),
                self._lu_m[:n3_lu * n3_lu].copy(), self._lu_piv[:n3_lu].copy())

    def set_warm_state(self, state) -> None:
        """Restore a state returned by :meth:`warm_state`."""
        st, warm_y, key, key_d, lu_m, piv = state
        self._st[:] = st
        self._warm_y[:len(warm_y)] = warm_y
        self._key[:] = key
        self._key_d[:len(key_d)] = key_d
        if st[STATE_HAS_KEY]:
            # T_aa of the factorised set in the order of its unknowns, gathered by the kernel's own gather
            nb, nk = int(st[STATE_KEY_NB]), int(st[STATE_KEY_N])
            pos = self._key[KEY_POS * self._nb_max:KEY_POS * self._nb_max + nk]
            self._ensure_lu_capacity(9 * nk * nk)
            gather_set_block(pos, nk, self.band_of(nb // 2).T_gen, nb, self._lu_taa,
                             np.empty(3 * nk, dtype=np.int64))
        self._lu_m[:len(lu_m)] = lu_m
        self._lu_piv[:len(piv)] = piv

    def kernel_buffers(self) -> tuple:
        """The arrays :func:`solve_kernel` takes besides the input and the band, as they are now: (phi, tread offset,
        tread constants, geometry, state, warm displacements, factorised and last sets, D blocks, T_aa, LU factors,
        pivots, results, contact positions, per-node output), then the cell of the band search's outer radius.
        The LU buffers grow (:meth:`ensure_band_capacity`): ask again after that."""
        return (self.phi, self.tread_offset, self._consts, self._geo, self._st, self._warm_y, self._key, self._key_d,
                self._lu_taa, self._lu_m, self._lu_piv, self._res, self._out_a,
                self._out_node, self._r_out_cell)

    @property
    def band_half_width(self) -> int:
        """Half-width m of the band of the last :meth:`solve_band` (the band whose nodes the result arrays of
        :meth:`kernel_buffers` index), -1 before any; the compiled step's own solves do not set it."""
        return -1 if self._band is None else int(self._band.m)

    def ensure_band_capacity(self, band: _Band) -> None:
        """Size the LU buffers for solves on ``band`` (what :meth:`solve_band` does before each solve)."""
        self._ensure_lu_capacity(9 * len(band.nodes) ** 2)

    @property
    def cold_restarts(self) -> int:
        """1 when the last solve's warm start failed and it was solved again from the undeformed ring (issue 23's
        rough road; see :func:`~.contact_kernel.solve_kernel`), else 0."""
        return int(self._res[RESULT_RESTARTS])

    def failure_message(self, R_l: float, status: int) -> str:
        """The message of a solve at R_l [m] that ended with ``status`` (not settled, not clear)."""
        return self._failure(R_l, status)

    def _ensure_lu_capacity(self, size: int) -> None:
        """Grow the buffers of the factorised set's T_aa and LU factors to ``size`` entries (keeping them)."""
        if len(self._lu_taa) < size:
            for name in ("_lu_taa", "_lu_m"):
                old = getattr(self, name)
                new = np.zeros(size)
                new[:len(old)] = old
                setattr(self, name, new)

    # ---- geometry -------------------------------------------------------------------------------------
    def geometry(self, idx: np.ndarray, R_l: float, z_w: np.ndarray) -> TreadGeometry:
        """Per-node constants of the compatibility equations at nodes ``idx`` (computed once per set).

        Args:
            idx: node indices, shape (n,).
            R_l: loaded radius [m].
            z_w: road height under each node [m], shape (n,).

        Returns:
            Node angles, road contact point x_B = R_e phi (Eq. 3.94, printed "R_e Omega", a typo),
            z_B = R_l - z_w (Eq. 3.95) and tread thickness h0 + lambda_R (Eq. 4.119).
        """
        phi = self.phi[idx]
        return TreadGeometry(phi, self.R_e * phi, R_l - z_w, self.params.h0 + self.tread_offset[idx])

    def footprint_half_width(self, R_l: float, z_max: float = 0.0) -> float:
        """Half-width [m] of the road window that can touch the tire at loaded radius R_l (0 if clear)."""
        m = len(self.candidate_nodes(R_l, z_max)) // 2
        return (m + 1) * self.R_e * self.dphi if m else 0.0

    def candidate_nodes(self, R_l: float, z_max: float) -> np.ndarray:
        """Nodes that can possibly touch the road, ordered from the leading edge (phi < 0) to the rear.

        Args:
            R_l: loaded radius [m].
            z_max: upper bound of the road height near the footprint [m].

        Returns:
            The band of node indices, centred on node 0, shape (2m + 1,) (empty when the tire is clear).
        """
        band = self.band(R_l, z_max)
        return band.nodes if band is not None else np.empty(0, dtype=int)

    def band(self, R_l: float, z_max: float) -> _Band | None:
        """The candidate band (:meth:`candidate_nodes`) with its forward positions and compliance block."""
        m = band_half_width(R_l, z_max, self._r_out_cell[0], self.dphi)
        return self.band_of(m) if m >= 0 else None

    def band_of(self, m: int) -> _Band:
        """The band of 2m + 1 nodes centred on node 0 (kept per size)."""
        band = self._bands.get(m)
        if band is None:
            nodes = np.arange(-m, m + 1) % self.n_nodes
            band = _Band(m, nodes, self.phi[nodes], self.R_e, self._blocks.generator(len(nodes)))
            self._bands[m] = band
        return band

    # ---- solve ----------------------------------------------------------------------------------------
    def solve(self, loaded_radius: float, road_height: RoadHeightFn | None = None,
              road_max_height: float = 0.0) -> ContactResult:
        """Solve the contact for a given loaded radius.

        Args:
            loaded_radius: R_l, distance from the ring centre to the reference road plane [m].
            road_height: road height [m] (up positive) at forward offsets x [m]; default flat (0).
            road_max_height: an upper bound of the road height near the footprint [m], to bound the search.

        Returns:
            :class:`ContactResult` (empty contact, zero forces, when the tire is clear of the road).

        Raises:
            ContactError: if Newton or the active-set loop does not converge.
        """
        R_l = float(loaded_radius)
        if not math.isfinite(R_l) or R_l <= 0:
            raise ContactError(f"loaded radius must be finite and > 0, got {loaded_radius!r}")
        band = self.band(R_l, road_max_height)
        if band is None:
            return self._clear()
        z_band = None if road_height is None else road_height(band.x_fwd)
        if not self.solve_band(R_l, band, z_band):
            return self._empty()
        return self._result()

    def solve_band(self, R_l: float, band: _Band, z_band: np.ndarray | None) -> int:
        """Solve on a band of :meth:`band` with the road heights under it; the number of contact nodes.

        The lean entry of the model's steps: the forces are then in :meth:`forces` (no result object).

        Args:
            R_l: loaded radius [m] (finite, > 0).
            band: the candidate band at R_l.
            z_band: road height [m] under each band node, shape (nb,); None for a flat road.

        Raises:
            ContactError: a non-finite road height, or Newton or the active-set loop does not converge.
        """
        self._band = band
        nb = len(band.nodes)
        z = np.zeros(nb) if z_band is None else np.ascontiguousarray(z_band, dtype=float)
        if z.shape != (nb,):
            raise ContactError(f"road heights under the band must have shape ({nb},), got {z.shape}")
        self._ensure_lu_capacity(9 * nb * nb)
        res = self._res
        solve_kernel(R_l, band.m, z, self.phi, self.tread_offset, band.T_gen, self._consts, self._geo, self._st,
                     self._warm_y, self._key, self._key_d, self._lu_taa, self._lu_m, self._lu_piv, res, self._out_a,
                     self._out_node)
        status = res[RESULT_STATUS]
        if status == STATUS_SETTLED:
            return int(res[RESULT_NA])
        if status == STATUS_CLEAR:
            return 0
        raise ContactError(self._failure(R_l, int(status)))

    def forces(self) -> tuple[float, float, float, float, int]:
        """(Fz [N], Fx_nominal [N], My [N.m], contact length [m], contact nodes) of the last solve."""
        r = self._res
        if r[RESULT_STATUS] != STATUS_SETTLED:
            return 0.0, 0.0, 0.0, 0.0, 0
        return float(r[RESULT_FZ]), float(r[RESULT_FX]), float(r[RESULT_MY]), float(r[RESULT_LENGTH]), int(r[RESULT_NA])

    def _failure(self, R_l: float, status: int) -> str:
        r = self._res
        if status == STATUS_NOT_FINITE:
            return "road height is not finite under the footprint"
        cold = ", from the warm start and again from the undeformed ring" if r[RESULT_RESTARTS] else ""
        if status == STATUS_NEWTON_FAILED:
            return (f"contact Newton iteration did not converge in {int(r[RESULT_DETAIL])} steps "
                    f"(R_l = {R_l:.6f} m, {int(r[RESULT_NA])} contact nodes{cold})")
        if status == STATUS_SINGULAR:
            return f"singular contact Jacobian (R_l = {R_l:.6f} m{cold})"
        return f"contact set did not settle in {ACTIVE_SET_MAX_ITER} iterations (R_l = {R_l:.6f} m{cold})"

    def _clear(self) -> ContactResult:
        """No contact: forget the warm displacements and return the empty result."""
        self._st[STATE_HAS_WARM] = 0
        self._res[RESULT_STATUS] = STATUS_CLEAR
        return self._empty()

    # ---- results --------------------------------------------------------------------------------------
    def _empty(self) -> ContactResult:
        e = np.empty(0)
        return ContactResult(nodes=np.empty(0, dtype=int), phi=e, x=e, normal_force=e, shear_force=e,
                             p_sigma=e, p_tau=e, Fz=0.0, Fx_nominal=0.0, My=0.0, contact_length=0.0,
                             ring=np.empty((0, 3)), newton_iterations=0,
                             node_length=self.R_e * self.dphi, width=self.params.b)

    def _result(self) -> ContactResult:
        r = self._res
        na = int(r[RESULT_NA])
        nodes = self._band.nodes[self._out_a[:na]]
        out = self._out_node[:na]
        phi = self.phi[nodes]
        return ContactResult(nodes=nodes, phi=phi, x=-self.R_e * phi, normal_force=out[:, OUT_FN].copy(),
                             shear_force=out[:, OUT_FT].copy(), p_sigma=out[:, OUT_PS].copy(),
                             p_tau=out[:, OUT_PT].copy(), Fz=float(r[RESULT_FZ]), Fx_nominal=float(r[RESULT_FX]),
                             My=float(r[RESULT_MY]), contact_length=float(r[RESULT_LENGTH]),
                             ring=out[:, OUT_U:OUT_B + 1].copy(), newton_iterations=int(r[RESULT_ITERATIONS]),
                             node_length=self.R_e * self.dphi, width=self.params.b,
                             complementarity_gap=float(r[RESULT_GAP]))
