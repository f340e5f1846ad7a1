"""Inflation pressure in the sidewall stiffnesses (issue 24, item 4): the foundation of a pressurised sidewall.

The thesis's ring carries the inflation pressure p0 in the ring's pre-tension only (sigma^0 A = p0 b R, Eq. 2.11 /
Eq. 3.71); its foundation k_u, k_v (Table 3.3) and the rigid ring's sidewall k_bx, k_bz, k_btheta (Table 3.4) are
constants identified at the test pressure, 0.21 MPa (Table 3.1 p0; Sec. 4.1: "inflated to an air pressure of
0.21MPa").  With the tension alone, +-20 % pressure moves the vertical stiffness by +4.5 / -5.2 %; the field's
tires move by about +-14 % (MF 6.1: c_z (1 + PFZ1 dp_i), PFZ1 = 0.71 in the MF 6.1 example set).

The ring literature derives the sidewall foundation from the sidewall as an inflated membrane: the membrane's
tension is set by the pressure (the meridian tension of a toroidal membrane is p times a length of its
cross-section), so its restoring stiffness against a radial or tangential displacement of the belt is the
pressure times a geometric factor (Gong, "A study of in-plane dynamics of tires", PhD thesis, TU Delft 1993,
Ch. 2; Kim and Savkoor, "The contact problem of in-plane rolling of tires on a flat road", Vehicle System
Dynamics 27 suppl., 1997; the thesis's own Ch. 2/3 put "the sidewall and the inflation effect" into that
foundation, Sec. 3.2.1).  Reading (ours): every sidewall stiffness s has a part proportional to the pressure and a
structural part,

    s(p) = s_ref (1 + phi (p / p_ref - 1)),

with s_ref the set's value, given at p_ref, and phi = ``sidewall_pressure_share`` the pressure's share at p_ref.
The default phi = 1 is the membrane sidewall of the derivation (all of the sidewall's stiffness from the pressure),
applied alike to the foundation (k_u, k_v) and to the rigid ring's sidewall (k_bx, k_bz, k_btheta: the same
sidewall, Sec. 3.2.3); the dampers and the tread are left as identified (no source makes them pressure-dependent).
The ring's tension term keeps its p0.  At p0 = p_ref the factor is exactly 1 and the set is returned unchanged
(the same object), so every figure at the identification pressure is today's, bit for bit.
"""

from __future__ import annotations

from .sets import TireParameters
from .spec import ParameterError

#: the sidewall stiffnesses that the pressure scales (flexible ring's foundation, rigid ring's sidewall)
SIDEWALL_STIFFNESSES = ("k_u", "k_v", "k_bx", "k_bz", "k_btheta")


def sidewall_factor(params: TireParameters) -> float:
    """1 + phi (p0 / p_ref - 1) [-]: the factor on every sidewall stiffness at the set's pressure p0 [Pa].

    Raises:
        ParameterError: the factor is not positive (a share phi near 1 with p0 near 0: no sidewall left).
    """
    factor = 1.0 + params.sidewall_pressure_share * (params.p0 / params.p_ref - 1.0)
    if not factor > 0.0:
        raise ParameterError(f"parameter 'p0' = {params.p0:g} Pa leaves no sidewall stiffness with "
                         f"sidewall_pressure_share = {params.sidewall_pressure_share:g} and p_ref = {params.p_ref:g} Pa "
                         f"(factor {factor:g} <= 0)")
    return factor


def at_inflation_pressure(params: TireParameters) -> TireParameters:
    """The set with its sidewall stiffnesses at its inflation pressure p0 (module docstring).

    Args:
        params: a parameter set whose sidewall stiffnesses are given at ``p_ref``.

    Returns:
        ``params`` itself when p0 == p_ref (unchanged, bit for bit), else a copy with k_u, k_v, k_bx, k_bz and
        k_btheta multiplied by :func:`sidewall_factor` (name kept; constraints checked again).
    """
    if params.p0 == params.p_ref or params.sidewall_pressure_share == 0.0:
        return params
    factor = sidewall_factor(params)
    return params.replace(**{k: getattr(params, k) * factor for k in SIDEWALL_STIFFNESSES})
