"""The tire's whole communication step in one compiled call, callable without Python (issue 23: real time, threads).

:class:`~tire_fmu.models.out_of_plane.OutOfPlaneTireModel.advance` -- the held inputs of the world road and the
spin (``TireInstance.do_step``), the wheel's path along its heading (``CoupledTireModel._wheel_path`` and
``_commit_path``), the in-plane step (:func:`tire_fmu.physics.ring_step.step_kernel`), the out-of-plane layer
(:func:`tire_fmu.physics.out_of_plane.layer_kernel`) and the contact point (``_contact_point``) -- is a few
compiled calls glued by Python, about 20-30 us of Python around 70-80 us of kernels on the rough road.
:func:`fast_step_kernel` is that glue compiled, operation for operation the Python code it mirrors (so the outputs
are bit for bit those of the Python path, tested in ``tests/models/test_fast_step.py``), for the configurations
where the glue is short (``OutOfPlaneTireModel.fast_step_arrays``): a road that does not vary across y (no grid, no cross slope) and is
not a drum, no preview road, the flexible contact, spin mode 'torque', a profile the compiled height reads (flat,
tabulated, random), the route of the present speed compiled.  :func:`entry_address` is a C function
``int64 f(int64 table)`` (numba ``cfunc``) over a table of array addresses (:class:`FastStep`), which the FMU's C layer
calls without the GIL (``fmu_build/native/fmi2_python.c``); anything else goes to Python.

The contract of one call (return value):

- :data:`FAST_DONE`: the step is done, outputs in the model's output vector (as after ``advance`` with code 0);
- :data:`FAST_NOT_TAKEN`: nothing changed (an input outside the plain ranges, a held input that must be refused, a
  mu_scale or speed that needs Python's route, a heading turned by more than pi in one step): the caller runs the
  Python step, which words any error;
- :data:`FAST_PENDING`: the step stopped with a request of ``step_kernel`` (a table point, a band, the caller's
  contact, or an error code): its held inputs and couplings are set, the couplings before it saved in
  ``OutOfPlaneTireModel.pending_before`` and the code in ``CoupledTireModel.pending``; the caller runs the Python
  step, which goes on from that code exactly as if its own first kernel call had returned it;
- :data:`FAST_FAILED`: the step ran but failed after the in-plane step (a singular layer matrix, ``io[IO_CODE]`` =
  -1, or a non-finite output, ``io[IO_CODE]`` = its code): the caller reports it as the Python step would have.
"""

from __future__ import annotations

import math

import numpy as np
from numba import carray

from ..numerics._jit import kernel
from ..physics import out_of_plane as op
from ..physics import ring_step as rs
from ..physics.out_of_plane import L_BAD, L_CAM, L_CODE, L_DT, L_FY, L_SCALE, L_VY, L_YAW, layer_kernel
from ..physics.rigid_ring import P_FXS, P_FYL, P_MU, P_VSY
from .coupled import (PATH_AXLE_Y, PATH_BELT_ALONG, PATH_D, PATH_HEADING, PATH_PSI_LAST, PATH_SPIN, PATH_X_LAST,
                      PATH_Y_LAST)

#: the step's inputs in the io vector, in this order: the interface's 9 checked inputs, then the 3 held ones
FAST_INPUTS = ("road_height", "axle_x", "axle_z", "speed", "drive_torque", "lateral_velocity", "camber", "yaw_rate",
               "mu_scale", "axle_y", "heading", "spin_speed")
N_CHECKED, N_HELD = 9, 3
# ---- the io vector ---------------------------------------------------------------------------------------------
#: the communication point and step [s]; the inputs (FAST_INPUTS)
IO_T, IO_H, IO_IN = 0, 1, 2
#: the checked inputs' plain ranges (TireInstance.do_step), the held inputs' magnitude limits (MAX_ABS_INPUT)
IO_LO = IO_IN + N_CHECKED + N_HELD
IO_HI = IO_LO + N_CHECKED
IO_HELD_MAX = IO_HI + N_CHECKED
#: the open interval of speeds [m/s] whose route is the one in the table; the road's cross slope [1]
IO_SPEED_LO, IO_SPEED_HI, IO_CROSS_SLOPE = IO_HELD_MAX + N_HELD, IO_HELD_MAX + N_HELD + 1, IO_HELD_MAX + N_HELD + 2
#: FAST_FAILED's code (-1: the layer's matrix, else 1 + the index of the non-finite output)
IO_CODE = IO_CROSS_SLOPE + 1
N_IO = IO_CODE + 1

FAST_DONE, FAST_NOT_TAKEN, FAST_PENDING, FAST_FAILED = 0, 1, 2, 3

#: indices of the out-of-plane model's output vector (OutOfPlaneTireModel.OUTPUT_FIELDS)
_RS_BELT_X = rs.OUTPUT_FIELDS.index("belt_x")
_RS_BELT_Z = rs.OUTPUT_FIELDS.index("belt_z")
_RS_MY = rs.OUTPUT_FIELDS.index("My")


@kernel
def pressure_centre(fz, x):
    """The footprint's pressure centre [m]: sum(f_z x) / sum(f_z) of the brush nodes' loads fz [N] at x [m], shape
    (n,) each (one summation order for the Python contact point and the one-call step)."""
    s_fx = 0.0
    s_f = 0.0
    for i in range(len(fz)):
        s_fx += fz[i] * x[i]
        s_f += fz[i]
    return s_fx / s_f


@kernel
def _turned(path):
    """``CoupledTireModel.turned``."""
    return path[PATH_HEADING] != 0.0 or path[PATH_PSI_LAST] != 0.0 or path[PATH_D] != 0.0


@kernel
def _refused(io, path, layer_in):
    """True if the step needs Python (FAST_NOT_TAKEN; nothing changed): the checks of the Python step, in its order."""
    for k in range(N_CHECKED):                       # TireInstance.do_step's plain comparisons (NaN fails them)
        v = io[IO_IN + k]
        if not (io[IO_LO + k] <= v <= io[IO_HI + k]):
            return True
    for k in range(N_HELD):                          # coupled._held_input (NaN fails it)
        if not abs(io[IO_IN + N_CHECKED + k]) <= io[IO_HELD_MAX + k]:
            return True
    speed = io[IO_IN + 3]
    if io[IO_IN + 8] != layer_in[3] or not io[IO_SPEED_LO] < speed < io[IO_SPEED_HI]:
        return True                                  # a new friction (_set_friction) or another route (route_for)
    # the path's heading difference is math.remainder(., 2 pi) in Python: the identity within +-pi only
    return abs(io[IO_IN + N_CHECKED + 1] - path[PATH_PSI_LAST]) >= math.pi


@kernel
def _hold_inputs(io, path, pv_in):
    """TireInstance.do_step's world and spin inputs: set_lateral_position, set_heading, set_spin_speed (a road
    constant across y: the road keeps no section; the lift is its cross slope times the lateral position)."""
    axle_y, heading, spin = io[IO_IN + N_CHECKED], io[IO_IN + N_CHECKED + 1], io[IO_IN + N_CHECKED + 2]
    if axle_y != path[PATH_AXLE_Y]:
        path[PATH_AXLE_Y] = axle_y
        if not _turned(path):
            pv_in[rs.M_ROAD_Z] = io[IO_CROSS_SLOPE] * axle_y
    if heading != path[PATH_HEADING]:
        was = _turned(path)
        path[PATH_HEADING] = heading
        if was and not _turned(path):
            pv_in[rs.M_ROAD_Z] = io[IO_CROSS_SLOPE] * path[PATH_AXLE_Y]
    if spin != path[PATH_SPIN]:
        path[PATH_SPIN] = spin


@kernel
def _path_offset(path, axle_x):
    """``CoupledTireModel._wheel_path``'s offset d of the in-plane axle coordinate (a road constant across y)."""
    dpsi = path[PATH_HEADING] - path[PATH_PSI_LAST]            # = math.remainder(dpsi, 2 pi): |dpsi| < pi (_refused)
    mid = path[PATH_PSI_LAST] + 0.5 * dpsi
    half = math.sin(0.5 * mid)
    return (path[PATH_D] + (axle_x - path[PATH_X_LAST]) * (-2.0 * half * half)
            + (path[PATH_AXLE_Y] - path[PATH_Y_LAST]) * math.sin(mid))


@kernel
def _commit_path(path, w, out_in, world_x, d, x_p):
    """``CoupledTireModel._commit_path`` and ``_world_outputs``."""
    path[PATH_D] = d
    path[PATH_X_LAST] = world_x
    path[PATH_Y_LAST] = path[PATH_AXLE_Y]
    path[PATH_PSI_LAST] = path[PATH_HEADING]
    k = rs.W_OUT + _RS_BELT_X
    path[PATH_BELT_ALONG] = w[k] - x_p
    w[k] = path[PATH_X_LAST] + path[PATH_BELT_ALONG] * math.cos(path[PATH_PSI_LAST])
    if w[rs.W_BAD] == 0.0:
        out_in[_RS_BELT_X] = w[k]


@kernel
def contact_point(out, k_cp, u, y, fz, x, pv_op, path, st, rd, cx):
    """``OutOfPlaneTireModel._contact_point`` (its docstring) into out[k_cp:k_cp + 3], the road height at the pressure
    centre from the compiled profile (``RoadContact.height_at`` of a flat, tabulated or random road)."""
    gamma = u[op.U_GA] + y[op.GAM_B]
    R_l = u[op.U_RL]
    Fz = u[op.U_FZ]
    x_p = 0.0
    y_p = 0.0
    if Fz > 0.0 and u[op.U_LEN] > 0.0:
        x_p = pressure_centre(fz, x)
        y_p = -gamma * u[op.U_KZ] * pv_op[op.P_W] ** 2 / (12.0 * Fz)
    lateral = y[op.Y_B] + R_l * math.tan(gamma) + y_p
    if _turned(path):
        along = path[PATH_BELT_ALONG] + x_p
        c, s = math.cos(path[PATH_PSI_LAST]), math.sin(path[PATH_PSI_LAST])
        out[k_cp] = path[PATH_X_LAST] + along * c - lateral * s
        out[k_cp + 1] = path[PATH_AXLE_Y] + along * s + lateral * c
    else:
        out[k_cp] = out[_RS_BELT_X] + x_p
        out[k_cp + 1] = path[PATH_AXLE_Y] + y[op.Y_B] + R_l * math.tan(gamma) + y_p
    s_road = rs.grid_s_at(st[rs.OUT_T], st[rs.T], st[rs.T_PREV], st[rs.S], st[rs.S_PREV]) + st[rs.Y] + x_p
    out[k_cp + 2] = out[_RS_BELT_Z] - R_l + rs.point_level(s_road, rd, cx)


@kernel
def fast_step_kernel(io, st, w, backup, pv_in, rd, tab, cx, out_in, path, pending, y, y_old, u, x, fz, fx0, pv_op, fo,
                     lay, work, out, srd, res, out_a, out_node, phi, layer_in, pending_before, k_spin, k_cp):
    """One communication step of the out-of-plane tire (module docstring): FAST_DONE, FAST_NOT_TAKEN, FAST_PENDING
    or FAST_FAILED.  The arrays are the models' own (:class:`FastStep`), k_spin and k_cp the output vector's indices
    of spin_torque and contact_point_x."""
    if _refused(io, path, layer_in):
        return FAST_NOT_TAKEN
    _hold_inputs(io, path, pv_in)
    dt = io[IO_H]
    rh, ax, az, sp, tq = io[IO_IN], io[IO_IN + 1], io[IO_IN + 2], io[IO_IN + 3], io[IO_IN + 4]
    vy, cam, yaw, mus = io[IO_IN + 5], io[IO_IN + 6], io[IO_IN + 7], io[IO_IN + 8]
    # OutOfPlaneTireModel.advance: the couplings of the step, those before it kept for a refusal in Python
    pending_before[1], pending_before[2], pending_before[3] = pv_in[P_MU], pv_op[op.P_MU], pv_in[P_FXS]
    pending_before[4], pending_before[5] = pv_in[P_FYL], pv_in[P_VSY]
    pv_in[P_FXS] = lay[L_SCALE]
    pv_in[P_FYL] = lay[L_FY]
    pv_in[P_VSY] = vy
    # CoupledTireModel.advance
    turned = _turned(path)
    x_p, d = ax, 0.0
    if turned:
        d = _path_offset(path, ax)
        x_p = ax + d
    w[rs.W_NEW], w[rs.W_NEW + 1], w[rs.W_NEW + 2], w[rs.W_NEW + 3], w[rs.W_NEW + 4] = rh, x_p, az, sp, tq
    w[rs.W_DT] = dt
    code = rs.step_kernel(st, w, backup, pv_in, rd, tab, cx, out_in)
    if code != rs.DONE:
        pending[0], pending[1] = 1.0, code
        pending_before[0] = 1.0
        return FAST_PENDING
    if turned:
        _commit_path(path, w, out_in, ax, d, x_p)
    code = int(w[rs.W_BAD])
    # OutOfPlaneTireModel.advance after the in-plane step
    layer_in[0], layer_in[1], layer_in[2], layer_in[3] = vy, cam, yaw, mus
    lay[L_DT] = dt
    lay[L_VY] = vy
    lay[L_CAM] = cam
    lay[L_YAW] = yaw
    lay[L_CODE] = code
    y_old[:] = y
    if layer_kernel(st, out_in, y, u, x, fz, fx0, pv_op, fo, lay, work, out, srd, res, out_a, out_node, phi, tab,
                    pv_in) != 0:
        y[:] = y_old
        io[IO_CODE] = -1.0
        return FAST_FAILED
    out[k_spin] = out[_RS_MY]
    contact_point(out, k_cp, u, y, fz, x, pv_op, path, st, rd, cx)
    if code == 0 and lay[L_BAD] != 0.0:
        code = int(lay[L_BAD])
    if code != 0:
        io[IO_CODE] = code
        return FAST_FAILED
    return FAST_DONE


# ---- the C entry: the arrays by address ------------------------------------------------------------------------
#: the table of FastStep: per array (address, shape[0], shape[1] or 0), in the order of fast_step_kernel's arguments
#: (the contact arrays cx one by one); then k_spin and k_cp.  The element type and rank of each, which the entry's code
#: assumes and FastStep checks: "f" float64, "i" int64, "j" int32; 1 or 2 dimensions
_CX_TYPES = ("f1", "f1", "f1", "f1", "i1", "f2", "i1", "f1", "f1", "f1", "j1", "f1", "i1", "f2", "f1", "f2", "f1",
             "f1", "f1", "f1", "f1", "f1", "f1", "f1", "f1", "f1")
SLOT_TYPES = (("f1",) * 6 + ("f2",) + _CX_TYPES + ("f1",) * 14 + ("f1", "f1", "i1", "f2", "f1") + ("f1", "f1"))
N_SLOTS = len(SLOT_TYPES)
N_TABLE = 3 * N_SLOTS + 2


def _pointer_intrinsics():
    """numba intrinsics turning an int64 address into a typed pointer (a C host hands over plain integers)."""
    from numba import types
    from numba.extending import intrinsic

    def make(dtype):
        @intrinsic
        def as_pointer(typingctx, address):
            sig = types.CPointer(dtype)(types.int64)

            def codegen(context, builder, signature, args):
                return builder.inttoptr(args[0], context.get_value_type(signature.return_type))
            return sig, codegen
        return as_pointer
    return make(types.float64), make(types.int64), make(types.int32)


_F64_PTR, _I64_PTR, _I32_PTR = _pointer_intrinsics()


@kernel
def _f1(t, k):
    """Slot k of the table t as a float64 vector (numba's carray over the address: no copy, no ownership)."""
    return carray(_F64_PTR(t[3 * k]), (t[3 * k + 1],))


@kernel
def _f2(t, k):
    return carray(_F64_PTR(t[3 * k]), (t[3 * k + 1], t[3 * k + 2]))


@kernel
def _i1(t, k):
    return carray(_I64_PTR(t[3 * k]), (t[3 * k + 1],))


@kernel
def _j1(t, k):
    return carray(_I32_PTR(t[3 * k]), (t[3 * k + 1],))


@kernel
def _cx(t, k):
    """The contact arrays cx (26) from slot k on, with the types of _CX_TYPES."""
    return (_f1(t, k), _f1(t, k + 1), _f1(t, k + 2), _f1(t, k + 3), _i1(t, k + 4), _f2(t, k + 5), _i1(t, k + 6),
            _f1(t, k + 7), _f1(t, k + 8), _f1(t, k + 9), _j1(t, k + 10), _f1(t, k + 11), _i1(t, k + 12),
            _f2(t, k + 13), _f1(t, k + 14), _f2(t, k + 15), _f1(t, k + 16), _f1(t, k + 17), _f1(t, k + 18),
            _f1(t, k + 19), _f1(t, k + 20), _f1(t, k + 21), _f1(t, k + 22), _f1(t, k + 23), _f1(t, k + 24),
            _f1(t, k + 25))


def _entry(table_address):
    """The C entry (``int64 f(int64)``): fast_step_kernel on the arrays of the table at ``table_address``."""
    t = carray(_I64_PTR(table_address), (N_TABLE,))
    c = 7 + 26
    return fast_step_kernel(_f1(t, 0), _f1(t, 1), _f1(t, 2), _f1(t, 3), _f1(t, 4), _f1(t, 5), _f2(t, 6), _cx(t, 7),
                            _f1(t, c), _f1(t, c + 1), _f1(t, c + 2), _f1(t, c + 3), _f1(t, c + 4), _f1(t, c + 5),
                            _f1(t, c + 6), _f1(t, c + 7), _f1(t, c + 8), _f1(t, c + 9), _f1(t, c + 10), _f1(t, c + 11),
                            _f1(t, c + 12), _f1(t, c + 13), _f1(t, c + 14), _f1(t, c + 15), _i1(t, c + 16),
                            _f2(t, c + 17), _f1(t, c + 18), _f1(t, c + 19), _f1(t, c + 20), t[3 * N_SLOTS],
                            t[3 * N_SLOTS + 1])


def _uncompiled_entry():
    """The C entry as numba's CFunc, its compile cache bound now (at import: numba's cache locator needs this source
    file, and an FMU's extracted package may be deleted while its modules live on, e.g. a closed instance's) and its
    code compiled on first use (:func:`entry_address`); None if this numba has no such class (then ``cfunc``)."""
    try:
        from numba import types
        from numba.core.ccallback import CFunc

        entry = CFunc(_entry, ((types.int64,), types.int64), {},
                      {"nopython": True, "nogil": True, "error_model": "numpy"})
        entry.enable_caching()
        return entry
    except Exception:          # pragma: no cover - another numba's internals, or no locator for this file
        return None


_ENTRY = _uncompiled_entry()
_ENTRY_ADDRESS = None


def entry_address() -> int:
    """The address of the compiled C entry ``int64 f(int64 table)`` (compiled, or loaded from the cache, on first
    use)."""
    global _ENTRY_ADDRESS
    if _ENTRY_ADDRESS is None:
        if _ENTRY is not None:
            _ENTRY.compile()
            _ENTRY_ADDRESS = _ENTRY.address
        else:                  # pragma: no cover
            from numba import cfunc, types

            compiled = cfunc(types.int64(types.int64), nopython=True, nogil=True, error_model="numpy")(_entry)
            globals()["_ENTRY_COMPILED"] = compiled          # kept alive: its code is what the address points to
            _ENTRY_ADDRESS = compiled.address
    return _ENTRY_ADDRESS


_KIND = {"f": np.float64, "i": np.int64, "j": np.int32}


class FastStep:
    """The one-call step of one model for a C caller: its io vector and its table of addresses, over the model's own
    arrays (kept alive here: the caller uses the addresses while this object lives and the model's Python code has
    not run since -- the C layer drops a plan at any call into Python and takes the new one after the next Python
    step, since a Python step may replace an array, e.g. a table that gained a point).

    Args:
        arrays: fast_step_kernel's arrays (the contact arrays one by one), without io: shape and type as
            :data:`SLOT_TYPES` (``OutOfPlaneTireModel.fast_step_arrays``).
        ranges: (min, max) of each checked input (FAST_INPUTS[:9]), the instance's.
        held_max: magnitude limits of axle_y, heading, spin_speed [m, rad, rad/s].
        speed_bounds: the open interval of speeds [m/s] whose contact route the arrays are.
        cross_slope: the road's cross slope [1] (0 on a road constant across y).
        k_spin, k_cp: output-vector indices of spin_torque and contact_point_x.
        inputs: the present values of FAST_INPUTS (the io vector starts with them).

    Raises:
        ValueError: an array whose type, rank or layout is not the entry's (then there is no one-call step).
    """

    def __init__(self, arrays, ranges, held_max, speed_bounds, cross_slope: float, k_spin: int, k_cp: int, inputs):
        io = np.zeros(N_IO)
        io[IO_IN:IO_IN + N_CHECKED + N_HELD] = inputs
        io[IO_LO:IO_LO + N_CHECKED] = [lo for lo, _hi in ranges]
        io[IO_HI:IO_HI + N_CHECKED] = [hi for _lo, hi in ranges]
        io[IO_HELD_MAX:IO_HELD_MAX + N_HELD] = held_max
        io[IO_SPEED_LO], io[IO_SPEED_HI] = speed_bounds
        io[IO_CROSS_SLOPE] = cross_slope
        self.io = io
        self.arrays = (io, *arrays)
        if len(self.arrays) != N_SLOTS:
            raise ValueError(f"one-call step: {len(self.arrays)} arrays, the entry takes {N_SLOTS}")
        table = np.zeros(N_TABLE, dtype=np.int64)
        for k, (a, kind) in enumerate(zip(self.arrays, SLOT_TYPES)):
            if a.dtype != _KIND[kind[0]] or a.ndim != int(kind[1]) or not a.flags.c_contiguous or not a.flags.writeable:
                raise ValueError(f"one-call step: array {k} is {a.dtype} {a.shape}, the entry takes {kind}")
            table[3 * k] = a.ctypes.data
            table[3 * k + 1] = a.shape[0]
            table[3 * k + 2] = a.shape[1] if a.ndim == 2 else 0
        table[3 * N_SLOTS], table[3 * N_SLOTS + 1] = k_spin, k_cp
        self.table = table
        self.entry = entry_address()
        self._call = None

    def __call__(self, t: float, h: float) -> int:
        """Run the entry on the inputs in :attr:`io` (as the C layer does, here through ctypes): FAST_* code."""
        if self._call is None:
            import ctypes

            self._call = ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_int64)(self.entry)
        self.io[IO_T], self.io[IO_H] = t, h
        return self._call(int(self.table.ctypes.data))
