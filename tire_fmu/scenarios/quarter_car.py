"""Quarter car over a cleat (``scenarios/quarter_car_cleat.toml``, kind ``quarter_car``): the tire FMU
co-simulated with the QuarterCar FMU by :mod:`tire_fmu.simulation.cosim`; writes CSV, PNG and a JSON summary
with its checks (before the cleat ``Fz = (m_s + m_u) g`` within 1 %, after it the motion decays)."""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path
from typing import Mapping

import numpy as np

from ..simulation.cosim import COUPLINGS, QC_SIGNALS, TIRE_SIGNALS, cosimulate
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, round_sig, save_png, table_lines
from .schema import ScenarioError

SCHEMA = sc.scenario("quarter car over a cleat: the tire FMU co-simulated with the QuarterCar FMU", {
    "parameter_set": keys.parameter_set(),
    "vehicle": keys.quarter_car(),
    "tire": sc.table("TireRing FMU parameters (FMU variable names; road_profile is set from [cleat])",
                     keys.model_settings(exclude=("road_profile",))),
    "road": sc.table("the road", {"speed_kmh": sc.number("vehicle speed", "km/h", 40.0, gt=0.0, le=360.0)}),
    "cleat": sc.table("the rectangular cleat on the road", {
        "height_m": sc.number("cleat height", "m", 0.02, gt=0.0, le=0.1),
        "width_m": sc.number("cleat width", "m", 0.05, gt=0.0, le=1.0),
        "arrival_s": sc.number("time at which the leading edge is below the axle", "s", 0.5, ge=0.0),
        "position_m": sc.number("leading edge position (default: speed x arrival_s)", "m", ge=0.0),
    }),
    "simulation": sc.table("co-simulation settings", {
        "duration_s": sc.number("simulated time", "s", 3.5, gt=0.0, le=1000.0),
        "communication_step_s": sc.number("communication step", "s", 1e-3, gt=0.0, le=0.1),
        "coupling": sc.string("coupling scheme", "jacobi", choices=tuple(COUPLINGS)),
    }),
    "checks": sc.table("the scenario's checks", {
        "static_tolerance": sc.number("allowed |Fz / ((m_s + m_u) g) - 1| before the cleat", "", 0.01,
                                      gt=0.0, le=1.0),
        "decay_window_s": sc.number("final window in which the motion must have decayed", "s", 1.0, gt=0.0),
        "decay_ratio": sc.number("allowed ratio of the final window's peaks to the post-cleat peaks", "", 0.1,
                                 gt=0.0, le=1.0),
    }),
})


def _cleat_profile(cleat: Mapping, speed: float) -> tuple[str, float]:
    position = float(cleat.get("position_m", speed * cleat["arrival_s"]))
    spec = (f"rectangular_cleat:height={cleat['height_m']!r},width={cleat['width_m']!r},"
            f"position={position!r}")
    return spec, position


def scenario_settings(spec: Mapping) -> dict:
    """Resolve a quarter-car scenario spec (see :data:`SCHEMA`, ``scenarios/quarter_car_cleat.toml``) into run
    settings."""
    spec = sc.validate(spec, SCHEMA)
    vehicle = dict(spec["vehicle"])
    speed = spec["road"]["speed_kmh"] / 3.6
    sim = spec["simulation"]
    tire = dict(spec["tire"])
    tire.setdefault("parameter_set", spec["parameter_set"])
    profile, position = _cleat_profile(spec["cleat"], speed)
    tire["road_profile"] = profile
    checks = spec["checks"]
    if checks["decay_window_s"] >= sim["duration_s"]:
        raise ScenarioError(f"[checks] decay_window_s = {checks['decay_window_s']:g} s must be shorter than "
                            f"[simulation] duration_s = {sim['duration_s']:g} s")
    return {
        "tire": tire, "vehicle": vehicle, "speed": speed, "speed_kmh": spec["road"]["speed_kmh"],
        "cleat_position": position, "cleat": dict(spec["cleat"]),
        "duration": sim["duration_s"], "dt": sim["communication_step_s"], "coupling": sim["coupling"],
        "static_tolerance": checks["static_tolerance"], "decay_window": checks["decay_window_s"],
        "decay_ratio": checks["decay_ratio"],
    }


def evaluate(rec: Mapping[str, np.ndarray], settings: Mapping) -> dict:
    """The scenario checks: static load before the cleat, decay after it."""
    from ..parameters import DEFAULT_SET, PARAMETER_SPECS, load_parameter_set

    t = rec["time"]
    load = float(rec["static_load"])
    tire = settings["tire"]
    params = load_parameter_set(tire.get("parameter_set") or DEFAULT_SET,
                                **{k: v for k, v in tire.items() if k in PARAMETER_SPECS})
    speed = settings["speed"]
    # The tire's leading edge can touch a cleat of height h at sqrt(R0^2 - (R0 - h)^2) ahead of the axle
    # (undeformed tire, a safe upper bound); before that the road is flat.
    r0, h = params.R + params.h0, float(settings["cleat"].get("height_m", 0.02))
    reach = math.sqrt(max(r0 ** 2 - (float(rec["axle_z0"]) - h) ** 2, 0.0)) + 0.01
    t_contact = (settings["cleat_position"] - reach) / speed
    before = t < t_contact
    fz_err = float(np.max(np.abs(rec["Fz"][before] / load - 1.0))) if before.any() else math.inf
    after = t >= t_contact
    tail = t >= t[-1] - settings["decay_window"]
    acc_peak = float(np.max(np.abs(rec["body_acc"][after]))) if after.any() else 0.0
    acc_tail = float(np.max(np.abs(rec["body_acc"][tail])))
    dfz = np.abs(rec["Fz"] - load)
    fz_peak = float(np.max(dfz[after])) if after.any() else 0.0
    fz_tail = float(np.max(dfz[tail]))
    ratio = settings["decay_ratio"]
    static_ok = bool(fz_err <= settings["static_tolerance"])
    decay_ok = bool(acc_peak > 0 and acc_tail <= ratio * acc_peak and fz_tail <= ratio * fz_peak)
    return {
        "static_load_N": load,
        "axle_z0_m": float(rec["axle_z0"]),
        "cleat_contact_time_s": t_contact,
        "Fz_before_cleat_max_rel_error": fz_err,
        "static_ok": static_ok,
        "Fz_max_N": float(np.max(rec["Fz"])),
        "Fz_min_N": float(np.min(rec["Fz"])),
        "body_acc_peak_m_s2": acc_peak,
        "body_acc_tail_peak_m_s2": acc_tail,
        "Fz_dev_peak_N": fz_peak,
        "Fz_dev_tail_peak_N": fz_tail,
        "decay_window_s": settings["decay_window"],
        "decay_ok": decay_ok,
        "checks_passed": static_ok and decay_ok,
    }


def _write_csv(path: Path, rec: Mapping[str, np.ndarray]) -> None:
    cols = ["time"] + list(QC_SIGNALS) + list(TIRE_SIGNALS)
    units = {"time": "s", "axle_z": "m", "axle_vz": "m/s", "body_z": "m", "body_vz": "m/s", "body_acc": "m/s2",
             "suspension_force": "N", "Fz": "N", "Fx": "N", "My": "N.m", "omega": "rad/s", "contact_length": "m",
             "loaded_radius": "m"}
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{c} [{units[c]}]" for c in cols])
        for row in zip(*(rec[c] for c in cols)):
            w.writerow([f"{v:.10g}" for v in row])


#: The event window of the plot: from this long before the cleat reaches the tire to this long after it [s].
EVENT_WINDOW = (0.15, 0.85)


def _plot(path: Path, rec: Mapping[str, np.ndarray], summary: Mapping, title: str) -> None:
    """Left: the event (the cleat's passage, zoomed); right: the whole run with the decay-check window."""
    plt = pyplot()
    t = rec["time"]
    z0 = summary["axle_z0_m"]
    signals = [
        ("body acc. [m/s2]", [(rec["body_acc"], "body", None)]),
        ("Fz [N]", [(rec["Fz"], "tire Fz", None)]),
        ("height - static [mm]", [((rec["axle_z"] - z0) * 1e3, "axle", None),
                                  ((rec["body_z"] - rec["body_z"][0]) * 1e3, "body", None)]),
    ]
    fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex="col", gridspec_kw={"width_ratios": [2.2, 1]})
    tc = summary["cleat_contact_time_s"]
    window = (max(float(t[0]), tc - EVENT_WINDOW[0]), min(float(t[-1]), tc + EVENT_WINDOW[1]))
    decay0 = float(t[-1]) - summary["decay_window_s"]
    for i, (ylabel, curves) in enumerate(signals):
        for j, ax in enumerate(axes[i]):
            for y, label, _ in curves:
                ax.plot(t, y, lw=0.9, label=label)
            if ylabel.startswith("Fz"):
                ax.axhline(summary["static_load_N"], color="k", ls="--", lw=0.7, label="(m_s + m_u) g")
            ax.axvline(tc, color="r", lw=0.8, ls=":", label=f"cleat reaches the tire ({tc:.3f} s)")
            if j == 1:
                ax.axvspan(decay0, float(t[-1]), color="0.9", zorder=0, label="decay-check window")
            ax.grid(alpha=0.3)
        axes[i, 0].set_ylabel(ylabel)
        axes[i, 0].set_xlim(*window)
        axes[i, 0].legend(loc="upper right", fontsize=8)
    axes[0, 1].legend(loc="upper right", fontsize=8)
    axes[0, 0].set_title(f"the event: {window[0]:.2f}-{window[1]:.2f} s")
    axes[0, 1].set_title(f"the whole run, 0-{float(t[-1]):.2f} s")
    axes[2, 0].set_xlabel("time [s]")
    axes[2, 1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    save_png(fig, path)


def run_quarter_car(spec: dict, out_dir, name, backend: str = "fmu") -> dict:
    """Run a quarter-car cleat scenario and write ``<name>.csv`` and ``<name>.png`` to ``out_dir``.

    Args:
        spec: the scenario (TOML tables ``vehicle``, ``tire``, ``road``, ``cleat``, ``simulation``,
            ``checks``; see :data:`SCHEMA` and ``scenarios/quarter_car_cleat.toml``).
        out_dir: output folder (created).
        name: file stem of the outputs.
        backend: "fmu" (default) or "python".

    Returns:
        JSON-serialisable summary: settings, static load check, peaks, decay check, ``files``, and the wall
        times [s] (the definitions of :mod:`tire_fmu.simulation.runner`, "Timing"): ``instantiate_s`` (both
        components), ``initialise_s`` (the axle-height search on the tire's initial unknowns and both
        initialisations), ``stepping_s`` (the co-simulation's stepping loop: both components' steps and the
        exchange), ``real_time_factor`` = ``stepping_s`` / ``duration_s`` and ``wall_s`` (this whole call).
    """
    settings = scenario_settings(spec)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rec = cosimulate(settings["tire"], settings["vehicle"], settings["speed"], settings["duration"],
                     settings["dt"], coupling=settings["coupling"], backend=backend)
    wall = time.perf_counter() - t0
    summary = evaluate(rec, settings)
    veh = settings["vehicle"]
    csv_path, png_path = out / f"{name}.csv", out / f"{name}.png"
    summary = {
        "backend": backend, "coupling": settings["coupling"], "communication_step_s": settings["dt"],
        "duration_s": settings["duration"], "speed_kmh": settings["speed_kmh"],
        "vehicle": veh, "tire": settings["tire"], "cleat_position_m": round_sig(settings["cleat_position"]),
        **summary,
        "wall_s": wall, "instantiate_s": float(rec["instantiate_s"]), "initialise_s": float(rec["initialise_s"]),
        "stepping_s": float(rec["stepping_wall_s"]),
        "real_time_factor": float(rec["stepping_wall_s"]) / settings["duration"],
    }
    _write_csv(csv_path, rec)
    _plot(png_path, rec, summary,
          f"{name}: quarter car (m_s {veh['m_s']:g} kg, m_u {veh['m_u']:g} kg) over a "
          f"{settings['cleat']['height_m'] * 1e3:g} x {settings['cleat']['width_m'] * 1e3:g} mm "
          f"cleat at {settings['speed_kmh']:g} km/h ({settings['coupling']}, {backend})")
    summary["files"] = files_written(csv_path, png_path)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary of a quarter-car run: the two checks and the peaks."""
    v = s["vehicle"]
    head = (f"{s['scenario']} (quarter_car, {s['backend']} backend, {s['coupling']} coupling): m_s {v['m_s']:g} kg, "
            f"m_u {v['m_u']:g} kg at {s['speed_kmh']:g} km/h over a cleat at {s['cleat_position_m']:.4g} m, "
            f"{s['duration_s']:g} s")
    rows = [("static load (m_s + m_u) g", fmt(s["static_load_N"]), "N", ""),
            ("Fz before the cleat, max |Fz / load - 1|", fmt(s["Fz_before_cleat_max_rel_error"]), "-",
             "ok" if s["static_ok"] else "FAILED"),
            ("body acc. peak / in the last window", fmt([s["body_acc_peak_m_s2"], s["body_acc_tail_peak_m_s2"]]),
             "m/s2", "ok" if s["decay_ok"] else "FAILED"),
            ("Fz deviation peak / in the last window", fmt([s["Fz_dev_peak_N"], s["Fz_dev_tail_peak_N"]]), "N",
             "ok" if s["decay_ok"] else "FAILED"),
            ("Fz max / min", fmt([s["Fz_max_N"], s["Fz_min_N"]]), "N", ""),
            ("wall time: instantiate / initialise / steps", fmt([s["instantiate_s"], s["initialise_s"],
                                                                 s["stepping_s"]]), "s", ""),
            ("real-time factor (steps' wall time / simulated)", fmt(s["real_time_factor"]), "-", "")]
    verdict = "all checks passed" if s["checks_passed"] else "CHECKS FAILED"
    return [head] + table_lines(("quantity", "value", "unit", "check"), rows) + [f"  {verdict}"]
