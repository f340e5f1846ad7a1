"""Low-speed uniformity (LSU) drum test with radial run-out (thesis Ch. 4, Sec. 7.3).

The tire turns at 60 rpm on a drum (the drum's surface speed is omega R_e, R_e the free-rolling radius of the
uniform tire at the test load: :func:`drum_speed`); the axle is held at the height whose static load on the uniform tire
equals the test load (found on the model's own static deflection-force curve, Sec. 7.3); the run-out
profile (Eq. 4.119) rotates with the tire.  Several revolutions are simulated, the first ones (transient)
are discarded and the last full revolution is analysed at 256 samples per revolution
(:func:`tire_fmu.physics.runout.force_variation`: RFV/TFV after the 8th-order 12-harmonic Butterworth filter,
harmonics 1..12 as peak-to-peak amplitudes and phases).

Drum diameter: the thesis does not state it for the LSU machine; our default is 0.8545 m, the load-wheel
diameter of production uniformity machines (the 33.6 in road wheel of SAE J332 / ASTM F1806 set-ups);
it is a scenario parameter (``rig.drum_diameter_m``).
"""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path

import numpy as np

from ..simulation.backends import make_runner
from ..parameters import load_parameter_set
from ..physics.runout import AMPLITUDE_LAWS, DEFAULT_AMPLITUDE_LAW, runout_from_spec
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines
from .schema import ScenarioError
from .signals import force_variation

DEFAULT_DRUM_DIAMETER = 0.8545

#: The tables of the LSU rig, shared with the stochastic LSU (kind ``lsu_uq``).
TABLES = {
    "parameter_set": keys.parameter_set("thesis_205_55R16_ga"),
    "rig": sc.table("the uniformity machine", {
        "drum_diameter_m": keys.drum_diameter(DEFAULT_DRUM_DIAMETER),
        "rotation_rpm": sc.number("rotation speed of the tire", "rpm", 60.0, gt=0.0, le=600.0),
        "load_N": keys.load(3921.5, "test load (the axle height carries it on the uniform tire)"),
    }),
    "analysis": sc.table("the force-variation analysis (Sec. 4.2.2)", {
        "revolutions": sc.integer("revolutions simulated; the last one is analysed", 3, ge=1, le=1000),
        "samples_per_revolution": sc.integer("samples per revolution", 256, ge=8, le=65536),
        "lowpass_harmonic": sc.number("Butterworth cut-off in multiples of the rotation frequency", "", 12.0,
                                      gt=0.0, le=1000.0),
        "lowpass_order": sc.integer("Butterworth order", 8, ge=1, le=20),
    }),
    "simulation": sc.table("model settings", {
        "internal_step_s": keys.internal_step(),   # default: the sampling interval (lsu_settings)
        **keys.MESH_KEYS,
    }),
}

SCHEMA = sc.scenario("low-speed uniformity drum test with radial run-out (Ch. 4)", {
    **TABLES,
    "runout": sc.table("the tire's radial run-out", {
        "type": sc.string("run-out model", "none", choices=("none", "reconstructed", "harmonics", "csv")),
        "rroc_mm": sc.number("peak-to-peak run-out of the centre line RRoc", "mm", ge=0.0, le=10.0),
        "rroc1h_mm": sc.number("peak-to-peak of its first harmonic RRoc1H", "mm", ge=0.0, le=10.0),
        "seed": sc.integer("seed of the reconstructed harmonic superposition", ge=0),
        "amplitude_law": sc.string("amplitude law of orders 2-30 of the reconstruction (physics/runout.py)",
                                   DEFAULT_AMPLITUDE_LAW, choices=tuple(AMPLITUDE_LAWS)),
        "orders": sc.array(sc.integer("harmonic order", ge=1, le=1000), "harmonic orders", min_items=1),
        "peak_to_peak_mm": sc.array(sc.number("peak-to-peak amplitude", "mm", ge=0.0, le=10.0),
                                    "peak-to-peak amplitude of each order", min_items=1),
        "phases_deg": sc.array(sc.number("phase", "deg"), "phase of each order"),
        "path": sc.string("CSV file of the run-out (relative to the scenario file)"),
    }, requires={"type": {"reconstructed": ("rroc_mm", "rroc1h_mm", "seed"),
                          "harmonics": ("orders", "peak_to_peak_mm"), "csv": ("path",)}}),
})


def runout_spec(spec: dict) -> str:
    """The FMU ``rro_profile`` string of a scenario's [runout] table."""
    r = sc.validate(spec.get("runout", {}), SCHEMA.keys["runout"], ("runout",))
    kind = r["type"]
    if kind == "none":
        return ""
    if kind == "reconstructed":
        return (f"random:rroc={r['rroc_mm'] * 1e-3!r},rroc1h={r['rroc1h_mm'] * 1e-3!r},seed={r['seed']},"
                f"law={r['amplitude_law']}")
    if kind == "harmonics":
        phases = r.get("phases_deg", [0.0] * len(r["orders"]))
        if not len(r["orders"]) == len(r["peak_to_peak_mm"]) == len(phases):
            raise ScenarioError("[runout] orders, peak_to_peak_mm and phases_deg must have the same length")
        items = [f"{k}={pp * 1e-3!r}@{ph!r}" for k, pp, ph in zip(r["orders"], r["peak_to_peak_mm"], phases)]
        return "harmonics:" + ",".join(items)
    p = Path(r["path"])
    if not p.is_absolute() and "_path" in spec:
        p = Path(spec["_path"]).parent / p
    return str(p)


def lsu_settings(spec: dict) -> tuple[dict, dict]:
    """Model settings (FMU-style) and run settings of an LSU scenario (the tables of :data:`TABLES`, validated;
    a stochastic LSU scenario's other tables are left to its own schema)."""
    spec = sc.validate(spec, sc.Table(TABLES), partial=True)
    rig, ana, sim = spec["rig"], spec["analysis"], spec["simulation"]
    pset = spec["parameter_set"]
    params = load_parameter_set(pset, **{k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    rpm = rig["rotation_rpm"]
    omega = rpm * 2 * math.pi / 60.0
    spr = ana["samples_per_revolution"]
    if spr < 4 * ana["lowpass_harmonic"]:
        raise ScenarioError(f"[analysis] samples_per_revolution = {spr} must be at least 4 x lowpass_harmonic "
                            f"= {4 * ana['lowpass_harmonic']:g}")
    settings = {"parameter_set": pset, "drum_radius": rig["drum_diameter_m"] / 2,
                "rro_profile": runout_spec(spec) if "runout" in spec else "",
                # default internal step = the sampling interval (1/256 s at 60 rpm), as in the thesis
                # (Sec. 4.1.2); halving it changes the RFV by < 0.1 % (tests/test_uniformity.py)
                "internal_step": float(sim.get("internal_step_s", 1.0 / (rpm / 60.0) / spr))}
    for k in ("n_nodes", "n_modes"):
        if k in sim:
            settings[k] = int(sim[k])
    # first guess of the drum surface speed, omega R; evaluate_lsu sets it to omega R_e (drum_speed)
    run = {"speed": omega * params.R,
           "omega": omega, "rpm": rpm, "load": rig["load_N"],
           "revolutions": ana["revolutions"], "spr": spr,
           "lowpass_harmonic": ana["lowpass_harmonic"],
           "lowpass_order": ana["lowpass_order"], "free_radius": params.R + params.h0}
    return settings, run


def drum_speed(runner, settings: dict, run: dict, axle_z: float) -> float:
    """Drum surface speed [m/s] at which the uniform tire, axle held at ``axle_z``, turns freely at the test's spin
    ``run["omega"]``: omega R_e with R_e = V / Omega the free-rolling radius of the static start at the first guess
    ``run["speed"]`` (the brush slip's R_e(F_z), issue 24: 0.3252 m for the GA set at 3921.5 N, not R = 0.32 m).

    The analysis takes ``spr`` samples over 2 pi / omega as one revolution of the tire; at the first guess omega R the
    tire turned 1.6 % slower, each analysed second covered 0.984 revolution and RFV1H depended on where the window
    fell (37.24 N on the 3rd, 36.86 N on the 6th second) -- at omega R_e the 3rd and 6th revolutions agree to
    1e-3 N (37.089 N) and the tire turns at 60 rpm to 1e-5 (measured, lsu_60rpm).  R_e is independent of the
    speed at 2 m/s (the flexible ring's speed changes it by < 0.05 mm at 60 km/h), so one correction is exact.
    """
    omega = runner.static(dict(settings, rro_profile=""), axle_z, run["speed"])["omega"]
    return run["speed"] * run["omega"] / omega


def evaluate_lsu(settings: dict, run: dict, backend: str = "fmu", runner=None) -> dict:
    """One LSU evaluation: returns the metrics and the traces of the analysed revolution.

    Args:
        settings: model parameters (see :func:`lsu_settings`).
        run: run settings (see :func:`lsu_settings`).
        backend: ``"fmu"`` or ``"python"`` (ignored when ``runner`` is given).
        runner: the :class:`~tire_fmu.simulation.runner.Runner` to use (default: :func:`make_runner`).
    """
    runner = runner or make_runner(backend)
    # axle height from the uniform tire's static curve, then the drum speed that turns the tire at the test's spin
    # (the axle height at that speed differs by 4e-9 m: not searched again)
    z_a = runner.axle_height_for_load(dict(settings, rro_profile=""), run["load"], run["speed"])
    speed = drum_speed(runner, settings, run, z_a)
    period = 2 * math.pi / run["omega"]
    dt = period / run["spr"]
    n = run["revolutions"] * run["spr"]
    res = runner.simulate(settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": np.full(n, z_a),
                                     "speed": speed, "drive_torque": 0.0}, dt)
    last = slice(n - run["spr"] + 1, n + 1)     # samples at the end of steps of the last revolution
    fz = res["Fz"][last]
    fx = res["Fx"][last]
    rfv = force_variation(fz, lowpass_harmonic=run["lowpass_harmonic"], order=run["lowpass_order"])
    tfv = force_variation(fx, lowpass_harmonic=run["lowpass_harmonic"], order=run["lowpass_order"])
    return {"axle_z": z_a, "speed": speed, "time": res["time"][last], "Fz": fz, "Fx": fx, "rfv": rfv, "tfv": tfv,
            "dt": dt}


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run an LSU scenario; writes ``<name>.csv`` (the analysed revolution) and ``<name>.png``.

    Args:
        spec: the scenario (tables ``rig``, ``runout``, ``analysis``, ``simulation``; see :data:`SCHEMA`).
        out_dir: output folder.
        name: file stem of the outputs.
        backend: ``"fmu"`` or ``"python"``.

    Returns:
        JSON-serialisable summary: RFV/TFV, their harmonics as peak-to-peak amplitudes, the run-out, the
        ``files`` written.
    """
    spec = sc.validate(spec, SCHEMA)
    settings, runp = lsu_settings(spec)
    t0 = time.perf_counter()
    ev = evaluate_lsu(settings, runp, backend)
    wall = time.perf_counter() - t0
    prof = runout_from_spec(settings["rro_profile"])
    # run-out under the contact centre over the analysed revolution: the material angle at the bottom
    # node is -psi (psi = omega t, the belt's rotation), see coupled.CoupledTireModel._belt_angle_runout
    psi = runp["omega"] * ev["time"]
    rro = prof(np.mod(-psi, 2 * np.pi)) if prof is not None else np.zeros_like(psi)
    rfv, tfv = ev["rfv"], ev["tfv"]
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    with csv_path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "runout_under_contact_m", "Fz_N", "Fz_filtered_N", "Fx_N", "Fx_filtered_N"])
        w.writerows(np.column_stack([ev["time"], rro, ev["Fz"], rfv.filtered, ev["Fx"], tfv.filtered]).tolist())
    _plot(png_path, ev, rro, rfv, tfv, runp)
    return {
        "backend": backend,
        "parameter_set": settings["parameter_set"],
        "rro_profile": settings["rro_profile"],
        "load_N": runp["load"],
        "rotation_rpm": runp["rpm"],
        "drum_diameter_m": 2 * settings["drum_radius"],
        "axle_height_m": ev["axle_z"],
        "RRoc_mm": (prof.peak_to_peak() * 1e3) if prof is not None else 0.0,
        "RRoc1H_mm": (prof.first_harmonic_peak_to_peak() * 1e3) if prof is not None else 0.0,
        "RFV_N": rfv.peak_to_peak,
        "RFV1H_N": rfv.first_harmonic,
        "Fz_mean_N": rfv.mean,
        "harmonics_N": rfv.harmonics_pp.tolist(),
        "harmonics_phase_rad": rfv.harmonics_phase.tolist(),
        "TFV_N": tfv.peak_to_peak,
        "TFV1H_N": tfv.first_harmonic,
        "Fx_mean_N": tfv.mean,
        "tfv_harmonics_N": tfv.harmonics_pp.tolist(),
        "revolutions_simulated": runp["revolutions"],
        "samples_per_revolution": runp["spr"],
        "wall_s": wall,
        "files": files_written(csv_path, png_path),
    }


def summary_lines(s: dict) -> list[str]:
    """The human summary of an LSU run: conditions, force variations and their harmonics (peak-to-peak)."""
    head = (f"{s['scenario']} (lsu, {s['backend']} backend): {s['load_N']:g} N at {s['rotation_rpm']:g} rpm on a "
            f"{s['drum_diameter_m']:g} m drum, run-out RRoc {fmt(s['RRoc_mm'])} mm (RRoc1H {fmt(s['RRoc1H_mm'])} mm), "
            f"parameter set {s['parameter_set']}")
    rows = [("RFV / RFV1H (radial)", fmt([s["RFV_N"], s["RFV1H_N"]]), "N"),
            ("TFV / TFV1H (tractive)", fmt([s["TFV_N"], s["TFV1H_N"]]), "N"),
            ("mean Fz / Fx", fmt([s["Fz_mean_N"], s["Fx_mean_N"]]), "N"),
            ("axle height", fmt(s["axle_height_m"]), "m"),
            ("Fz harmonics 1-12, peak-to-peak", " ".join(fmt(v, 3) for v in s["harmonics_N"]), "N"),
            ("Fx harmonics 1-12, peak-to-peak", " ".join(fmt(v, 3) for v in s["tfv_harmonics_N"]), "N"),
            ("wall time", fmt(s["wall_s"]), "s")]
    return [head] + table_lines(("quantity", "value", "unit"), rows)


def _plot(path, ev, rro, rfv, tfv, runp):
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5.2))
    angle = np.arange(len(ev["Fz"])) * 360.0 / runp["spr"]
    a1.plot(angle, ev["Fz"] - rfv.mean, color="0.6", lw=0.8, label="Fz - mean (raw)")
    a1.plot(angle, rfv.filtered - rfv.mean, "k-", label=f"Fz - mean, filtered (RFV {rfv.peak_to_peak:.1f} N p-p)")
    a1.set_xlabel("rotation angle over the analysed revolution [deg]")
    a1.set_ylabel("radial force variation [N]")
    b = a1.twinx()
    b.plot(angle, rro * 1e3, "r--", lw=1.0, label="run-out under the contact [mm] (right axis)")
    b.set_ylabel("radial run-out [mm]", color="r")
    handles = a1.get_legend_handles_labels()[0] + b.get_legend_handles_labels()[0]
    # one legend for both axes, below the plot: it covers no data
    a1.legend(handles, [h.get_label() for h in handles], loc="upper center", bbox_to_anchor=(0.5, -0.14),
              ncol=2, fontsize=8, frameon=False)
    a1.set_title("RFV and radial run-out (cf. Fig. 4.4)")
    k = np.arange(1, len(rfv.harmonics_pp) + 1)
    a2.bar(k - 0.2, rfv.harmonics_pp, width=0.4, label="Fz (RFV harmonics)")
    a2.bar(k + 0.2, tfv.harmonics_pp, width=0.4, label="Fx (TFV harmonics)")
    a2.set_xlabel("harmonic order")
    a2.set_ylabel("peak-to-peak amplitude [N] (as harmonics_N in the JSON)")
    a2.set_title(f"Harmonics, peak-to-peak (RFV1H {rfv.first_harmonic:.1f} N; cf. Fig. 4.5a)")
    a2.legend()
    a2.set_xticks(k)
    fig.tight_layout()
    save_png(fig, path)
