"""Declarative schemas of scenario files and the one function that checks a file against them.

A schema is data: a :class:`Table` of :class:`Key` entries (type, unit, range, choices, default or required,
description) and of sub-tables.  :func:`validate` checks a parsed TOML document against it and returns a copy
with every default filled in, so a runner reads its settings from one place (the schema) and never meets a
missing key, a misspelled key, a string where a number belongs, or a load of 0 N.

Every mistake is a :class:`ScenarioError` with a one-line message that names the table, the key and the
value, for example::

    unknown key 'duraton_s' in [simulation]; did you mean 'duration_s'?
    missing required key 'load_N' in [rig] (static load on the axle [N])
    [rig] load_N = 0 N is outside its range (0, 20000] N
    [simulation] contact_mode = 'flexibel' must be one of flexible, single_point; did you mean 'flexible'?

Building blocks: :func:`number`, :func:`integer`, :func:`string`, :func:`flag`, :func:`array` (of values
or of tables, ``[[name]]``), :func:`table` and :func:`variable_keys` (keys from the interface's variables
or the parameter specifications, with their units and ranges).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from typing import Any, Mapping


class ScenarioError(ValueError):
    """A scenario file is missing, malformed, of an unknown kind, or has invalid settings (one-line message)."""


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


#: Default of a key that must be given.
REQUIRED: Any = _Required()

_TYPE_NOUN = {"number": "a number", "integer": "an integer", "bool": "true or false", "string": "a string",
              "array": "an array", "any": "a value"}


@dataclass(frozen=True)
class Key:
    """One key of a table: its type, unit, range or choices, default and description.

    Attributes:
        type: ``"number"``, ``"integer"``, ``"bool"``, ``"string"``, ``"array"`` or ``"any"``.
        description: one line, shown in messages of a missing key.
        unit: SI unit (or the unit the key's name states, e.g. ``km/h``), '' for none.
        default: the value used when the key is absent; :data:`REQUIRED`: it must be given; None: optional
            without a default (absent stays absent).
        ge, gt, le, lt: range of a number (>=, >, <=, <); None where unbounded.
        choices: the allowed values of a string.
        items: schema of an array's entries (a :class:`Key` or a :class:`Table`).
        min_items, max_items: number of entries of an array.
    """

    type: str
    description: str = ""
    unit: str = ""
    default: Any = None
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple = ()
    items: "Key | Table | None" = None
    min_items: int = 0
    max_items: int | None = None

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def range_text(self) -> str:
        """The range as an interval, e.g. ``(0, 20000]``; '' if unbounded."""
        if self.ge is None and self.gt is None and self.le is None and self.lt is None:
            return ""
        lo = "[" + _g(self.ge) if self.ge is not None else "(" + (_g(self.gt) if self.gt is not None else "-inf")
        hi = _g(self.le) + "]" if self.le is not None else (_g(self.lt) if self.lt is not None else "inf") + ")"
        return f"{lo}, {hi}"


@dataclass(frozen=True)
class Table:
    """A table of keys and sub-tables.

    Attributes:
        keys: name -> :class:`Key` or :class:`Table`.
        description: one line.
        required: the table must be present.
        default: the table used when it is absent (validated like a given one); None: an empty table (so its
            keys' defaults are filled in).
        extra: schema of any key not in ``keys`` (a free-form table such as parameter overrides); None: other
            keys are errors.
        requires: ``{key: {value: (names, ...)}}``: keys required when ``key`` has ``value`` (e.g. the
            run-out ``type``).
    """

    keys: Mapping[str, "Key | Table"] = field(default_factory=dict)
    description: str = ""
    required: bool = False
    default: Mapping[str, Any] | None = None
    extra: "Key | None" = None
    requires: Mapping[str, Mapping[Any, tuple[str, ...]]] = field(default_factory=dict)


def _g(x: float) -> str:
    return f"{x:g}"


def _unit(key: Key) -> str:
    return f" {key.unit}" if key.unit else ""


def _split(path: tuple) -> tuple[str, tuple]:
    """(the innermost table's TOML header, the keys below it) of a place in the document."""
    idx = [i for i, p in enumerate(path) if isinstance(p, int)]
    if not idx:
        return "[" + ".".join(path) + "]", ()
    i = idx[-1]
    return f"[[{'.'.join(str(p) for p in path[:i])}]] #{path[i] + 1}", tuple(str(p) for p in path[i + 1:])


def _name(path: tuple) -> str:
    """A table's name as written in TOML: ``[a.b]``; ``[[a.cases]] #2`` for the second entry of an array of
    tables (and ``[[a.cases]] #2 A_f`` for a table inside it); ``the top level`` for the document."""
    if not path:
        return "the top level"
    head, tail = _split(path)
    return f"{head} {'.'.join(tail)}" if tail else head


def _where(path: tuple, name: Any) -> str:
    """A key's place: ``[rig] load_N``, ``load_N`` at the top level, ``[test] loads_N #2`` for an array entry."""
    if isinstance(name, int):
        return f"{_where(path[:-1], path[-1])} #{name + 1}"
    if not path:
        return str(name)
    head, tail = _split(path)
    return f"{head} {'.'.join(tail + (str(name),))}"


def did_you_mean(word: str, candidates, fmt=repr) -> str:
    """``"; did you mean 'x'?"`` for the candidate closest to a misspelled ``word`` (difflib ratio >= 0.6),
    else ``""``: the tail of an error message about an unknown key, table or scenario kind."""
    return _suggest(word, candidates, fmt)


def _suggest(word: str, candidates, fmt=repr) -> str:
    close = difflib.get_close_matches(str(word), [str(c) for c in candidates], n=1, cutoff=0.6)
    return f"; did you mean {fmt(close[0])}?" if close else ""


def _check_number(key: Key, value: Any, where: str) -> float | int:
    unit = _unit(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{where} = {value!r} must be {_TYPE_NOUN[key.type]}" + (f" ({key.unit})" if key.unit else ""))
    if key.type == "integer":
        if isinstance(value, float) and not (math.isfinite(value) and value == int(value)):
            raise ScenarioError(f"{where} = {value!r} must be an integer")
        value = int(value)
    else:
        if not math.isfinite(float(value)):
            raise ScenarioError(f"{where} = {value!r}{unit} is not a finite number")
        value = float(value)
    if ((key.ge is not None and value < key.ge) or (key.gt is not None and value <= key.gt)
            or (key.le is not None and value > key.le) or (key.lt is not None and value >= key.lt)):
        raise ScenarioError(f"{where} = {_shown(value)}{unit} is outside its range {key.range_text()}{unit}")
    return value


def _shown(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else repr(value)


def _check_value(key: "Key | Table", value: Any, path: tuple, name: Any) -> Any:
    """Check one value against its schema; returns it normalised (ints as floats for numbers, defaults filled)."""
    if isinstance(key, Table):
        return validate(value, key, path + (name,))
    where = _where(path, name)
    if key.type in ("number", "integer"):
        return _check_number(key, value, where)
    if key.type == "bool":
        if not isinstance(value, bool):
            raise ScenarioError(f"{where} = {value!r} must be true or false")
        return value
    if key.type == "string":
        if not isinstance(value, str):
            raise ScenarioError(f"{where} = {value!r} must be a string")
        if key.choices and value not in key.choices:
            raise ScenarioError(f"{where} = {value!r} must be one of {', '.join(map(str, key.choices))}"
                                + _suggest(value, key.choices))
        return value
    if key.type == "array":
        return _check_array(key, value, path, name, where)
    return value


def _check_array(key: Key, value: Any, path: tuple, name: Any, where: str) -> list:
    if not isinstance(value, list):
        raise ScenarioError(f"{where} = {value!r} must be an array" if not isinstance(value, Mapping)
                            else f"{where} must be an array, not a table")
    n = len(value)
    if n < key.min_items or (key.max_items is not None and n > key.max_items):
        want = (f"{key.min_items}" if key.max_items == key.min_items else
                f"at least {key.min_items}" if key.max_items is None else f"{key.min_items} to {key.max_items}")
        raise ScenarioError(f"{where} must have {want} entr{'y' if want.endswith(' 1') or want == '1' else 'ies'}, "
                            f"not {n}")
    if key.items is None:
        return list(value)
    if isinstance(key.items, Table):
        return [validate(v, key.items, path + (name, i)) for i, v in enumerate(value)]
    return [_check_value(key.items, v, path + (name,), i) for i, v in enumerate(value)]


def _missing(path: tuple, name: str, key: "Key | Table") -> ScenarioError:
    desc = key.description
    if isinstance(key, Table):
        return ScenarioError(f"missing required table {_name(path + (name,))}" + (f" ({desc})" if desc else ""))
    what = f"{desc} [{key.unit}]" if desc and key.unit else desc
    return ScenarioError(f"missing required key {name!r} in {_name(path)}" + (f" ({what})" if what else ""))


def _unknown(doc: Mapping, schema: Table, path: tuple, name: str) -> ScenarioError:
    if isinstance(doc[name], Mapping):
        tables = [k for k, v in schema.keys.items() if isinstance(v, Table)]
        return ScenarioError(f"unknown table {_name(path + (name,))}"
                             + _suggest(name, tables, lambda t: _name(path + (t,))))
    valid = [k for k, v in schema.keys.items() if not isinstance(v, Table)]
    hint = _suggest(name, valid) or (f"; valid keys: {', '.join(valid)}" if valid else "")
    return ScenarioError(f"unknown key {name!r} {'in ' + _name(path) if path else 'at the top level'}{hint}")


def validate(doc: Any, schema: Table, path: tuple = (), *, partial: bool = False) -> dict:
    """Check a parsed TOML table against its schema; return a copy with the defaults filled in.

    Keys starting with ``_`` are private (added by the loader, e.g. ``_path``) and passed through unchecked.

    Args:
        doc: the table (a mapping).
        schema: its :class:`Table`.
        path: the table's place in the document, for messages (e.g. ``("ring3d", "sweep")``).
        partial: ignore keys of ``doc`` that ``schema`` does not know (for a function that reads some tables of
            a larger document); unknown keys are errors otherwise.

    Returns:
        dict: the checked values (numbers as float, integers as int), the defaults of absent keys, sub-tables
        validated recursively.

    Raises:
        ScenarioError: the first problem found, as one line: an unknown key (with the closest valid key), a
        missing required key, a value of the wrong type, out of its range or not among its choices.
    """
    if not isinstance(doc, Mapping):
        raise ScenarioError(f"{_name(path)} must be a table, not {doc!r}")
    out: dict = {}
    for name, value in doc.items():
        if str(name).startswith("_"):
            out[name] = value
            continue
        key = schema.keys.get(name, schema.extra)
        if key is None:
            if partial:
                out[name] = value
                continue
            raise _unknown(doc, schema, path, name)
        out[name] = _check_value(key, value, path, name)
    for name, key in schema.keys.items():
        if name in out:
            continue
        if isinstance(key, Table):
            if key.required:
                raise _missing(path, name, key)
            out[name] = validate(key.default if key.default is not None else {}, key, path + (name,))
        elif key.required:
            raise _missing(path, name, key)
        elif key.default is not None:
            out[name] = _check_value(key, _copy(key.default), path, name)
    for disc, cases in schema.requires.items():
        for need in cases.get(out.get(disc), ()):
            if need not in out:
                raise ScenarioError(f"{_name(path)} {disc} = {out[disc]!r} needs the key {need!r}"
                                    + (f" ({schema.keys[need].description})" if schema.keys[need].description else ""))
    return out


def _copy(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_copy(v) for v in value]
    return value


# ---- building blocks --------------------------------------------------------------------------------------------
def number(description: str, unit: str = "", default: Any = None, *, ge=None, gt=None, le=None, lt=None) -> Key:
    """A real number with a unit and a range (``ge``/``gt`` lower, ``le``/``lt`` upper bound)."""
    return Key("number", description, unit, default, ge, gt, le, lt)


def integer(description: str, default: Any = None, *, ge=None, le=None, unit: str = "") -> Key:
    """An integer in ``[ge, le]``."""
    return Key("integer", description, unit, default, ge=ge, le=le)


def string(description: str, default: Any = None, *, choices: tuple = ()) -> Key:
    """A string, optionally one of ``choices``."""
    return Key("string", description, "", default, choices=tuple(choices))


def flag(description: str, default: Any = None) -> Key:
    """``true`` or ``false``."""
    return Key("bool", description, "", default)


def array(items: "Key | Table | None", description: str, default: Any = None, *, min_items: int = 0,
          max_items: int | None = None) -> Key:
    """An array of values (``items`` a :class:`Key`) or of tables (``items`` a :class:`Table`, ``[[name]]``)."""
    unit = items.unit if isinstance(items, Key) else ""
    return Key("array", description, unit, default, items=items, min_items=min_items, max_items=max_items)


def table(description: str, keys: Mapping[str, "Key | Table"], *, required: bool = False,
          default: Mapping | None = None, extra: Key | None = None,
          requires: Mapping[str, Mapping[Any, tuple]] | None = None) -> Table:
    """A table (see :class:`Table`)."""
    return Table(dict(keys), description, required, default, extra, dict(requires or {}))


def variable_keys(variables: Mapping[str, Any], exclude: tuple = ()) -> dict[str, Key]:
    """Keys for named variables with unit and range: :class:`tire_fmu.interface.Variable` objects (``type``,
    ``unit``, ``minimum``, ``maximum``, ``choices``) or parameter specifications (``unit``, ``minimum``,
    ``maximum``, ``integer``).

    Args:
        variables: name -> variable or specification.
        exclude: names left out.
    """
    out = {}
    for name, v in variables.items():
        if name in exclude:
            continue
        kind = getattr(v, "type", "Integer" if getattr(v, "integer", False) else "Real")
        desc = getattr(v, "description", "")
        if kind == "String":
            out[name] = string(desc, choices=tuple(getattr(v, "choices", ()) or ()))
        elif kind == "Integer":
            out[name] = integer(desc, ge=v.minimum, le=v.maximum)
        else:
            out[name] = number(desc, v.unit or "", ge=v.minimum, le=v.maximum)
    return out


def scenario(description: str, tables: Mapping[str, "Key | Table"]) -> Table:
    """The schema of a scenario kind: ``kind``, ``name`` and ``description`` at the top level plus ``tables``
    (the kind's own keys and tables)."""
    common = {"kind": string("scenario kind (selects the runner)", REQUIRED),
              "name": string("name of the run: the stem of its output files"),
              "description": string("what the scenario is for (free text)")}
    return Table({**common, **tables}, description)
