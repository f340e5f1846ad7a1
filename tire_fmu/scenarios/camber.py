"""Camber sweep at one load (issue 22): camber thrust F_y and its M_z against the camber angle, free rolling at alpha = 0.

The rig (TYDEX C-axis at the wheel centre): the tire rolls freely at a constant speed over a flat road with the axle
held at the free-rolling height of the load; the camber angle gamma (rotation of the wheel plane about +x: > 0 leans
the top of the wheel to -y) is set through the FMU's ``camber`` input, ramped between the points of the grid, held
for ``hold_s`` and averaged over its last ``average_s``.  The brush's camber thrust is that of the tilted belt's
curved base line (curvature sin(gamma) / R_0, Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Sec. 3.2.2, with
eps_gamma = 0): F_y = -C_Fgamma gamma with C_Fgamma = (2/3) c_py a^3 / R_0 for a rigid carcass, less here because
the belt rolls back on its sidewall under the thrust's moment.

Figures: the camber stiffness C_Fgamma = -dF_y/dgamma at gamma = 0 by Richardson extrapolation of the secants at +-h,
+-2h (as ``cornering``), against the field's 0.5-1.5 F_z per rad; M_z from camber (the bore moment of the two rows).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines, write_table
from .rig import SteppedRig, free_rolling
from .schema import ScenarioError

SCHEMA = sc.scenario("camber sweep at one load (camber thrust and its aligning moment)", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the rig (flat road, free rolling, alpha = 0)", {
        "load_N": keys.load(4000.0, "load"),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, gt=0.0, le=360.0),
    }),
    "camber": sc.table("the camber grid", {
        "camber_deg": sc.array(sc.number("camber angle", "deg", ge=-20.0, le=20.0), "camber angles of the sweep",
                               [-6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0], min_items=1),
        "stiffness_angle_deg": sc.number("h of the camber-stiffness points +-h, +-2h", "deg", 0.5, gt=0.0, le=3.0),
        "hold_s": sc.number("time each camber angle is held", "s", 0.3, gt=0.0, le=10.0),
        "average_s": sc.number("averaging window at the end of each hold", "s", 0.02, gt=0.0, le=10.0),
        "ramp_rate_deg_per_s": sc.number("rate at which gamma moves between points", "deg/s", 100.0, gt=0.0, le=1e5),
    }),
    "simulation": sc.table("time stepping and model settings", {
        "communication_step_s": sc.number("communication step", "s", 1e-3, gt=0.0, le=5e-3),
        "internal_step_s": keys.internal_step(5e-4),
        **keys.MESH_KEYS,
    }),
})


def sweep(runner, settings: dict, load: float, speed: float, spec: dict, input_name: str, points: list[float],
          table: str) -> list[dict]:
    """Hold each value of ``points`` [deg] of the input ``input_name`` [rad] in turn (ramped); window means of the
    outputs per point (alpha or gamma [rad] as ``value``, F_y, M_z, M_x, F_z)."""
    g, sim = spec[table], spec["simulation"]
    dt = sim["communication_step_s"]
    free = free_rolling(runner, settings, load, speed)
    stand = SteppedRig(runner, settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": free.axle_z, "speed": speed,
                                          "drive_torque": 0.0, input_name: 0.0}, dt)
    n_hold, n_avg = round(g["hold_s"] / dt), round(g["average_s"] / dt)
    if not 1 <= n_avg <= n_hold:
        raise ScenarioError(f"[{table}] average_s = {g['average_s']:g} s must be between one communication step "
                            f"and hold_s = {g['hold_s']:g} s")
    rate = math.radians(g["ramp_rate_deg_per_s"])
    now, out = 0.0, []
    for deg in points:
        target = math.radians(deg)
        n_ramp = math.ceil(abs(target - now) / rate / dt)
        rows = []
        for i in range(n_ramp + n_hold):
            v = target if i >= n_ramp else now + (target - now) * (i + 1) / n_ramp
            o = stand.step(**{input_name: v})
            if i >= n_ramp + n_hold - n_avg:
                rows.append((v, o["Fy"], o["Mz"], o["Mx"], o["Fz"], o["camber_contact"]))
        now = target
        m = np.mean(np.array(rows), axis=0)
        out.append({"value": float(m[0]), "Fy": float(m[1]), "Mz": float(m[2]), "Mx": float(m[3]), "Fz": float(m[4]),
                    "camber_contact": float(m[5])})
    return out, free


def richardson(points: list[dict], key: str) -> float:
    """d(key)/d(value) at 0 from the points -h, h, -2h, 2h: 2 S(h) - S(2h) of the secants."""
    m1, p1, m2, p2 = points
    s1 = (p1[key] - m1[key]) / (p1["value"] - m1["value"])
    s2 = (p2[key] - m2[key]) / (p2["value"] - m2["value"])
    return 2.0 * s1 - s2


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run the camber sweep; writes ``<name>.csv`` and ``<name>.png``.

    Returns:
        JSON summary: ``load_N``, ``camber_deg``, ``Fy_N``, ``Mz_Nm``, ``Mx_Nm`` (per angle),
        ``camber_stiffness_N_per_rad`` (C_Fgamma = -dF_y/dgamma > 0 in the package's signs),
        ``camber_stiffness_per_load_per_rad``, ``camber_Mz_stiffness_Nm_per_rad`` (dM_z/dgamma).
    """
    spec = sc.validate(spec, SCHEMA)
    rig, sim, cam = spec["rig"], spec["simulation"], spec["camber"]
    settings = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"]}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    runner = make_runner(backend)
    speed, load = rig["speed_kmh"] / 3.6, rig["load_N"]
    h = cam["stiffness_angle_deg"]
    points, free = sweep(runner, settings, load, speed, spec, "camber", [-h, h, -2 * h, 2 * h] + list(cam["camber_deg"]),
                         "camber")
    stiff_pts, grid = points[:4], points[4:]
    C = -richardson(stiff_pts, "Fy")
    CM = richardson(stiff_pts, "Mz")
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["role", "camber_rad", "Fy_N", "Mz_Nm", "Mx_Nm", "Fz_N", "camber_contact_rad"],
                [(role, p["value"], p["Fy"], p["Mz"], p["Mx"], p["Fz"], p["camber_contact"])
                 for role, pts in (("stiffness", stiff_pts), ("grid", grid)) for p in pts])
    summary = {
        "backend": backend, "parameter_set": spec["parameter_set"], "speed_kmh": rig["speed_kmh"],
        "load_N": load, "camber_deg": list(cam["camber_deg"]),
        "Fy_N": [p["Fy"] for p in grid], "Mz_Nm": [p["Mz"] for p in grid], "Mx_Nm": [p["Mx"] for p in grid],
        "camber_contact_rad": [p["camber_contact"] for p in grid],
        "camber_stiffness_N_per_rad": C, "camber_stiffness_per_load_per_rad": C / load,
        "camber_Mz_stiffness_Nm_per_rad": CM, "contact_length_m": free.contact_length,
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary)
    return summary


def summary_lines(s: dict) -> list[str]:
    head = [f"{s['scenario']} (camber, {s['backend']} backend, parameter set {s['parameter_set']}): "
            f"{fmt(s['load_N'])} N, {s['speed_kmh']:g} km/h"]
    return head + table_lines(("C_Fgamma [N/rad]", "/ Fz [1/rad]", "dMz/dgamma [N.m/rad]"),
                              [(s["camber_stiffness_N_per_rad"], s["camber_stiffness_per_load_per_rad"],
                                s["camber_Mz_stiffness_Nm_per_rad"])], digits=4)


def _plot(path, s):
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    g = np.array(s["camber_deg"])
    a1.plot(g, s["Fy_N"], "o-", ms=3)
    a1.plot(g, -s["camber_stiffness_N_per_rad"] * np.radians(g), ":", lw=1, label="-C_Fgamma gamma")
    a1.set_xlabel("camber gamma [deg] (> 0: top to -y)")
    a1.set_ylabel("Fy [N]")
    a1.set_title(f"Camber thrust, {s['load_N']:g} N, {s['speed_kmh']:g} km/h")
    a2.plot(g, s["Mz_Nm"], "o-", ms=3)
    a2.set_xlabel("camber gamma [deg]")
    a2.set_ylabel("Mz [N.m]")
    a2.set_title("Aligning moment from camber")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a1.legend()
    fig.tight_layout()
    save_png(fig, path)
