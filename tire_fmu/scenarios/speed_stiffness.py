"""Static deflection, vertical stiffness and effective rolling radius against speed and load (issue 12).

Two sweeps of the steady free-rolling state on a flat road (:func:`.rig.free_rolling`: the static,
steady-rolling equilibrium the model computes in initialisation mode, axle height searched for the load
at each speed):

- **speed sweep** at one load (4000 N at 0 / 30 / 60 / 90 / 120 km/h): the deflection (free radius minus
  axle height), the tangent vertical stiffness -dF_z/dz (:func:`.rig.tangent_stiffness`) and the effective
  rolling radius R_e = V / omega (undefined, reported as null, at standstill).  The ring's initial hoop
  tension carries the centrifugal part rho A R^2 Omega^2 of Eq. (2.11); in steady rolling it is largely
  balanced by the convective inertia of the belt flowing through the standing deformation, so the model's
  stiffness barely changes with speed (see the README's "Validation scenarios").
- **load sweep** at one speed (2-7 kN at 60 km/h): R_e beside the loaded radius.  The model's rolling
  radius is the footprint's kinematic R_e(F_z) (modelling choice 3 of :mod:`tire_fmu.models.coupled`,
  :mod:`tire_fmu.models.rolling_radius`, issue 24); the measured V / omega differs from it only by the steady
  slip that balances the rolling moments (a few 0.1 mm).  For
  comparison the summary carries a radial-tire reference: the effective-rolling-radius law of MF-Tyre 6.1
  (Besselink, Schmeitz, Pacejka, "An improved Magic Formula/Swift tyre model that can handle inflation
  pressure changes", Vehicle System Dynamics 48 (2010), Eq. 7; Pacejka, Tire and Vehicle Dynamics,
  3rd ed. 2012)

      R_e = R_0 - rho_0 [D_reff arctan(B_reff F_z / F_z0) + F_reff F_z / F_z0],

  with rho_0 = F_z0 / C_z the deflection at the nominal load F_z0 (here: this tire's deflection at the speed
  sweep's load) and the coefficients of the MF 6.1 example property file of MFeval (B_reff 6.217,
  D_reff 0.23778, F_reff 0.080544, a 255/55R20 radial tire): R_e lies 0.35-0.5 rho_0 below the free radius
  and drops with load by about 0.1 of the deflection's change -- the usual behaviour of a steel-belted
  radial tire, whose belt hardly stretches.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..parameters import load_parameter_set
from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines, write_table
from .rig import free_rolling, tangent_stiffness

#: Effective-rolling-radius law of the MF 6.1 example property file of MFeval (module docstring).
MF_REFF = {"B_reff": 6.217, "D_reff": 0.23778, "F_reff": 0.080544}

SCHEMA = sc.scenario("deflection, vertical stiffness and effective rolling radius against speed and load", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the speed sweep (flat road)", {
        "load_N": keys.load(4000.0),
        "speeds_kmh": sc.array(sc.number("rolling speed", "km/h", ge=0.0, le=360.0), "rolling speeds",
                               [0.0, 30.0, 60.0, 90.0, 120.0], min_items=1),
        "stiffness_step_mm": sc.number("half step of the central difference of the vertical stiffness", "mm",
                                       0.25, gt=0.0, le=2.0),
    }),
    "load_sweep": sc.table("effective rolling radius against load", {
        "loads_N": sc.array(keys.load(description="load"), "loads",
                            [2000.0, 3000.0, 4000.0, 5000.0, 6000.0, 7000.0], min_items=1),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, gt=0.0, le=360.0),
    }),
    "reference": sc.table("radial-tire reference law of the effective rolling radius (MF-Tyre 6.1)", {
        k: sc.number(f"MF coefficient {k}", "", v, ge=0.0) for k, v in MF_REFF.items()}),
    "simulation": sc.table("model settings", {"internal_step_s": keys.internal_step(5e-4), **keys.MESH_KEYS}),
})


def reference_effective_radius(loads, free_radius: float, nominal_deflection: float, nominal_load: float,
                               B_reff: float, D_reff: float, F_reff: float) -> np.ndarray:
    """MF-Tyre 6.1 effective rolling radius [m] at the loads ``loads`` [N] (module docstring).

    Args:
        loads: vertical loads F_z [N], any shape.
        free_radius: unloaded radius R_0 [m].
        nominal_deflection: rho_0 = F_z0 / C_z, the deflection at the nominal load [m] (> 0).
        nominal_load: F_z0 [N] (> 0).
        B_reff, D_reff, F_reff: the law's coefficients [-].
    """
    f = np.asarray(loads, dtype=float) / nominal_load
    return free_radius - nominal_deflection * (D_reff * np.arctan(B_reff * f) + F_reff * f)


def model_settings(spec: dict) -> dict:
    """FMU-style settings of a flat-road rig from a scenario's ``parameter_set`` and ``[simulation]``."""
    sim = spec["simulation"]
    settings = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"]}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    return settings


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run both sweeps; writes ``<name>.csv`` (speed sweep), ``<name>_load.csv`` (load sweep), ``<name>.png``.

    Args:
        spec: the scenario (tables ``rig``, ``load_sweep``, ``reference``, ``simulation``; see :data:`SCHEMA`).
        out_dir: output folder.
        name: file stem of the outputs.
        backend: ``"fmu"`` or ``"python"``.

    Returns:
        JSON-serialisable summary: ``speeds_kmh``, ``deflection_mm``, ``vertical_stiffness_N_per_mm``,
        ``effective_rolling_radius_m`` (speed sweep), ``load_sweep_*`` (load sweep) and the ``files`` written.
    """
    spec = sc.validate(spec, SCHEMA)
    rig, ls = spec["rig"], spec["load_sweep"]
    settings = model_settings(spec)
    runner = make_runner(backend)
    step = rig["stiffness_step_mm"] * 1e-3
    speeds = list(rig["speeds_kmh"])
    states = [free_rolling(runner, settings, rig["load_N"], v / 3.6) for v in speeds]
    stiff = [tangent_stiffness(runner, settings, s.axle_z, s.speed, step) for s in states]
    loads = list(ls["loads_N"])
    by_load = [free_rolling(runner, settings, L, ls["speed_kmh"] / 3.6) for L in loads]

    # the reference law, scaled to this tire: rho_0 = its deflection at the speed sweep's load and speed
    nominal = free_rolling(runner, settings, rig["load_N"], ls["speed_kmh"] / 3.6)
    R0 = nominal.free_radius
    ref = reference_effective_radius(loads, R0, nominal.deflection, rig["load_N"], **spec["reference"])
    re_load = [s.effective_rolling_radius for s in by_load]
    rl_load = [s.loaded_radius for s in by_load]

    csv_path, load_csv, png_path = out_dir / f"{name}.csv", out_dir / f"{name}_load.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["speed_kmh", "axle_height_m", "deflection_mm", "vertical_stiffness_N_per_mm",
                           "effective_rolling_radius_m", "Fz_N", "Fx_N", "contact_length_mm"],
                [(v, s.axle_z, s.deflection * 1e3, k / 1e3, s.effective_rolling_radius, s.Fz, s.Fx,
                  s.contact_length * 1e3) for v, s, k in zip(speeds, states, stiff)])
    write_table(load_csv, ["load_N", "loaded_radius_m", "effective_rolling_radius_m", "reference_mf61_m",
                           "deflection_mm", "contact_length_mm"],
                [(L, s.loaded_radius, s.effective_rolling_radius, r, s.deflection * 1e3, s.contact_length * 1e3)
                 for L, s, r in zip(loads, by_load, ref)])
    summary = {
        "backend": backend,
        "parameter_set": settings["parameter_set"],
        "load_N": rig["load_N"],
        "free_radius_m": R0,
        # the ring mean radius R (the contact's and the lever's radius, modelling choice 3 of models/coupled.py)
        "ring_radius_m": load_parameter_set(settings["parameter_set"]).R,
        "speeds_kmh": speeds,
        "axle_height_m": [s.axle_z for s in states],
        "deflection_mm": [s.deflection * 1e3 for s in states],
        "vertical_stiffness_N_per_mm": [k / 1e3 for k in stiff],
        "effective_rolling_radius_m": [s.effective_rolling_radius for s in states],
        "contact_length_mm": [s.contact_length * 1e3 for s in states],
        "stiffness_change_pct": 100.0 * (stiff[-1] - stiff[0]) / stiff[0],
        "load_sweep_speed_kmh": ls["speed_kmh"],
        "load_sweep_loads_N": loads,
        "load_sweep_loaded_radius_m": rl_load,
        "load_sweep_effective_rolling_radius_m": re_load,
        "load_sweep_deflection_mm": [s.deflection * 1e3 for s in by_load],
        "load_sweep_reference_effective_rolling_radius_m": ref.tolist(),
        "effective_rolling_radius_drop_mm": (re_load[0] - re_load[-1]) * 1e3,
        "loaded_radius_drop_mm": (rl_load[0] - rl_load[-1]) * 1e3,
        "reference_effective_rolling_radius_drop_mm": float(ref[0] - ref[-1]) * 1e3,
        "files": files_written(csv_path, png_path, load_csv=load_csv),
    }
    _plot(png_path, summary)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary: the speed sweep and the load sweep as two tables."""
    head = [(f"{s['scenario']} (speed_stiffness, {s['backend']} backend, parameter set {s['parameter_set']}): "
            f"{s['load_N']:g} N on a flat road, free radius {fmt(s['free_radius_m'])} m")]
    rows = [(v, d, k, "-" if r is None else f"{r:.5f}") for v, d, k, r in zip(
        s["speeds_kmh"], s["deflection_mm"], s["vertical_stiffness_N_per_mm"], s["effective_rolling_radius_m"])]
    head += table_lines(("speed [km/h]", "deflection [mm]", "stiffness [N/mm]", "R_e = V/omega [m]"), rows)
    head.append(f"effective rolling radius against load at {s['load_sweep_speed_kmh']:g} km/h "
                "(reference: MF-Tyre 6.1 law of a radial tire, scaled to this tire's deflection)")
    rows = [(L, f"{rl:.5f}", f"{re:.5f}", f"{rf:.5f}") for L, rl, re, rf in zip(
        s["load_sweep_loads_N"], s["load_sweep_loaded_radius_m"], s["load_sweep_effective_rolling_radius_m"],
        s["load_sweep_reference_effective_rolling_radius_m"])]
    head += table_lines(("load [N]", "loaded radius [m]", "R_e [m]", "reference R_e [m]"), rows)
    head.append(f"drop over the load range: loaded radius {fmt(s['loaded_radius_drop_mm'])} mm, R_e "
                f"{fmt(s['effective_rolling_radius_drop_mm'])} mm (reference "
                f"{fmt(s['reference_effective_rolling_radius_drop_mm'])} mm)")
    return head


def _plot(path, s):
    plt = pyplot()
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(15, 4.6))
    v = np.array(s["speeds_kmh"])
    a1.plot(v, s["deflection_mm"], "ko-", label="deflection")
    a1.set_xlabel("speed [km/h]")
    a1.set_ylabel("deflection at the axle [mm]")
    b = a1.twinx()
    b.plot(v, s["vertical_stiffness_N_per_mm"], "bs--", label="tangent stiffness")
    b.set_ylabel("vertical stiffness -dFz/dz [N/mm]", color="b")
    for ax, vals in ((a1, s["deflection_mm"]), (b, s["vertical_stiffness_N_per_mm"])):
        mid = float(np.mean(vals))
        span = max(float(np.ptp(vals)), 0.02 * abs(mid))       # a flat curve is drawn flat, not zoomed into noise
        ax.set_ylim(mid - span, mid + span)
    handles = a1.get_legend_handles_labels()[0] + b.get_legend_handles_labels()[0]
    a1.legend(handles, [h.get_label() for h in handles], loc="lower left")
    a1.set_title(f"Static deflection and stiffness at {s['load_N']:g} N")
    a1.grid(alpha=0.3)
    moving = [(x, r) for x, r in zip(v, s["effective_rolling_radius_m"]) if r is not None]
    if moving:
        a2.plot([x for x, _ in moving], [r * 1e3 for _, r in moving], "ko-", label="R_e = V / omega")
    a2.axhline(s["free_radius_m"] * 1e3, color="0.5", ls=":", label="free radius")
    a2.axhline(s["ring_radius_m"] * 1e3, color="r", ls="--", lw=0.8, label="belt radius R")
    a2.set_xlabel("speed [km/h]")
    a2.set_ylabel("radius [mm]")
    a2.set_title("Effective rolling radius against speed")
    a2.legend()
    a2.grid(alpha=0.3)
    L = np.array(s["load_sweep_loads_N"]) / 1e3
    a3.plot(L, np.array(s["load_sweep_loaded_radius_m"]) * 1e3, "bs-", label="loaded radius")
    a3.plot(L, np.array(s["load_sweep_effective_rolling_radius_m"]) * 1e3, "ko-", label="R_e = V / omega (model)")
    a3.plot(L, np.array(s["load_sweep_reference_effective_rolling_radius_m"]) * 1e3, "g^--",
            label="radial-tire reference (MF 6.1 law)")
    a3.axhline(s["free_radius_m"] * 1e3, color="0.5", ls=":", label="free radius")
    a3.axhline(s["ring_radius_m"] * 1e3, color="r", ls="--", lw=0.8, label="belt radius R")
    a3.set_xlabel("load [kN]")
    a3.set_ylabel("radius [mm]")
    a3.set_title(f"Radii against load at {s['load_sweep_speed_kmh']:g} km/h")
    a3.legend(fontsize=8)
    a3.grid(alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)
