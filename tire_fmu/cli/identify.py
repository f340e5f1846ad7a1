"""``tire-fmu identify static|uniformity|cleat|modes|tir``: parameter identification (thesis Sec. 3.3, 3.4, 4.1.2;
``tir``: a ring set fitted to an MF 6.1 / MF-Swift property file, ``tire_fmu/studies/identify/tir.py``)."""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
from pathlib import Path
from typing import Mapping

#: Default output folder of ``tire-fmu identify``.
DEFAULT_OUT = "results/identify"


def add_subcommands(subparsers) -> None:
    """Add ``identify`` to the main CLI's sub-parser group (sets ``func``; ``args.func(args)`` -> exit code)."""
    p = subparsers.add_parser(
        "identify", help="parameter identification: static (Table 3.2), uniformity (LSU, DE), cleat (LS), "
                         "modes (the thesis's 92 / 29 Hz cleat peaks)",
        description="Identify model parameters (thesis Sec. 3.3, 3.4, 4.1.2). static: least squares of the "
                    "flexible ring to the measured radial deflections of Table 3.2. uniformity / cleat: "
                    "recovery of known parameters from a synthetic noisy LSU / cleat trace. modes: least squares "
                    "of the rigid ring so that the cleat rig (axle held) shows the thesis's measured peaks, "
                    "92 Hz (Fz) and 29 Hz (Fx), keeping Table 3.2's static stiffness. tir FILE.tir: least "
                    "squares of the ring to an MF 6.1 / MF-Swift property file (vertical stiffness, C_Fkappa, "
                    "C_Falpha, relaxation lengths, belt mass, inertia and frequencies). Writes "
                    "<out>/identify_<problem>.toml (a parameter set; tir also .tir), .json (report) and .csv.")
    p.add_argument("problem", choices=("static", "uniformity", "cleat", "modes", "tir"))
    p.add_argument("file", nargs="?", default=None, metavar="FILE.tir",
                   help="tir: the MF 6.1 / MF-Swift property file to fit")
    p.add_argument("--base", default=None,
                   help="tir: set supplying what the file does not map (default thesis_205_55R16_identified)")
    p.add_argument("--no-fmu-check", action="store_true",
                   help="tir: skip the evaluation of the fitted set through the FMU")
    p.add_argument("--out", default=DEFAULT_OUT, help=f"output folder (default: {DEFAULT_OUT}/)")
    p.add_argument("--seed", type=int, default=0, help="seed of the synthetic noise and of DE (default 0)")
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1),
                   help="worker processes for model evaluations (default: min(2, CPUs); 0: in this process)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (evaluations on that cluster)")
    p.add_argument("--resume", action="store_true",
                   help="store every model evaluation in <out>/identify_<problem>_evaluations_<hash>.jsonl and "
                        "take those of an interrupted run with the same settings from it")
    p.add_argument("--backend", choices=("python", "fmu"), default="python",
                   help="model evaluations through the plain Python model (default) or the FMU")
    p.add_argument("--quick", action="store_true",
                   help="small budget (uniformity: popsize 3, 6 generations, 2 revolutions; "
                        "cleat: 0.2 s, 12 iterations)")
    p.add_argument("--popsize", type=int, default=None,
                   help="uniformity: DE population multiplier (default 4: 56 members for 14 parameters)")
    p.add_argument("--maxiter", type=int, default=None, help="uniformity: DE generations (default 16)")
    p.add_argument("--with-mass", action="store_true", help="cleat: also fit the rigid-ring mass m_b")
    p.add_argument("--target", choices=("spectrum", "modes"), default="spectrum",
                   help="modes: fit the cleat scenario's spectrum peaks (default; started from the modes fit) or "
                        "the linearised modes with the axle held")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print a one-line JSON summary as the last stdout line")
    p.set_defaults(func=cmd_identify)


def evaluations_file(args: argparse.Namespace) -> Path | None:
    """The resumable evaluations file of these settings (``--resume``), else None."""
    if not args.resume:
        return None
    keys = ("problem", "seed", "backend", "quick", "popsize", "maxiter", "with_mass", "target")
    digest = hashlib.sha256(json.dumps({k: getattr(args, k) for k in keys}, sort_keys=True).encode()).hexdigest()
    return Path(args.out) / f"identify_{args.problem}_evaluations_{digest[:10]}.jsonl"


def _identify(args: argparse.Namespace):
    from ..studies import identify

    common = dict(workers=args.workers, scheduler=args.scheduler, backend=args.backend,
                  progress=not args.no_progress, evaluations_file=evaluations_file(args))
    if args.problem == "static":
        return identify.identify_static(**common)
    if args.problem == "tir":
        from ..parameters import DEFAULT_SET
        from ..studies.identify.tir import fit_tir

        if args.file is None:
            raise ValueError("tire-fmu identify tir needs the property file: tire-fmu identify tir FILE.tir")
        return fit_tir(args.file, base=args.base or DEFAULT_SET, fmu_check=not args.no_fmu_check)
    if args.problem == "modes":
        common.pop("backend")                 # the linearised modes and the peaks' search run in Python
        return identify.identify_modes(target=args.target, **common)
    if args.problem == "uniformity":
        kw = dict(popsize=3, maxiter=6, revolutions=2) if args.quick else {}
        kw.update({k: getattr(args, k) for k in ("popsize", "maxiter") if getattr(args, k)})
        return identify.identify_uniformity(seed=args.seed, **common, **kw)
    kw = dict(duration=0.2, max_iterations=12) if args.quick else {}
    names = identify.CLEAT_NAMES + (("m_b",) if args.with_mass else ())
    return identify.identify_cleat(names=names, seed=args.seed, **common, **kw)


def cmd_identify(args: argparse.Namespace) -> int:
    """Run ``tire-fmu identify <problem>``; returns the exit code."""
    from ..studies.identify import summary, write_result

    if args.backend == "fmu" or (args.problem == "tir" and not args.no_fmu_check):
        from ..simulation.fmu_cache import ensure_fmu

        ensure_fmu()      # build once here, not concurrently in the workers
    if args.problem != "tir" and args.file is not None:
        raise ValueError(f"tire-fmu identify {args.problem} takes no file (got {args.file!r})")
    result = _identify(args)
    paths = write_result(result, args.out)
    if result.problem == "tir":
        from ..parameters.tir import write_tir

        paths["tir"] = write_tir(result.params, paths["toml"].with_suffix(".tir"),
                                 description=result.report["description"])
    if args.json:
        sys.stdout.flush()
        print(json.dumps(summary(result, paths), separators=(",", ":")))
    else:
        for line in format_result(result, paths):
            print(line)
    return 0


def _status(row: Mapping) -> str:
    if row["recovered"]:
        return "recovered"
    return "identifiable" if row["identifiable"] else "not identifiable"


def _static_lines(r: dict) -> list[str]:
    lines = [f"static fit of {', '.join(r['fitted_names'])} to Table 3.2 (measured)",
             f"  {'param':9s} {'Table 3.3':>12s} {'fitted':>12s}"]
    for row in r["flexible_ring_vs_table_3_3"]:
        mark = "*" if row["was_fitted"] else " "
        lines.append(f" {mark}{row['name']:9s} {row['table_3_3']:12.5g} {row['fitted']:12.5g} {row['unit']}")
    e, k = r["rms_error_mm"], r["stiffness_N_per_mm"]
    lines.append(f"  RMS deflection error vs measured: fitted {e['fitted_vs_measured']:.3f} mm, Table 3.3 "
                 f"{e['table_3_3_vs_measured']:.3f} mm (thesis simulated {e['thesis_simulated_vs_measured']:.3f} mm)")
    lines.append("  stiffness [N/mm] measured " + " / ".join(f"{v:.2f}" for v in k["measured"])
                 + ", fitted " + " / ".join(f"{v:.2f}" for v in k["fitted"]))
    alt = r.get("alternative_with_zero_offset")
    if alt:
        vals = ", ".join(f"{n} = {v:.4g}" for n, v in alt["fitted"].items())
        lines.append(f"  with a rig zero offset as third unknown: offset {alt['zero_offset_mm']:.2f} mm, {vals}, "
                     f"RMS {alt['rms_error_mm']:.3f} mm")
    return lines


def _columns(header, rows, right) -> list[str]:
    """Aligned text columns of pre-formatted cells (``right[j]``: right-align column j), indented two spaces."""
    widths = [max([len(h)] + [len(r[j]) for r in rows]) for j, h in enumerate(header)]

    def line(cells):
        return ("  " + "  ".join(c.rjust(w) if r else c.ljust(w) for c, w, r in zip(cells, widths, right))).rstrip()

    return [line(header), "  " + "  ".join("-" * w for w in widths)] + [line(r) for r in rows]


def _percent(x: float) -> str:
    """A relative 1-sigma or error [%]; above 1000 % it says only that (the figure carries no information)."""
    return f"{100 * x:.3g}" if abs(x) < 10 else ">1000"


def _channels(r: dict) -> dict[str, dict]:
    """The trace RMS figures by channel: the cleat report has one table per channel, the LSU one the Fz figures."""
    rms = r["rms_N"]
    return rms if all(isinstance(v, Mapping) for v in rms.values()) else {"Fz": rms}


def _recovery_lines(problem: str, r: dict) -> list[str]:
    """A recovery (uniformity, cleat) as tables: the traces' RMS differences, the verdicts, the parameters and
    the combinations the trace determines.

    The report's two verdicts answer different questions and are printed as such: *trace recovered within the
    noise* compares the recovered model's trace with the clean one; *identifiable* is a parameter's own Fisher
    1-sigma (all fitted parameters free) below 10 %.  At 60 rpm the LSU trace fixes only a few combinations of
    its 14 parameters, so the trace can be reproduced to within the noise while no parameter is determined
    alone: both are true, and the line says so instead of "recovered within noise: True" above 14 rows of
    "not identifiable".  (The cause of the rows' uniform ">1000 %" was separate, fixed in
    :func:`tire_fmu.studies.identify.fisher.log_covariance`: the normal matrix lost the weakest directions to
    rounding; the 1-sigma now shown is the covariance's own.)
    """
    channels = _channels(r)
    noise = r["noise"]
    sigma_text = ", ".join(f"{ch} {v['noise_sigma']:.4g} N" for ch, v in channels.items())
    lines = [r.get("description") or f"{problem} recovery",
             f"  noise: white Gaussian, sigma {sigma_text} ({100 * noise['fraction']:g} % of the RMS of the clean "
             "force variation)", ""]
    figures = (("start vs clean", "start_vs_clean"), ("recovered vs clean", "recovered_vs_clean"),
               ("recovered vs measured", "recovered_vs_measured"), ("noise sigma", "noise_sigma"))
    lines += _columns(["trace RMS difference"] + [f"{ch} [N]" for ch in channels],
                      [[label] + [f"{v[key]:.4g}" for v in channels.values()] for label, key in figures],
                      [False] + [True] * len(channels))
    rows = r["parameters"]
    n_id, n_rec = sum(row["identifiable"] for row in rows), sum(row["recovered"] for row in rows)
    combos = [d for d in (r.get("fisher_directions") or []) if d["identifiable"]]
    within = "yes" if r["recovered_within_noise"] else "no"
    lines += ["", f"  trace recovered within the noise (RMS recovered vs clean below the noise sigma"
                  f"{' in every channel' if len(channels) > 1 else ''}): {within}",
              f"  parameters identifiable alone (Fisher 1-sigma < 10 %): {n_id} of {len(rows)}; recovered "
              f"(identifiable and within 3 sigma + 1 % of the truth): {n_rec} of {len(rows)}"
              + (f"; the trace determines {len(combos)} combination{'s' if len(combos) != 1 else ''} of them "
                 "(below)" if combos else ""), ""]
    table = [[row["name"], row["unit"], f"{row['start']:.4g}", f"{row['truth']:.4g}", f"{row['fitted']:.4g}",
              f"{100 * row['error_relative']:+.3g}", _percent(row["se_relative"]),
              _percent(row["se_conditional"]) if row.get("se_conditional") is not None else "-", _status(row)]
             for row in rows]
    lines += _columns(["param", "unit", "start", "truth", "fitted", "error [%]", "1-sigma [%]", "alone [%]",
                       "status"], table, [False, False, True, True, True, True, True, True, False])
    lines.append("  (1-sigma: all fitted parameters free; alone: the others known)")
    if combos:
        lines.append("")
        crow = [[f"{100 * d['se_relative']:.2g}", f"{100 * d['error']:+.2g}",
                 f"{d['error_in_se']:+.2f}" if d.get("error_in_se") is not None else "-",
                 " ".join(f"{v:+.2f} ln {k}" for k, v in d["loadings"].items())] for d in combos]
        lines += _columns(["1-sigma [%]", "error [%]", "error [sigma]", "identifiable combination (unit vector)"],
                          crow, [True, True, True, False])
    return lines + [""]


def _modes_lines(r: dict) -> list[str]:
    t, a, b = r["thesis_peaks_Hz"], r["start"], r["fitted"]
    lines = [f"cleat-peak fit of {', '.join(r['fitted_names'])} ({r['scenario']}, axle held, target {r['target']})",
             f"  {'':28s} {'thesis':>8s} {'start':>8s} {'fitted':>8s}"]
    rows = [("Fz spectrum peak [Hz]", t["vertical"], a["spectrum_peaks"]["vertical_Hz"],
             b["spectrum_peaks"]["vertical_Hz"]),
            ("Fx spectrum peak [Hz]", t["longitudinal"], a["spectrum_peaks"]["longitudinal_Hz"],
             b["spectrum_peaks"]["longitudinal_Hz"]),
            ("vertical mode, axle held [Hz]", math.nan, a["axle_fixed"]["vertical_Hz"], b["axle_fixed"]["vertical_Hz"]),
            ("rotation mode, axle held [Hz]", math.nan, a["axle_fixed"]["longitudinal_Hz"],
             b["axle_fixed"]["longitudinal_Hz"])]
    lines += [f"  {name:28s} {th:8.2f} {x:8.2f} {y:8.2f}".replace("     nan", "       -") for name, th, x, y in rows]
    k = r["static_stiffness_N_per_mm"]
    lines.append("  static stiffness [N/mm] start " + " / ".join(f"{v:.2f}" for v in k["start"]) + ", fitted "
                 + " / ".join(f"{v:.2f}" for v in k["fitted"]) + " (Table 3.2 measured "
                 + " / ".join(f"{v:.2f}" for v in k["table_3_2_measured"]) + ")")
    for row in r["parameters"]:
        lines.append(f"  {row['name']:9s} {row['start']:11.4g} -> {row['fitted']:11.4g} {row['unit']:6s} "
                     f"(1-sigma {100 * row['se_relative']:.1f} % for a 1 Hz reading of the peaks)")
    return lines


def _tir_lines(result) -> list[str]:
    """The identification table of ``identify tir``: quantity, load, file value, ring value, relative error."""
    r = result.report
    fit = r["fit"]
    lines = [r["description"], f"  free: {', '.join(fit['free'])}; RMS relative residual "
             f"{fit['rms_relative_residual']:.3f} ({fit['nfev']} evaluations)", ""]
    rows = [[row["quantity"], f"{row['load_N']:g}" if row["load_N"] != "" else "", f"{row['file']:.5g}",
             f"{row['ring']:.5g}", f"{100 * row['relative_error']:+.1f}"] for row in result.table]
    lines += _columns(["quantity", "load [N]", "file", "ring", "error [%]"], rows, [False, True, True, True, True])
    chk = r.get("fmu_check")
    if chk:
        c, k = chk["cornering_stiffness_N_per_rad"], chk["vertical_stiffness_N_per_m"]
        lines.append(f"  through the FMU at {chk['load_N']:g} N: C_Falpha {c['fmu']:.6g} (Python {c['python']:.6g}), "
                     f"vertical stiffness {k['fmu']:.6g} (Python {k['python']:.6g}) N/m")
    return lines


def format_result(result, paths: Mapping[str, Path]) -> list[str]:
    """Human-readable lines of an identification result and the files written."""
    r = result.report
    if result.problem == "static":
        lines = _static_lines(r)
    elif result.problem == "tir":
        lines = _tir_lines(result)
    elif result.problem == "modes":
        lines = _modes_lines(r)
    else:
        lines = _recovery_lines(result.problem, r)
    return lines + [f"  wall {r['wall_s']:.1f} s; wrote " + ", ".join(str(p) for p in paths.values())]
