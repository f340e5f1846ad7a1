"""The result of an identification: a fitted parameter set, its report, the table of traces or points, and
the files written from them.

Outputs (:func:`write_result`): ``<out>/identify_<problem>.toml`` (a parameter set: ``load_parameter_set(path)``
or ``parameter_set = "<path>"`` in a scenario or the FMU), ``identify_<problem>.json`` (the report) and
``identify_<problem>.csv`` (the traces or points).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from ...parameters import TireParameters, write_parameter_set
from ...scenarios.output import jsonable, write_json, write_rows


@dataclass
class IdentificationResult:
    """A fitted parameter set and its report.

    Attributes:
        problem: "static", "uniformity", "cleat" or "modes".
        params: the identified parameter set (the start set with the fitted values).
        report: JSON-serialisable report (fitted values, residuals, recovery figures, settings, timing).
        table: rows for the CSV output (list of dicts with the same keys).
    """

    problem: str
    params: TireParameters
    report: dict
    table: list[dict] = field(default_factory=list)


def write_result(result: IdentificationResult, out_dir: str | Path, stem: str | None = None) -> dict[str, Path]:
    """Write the parameter set (TOML), the report (JSON) and the table (CSV).

    Args:
        result: an :class:`IdentificationResult`.
        out_dir: output folder (created).
        stem: file stem (default ``identify_<problem>``).

    Returns:
        {"toml": path, "json": path, "csv": path}.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stem = stem or f"identify_{result.problem}"
    paths = {"toml": out / f"{stem}.toml", "json": out / f"{stem}.json", "csv": out / f"{stem}.csv"}
    desc = result.report.get("description", f"tire-fmu identify {result.problem}").replace('"', "'")
    write_parameter_set(result.params, paths["toml"], description=desc,
                        source=f"tire-fmu identify {result.problem} (tire_fmu.studies.identify)")
    write_json(paths["json"], dict(result.report, files={k: str(v) for k, v in paths.items()}))
    if result.table:
        write_rows(paths["csv"], result.table)
    return paths


def summary(result: IdentificationResult, paths: Mapping[str, Path]) -> dict:
    """The short JSON summary of a result (``tire-fmu identify --json``): files, fitted values and the key
    figures (static: RMS errors and stiffness; modes: the features, peaks and modes at the fit; recoveries: noise,
    RMS, identifiable and recovered names).

    Args:
        result: the identification result.
        paths: the files written (:func:`write_result`).
    """
    r = result.report
    s = {"problem": result.problem, "parameter_set": str(paths["toml"]), "report": str(paths["json"]),
         "wall_s": r.get("wall_s"), "fitted": {row["name"]: row["fitted"] for row in r["parameters"]}}
    if result.problem == "static":
        s.update(rms_error_mm=r["rms_error_mm"], stiffness_N_per_mm=r["stiffness_N_per_mm"])
    elif result.problem == "modes":
        s.update(target=r["target"], thesis_peaks_Hz=r["thesis_peaks_Hz"], features_at_fit=r["features_at_fit"],
                 axle_fixed_modes_Hz=r["fitted"]["axle_fixed"], spectrum_peaks_Hz=r["fitted"]["spectrum_peaks"],
                 start_spectrum_peaks_Hz=r["start"]["spectrum_peaks"],
                 static_stiffness_N_per_mm=r["static_stiffness_N_per_mm"],
                 se_relative={row["name"]: row["se_relative"] for row in r["parameters"]})
    elif result.problem == "tir":
        s.update({k: r[k] for k in ("loads_N", "vertical_stiffness_N_per_m", "slip_stiffness_N",
                                    "cornering_stiffness_N_per_rad", "relaxation_length_m")},
                 tir=str(paths["tir"]) if "tir" in paths else None, fmu_check=r.get("fmu_check"))
    else:
        s.update(noise=r["noise"], rms_N=r["rms_N"], recovered_within_noise=r["recovered_within_noise"],
                 identifiable=r["identifiable"], recovered=r["recovered"], not_identifiable=r["not_identifiable"],
                 identifiable_combinations=[{k: d[k] for k in ("se_relative", "error", "loadings")}
                                            for d in (r.get("fisher_directions") or []) if d["identifiable"]])
    return jsonable(s)
