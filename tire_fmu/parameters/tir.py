"""TeimOrbit ``.tir`` tire property files (STI convention) for the ring model: read, write, and what was used.

The format (MSC/STI TeimOrbit, as MF-Tyre / MF-Swift, FTire and CDTire files use it): ``[SECTION]`` headers,
``KEY = value`` lines (a number, or a string in single quotes), comments after ``$`` or ``!``, tables of numbers
under a ``{header}`` line (e.g. ``[SHAPE]``).  Section and key names are case-insensitive.  The ``[UNITS]`` block
gives the file's units of ``LENGTH``, ``FORCE``, ``ANGLE``, ``MASS``, ``TIME`` (and optionally ``PRESSURE``;
default force / length^2); every value is converted to SI on reading (:data:`UNIT_SCALES`).

Layout of a ring-model file (:func:`write_tir`)
-----------------------------------------------
The ring's parameters that have an MF-Swift counterpart carry its name, in its section (MF-Tyre/MF-Swift 6.1
user manual's layout, TNO/Siemens): ``[DIMENSION] WIDTH`` = b (the ring's effective width, Table 3.1),
``[OPERATING_CONDITIONS] NOMPRES`` = p0, ``[VERTICAL] VERTICAL_DAMPING`` = c_bz (the ring's vertical damper:
the tread adds no damping, so this is the rim-belt damper that MF-Swift's residual vertical damping stands for),
``[INERTIA] BELT_MASS`` = m_b, ``BELT_IYY`` = I_by.  Every other parameter is in ``[RING_MODEL]`` under its own
name (those of :data:`~tire_fmu.parameters.sets.PARAMETER_SPECS`, the FMU's variables).  Derived MF-Swift entries
are written for other tools and checked, not used, on reading: ``UNLOADED_RADIUS`` = R + h0, ``BELT_IXX`` =
m_b (R^2/2 + b^2/12) (the out-of-plane belt inertia, ``parameters/out_of_plane.py`` item 3), ``FREQ_LONG`` =
sqrt(k_bx / m_b) / 2 pi and ``FREQ_WINDUP`` = sqrt(k_btheta / I_by) / 2 pi (the belt's in-plane translation and
rotation modes with the rim fixed, MF-Swift's definitions of these entries); ``FNOMIN``, ``LONGVL`` and
``VERTICAL_STIFFNESS`` (the ring's static tangent stiffness at FNOMIN, computed by ``tire-fmu tir export``) are
informational.  Values are written with ``repr`` in SI units, so a set read back from its export is the same
set bit for bit.

An MF 6.1 / MF-Swift file (no ``[RING_MODEL]``)
------------------------------------------------
The ring takes what maps onto it and the rest from a base set (default ``thesis_205_55R16_identified``), and the
:class:`TirReport` says which entries were *used* (WIDTH, NOMPRES, VERTICAL_DAMPING, BELT_MASS, BELT_IYY),
*mapped* through a relation (UNLOADED_RADIUS -> R = UNLOADED_RADIUS - h0; FREQ_LONG -> k_bx = m_b (2 pi f)^2;
FREQ_WINDUP -> k_btheta = I_by (2 pi f)^2; DAMP_LONG / DAMP_WINDUP, relative damping -> c = 2 zeta sqrt(k m)),
*identification targets* (FNOMIN, VERTICAL_STIFFNESS, the slip-stiffness and relaxation coefficients: used by
``tire-fmu identify tir``, which fits the ring to them) and *ignored* (no counterpart in the ring).

Paths: a relative path is relative to the current working directory of the process (the directory ``tire-fmu``
runs in; for the FMU, its master's), as for a parameter-set TOML.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from .sets import DEFAULT_SET, FILE_READERS, PARAMETER_SPECS, ParameterError, TireParameters, load_parameter_set

#: Scale to SI of each unit name of the ``[UNITS]`` block, by quantity (names lower-case, as files spell them).
UNIT_SCALES: dict[str, dict[str, float]] = {
    "length": {"meter": 1.0, "metre": 1.0, "m": 1.0, "mm": 1e-3, "millimeter": 1e-3, "millimetre": 1e-3,
               "cm": 1e-2, "centimeter": 1e-2, "km": 1e3, "kilometer": 1e3, "inch": 0.0254, "in": 0.0254,
               "foot": 0.3048, "ft": 0.3048},
    "force": {"newton": 1.0, "n": 1.0, "kn": 1e3, "kilonewton": 1e3, "kilo_newton": 1e3,
              "pound_force": 4.4482216152605, "lbf": 4.4482216152605, "kgf": 9.80665, "kg_force": 9.80665},
    "angle": {"radian": 1.0, "radians": 1.0, "rad": 1.0, "degree": math.pi / 180, "degrees": math.pi / 180,
              "deg": math.pi / 180},
    "mass": {"kg": 1.0, "kilogram": 1.0, "gram": 1e-3, "g": 1e-3, "tonne": 1e3, "pound_mass": 0.45359237,
             "lbm": 0.45359237},
    "time": {"second": 1.0, "sec": 1.0, "s": 1.0, "millisecond": 1e-3, "ms": 1e-3, "minute": 60.0, "min": 60.0,
             "hour": 3600.0},
    "pressure": {"pascal": 1.0, "pa": 1.0, "kpa": 1e3, "kilopascal": 1e3, "bar": 1e5, "mpa": 1e6,
                 "psi": 6894.757293168361},
}

#: Exponents (length, force, angle, mass, time, pressure) of each SI unit string used here.
DIMENSIONS: dict[str, tuple[int, int, int, int, int, int]] = {
    "1": (0, 0, 0, 0, 0, 0), "m": (1, 0, 0, 0, 0, 0), "kg/m3": (-3, 0, 0, 1, 0, 0), "Pa": (0, 0, 0, 0, 0, 1),
    "N.m2": (2, 1, 0, 0, 0, 0), "N/m2": (-2, 1, 0, 0, 0, 0), "N.s/m2": (-2, 1, 0, 0, 1, 0),
    "N/m": (-1, 1, 0, 0, 0, 0), "kg": (0, 0, 0, 1, 0, 0), "kg.m2": (2, 0, 0, 1, 0, 0),
    "N.m/rad": (1, 1, -1, 0, 0, 0), "N.s/m": (-1, 1, 0, 0, 1, 0), "N.m.s/rad": (1, 1, -1, 0, 1, 0),
    "N": (0, 1, 0, 0, 0, 0), "m/s": (1, 0, 0, 0, -1, 0), "Hz": (0, 0, 0, 0, -1, 0),
    "kg.m": (1, 0, 0, 1, 0, 0), "rad": (0, 0, 1, 0, 0, 0),          # issue 24: the imbalance m e and its angle
}
_QUANTITIES = ("length", "force", "angle", "mass", "time", "pressure")

#: Ring parameters written under an MF-Swift name: (section, entry) -> parameter.
MF_NAMES: dict[tuple[str, str], str] = {
    ("DIMENSION", "WIDTH"): "b", ("OPERATING_CONDITIONS", "NOMPRES"): "p0", ("VERTICAL", "VERTICAL_DAMPING"): "c_bz",
    ("INERTIA", "BELT_MASS"): "m_b", ("INERTIA", "BELT_IYY"): "I_by",
}
#: Derived MF-Swift entries of a ring file: entry -> (section, SI unit, description).
DERIVED = {
    "UNLOADED_RADIUS": ("DIMENSION", "m", "Free tyre radius R + h0 (derived)"),
    "BELT_IXX": ("INERTIA", "kg.m2", "Belt inertia about x, m_b (R^2/2 + b^2/12) (derived)"),
    "FREQ_LONG": ("STRUCTURAL", "Hz", "Belt translation mode, rim fixed: sqrt(k_bx/m_b)/2pi (derived)"),
    "FREQ_WINDUP": ("STRUCTURAL", "Hz", "Belt rotation mode, rim fixed: sqrt(k_btheta/I_by)/2pi (derived)"),
}
#: Informational entries (written by ``tire-fmu tir export``, not read back): entry -> (section, unit, text).
INFORMATIONAL = {
    "LONGVL": ("MODEL", "m/s", "Reference speed of the derived entries"),
    "FNOMIN": ("VERTICAL", "N", "Nominal wheel load of the derived entries"),
    "VERTICAL_STIFFNESS": ("VERTICAL", "N/m", "Static tangent stiffness of the ring at FNOMIN (derived)"),
}
#: SI unit of the MF / MF-Swift entries the reader converts (the MF coefficients are dimensionless).
MF_UNITS = {"UNLOADED_RADIUS": "m", "WIDTH": "m", "RIM_RADIUS": "m", "RIM_WIDTH": "m", "NOMPRES": "Pa",
            "INFLPRES": "Pa", "FNOMIN": "N", "LONGVL": "m/s", "VXLOW": "m/s", "VERTICAL_STIFFNESS": "N/m",
            "VERTICAL_DAMPING": "N.s/m", "MASS": "kg", "IXX": "kg.m2", "IYY": "kg.m2", "BELT_MASS": "kg",
            "BELT_IXX": "kg.m2", "BELT_IYY": "kg.m2", "LONGITUDINAL_STIFFNESS": "N/m", "LATERAL_STIFFNESS": "N/m",
            "YAW_STIFFNESS": "N.m/rad", "FREQ_LONG": "Hz", "FREQ_LAT": "Hz", "FREQ_YAW": "Hz", "FREQ_WINDUP": "Hz"}
#: Entries of an MF file that ``tire-fmu identify tir`` fits the ring to (reported as such by the loader).
TARGET_ENTRIES = frozenset({
    "FNOMIN", "VERTICAL_STIFFNESS", "LONGVL", "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS", "PCFX1", "PCFX2",
    "PCFX3", "PCFY1", "PCFY2", "PCFY3", "PKX1", "PKX2", "PKX3", "PPX1", "PPX2", "PKY1", "PKY2", "PKY3", "PKY4",
    "PKY5", "PPY1", "PPY2", "PTX1", "PTX2", "PTX3", "PTY1", "PTY2", "LKX", "LKY", "LFZO", "LSGKP", "LSGAL",
    "FREQ_LAT", "FREQ_YAW", "BELT_IXX", "INFLPRES", "PFZ1"})
#: The MF-Swift names the reader uses: a near miss of one of them (did-you-mean) is an error when the name itself
#: is absent from the file (``BELT_MAS`` without ``BELT_MASS``); other names of an MF file are not this reader's.
_USED_NAMES = frozenset({k for _, k in MF_NAMES} | set(DERIVED) | set(INFORMATIONAL) | {
    "DAMP_LONG", "DAMP_WINDUP", "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS", "INFLPRES", "NOMPRES"})
RING_SECTION = "RING_MODEL"
#: Entries that describe the file, not the tire (neither used nor reported as ignored).
_META = frozenset({"PROPERTY_FILE_FORMAT", "NAME", "FILE_TYPE", "FILE_VERSION", "FILE_FORMAT"})
RING_FORMAT = "TIRE_FMU_RING"


class TirError(ParameterError):
    """A ``.tir`` file that cannot be read: syntax, units, a misspelled or duplicate entry, an inconsistency."""


@dataclass(frozen=True)
class Entry:
    """One ``KEY = value`` of a file: the value as written (float or str), its 1-based line, section, key."""

    section: str
    key: str
    value: float | str
    line: int


@dataclass
class TirFile:
    """A parsed ``.tir`` file: ``entries[(SECTION, KEY)]`` (upper case), the ``[UNITS]`` scales, the path."""

    path: str
    entries: dict[tuple[str, str], Entry]
    units: dict[str, float]
    tables: dict[str, int] = field(default_factory=dict)

    def has(self, section: str, key: str) -> bool:
        """Whether the file has ``[section] key``."""
        return (section, key) in self.entries

    def find(self, key: str) -> Entry | None:
        """The entry ``key`` in whichever section (MF files are not strict about sections), else None."""
        hits = [e for (s, k), e in self.entries.items() if k == key]
        return hits[0] if hits else None

    def si(self, entry: Entry, unit: str) -> float:
        """The entry's value in SI ``unit`` (a key of :data:`DIMENSIONS`), converted with the file's units."""
        if not isinstance(entry.value, float):
            raise TirError(f"{self.where(entry)}: {entry.key} = {entry.value!r} must be a number ({unit})")
        return entry.value * unit_factor(unit, self.units)

    def where(self, entry: Entry) -> str:
        """``file:line [SECTION] KEY`` of an entry, for messages."""
        return f"{self.path}:{entry.line}: [{entry.section}] {entry.key}"


def unit_factor(unit: str, scales: Mapping[str, float]) -> float:
    """Factor from the file's units to the SI ``unit`` (product of scale ** exponent; exactly 1.0 in SI files)."""
    factor = 1.0
    for quantity, exponent in zip(_QUANTITIES, DIMENSIONS[unit]):
        if exponent:
            factor *= scales[quantity] ** exponent
    return factor


# ---- parsing --------------------------------------------------------------------------------------------------
_LINE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.*?)\s*$")


def _strip_comment(text: str) -> str:
    """The line without its ``$`` / ``!`` comment (outside single quotes)."""
    quoted = False
    for i, ch in enumerate(text):
        if ch == "'":
            quoted = not quoted
        elif ch in "$!" and not quoted:
            return text[:i]
    return text


def _value(raw: str, where: str) -> float | str:
    """A value as written: a quoted string, or a number (Fortran ``D`` exponents accepted)."""
    if raw.startswith("'"):
        if len(raw) < 2 or not raw.endswith("'"):
            raise TirError(f"{where}: unterminated string {raw!r}")
        return raw[1:-1].strip()
    try:
        return float(raw.replace("D", "E").replace("d", "e"))
    except ValueError:
        raise TirError(f"{where}: value {raw!r} is neither a number nor a quoted string") from None


def parse_tir(text: str, path: str) -> TirFile:
    """Parse the text of a ``.tir`` file (sections, entries, ``[UNITS]``).

    Raises:
        TirError: naming the file and line: a line outside any section, a line that is no entry, a value that is
            no number or string, an entry given twice, an unknown unit.
    """
    entries: dict[tuple[str, str], Entry] = {}
    tables: dict[str, int] = {}
    section, in_table = None, False
    for n, line in enumerate(text.splitlines(), start=1):
        body = _strip_comment(line).strip()
        if not body:
            continue
        if body.startswith("[") and body.endswith("]"):
            section, in_table = body[1:-1].strip().upper(), False
            continue
        if section is None:
            raise TirError(f"{path}:{n}: {body!r} is outside any [SECTION]")
        if body.startswith("{"):
            in_table, tables[section] = True, tables.get(section, 0)
            continue
        match = _LINE.match(body)
        if match is None:
            if in_table and all(_is_number(w) for w in body.split()):
                tables[section] += 1
                continue
            raise TirError(f"{path}:{n}: [{section}] {body!r} is not an entry 'KEY = value'")
        key = match.group(1).upper()
        where = f"{path}:{n}: [{section}] {key}"
        if (section, key) in entries:
            raise TirError(f"{where} is given twice (first on line {entries[(section, key)].line})")
        entries[(section, key)] = Entry(section, key, _value(match.group(2), where), n)
    return TirFile(path, entries, _units(entries, path), tables)


def _is_number(word: str) -> bool:
    try:
        float(word)
        return True
    except ValueError:
        return False


def _units(entries: Mapping[tuple[str, str], Entry], path: str) -> dict[str, float]:
    """SI scales of the ``[UNITS]`` block (SI where absent; pressure force / length^2 unless given)."""
    scales = {q: 1.0 for q in _QUANTITIES}
    for (section, key), e in entries.items():
        if section != "UNITS":
            continue
        quantity = key.lower()
        if quantity not in UNIT_SCALES:
            close = difflib.get_close_matches(quantity, list(UNIT_SCALES), n=1, cutoff=0.6)
            raise TirError(f"{path}:{e.line}: [UNITS] unknown quantity {key!r}; known: "
                           f"{', '.join(q.upper() for q in UNIT_SCALES)}"
                           + (f"; did you mean {close[0].upper()!r}?" if close else ""))
        name = str(e.value).strip().lower()
        if name not in UNIT_SCALES[quantity]:
            close = difflib.get_close_matches(name, list(UNIT_SCALES[quantity]), n=1, cutoff=0.6)
            raise TirError(f"{path}:{e.line}: [UNITS] {key} = {e.value!r} is not a known {quantity} unit "
                           f"(known: {', '.join(UNIT_SCALES[quantity])})"
                           + (f"; did you mean {close[0]!r}?" if close else ""))
        scales[quantity] = UNIT_SCALES[quantity][name]
    if not any(k == ("UNITS", "PRESSURE") for k in entries):
        scales["pressure"] = scales["force"] / scales["length"] ** 2
    return scales


def read_tir(path: str | Path) -> TirFile:
    """Read and parse a ``.tir`` file (UTF-8 or Latin-1 text).

    Raises:
        TirError: the file does not exist, or :func:`parse_tir`'s errors.
    """
    p = Path(path)
    if not p.is_file():
        raise TirError(f"tire property file {str(path)!r} does not exist (no file {str(p.absolute())!r}; a "
                       "relative path is relative to the current working directory)")
    raw = p.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return parse_tir(text, str(path))


# ---- the report ----------------------------------------------------------------------------------------------
@dataclass
class TirReport:
    """What reading a file did with each entry (JSON-ready with :meth:`as_dict`, text with :meth:`lines`).

    Attributes:
        file: the path; format: ``"ring"`` (a ring-model file) or the file's own (``FITTYP``/format name).
        used: ``[{entry, line, parameter, value_SI}]`` taken as the parameter (units converted).
        mapped: ``[{entry, line, parameter, relation, value_SI}]`` turned into a parameter by a relation.
        checked: ``[{entry, line, relation}]`` derived entries that agree with the parameters.
        targets: ``[{entry, line}]`` read by ``tire-fmu identify tir`` (not by the loader).
        ignored: ``[{entry, line, reason}]``.
        from_base: ``{parameter: base set}`` for parameters the file does not give.
    """

    file: str
    format: str
    used: list = field(default_factory=list)
    mapped: list = field(default_factory=list)
    checked: list = field(default_factory=list)
    targets: list = field(default_factory=list)
    ignored: list = field(default_factory=list)
    from_base: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """The report as a JSON-serialisable dict."""
        return {k: getattr(self, k) for k in ("file", "format", "used", "mapped", "checked", "targets",
                                              "ignored", "from_base")}

    def lines(self) -> list[str]:
        """Human-readable lines: one per used / mapped entry, the rest summarised by name."""
        out = [f"{self.file}: {self.format} file; {len(self.used)} entries used, {len(self.mapped)} mapped, "
               f"{len(self.checked)} checked, {len(self.targets)} identification targets, "
               f"{len(self.ignored)} ignored"]
        out += [f"  used    {u['entry']:24s} -> {u['parameter']} = {u['value_SI']:.6g}" for u in self.used]
        out += [f"  mapped  {m['entry']:24s} -> {m['parameter']} = {m['value_SI']:.6g}  ({m['relation']})"
                for m in self.mapped]
        out += [f"  checked {c['entry']:24s} ({c['relation']})" for c in self.checked]
        if self.targets:
            out.append("  targets of `tire-fmu identify tir` (not used by the loader): "
                       + ", ".join(t["entry"] for t in self.targets))
        if self.ignored:
            out.append("  ignored (no counterpart in the ring model): " + ", ".join(i["entry"] for i in self.ignored))
        if self.from_base:
            bases = sorted(set(self.from_base.values()))
            out.append(f"  from the base set {', '.join(bases)}: " + ", ".join(self.from_base))
        return out


# ---- reading into the ring's parameters ---------------------------------------------------------------------
_RING_NAMES = {name.upper(): name for name in PARAMETER_SPECS}


def _check_spelling(tf: TirFile) -> None:
    """Raise :class:`TirError` (file, line, did-you-mean) for an entry of ``[RING_MODEL]`` that is not a ring
    parameter, or an entry that is a near miss of a name the reader uses while that name is absent."""
    present = {k for _, k in tf.entries}
    for (section, key), e in tf.entries.items():
        if section == RING_SECTION and key not in _RING_NAMES:
            close = difflib.get_close_matches(key, list(_RING_NAMES), n=1, cutoff=0.6)
            raise TirError(f"{tf.where(e)}: unknown ring parameter {key!r}"
                           + (f"; did you mean {_RING_NAMES[close[0]]!r}?" if close else "")
                           + f" (known: {', '.join(PARAMETER_SPECS)})")
        if section not in (RING_SECTION, "UNITS") and key not in _USED_NAMES:
            close = difflib.get_close_matches(key, sorted(_USED_NAMES - present), n=1, cutoff=0.85)
            if close:
                raise TirError(f"{tf.where(e)}: unknown entry {key!r}; did you mean {close[0]!r}?")


def _ring_values(tf: TirFile, report: TirReport) -> dict[str, Any]:
    """The parameters of ``[RING_MODEL]`` and of the MF-Swift names (in SI), recorded in the report."""
    values: dict[str, Any] = {}
    for (section, key), e in tf.entries.items():
        if section == RING_SECTION:
            name = _RING_NAMES[key]
            spec = PARAMETER_SPECS[name]
            values[name] = tf.si(e, spec.unit)
            report.used.append({"entry": f"[{section}] {key}", "line": e.line, "parameter": name,
                                "value_SI": values[name]})
    for (section, key), name in MF_NAMES.items():
        e = tf.find(key)
        if e is not None:
            if name in values:
                raise TirError(f"{tf.where(e)}: parameter {name!r} is given twice (also in [{RING_SECTION}])")
            values[name] = tf.si(e, PARAMETER_SPECS[name].unit)
            report.used.append({"entry": f"[{e.section}] {key}", "line": e.line, "parameter": name,
                                "value_SI": values[name]})
    return values


def _derived_values(p: TireParameters) -> dict[str, float]:
    """The derived MF-Swift entries of a parameter set (SI; see the module docstring)."""
    return {"UNLOADED_RADIUS": p.R + p.h0, "BELT_IXX": p.m_b * (p.R ** 2 / 2 + p.b ** 2 / 12),
            "FREQ_LONG": math.sqrt(p.k_bx / p.m_b) / (2 * math.pi),
            "FREQ_WINDUP": math.sqrt(p.k_btheta / p.I_by) / (2 * math.pi)}


def _check_derived(tf: TirFile, p: TireParameters, report: TirReport) -> None:
    """Each derived entry of a ring file must agree with the parameters (1e-9 relative): it is not an input."""
    own = _derived_values(p)
    for key, (section, unit, text) in DERIVED.items():
        e = tf.find(key)
        if e is None:
            continue
        value = tf.si(e, unit)
        if not math.isclose(value, own[key], rel_tol=1e-9):
            raise TirError(f"{tf.where(e)} = {value:.9g} {unit} disagrees with the [{RING_SECTION}] parameters, "
                           f"which give {own[key]:.9g} {unit} ({text}); it is derived: change the parameters, or "
                           f"delete the entry")
        report.checked.append({"entry": f"[{e.section}] {key}", "line": e.line, "relation": text})


def _classify_rest(tf: TirFile, report: TirReport, taken: set) -> None:
    """Every entry not yet in the report: a target of the identification, informational, or ignored."""
    for (section, key), e in tf.entries.items():
        if (section, key) in taken or section in ("UNITS", "MDI_HEADER", RING_SECTION) or key in _META:
            continue
        if key in TARGET_ENTRIES or key in INFORMATIONAL:
            report.targets.append({"entry": f"[{section}] {key}", "line": e.line})
        else:
            report.ignored.append({"entry": f"[{section}] {key}", "line": e.line,
                                   "reason": "no counterpart in the ring model"})
    for section, rows in tf.tables.items():
        report.ignored.append({"entry": f"[{section}] table ({rows} rows)", "line": 0,
                               "reason": "no counterpart in the ring model"})


def _mf_mapped(tf: TirFile, base: TireParameters, values: dict, report: TirReport) -> None:
    """The relations from MF-Swift entries to ring parameters (module docstring), into ``values``."""
    def add(key: str, unit: str, name: str, relation: str, fn) -> None:
        e = tf.find(key)
        if e is None:
            return
        values[name] = fn(tf.si(e, unit))
        report.mapped.append({"entry": f"[{e.section}] {key}", "line": e.line, "parameter": name,
                              "relation": relation, "value_SI": values[name]})

    h0 = values.get("h0", base.h0)
    add("UNLOADED_RADIUS", "m", "R", f"R = UNLOADED_RADIUS - h0, h0 = {h0:g} m", lambda r: r - h0)
    m_b, I_by = values.get("m_b", base.m_b), values.get("I_by", base.I_by)
    add("FREQ_LONG", "Hz", "k_bx", "k_bx = m_b (2 pi FREQ_LONG)^2", lambda f: m_b * (2 * math.pi * f) ** 2)
    add("FREQ_WINDUP", "Hz", "k_btheta", "k_btheta = I_by (2 pi FREQ_WINDUP)^2",
        lambda f: I_by * (2 * math.pi * f) ** 2)
    k_bx, k_bt = values.get("k_bx", base.k_bx), values.get("k_btheta", base.k_btheta)
    add("DAMP_LONG", "1", "c_bx", "c_bx = 2 DAMP_LONG sqrt(k_bx m_b)", lambda z: 2 * z * math.sqrt(k_bx * m_b))
    add("DAMP_WINDUP", "1", "c_btheta", "c_btheta = 2 DAMP_WINDUP sqrt(k_btheta I_by)",
        lambda z: 2 * z * math.sqrt(k_bt * I_by))


def tir_parameters(source: str | Path | TirFile, base: str | Path = DEFAULT_SET,
                   **overrides: Any) -> tuple[TireParameters, TirReport]:
    """The ring parameter set of a ``.tir`` file and the report of what was used (module docstring).

    Args:
        source: path of the file (or a parsed :class:`TirFile`).
        base: set that supplies what an MF file does not give (unused for a ring file, which must be complete).
        **overrides: parameter values replacing the file's (SI).

    Raises:
        TirError: the parser's errors, a misspelled entry, a derived entry that disagrees, a parameter out of
            its range (naming the file, line and entry), a ring file that lacks a parameter.
    """
    tf = source if isinstance(source, TirFile) else read_tir(source)
    _check_spelling(tf)
    ring = any(s == RING_SECTION for s, _ in tf.entries) or str(_text(tf, "PROPERTY_FILE_FORMAT")).upper() == RING_FORMAT
    fmt = "ring" if ring else _mf_format(tf)
    report = TirReport(tf.path, fmt)
    values = _ring_values(tf, report)
    _check_ranges(tf, values, report)
    base_set = None
    if not ring:
        base_set = load_parameter_set(base)
        _mf_mapped(tf, base_set, values, report)
        _check_ranges(tf, values, report)
        report.from_base = {k: str(base) for k in PARAMETER_SPECS if k not in values}
    sources = {**{k: f"{base} (base set)" for k in report.from_base}, **{k: tf.path for k in values},
               **{k: "override" for k in overrides}}
    if base_set is not None:
        values = {**base_set.as_dict(), **values}
    name = _text(tf, "NAME") or Path(tf.path).stem
    try:
        params = TireParameters.from_mapping({**values, **overrides}, name=str(name), sources=sources)
    except ParameterError as exc:
        raise TirError(f"{tf.path}: {exc}") from None
    if ring:
        _check_derived(tf, params, report)
    taken = {tuple(x["entry"][1:].split("] ")) for x in report.used + report.mapped + report.checked}
    _classify_rest(tf, report, taken)
    return params, report


def _text(tf: TirFile, key: str):
    e = tf.find(key)
    return None if e is None else e.value


def _mf_format(tf: TirFile) -> str:
    """The file's own format name: ``MF 6.1`` from ``FITTYP = 61``, else its PROPERTY_FILE_FORMAT."""
    fittyp = _text(tf, "FITTYP")
    if isinstance(fittyp, float):         # FITTYP 52, 61, 62: MF 5.2, 6.1, 6.2; smaller codes (6: PAC2002) as they are
        name = f"MF {fittyp / 10:.1f}" if fittyp >= 10 else f"FITTYP {fittyp:g}"
        return name + (" (MF-Swift)" if tf.find("BELT_MASS") else "")
    return str(_text(tf, "PROPERTY_FILE_FORMAT") or "unknown")


def _check_ranges(tf: TirFile, values: Mapping[str, Any], report: TirReport) -> None:
    """Each parameter in its valid range, the error naming the file, line and entry it came from."""
    from .sets import SCHEMA

    lines = {r["parameter"]: r for r in report.used + report.mapped}
    for name, value in values.items():
        try:
            SCHEMA.check_value(name, value)
        except ParameterError as exc:
            r = lines.get(name)
            where = f"{tf.path}:{r['line']}: {r['entry']}" if r else tf.path
            raise TirError(f"{where}: {exc}") from None


def load_tir(path: str | Path, **overrides: Any) -> TireParameters:
    """:func:`tir_parameters` without the report (what :func:`~tire_fmu.parameters.load_parameter_set` calls)."""
    return tir_parameters(path, **overrides)[0]


FILE_READERS[".tir"] = load_tir


# ---- writing --------------------------------------------------------------------------------------------------
def _line(key: str, value: float | str, comment: str) -> str:
    if isinstance(value, str):
        text = f"'{value}'"
    else:
        text = str(value) if isinstance(value, int) else repr(float(value))
    return f"{key:24s} = {text:24s} $ {comment}"


def write_tir(params: TireParameters, path: str | Path, informational: Mapping[str, float] | None = None,
              description: str = "") -> Path:
    """Write a parameter set as a ``.tir`` file in SI units (module docstring), read back bit for bit.

    Args:
        params: the set.
        path: the file to write.
        informational: values of :data:`INFORMATIONAL` entries (``FNOMIN``, ``LONGVL``, ``VERTICAL_STIFFNESS``)
            computed by the caller with the model (SI).
        description: a comment line.
    """
    info = dict(informational or {})
    derived = _derived_values(params)
    by_section: dict[str, list[str]] = {}
    for (section, key), name in MF_NAMES.items():
        by_section.setdefault(section, []).append(_line(key, getattr(params, name),
                                                        f"{PARAMETER_SPECS[name].description} [{name}]"))
    for key, (section, unit, text) in DERIVED.items():
        by_section.setdefault(section, []).append(_line(key, derived[key], f"{text} [{unit}]"))
    for key, (section, unit, text) in INFORMATIONAL.items():
        if key in info:
            by_section.setdefault(section, []).append(_line(key, info[key], f"{text}, not read [{unit}]"))
    lines = ["[MDI_HEADER]", _line("FILE_TYPE", "tir", "TeimOrbit tire property file"),
             _line("FILE_VERSION", 3.0, "file version"), _line("FILE_FORMAT", "ASCII", "ascii"),
             f"! : TIRE_VERSION : tire-fmu coupled rigid-flexible ring model",
             f"! : COMMENT : {description or params.name}", "[UNITS]"]
    lines += [_line(q.upper(), u, f"{q} unit") for q, u in (("length", "meter"), ("force", "newton"),
                                                            ("angle", "radian"), ("mass", "kg"),
                                                            ("time", "second"), ("pressure", "pascal"))]
    lines += ["[MODEL]", _line("PROPERTY_FILE_FORMAT", RING_FORMAT, "tire-fmu ring model"),
              _line("NAME", params.name, "name of the parameter set")]
    lines += by_section.pop("MODEL", [])
    for section, rows in by_section.items():
        lines += [f"[{section}]"] + rows
    lines.append(f"[{RING_SECTION}]")
    own = set(MF_NAMES.values())
    for name, spec in PARAMETER_SPECS.items():
        if name not in own:
            lines.append(_line(name, getattr(params, name), f"{spec.description} [{spec.unit}]"))
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path
