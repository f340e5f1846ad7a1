"""Effective rolling radius from the belt kinematics of the flexible ring's footprint (issue 24, item 1).

Derivation.  In the contact solution (:mod:`tire_fmu.physics.contact`) the tread element of the node at the material
angle phi_i stands on the belt point of the ring state (u_i, v_i, beta_i) and points along eta_i = phi_i + beta_i
(Eq. 3.89); its tip touches the road at x_B, and its shear deflection is Eq. (3.97),

    v_s = (R + u) sin(beta) - v cos(beta) + x_B cos(eta) - z_B sin(eta),        z_B = R_l (flat road, Eq. 3.95).

The unsheared tip (v_s = 0) would touch the road at

    x*_i = [z_B sin(eta_i) - (R + u_i) sin(beta_i) + v_i cos(beta_i)] / cos(eta_i),

which is where the belt carries the tread element when the ring turns through the footprint.  Rolling at the spin
Omega, the road point under a tip moves by R_e dphi while the belt moves the tip's root by dx*: the brush of a
uniform tread (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Sec. 3.2.2) enters the footprint unsheared at the
leading edge (node 0) and carries the shear R_e (phi_i - phi_0) - (x*_i - x*_0) at node i.  Free rolling transmits
no force, the sum of the shears over the footprint vanishes, so

    R_e = sum_i (x*_i - x*_0) / sum_i (phi_i - phi_0),                 the spin at zero F_x: Omega = V / R_e.

(For a symmetric footprint it is the chord (x*_last - x*_0) / (phi_last - phi_0).)  For radial spokes on an
undeformed ring x* = R_l tan(phi) and R_e = R_l tan(phi_c) / phi_c ~ R_0 - rho / 3, the textbook result (Pacejka
Sec. 7.2.1); the flexible ring's belt flattens in the footprint (beta ~ -phi) and its v shifts the roots, which is
what the model adds.  At zero load the contact is the tread tip at the free radius, R_e -> R_0 = R + h0.

The node sums jump as nodes enter the footprint (about +-0.4 mm at 1 degree node spacing), so the model uses a
smooth law fitted to the kinematic radius at 44 deflections (1-44 mm, the flexible ring at rest: the speed changes
it by < 0.05 mm at 60 km/h), in the form of MF 6.1's law (Pacejka 3rd ed. Sec. 9.2 / MF-Swift BREFF, DREFF, FREFF):

    R_e(F_z) = R_0 - b atan(c F_z) - d F_z            (b = rho_Fz0 D_reff, c = B_reff / F_z0, d = rho_Fz0 F_reff / F_z0)

with R_0 the free radius fixed (the zero-load limit above) and (b, c, d) by least squares (scipy ``curve_fit``).
The fit is a description of the model's own kinematics, not a tuning to a measurement.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.optimize import curve_fit

from ..parameters import TireParameters

#: Deflections [m] at which the kinematic radius is evaluated for the fit.
FIT_DEFLECTIONS = np.arange(1, 45) * 1e-3


def kinematic_radius(phi: np.ndarray, ring: np.ndarray, R: float, R_l: float) -> float:
    """R_e [m] of one flat-road contact solution (module docstring).

    Args:
        phi: node angles of the contact nodes [rad], shape (n,) (thesis frame, ordered front to rear).
        ring: ring displacements (u [m], v [m], beta [rad]) at those nodes, shape (n, 3).
        R: ring mean radius [m].
        R_l: loaded radius [m] (belt centre above the road).

    Raises:
        ValueError: fewer than two nodes in contact (no footprint to roll over).
    """
    if len(phi) < 2:
        raise ValueError(f"the kinematic rolling radius needs >= 2 contact nodes, got {len(phi)}")
    u, v, beta = ring[:, 0], ring[:, 1], ring[:, 2]
    eta = phi + beta                                                       # Eq. (3.89)
    x_star = (R_l * np.sin(eta) - (R + u) * np.sin(beta) + v * np.cos(beta)) / np.cos(eta)   # v_s = 0 in (3.97)
    lead = int(np.argmin(phi))                                            # phi < 0 in front of the axle
    return float(np.sum(x_star - x_star[lead]) / np.sum(phi - phi[lead]))


def law(Fz, R_0, b, c, d):
    """R_e(F_z) = R_0 - b atan(c F_z) - d F_z [m] (module docstring); F_z [N], array or scalar."""
    return R_0 - b * np.arctan(c * Fz) - d * Fz


def kinematic_points(params: TireParameters, deflections=FIT_DEFLECTIONS) -> tuple[np.ndarray, np.ndarray]:
    """(F_z [N], R_e [m]) of the flexible ring at rest at the given deflections [m] (contacts of >= 3 nodes)."""
    from ..physics.contact import ContactSolver

    solver = ContactSolver(params)
    R_0 = params.R + params.h0
    Fz, Re = [], []
    for rho in deflections:
        r = solver.solve(R_0 - float(rho))
        if r.n_contact >= 3:
            Fz.append(r.Fz)
            Re.append(kinematic_radius(r.phi, r.ring, params.R, R_0 - float(rho)))
    return np.array(Fz), np.array(Re)


@functools.lru_cache(maxsize=32)
def rolling_radius_law(params: TireParameters) -> tuple[float, float, float, float]:
    """(R_0 [m], b [m], c [1/N], d [m/N]) of R_e(F_z) fitted to :func:`kinematic_points` (module docstring).

    Cached per parameter set (the fit costs 44 contact solves, ~0.1 s after the kernels' compilation).
    """
    Fz, Re = kinematic_points(params)
    R_0 = params.R + params.h0
    (b, c, d), _ = curve_fit(lambda F, b, c, d: law(F, R_0, b, c, d), Fz, Re, p0=(0.01, 1e-3, 0.0), maxfev=20000)
    return float(R_0), float(b), float(c), float(d)
