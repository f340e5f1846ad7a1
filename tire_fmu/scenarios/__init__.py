"""Scenario files (TOML, in ``scenarios/``) -> runs -> CSV, PNG and a JSON summary.

A scenario file has a top-level ``kind`` that selects its runner, a ``name`` (default: the file stem) and
the runner's own tables.  Runners take ``(spec, out_dir, name, backend)`` and return a JSON-serialisable
summary; :func:`run_scenario` writes it to ``out_dir/<name>.json``.

:data:`RUNNERS` holds the kinds of this package (one test rig each).  The studies built on top of the
scenarios (kinds ``lsu_uq``, ``ring3d_uq``) register theirs in :data:`tire_fmu.studies.RUNNERS`;
:func:`tire_fmu.studies.run_scenario` runs a file of either (data flows scenarios -> studies, never back).

Every file is checked against the schema of its kind before anything runs (:mod:`.schema`): an unknown key
is an error naming it, its table and the closest valid key; a missing required key, a value of the wrong
type or outside its range (with its unit) are errors too, each one line (:class:`ScenarioError`).

How to add a scenario kind (e.g. ``speed_stiffness``):

1. the runner: a module ``tire_fmu/scenarios/speed_stiffness.py`` with ``run(spec, out_dir, name,
   backend="fmu") -> dict`` that writes ``out_dir/<name>.*`` and returns the summary; the summary's
   ``files`` entry lists what it wrote (``{"csv": ..., "png": ...}``, see :func:`.output.files_written`) and
   ``tire-fmu run`` prints exactly those, plus the JSON;
2. its schema, next to the runner in the same module: ``SCHEMA = schema.scenario("...", {"rig":
   schema.table("...", {"load_N": schema.number("static load", "N", schema.REQUIRED, gt=0, le=20000)})})``
   -- every key with its type, unit, range, default (or :data:`~.schema.REQUIRED`) and description; the
   runner reads ``spec`` after ``spec = schema.validate(spec, SCHEMA)``, so the defaults live only there;
   optionally ``summary_rows(summary) -> list[tuple[str, str]]``, the short table ``tire-fmu run`` prints
   (:func:`.output.summary_lines`; without it the scalar entries of the summary are printed);
3. the registry entry: ``"speed_stiffness": "tire_fmu.scenarios.speed_stiffness:run"`` in :data:`RUNNERS`
   (the schema is the ``SCHEMA`` of the runner's module);
4. a scenario file ``scenarios/<name>.toml``; ``tests/scenarios/test_schemas.py`` checks every shipped file
   against its kind's schema and every kind for a ``SCHEMA``.
"""

from __future__ import annotations

import importlib
import sys
import time
from pathlib import Path
from typing import Any, Iterable, Mapping

from ..parameters import ParameterError
from .output import jsonable, write_json
from .schema import ScenarioError, Table, did_you_mean, validate

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: Scenario kinds: kind -> "module:function" of the runner (imported when a file of that kind runs); the
#: module's ``SCHEMA`` is the kind's schema.
RUNNERS = {
    "radial_stiffness": "tire_fmu.scenarios.radial_stiffness:run",
    "cleat_drum": "tire_fmu.scenarios.cleat:run",
    "lsu": "tire_fmu.scenarios.lsu:run",
    "ring3d_response": "tire_fmu.scenarios.ring3d_response:run_response",
    "quarter_car": "tire_fmu.scenarios.quarter_car:run_quarter_car",
    "speed_stiffness": "tire_fmu.scenarios.speed_stiffness:run",
    "rolling_radius": "tire_fmu.scenarios.rolling_radius:run",
    "rolling_resistance": "tire_fmu.scenarios.rolling_resistance:run",
    "slip_sweep": "tire_fmu.scenarios.slip_sweep:run",
    "enveloping": "tire_fmu.scenarios.enveloping:run",
    "vertical_transfer": "tire_fmu.scenarios.vertical_transfer:run",
    "cornering": "tire_fmu.scenarios.cornering:run",
    "camber": "tire_fmu.scenarios.camber:run",
    "lateral_relaxation": "tire_fmu.scenarios.lateral_relaxation:run",
    "lateral_stiffness": "tire_fmu.scenarios.lateral_stiffness:run",
    "combined_slip": "tire_fmu.scenarios.combined_slip:run",
    "vehicle": "tire_fmu.scenarios.vehicle:run",
    "ride": "tire_fmu.scenarios.ride:run",
    "pressure_sweep": "tire_fmu.scenarios.pressure_sweep:run",
    "hsu": "tire_fmu.scenarios.hsu:run",
}

REPO_SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
DEFAULT_SCENARIO = "cleat_0p4LI_30kmh.toml"


def resolve_path(path: str | Path | None) -> Path:
    """Find a scenario file: the path as given, else in the repository's ``scenarios/`` folder."""
    if path is None:
        path = DEFAULT_SCENARIO
    p = Path(path)
    if p.is_file():
        return p
    for cand in (REPO_SCENARIOS / p, REPO_SCENARIOS / p.name, REPO_SCENARIOS / f"{p.name}.toml"):
        if cand.is_file():
            return cand
    raise ScenarioError(f"scenario file {str(path)!r} not found (looked in . and {REPO_SCENARIOS})")


def runner_module(kind: str, runners: Mapping[str, str] | None = None):
    """The module of a kind's runner (it holds the kind's ``SCHEMA`` and optionally ``summary_lines``)."""
    runners = RUNNERS if runners is None else runners
    return importlib.import_module(runners[kind].split(":")[0])


def kind_schema(kind: str, runners: Mapping[str, str] | None = None) -> Table:
    """The schema of a scenario kind: the ``SCHEMA`` of its runner's module."""
    return runner_module(kind, runners).SCHEMA


def load_scenario(path: str | Path, kinds: Iterable[str] | Mapping[str, str] | None = None) -> dict:
    """Read a scenario TOML file, check its kind and, for a kind of a registry, its settings.

    Args:
        path: scenario file, or a name in the repository's ``scenarios/`` folder (see :func:`resolve_path`).
        kinds: a registry (kind -> "module:function", e.g. :data:`RUNNERS`): the file must be of one of its
            kinds and is validated against that kind's schema (defaults filled in); an iterable of kind names:
            only the kind is checked; None: any ``kind`` string.

    Returns:
        The TOML tables as a dict, plus ``name`` (default: the file stem) and ``_path`` (the file read).

    Raises:
        ScenarioError: one line starting with the file's path (not found, not TOML, unknown kind, and every
            schema error of :func:`~.schema.validate`).
    """
    p = resolve_path(path)
    try:
        spec = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{p}: not valid TOML: {exc}") from exc
    kind = spec.get("kind")
    known = sorted(kinds) if kinds is not None else None
    if not isinstance(kind, str) or (known is not None and kind not in known):
        hint = did_you_mean(kind, known) if isinstance(kind, str) and known else ""
        raise ScenarioError(f"{p}: unknown scenario kind {kind!r}{hint}" + (f" (known: {', '.join(known)})" if known
                                                                              else ""))
    if isinstance(kinds, Mapping):
        try:
            spec = validate(spec, kind_schema(kind, kinds))
        except ScenarioError as exc:
            raise ScenarioError(f"{p}: {exc}") from None
    spec.setdefault("name", p.stem)
    spec["_path"] = str(p)
    return spec


def run_scenario(path: str | Path, out_dir: str | Path = "results", backend: str = "fmu",
                 runners: Mapping[str, str] | None = None) -> dict:
    """Run a scenario file: its runner writes its outputs to ``out_dir``, this function ``<name>.json``.

    Args:
        path: scenario TOML file (or a name in the repository's ``scenarios/`` folder).
        out_dir: output folder (created).
        backend: "fmu" (the built FMU driven by fmpy) or "python" (the plain model); kinds without an FMU
            (the 3D ring) ignore it and do not report one.
        runners: kind -> "module:function" (default :data:`RUNNERS`).

    Returns:
        The JSON summary (also written to disk); its ``files`` lists every file written, the JSON included.
    """
    runners = RUNNERS if runners is None else runners
    spec = load_scenario(path, kinds=runners)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mod_name, func_name = runners[spec["kind"]].split(":")
    func = getattr(importlib.import_module(mod_name), func_name)
    t0 = time.perf_counter()
    try:
        summary = func(spec, out, spec["name"], backend=backend)
    except ScenarioError as exc:
        raise ScenarioError(f"{spec['_path']}: {exc}") from exc
    except ParameterError as exc:
        # a parameter-set error (its message names the set's file and table) raised while running this file:
        # say which scenario file asked for that set, as the scenario's own errors do
        raise ParameterError(f"{spec['_path']}: {exc}") from exc
    json_path = out / f"{spec['name']}.json"
    summary = {"scenario": spec["name"], "kind": spec["kind"], **summary}
    summary.setdefault("wall_s", time.perf_counter() - t0)
    summary["files"] = {**summary.get("files", {}), "json": str(json_path)}
    summary = jsonable(summary)
    write_json(json_path, summary)
    return summary


def summary_lines(summary: Mapping[str, Any], runners: Mapping[str, str] | None = None) -> list[str]:
    """The human summary of a run (``tire-fmu run`` without ``--json``): the kind's ``summary_lines`` if its
    runner's module has one, else the scalar entries (:func:`.output.generic_summary_lines`)."""
    from .output import generic_summary_lines

    fn = getattr(runner_module(summary["kind"], runners), "summary_lines", None)
    return fn(summary) if fn is not None else generic_summary_lines(summary)
