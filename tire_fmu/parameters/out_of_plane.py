"""Out-of-plane parameters of the rigid ring (belt) and the lateral tread, derived from the thesis's sets.

Not part of :data:`tire_fmu.parameters.sets.PARAMETER_SPECS` (that would change the FMU's variable list): a
separate frozen dataclass :class:`OutOfPlaneParameters` with its own spec table :data:`OUT_OF_PLANE_SPECS` in the
same style, derived by :func:`derive_out_of_plane` from

- the 3D-ring set of Ch. 2 (``parameters/data/ring3d_205_55R16.toml``, :mod:`.ring3d`): R, k_w, c_w, k_u, c_u,
  b_op (k_w, c_w and b_op are that file's documented assumptions, not thesis values), and
- the in-plane set of Ch. 3 (:mod:`.sets`, default ``thesis_205_55R16_identified``): m_b, I_by (Table 3.4),
  k_Gs, b, h0 (Table 3.3 / 3.1), mu, k_tx.

Derivations (frame: package C-axis at the wheel centre, x forward, y left, z up; belt rotations about +x and
+z by the right-hand rule).  The sidewall of the 3D ring is the axial/radial foundation of Eq. (2.12),

    U_f = 1/2 int_0^{2 pi} [k_w w^2 + k_u (phi_theta b_op / 2)^2] R dtheta     (out-of-plane part of Eq. 2.12)

and D of Eq. (2.15) is the same with (c_w, c_u).

1. Lateral translation (n = 0, w = y_b const, phi_theta = 0):  U_f = 1/2 (2 pi R k_w) y_b^2, so
   K_y = 2 pi R k_w, C_y = 2 pi R c_w.  For the 205/55R16: K_y = 2 pi 0.32 1.77e5 = 3.559e5 N/m,
   C_y = 438.6 N.s/m.
2. Rotation about a diameter (n = 1; yaw about z and camber/roll about x are both diameters of the ring, whose
   plane is x-z).  A rigid rotation beta about the diameter at theta = 0 gives w = R beta cos(theta); the ring's
   bending and twist strains (Eqs. 2.4, 2.6: -w''/R^2 + phi/R and phi'/R + w'/R^2) vanish only if the cross
   section turns with it, phi_theta = w''/R = -beta cos(theta).  Then
       U_f = 1/2 beta^2 int [k_w R^2 + k_u b_op^2 / 4] cos^2(theta) R dtheta
           = 1/2 beta^2 (pi R^3 k_w + pi R k_u b_op^2 / 4),
   i.e. K_rot = pi R^3 k_w + pi R k_u b_op^2 / 4: the axial foundation plus the torsional foundation term
   k_u b_op^2 / 4 of Eqs. (2.12) / (2.19) (the radial springs at the belt edges +-b_op/2 stretch as the cross
   section tilts).  EI_r and GI_p do not enter: (R, -1) is the null vector of their part of the n = 1 stiffness
   matrix of Eq. (2.53) (k_21 R - k_22 = k_w R, k_22 R - k_23 = -k_u b_op^2 / 4).  205/55R16:
   K_rot = 18222 + 4795 = 23016 N.m/rad; C_rot = pi R^3 c_w + pi R c_u b_op^2 / 4 = 24.8 N.m.s/rad.
   The sidewall is axisymmetric, so K_psi = K_gamma = K_rot (the footprint makes them differ, through the
   contact forces, not through the sidewall).
3. Inertias: the rigid ring's m_b (Table 3.4) for the lateral translation, and for rotations about a diameter
   a thin cylindrical shell of radius R and width b: I_bx = I_bz = m_b (R^2 / 2 + b^2 / 12) = 0.370 kg.m^2.
   The 3D ring's own values differ (2 pi R rho A = 9.96 kg; pi R (rho A R^2 + 2 rho I_z + rho I_p) = 0.772
   kg.m^2 with the identified rho I_p of Table 6.2), so the rigid ring's frequencies are those of Eq. (2.27)
   scaled by sqrt(M_3d / m_b) (see ``tests/physics/test_out_of_plane.py``).  I_by (Table 3.4) is kept for the
   gyroscopic coupling of yaw and roll.
4. Lateral tread stiffness per unit length c_py (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Sec. 3.2:
   the brush's c_py, N/m^2).  Rubber is isotropic, so the tread's lateral shear stiffness equals the
   longitudinal one, k_Gs (Table 3.3).  k_Gs is printed in N/m; :mod:`.sets` reads it as the stiffness of one
   node's tread element at the thesis's 360 nodes (the reading that reproduces Table 3.2), so per unit
   circumferential length c_py = k_Gs 360 / (2 pi R) = 3.60e5 / 5.585e-3 m = 6.446e7 N/m^2.  This is the
   *default*; it is stiff: C_Falpha = 2 c_py a^2 = 85 F_z at 4 kN (2a = 102.4 mm), the same factor ~4 above
   tires that the in-plane model met with k_Gs for C_x (``sets.py``: C_x = 86 F_z), which is why the in-plane
   slip stiffness uses k_tx (C_x = 20 F_z) instead.  :func:`derive_out_of_plane` ``(lateral_tread="k_tx")``
   gives the alternative c_py = k_tx (isotropy applied to the package's longitudinal brush stiffness); the
   choice is the lead's (see the report of issue 22).
5. c_px: the longitudinal tread stiffness of the footprint brush, k_tx of the in-plane set (Eq. 3.107's
   C_x = k_tx 2 a^2), so the footprint's longitudinal slip force equals the in-plane one at small slip.
6. Tread width w = b (Table 3.1, the ring's effective width): the two-row footprint (bore/camber moment,
   lateral pressure shift) spreads the nodes over it.
7. eps_gamma: Pacejka's camber reduction factor of the camber spin (Sec. 3.2.2 / 4.3: the tread base line of a
   cambered tire is less curved than the tilted rigid circle's).  Not in the thesis; default 0 (the tilted
   circle's curvature sin(gamma) / R_0, the brush's own camber thrust).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping

from .ring3d import Ring3DParameters, load_parameters
from .sets import DEFAULT_SET, TREAD_STIFFNESS_REFERENCE_NODES, TireParameters, load_parameter_set
from .spec import ParameterError, ParameterSchema, ParameterSpec


class OutOfPlaneParameterError(ParameterError):
    """An out-of-plane parameter is missing, unknown, not finite or out of range."""


def _spec(name: str, unit: str, description: str, group: str, lo: float, hi: float) -> ParameterSpec:
    return ParameterSpec(name, unit, description, group, float(lo), float(hi))


#: Specification of every out-of-plane parameter (merge candidate for ``sets.PARAMETER_SPECS``).
OUT_OF_PLANE_SPECS: dict[str, ParameterSpec] = {
    s.name: s
    for s in [
        _spec("R", "m", "Mean radius of the belt ring (Table 3.1)", "out_of_plane", 0.1, 1.0),
        _spec("R_0", "m", "Free outer radius R + h0 of the camber spin sin(gamma) / R_0 (Table 3.1, 3.3)",
              "out_of_plane", 0.1, 1.1),
        _spec("m_b", "kg", "Mass of the rigid ring (belt) in lateral translation (Table 3.4)", "out_of_plane",
              0.1, 200.0),
        _spec("I_bx", "kg.m2", "Belt moment of inertia about x (camber/roll): m_b (R^2/2 + b^2/12)",
              "out_of_plane", 1e-3, 50.0),
        _spec("I_bz", "kg.m2", "Belt moment of inertia about z (yaw): m_b (R^2/2 + b^2/12)", "out_of_plane",
              1e-3, 50.0),
        _spec("I_by", "kg.m2", "Belt polar moment of inertia (gyroscopic coupling; Table 3.4)", "out_of_plane",
              1e-3, 50.0),
        _spec("K_y", "N/m", "Lateral sidewall stiffness belt-rim, 2 pi R k_w (n = 0 of Eq. 2.12)",
              "out_of_plane", 1e3, 1e9),
        _spec("C_y", "N.s/m", "Lateral sidewall damping belt-rim, 2 pi R c_w (n = 0 of Eq. 2.15)",
              "out_of_plane", 0.0, 1e6),
        _spec("K_psi", "N.m/rad", "Yaw sidewall stiffness belt-rim, pi R^3 k_w + pi R k_u b_op^2/4 (n = 1)",
              "out_of_plane", 1e1, 1e8),
        _spec("C_psi", "N.m.s/rad", "Yaw sidewall damping, pi R^3 c_w + pi R c_u b_op^2/4 (n = 1)",
              "out_of_plane", 0.0, 1e5),
        _spec("K_gamma", "N.m/rad", "Camber (roll) sidewall stiffness belt-rim, as K_psi (n = 1)",
              "out_of_plane", 1e1, 1e8),
        _spec("C_gamma", "N.m.s/rad", "Camber (roll) sidewall damping, as C_psi (n = 1)", "out_of_plane",
              0.0, 1e5),
        _spec("c_py", "N/m2", "Lateral tread (brush) stiffness per unit contact length (Pacejka 3.2); default "
              "k_Gs 360 / (2 pi R), isotropic rubber", "out_of_plane", 1e5, 1e10),
        _spec("c_px", "N/m2", "Longitudinal tread stiffness of the footprint brush per unit length, k_tx "
              "(Eq. 3.107)", "out_of_plane", 1e5, 1e10),
        _spec("w_tread", "m", "Tread width of the two-row footprint (Table 3.1 b)", "out_of_plane", 0.01, 0.6),
        _spec("mu", "1", "Tread-road friction coefficient (the in-plane set's mu: one friction circle)",
              "out_of_plane", 0.05, 3.0),
        _spec("eps_gamma", "1", "Camber reduction factor of the camber spin (Pacejka 3.2.2; not in the "
              "thesis, default 0)", "out_of_plane", 0.0, 1.0),
    ]
}

SCHEMA = ParameterSchema(OUT_OF_PLANE_SPECS, error=OutOfPlaneParameterError, noun="out-of-plane parameter")

#: The choices of the lateral tread stiffness c_py (:func:`derive_out_of_plane`).
LATERAL_TREAD_CHOICES = ("k_Gs", "k_tx")


@dataclass(frozen=True)
class OutOfPlaneParameters:
    """Validated out-of-plane parameters (SI; see the module docstring for each derivation).

    Build with :func:`derive_out_of_plane`; ``sources`` names the closed form and the thesis value behind each.
    """

    R: float
    R_0: float
    m_b: float
    I_bx: float
    I_bz: float
    I_by: float
    K_y: float
    C_y: float
    K_psi: float
    C_psi: float
    K_gamma: float
    C_gamma: float
    c_py: float
    c_px: float
    w_tread: float
    mu: float
    eps_gamma: float = 0.0
    #: the friction law of the slip forces beyond mu (tire_fmu.physics.friction): kinetic ratio [-], decay speed
    #: [m/s], load slope [-], nominal load [N]; the default is a constant mu
    friction_law: tuple = (1.0, 1.0, 0.0, 4000.0)
    name: str = "custom"
    sources: Mapping[str, str] = dataclasses.field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        SCHEMA.check_values(self.as_dict())

    def as_dict(self) -> dict[str, float]:
        """``{name: value}`` of every parameter of :data:`OUT_OF_PLANE_SPECS` (SI)."""
        return {k: getattr(self, k) for k in OUT_OF_PLANE_SPECS}

    def replace(self, **changes: Any) -> "OutOfPlaneParameters":
        """A validated copy with some values changed (unknown names raise :class:`OutOfPlaneParameterError`)."""
        SCHEMA.check_known(set(changes) - {"name"})
        return dataclasses.replace(self, **changes)


def rotation_stiffness(R: float, k_w: float, k_u: float, b_op: float) -> float:
    """Foundation stiffness [N.m/rad] of a rigid rotation of the ring about a diameter, n = 1 of Eq. (2.12).

    K_rot = pi R^3 k_w + pi R k_u b_op^2 / 4 (module docstring, item 2); the same form with (c_w, c_u) is the
    damping of Eq. (2.15).

    Args:
        R: ring radius [m]; k_w: axial foundation stiffness [N/m^2]; k_u: radial one [N/m^2];
        b_op: nominal width of the torsional term [m].
    """
    return math.pi * R ** 3 * k_w + math.pi * R * k_u * b_op ** 2 / 4.0


def derive_out_of_plane(ring3d: Ring3DParameters | str | None = None, tire: TireParameters | str | None = None,
                        lateral_tread: str = "k_Gs", eps_gamma: float = 0.0) -> OutOfPlaneParameters:
    """Derive the out-of-plane parameters from the 3D-ring set and the in-plane set (module docstring).

    Args:
        ring3d: 3D-ring set (or its name); default ``ring3d_205_55R16``.
        tire: in-plane set (or its name); default ``thesis_205_55R16_identified``.
        lateral_tread: ``"k_Gs"`` (default: c_py = k_Gs 360 / (2 pi R), isotropic tread rubber) or ``"k_tx"``
            (c_py = k_tx, isotropy applied to the in-plane slip stiffness).
        eps_gamma: camber reduction factor [-] (Pacejka Sec. 3.2.2), 0 = the tilted circle's curvature.

    Returns:
        :class:`OutOfPlaneParameters`.

    Raises:
        OutOfPlaneParameterError: the two sets disagree on R, or an unknown ``lateral_tread``.
    """
    r3 = ring3d if isinstance(ring3d, Ring3DParameters) else load_parameters(ring3d)
    tp = tire if isinstance(tire, TireParameters) else load_parameter_set(tire or DEFAULT_SET)
    q = r3.as_dict()
    if abs(q["R"] - tp.R) > 1e-12 * tp.R:
        raise OutOfPlaneParameterError(f"the 3D-ring set's R = {q['R']} m and the in-plane set's R = {tp.R} m "
                                       "differ: the out-of-plane parameters need one ring")
    if lateral_tread not in LATERAL_TREAD_CHOICES:
        raise OutOfPlaneParameterError(f"lateral_tread = {lateral_tread!r} must be one of {LATERAL_TREAD_CHOICES}")
    R = tp.R
    K_rot = rotation_stiffness(R, q["k_w"], q["k_u"], q["b_op"])
    C_rot = rotation_stiffness(R, q["c_w"], q["c_u"], q["b_op"])
    I_d = tp.m_b * (R ** 2 / 2.0 + tp.b ** 2 / 12.0)
    if lateral_tread == "k_Gs":
        c_py = tp.k_Gs * TREAD_STIFFNESS_REFERENCE_NODES / (2.0 * math.pi * R)
        c_py_src = (f"k_Gs {TREAD_STIFFNESS_REFERENCE_NODES} / (2 pi R): Table 3.3 k_Gs = {tp.k_Gs:g} N/m per "
                    f"node at {TREAD_STIFFNESS_REFERENCE_NODES} nodes (isotropic tread rubber)")
    else:
        c_py = tp.k_tx
        c_py_src = "k_tx of the in-plane set (isotropy applied to the slip stiffness C_x = k_tx 2 a^2)"
    foundation = f"3D set {r3.name}: k_w = {q['k_w']:g}, k_u = {q['k_u']:g}, b_op = {q['b_op']:g}"
    sources = {
        "R": "Table 3.1", "R_0": "R + h0 (Tables 3.1, 3.3)", "m_b": "Table 3.4",
        "I_bx": "m_b (R^2/2 + b^2/12): thin shell about a diameter", "I_bz": "m_b (R^2/2 + b^2/12)",
        "I_by": "Table 3.4", "K_y": f"2 pi R k_w, n = 0 of Eq. (2.12) ({foundation})",
        "C_y": f"2 pi R c_w, n = 0 of Eq. (2.15) (c_w = {q['c_w']:g})",
        "K_psi": f"pi R^3 k_w + pi R k_u b_op^2/4, n = 1 of Eqs. (2.12)/(2.19) ({foundation})",
        "C_psi": "pi R^3 c_w + pi R c_u b_op^2/4, n = 1 of Eq. (2.15)",
        "K_gamma": "= K_psi (axisymmetric sidewall)", "C_gamma": "= C_psi",
        "c_py": c_py_src, "c_px": "k_tx of the in-plane set (Eq. 3.107)", "w_tread": "b of Table 3.1",
        "mu": "mu of the in-plane set", "eps_gamma": "Pacejka Sec. 3.2.2; not in the thesis",
    }
    return OutOfPlaneParameters(
        R=R, R_0=tp.R + tp.h0, m_b=tp.m_b, I_bx=I_d, I_bz=I_d, I_by=tp.I_by,
        K_y=2.0 * math.pi * R * q["k_w"], C_y=2.0 * math.pi * R * q["c_w"],
        K_psi=K_rot, C_psi=C_rot, K_gamma=K_rot, C_gamma=C_rot, c_py=c_py, c_px=tp.k_tx, w_tread=tp.b,
        mu=tp.mu, eps_gamma=float(eps_gamma),
        friction_law=(tp.mu_kinetic_ratio, tp.mu_decay_speed, tp.mu_load_slope, tp.F_z0), name=f"{r3.name}+{tp.name}:{lateral_tread}", sources=sources)
