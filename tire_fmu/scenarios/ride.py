"""Ride over a road of one's own (``scenarios/belgian_block.toml``, kind ``ride``): the tire FMU co-simulated
with the QuarterCar FMU (:mod:`tire_fmu.simulation.cosim`, as the cleat scenario ``quarter_car``) at a constant
speed over the world road ``road_profile`` -- an OpenCRG road ``"crg:PATH"``, a grid road, any profile.  The
tire rolls along +x at y = 0 (the axle at x = V t).  Writes CSV (the traces and the road under the axle), PNG
and a JSON summary with two checks:

- **momentum balance** (a second route): the quarter car is a closed system under F_z and gravity, so over the
  run  sum_k F_z,k dt - (m_s + m_u) g T = m_s dv_s + m_u dv_u  (the change of its vertical momentum; F_z held
  over each communication step, as the QuarterCar FMU receives it).  Hence the mean F_z equals the static load
  up to the momentum change over T; both are reported, each with its tolerance;
- **the road under the axle**: the world road the model builds from ``road_profile`` (the contact's grid, at
  y = 0) against ``tire-fmu road-eval``'s z (:meth:`tire_fmu.roads.crg.CrgRoad.eval_xy`) along the axle's
  path; for a curved OpenCRG road the world road is the road sampled on a grid of its own increments and
  interpolated between (:func:`tire_fmu.roads.crg.crg_grid_profile`), whence the tolerance (the points within
  one u increment of the road's ends, where a border step is ramped over one cell, left out).
"""

from __future__ import annotations

import csv
import time
from pathlib import Path
from typing import Mapping

import numpy as np

from ..roads.crg import read_crg, resolve_crg_path
from ..roads.profiles import profile_from_spec
from ..simulation.cosim import COUPLINGS, QC_SIGNALS, TIRE_SIGNALS, cosimulate
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines

SCHEMA = sc.scenario("ride over a road of one's own: the tire FMU co-simulated with the QuarterCar FMU", {
    "parameter_set": keys.parameter_set(),
    "vehicle": keys.quarter_car(),
    "tire": sc.table("TireRing FMU parameters (FMU variable names; road_profile is [road] profile)",
                     keys.model_settings(exclude=("road_profile",))),
    "road": sc.table("the road", {
        "profile": sc.string("the world road (an FMU road_profile: 'crg:PATH' for an OpenCRG file, a path "
                             "relative to the working directory or a sample of tire_fmu/roads/data)", sc.REQUIRED),
        "speed_kmh": sc.number("vehicle speed", "km/h", 30.0, gt=0.0, le=360.0),
    }),
    "simulation": sc.table("co-simulation settings", {
        "duration_s": sc.number("simulated time", "s", 1.5, gt=0.0, le=1000.0),
        "communication_step_s": sc.number("communication step", "s", 1e-3, gt=0.0, le=0.1),
        "coupling": sc.string("coupling scheme", "jacobi", choices=tuple(COUPLINGS)),
    }),
    "checks": sc.table("the scenario's checks", {
        "momentum_tolerance": sc.number("allowed |impulse balance residual| / ((m_s + m_u) g T)", "", 1e-3,
                                        gt=0.0, le=1.0),
        "mean_load_tolerance": sc.number("allowed |mean Fz / ((m_s + m_u) g) - 1|", "", 0.02, gt=0.0, le=1.0),
        "road_tolerance_m": sc.number("allowed |road under the axle - road-eval z|", "m", 0.005, gt=0.0, le=0.1),
    }),
})


def _world_profile_spec(profile: str) -> str:
    """The FMU's road_profile: an OpenCRG path made absolute (the FMU's working directory may differ and the
    package samples are not inside the FMU)."""
    text = profile.strip()
    if text[:4].lower() == "crg:":
        return "crg:" + str(resolve_crg_path(text[4:].strip()).resolve())
    return text


def road_check(profile_spec: str, x: np.ndarray) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """(the world road's z [m] under the axle path (x, 0), road-eval's z there, and where the comparison holds)
    -- the last two None if the road is not an OpenCRG road.  The comparison leaves out the points within one
    u increment of the road's ends: a border mode 1 (or an offset) puts a step there, which the world road's
    bilinear grid ramps over one cell."""
    profile = profile_from_spec(profile_spec)
    z_world = np.array([profile.height_slope(float(a), 0.0)[0] for a in x]) if hasattr(profile, "height_slope") \
        else np.asarray(profile.height(x), dtype=float)
    if profile_spec[:4].lower() != "crg:":
        return z_world, None, None
    road = read_crg(profile_spec[4:])
    u, _ = road.xy_to_uv(x, np.zeros_like(x))
    compared = (np.abs(u - road.u0) > road.du) & (np.abs(u - road.u1) > road.du)
    return z_world, road.eval_xy(x, np.zeros_like(x)), compared


def evaluate(rec: Mapping[str, np.ndarray], settings: Mapping) -> dict:
    """The checks (module text): impulse balance, mean load, the road under the axle."""
    veh, dt, t = settings["vehicle"], settings["dt"], rec["time"]
    load = float(rec["static_load"])
    T = float(t[-1] - t[0])
    impulse = float(np.sum(rec["Fz"][:-1]) * dt)           # Fz_k held over step k (the QuarterCar's input)
    momentum = veh["m_s"] * (rec["body_vz"][-1] - rec["body_vz"][0]) + veh["m_u"] * (rec["axle_vz"][-1]
                                                                                  - rec["axle_vz"][0])
    residual = (impulse - load * T - momentum) / (load * T)
    mean_fz = impulse / T
    road_dev = None
    if "road_eval_z" in rec:
        ok_pts = rec["road_compared"] > 0
        road_dev = float(np.max(np.abs(rec["road_z"] - rec["road_eval_z"])[ok_pts])) if ok_pts.any() else 0.0
    c = settings["checks"]
    ok = {"momentum_ok": bool(abs(residual) <= c["momentum_tolerance"]),
          "mean_load_ok": bool(abs(mean_fz / load - 1.0) <= c["mean_load_tolerance"]),
          "road_ok": bool(road_dev is None or road_dev <= c["road_tolerance_m"])}
    return {
        "static_load_N": load, "axle_z0_m": float(rec["axle_z0"]),
        "mean_Fz_N": mean_fz, "mean_Fz_rel_error": mean_fz / load - 1.0,
        "momentum_change_N_s": float(momentum), "impulse_balance_rel_residual": float(residual),
        "Fz_rms_dev_N": float(np.std(rec["Fz"])), "Fz_max_N": float(np.max(rec["Fz"])),
        "Fz_min_N": float(np.min(rec["Fz"])), "body_acc_rms_m_s2": float(np.sqrt(np.mean(rec["body_acc"] ** 2))),
        "road_z_range_m": [float(np.min(rec["road_z"])), float(np.max(rec["road_z"]))],
        "road_vs_road_eval_max_m": road_dev,
        **ok, "checks_passed": all(ok.values()),
    }


def scenario_settings(spec: Mapping) -> dict:
    """Resolve a ride scenario spec (see :data:`SCHEMA`) into run settings."""
    spec = sc.validate(spec, SCHEMA)
    tire = dict(spec["tire"])
    tire.setdefault("parameter_set", spec["parameter_set"])
    tire["road_profile"] = _world_profile_spec(spec["road"]["profile"])
    profile_from_spec(tire["road_profile"])                 # a bad road is an error before anything runs
    sim = spec["simulation"]
    return {"tire": tire, "vehicle": dict(spec["vehicle"]), "speed": spec["road"]["speed_kmh"] / 3.6,
            "speed_kmh": spec["road"]["speed_kmh"], "profile": spec["road"]["profile"],
            "duration": sim["duration_s"], "dt": sim["communication_step_s"], "coupling": sim["coupling"],
            "checks": dict(spec["checks"])}


def run(spec: dict, out_dir, name, backend: str = "fmu") -> dict:
    """Run a ride scenario; writes ``<name>.csv`` and ``<name>.png`` to ``out_dir``.

    Returns:
        JSON-serialisable summary: settings, the checks (module text) with their figures, ``files`` and the wall
        time ``wall_s`` [s].
    """
    settings = scenario_settings(spec)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rec = cosimulate(settings["tire"], settings["vehicle"], settings["speed"], settings["duration"],
                     settings["dt"], coupling=settings["coupling"], backend=backend)
    wall = time.perf_counter() - t0
    rec["x"] = settings["speed"] * rec["time"]                # the axle over the road: x = V t, y = 0
    rec["road_z"], eval_z, compared = road_check(settings["tire"]["road_profile"], rec["x"])
    if eval_z is not None:
        rec["road_eval_z"], rec["road_compared"] = eval_z, compared.astype(float)
    summary = {"backend": backend, "coupling": settings["coupling"], "communication_step_s": settings["dt"],
               "duration_s": settings["duration"], "speed_kmh": settings["speed_kmh"], "road": settings["profile"],
               "vehicle": settings["vehicle"], "tire": settings["tire"], **evaluate(rec, settings), "wall_s": wall}
    csv_path, png_path = out / f"{name}.csv", out / f"{name}.png"
    _write_csv(csv_path, rec)
    _plot(png_path, rec, summary, f"{name}: quarter car at {settings['speed_kmh']:g} km/h over "
                                  f"{settings['profile']} ({settings['coupling']}, {backend})")
    summary["files"] = files_written(csv_path, png_path)
    return summary


def _write_csv(path: Path, rec: Mapping[str, np.ndarray]) -> None:
    cols = (["time", "x", "road_z"] + (["road_eval_z", "road_compared"] if "road_eval_z" in rec else [])
            + list(QC_SIGNALS) + list(TIRE_SIGNALS))
    units = {"time": "s", "x": "m", "road_z": "m", "road_eval_z": "m", "road_compared": "1", "axle_z": "m",
             "axle_vz": "m/s", "body_z": "m", "body_vz": "m/s", "body_acc": "m/s2", "suspension_force": "N", "Fz": "N", "Fx": "N",
             "My": "N.m", "omega": "rad/s", "contact_length": "m", "loaded_radius": "m"}
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{c} [{units[c]}]" for c in cols])
        for row in zip(*(rec[c] for c in cols)):
            w.writerow([f"{v:.10g}" for v in row])


def _plot(path: Path, rec: Mapping[str, np.ndarray], s: Mapping, title: str) -> None:
    plt = pyplot()
    t = rec["time"]
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    axes[0].plot(t, rec["road_z"] * 1e3, lw=0.8, label="road under the axle (world road)")
    if "road_eval_z" in rec:
        axes[0].plot(t, rec["road_eval_z"] * 1e3, "k:", lw=0.8, label="road-eval z")
    axes[0].plot(t, (rec["axle_z"] - s["axle_z0_m"]) * 1e3, lw=0.9, label="axle - static")
    axes[0].set_ylabel("height [mm]")
    axes[1].plot(t, rec["Fz"], lw=0.8, label="tire Fz")
    axes[1].axhline(s["static_load_N"], color="k", ls="--", lw=0.7, label="(m_s + m_u) g")
    axes[1].axhline(s["mean_Fz_N"], color="r", ls=":", lw=0.9, label=f"mean Fz ({s['mean_Fz_N']:.1f} N)")
    axes[1].set_ylabel("Fz [N]")
    axes[2].plot(t, rec["body_acc"], lw=0.8, label="body acc.")
    axes[2].set_ylabel("body acc. [m/s2]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save_png(fig, path)


def summary_lines(s: dict) -> list[str]:
    """The human summary of a ride: the checks and the figures."""
    head = (f"{s['scenario']} (ride, {s['backend']} backend, {s['coupling']} coupling): {s['speed_kmh']:g} km/h "
            f"over {s['road']}, {s['duration_s']:g} s")
    flag = {True: "ok", False: "FAILED"}
    rows = [("static load (m_s + m_u) g", fmt(s["static_load_N"]), "N", ""),
            ("mean Fz / load - 1", fmt(s["mean_Fz_rel_error"]), "-", flag[s["mean_load_ok"]]),
            ("impulse balance residual / (load T)", fmt(s["impulse_balance_rel_residual"]), "-",
             flag[s["momentum_ok"]]),
            ("road under the axle - road-eval z, max", fmt(s["road_vs_road_eval_max_m"]), "m", flag[s["road_ok"]]),
            ("Fz rms deviation / max / min", fmt([s["Fz_rms_dev_N"], s["Fz_max_N"], s["Fz_min_N"]]), "N", ""),
            ("body acc. rms", fmt(s["body_acc_rms_m_s2"]), "m/s2", "")]
    verdict = "all checks passed" if s["checks_passed"] else "CHECKS FAILED"
    return [head] + table_lines(("quantity", "value", "unit", "check"), rows) + [f"  {verdict}"]
