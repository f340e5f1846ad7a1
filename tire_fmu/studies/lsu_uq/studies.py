"""The Ch. 7 studies of the stochastic LSU, each a set of sweeps run through one executor, and the runner of
scenario kind ``lsu_uq``.

Studies: ``table7.3`` (all designs of Table 7.3 and the Monte Carlo reference; Figs. 7.5-7.7),
``individual`` (Fig. 7.8: only F_z random, only the RRoc source random -- RRoc1H follows its source),
``levels`` (Fig. 7.11: every input range shrunk to 90 .. 60 % about its mean with the shapes kept,
:func:`~.problem.beta_input`) and ``sweep`` (the single sweep of the ``[uq]`` table).  Runs are resumable:
every study's points are stored as they finish (:mod:`.sweep`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ... import uq
from ...scenarios.output import jsonable, write_json, write_rows
from .plots import plot_pdfs, plot_table73
from .problem import MEASUREMENT, MONTE_CARLO, SCHEMA, LsuUqProblem, build_problem, sweep_method, validated
from .summary import format_summary, pcm_indep_vs_mcs, public, summarise, table73_rows
from .sweep import curve_path, fmu_path, plan_sweep, prepare_curve, run_plans, run_sweep, sweep_defaults

__all__ = ["SCHEMA", "STUDIES", "run", "run_studies", "summary_lines", "table73_designs"]

#: Designs of the Table 7.3 study (``[study.table73]`` overrides; keys are method names): points of each.
TABLE_7_3_DESIGNS = {"pcm-indep": [21], "lhs": [21, 42, 84], "random": [21, 42, 84, 126], MONTE_CARLO: 2100}


def study_table(spec: dict, name: str) -> dict:
    """The ``[study.<name>]`` table of a scenario, validated (defaults filled in)."""
    return dict(validated(spec)["study"][name])


#: N + 1 of the thesis's expansion (2 germs, order 5): Table 7.3's designs are multiples of it (Sec. 7.4.2).
THESIS_TERMS = 21


def table73_designs(spec: dict, n_terms: int = THESIS_TERMS) -> list[tuple[str, int]]:
    """(method, points) of the Table 7.3 study (``[study.table73]``; default: the thesis's designs).

    Sec. 7.4.2 sizes the designs "in terms of integer multiples of N" (21 = N + 1 for the thesis's 2 germs);
    an expansion with another ``n_terms`` (the copula's 3 germs: 56) gets the same multiples, rounded up.
    """
    points = dict(TABLE_7_3_DESIGNS)
    points.update({sweep_method(k): v for k, v in study_table(spec, "table73").items()})
    scale = n_terms / THESIS_TERMS
    designs = [(m, int(n) if n_terms == THESIS_TERMS else int(np.ceil(int(n) * scale - 1e-9)))
               for m, ns in points.items() if m != MONTE_CARLO for n in ns]
    return designs + [(MONTE_CARLO, int(points[MONTE_CARLO]))]


@dataclass
class StudyContext:
    """What every study of one scenario shares: the base problem, output folder, order, seed, deflection
    curve, FMU build, surrogate samples, the backend asked for and the executor's settings."""

    spec: dict
    base: LsuUqProblem
    out_dir: Path
    order: int
    seed: int
    curve: dict | None
    fmu: str | None
    n_samples: int
    backend: str | None = None
    executor: dict = field(default_factory=dict)

    def plan(self, problem: LsuUqProblem, method: str = "pcm-indep", points: int | None = None,
             seed: int | None = None):
        """A sweep of ``problem`` at the shared order, curve and FMU."""
        return plan_sweep(problem, self.out_dir, method, self.order, points, seed, self.curve, self.fmu)

    def run(self, plans: list, desc: str) -> tuple[list[dict], list]:
        """Run the plans through one executor; their summaries (with the run figures) and reports."""
        reps = run_plans(plans, desc=desc, **self.executor)
        sums = []
        for plan, rep in zip(plans, reps):
            s = summarise(plan, rep.records, self.n_samples)
            s.update(model_runs=rep.n_run, points_resumed=rep.n_resumed, results_file=rep.results_file,
                     label=plan.label)
            sums.append(s)
        return sums, reps


def _table73(ctx: StudyContext) -> dict:
    designs = table73_designs(ctx.spec, uq.n_terms(ctx.base.joint.n_dim, ctx.order))
    plans = [ctx.plan(ctx.base, m, n, ctx.seed) for m, n in designs]
    sums, reps = ctx.run(plans, "Table 7.3")
    rows = table73_rows(sums, MEASUREMENT)
    write_rows(ctx.out_dir / "table7_3.csv", rows, fieldnames=list(rows[1]))
    mc = next(s for s in sums if s["method"] == MONTE_CARLO)
    figures = plot_table73(ctx.out_dir, sums, mc, ctx.base)
    return {"rows": rows, "pcm_indep_vs_mcs": pcm_indep_vs_mcs(sums), "designs": [public(s) for s in sums],
            "model_runs": sum(r.n_run for r in reps), "points_resumed": sum(r.n_resumed for r in reps),
            "worker_restarts": sum(r.worker_restarts for r in reps), "figures": figures, "table": "table7_3.csv",
            "files": _files(ctx, reps, ["table7_3.csv", *figures])}


def _files(ctx: StudyContext, reps, names: list[str]) -> dict[str, str]:
    """The files a study wrote: its tables and figures (``names`` in the output folder) and results files."""
    out = {Path(n).stem: str(ctx.out_dir / n) for n in names}
    out.update({f"points_{i + 1}": str(r.results_file) for i, r in enumerate(reps) if r.n_run})
    return out


def _individual(ctx: StudyContext) -> dict:
    cases = [tuple(c) for c in study_table(ctx.spec, "individual").get("cases", [["Fz"], ["RRoc"]])]
    cases = [ctx.base.random] + [c for c in cases if c != tuple(ctx.base.random)]
    plans = [ctx.plan(build_problem(ctx.spec, random=c, backend=ctx.base.backend)) for c in cases]
    sums, reps = ctx.run(plans, "Fig. 7.8")
    plot_pdfs(ctx.out_dir / "fig7_8_individual.png", [("+".join(c) + " random", s) for c, s in zip(cases, sums)],
              "Individual impact of each parameter (cf. Fig. 7.8), PCM-Indep")
    return {"cases": [{"random": list(c), **{k: v for k, v in public(s).items()
                                            if k.endswith("_N") or k in ("points", "sobol_first")}}
                      for c, s in zip(cases, sums)],
            "model_runs": sum(r.n_run for r in reps), "figures": ["fig7_8_individual.png"],
            "files": _files(ctx, reps, ["fig7_8_individual.png"])}


def _levels(ctx: StudyContext) -> dict:
    values = [float(v) for v in study_table(ctx.spec, "levels").get("values", [1.0, 0.9, 0.8, 0.7, 0.6])]
    if 1.0 not in values:
        values = [1.0] + values
    plans = [ctx.plan(build_problem(ctx.spec, level=lv, backend=ctx.base.backend)) for lv in values]
    sums, reps = ctx.run(plans, "Fig. 7.11")
    plot_pdfs(ctx.out_dir / "fig7_11_levels.png", [(f"{lv:.0%} of the range", s) for lv, s in zip(values, sums)],
              "Variance levels of the inputs (cf. Fig. 7.11), PCM-Indep", levels=(values, sums))
    return {"levels": [{"level": lv, **{k: v for k, v in public(s).items() if k.endswith("_N")},
                        "rroc1h_clipped_to_zero": s["rroc1h_clipped_to_zero"]} for lv, s in zip(values, sums)],
            "model_runs": sum(r.n_run for r in reps), "figures": ["fig7_11_levels.png"],
            "files": _files(ctx, reps, ["fig7_11_levels.png"])}


def _sweep(ctx: StudyContext) -> dict:
    return run_sweep(ctx.spec, ctx.out_dir, backend=ctx.backend, **ctx.executor)


#: The studies by name.
STUDIES = {"sweep": _sweep, "table7.3": _table73, "individual": _individual, "levels": _levels}


def run_studies(spec: dict, out_dir: str | Path, studies: Sequence[str], *, backend: str | None = None,
                workers: int | None = None, scheduler=None, progress: bool = True) -> dict:
    """Run the Ch. 7 studies (resumable; all points of a study through one executor).

    Args:
        spec: scenario dict (kind ``lsu_uq``).
        out_dir: output folder (results files, CSV/JSON tables, PNG figures).
        studies: any of ``"table7.3"``, ``"individual"``, ``"levels"``, ``"sweep"`` (the single ``[uq]`` sweep).
        backend, workers, scheduler, progress: as for :func:`~.sweep.run_sweep`.

    Returns:
        ``{"studies": {name: summary}, "wall_s"}``.
    """
    t0 = time.perf_counter()
    spec = validated(spec)
    unknown = [s for s in studies if s not in STUDIES]
    if unknown:
        raise ValueError(f"unknown study {unknown[0]!r}: table7.3, individual, levels or sweep")
    out_dir = Path(out_dir)
    _, order, _, seed = sweep_defaults(spec, None, None, None, None)
    base = build_problem(spec, backend=backend)
    out_dir.mkdir(parents=True, exist_ok=True)       # after the checks: a refused study leaves no empty folder
    fmu = fmu_path(base)
    cp = curve_path(base, out_dir, fmu)
    curve_cached = cp is not None and cp.is_file()
    ctx = StudyContext(spec, base, out_dir, order, seed, prepare_curve(base, out_dir, fmu), fmu,
                       int(spec.get("study", {}).get("surrogate_samples", 20000)), backend,
                       dict(workers=workers, scheduler=scheduler, progress=progress))
    result: dict = {"scenario": spec.get("name"), "studies": {}}
    for study in studies:
        ts = time.perf_counter()
        s = STUDIES[study](ctx)
        s["wall_s"] = time.perf_counter() - ts
        result["studies"][study] = s
    result["wall_s"] = time.perf_counter() - t0
    files = {}
    if cp is not None and not curve_cached:
        files["deflection_curve"] = str(cp)
    for name, s in result["studies"].items():
        for k, v in s.get("files", {}).items():
            if v not in files.values():
                files[f"{name}_{k}" if k in files else k] = v
    files["studies"] = str(out_dir / "studies.json")
    result["files"] = files
    write_json(out_dir / "studies.json", result)
    return result


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Scenario runner of kind ``lsu_uq`` (``tire-fmu run``): the studies of ``[study] run`` (default: the sweep).

    Args:
        spec: scenario dict.
        out_dir: output folder.
        name: scenario name.
        backend: ``fmu`` or ``python``.

    Returns:
        JSON-serialisable summary.
    """
    spec = validated(spec)
    res = run_studies(spec, Path(out_dir) / name, list(spec["study"]["run"]), backend=backend,
                      progress=spec["study"]["progress"])
    return jsonable({"backend": backend, **res})


def summary_lines(summary: dict) -> list[str]:
    """The human summary of a ``lsu_uq`` run (:func:`~.summary.format_summary`)."""
    return [f"{summary['scenario']} (lsu_uq, {summary['backend']} backend)"] + format_summary(summary)
