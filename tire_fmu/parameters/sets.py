"""Parameter sets of the coupled rigid-flexible ring model: specification, loading and validation.

Parameter sets are data (TOML files in ``tire_fmu/parameters/data``), named after their source in the
thesis.  Every entry carries its value in SI units, the unit string (checked against the specification
below on load) and the table it comes from.  Two built-in sets:

- ``thesis_205_55R16_identified``: Table 3.1 + Table 3.3 + Table 3.4 (identified values);
- ``thesis_205_55R16_ga``: Table 3.1 + Table 4.1 + Table 4.2 (GA optimised; masses/inertias of Table 3.4).

Interpretation of the thesis's tread-stiffness units (Tables 3.3 / 4.1)
-----------------------------------------------------------------------
The thesis prints ``k_Es`` and ``k_Gs`` in N/m and calls them "stiffness ... corresponding to each unit
length of treadband".  Read as a stiffness per metre of circumference (N/m per m = N/m^2) the tyre would be
~100x too soft.  The reading that reproduces the thesis's simulated deflections of Table 3.2 (8.50/13.07,
13.56/20.67, 18.36/27.73 mm; see ``tests/test_radial_stiffness.py``) is: ``k_Es``/``k_Gs`` are the stiffness of
*one node's tread element* (N/m) for the thesis's discretisation of 360 nodes.  To keep the model
mesh-independent (Fig. 3.10 convergence) we convert them to a stiffness per unit circumferential length,
``k_Es / (2 pi R / 360)`` (N/m^2), and give each node of an ``n_nodes`` mesh the share of its own arc length.
For the tire this is 4.63e5 / 5.585e-3 m = 8.29e7 N/m^2, i.e. 4.8e8 N/m^3 per unit footprint area, which is
E/h0 for a tread rubber of E ~ 6 MPa and h0 = 12.5 mm: physically plausible.

Parameters the thesis names but does not give (optional in files, :data:`OPTIONAL_DEFAULTS`)
-----------------------------------------------------------------------------------------------
- ``mu``: the tread-road friction coefficient; limits the tread shear (``physics/tread.py``) and the slip
  force (``physics/longitudinal.py``).
- ``k_tx``: "the longitudinal stiffness of the treadband with each unit length" of Eqs. (3.107)-(3.108),
  which set the slip stiffness C_x = k_tx 2 a^2 and the relaxation length sigma_t = a.  The model used
  k_Gs for it, giving C_x = 86 F_z at 4 kN; the radial test that identified k_Gs barely constrains it (< 1 %
  on the deflection), and passenger-car tires measure C_x = 15-30 F_z at the nominal load (Pacejka, Tire and
  Vehicle Dynamics, 3rd ed. 2012, the Magic Formula's p_Kx1 = C_x / F_z at F_z0).  The built-in sets take
  C_x = 20 F_z at F_z = 4 kN with the model's own contact length there (2a = 102.44 mm identified, 106.73 mm
  GA; speed-independent): k_tx = 20 * 4000 N / (2 a^2) = 1.52e7 N/m^2 (identified), 1.40e7 N/m^2 (GA).
  Because a^2 grows a little faster than F_z, C_x / F_z rises slightly with load (about 20 at 2.5 kN and
  23 at 7 kN), as the Magic Formula's p_Kx2 > 0 of typical car tires does.
- ``C_rr``: coefficient of the hysteresis rolling-resistance moment (``physics/longitudinal.py``; not in the
  thesis, whose rolling moment (3.109) is the ring's viscous part only: 0.0031 F_z at 80 km/h and 0.8 LI on
  the 2 m drum, proportional to speed).  The built-in sets take an ISO 28580 rolling-resistance coefficient
  C_r = 0.010 (passenger-car tires 0.007-0.012) at the standard's condition -- 80 km/h, 80 % of the load
  index (0.8 LI = 4942 N), 210 kPa (= p0 of Table 3.1), 2 m drum (the thesis's rig) -- less the viscous part
  there: C_rr = 0.010 - 0.00308 = 0.0069 (identified), 0.010 - 0.00319 = 0.0068 (GA).  C_rr = 0 is the
  thesis's model.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Mapping

from .spec import ParameterError, ParameterSchema, ParameterSpec

#: Node count for which the thesis identified the per-node tread stiffnesses k_Es, k_Gs (Sec. 3.4.2).
TREAD_STIFFNESS_REFERENCE_NODES = 360


def _spec(name, unit, description, group, lo, hi, integer=False):
    return ParameterSpec(name, unit, description, group, float(lo), float(hi), integer)


#: Every parameter of the model, in a stable order (also the order of FMU parameters).
PARAMETER_SPECS: dict[str, ParameterSpec] = {
    s.name: s
    for s in [
        # Table 3.1
        _spec("b", "m", "Effective width of the ring (belt)", "geometry", 0.05, 0.6),
        _spec("h", "m", "Thickness of the ring cross-section", "geometry", 1e-3, 0.1),
        _spec("rho", "kg/m3", "Effective density of the ring", "geometry", 100.0, 2.0e4),
        _spec("R", "m", "Mean radius of the ring", "geometry", 0.1, 1.0),
        _spec("p0", "Pa", "Inflation pressure", "geometry", 0.0, 1.0e6),
        # Table 3.3 / 4.1
        _spec("EI", "N.m2", "In-plane bending stiffness of the ring", "flexible_ring", 1e-3, 1e4),
        _spec("k_u", "N/m2", "Radial stiffness of the sidewall foundation per unit length", "flexible_ring", 1e3, 1e8),
        _spec("k_v", "N/m2", "Circumferential stiffness of the sidewall foundation per unit length", "flexible_ring", 1e3, 1e8),
        _spec("c_u", "N.s/m2", "Radial damping of the sidewall foundation per unit length", "flexible_ring", 0.0, 1e5),
        _spec("c_v", "N.s/m2", "Circumferential damping of the sidewall foundation per unit length", "flexible_ring", 0.0, 1e5),
        _spec("h0", "m", "Undeformed thickness of the tread rubber", "flexible_ring", 1e-3, 0.05),
        _spec("k_Es", "N/m", "Normal stiffness of the tread rubber per node at 360 nodes", "flexible_ring", 1e3, 1e8),
        _spec("k_Gs", "N/m", "Shear stiffness of the tread rubber per node at 360 nodes", "flexible_ring", 1e3, 1e8),
        _spec("mu", "1", "Tread-road friction coefficient limiting the tread shear and the slip force (not in the "
              "thesis; see tread.py, longitudinal.py)", "flexible_ring", 0.05, 3.0),
        # Table 3.4 / 4.2
        _spec("m_a", "kg", "Mass of the rim", "rigid_ring", 0.1, 200.0),
        _spec("m_b", "kg", "Mass of the rigid ring (belt)", "rigid_ring", 0.1, 200.0),
        _spec("I_ay", "kg.m2", "Polar moment of inertia of the rim", "rigid_ring", 1e-3, 50.0),
        _spec("I_by", "kg.m2", "Polar moment of inertia of the rigid ring (belt)", "rigid_ring", 1e-3, 50.0),
        _spec("k_bx", "N/m", "Longitudinal sidewall stiffness (rim-belt)", "rigid_ring", 1e3, 1e9),
        _spec("k_bz", "N/m", "Vertical sidewall stiffness (rim-belt)", "rigid_ring", 1e3, 1e9),
        _spec("k_btheta", "N.m/rad", "Torsional sidewall stiffness (rim-belt)", "rigid_ring", 1e2, 1e9),
        _spec("c_bx", "N.s/m", "Longitudinal sidewall damping", "rigid_ring", 0.0, 1e6),
        _spec("c_bz", "N.s/m", "Vertical sidewall damping", "rigid_ring", 0.0, 1e6),
        _spec("c_btheta", "N.m.s/rad", "Torsional sidewall damping", "rigid_ring", 0.0, 1e6),
        # Eqs. (3.105)-(3.108): named by the thesis, no value given (see the module docstring)
        _spec("k_tx", "N/m2", "Longitudinal tread stiffness per unit contact length of the slip force, Eqs. "
              "(3.107)-(3.108): slip stiffness C_x = k_tx 2 a^2 (not in the thesis's tables; default from "
              "C_x = 20 F_z at 4 kN, Pacejka 2012)", "rigid_ring", 1e5, 1e9),
        # not in the thesis: the rubber hysteresis missing from the ring's viscous rolling moment (3.109)
        _spec("C_rr", "1", "Rolling-resistance coefficient of the hysteresis moment M = -C_rr F_z R_e on the belt "
              "(not in the thesis; 0 = thesis model; default: ISO 28580 C_r = 0.010 at 80 km/h, 0.8 LI, 2 m drum, "
              "with the ring's viscous part; see longitudinal.py)", "rigid_ring", 0.0, 0.05),
        # issue 24, not in the thesis (appended to the FMU's variables, APPENDED_PARAMETERS): vertical damping of the
        # contact, the inflation pressure's reference and share in the sidewall stiffness, the belt's imbalance
        _spec("c_cz", "N.s/m", "Vertical damping of the contact in parallel with the contact stiffness, on the "
              "deflection rate (MF-Swift's residual vertical damping; 0 = thesis model; see rigid_ring.py)",
              "rigid_ring", 0.0, 1e5),
        _spec("p_ref", "Pa", "Inflation pressure at which the set's sidewall stiffnesses k_u, k_v, k_bx, k_bz, "
              "k_btheta are given (the identification's; see pressure.py)", "geometry", 1e4, 1e6),
        _spec("sidewall_pressure_share", "1", "Share of the sidewall stiffnesses proportional to the inflation "
              "pressure at p_ref (1: a pressurised membrane sidewall; see pressure.py)", "geometry", 0.0, 1.0),
        _spec("imbalance", "kg.m", "Static mass imbalance m e of the belt (0 = none; see rigid_ring.py)",
              "rigid_ring", 0.0, 0.1),
        _spec("imbalance_angle", "rad", "Belt angle of the static imbalance at rim angle 0, from the top towards +x",
              "rigid_ring", -2.0 * math.pi, 2.0 * math.pi),
        # not in the thesis: the friction law of the slip forces (issue 24, tire_fmu/physics/friction.py)
        _spec("mu_kinetic_ratio", "1", "Kinetic-to-static ratio of the friction law mu(v_s -> inf) / mu(0) of the slip "
              "forces (not in the thesis; 1 = constant mu; default: locked-to-peak force ratio of MF 6.1, ~0.72, at "
              "60 km/h; see friction.py)", "rigid_ring", 0.2, 1.0),
        _spec("mu_decay_speed", "m/s", "Sliding speed over which the friction law decays from static to kinetic "
              "(not in the thesis; see friction.py)", "rigid_ring", 0.05, 100.0),
        _spec("mu_load_slope", "1", "Relative change of the friction coefficient per unit relative load change "
              "(F_z - F_z0) / F_z0, MF 6.1's PDX2 / PDX1 (not in the thesis; 0 = no load dependence; see friction.py)",
              "rigid_ring", -0.5, 0.5),
        _spec("F_z0", "N", "Nominal load of the friction law (MF 6.1's FNOMIN; mu is the static friction there)",
              "rigid_ring", 100.0, 1.0e5),
        # discretisation
        _spec("n_nodes", "1", "Number of nodes of the discretised flexible ring", "discretisation", 24, 4096, True),
        _spec("n_modes", "1", "Number of ring modes kept in the modal compliance", "discretisation", 1, 1000, True),
    ]
}

#: Value checks and TOML reading of the 2D set: every parameter in the table of its group.
SCHEMA = ParameterSchema(PARAMETER_SPECS)

#: Parameters that a file may omit (not in the thesis's tables), with their default values.
OPTIONAL_DEFAULTS = {"mu": 1.0, "k_tx": 1.52e7, "C_rr": 0.0069, "c_cz": 150.0, "p_ref": 2.1e5,
                     "sidewall_pressure_share": 1.0, "imbalance": 0.0, "imbalance_angle": 0.0,
                     # the friction law (issue 24; sources in tire_fmu/physics/friction.py and README)
                     "mu_kinetic_ratio": 0.6, "mu_decay_speed": 6.0, "mu_load_slope": -0.05, "F_z0": 4000.0}

#: Parameters added after the FMU's first release (issue 24): the FMU declares them after every other variable
#: (:func:`tire_fmu.interface.all_variables`), so that no value reference before them moves.
APPENDED_PARAMETERS = ("c_cz", "p_ref", "sidewall_pressure_share", "imbalance", "imbalance_angle",
                       "mu_kinetic_ratio", "mu_decay_speed", "mu_load_slope", "F_z0")

BUILTIN_SETS = ("thesis_205_55R16_identified", "thesis_205_55R16_ga", "thesis_205_55R16_cleat_peaks")
DEFAULT_SET = "thesis_205_55R16_identified"


@dataclass(frozen=True)
class TireParameters:
    """A validated parameter set of the coupled rigid-flexible ring model (SI units).

    Build it with :func:`load_parameter_set` or :meth:`from_mapping`; derive variants with :meth:`replace`.
    """

    b: float
    h: float
    rho: float
    R: float
    p0: float
    EI: float
    k_u: float
    k_v: float
    c_u: float
    c_v: float
    h0: float
    k_Es: float
    k_Gs: float
    mu: float
    m_a: float
    m_b: float
    I_ay: float
    I_by: float
    k_bx: float
    k_bz: float
    k_btheta: float
    c_bx: float
    c_bz: float
    c_btheta: float
    k_tx: float
    C_rr: float
    mu_kinetic_ratio: float
    mu_decay_speed: float
    mu_load_slope: float
    F_z0: float
    c_cz: float = 150.0
    p_ref: float = 2.1e5
    sidewall_pressure_share: float = 1.0
    imbalance: float = 0.0
    imbalance_angle: float = 0.0
    n_nodes: int = 360
    n_modes: int = 30
    name: str = "custom"
    sources: Mapping[str, str] = dataclasses.field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        validate_values({k: getattr(self, k) for k in PARAMETER_SPECS})

    # ---- derived quantities -------------------------------------------------------------------------
    @property
    def area(self) -> float:
        """Ring cross-section area A = b h [m^2]."""
        return self.b * self.h

    @property
    def rho_A(self) -> float:
        """Mass per unit length rho A [kg/m]."""
        return self.rho * self.b * self.h

    @property
    def sigma_A(self) -> float:
        """Initial hoop tension sigma_theta^0 A [N] of the ring at rest: inflation pre-tension p0 b R."""
        return self.p0 * self.b * self.R

    def hoop_tension(self, omega: float = 0.0) -> float:
        """Initial hoop tension sigma_theta^0 A [N] of the ring rotating at omega, Eq. (2.11).

        sigma_theta^0 A = p0 b R + rho A R^2 Omega^2: the inflation pre-tension plus the centrifugal tension
        of the rotating ring (the same as :func:`tire_fmu.parameters.ring3d.sigma_A` of the 3D ring).

        Args:
            omega: ring rotation speed Omega [rad/s] (any sign).
        """
        return self.sigma_A + self.rho_A * self.R ** 2 * omega ** 2

    @property
    def k_Es_per_length(self) -> float:
        """Tread normal stiffness per unit circumferential length [N/m^2] (see module docstring)."""
        return self.k_Es * TREAD_STIFFNESS_REFERENCE_NODES / (2.0 * math.pi * self.R)

    @property
    def k_Gs_per_length(self) -> float:
        """Tread shear stiffness per unit circumferential length [N/m^2] (see module docstring)."""
        return self.k_Gs * TREAD_STIFFNESS_REFERENCE_NODES / (2.0 * math.pi * self.R)

    @property
    def free_radius(self) -> float:
        """Unloaded outer radius R + h0 [m] (ring mid-line plus tread)."""
        return self.R + self.h0

    def as_dict(self) -> dict[str, float]:
        """Return the parameter values keyed by name (no metadata)."""
        return {k: getattr(self, k) for k in PARAMETER_SPECS}

    def replace(self, **changes: Any) -> "TireParameters":
        """Return a validated copy with some values changed (unknown names raise ParameterError)."""
        SCHEMA.check_known(set(changes) - {"name"})
        values = self.as_dict()
        values.update({k: v for k, v in changes.items() if k != "name"})
        return TireParameters.from_mapping(values, name=changes.get("name", self.name), sources=self.sources)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], name: str = "custom",
                     sources: Mapping[str, str] | None = None) -> "TireParameters":
        """Build a parameter set from a flat ``{name: value}`` mapping; every parameter is required."""
        SCHEMA.check_known(values)
        values = {**OPTIONAL_DEFAULTS, **values}
        SCHEMA.check_complete(values)
        clean = validate_values(values)
        return cls(**clean, name=name, sources=dict(sources or {}))


def validate_values(values: Mapping[str, Any]) -> dict[str, float | int]:
    """Check each value is a finite number in its valid range and the cross-parameter constraints hold.

    The constraints (:func:`check_discretisation`, :func:`check_thin_ring`, :func:`check_coupling`) are
    checked when all the parameters they involve are in ``values``.

    Args:
        values: ``{name: value}``; names must be in :data:`PARAMETER_SPECS`.

    Returns:
        The values converted to float (int for integer parameters).

    Raises:
        ParameterError: naming the parameter, the value and the allowed range or bound.
    """
    clean = SCHEMA.check_values(values)
    for check, names in _CONSTRAINTS:
        if all(k in clean for k in names):
            check(clean)
    return clean


def check_discretisation(values: Mapping[str, Any]) -> None:
    """n_modes < n_nodes / 2: modes above the Nyquist order of the node mesh alias."""
    n_modes, n_nodes = _get(values, "n_modes"), _get(values, "n_nodes")
    if not n_modes < n_nodes / 2:
        raise ParameterError(f"parameter 'n_modes' = {n_modes} must be < n_nodes/2 = {n_nodes / 2:g} "
                             "(modes above the Nyquist order of the node mesh alias)")


def check_thin_ring(values: Mapping[str, Any]) -> None:
    """h < R: the ring cross-section is thinner than its radius."""
    h, R = _get(values, "h"), _get(values, "R")
    if h >= R:
        raise ParameterError(f"parameter 'h' = {h:g} m must be smaller than 'R' = {R:g} m")


def n1_translation_stiffness(values: "TireParameters | Mapping[str, Any]") -> float:
    """pi R (k_u + k_v) [N/m]: vertical stiffness of the flexible ring's n = 1 mode, a rigid translation
    of the ring on the sidewall foundation (Eq. 3.71 at n = 1, per unit length times pi R).

    Args:
        values: a parameter set or a mapping with R [m], k_u and k_v [N/m^2].
    """
    return math.pi * _get(values, "R") * (_get(values, "k_u") + _get(values, "k_v"))


def coupling_margin(values: "TireParameters | Mapping[str, Any]") -> float:
    """Relative margin k_bz / (pi R (k_u + k_v)) - 1 of the coupled model's constraint (> 0 when it holds).

    The coupled model stiffens the flexible ring's n = 1 mode so that it and the sidewall spring k_bz act in
    series with the static stiffness of the identified flexible ring (``models/coupled.py``, modelling
    choice 2); that needs k_bz > pi R (k_u + k_v).

    Args:
        values: a parameter set or a mapping with R [m], k_u, k_v [N/m^2] and k_bz [N/m].
    """
    return _get(values, "k_bz") / n1_translation_stiffness(values) - 1.0


def check_coupling(values: "TireParameters | Mapping[str, Any]") -> None:
    """Raise :class:`ParameterError` naming k_bz, its value and the bound unless k_bz > pi R (k_u + k_v)."""
    if coupling_margin(values) <= 0.0:
        raise ParameterError(
            f"parameter 'k_bz' = {_get(values, 'k_bz'):g} N/m must exceed the flexible ring's n = 1 translation "
            f"stiffness pi R (k_u + k_v) = {n1_translation_stiffness(values):g} N/m "
            "(see models/coupled.py, modelling choice 2)")


#: Cross-parameter constraints of :func:`validate_values` and the parameters each involves.
_CONSTRAINTS = ((check_discretisation, ("n_modes", "n_nodes")), (check_thin_ring, ("h", "R")),
                (check_coupling, ("R", "k_u", "k_v", "k_bz")))


def _get(values, key: str):
    return values[key] if isinstance(values, Mapping) else getattr(values, key)


#: The built-in sets' TOML, read once at import: the model must touch no file afterwards (an FMU master may
#: delete the folder it extracted the FMU to while this module stays imported).
_BUILTIN_TOML = {name: resources.files(__package__).joinpath("data", f"{name}.toml").read_bytes()
                 for name in BUILTIN_SETS}


def _resolve_source(source: str | Path) -> tuple[str, bytes]:
    text = str(source)
    if text in BUILTIN_SETS:
        return text, _BUILTIN_TOML[text]
    path = Path(text)
    if not path.is_file():
        close = difflib.get_close_matches(text, list(BUILTIN_SETS), n=1, cutoff=0.6)
        raise ParameterError(f"parameter set {text!r} is neither a built-in set nor a file (no file "
                             f"{str(path.absolute())!r}); built-in sets: {', '.join(BUILTIN_SETS)}"
                             + (f"; did you mean {close[0]!r}?" if close else ""))
    return str(path), path.read_bytes()


#: Readers of parameter files other than TOML, by file suffix: ``{".tir": reader(path, **overrides)}``.  The
#: modules that read them register here (:mod:`.tir`, imported by the package), so this module imports none of them.
FILE_READERS: dict[str, Callable[..., "TireParameters"]] = {}


def load_parameter_set(source: str | Path = DEFAULT_SET, **overrides: Any) -> TireParameters:
    """Load and validate a parameter set.

    Args:
        source: a built-in set name (see :data:`BUILTIN_SETS`) or a path to a TOML file of the same layout
            (tables ``geometry``, ``flexible_ring``, ``rigid_ring``, ``discretisation``; entries
            ``name = {value = ..., unit = "...", source = "..."}``; a plain number is accepted and then
            means the specification's SI unit). Files written by ``tire-fmu identify`` have this layout.
            A path ending in ``.tir`` is a TeimOrbit tire property file (:mod:`.tir`: a ring file written by
            ``tire-fmu tir export``, or an MF 6.1 / MF-Swift file mapped onto the default set); a relative
            path is relative to the current working directory.
        **overrides: parameter values replacing those of the file (SI units).

    Raises:
        ParameterError: unknown table or key, unit mismatch, missing, non-finite or out-of-range value.
    """
    reader = FILE_READERS.get(Path(str(source)).suffix.lower())
    if reader is not None:                       # e.g. a TeimOrbit .tir property file (parameters/tir.py)
        return reader(source, **overrides)
    label, raw = _resolve_source(source)
    parsed = SCHEMA.parse_toml(raw, label)      # its errors start with the file (and name the [table])
    # Every message about the file's contents names the file, and a value's also its [table] (the value as
    # written there is at fault, not a parameter of the model somewhere): e.g. "sets/a.toml: [rigid_ring]
    # parameter 'k_bz' = -5.0 N/m is outside the allowed range ...".
    for key, value in parsed.values.items():
        if key not in overrides:
            try:
                SCHEMA.check_value(key, value)
            except ParameterError as exc:
                raise ParameterError(f"{label}: [{PARAMETER_SPECS[key].group}] {exc}") from None
    values = {**parsed.values, **overrides}
    sources = {**parsed.sources, **{key: "override" for key in overrides}}
    try:
        return TireParameters.from_mapping(values, name=parsed.meta.get("name", label), sources=sources)
    except ParameterError as exc:    # a missing parameter, a constraint between several, a bad override
        where = f"{label} with overrides of {', '.join(sorted(overrides))}" if overrides else label
        raise ParameterError(f"{where}: {exc}") from None


def write_parameter_set(params: TireParameters, path: str | Path, description: str = "",
                        source: str = "") -> Path:
    """Write a parameter set as TOML in the layout :func:`load_parameter_set` reads back."""
    path = Path(path)
    lines = ["[meta]", f'name = "{params.name}"', f'description = "{description}"', f'source = "{source}"', ""]
    for group in ("geometry", "flexible_ring", "rigid_ring", "discretisation"):
        lines.append(f"[{group}]")
        for spec in PARAMETER_SPECS.values():
            if spec.group == group:
                value = getattr(params, spec.name)
                val = str(int(value)) if spec.integer else repr(float(value))
                src = params.sources.get(spec.name, source) or source
                lines.append(f'{spec.name} = {{ value = {val}, unit = "{spec.unit}", source = "{src}" }}')
        lines.append("")
    path.write_text("\n".join(lines))
    return path
