"""High-speed uniformity (HSU) drum test (issue 24, item 5; the thesis's outlook, Sec. 8.3 and Ch. 4).

The tire of the LSU test (:mod:`.lsu`: the same machine -- the thesis ran its LSU on the "High-Speed Uniformity Test
Machine", Sec. 4.1 --, drum, load, run-out) turns at 20-150 km/h with a static mass imbalance of its belt (the FMU
parameters ``imbalance`` = m e [kg.m] and ``imbalance_angle``, :func:`tire_fmu.physics.rigid_ring.imbalance_kernel`)
on top of its radial run-out.  The axle is held at the height that carries the load on the uniform tire at each
speed; after ``settle_s`` the last ``revolutions`` revolutions are analysed as the LSU's (the 12-harmonic
Butterworth filter of :func:`.signals.force_variation`), at ``samples_per_revolution`` of the tire's steady spin.
Reported against speed: the first harmonics RFV1H (F_z) and TFV1H (F_x), peak-to-peak as the LSU's, the peak-to-peak
RFV / TFV, and the rigid ring's modes with the axle held (the linearised model at each speed); a first harmonic
meets a mode where Omega / 2 pi equals its frequency, which the plot marks (the belt's rotation mode on the tread, 18-19 Hz for Table 3.4 and 25-27 Hz for the GA set at low
speed, is damped by the slip more and more with speed and is overdamped above ~110 km/h for the GA set, so the
first harmonic never meets it there; the vertical mode, 62-73 Hz, lies beyond any first harmonic; the plot gives
both).  TFV grows faster with speed than RFV, as Stutts et al. [46] of the thesis report.

Couple imbalance (two masses in planes a distance d apart, U_c = m e d [kg.m^2]) makes a moment of U_c Omega^2
about axes in the wheel plane: the in-plane model has no degree of freedom it acts on (its out-of-plane belt
dynamics are not driven by it), so the JSON gives the moment a rigid wheel on a held axle passes to the spindle,
``couple_moment_1H_Nm`` (amplitude), beside the model's forces.

Second routes (tests/scenarios/test_hsu.py): at the LSU's 60 rpm the scenario's evaluation reproduces the LSU
result; and the belt's force balance off its translational modes: the first harmonics of the spindle force minus
the contact force plus the belt's inertia equal the imbalance force U Omega^2.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..models.coupled import CoupledTireModel
from ..models.config import ModelConfig
from ..parameters import load_parameter_set
from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .lsu import DEFAULT_DRUM_DIAMETER, SCHEMA as LSU_SCHEMA, runout_spec
from .output import files_written, fmt, pyplot, save_png, table_lines, write_table
from .signals import force_variation

SCHEMA = sc.scenario("high-speed uniformity drum test: run-out and mass imbalance against speed", {
    "parameter_set": keys.parameter_set("thesis_205_55R16_ga"),
    "rig": sc.table("the uniformity machine", {
        "drum_diameter_m": keys.drum_diameter(DEFAULT_DRUM_DIAMETER),
        "load_N": keys.load(3921.5, "test load (the axle height carries it on the uniform tire)"),
        "speeds_kmh": sc.array(sc.number("drum surface speed", "km/h", gt=0.0, le=300.0),
                               "drum surface speeds", [20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 150.0, 180.0, 210.0], min_items=1),
    }),
    "imbalance": sc.table("the tire's mass imbalance", {
        "static_kg_m": sc.number("static imbalance m e of the belt (FMU parameter 'imbalance')", "kg.m", 0.005,
                                 ge=0.0, le=0.1),
        "angle_deg": sc.number("its angle on the belt from the top at rim angle 0", "deg", 0.0, ge=-360.0, le=360.0),
        "couple_kg_m2": sc.number("couple imbalance m e d (rigid-wheel moment only, see hsu.py)", "kg.m2", 5e-4,
                                  ge=0.0, le=0.1),
    }),
    "runout": LSU_SCHEMA.keys["runout"],
    "analysis": sc.table("the force-variation analysis (as the LSU's, Sec. 4.2.2)", {
        "settle_s": sc.number("time rolled before the analysed revolutions", "s", 0.3, ge=0.0, le=100.0),
        "revolutions": sc.integer("revolutions analysed (the last one is the LSU's analysis)", 1, ge=1, le=100),
        "samples_per_revolution": sc.integer("samples per revolution", 256, ge=16, le=65536),
        "lowpass_harmonic": sc.number("Butterworth cut-off in multiples of the rotation frequency", "", 12.0,
                                      gt=0.0, le=1000.0),
        "lowpass_order": sc.integer("Butterworth order", 8, ge=1, le=20),
    }),
    "simulation": sc.table("model settings", {
        "internal_step_s": keys.internal_step(),   # default: the sampling interval at each speed, as the LSU's
        **keys.MESH_KEYS,
    }),
})


def hsu_settings(spec: dict) -> dict:
    """The FMU settings of a (validated) HSU scenario, without the speed-dependent internal step."""
    rig, imb, sim = spec["rig"], spec["imbalance"], spec["simulation"]
    settings = {"parameter_set": spec["parameter_set"], "drum_radius": rig["drum_diameter_m"] / 2,
                "rro_profile": runout_spec(spec), "imbalance": float(imb["static_kg_m"]),
                "imbalance_angle": math.radians(imb["angle_deg"])}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    if "internal_step_s" in sim:
        settings["internal_step"] = float(sim["internal_step_s"])
    return settings


def first_harmonic(x: np.ndarray) -> complex:
    """The complex amplitude X_1 of the first harmonic of one revolution sampled uniformly, x ~ Re(X_1 e^{i theta}).

    Args:
        x: samples over exactly one revolution, shape (n,).
    """
    n = len(x)
    return complex(2.0 / n * np.sum(np.asarray(x) * np.exp(-2j * np.pi * np.arange(n) / n)))


def evaluate_speed(runner, settings: dict, speed: float, load: float, ana: dict) -> dict:
    """One speed of the HSU test: the analysed revolutions' traces, force variations and the spin.

    Args:
        runner: the backend's runner; settings: FMU settings (:func:`hsu_settings`).
        speed: drum surface speed [m/s]; load: test load [N]; ana: the validated [analysis] table.

    Returns:
        ``omega`` [rad/s] (steady spin), ``dt`` [s], ``axle_z`` [m], the last revolution's samples (``Fz``, ``Fx``,
        ``belt_x``, ``belt_z``) and its ``rfv``, ``tfv`` (:func:`.signals.force_variation`).
    """
    uniform = dict(settings, rro_profile="", imbalance=0.0)
    z_a = runner.axle_height_for_load(uniform, load, speed)
    omega = runner.static(uniform, z_a, speed)["omega"]           # the steady spin: a revolution is 2 pi / omega
    spr = ana["samples_per_revolution"]
    dt = 2.0 * math.pi / omega / spr
    run_settings = dict(settings)
    run_settings.setdefault("internal_step", dt)
    n = (math.ceil(ana["settle_s"] / (spr * dt)) + ana["revolutions"]) * spr
    res = runner.simulate(run_settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": np.full(n, z_a),
                                         "speed": speed, "drive_torque": 0.0}, dt)
    last = slice(n - spr + 1, n + 1)
    out = {k: res[k][last] for k in ("Fz", "Fx", "belt_x", "belt_z")}
    filt = {"lowpass_harmonic": ana["lowpass_harmonic"], "order": ana["lowpass_order"]}
    return {"omega": float(omega), "dt": dt, "axle_z": float(z_a), **out,
            "rfv": force_variation(out["Fz"], **filt), "tfv": force_variation(out["Fx"], **filt)}


def axle_held_modes(spec: dict, settings: dict, axle_z: float, speed: float) -> dict[str, float]:
    """Damped frequencies [Hz] of the rigid ring's vertical and belt-rotation modes with the axle held (a mode that
    is overdamped at that speed -- the rotation mode, whose slip damping grows with speed -- is left out).

    The linearised Python model (:meth:`CoupledTireModel.linearised_modes`, the same equations the FMU runs) on the
    drum at the test's axle height and speed.
    """
    params = load_parameter_set(spec["parameter_set"], **{k: settings[k] for k in ("n_nodes", "n_modes")
                                                          if k in settings})
    model = CoupledTireModel(params, ModelConfig(drum_radius=settings["drum_radius"]))
    modes = model.linearised_modes(axle_z, speed, rim="fixed")
    out = {}
    for m in modes:                                          # sorted by frequency: the lowest of each kind
        if m["dominant"] in ("vertical", "rotation_belt") and m["dominant"] not in out:
            out[m["dominant"]] = float(m["damped_frequency_Hz"])
    return out


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run the HSU sweep; writes ``<name>.csv`` (one row per speed) and ``<name>.png``; returns the JSON summary."""
    spec = sc.validate(spec, SCHEMA)
    settings = hsu_settings(spec)
    rig, imb, ana = spec["rig"], spec["imbalance"], spec["analysis"]
    runner = make_runner(backend)
    rows, modes = [], []
    for v_kmh in rig["speeds_kmh"]:
        ev = evaluate_speed(runner, settings, v_kmh / 3.6, rig["load_N"], ana)
        modes.append(axle_held_modes(spec, settings, ev["axle_z"], v_kmh / 3.6))
        w = ev["omega"]
        rows.append((v_kmh, w / (2 * math.pi), ev["rfv"].first_harmonic, ev["tfv"].first_harmonic,
                     ev["rfv"].peak_to_peak, ev["tfv"].peak_to_peak, imb["static_kg_m"] * w * w,
                     imb["couple_kg_m2"] * w * w))
    cols = list(zip(*rows))
    resonances = _resonances(rig["speeds_kmh"], cols[1], modes)
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["speed_kmh", "rotation_frequency_Hz", "RFV1H_N", "TFV1H_N", "RFV_N", "TFV_N",
                           "imbalance_force_N", "couple_moment_Nm"], rows)
    summary = {
        "backend": backend, "parameter_set": spec["parameter_set"], "rro_profile": settings["rro_profile"],
        "load_N": rig["load_N"], "drum_diameter_m": rig["drum_diameter_m"],
        "static_imbalance_kg_m": imb["static_kg_m"], "imbalance_angle_deg": imb["angle_deg"],
        "couple_imbalance_kg_m2": imb["couple_kg_m2"],
        "speeds_kmh": [float(v) for v in cols[0]], "rotation_frequency_Hz": list(cols[1]),
        "RFV1H_N": list(cols[2]), "TFV1H_N": list(cols[3]), "RFV_N": list(cols[4]), "TFV_N": list(cols[5]),
        # amplitudes (not peak-to-peak): the imbalance's centrifugal force U Omega^2 and the couple's moment
        "imbalance_force_N": list(cols[6]), "couple_moment_1H_Nm": list(cols[7]),
        "mode_frequencies_Hz": modes, "resonances": resonances,
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary)
    return summary


def _resonances(speeds, f1, modes) -> list[dict]:
    """The speed [km/h] at which the first harmonic's frequency meets each mode's: interpolated where the two cross
    within the sweep, else extrapolated (f_1 proportional to speed, the mode's frequency held) from the last speed at
    which the mode is oscillatory (``within_sweep`` false; ``overdamped_from_kmh``: the first speed after that one
    at which it is overdamped, or None)."""
    out = []
    for mode in ("rotation_belt", "vertical"):
        fm = np.array([m.get(mode, np.nan) for m in modes])
        have = np.flatnonzero(np.isfinite(fm))
        if not len(have):
            continue
        last = int(have[-1])
        over = float(speeds[last + 1]) if last + 1 < len(speeds) else None
        g = np.array(f1) - fm
        hit = None
        for k in range(last):
            if np.isfinite(g[k + 1]) and (g[k] <= 0.0 < g[k + 1] or g[k] < 0.0 <= g[k + 1]):
                v = speeds[k] + (speeds[k + 1] - speeds[k]) * (-g[k]) / (g[k + 1] - g[k])
                hit = {"speed_kmh": float(v), "frequency_Hz": float(fm[k] + (fm[k + 1] - fm[k]) * (-g[k]) /
                                                                     (g[k + 1] - g[k])), "within_sweep": True}
                break
        if hit is None:
            hit = {"speed_kmh": float(speeds[last] * fm[last] / f1[last]), "frequency_Hz": float(fm[last]),
                   "within_sweep": False}
        out.append({"mode": mode, **hit, "overdamped_from_kmh": over})
    return out


def summary_lines(s: dict) -> list[str]:
    """The human summary: one row per speed, then the resonances within the sweep."""
    head = (f"{s['scenario']} (hsu, {s['backend']} backend, parameter set {s['parameter_set']}): {s['load_N']:g} N on "
            f"a {s['drum_diameter_m']:g} m drum, static imbalance {s['static_imbalance_kg_m']:g} kg.m, run-out "
            f"{s['rro_profile'] or 'none'}")
    rows = [(fmt(v), fmt(f), fmt(r), fmt(t), fmt(u)) for v, f, r, t, u in
            zip(s["speeds_kmh"], s["rotation_frequency_Hz"], s["RFV1H_N"], s["TFV1H_N"], s["imbalance_force_N"])]
    res = "; ".join(f"{r['mode']} {r['frequency_Hz']:.1f} Hz at {r['speed_kmh']:.0f} km/h"
                    + ("" if r["within_sweep"] else " (beyond the sweep)")
                    + ("" if r["overdamped_from_kmh"] is None else f", overdamped from {r['overdamped_from_kmh']:g} km/h")
                    for r in s["resonances"])
    return [head] + table_lines(("speed [km/h]", "1H [Hz]", "RFV1H [N]", "TFV1H [N]", "U Omega^2 [N]"), rows) + [
        f"the first harmonic meets the modes: {res or 'none'}"]


def _plot(path, s):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8.5, 5))
    v = s["speeds_kmh"]
    ax.plot(v, s["RFV1H_N"], "ko-", label="RFV1H (Fz, peak-to-peak)")
    ax.plot(v, s["TFV1H_N"], "rs-", label="TFV1H (Fx, peak-to-peak)")
    ax.plot(v, 2.0 * np.array(s["imbalance_force_N"]), "b:", label="2 U Omega^2 (imbalance alone, peak-to-peak)")
    top = ax.get_ylim()[1]
    for r in s["resonances"]:
        if r["within_sweep"]:
            ax.axvline(r["speed_kmh"], color="0.4", ls="--")
            ax.annotate(f"{r['mode']} mode {r['frequency_Hz']:.1f} Hz = 1st harmonic", (r["speed_kmh"], top),
                        rotation=90, va="top", ha="right", fontsize=8)
        else:
            note = (f"overdamped from {r['overdamped_from_kmh']:.0f} km/h" if r["overdamped_from_kmh"] is not None
                    else "beyond the sweep")
            ax.annotate(f"{r['mode']} mode {r['frequency_Hz']:.1f} Hz: met at {r['speed_kmh']:.0f} km/h ({note})", (0.02, 0.95 - 0.05 * s["resonances"].index(r)), xycoords="axes fraction",
                        fontsize=8, color="0.3")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("first-harmonic force variation [N]")
    ax.set_title(f"High-speed uniformity, {s['load_N']:g} N: run-out + imbalance {s['static_imbalance_kg_m']:g} kg.m")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_png(fig, path)
