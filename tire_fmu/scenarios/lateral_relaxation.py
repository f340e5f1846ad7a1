"""Lateral relaxation (issue 22): the F_y response to a slip-angle step at several loads.

The rig: free rolling at a constant speed over a flat road, the axle at the free-rolling height of the load; at
t = 0 the slip angle steps from 0 to ``slip_angle_deg`` (small: the linear range) through the FMU's
``lateral_velocity`` input (V_y = -V tan alpha).  The relaxation length is the distance travelled until F_y reaches
63 % of its steady value -- the first-order reading of the stretched-string / brush response (Pacejka, Tire and
Vehicle Dynamics, 3rd ed. 2012, Sec. 5.3, 7.2).  The rim force of the step is not first order: the rim moves sideways
at once and the belt (m_b on the sidewall's K_y, K_gamma) rings at its ~30 Hz lateral/roll mode, lightly damped, so
the first 63 % crossing can fall on the first swing (0.04 m at 2 kN against 0.47 m at 4 kN).  The relaxation length
reported is therefore that of the first-order lag with the same area, sigma = V int_0^T (1 - F_y / F_y,steady) dt
(for F_y = F_ss (1 - exp(-s / sigma)) exactly the distance to 63 %), and the first crossing is reported beside it
(``distance_to_first_63_percent_m``).  No relaxation length is a parameter of the model: it emerges from the brush's own lag
(sigma = a) and the belt's lateral, roll and yaw compliance on the sidewall; the closed form of the brush with a
carcass spring is sigma_alpha ~ a + C_Falpha / C_cy (``tests/physics/test_out_of_plane.py``).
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

SCHEMA = sc.scenario("lateral relaxation: F_y response to a slip-angle step", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the rig (flat road, free rolling)", {
        "loads_N": sc.array(keys.load(description="load"), "loads", [2000.0, 4000.0, 6000.0], min_items=1),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, gt=0.0, le=360.0),
    }),
    "step": sc.table("the slip-angle step", {
        "slip_angle_deg": sc.number("slip angle after the step", "deg", 1.0, gt=0.0, le=10.0),
        "duration_s": sc.number("time simulated after the step", "s", 0.4, gt=0.0, le=10.0),
        "steady_window_s": sc.number("window at the end whose mean is the steady F_y", "s", 0.02, gt=0.0, le=10.0),
    }),
    "simulation": sc.table("time stepping and model settings", {
        "communication_step_s": sc.number("communication step", "s", 5e-4, gt=0.0, le=5e-3),
        "internal_step_s": keys.internal_step(5e-4),
        **keys.MESH_KEYS,
    }),
})


def step_response(runner, settings: dict, load: float, speed: float, spec: dict) -> dict:
    """F_y(t) after the step at one load; the steady F_y, the 63 % distance [m] and the free-rolling state."""
    st, sim = spec["step"], spec["simulation"]
    dt = sim["communication_step_s"]
    free = free_rolling(runner, settings, load, speed)
    stand = SteppedRig(runner, settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": free.axle_z, "speed": speed,
                                          "drive_torque": 0.0, "lateral_velocity": 0.0}, dt)
    vy = -speed * math.tan(math.radians(st["slip_angle_deg"]))
    n = round(st["duration_s"] / dt)
    t = np.arange(0, n + 1) * dt
    Fy = np.empty(n + 1)
    Fy[0] = stand.outputs["Fy"]
    for i in range(1, n + 1):
        Fy[i] = stand.step(lateral_velocity=vy)["Fy"]
    n_avg = max(1, round(st["steady_window_s"] / dt))
    steady = float(np.mean(Fy[-n_avg:]))
    target = 0.632 * steady
    k = int(np.argmax(Fy >= target))
    t63 = t[k - 1] + (target - Fy[k - 1]) / (Fy[k] - Fy[k - 1]) * dt if k > 0 else 0.0
    lag = 1.0 - Fy / steady
    area = float(np.sum(0.5 * (lag[1:] + lag[:-1])) * dt)           # int (1 - F_y / F_ss) dt, trapezoidal
    return {"t": t, "Fy": Fy, "steady": steady, "t63": float(t63), "first63": float(t63 * speed),
            "sigma": area * speed, "free": free}


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run the step at every load; writes ``<name>.csv`` (F_y(t) per load) and ``<name>.png``.

    Returns:
        JSON summary: ``loads_N``, ``relaxation_length_m`` (per load), the steady F_y, the 63 % times, the contact
        half lengths a (the brush's own lag length).
    """
    spec = sc.validate(spec, SCHEMA)
    rig, sim = spec["rig"], spec["simulation"]
    settings = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"]}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    runner = make_runner(backend)
    speed = rig["speed_kmh"] / 3.6
    loads = list(rig["loads_N"])
    res = [step_response(runner, settings, L, speed, spec) for L in loads]
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["time_s", "distance_m"] + [f"Fy_{L:g}N" for L in loads],
                [(t, t * speed, *(r["Fy"][i] for r in res)) for i, t in enumerate(res[0]["t"])])
    summary = {
        "backend": backend, "parameter_set": spec["parameter_set"], "speed_kmh": rig["speed_kmh"],
        "slip_angle_deg": spec["step"]["slip_angle_deg"], "loads_N": loads,
        "relaxation_length_m": [r["sigma"] for r in res],
        "distance_to_first_63_percent_m": [r["first63"] for r in res],
        "time_to_first_63_percent_s": [r["t63"] for r in res],
        "steady_Fy_N": [r["steady"] for r in res],
        "half_contact_length_m": [0.5 * r["free"].contact_length for r in res],
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary, res, speed)
    return summary


def summary_lines(s: dict) -> list[str]:
    head = [f"{s['scenario']} (lateral_relaxation, {s['backend']} backend, parameter set {s['parameter_set']}): "
            f"{fmt(s['slip_angle_deg'])} deg step at {s['speed_kmh']:g} km/h"]
    rows = list(zip(s["loads_N"], s["relaxation_length_m"], s["distance_to_first_63_percent_m"],
                    s["half_contact_length_m"], s["steady_Fy_N"]))
    return head + table_lines(("load [N]", "sigma [m]", "first 63 % [m]", "a [m]", "steady Fy [N]"), rows, digits=4)


def _plot(path, s, res, speed):
    plt = pyplot()
    fig, a = plt.subplots(figsize=(7, 4.5))
    for L, r in zip(s["loads_N"], res):
        line, = a.plot(r["t"] * speed, r["Fy"] / r["steady"], label=f"{L:g} N: sigma = {r['sigma']:.3f} m (dotted)")
        a.axvline(r["sigma"], color=line.get_color(), ls=":", lw=0.8)
    a.axhline(0.632, color="0.5", ls="--", lw=0.8)
    a.set_xlim(0, min(3.0, res[0]["t"][-1] * speed))
    a.set_xlabel("distance travelled after the step [m]")
    a.set_ylabel("Fy / steady Fy [-]")
    a.set_title(f"Lateral relaxation, {s['slip_angle_deg']:g} deg step, {s['speed_kmh']:g} km/h")
    a.grid(alpha=0.3)
    a.legend()
    fig.tight_layout()
    save_png(fig, path)
