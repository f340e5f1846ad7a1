"""Full-vehicle manoeuvres (kind ``vehicle``, issue 23): the Vehicle body FMU on four TireRing FMUs, run as an SSP
1.0 package (:mod:`tire_fmu.simulation.vehicle`) in one of three masters; writes CSV, PNG, JSON and the package.

``[manoeuvre] type`` selects the manoeuvre; its settings and checks are in :mod:`.vehicle_manoeuvres`:
``bump`` (the left wheels over a cleat), ``braking`` (straight-line braking to standstill), ``step_steer``
(ISO 7401), ``steady_circle`` (ISO 4138, constant radius), ``rough_road`` (random road, body acceleration PSD).
"""

from __future__ import annotations

import csv
import time
from pathlib import Path
from typing import Mapping

import numpy as np

from fmu_build.vehicle_model import PARAMETERS as BODY_PARAMETERS

from ..simulation.vehicle import COUPLINGS, MASTERS, WHEELS, run_package, write_vehicle_package
from . import keys
from . import schema as sc
from . import vehicle_manoeuvres as vm
from .output import files_written, fmt, pyplot, save_png, table_lines
from .schema import ScenarioError

_BODY_KEYS = {n: sc.number(d, u if u != "1" else "", ge=lo, le=hi) for n, (u, _s, lo, hi, d) in BODY_PARAMETERS.items()
              if n not in vm.SET_BY_MANOEUVRE}
SCHEMA = sc.scenario("full vehicle: the Vehicle body FMU on four TireRing FMUs (an SSP 1.0 package)", {
    "parameter_set": keys.parameter_set(),
    "manoeuvre": sc.table("the manoeuvre", {
        "type": sc.string("manoeuvre", sc.REQUIRED, choices=tuple(vm.MANOEUVRES)),
        "speed_kmh": sc.number("initial speed", "km/h", 60.0, gt=0.0, le=250.0),
        **vm.MANOEUVRE_KEYS,
    }, required=True),
    "body": sc.table("Vehicle body parameters (FMU names; the defaults are the C-segment car of "
                     "fmu_build/vehicle_model.py)", _BODY_KEYS),
    "tire": sc.table("TireRing parameters of the four tires (road_profile and spin_mode are set by the manoeuvre)",
                     keys.model_settings(exclude=("road_profile", "spin_mode", "parameter_set"))),
    "simulation": sc.table("co-simulation settings", {
        "duration_s": sc.number("simulated time", "s", 2.0, gt=0.0, le=600.0),
        "communication_step_s": sc.number("communication step", "s", 1e-3, gt=0.0, le=0.01),
        "master": sc.string("the master that runs the SSP package", "project", choices=MASTERS),
        "coupling": sc.string("coupling scheme of the project master", "jacobi", choices=COUPLINGS),
        "libcosim_worker_threads": sc.integer(
            "libcosim's worker threads for the package's fixed-step algorithm (its SSP annotation): 0 steps the FMUs in "
            "the master's thread, the fastest for FMUs that run Python (tire_fmu/simulation/ssp.py); -1 writes no "
            "annotation (libcosim's default: hardware_concurrency - 1 threads)", 0, ge=-1, le=64),
    }),
})

#: recorded signals: (component.variable, CSV column, unit)
_BODY_SIGNALS = (("x", "m"), ("vx", "m/s"), ("vy", "m/s"), ("r", "rad/s"), ("ax", "m/s2"), ("ay", "m/s2"),
                 ("heave", "m"), ("pitch", "rad"), ("roll", "rad"), ("body_acc_z", "m/s2"), ("steer_angle", "rad"),
                 ("steering_wheel", "rad"))
_TIRE_SIGNALS = (("Fx", "N"), ("Fy", "N"), ("Fz", "N"), ("Mz", "N.m"), ("omega", "rad/s"), ("slip_angle", "rad"),
                 ("slip_ratio", "1"))
SIGNALS = ([(f"body.{n}", n, u) for n, u in _BODY_SIGNALS]
           + [(f"tire_{w}.{n}", f"{n}_{w}", u) for w in WHEELS for n, u in _TIRE_SIGNALS])


def scenario_settings(spec: Mapping, out_dir: str | Path = ".") -> dict:
    """Resolve a vehicle scenario (see :data:`SCHEMA`) into body and tire parameters, duration and checks (a road
    file the manoeuvre needs is written to ``out_dir``)."""
    spec = sc.validate(spec, SCHEMA)
    man = spec["manoeuvre"]
    tire = {"parameter_set": spec["parameter_set"], **spec["tire"]}
    body = {**vm.body_defaults(), **spec["body"]}
    speed = man["speed_kmh"] / 3.6
    body.update(initial_speed=speed)
    sim = spec["simulation"]
    settings = {"manoeuvre": man["type"], "speed": speed, "speed_kmh": man["speed_kmh"], "tire": tire,
                "duration": sim["duration_s"], "dt": sim["communication_step_s"], "master": sim["master"],
                "coupling": sim["coupling"], "man": dict(man), "road_dir": str(out_dir),
                "worker_threads": sim["libcosim_worker_threads"]}
    body_extra, tire_extra = vm.SETUP[man["type"]](man, body, tire, settings)
    settings["body"] = {**body, **body_extra}
    settings["tire"] = {**tire, **tire_extra}
    if sim["master"] != "project" and sim["coupling"] != "jacobi":
        raise ScenarioError(f"[simulation] coupling = {sim['coupling']!r} applies to master = 'project' only "
                            f"({sim['master']} runs its own fixed-step algorithm)")
    return settings


def _write_csv(path: Path, rec: Mapping[str, np.ndarray]) -> None:
    cols = [("time", "time", "s")] + SIGNALS
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{c} [{u}]" for _k, c, u in cols])
        for row in zip(*(rec[k] for k, _c, _u in cols)):
            w.writerow([f"{v:.10g}" for v in row])


def _plot(path: Path, rec: Mapping[str, np.ndarray], summary: Mapping, title: str) -> None:
    """Three panels: the manoeuvre's own (tire forces per wheel), the body motion, the speed and yaw rate."""
    plt = pyplot()
    t = rec["time"]
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    force = vm.PLOT_FORCE.get(summary["manoeuvre"], "Fz")
    for w in WHEELS:
        axes[0].plot(t, rec[f"tire_{w}.{force}"], lw=0.9, label=f"{force} {w}")
    axes[0].set_ylabel(f"tire {force} [N]")
    axes[1].plot(t, rec["body.body_acc_z"], lw=0.8, label="body vertical acc. [m/s2]")
    axes[1].plot(t, rec["body.ax"], lw=0.8, label="a_x [m/s2]")
    axes[1].plot(t, rec["body.ay"], lw=0.8, label="a_y [m/s2]")
    axes[1].set_ylabel("acceleration [m/s2]")
    axes[2].plot(t, rec["body.vx"], lw=0.9, label="speed u [m/s]")
    axes[2].plot(t, np.degrees(rec["body.r"]), lw=0.9, label="yaw rate [deg/s]")
    axes[2].plot(t, np.degrees(rec["body.steering_wheel"]) / 10, lw=0.9, label="steering wheel / 10 [deg]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    for tv, label in vm.PLOT_MARKS.get(summary["manoeuvre"], lambda s: [])(summary):
        for ax in axes:
            ax.axvline(tv, color="k", ls=":", lw=0.8)
        axes[0].annotate(label, (tv, axes[0].get_ylim()[1]), fontsize=7, rotation=90, va="top")
    fig.suptitle(title)
    fig.tight_layout()
    save_png(fig, path)


def run(spec: dict, out_dir, name, backend: str = "fmu") -> dict:
    """Write the SSP package ``<out_dir>/<name>_ssp/`` (and ``.ssp``), run it in the chosen master and write
    ``<name>.csv`` and ``<name>.png``; returns the JSON summary: settings, the manoeuvre's figures and checks,
    ``real_time_factor`` (stepping wall time / simulated time, the definition of :mod:`tire_fmu.simulation.runner`)
    and the wall times [s]."""
    if backend != "fmu":
        raise ScenarioError(f"vehicle scenarios run FMUs in an SSP package: backend = {backend!r} must be 'fmu'")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    settings = scenario_settings(spec, out)
    t0 = time.perf_counter()
    threads = settings["worker_threads"]
    ssd = write_vehicle_package(out / f"{name}_ssp", settings["body"], settings["tire"], settings["duration"],
                                step_size=settings["dt"] if threads >= 0 else None, worker_threads=max(threads, 0))
    package_s = time.perf_counter() - t0
    rec = run_package(ssd.parent, settings["duration"], settings["dt"], [k for k, _c, _u in SIGNALS],
                      master=settings["master"], coupling=settings["coupling"])
    from ..simulation.ssp import read_package

    body = next(c.parameters for c in read_package(ssd.parent).components if c.name == "body")
    figures = vm.EVALUATE[settings["manoeuvre"]](rec, settings, body)
    summary = {"manoeuvre": settings["manoeuvre"], "master": settings["master"], "coupling": settings["coupling"],
               "communication_step_s": settings["dt"], "duration_s": settings["duration"],
               "speed_kmh": settings["speed_kmh"], "body": body, "tire": settings["tire"], **figures,
               "package_s": package_s, "stepping_s": float(rec["stepping_s"]),
               "real_time_factor": float(rec["stepping_s"]) / settings["duration"],
               "ssp": str(ssd.parent.with_suffix(".ssp"))}
    summary["checks_passed"] = all(v for k, v in figures.items() if k.endswith("_ok"))
    csv_path, png_path = out / f"{name}.csv", out / f"{name}.png"
    _write_csv(csv_path, rec)
    _plot(png_path, rec, summary, f"{name}: {settings['manoeuvre']} at {settings['speed_kmh']:g} km/h "
                                  f"({settings['master']} master, {settings['coupling']}, "
                                  f"{settings['dt'] * 1e3:g} ms)")
    summary["files"] = files_written(csv_path, png_path)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary: the manoeuvre's figures with their checks, the real-time factor."""
    head = (f"{s['scenario']} (vehicle {s['manoeuvre']}, {s['master']} master, {s['coupling']}): "
            f"{s['speed_kmh']:g} km/h, {s['duration_s']:g} s at {s['communication_step_s'] * 1e3:g} ms")
    rows = []
    for key, value in s.items():
        if key.endswith("_ok") or not isinstance(value, (int, float)) or isinstance(value, bool):
            continue
        if key in vm.REPORTED:
            ok = s.get(vm.REPORTED[key])
            rows.append((key, fmt(value), "", "" if ok is None else ("ok" if ok else "FAILED")))
    rows.append(("real_time_factor", fmt(s["real_time_factor"]), "-", ""))
    verdict = "all checks passed" if s["checks_passed"] else "CHECKS FAILED"
    return [head] + table_lines(("quantity", "value", "unit", "check"), rows) + [f"  {verdict}"]
