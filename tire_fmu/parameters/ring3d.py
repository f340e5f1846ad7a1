"""Parameters of the 3D ring model (thesis Ch. 2): specification, TOML loading, validation, derived values.

A parameter set is data: a TOML file ``tire_fmu/parameters/data/ring3d_<name>.toml`` whose tables hold
entries ``name = { value = ..., unit = "...", description = "...", source = "..." }``.  On load every entry is
checked: the name must be known (unknown keys are errors), the unit string must be the SI unit of the
specification below, the value must be a finite real number inside the physical range of the specification.
Every quantity inside the package is SI.

Model functions take a plain mapping ``{name: value}`` (see :meth:`Ring3DParameters.as_dict`) whose values may
be floats or numpy arrays (one entry per uncertainty sample); they broadcast, so ``f(params_dict)`` is cheap
for a whole sample set.

Derived quantities (not stored in the file, see :func:`derived`):

- ``A = b h`` and ``rho_A = rho b h`` (Table 3.1 geometry),
- ``I_z = b h^3 / 12`` (in-plane second moment) and ``rho_I_z = rho I_z``,
- ``rho_I_r = rho_I_p - rho_I_z``: the polar moment is ``I_p = I_r + I_z`` (the torsional inertia of
  Eq. (2.19) collects the rotary inertia of u_a = phi z and w_a = phi (R - r), Eqs. (2.1), (2.3)), so the
  out-of-plane rotary inertia in the gyroscopic term g_2n of Eq. (2.53) is taken consistent with the
  torsional inertia rho I_p of Table 6.2 rather than with the rectangle ``rho h b^3 / 12`` (which would be
  20x smaller: the Ch. 6 stiffness/inertia values are identified equivalent-ring values, not the geometry of
  Table 3.1).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .spec import META_TABLES, ParameterError, ParameterSchema, ParameterSpec

#: Name of the built-in parameter set used when none is given.
DEFAULT_PARAMETER_SET = "ring3d_205_55R16"


class Ring3DParameterError(ParameterError):
    """A 3D-ring parameter is missing, unknown, not finite, out of range or given in the wrong unit."""


def _spec(name: str, unit: str, description: str, lo: float, hi: float) -> ParameterSpec:
    # the 3D set does not prescribe its tables: any table name of the file is accepted
    return ParameterSpec(name, unit, description, "", float(lo), float(hi))


_SPECS = (
    # geometry / material of the belt ring
    _spec("R", "m", "mean radius of the ring", 0.05, 2.0),
    _spec("b", "m", "effective width of the ring (pressure and radiating width)", 0.01, 1.0),
    _spec("h", "m", "effective thickness of the ring", 1e-4, 0.2),
    _spec("rho", "kg/m3", "effective density of the ring", 10.0, 2.0e4),
    _spec("b_op", "m", "nominal width for the torsional foundation term (Eq. 2.12)", 0.01, 1.0),
    _spec("p0", "Pa", "inflation pressure", 0.0, 3.0e6),
    # ring stiffness and torsional inertia
    _spec("EA", "N", "membrane (extensional) stiffness", 1.0e3, 1.0e13),
    _spec("EI_z", "N.m2", "in-plane bending stiffness", 1.0e-4, 1.0e5),
    _spec("EI_r", "N.m2", "out-of-plane bending stiffness", 1.0e-4, 1.0e9),
    _spec("GI_p", "N.m2", "torsional stiffness", 1.0e-4, 1.0e8),
    _spec("rho_I_p", "kg.m", "torsional (polar) inertia per unit length", 1.0e-7, 100.0),
    # elastic foundation (sidewall)
    _spec("k_u", "N/m2", "radial foundation stiffness per unit length", 0.0, 1.0e9),
    _spec("k_v", "N/m2", "circumferential foundation stiffness per unit length", 0.0, 1.0e9),
    _spec("k_w", "N/m2", "lateral foundation stiffness per unit length", 0.0, 1.0e9),
    _spec("c_u", "N.s/m2", "radial foundation damping per unit length", 0.0, 1.0e6),
    _spec("c_v", "N.s/m2", "circumferential foundation damping per unit length", 0.0, 1.0e6),
    _spec("c_w", "N.s/m2", "lateral foundation damping per unit length", 0.0, 1.0e6),
    # surrounding air, Eq. (2.60)
    _spec("rho_air", "kg/m3", "density of air", 0.1, 5.0),
    _spec("c_air", "m/s", "speed of sound in air", 100.0, 1000.0),
)

#: Specification by name, in file order.
PARAMETER_SPECS: dict[str, ParameterSpec] = {s.name: s for s in _SPECS}

#: Value checks and TOML reading of the 3D set: any table names, every entry a table with its unit.
SCHEMA = ParameterSchema(PARAMETER_SPECS, error=Ring3DParameterError, noun="3D-ring parameter",
                         fixed_tables=False, explicit_units=True)


def _check_consistency(values: Mapping[str, float]) -> None:
    """Cross-checks between parameters; raise :class:`Ring3DParameterError` when violated."""
    rho_I_z = values["rho"] * values["b"] * values["h"] ** 3 / 12.0
    if values["rho_I_p"] <= rho_I_z:
        raise Ring3DParameterError(
            f"parameter 'rho_I_p' = {values['rho_I_p']!r} kg.m must exceed rho*b*h^3/12 = {rho_I_z:.6g} kg.m "
            "(polar moment I_p = I_r + I_z with I_r > 0)")
    if values["h"] >= values["R"]:
        raise Ring3DParameterError(
            f"parameter 'h' = {values['h']!r} m must be smaller than 'R' = {values['R']!r} m (thin ring)")


@dataclass(frozen=True)
class Ring3DParameters:
    """Validated parameter set of the 3D ring model (all SI).

    Attributes:
        values: ``{name: value}`` for every parameter of :data:`PARAMETER_SPECS`.
        name: name of the set (file stem or ``"custom"``).
        sources: ``{name: source string}`` as given in the file (thesis table/section or cited paper).
        descriptions: ``{name: description}`` as given in the file.
    """

    values: Mapping[str, float]
    name: str = "custom"
    sources: Mapping[str, str] = dataclasses.field(default_factory=dict)
    descriptions: Mapping[str, str] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        SCHEMA.check_complete(self.values)
        checked = SCHEMA.check_values(self.values)
        _check_consistency(checked)
        object.__setattr__(self, "values", checked)

    def __getitem__(self, key: str) -> float:
        return self.values[key]

    def as_dict(self) -> dict[str, float]:
        """Return a plain ``{name: value}`` dict (SI) for the model functions."""
        return dict(self.values)

    def replace(self, **changes: Any) -> "Ring3DParameters":
        """Return a validated copy with some values changed.

        Args:
            **changes: ``name=value`` pairs (SI units); unknown names raise :class:`Ring3DParameterError`.
        """
        SCHEMA.check_known(changes)
        return Ring3DParameters({**self.values, **changes}, name=self.name,
                                sources=self.sources, descriptions=self.descriptions)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], name: str = "custom") -> "Ring3DParameters":
        """Build a validated set from ``{name: value}`` (SI units).

        Args:
            values: every parameter of :data:`PARAMETER_SPECS`, floats.
            name: label of the set.
        """
        return cls(dict(values), name=name)


def _parameter_set_path(name_or_path: str | Path) -> Path | None:
    p = Path(name_or_path)
    if p.suffix == ".toml" and p.exists():
        return p
    return None


def load_parameters(name_or_path: str | Path | None = None) -> Ring3DParameters:
    """Load and validate a 3D-ring parameter set from TOML.

    Args:
        name_or_path: name of a built-in set (``"ring3d_205_55R16"``, file stem in
            ``tire_fmu/parameters/data``) or a path to a ``.toml`` file; ``None`` loads
            :data:`DEFAULT_PARAMETER_SET`.

    Returns:
        Validated :class:`Ring3DParameters`.

    Raises:
        Ring3DParameterError: unknown/missing keys, wrong units, non-finite or out-of-range values.
        FileNotFoundError: no such set.
    """
    if name_or_path is None:
        name_or_path = DEFAULT_PARAMETER_SET
    path = _parameter_set_path(name_or_path)
    if path is not None:
        text = path.read_text(encoding="utf-8")
        name, label = path.stem, str(path)      # the set is named after its stem; messages name the file
    else:
        stem = str(name_or_path)
        ref = resources.files(__package__) / "data" / f"{stem}.toml"
        if not ref.is_file():
            raise FileNotFoundError(f"no 3D-ring parameter set {stem!r} (looked for {ref})")
        text = ref.read_text(encoding="utf-8")
        name = label = stem
    return parse_parameters(SCHEMA.toml_document(text, label), name=name, label=label)


def parse_parameters(doc: Mapping[str, Any], name: str = "custom", label: str | None = None) -> Ring3DParameters:
    """Validate a parsed TOML document of a parameter set.

    Args:
        doc: dict from ``tomllib``: a ``[meta]`` table plus group tables of parameter entries.
        name: label used when ``[meta].name`` is absent.
        label: the file (or set) named at the start of every error message (default ``name``).

    Returns:
        Validated :class:`Ring3DParameters`.

    Raises:
        Ring3DParameterError: starting with ``label`` (and the ``[table]`` of a bad value).
    """
    label = name if label is None else label
    parsed = SCHEMA.read(doc, label, default_source="")
    # a bad value is named with the table it was written in (the file's fault, not the model's)
    for group, table in doc.items():
        if group not in META_TABLES and isinstance(table, Mapping):
            for key in table:
                try:
                    SCHEMA.check_value(key, parsed.values[key])
                except Ring3DParameterError as exc:
                    raise Ring3DParameterError(f"{label}: [{group}] {exc}") from None
    try:
        return Ring3DParameters(parsed.values, name=str(parsed.meta.get("name", name)), sources=parsed.sources,
                                descriptions=parsed.descriptions)
    except Ring3DParameterError as exc:     # a missing parameter or a constraint between several
        raise Ring3DParameterError(f"{label}: {exc}") from None


def as_param_dict(params: "Ring3DParameters | Mapping[str, Any] | str | Path | None") -> dict[str, Any]:
    """Normalise the ``params`` argument of the model functions to a ``{name: value}`` dict.

    Args:
        params: a :class:`Ring3DParameters`, a mapping (values float or numpy arrays, not re-validated so
            that sample arrays stay cheap), a set name / TOML path, or ``None`` (default set).
    """
    if params is None or isinstance(params, (str, Path)):
        return load_parameters(params).as_dict()
    if isinstance(params, Ring3DParameters):
        return params.as_dict()
    SCHEMA.check_complete(params)
    SCHEMA.check_known(params)
    return dict(params)


def derived(p: Mapping[str, Any]) -> dict[str, Any]:
    """Derived section properties (SI) used by the equations of motion.

    Args:
        p: parameter mapping (floats or arrays).

    Returns:
        dict with ``A`` (m^2), ``rho_A`` (kg/m), ``I_z`` (m^4), ``rho_I_z`` (kg.m), ``rho_I_r`` (kg.m).
    """
    A = p["b"] * p["h"]
    I_z = p["b"] * p["h"] ** 3 / 12.0
    rho_I_z = p["rho"] * I_z
    return {"A": A, "rho_A": p["rho"] * A, "I_z": I_z, "rho_I_z": rho_I_z,
            "rho_I_r": p["rho_I_p"] - rho_I_z}


def sigma_A(p: Mapping[str, Any], Omega: Any = 0.0) -> Any:
    """Initial hoop force sigma_theta^0 A of Eq. (2.11): p0 b R + rho A R^2 Omega^2.

    Args:
        p: parameter mapping.
        Omega: rotation speed (rad/s), scalar or array (broadcasts).

    Returns:
        Hoop force (N).
    """
    return p["p0"] * p["b"] * p["R"] + p["rho"] * p["b"] * p["h"] * p["R"] ** 2 * np.square(Omega)
