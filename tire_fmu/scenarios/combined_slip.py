"""Combined slip (issue 22): slip-ratio sweeps at fixed slip angles, F_x and F_y in one friction circle.

The rig is ``slip_sweep``'s (a PI controller on the rim spin through the FMU's ``drive_torque`` input holds the slip
ratio kappa = (R_e omega - V) / V, R_e = V / omega of free rolling at alpha = 0), with the slip angle held through
``lateral_velocity`` (V_y = -V tan alpha) and the axle at the free-rolling height of the load.  Each slip ratio is
ramped to, held for ``hold_s`` and averaged over its last ``average_s``.  The whole contact force shares one friction
circle: the brush shares it per tread element between the lateral deflection, the longitudinal one and the flexible
ring's nominal shear (``physics/out_of_plane.py``), and the in-plane tread force takes the footprint's
F_x / F_x^pure and the rest of the circle that the footprint's F_y leaves, lagged one communication step
(``physics/rigid_ring.py``'s ``combined_tread_force_kernel``), so the resultant sqrt(F_x^2 + F_y^2) stays at or below
mu(F_z, v_s) F_z and F_y falls as |kappa| grows (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Sec. 3.3).

The friction limit of each point is reported against the parameter set's mu (``resultant_over_mu_Fz_max``) and
against the friction law's mu(F_z, v_s) (``resultant_over_mu_law_Fz_max``, :mod:`tire_fmu.physics.friction`) at the
point's measured F_z and the combined sliding speed v_s = sqrt(V_sx^2 + V_y^2) the model's brushes take: the steady
contact slip velocity V_sx = V - R_e(F_z) omega with the effective rolling radius law R_e(F_z) of the brush slip
(:func:`tire_fmu.models.rolling_radius.rolling_radius_law`) and V_y = -V tan(alpha).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..models.rolling_radius import law, rolling_radius_law
from ..parameters import load_parameter_set
from ..physics.friction import friction_coefficient
from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines, write_table
from .rig import SteppedRig, free_rolling

SCHEMA = sc.scenario("combined slip: slip-ratio sweeps at fixed slip angles", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the rig (flat road)", {
        "load_N": keys.load(4000.0, "load"),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, gt=0.0, le=360.0),
    }),
    "slip": sc.table("the slip grid", {
        "slip_angles_deg": sc.array(sc.number("slip angle", "deg", ge=0.0, le=20.0), "slip angles",
                                    [2.0, 4.0, 8.0], min_items=1),
        "slip_ratios": sc.array(sc.number("slip ratio", "", ge=-0.5, le=0.5), "slip ratios of each sweep",
                                [-0.2, -0.1, -0.05, -0.02, 0.0, 0.02, 0.05, 0.1, 0.2], min_items=1),
        "hold_s": sc.number("time each slip is held", "s", 0.4, gt=0.0, le=10.0),
        "average_s": sc.number("averaging window at the end of each hold", "s", 0.02, gt=0.0, le=10.0),
        "ramp_rate": sc.number("rate at which the target slip ratio moves between points", "1/s", 1.0, gt=0.0,
                               le=100.0),
    }),
    "controller": sc.table("the PI spin controller on the drive torque", {
        "kp": sc.number("proportional gain", "N.m.s/rad", 600.0, gt=0.0, le=1e6),
        "ki": sc.number("integral gain", "N.m/rad", 2.0e5, ge=0.0, le=1e9),
    }),
    "simulation": sc.table("time stepping and model settings", {
        "communication_step_s": sc.number("communication step (controller sampling)", "s", 5e-4, gt=0.0, le=5e-3),
        "internal_step_s": keys.internal_step(5e-4),
        **keys.MESH_KEYS,
    }),
})


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run the sweeps; writes ``<name>.csv`` and ``<name>.png``.

    Returns:
        JSON summary: ``Fx_N``, ``Fy_N``, ``Fz_N`` (flat lists over all points, slip angle major), ``mu``, and per
        point ``slip_angle_deg``, ``slip_ratio`` (measured), ``slip_ratio_target``, ``mu_law`` (mu(F_z, v_s) of the
        friction law, module docstring), ``sliding_speed_m_per_s``; ``resultant_over_mu_Fz_max`` (against ``mu``)
        and ``resultant_over_mu_law_Fz_max`` (against ``mu_law``).
    """
    spec = sc.validate(spec, SCHEMA)
    rig, slip, ctl, sim = spec["rig"], spec["slip"], spec["controller"], spec["simulation"]
    settings = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"]}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    params = load_parameter_set(spec["parameter_set"])
    runner = make_runner(backend)
    speed, load, dt = rig["speed_kmh"] / 3.6, rig["load_N"], sim["communication_step_s"]
    free = free_rolling(runner, settings, load, speed)
    R_e = free.effective_rolling_radius
    n_hold, n_avg = round(slip["hold_s"] / dt), round(slip["average_s"] / dt)
    points = []
    for alpha in slip["slip_angles_deg"]:
        vy = -speed * math.tan(math.radians(alpha))
        stand = SteppedRig(runner, settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": free.axle_z,
                                              "speed": speed, "drive_torque": 0.0, "lateral_velocity": vy}, dt)
        integral, now = 0.0, 0.0
        for target in slip["slip_ratios"]:
            n_ramp = math.ceil(abs(target - now) / slip["ramp_rate"] / dt)
            rows = []
            for i in range(n_ramp + n_hold):
                k_set = target if i >= n_ramp else now + (target - now) * (i + 1) / n_ramp
                e = speed * (1.0 + k_set) / R_e - stand.outputs["omega"]
                integral += e * dt
                o = stand.step(drive_torque=ctl["kp"] * e + ctl["ki"] * integral)
                if i >= n_ramp + n_hold - n_avg:
                    rows.append((R_e * o["omega"] / speed - 1.0, o["Fx"], o["Fy"], o["Fz"], o["Mz"], o["omega"]))
            now = target
            m = np.mean(np.array(rows), axis=0)
            points.append({"alpha_deg": alpha, "target": target, "slip": float(m[0]), "Fx": float(m[1]),
                           "Fy": float(m[2]), "Fz": float(m[3]), "Mz": float(m[4]),
                           **_friction_law(params, speed, vy, float(m[3]), float(m[5]))})
    resultant = [math.hypot(p["Fx"], p["Fy"]) / (params.mu * p["Fz"]) for p in points]
    resultant_law = [math.hypot(p["Fx"], p["Fy"]) / (p["mu_law"] * p["Fz"]) for p in points]
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["slip_angle_deg", "slip_ratio_target", "slip_ratio", "Fx_N", "Fy_N", "Fz_N", "Mz_Nm"],
                [(p["alpha_deg"], p["target"], p["slip"], p["Fx"], p["Fy"], p["Fz"], p["Mz"]) for p in points])
    summary = {
        "backend": backend, "parameter_set": spec["parameter_set"], "speed_kmh": rig["speed_kmh"], "load_N": load,
        "mu": params.mu,
        "slip_angle_deg": [p["alpha_deg"] for p in points],
        "slip_ratio_target": [p["target"] for p in points],
        "slip_ratio": [p["slip"] for p in points],
        "Fx_N": [p["Fx"] for p in points], "Fy_N": [p["Fy"] for p in points], "Fz_N": [p["Fz"] for p in points],
        "Mz_Nm": [p["Mz"] for p in points],
        "mu_law": [p["mu_law"] for p in points],
        "sliding_speed_m_per_s": [p["v_s"] for p in points],
        "resultant_over_mu_Fz_max": max(resultant),
        "resultant_over_mu_law_Fz_max": max(resultant_law),
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary)
    return summary


def _friction_law(params, speed: float, vy: float, Fz: float, omega: float) -> dict:
    """{"mu_law": mu(F_z, v_s) [-], "v_s": v_s [m/s]} of the friction law at the point's load F_z [N] and spin omega
    [rad/s] (module docstring: v_s = hypot(V - R_e(F_z) omega, V_y))."""
    v_s = math.hypot(speed - float(law(Fz, *rolling_radius_law(params))) * omega, vy)
    mu = friction_coefficient(params.mu, params.mu_kinetic_ratio, params.mu_decay_speed, params.mu_load_slope,
                              params.F_z0, Fz, v_s).mu
    return {"mu_law": float(mu), "v_s": float(v_s)}


def summary_lines(s: dict) -> list[str]:
    head = [f"{s['scenario']} (combined_slip, {s['backend']} backend, parameter set {s['parameter_set']}): "
            f"{fmt(s['load_N'])} N, {s['speed_kmh']:g} km/h, mu = {fmt(s['mu'])}, "
            f"max sqrt(Fx^2 + Fy^2) / (mu Fz) = {s['resultant_over_mu_Fz_max']:.4f}, "
            f"/ (mu(Fz, v_s) Fz) = {s['resultant_over_mu_law_Fz_max']:.6f}"]
    rows = list(zip(s["slip_angle_deg"], s["slip_ratio"], s["Fx_N"], s["Fy_N"]))
    return head + table_lines(("alpha [deg]", "kappa [-]", "Fx [N]", "Fy [N]"), rows, digits=4)


def _plot(path, s):
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5))
    al = np.array(s["slip_angle_deg"])
    for alpha in sorted(set(s["slip_angle_deg"])):
        k = al == alpha
        kap = np.array(s["slip_ratio"])[k]
        Fx, Fy = np.array(s["Fx_N"])[k], np.array(s["Fy_N"])[k]
        a1.plot(kap, Fy, "o-", ms=3, label=f"alpha = {alpha:g} deg")
        a2.plot(Fx, Fy, "o-", ms=3, label=f"alpha = {alpha:g} deg")
    th = np.linspace(0, math.pi, 100)
    R = s["mu"] * s["load_N"]
    a2.plot(R * np.cos(th), R * np.sin(th), "--", color="0.5", lw=0.8, label="mu Fz")
    a1.set_xlabel("slip ratio kappa [-]")
    a1.set_ylabel("Fy [N]")
    a1.set_title(f"Lateral force against the slip ratio, {s['load_N']:g} N")
    a2.set_xlabel("Fx [N]")
    a2.set_ylabel("Fy [N]")
    a2.set_title("Friction circle")
    a2.set_aspect("equal")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend()
    fig.tight_layout()
    save_png(fig, path)
