"""Steady cornering: a slip-angle sweep at several loads (issue 22), F_y, M_z and M_x against alpha.

The rig (TYDEX C-axis at the wheel centre; ISO 8855 slip angle, Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012,
Sec. 1.2): the tire rolls freely (drive_torque = 0) at a constant speed V over a flat road with the axle held at the
height of the load in free rolling; the slip angle alpha is set through the FMU's ``lateral_velocity`` input,
V_y = -V tan(alpha) (a wheel moving to the right has alpha > 0).  Each angle of the grid is approached with a ramp
of alpha (``ramp_rate_deg_per_s``), held for ``hold_s`` and averaged over its last ``average_s``.  The hold
outlasts the lateral relaxation (sigma ~ 0.3-0.6 m: 20-40 ms at 60 km/h) many times.

Figures (per load):

- the cornering stiffness C_Falpha = dF_y/dalpha at alpha = 0 from the points +-h, +-2h by Richardson extrapolation
  of the secants S(h) = (F_y(h) - F_y(-h)) / (2h): the brush's F_y = C alpha (1 - |z| + z^2/3), z ~ alpha, so
  S(h) = C (1 + c h + O(h^2)) and C = 2 S(h) - S(2h) + O(h^2) (as ``slip_sweep``'s slip stiffness);
- the pneumatic trail t = -M_z / F_y as alpha -> 0, from the same points (the same extrapolation of
  -(M_z(h) - M_z(-h)) / (F_y(h) - F_y(-h))); for a brush with parabolic pressure t = a/3 = L/6;
- the peak |F_y| over the grid, against mu F_z; the contact length 2a of free rolling.

The load is not re-controlled at each angle (the axle height of free rolling is held): the lateral force changes
F_z by < 0.1 % (no lateral-vertical coupling in the model other than through the belt's roll).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..parameters import load_parameter_set
from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines, write_table
from .rig import SteppedRig, free_rolling
from .schema import ScenarioError

SCHEMA = sc.scenario("steady cornering: slip-angle sweep at several loads", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the cornering rig (flat road, free rolling)", {
        "loads_N": sc.array(keys.load(description="load"), "loads", [2000.0, 4000.0, 6000.0], min_items=1),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, gt=0.0, le=360.0),
    }),
    "slip": sc.table("the slip-angle grid", {
        "slip_angles_deg": sc.array(sc.number("slip angle", "deg", ge=-25.0, le=25.0), "slip angles of the sweep",
                                    [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0], min_items=1),
        "stiffness_angle_deg": sc.number("h of the cornering-stiffness points +-h, +-2h", "deg", 0.25, gt=0.0,
                                         le=2.0),
        "hold_s": sc.number("time each slip angle is held", "s", 0.3, gt=0.0, le=10.0),
        "average_s": sc.number("averaging window at the end of each hold", "s", 0.02, gt=0.0, le=10.0),
        "ramp_rate_deg_per_s": sc.number("rate at which alpha moves between points", "deg/s", 200.0, gt=0.0,
                                         le=1e5),
    }),
    "simulation": sc.table("time stepping and model settings", {
        "communication_step_s": sc.number("communication step", "s", 1e-3, gt=0.0, le=5e-3),
        "internal_step_s": keys.internal_step(5e-4),
        **keys.MESH_KEYS,
    }),
})


def sweep_load(runner, settings: dict, load: float, speed: float, spec: dict) -> dict:
    """The slip-angle sweep at one load (module docstring).

    Returns:
        ``{"free": FreeRolling, "grid": [...], "stiffness": [...]}``, each point a dict with alpha [rad] and the
        window means of F_y, M_z, M_x, F_z, F_x [N, N.m].
    """
    slip, sim = spec["slip"], spec["simulation"]
    dt = sim["communication_step_s"]
    free = free_rolling(runner, settings, load, speed)
    stand = SteppedRig(runner, settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": free.axle_z, "speed": speed,
                                          "drive_torque": 0.0, "lateral_velocity": 0.0}, dt)
    n_hold, n_avg = round(slip["hold_s"] / dt), round(slip["average_s"] / dt)
    if not 1 <= n_avg <= n_hold:
        raise ScenarioError(f"[slip] average_s = {slip['average_s']:g} s must be between one communication step "
                            f"and hold_s = {slip['hold_s']:g} s")
    h = slip["stiffness_angle_deg"]
    order = [("stiffness", a) for a in (-h, h, -2 * h, 2 * h)] + [("grid", a) for a in slip["slip_angles_deg"]]
    rate = math.radians(slip["ramp_rate_deg_per_s"])
    now = 0.0
    out = {"free": free, "grid": [], "stiffness": []}
    for role, deg in order:
        target = math.radians(deg)
        n_ramp = math.ceil(abs(target - now) / rate / dt)
        rows = []
        for i in range(n_ramp + n_hold):
            a = target if i >= n_ramp else now + (target - now) * (i + 1) / n_ramp
            o = stand.step(lateral_velocity=-speed * math.tan(a))
            if i >= n_ramp + n_hold - n_avg:
                rows.append((o["slip_angle"], o["Fy"], o["Mz"], o["Mx"], o["Fz"], o["Fx"]))
        now = target
        m = np.mean(np.array(rows), axis=0)
        out[role].append({"alpha": float(m[0]), "Fy": float(m[1]), "Mz": float(m[2]), "Mx": float(m[3]),
                          "Fz": float(m[4]), "Fx": float(m[5])})
    return out


def cornering_stiffness(points: list[dict]) -> tuple[float, float]:
    """(C_Falpha [N/rad], pneumatic trail [m]) at alpha = 0 from the points -h, h, -2h, 2h (module docstring)."""
    m1, p1, m2, p2 = points
    S1 = (p1["Fy"] - m1["Fy"]) / (p1["alpha"] - m1["alpha"])
    S2 = (p2["Fy"] - m2["Fy"]) / (p2["alpha"] - m2["alpha"])
    t1 = -(p1["Mz"] - m1["Mz"]) / (p1["Fy"] - m1["Fy"])
    t2 = -(p2["Mz"] - m2["Mz"]) / (p2["Fy"] - m2["Fy"])
    return 2.0 * S1 - S2, 2.0 * t1 - t2


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run the cornering sweep at every load; writes ``<name>.csv`` (every point) and ``<name>.png``.

    Returns:
        JSON-serialisable summary with the issue's keys: ``loads_N``, ``slip_angle_deg``, ``Fy_N``, ``Mz_Nm``,
        ``Mx_Nm`` (one list per load), ``cornering_stiffness_N_per_rad``, ``Fy_peak_N``, ``mu``,
        ``pneumatic_trail_m``, ``contact_length_m`` (per load), and the normalised figures.
    """
    spec = sc.validate(spec, SCHEMA)
    rig, sim = spec["rig"], spec["simulation"]
    settings = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"]}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    params = load_parameter_set(spec["parameter_set"])
    runner = make_runner(backend)
    speed = rig["speed_kmh"] / 3.6
    loads = list(rig["loads_N"])
    results = [sweep_load(runner, settings, L, speed, spec) for L in loads]
    stiff = [cornering_stiffness(r["stiffness"]) for r in results]
    Fy = [[p["Fy"] for p in r["grid"]] for r in results]
    peak = [max(abs(f) for f in row) for row in Fy]
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["load_N", "role", "slip_angle_rad", "Fy_N", "Mz_Nm", "Mx_Nm", "Fz_N", "Fx_N"],
                [(L, role, p["alpha"], p["Fy"], p["Mz"], p["Mx"], p["Fz"], p["Fx"])
                 for L, r in zip(loads, results) for role in ("stiffness", "grid") for p in r[role]])
    summary = {
        "backend": backend,
        "parameter_set": spec["parameter_set"],
        "speed_kmh": rig["speed_kmh"],
        "loads_N": loads,
        "slip_angle_deg": list(spec["slip"]["slip_angles_deg"]),
        "Fy_N": Fy,
        "Mz_Nm": [[p["Mz"] for p in r["grid"]] for r in results],
        "Mx_Nm": [[p["Mx"] for p in r["grid"]] for r in results],
        "Fz_N": [[p["Fz"] for p in r["grid"]] for r in results],
        "cornering_stiffness_N_per_rad": [c for c, _ in stiff],
        "cornering_stiffness_per_load_per_rad": [c / L for (c, _), L in zip(stiff, loads)],
        "Fy_peak_N": peak,
        "Fy_peak_over_Fz": [f / L for f, L in zip(peak, loads)],
        "mu": params.mu,
        "pneumatic_trail_m": [t for _, t in stiff],
        "contact_length_m": [r["free"].contact_length for r in results],
        "trail_over_contact_length": [t / r["free"].contact_length for (_, t), r in zip(stiff, results)],
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary: per load C_Falpha (/ F_z), the trail (/ L), the peak F_y (/ F_z)."""
    head = [(f"{s['scenario']} (cornering, {s['backend']} backend, parameter set {s['parameter_set']}): "
             f"{s['speed_kmh']:g} km/h, alpha {fmt(s['slip_angle_deg'][0])} .. {fmt(s['slip_angle_deg'][-1])} deg, "
             f"mu = {fmt(s['mu'])}")]
    rows = list(zip(s["loads_N"], s["cornering_stiffness_N_per_rad"], s["cornering_stiffness_per_load_per_rad"],
                    s["pneumatic_trail_m"], s["trail_over_contact_length"], s["Fy_peak_N"], s["Fy_peak_over_Fz"]))
    return head + table_lines(("load [N]", "C_Fa [N/rad]", "/ Fz [1/rad]", "trail [m]", "/ L [-]", "peak Fy [N]",
                               "/ Fz [-]"), rows, digits=4)


def _plot(path, s):
    plt = pyplot()
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(16, 5))
    al = np.array(s["slip_angle_deg"])
    for L, F, M, X, C in zip(s["loads_N"], s["Fy_N"], s["Mz_Nm"], s["Mx_Nm"], s["cornering_stiffness_N_per_rad"]):
        line, = a1.plot(al, np.array(F) / 1e3, "o-", ms=3, label=f"{L:g} N")
        lim = 0.5 * max(abs(f) for f in F) / C
        kk = np.linspace(0.0, lim, 3)
        a1.plot(np.degrees(kk), C * kk / 1e3, ":", color=line.get_color(), lw=1)
        a2.plot(al, M, "o-", ms=3, color=line.get_color(), label=f"{L:g} N")
        a3.plot(al, X, "o-", ms=3, color=line.get_color(), label=f"{L:g} N")
    a1.set_xlabel("slip angle alpha [deg]")
    a1.set_ylabel("Fy [kN]")
    a1.set_title(f"Lateral force, {s['speed_kmh']:g} km/h (dotted: C_Falpha alpha)")
    a2.set_xlabel("slip angle alpha [deg]")
    a2.set_ylabel("Mz [N.m]")
    a2.set_title("Aligning moment (C-axis, wheel centre)")
    a3.set_xlabel("slip angle alpha [deg]")
    a3.set_ylabel("Mx [N.m]")
    a3.set_title("Overturning moment at the wheel centre")
    for a in (a1, a2, a3):
        a.grid(alpha=0.3)
        a.legend()
    fig.tight_layout()
    save_png(fig, path)
