"""TYDEX-style steady longitudinal slip sweep (issue 12): F_x against the slip ratio at several loads.

The rig (the TYDEX C-axis system and the practical slip kappa = -(V - R_e Omega) / V of Pacejka, Tire and
Vehicle Dynamics, 3rd ed. 2012, Ch. 1): the tire rolls at a constant speed V over a flat road;
the slip ratio

    kappa = (R_e omega - V) / V,   R_e = V / omega_0 (the free-rolling effective rolling radius at that load),

is set by **controlling the wheel spin through the FMU's drive_torque input**: the master runs a PI
controller on the rim spin, T_k = K_p e_k + K_i sum_j e_j dt with e = V (1 + kappa*) / R_e - omega, one
communication step at a time (:class:`.rig.SteppedRig`).  Why a spin controller and not a torque sweep:

- a torque fixes the slip only where F_x(kappa) still rises; past the friction limit the brush force is
  flat or falls (|F_x| = mu(F_z, v_s) F_z, ``physics/longitudinal.py``, ``physics/friction.py``) and no torque
  holds a slip there -- the wheel spins up or locks (the model's steady state reports this as a friction-limit error).  A slip-controlled
  rig (as the TYDEX measurements are run) holds any slip; the controller's gain K_p is the stiffness the
  tire no longer provides in full sliding;
- the FMU has no spin input, and should not: a wheel's spin is the vehicle's state.

Each slip of the grid is approached with a ramp of the target (``ramp_rate``), held for ``hold_s`` and
averaged over its last ``average_s``.  The hold must outlast the tire's longitudinal relaxation: the rim
force k_bx dx follows the tread force with the time constant C_x / (k_bx V) (the slip acts as a damper
C_x / V on the belt's fore-aft motion), 29 ms at 6 kN and 60 km/h; with the PI the slowest settling is
39 ms there, so the default hold of 0.6 s leaves < 1e-3 N. F_z is held at the load by a slow integral controller on the axle
height (``load_control``, time constant ``load_time_constant_s``), as a TYDEX rig holds the load -- without
it, the belt's fore-aft displacement under F_x changes F_z by up to 2 % at fixed axle height.  The slip is
reported as measured (the mean of (R_e omega - V) / V over the window; the PI leaves no steady error).

After the grid the rig brakes to the locked wheel (``locked``, kappa = -1: the spin target 0) and reports
``Fx_locked_over_peak`` = |F_x(-1)| / the largest |F_x| of the grid's braking side, per load (issue 24; field
0.6-0.9, MF 6.1 0.71-0.72): the fall past the peak comes from the friction law's sliding-speed decay.

The slip stiffness dF_x/dkappa at kappa = 0 is taken from extra points at +-h and +-2h (``stiffness_slips``)
by Richardson extrapolation of the secants S(h) = (F(h) - F(-h)) / (kappa(h) - kappa(-h)): S(h) = C (1 +
c h + O(h^2)) (the brush force's first-order fall-off, 1 - |z|), so C = 2 S(h) - S(2h) + O(h^2).  The
default h = 2.5e-4 keeps the brush state F_s on the side of its free-rolling value F_s0 > 0 (it balances
the ring's nominal force F_cx < 0): where F_s changes sign, at kappa ~ -F_s0 / C_x ~ -0.001, the friction
limit mu F_z - sgn(F_s) F_cx jumps and a wider secant would average over the kink.  The model's closed form
at free rolling is C_x R / R_e (1 - |z_0|)^2 with C_x = k_tx 2 a^2 (Eq. 3.107) -- see the test.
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
from .rig import SteppedRig, free_rolling, tangent_stiffness
from .schema import ScenarioError

SCHEMA = sc.scenario("TYDEX-style steady longitudinal slip sweep", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the slip rig (flat road)", {
        "loads_N": sc.array(keys.load(description="load"), "loads", [2000.0, 4000.0, 6000.0], min_items=1),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, gt=0.0, le=360.0),
        "load_control": sc.flag("hold F_z at the load with an integral controller on the axle height", True),
        "load_time_constant_s": sc.number("time constant of the load control", "s", 0.02, gt=0.0, le=10.0),
    }),
    "slip": sc.table("the slip grid", {
        "min": sc.number("smallest slip ratio", "", -0.2, ge=-0.9, lt=0.0),
        "max": sc.number("largest slip ratio", "", 0.2, gt=0.0, le=0.9),
        "step": sc.number("spacing of the grid", "", 0.01, gt=0.0, le=0.5),
        "stiffness_slips": sc.array(sc.number("slip", "", gt=0.0, le=0.05),
                                    "h and 2h of the slip-stiffness points +-h, +-2h", [2.5e-4, 5e-4],
                                    min_items=2, max_items=2),
        "hold_s": sc.number("time each slip is held", "s", 0.6, gt=0.0, le=10.0),
        "average_s": sc.number("averaging window at the end of each hold", "s", 0.025, gt=0.0, le=10.0),
        "ramp_rate": sc.number("rate at which the target slip moves between points", "1/s", 1.0, gt=0.0, le=100.0),
        "locked": sc.flag("after the grid, brake to the locked wheel (kappa = -1, omega = 0) and report F_x there "
                          "over the braking peak (issue 24)", True),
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


def slip_grid(slip: dict) -> list[float]:
    """The slip ratios of the sweep, ``min`` .. ``max`` by ``step`` (ends included, rounded to 1e-12).

    Raises:
        ScenarioError: fewer than 3 points, or a grid without kappa = 0 between its ends.
    """
    n = math.floor((slip["max"] - slip["min"]) / slip["step"] + 1e-9) + 1
    grid = [round(slip["min"] + i * slip["step"], 12) for i in range(n)]
    if n < 3:
        raise ScenarioError(f"[slip] min/max/step give {n} points; need at least 3")
    return grid


def _visit_order(grid: list[float], h: list[float], locked: bool = False) -> list[tuple[str, float]]:
    """(role, target) in the order the rig visits them: the stiffness points around free rolling first, then
    the grid from its smallest slip up (small steps, so the transients between points stay small), then (if
    ``locked``) the locked wheel kappa = -1."""
    h1, h2 = h
    return ([("stiffness", k) for k in (-h1, h1, -h2, h2)] + [("grid", k) for k in grid]
            + ([("locked", -1.0)] if locked else []))


def sweep_load(runner, settings: dict, load: float, speed: float, spec: dict, progress: str | None = None) -> dict:
    """The slip sweep at one load: free rolling, then the controlled slips (module docstring).

    Args:
        runner: the backend's runner.
        settings: model parameters.
        load: F_z [N]; speed: V [m/s].
        spec: the validated scenario (tables ``rig``, ``slip``, ``controller``, ``simulation``).
        progress: label of a progress bar on stderr (None: none).

    Returns:
        ``{"free": FreeRolling, "grid": [...], "stiffness": [...]}``, each point a dict with the target and
        measured slip, F_x, F_z, M_y, the drive torque and the axle height (window means).
    """
    rig, slip, ctl, sim = spec["rig"], spec["slip"], spec["controller"], spec["simulation"]
    dt = sim["communication_step_s"]
    free = free_rolling(runner, settings, load, speed)
    R_e = free.effective_rolling_radius
    k_z = tangent_stiffness(runner, settings, free.axle_z, speed)
    gain_z = 1.0 / (k_z * rig["load_time_constant_s"]) if rig["load_control"] else 0.0
    stand = SteppedRig(runner, settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": free.axle_z,
                                          "speed": speed, "drive_torque": 0.0}, dt)
    n_hold, n_avg = round(slip["hold_s"] / dt), round(slip["average_s"] / dt)
    if not 1 <= n_avg <= n_hold:
        raise ScenarioError(f"[slip] average_s = {slip['average_s']:g} s must be between one communication step "
                            f"and hold_s = {slip['hold_s']:g} s")
    order = _visit_order(slip_grid(slip), list(slip["stiffness_slips"]), slip["locked"])
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(order), desc=progress, unit="slip", leave=False, mininterval=0.5)
    integral, z, kappa_now = 0.0, free.axle_z, 0.0
    out = {"free": free, "grid": [], "stiffness": [], "locked": []}
    try:
        for role, target in order:
            n_ramp = math.ceil(abs(target - kappa_now) / slip["ramp_rate"] / dt)
            rows = []
            for i in range(n_ramp + n_hold):
                # target ramps linearly from the previous slip, then holds
                k_set = target if i >= n_ramp else kappa_now + (target - kappa_now) * (i + 1) / n_ramp
                e = speed * (1.0 + k_set) / R_e - stand.outputs["omega"]
                integral += e * dt
                torque = ctl["kp"] * e + ctl["ki"] * integral
                z += gain_z * (stand.outputs["Fz"] - load) * dt      # integral load control on the axle height
                o = stand.step(drive_torque=torque, axle_z=z)
                if i >= n_ramp + n_hold - n_avg:
                    rows.append((R_e * o["omega"] / speed - 1.0, o["Fx"], o["Fz"], o["My"], torque, z))
            kappa_now = target
            m = np.mean(np.array(rows), axis=0)
            out[role].append({"target": target, "slip": float(m[0]), "Fx": float(m[1]), "Fz": float(m[2]),
                              "My": float(m[3]), "torque": float(m[4]), "axle_z": float(m[5]),
                              "Fx_sd": float(np.std([r[1] for r in rows]))})
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return out


def slip_stiffness(points: list[dict]) -> float:
    """dF_x/dkappa at kappa = 0 [N] from the points -h, h, -2h, 2h (Richardson, module docstring)."""
    m1, p1, m2, p2 = points

    def secant(a, b):
        return (b["Fx"] - a["Fx"]) / (b["slip"] - a["slip"])

    return 2.0 * secant(m1, p1) - secant(m2, p2)


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run the slip sweep at every load; writes ``<name>.csv`` (every point) and ``<name>.png``.

    Args:
        spec: the scenario (tables ``rig``, ``slip``, ``controller``, ``simulation``; see :data:`SCHEMA`).
        out_dir: output folder.
        name: file stem of the outputs.
        backend: ``"fmu"`` or ``"python"``.

    Returns:
        JSON-serialisable summary: ``loads_N``, ``mu``, ``slip_ratio`` (the grid), ``Fx_N`` (one list per
        load), ``slip_stiffness_N`` and ``Fx_peak_N`` (per load), the measured slips, F_z and the ``files``.
    """
    spec = sc.validate(spec, SCHEMA)
    rig, sim = spec["rig"], spec["simulation"]
    settings = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"]}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    params = load_parameter_set(spec["parameter_set"])
    runner = make_runner(backend)
    speed = rig["speed_kmh"] / 3.6
    loads = list(rig["loads_N"])
    grid = slip_grid(spec["slip"])
    results = [sweep_load(runner, settings, L, speed, spec, progress=f"{name} {L:g} N") for L in loads]
    Fx = [[p["Fx"] for p in r["grid"]] for r in results]
    stiffness = [slip_stiffness(r["stiffness"]) for r in results]
    peak = [max(abs(f) for f in row) for row in Fx]
    # the braking peak (kappa < 0 of the grid) and the locked wheel (issue 24: MF 6.1 gives F(-1) / peak 0.71-0.72)
    brake_peak = [max(abs(p["Fx"]) for p in r["grid"] if p["target"] < 0) for r in results]
    locked = [r["locked"][0]["Fx"] if r["locked"] else None for r in results]
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["load_N", "role", "slip_target", "slip_measured", "Fx_N", "Fz_N", "My_Nm",
                           "drive_torque_Nm", "axle_height_m", "Fx_sd_in_window_N"],
                [(L, role, p["target"], p["slip"], p["Fx"], p["Fz"], p["My"], p["torque"], p["axle_z"], p["Fx_sd"])
                 for L, r in zip(loads, results) for role in ("stiffness", "grid", "locked") for p in r[role]])
    summary = {
        "backend": backend,
        "parameter_set": spec["parameter_set"],
        "speed_kmh": rig["speed_kmh"],
        "loads_N": loads,
        "mu": params.mu,
        "friction_law": {k: getattr(params, k) for k in ("mu_kinetic_ratio", "mu_decay_speed", "mu_load_slope",
                                                         "F_z0")},
        "slip_ratio": grid,
        "Fx_N": Fx,
        "slip_stiffness_N": stiffness,
        "Fx_peak_N": peak,
        "slip_stiffness_per_load": [c / L for c, L in zip(stiffness, loads)],
        "Fx_peak_over_Fz": [f / L for f, L in zip(peak, loads)],
        "Fx_braking_peak_N": brake_peak,
        "Fx_locked_N": locked,
        "Fx_locked_over_peak": [None if f is None else abs(f) / b for f, b in zip(locked, brake_peak)],
        "slip_ratio_measured": [[p["slip"] for p in r["grid"]] for r in results],
        "slip_error_max": max(abs(p["slip"] - p["target"]) for r in results for p in r["grid"]),
        "Fz_N": [[p["Fz"] for p in r["grid"]] for r in results],
        "drive_torque_Nm": [[p["torque"] for p in r["grid"]] for r in results],
        "effective_rolling_radius_m": [r["free"].effective_rolling_radius for r in results],
        "free_rolling_Fx_N": [r["free"].Fx for r in results],
        "contact_length_mm": [r["free"].contact_length * 1e3 for r in results],
        "load_control": rig["load_control"],
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary: per load the slip stiffness, the peak force and the effective rolling radius."""
    head = [(f"{s['scenario']} (slip_sweep, {s['backend']} backend, parameter set {s['parameter_set']}): "
            f"{s['speed_kmh']:g} km/h, slip {fmt(s['slip_ratio'][0])} .. {fmt(s['slip_ratio'][-1])} "
            f"({len(s['slip_ratio'])} points), mu = {fmt(s['mu'])}, largest slip error {s['slip_error_max']:.1e}")]
    rows = list(zip(s["loads_N"], s["slip_stiffness_N"], s["slip_stiffness_per_load"], s["Fx_peak_N"],
                    s["Fx_peak_over_Fz"], ["-" if r is None else r for r in s["Fx_locked_over_peak"]],
                    s["effective_rolling_radius_m"]))
    return head + table_lines(("load [N]", "dFx/dkappa [N]", "/ Fz [-]", "peak |Fx| [N]", "/ Fz [-]",
                               "locked / peak [-]", "R_e [m]"), rows, digits=5)


def _plot(path, s):
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5))
    k = np.array(s["slip_ratio"])
    for L, F, C in zip(s["loads_N"], s["Fx_N"], s["slip_stiffness_N"]):
        line, = a1.plot(k, np.array(F) / 1e3, "o-", ms=3, label=f"{L:g} N")
        lim = 0.6 * max(abs(f) for f in F) / C
        kk = np.linspace(-lim, lim, 3)
        F0 = F[int(np.argmin(np.abs(k)))]                      # F_x at the grid's slip nearest 0
        a1.plot(kk, (F0 + C * kk) / 1e3, ":", color=line.get_color(), lw=1)
        a2.plot(k, np.array(F) / L, "o-", ms=3, color=line.get_color(), label=f"{L:g} N")
    a1.set_xlabel("slip ratio kappa = (R_e omega - V) / V [-]")
    a1.set_ylabel("Fx [kN]")
    a1.set_title(f"Longitudinal force, {s['speed_kmh']:g} km/h (dotted: slope at kappa = 0)")
    a2.axhline(s["mu"], color="0.5", ls="--", lw=0.8, label=f"+- mu = {s['mu']:g}")
    a2.axhline(-s["mu"], color="0.5", ls="--", lw=0.8)
    a2.set_xlabel("slip ratio kappa [-]")
    a2.set_ylabel("Fx / Fz [-]")
    a2.set_title("Normalised by the load")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend()
    fig.tight_layout()
    save_png(fig, path)
