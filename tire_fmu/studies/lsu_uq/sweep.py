"""One sweep of the stochastic LSU: a design (Table 7.3) planned as executor tasks, run, and summarised.

Designs (Sec. 7.4.2, Table 7.3): random sampling, Latin hypercube, PCM-Indep (exactly N + 1 points) and
Monte Carlo on the model itself; PCE statistics are the coefficient moments (mean = x_0, variance = sum of
the squared other coefficients), percentiles and PDFs by sampling the surrogate; Monte Carlo statistics
are sample statistics (std with ddof = 1) (:mod:`.summary`).

PCM-Indep candidates and conditioning.  The germ mean of RRoc's Jacobi germ (alpha = 2.99, beta = 6.32) lies
0.012 (germ units) from a root of its 6th-order polynomial, so the library's candidate grid (roots plus
origin, :mod:`tire_fmu.uq.collocation`) yields near-duplicate collocation points and cond(A) = 4.7e4 for the
21-point design (LHS 84: 17).  With a fixed profile the RFV (a peak-to-peak, not smooth in the inputs) is still
reproduced (std +12 % against our Monte Carlo, +10.5 % in the thesis's Table 7.3), but any noise is amplified:
with ``profile = "per_point"`` the 21-point PCM-Indep expansion is useless (RFV std of thousands of N).
``pcm_include_origin = false`` uses the roots only (Eq. 5.141 as printed for odd p): cond(A) = 721 and RFV
within 0.3 % of the Monte Carlo mean and std.  The default keeps the library's reading.

Each sweep stores its points in ``points_<label>_<hash>.jsonl`` (the hash covers everything that determines a
point's result, :meth:`LsuUqProblem.key`): runs go through :func:`tire_fmu.simulation.executor.execute_groups`
(parallel, resumable, worker deaths retried).
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ... import uq
from ...scenarios.output import jsonable, write_json
from ...simulation.executor import ResultsFile, execute_groups
from .plots import plot_sweep
from .point_model import compute_deflection_curve
from .problem import MODELS, MONTE_CARLO, OUTPUTS, LsuUqProblem, build_problem, sweep_method, uq_table, validated
from .summary import inputs_summary, summarise


def content_hash(obj, n: int = 10) -> str:
    """Short SHA-256 of the JSON of ``obj`` (keys sorted): a file-name tag of what determines a result."""
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:n]


@dataclass
class SweepPlan:
    """One design of a sweep, ready to run: its tasks, results file and labels."""

    problem: LsuUqProblem
    method: str
    order: int
    points: int
    seed: int | None
    germ_points: np.ndarray
    tasks: list
    clipping: dict
    results_path: Path
    label: str


def sweep_defaults(spec: dict, method, order, points, seed) -> tuple[str, int, int | None, int]:
    """(method, order, points, seed) of a sweep: the arguments given, else the scenario's ``[uq]`` table."""
    u = uq_table(spec)
    method = sweep_method(method or u.get("method", "pcm-indep"))
    order = int(order if order is not None else u.get("order", 5))
    points = points if points is not None else u.get("points")
    seed = int(seed if seed is not None else u.get("seed", 2024))
    return method, order, (int(points) if points is not None else None), seed


def curve_path(problem: LsuUqProblem, out_dir: Path, fmu_path: str | None) -> Path | None:
    """The cache file of the problem's deflection curve in ``out_dir`` (None: the problem needs no curve)."""
    if problem.height != "curve" or problem.model != MODELS["lsu"]:
        return None
    key = content_hash({"settings": problem.settings, "speed": problem.run["speed"],
                        "free": problem.run["free_radius"], "curve": problem.curve_spec(), "backend": problem.backend,
                        "fmu": Path(fmu_path).parent.name if fmu_path else None})
    return Path(out_dir) / f"deflection_curve_{key}.json"


def prepare_curve(problem: LsuUqProblem, out_dir: Path, fmu_path: str | None) -> dict | None:
    """The problem's deflection curve, from the output folder's cache or computed (driver side)."""
    path = curve_path(problem, out_dir, fmu_path)
    if path is None:
        return None
    cs = problem.curve_spec()
    if path.is_file():
        return json.loads(path.read_text())
    curve = compute_deflection_curve(problem.settings, problem.run, cs["f_min_N"], cs["f_max_N"], cs["nodes"],
                                     problem.backend, fmu_path)
    write_json(path, curve, indent=None)
    return curve


def check_points(problem: LsuUqProblem, method: str, order: int, points: int | None) -> None:
    """Refuse a point count the design cannot have (PCM-Indep: exactly N + 1; lhs/random: >= N + 1)."""
    n_coef = uq.n_terms(problem.joint.n_dim, order)
    if method == "pcm-indep" and points is not None and points != n_coef:
        raise ValueError(f"PCM-Indep has exactly N + 1 = {n_coef} points at order {order} with "
                         f"{problem.joint.n_dim} germs; --points {points} given")
    if method in ("lhs", "random") and points is not None and points < n_coef:
        raise ValueError(f"{method} needs at least N + 1 = {n_coef} points at order {order}; --points {points} given")
    if method == MONTE_CARLO and not points:
        raise ValueError("a Monte Carlo sweep (--method mcs) needs --points")


def _label(problem: LsuUqProblem, method: str, order: int, n: int, seed: int | None) -> str:
    label = f"{method}_n{n}" + (f"_p{order}" if method != MONTE_CARLO else "") + (f"_s{seed}" if seed is not None else "")
    if method == "pcm-indep" and not problem.pcm_include_origin:
        label += "_no-origin"
    if problem.level != 1.0:
        label += f"_L{problem.level:g}"
    if tuple(problem.random) != problem.sources:
        label += "_only-" + "+".join(problem.random)
    if problem.dependence["model"] == "gaussian_copula":
        label += f"_copula{problem.dependence['rank_correlation']:g}"
    return label


def plan_sweep(problem: LsuUqProblem, out_dir: Path, method: str, order: int, points: int | None, seed: int | None,
               curve: dict | None, fmu_path: str | None) -> SweepPlan:
    """Design, tasks and results file of one sweep (nothing is run)."""
    check_points(problem, method, order, points)
    z = problem.design(method, order, points, seed)
    tasks, info = problem.tasks(z, curve, fmu_path)
    seed = seed if method in ("lhs", "random", MONTE_CARLO) else None
    design_key = {"method": method, "order": order if method != MONTE_CARLO else None, "n": int(z.shape[0]),
                  "seed": seed, "problem": problem.key()}
    label = _label(problem, method, order, int(z.shape[0]), seed)
    path = Path(out_dir) / f"points_{label}_{content_hash(design_key)}.jsonl"
    return SweepPlan(problem, method, order, int(z.shape[0]), seed, z, tasks, info, path, label)


def fmu_path(problem: LsuUqProblem) -> str | None:
    """The FMU build every point of the problem's sweeps runs (built once here, in the driver), or None."""
    if problem.backend != "fmu" or problem.model != MODELS["lsu"]:
        return None
    from ...simulation.fmu_cache import ensure_fmu

    return str(ensure_fmu())


def run_plans(plans: list[SweepPlan], *, workers=None, scheduler=None, progress=True, desc="sweep"):
    """Run several planned sweeps through one executor (one process pool / Dask client); returns reports."""
    groups = [(p.tasks, p.results_path) for p in plans]
    return execute_groups(groups, workers=workers, scheduler=scheduler, progress=progress, desc=desc)


def _sweep_summary(spec: dict, plan: SweepPlan, rep, s: dict, fmu: str | None, curve: dict | None) -> dict:
    problem = plan.problem
    return {"scenario": spec.get("name"), **s, "model_runs": rep.n_run, "points_resumed": rep.n_resumed,
            "worker_restarts": rep.worker_restarts, "retries": rep.retries, "executor": rep.executor,
            "backend": problem.backend, "model": problem.model, "seed": plan.seed, "level": problem.level,
            "random": list(problem.random), "profile": problem.profile, "profile_seed": problem.profile_seed,
            "amplitude_law": problem.amplitude_law, "dependence": problem.dependence, "height": problem.height,
            "results_file": rep.results_file,
            "fmu": Path(fmu).parent.name if fmu else None,
            "deflection_curve": ({k: curve[k] for k in ("f_min_N", "f_max_N", "nodes")} if curve else None),
            "inputs": inputs_summary(problem), "measurement": problem.measurement, "sweep_wall_s": rep.wall_s}


def run_sweep(spec: dict, out_dir: str | Path, *, method: str | None = None, order: int | None = None,
              points: int | None = None, seed: int | None = None, level: float | None = None,
              random: Sequence[str] | None = None, backend: str | None = None, workers: int | None = None,
              scheduler=None, progress: bool = True) -> dict:
    """Run one sweep of the stochastic LSU (resumable) and summarise it (``tire-fmu sweep``).

    Args:
        spec: scenario dict of kind ``lsu_uq`` (:func:`tire_fmu.scenarios.load_scenario`).
        out_dir: output folder (results file ``points_<label>_<hash>.jsonl``, deflection curve cache).
        method: a method of :data:`~.problem.SWEEP_METHODS` (default ``uq.method``).
        order: gPC order p (default ``uq.order``, 5).
        points: number of points (lhs/random/mcs).
        seed: seed of lhs/random/mcs designs (default ``uq.seed``).
        level: variance level (Fig. 7.11), default 1.
        random: random sources (Fig. 7.8), default F_z and RRoc.
        backend: ``fmu`` (default) or ``python``.
        workers: worker processes (default CPU count; 0 inline).
        scheduler: Dask scheduler address or Client.
        progress: progress bar.

    Returns:
        Summary: ``method, order, points, model_runs, points_resumed, RFV_mean_N, RFV_std_N, RFV1H_mean_N,
        RFV1H_std_N`` (+ percentiles, Sobol indices, LOO error, errors vs the measurement, the thesis's row
        of Table 7.3 when the design is one of it), ``wall_s``, ``results_file``, inputs and settings, the
        ``files`` written (results file, summary JSON, the figure of :func:`~.plots.plot_sweep`, the deflection
        curve's cache).
    """
    t0 = time.perf_counter()
    spec = validated(spec)
    out_dir = Path(out_dir)
    method, order, points, seed = sweep_defaults(spec, method, order, points, seed)
    problem = build_problem(spec, level=level, random=random, backend=backend)
    check_points(problem, method, order, points)
    out_dir.mkdir(parents=True, exist_ok=True)       # only now: a refused sweep leaves no empty folder behind
    fmu = fmu_path(problem)
    cp = curve_path(problem, out_dir, fmu)
    curve_cached = cp is not None and cp.is_file()
    curve = prepare_curve(problem, out_dir, fmu)
    plan = plan_sweep(problem, out_dir, method, order, points, seed, curve, fmu)
    rep = run_plans([plan], workers=workers, scheduler=scheduler, progress=progress, desc=plan.label)[0]
    s = summarise(plan, rep.records, int(spec.get("study", {}).get("surrogate_samples", 20000)))
    summary = _sweep_summary(spec, plan, rep, s, fmu, curve)
    figure = out_dir / f"sweep_{plan.label}.png"
    reference = monte_carlo_reference(out_dir, summary, exclude=plan.results_path)
    plot_sweep(figure, summary, problem.measurement, reference)
    summary["monte_carlo_reference"] = reference[0] if reference else None
    summary["wall_s"] = time.perf_counter() - t0
    summary_path = out_dir / f"summary_{plan.label}.json"
    files = {"points": str(plan.results_path)} if rep.n_run else {}     # resumed points: nothing appended
    files.update(summary=str(summary_path), png=str(figure))
    if cp is not None and not curve_cached:
        files["deflection_curve"] = str(cp)
    summary["files"] = files
    write_json(summary_path, summary)
    return {k: v for k, v in summary.items() if not k.startswith("_")}


#: Settings of a sweep summary that must agree for a Monte Carlo sweep to be the reference of another.
_SAME_PROBLEM = ("backend", "model", "level", "random", "profile", "profile_seed", "amplitude_law", "dependence",
                 "height", "inputs")


def monte_carlo_reference(out_dir: Path, summary: dict, exclude: Path | None = None) -> tuple[str, np.ndarray] | None:
    """A finished Monte Carlo sweep on the model of the same problem in ``out_dir`` (the largest), as
    (label, samples of RFV and RFV1H (n, 2)), or None.

    Args:
        out_dir: the sweeps' output folder (``summary_mcs_*.json`` and their results files).
        summary: the summary of the sweep to compare (its problem settings, :data:`_SAME_PROBLEM`).
        exclude: a results file not to use (the sweep's own).
    """
    best = None
    for path in sorted(Path(out_dir).glob(f"summary_{MONTE_CARLO}_*.json")):
        try:
            other = json.loads(path.read_text())
        except ValueError:
            continue
        if any(json.dumps(jsonable(other.get(k)), sort_keys=True) != json.dumps(jsonable(summary.get(k)), sort_keys=True)
               for k in _SAME_PROBLEM):
            continue
        results = Path(other.get("results_file") or "")
        if not results.is_file() or (exclude is not None and results.resolve() == Path(exclude).resolve()):
            continue
        records = ResultsFile(results).load()
        if best is None or len(records) > len(best[1]):
            best = (other.get("points"), records)
    if best is None or not best[1]:
        return None
    values = np.array([[r["outputs"][f"{o}_N"] for o in OUTPUTS] for r in best[1].values()], dtype=float)
    return f"Monte Carlo on the model ({len(values)} runs)", values
