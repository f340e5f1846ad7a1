"""One communication step of the coupled model, compiled: the grid loop of the rigid ring with its contact.

:func:`step_kernel` advances the rigid ring (:mod:`.rigid_ring`) from the last output time to t + dt on the fixed
internal grid h by the linearly implicit midpoint rule, and interpolates the outputs at t + dt -- the loop that
:class:`tire_fmu.models.coupled.CoupledTireModel` ran in Python, now one call per communication step (numba,
GIL released, cached, see :mod:`._jit`).  The contact forces of each grid interval come

- from the flat-road table (:func:`table_lookup`, the linear interpolation of
  :class:`tire_fmu.models.tables.FlatTable`) when the footprint sees a level road: no obstacle in the candidate
  band (:func:`tire_fmu.roads.profiles.region_level`, the predicate of ``Profile.constant_on``), no run-out, the
  table enabled -- the route of ``RoadContact.contact``, decided here with the same arithmetic;
- on a sampled road (flat or drum base with a tabulated or random profile, a rectangular cleat, a pothole or a
  step, :data:`ROUTE_SAMPLED`) and with radial run-out, from the compiled contact solve
  (:func:`tire_fmu.physics.contact_kernel.solve_kernel`) on the road sampled under the band (the segment means of
  ``Road.segment_height``, with the profiles' own compiled means), after the reachability test of
  ``RoadContact`` (obstacles that cannot touch the tread: the table) -- again ``RoadContact.contact``'s route;
- or from the caller: the kernel stops before that interval with :data:`NEED_CONTACT` and the request (the
  arguments of ``RoadContact.contact``) in the work vector (trapezoidal and half-round cleats, preview roads,
  the single-point contact); the caller solves the contact and calls again with the forces, and the kernel
  goes on where it stopped.  Likewise :data:`NEED_POINT` asks for a table point that is not solved yet (the
  table is filled lazily under a lock, see :mod:`tire_fmu.models.tables`) and :data:`NEED_BAND` for the arrays
  of a band size not seen yet; both before anything of the interval is changed, so the call that follows
  repeats it exactly.

Everything the step changes is in the state vector ``st`` (:data:`T` ...): the last two grid points, their
contact forces, the inputs held and the axle velocity.  The kernel copies it to ``backup`` when a step starts, so
a caller that rejects the step (a penetration, a failed solve) restores it in one copy.  The outputs at the
communication point go to the work vector (:data:`W_OUT`) and, when all are finite, to ``out``.

Interpretations are those of :mod:`tire_fmu.models.coupled` (inputs held over the step, axle positions
extrapolated with the slope of the last two inputs, outputs interpolated linearly between grid points); the
expressions are those of the Python implementation they replace, operation for operation.
"""

from __future__ import annotations

import math

import numpy as np

from ..numerics._jit import inline_kernel, kernel
from .contact_kernel import (RESULT_FX, RESULT_FZ, RESULT_LENGTH, RESULT_MY, RESULT_NA, RESULT_STATUS, STATE_HAS_WARM,
                             STATUS_CLEAR, STATUS_SETTLED, band_half_width, solve_kernel)
from .rigid_ring import (C_FZ, C_LEN, C_N, N_CONTACT, N_PARAMS, N_STATES, OMEGA_B, VX, VZ, combined_tread_force_kernel,
                         midpoint_kernel,
                         project_kernel, rim_loads_kernel, ring_rhs_kernel, slip_velocity)
from ..roads.profiles import box_height, box_mean, interp_mean, interp_point, region_level, remainder, step_height, step_mean

# ---- the state vector st --------------------------------------------------------------------------------------
#: last grid point: time [s], road coordinate under the axle [m], rim rotation angle [rad]; the point before
T, S, PSI, T_PREV, S_PREV = range(5)
#: states y of the last point and of the one before, (9,) each
Y, Y_PREV = 5, 5 + N_STATES
#: contact forces of the interval that led to the last point, and of the one before (equal after a step)
C, C_PREV = 5 + 2 * N_STATES, 5 + 2 * N_STATES + N_CONTACT
_IN = C_PREV + N_CONTACT
#: inputs held since IN_TIME (road height, axle x, axle z, speed, drive torque), their time, the axle velocity,
#: the last output time, and 1 until the axle first moves (the belt then takes up the axle's velocity); the
#: road's vertical velocity (uniform mode: the slope of the last two road_height samples, as the axle's; issue 24,
#: the contact damper's reference)
IN_RH, IN_AX, IN_AZ, IN_V, IN_TQ, IN_TIME, AXLE_VX, AXLE_VZ, OUT_T, FIRST_MOTION, ROAD_VZ = range(_IN, _IN + 11)
N_STATE = _IN + 11

# ---- the work vector w (one call) -----------------------------------------------------------------------------
#: new inputs (road height, axle x, axle z, speed, torque) and the communication step [s], set by the caller
W_NEW, W_DT = 0, 5
#: 0: a new step starts; 1: resuming (inputs taken); the step's end time
W_PHASE, W_T_END = 6, 7
#: 1: the contact forces W_C are given for the next grid interval (after NEED_CONTACT)
W_HAVE_C, W_C = 8, 9
#: the request of NEED_CONTACT: s_axle, dx, R_belt, lift, speed, psi (the arguments of RoadContact.contact)
W_REQ = W_C + N_CONTACT
#: NEED_POINT: the missing table index; PENETRATION: the compression [m]
W_POINT, W_COMP = W_REQ + 6, W_REQ + 7
#: 1 + index in OUTPUT_FIELDS of the first non-finite output (0: all finite)
W_BAD = W_REQ + 8
#: the outputs at the communication point (OUTPUT_FIELDS)
W_OUT = W_REQ + 9
#: StepOutputs' fields in the order of the output vector
OUTPUT_FIELDS = ("time", "Fx", "Fz", "My", "omega", "contact_length", "loaded_radius", "belt_x", "belt_z",
                 "Fz_contact", "Fx_contact", "n_contact")
N_OUT = len(OUTPUT_FIELDS)
N_WORK = W_OUT + N_OUT

# ---- model constants, after the rigid ring's parameters in the parameter vector -------------------------------
#: ring radius R [m], tread thickness h0 [m], the penetration limit [m], 1 in uniform road-height mode (the
#: road_height input lifts the road; 0: preview mode), the internal step h [s]; the world road's height at the
#: tire's lateral position from its cross slope, cross_slope * axle_y [m] (a lift of the whole in-plane road, added
#: to the uniform road_height; 0 on a road constant across y)
M_R, M_H0, M_MAXPEN, M_UNIFORM, M_H, M_ROAD_Z = range(N_PARAMS, N_PARAMS + 6)
N_MODEL_PARAMS = N_PARAMS + 6

# ---- the route vector of one contact solver (speed) -----------------------------------------------------------
#: the route (ROUTE_*); road's upper bound z_max [m]; the solver's node spacing [rad] and R_e [m]; the profile's
#: constant regions; 1 with run-out; the profile (PROFILE_*) and its period [m] (0: none); the half-width of the
#: band whose arrays are in the contact arrays (-1: none); 2 pi as numpy has it (the run-out's period); an
#: analytic obstacle's start [m], end [m] and height [m] (a box: rectangular cleat, pothole; a step: start = end)
(R_ROUTE, R_ZMAX, R_DPHI, R_RE, R_LO_END, R_LO_CLOSED, R_LO_LEVEL, R_HI_START, R_HI_CLOSED, R_HI_LEVEL,
 R_RUNOUT, R_PROFILE, R_PERIOD, R_BAND_M, R_TWO_PI, R_OB_START, R_OB_END, R_OB_HEIGHT) = range(18)
N_ROUTE = 18
#: every contact is the caller's; only level stretches are the kernel's (the other analytic obstacles, whose
#: segment means are the caller's); every contact is the kernel's (flat/drum base, tabulated or random profile,
#: a box or a step, run-out)
ROUTE_CALLER, ROUTE_LEVEL, ROUTE_SAMPLED = 0.0, 1.0, 2.0
#: the profile of a sampled route: flat (no profile), tabulated, random (tabulated and periodic), a box
#: (rectangular cleat, pothole: :func:`tire_fmu.roads.profiles.box_mean`), a step (:func:`.road.step_mean`)
PROFILE_FLAT, PROFILE_TABULATED, PROFILE_RANDOM, PROFILE_BOX, PROFILE_STEP = 0.0, 1.0, 2.0, 3.0, 4.0

# ---- the contact arrays cx of one solver (a tuple) ------------------------------------------------------------
#: ContactSolver.kernel_buffers() (phi .. r_out cell), then the band's compliance (T_bb's generator), segment base heights, start and end
#: arcs and cos(phi), the profile's samples (s, z), the run-out table (angle, lambda_R), the Gauss rule (x, w)
(CX_PHI, CX_OFFSET, CX_CONSTS, CX_GEO, CX_ST, CX_WARM_Y, CX_KEY, CX_KEY_D, CX_LU_TAA, CX_LU_M, CX_LU_PIV, CX_RES,
 CX_OUT_A, CX_OUT_NODE, CX_R_OUT, CX_T_GEN, CX_BASE, CX_ARC0, CX_ARC1, CX_COS, CX_PROF_S, CX_PROF_Z, CX_RO_GRID,
 CX_RO_VALS, CX_XG, CX_WG) = range(26)
N_CX = 26

# ---- the flat-road table: row 0 the header (index of row 1, grid spacing), rows 1.. the points ---------------
#: columns of a table row: Fz, Fxn, My, length, n, 1 when solved; then the solve's footprint for the lateral brush
#: (issue 22, ``physics/out_of_plane.py``'s ``table_nodes_kernel``; not read by the in-plane step): the
#: normalised node shape, N_TAB_SHAPE segment forces / F_z front to rear (columns TAB_SHAPE ...), and the
#: footprint's centre / contact length (TAB_XC)
TAB_FZ, TAB_FXN, TAB_MY, TAB_LEN, TAB_N, TAB_SET = range(6)
N_TAB_SHAPE = 32
TAB_SHAPE = 6
TAB_XC = TAB_SHAPE + N_TAB_SHAPE
N_TAB = TAB_XC + 1

#: return codes of step_kernel
DONE, NEED_CONTACT, NEED_POINT, PENETRATION, SINGULAR, NEED_BAND, CONTACT_FAILED = range(7)


@kernel
def table_lookup(tab, R_l, c):
    """Flat-road contact at loaded radius R_l [m], interpolated linearly in the table ``tab`` (written to c).

    Args:
        tab: the table (row 0: index of row 1, spacing [m]; rows: :data:`TAB_FZ` ...), shape (rows, N_TAB).
        R_l: loaded radius [m].
        c: contact vector, shape (6,), written; K is the slope of Fz between the grid points.

    Returns:
        -1, or the grid index of a point not in the table (c is then not written).
    """
    first = int(tab[0, 0])
    h = tab[0, 1]
    u = R_l / h
    i = math.floor(u)
    t = u - i
    ka = i - first + 1
    if ka < 1 or ka >= tab.shape[0] or tab[ka, TAB_SET] == 0.0:
        return i
    if ka + 1 >= tab.shape[0] or tab[ka + 1, TAB_SET] == 0.0:
        return i + 1
    s = 1.0 - t
    for col in range(4):
        c[col] = s * tab[ka, col] + t * tab[ka + 1, col]
    c[4] = (tab[ka + 1, TAB_FZ] - tab[ka, TAB_FZ]) / h
    c[C_N] = tab[ka, TAB_N] if t < 0.5 else tab[ka + 1, TAB_N]
    return -1


@kernel
def grid_weight(t, t_last, t_prev):
    """Interpolation weight of the last grid point at time t [s] (in [0, 1]; 1 on a one-point grid)."""
    if t_last > t_prev:
        w = (t - t_prev) / (t_last - t_prev)
        return min(max(w, 0.0), 1.0)
    return 1.0


@kernel
def grid_s_at(t, t_last, t_prev, s_last, s_prev):
    """Road coordinate under the axle [m] at time t [s] between the last two grid points."""
    if t_last == t_prev:
        return s_last
    w = (t - t_prev) / (t_last - t_prev)
    return s_prev + w * (s_last - s_prev)


@kernel
def _level_contact(R_l, level, tab, c, w):
    """The table's contact at R_l - level [m] (a level road at height ``level``): DONE, or NEED_POINT."""
    missing = table_lookup(tab, R_l - level, c)
    if missing >= 0:
        w[W_POINT] = missing
        return NEED_POINT
    return DONE


@kernel
def _point_level(s, rd, cx):
    """The profile's height [m] at road coordinate s [m] (``RoadContact._level``: the profile's ``height``; numpy's
    interp, periodic for a random road)."""
    kind = rd[R_PROFILE]
    if kind == PROFILE_FLAT:
        return 0.0
    if kind == PROFILE_BOX:
        return box_height(s, rd[R_OB_START], rd[R_OB_END], rd[R_OB_HEIGHT])
    if kind == PROFILE_STEP:
        return step_height(s, rd[R_OB_START], rd[R_OB_HEIGHT])
    if kind == PROFILE_RANDOM:
        s = remainder(s, rd[R_PERIOD])
    return interp_point(s, cx[CX_PROF_S], cx[CX_PROF_Z])


#: the profile's height at one road coordinate, for the one-call step's contact point (models/fast_step.py)
point_level = _point_level


@kernel
def _road_under_band(s_belt, nb, rd, cx):
    """The road height [m] under the band's nb nodes, the belt over road coordinate s_belt [m]:
    ``Road.segment_height``, the base plus the profile's ``mean_height`` over each node's tread segment."""
    base = cx[CX_BASE]
    z = np.empty(nb)
    kind = rd[R_PROFILE]
    if kind == PROFILE_FLAT:
        for p in range(nb):
            z[p] = base[p] + 0.0
        return z
    arc0, arc1 = cx[CX_ARC0], cx[CX_ARC1]
    start, end, height = rd[R_OB_START], rd[R_OB_END], rd[R_OB_HEIGHT]
    if kind == PROFILE_BOX:
        for p in range(nb):
            z[p] = base[p] + box_mean(s_belt + arc0[p], s_belt + arc1[p], start, end, height)
    elif kind == PROFILE_STEP:
        for p in range(nb):
            z[p] = base[p] + step_mean(s_belt + arc0[p], s_belt + arc1[p], start, height)
    else:
        s0 = np.empty(nb)
        s1 = np.empty(nb)
        for p in range(nb):
            s0[p] = s_belt + arc0[p]
            s1[p] = s_belt + arc1[p]
        mean = interp_mean(s0, s1, cx[CX_PROF_S], cx[CX_PROF_Z], rd[R_PERIOD], cx[CX_XG], cx[CX_WG])
        for p in range(nb):
            z[p] = base[p] + mean[p]
    return z


@kernel
def _reachable(R_l, level, z, pv, cx):
    """``RoadContact._unreachable_obstacle_level``: False if no node where the road z (nb,) differs from the level
    under the belt can touch the tread (the ring bulges outward by less than a quarter of the deflection plus
    1 mm next to the footprint), i.e. the full solve would find the flat-road contact."""
    base, cos_phi = cx[CX_BASE], cx[CX_COS]
    nb = len(z)
    r0 = pv[M_R] + pv[M_H0]
    margin = 0.25 * max(r0 - (R_l - level), 0.0) + 1e-3
    for p in range(nb):
        b = base[p] + level
        if abs(z[p] - b) > 1e-12 and R_l - r0 * cos_phi[p] - margin < max(z[p], b):
            return True
    return False


@kernel
def _runout_offsets(psi, rd, cx, offset):
    """The run-out lambda_R [m] under every node (into offset), the belt turned by psi [rad]; its maximum, or NaN
    if one is not finite.

    The run-out rotates with the belt: material angle theta = phi - psi (thesis frame, material moves towards
    +phi when rolling forward), interpolated in the tabulated lambda_R (``RoadContact``'s table).
    """
    phi = cx[CX_PHI]
    o_max = -np.inf
    for i in range(len(phi)):
        offset[i] = interp_point(remainder(phi[i] - psi, rd[R_TWO_PI]), cx[CX_RO_GRID], cx[CX_RO_VALS])
        if not np.isfinite(offset[i]):
            return np.nan
        o_max = max(o_max, offset[i])
    return o_max


@kernel
def _take_runout(offset, r_new, cx):
    """``ContactSolver.set_tread_offset``: the solver's tread offset and band search radius r_new [m]."""
    cx[CX_OFFSET][:] = offset
    cx[CX_R_OUT][0] = r_new


@inline_kernel
def _solved_contact(R_l, m, z, runout, offset, r_new, tab, cx, c, w):
    """The compiled solve on the band of half-width m over the road z [m] (into c), at loaded radius R_l [m];
    with ``runout`` the solver takes the tread offset and search radius r_new [m] first (:func:`_take_runout`).

    Returns:
        DONE, NEED_POINT (the solver untouched), or CONTACT_FAILED (the status in w[W_POINT], R_l in w[W_COMP]).
    """
    # the vertical tangent stiffness for the implicit integrator, from the flat table at the same R_l: looked up
    # before the solve, so that a missing point is asked for before the solver's warm state changes
    cK = np.empty(N_CONTACT)
    missing = table_lookup(tab, R_l, cK)
    if missing >= 0:
        w[W_POINT] = missing
        return NEED_POINT
    if runout:
        _take_runout(offset, r_new, cx)
    res = cx[CX_RES]
    solve_kernel(R_l, m, z, cx[CX_PHI], cx[CX_OFFSET], cx[CX_T_GEN], cx[CX_CONSTS], cx[CX_GEO], cx[CX_ST],
                 cx[CX_WARM_Y], cx[CX_KEY], cx[CX_KEY_D], cx[CX_LU_TAA], cx[CX_LU_M], cx[CX_LU_PIV], res, cx[CX_OUT_A],
                 cx[CX_OUT_NODE])
    status = res[RESULT_STATUS]
    if status == STATUS_SETTLED:
        c[C_FZ], c[1], c[2], c[C_LEN] = res[RESULT_FZ], res[RESULT_FX], res[RESULT_MY], res[RESULT_LENGTH]
        c[C_N] = res[RESULT_NA]
        c[4] = cK[4]
        return DONE
    if status == STATUS_CLEAR:
        c[:] = 0.0
        return DONE
    w[W_POINT] = status
    w[W_COMP] = R_l
    return CONTACT_FAILED


@inline_kernel
def _contact(s_axle, dx, R_belt, lift, psi, pv, rd, tab, cx, c, w):
    """The contact forces of one grid interval by the route of ``RoadContact.contact`` (into c).

    Returns:
        DONE; NEED_CONTACT (the caller's contact), NEED_POINT, NEED_BAND (nothing changed yet); or
        CONTACT_FAILED (the solve's status in w[W_POINT], R_l in w[W_COMP]).
    """
    route = rd[R_ROUTE]
    if route == ROUTE_CALLER:
        return NEED_CONTACT
    s_belt = s_axle + dx
    R_l = R_belt - lift
    z_max = rd[R_ZMAX]
    if R_l - pv[M_R] - pv[M_H0] - 0.005 > z_max:
        c[:] = 0.0                                   # clear of the road
        return DONE
    dphi = rd[R_DPHI]
    m = band_half_width(R_l, z_max, cx[CX_R_OUT][0], dphi)
    if m < 0:
        c[:] = 0.0                                   # no node can reach the road
        return DONE
    runout = rd[R_RUNOUT] != 0.0
    offset = np.empty(0)
    r_new = 0.0
    if not runout:
        # the footprint's road window (ContactSolver.footprint_half_width): a level road there is the table's
        half = (m + 1) * rd[R_RE] * dphi
        found, level = region_level(s_belt - half, s_belt + half, rd[R_LO_END], rd[R_LO_CLOSED],
                                    rd[R_LO_LEVEL], rd[R_HI_START], rd[R_HI_CLOSED], rd[R_HI_LEVEL])
        if found:
            return _level_contact(R_l, level, tab, c, w)
        if route != ROUTE_SAMPLED:
            return NEED_CONTACT
    else:
        offset = np.empty(len(cx[CX_PHI]))
        o_max = _runout_offsets(psi, rd, cx, offset)
        if np.isnan(o_max):
            return NEED_CONTACT                      # the caller's route words the error
        # ContactSolver.set_tread_offset: the run-out widens the band's search
        r_new = pv[M_R] + pv[M_H0] + max(o_max, 0.0) + 0.02
        m = band_half_width(R_l, z_max, r_new, dphi)
        if m < 0:
            _take_runout(offset, r_new, cx)
            cx[CX_ST][STATE_HAS_WARM] = 0            # clear: forget the warm start (ContactSolver.solve)
            cx[CX_RES][RESULT_STATUS] = STATUS_CLEAR
            c[:] = 0.0
            return DONE
    if m != int(rd[R_BAND_M]):
        w[W_POINT] = m
        return NEED_BAND
    # the road under the band, sampled once for the reachability test and the solve (Road.segment_height)
    z = _road_under_band(s_belt, 2 * m + 1, rd, cx)
    if not runout:
        level = _point_level(s_belt, rd, cx)
        if not _reachable(R_l, level, z, pv, cx):
            return _level_contact(R_l, level, tab, c, w)
    return _solved_contact(R_l, m, z, runout, offset, r_new, tab, cx, c, w)


@kernel
def contact_kernel(s_axle, dx, R_belt, lift, psi, pv, rd, tab, cx, c, w):
    """One contact evaluation by the step's route (:func:`_contact`), called from Python: the static equilibrium's
    (``CoupledTireModel.initialise``), one GIL-free call instead of the Python route's several.

    Returns:
        as :func:`_contact`: DONE (the forces in c[C_FZ:C_N + 1]), NEED_CONTACT, NEED_POINT, NEED_BAND or
        CONTACT_FAILED.
    """
    return _contact(s_axle, dx, R_belt, lift, psi, pv, rd, tab, cx, c, w)


@kernel
def outputs_kernel(st, pv, t, w):
    """The outputs at time t [s] (between the last two grid points) into w[W_OUT:], and W_BAD.

    Linear interpolation of the state and the contact forces; the tread force F_cx + F_slip is evaluated at
    the interpolated state and load (as ``CoupledTireModel`` did).
    """
    wt = grid_weight(t, st[T], st[T_PREV])
    y = np.empty(N_STATES)
    for i in range(N_STATES):
        y[i] = (1.0 - wt) * st[Y_PREV + i] + wt * st[Y + i]
    dt = t - st[IN_TIME]
    x_a = st[IN_AX] + st[AXLE_VX] * dt
    z_a = st[IN_AZ] + st[AXLE_VZ] * dt
    Fx, Fz, My = rim_loads_kernel(y, st[AXLE_VX], st[AXLE_VZ], pv)
    Fz_c = (1 - wt) * st[C_PREV + C_FZ] + wt * st[C + C_FZ]
    v_s = slip_velocity(pv, st[IN_V], y[VX], st[AXLE_VX], y[OMEGA_B], Fz_c, st[C + C_N])[0]
    Fx_c = combined_tread_force_kernel(pv, y[7], y[8], Fz_c, st[C + C_N], v_s)[0]
    o = W_OUT
    w[o] = t
    w[o + 1] = Fx
    w[o + 2] = Fz
    w[o + 3] = My
    w[o + 4] = y[6]
    w[o + 5] = (1 - wt) * st[C_PREV + C_LEN] + wt * st[C + C_LEN]
    w[o + 6] = z_a - st[IN_RH] - pv[M_ROAD_Z]      # loaded radius: the axle above the uniform road height
    w[o + 7] = x_a + y[0]
    w[o + 8] = z_a + y[1]
    w[o + 9] = Fz_c
    w[o + 10] = Fx_c
    w[o + 11] = st[C + C_N]
    w[W_BAD] = 0.0
    for k in range(1, 9):                          # the interface's outputs, Fx .. belt_z
        if not np.isfinite(w[o + k]):
            w[W_BAD] = k + 1
            break


@kernel
def _take_inputs(st, w, backup, pv):
    """Start a step: save the state, check the axle height, hold the new inputs from the last output time."""
    backup[:] = st
    rh, ax, az = w[W_NEW], w[W_NEW + 1], w[W_NEW + 2]
    lift = (rh if pv[M_UNIFORM] != 0.0 else 0.0) + pv[M_ROAD_Z]
    # compression of the whole tire at the axle, beyond which the ring model is meaningless
    comp = pv[M_R] + pv[M_H0] - (az - lift)
    if comp > pv[M_MAXPEN]:
        w[W_COMP] = comp
        return PENETRATION
    t0 = st[OUT_T]
    if t0 > st[IN_TIME]:
        # axle velocity from the last two input samples (first-order hold, extrapolated)
        dti = t0 - st[IN_TIME]
        st[AXLE_VX] = (ax - st[IN_AX]) / dti
        st[AXLE_VZ] = (az - st[IN_AZ]) / dti
        st[ROAD_VZ] = (rh - st[IN_RH]) / dti if pv[M_UNIFORM] != 0.0 else 0.0
        if st[FIRST_MOTION] != 0.0:
            # the static state of initialise() assumed a steady axle: the belt moves with the axle at the
            # velocity the first two input samples show (no start-up kick when a master moves the axle,
            # e.g. axle_x = v t)
            st[Y + VX] += st[AXLE_VX]
            st[Y + VZ] += st[AXLE_VZ]
            for i in range(N_STATES):
                st[Y_PREV + i] = st[Y + i]
            st[FIRST_MOTION] = 0.0
    for k in range(5):
        st[IN_RH + k] = w[W_NEW + k]
    st[IN_TIME] = t0
    w[W_T_END] = t0 + w[W_DT]
    w[W_PHASE] = 1.0
    return DONE


@inline_kernel
def _interval_contact(st, w, y, h, V, lift, pv, rd, tab, cx, c):
    """The contact forces (into c) of the grid interval that starts at the last grid point, state y: the
    caller's (after NEED_CONTACT, in w[W_C:]) or :func:`_contact`'s at the interval's midpoint, with the belt where
    it is at the interval's start; :func:`_contact`'s code (NEED_CONTACT: the request in w[W_REQ:])."""
    t_mid = st[T] + 0.5 * h
    s_mid = st[S] + 0.5 * h * V
    psi_mid = st[PSI] + 0.5 * h * y[6]
    z_a = st[IN_AZ] + st[AXLE_VZ] * (t_mid - st[IN_TIME])
    if w[W_HAVE_C] != 0.0:
        for k in range(N_CONTACT):
            c[k] = w[W_C + k]
        w[W_HAVE_C] = 0.0
        return DONE
    code = _contact(s_mid, y[0], z_a + y[1], lift, psi_mid + y[4], pv, rd, tab, cx, c, w)
    if code == NEED_CONTACT:
        w[W_REQ], w[W_REQ + 1], w[W_REQ + 2] = s_mid, y[0], z_a + y[1]
        w[W_REQ + 3], w[W_REQ + 4], w[W_REQ + 5] = lift, V, psi_mid + y[4]
    return code


@inline_kernel
def _next_grid_point(st, y, y_new, c, h, V):
    """Move the last grid point on by h [s] to the state y_new (the last one, y, becomes the one before), with the
    interval's contact forces c and speed V [m/s]."""
    t_old, s_old = st[T], st[S]
    st[T] = t_old + h
    st[S] = s_old + h * V
    st[PSI] = st[PSI] + 0.5 * h * (y[6] + y_new[6])
    st[T_PREV] = t_old
    st[S_PREV] = s_old
    for i in range(N_STATES):
        st[Y_PREV + i] = y[i]
        st[Y + i] = y_new[i]
    for k in range(N_CONTACT):
        st[C + k] = c[k]
        st[C_PREV + k] = c[k]


@kernel
def step_kernel(st, w, backup, pv, rd, tab, cx, out):
    """Advance one communication step (see the module docstring), or stop with a request for the caller.

    Args:
        st: the model's state (:data:`T` ...), shape (N_STATE,), updated.
        w: work vector (:data:`W_NEW` ...), shape (N_WORK,): the new inputs and dt in, requests and outputs out.
        backup: copy of st at the start of the step, shape (N_STATE,), written when a step starts.
        pv: rigid-ring parameters and model constants (:data:`M_R` ...), shape (N_MODEL_PARAMS,).
        rd: route vector of the contact solver at the step's speed (:data:`R_ROUTE` ...), shape (N_ROUTE,).
        tab: flat-road table at that speed (:func:`table_lookup`).
        cx: the contact arrays of that speed's solver (:data:`CX_PHI` ...), a tuple.
        out: outputs (OUTPUT_FIELDS) of the last step whose outputs were all finite, shape (N_OUT,), updated.

    Returns:
        DONE, NEED_CONTACT (the request in w[W_REQ:]), NEED_POINT (the index in w[W_POINT]), NEED_BAND (the
        half-width in w[W_POINT]), PENETRATION (the compression in w[W_COMP]; the caller restores st from
        backup), SINGULAR (a singular integrator matrix; likewise) or CONTACT_FAILED (the solve's status in
        w[W_POINT], R_l in w[W_COMP]; likewise).
    """
    if w[W_PHASE] == 0.0:
        code = _take_inputs(st, w, backup, pv)
        if code != DONE:
            return code
    t_end = w[W_T_END]
    h = pv[M_H]
    V = st[IN_V]
    lift = (st[IN_RH] if pv[M_UNIFORM] != 0.0 else 0.0) + pv[M_ROAD_Z]
    c = np.empty(N_CONTACT)
    f = np.empty(N_STATES)
    J = np.empty((N_STATES, N_STATES))
    y = np.empty(N_STATES)
    y_new = np.empty(N_STATES)
    # grid points strictly before t_end (within 1e-12 s) are advanced; outputs interpolated
    while st[T] < t_end - 1e-12:
        for i in range(N_STATES):
            y[i] = st[Y + i]
        code = _interval_contact(st, w, y, h, V, lift, pv, rd, tab, cx, c)
        if code != DONE:
            return code
        # one step of the linearly implicit midpoint rule
        # the rim angle at the interval's midpoint, as the contact's (_interval_contact): places the imbalance
        ring_rhs_kernel(y, st[AXLE_VX], st[AXLE_VZ], st[ROAD_VZ], st[PSI] + 0.5 * h * y[6], V, st[IN_TQ], c, pv, f, J)
        if midpoint_kernel(y, f, J, h, y_new) != 0:
            return SINGULAR
        if c[C_N] == 0.0:
            y_new[7] = y_new[8] = 0.0          # airborne: no tread forces without contact
        else:
            project_kernel(y_new, c[C_FZ], c[C_N], pv)
        _next_grid_point(st, y, y_new, c, h, V)
        comp = pv[M_R] + pv[M_H0] - (st[IN_AZ] + st[AXLE_VZ] * (st[T] - st[IN_TIME]) - lift)
        if comp > pv[M_MAXPEN]:
            w[W_COMP] = comp
            return PENETRATION
    st[OUT_T] = t_end
    outputs_kernel(st, pv, t_end, w)
    if w[W_BAD] == 0.0:
        for k in range(N_OUT):
            out[k] = w[W_OUT + k]
    w[W_PHASE] = 0.0
    return DONE
