"""Tread-road friction law (issue 24, item 2): static -> kinetic with the sliding speed, falling with the load.

One law for every friction limit of the slip forces (the longitudinal brush of :mod:`.longitudinal` and the
lateral / combined brush of :mod:`.out_of_plane`, which share one friction budget):

    mu(F_z, v_s) = mu_0 (1 + c_Fz dfz) [r_k + (1 - r_k) exp(-|v_s| / v_mu)],     dfz = (F_z - F_z0) / F_z0

- ``mu_0`` [-]: the static friction coefficient at the nominal load F_z0 (the parameter set's ``mu``);
- ``r_k`` [-]: the kinetic-to-static ratio mu(v_s -> inf) / mu(0) (``mu_kinetic_ratio``; 1: no decay);
- ``v_mu`` [m/s]: the decay speed of the sliding speed v_s (``mu_decay_speed``);
- ``c_Fz`` [-]: the relative change of mu per unit relative load change (``mu_load_slope``; MF 6.1's
  PDX2 / PDX1 with its dfz, Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Sec. 4.3.2);
- ``F_z0`` [N]: the nominal load (``F_z0``; MF 6.1's FNOMIN).

Sources and choices. The exponential static-to-kinetic (Stribeck) curve is the steady-state friction function g(v)
of the LuGre tire model (Canudas-de-Wit, Tsiotras, Velenis, Basset, Gissinger, "Dynamic friction models for
road/tire longitudinal interaction", Vehicle System Dynamics 39 (2003), with the exponent 1); the brush model with
a friction coefficient that falls with the sliding speed is Pacejka's (3rd ed., Ch. 3, brush model). The load term
is MF 6.1's mu_x = PDX1 + PDX2 dfz written relative to mu_0. The load factor is floored at :data:`MIN_LOAD_FACTOR`
so that no load makes mu negative. The sliding speed v_s is the slip velocity of the contact (the belt surface
relative to the road), the speed at which the sliding part of the footprint slides (brush model, Pacejka Ch. 3); it
is a choice for the partly sliding footprint, where only the rear part slides. Defaults of the 205/55R16 sets: see
``tire_fmu/parameters/sets.py`` (:data:`~tire_fmu.parameters.sets.OPTIONAL_DEFAULTS`) and README, "In-plane
realism: rolling radius and friction".

r_k = 1 and c_Fz = 0 give mu = mu_0: the constant friction of the thesis's model extension, bit for bit.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ..numerics._jit import kernel

#: Lowest load factor 1 + c_Fz dfz [-] (a steep load slope at a very high load keeps a positive mu).
MIN_LOAD_FACTOR = 0.05


class Friction(NamedTuple):
    """Friction coefficient and its partial derivatives.

    Attributes:
        mu: friction coefficient [-].
        dFz: dmu/dF_z [1/N].
        dv: dmu/dv_s [s/m] (v_s signed: the derivative carries its sign).
    """

    mu: float
    dFz: float
    dv: float


@kernel
def mu_kernel(mu0, r_k, v_mu, c_fz, Fz0, Fz, v_s):
    """:func:`friction_coefficient` as a tuple (mu, dmu/dF_z, dmu/dv_s) (compiled, GIL released)."""
    load = 1.0 + c_fz * (max(Fz, 0.0) - Fz0) / Fz0
    dload = c_fz / Fz0 if Fz > 0.0 else 0.0
    if load < MIN_LOAD_FACTOR:
        load, dload = MIN_LOAD_FACTOR, 0.0
    if r_k == 1.0:
        return mu0 * load, mu0 * dload, 0.0
    e = math.exp(-abs(v_s) / v_mu)
    g = r_k + (1.0 - r_k) * e                       # the Stribeck factor, 1 at rest -> r_k sliding fast
    dg = -math.copysign(1.0, v_s) * (1.0 - r_k) * e / v_mu if v_s != 0.0 else 0.0
    return mu0 * load * g, mu0 * dload * g, mu0 * load * dg


def friction_coefficient(mu0: float, r_k: float, v_mu: float, c_fz: float, Fz0: float, Fz: float,
                         v_s: float) -> Friction:
    """mu(F_z, v_s) of the module docstring with its derivatives (:func:`mu_kernel`).

    Args:
        mu0: static friction coefficient at the nominal load [-].
        r_k: kinetic-to-static ratio [-] (0 < r_k <= 1).
        v_mu: decay speed [m/s] (> 0).
        c_fz: relative load slope [-].
        Fz0: nominal load [N] (> 0).
        Fz: vertical load [N].
        v_s: sliding speed [m/s] (signed; the law uses |v_s|).
    """
    return Friction(*mu_kernel(float(mu0), float(r_k), float(v_mu), float(c_fz), float(Fz0), float(Fz), float(v_s)))
