"""Cleat on a drum, thesis Sec. 3.4.3 (Figs. 3.13-3.18): the axle is held at the height that carries the
target static load; the drum (2 m diameter) turns at the test speed and a rectangular cleat
(10 mm x 20 mm) on its surface passes through the footprint.

Summary: static/max/min vertical force, max/min longitudinal force, the largest spectral peak of Fz in
40-150 Hz and of Fx in 10-60 Hz after the cleat (Hann window, zero-padded FFT of the signal minus its
mean, from the cleat's arrival on), and the run's wall times [s] (:mod:`tire_fmu.simulation.runner`, "Timing"):

- ``instantiate_s``: the instantiation of the model instance for this run (FMU: reading the description,
  extraction, loading the binary and ``fmi2Instantiate`` with the bootstrap's imports); 0 when the run reuses
  the process's shared instance (a second scenario in one process).  A build of the FMU after a change of the
  sources is in none of these figures, only in ``wall_s``;
- ``initialise_s``: everything between the instance and the first step: the axle-height search for the load
  (static equilibria in initialisation mode) and the run's reset and initialisation (the static equilibrium at
  that height);
- ``stepping_s``: the stepping loop (inputs set, ``fmi2DoStep``, outputs read, per step);
- ``real_time_factor`` = ``stepping_s`` / ``simulated_s``, the definition ``tire-fmu bench`` uses for its cleat
  figure (which is the same code path, :func:`simulate_cleat`, repeated in one process: see
  :func:`tire_fmu.studies.bench.cleat_fmu_figures`);
- ``wall_s`` (added by :func:`tire_fmu.scenarios.run_scenario`): the whole scenario, files included.

``Fz_static_N`` is the mean of F_z before the tire first touches the cleat (issue 24, item 7): the undeformed
tire (free radius R_0, axle at height z_a above the road) reaches the cleat's top edge (height h) at
x_touch = sqrt(R_0^2 - (z_a - h)^2) ahead of the axle (flat-road geometry; the drum's curvature makes the touch
later, so the window is on the safe side), i.e. x_touch / V before ``arrival_s``; the window ends
:data:`STATIC_MARGIN_S` earlier still.  A run whose cleat is already under the tire at t = 0 (a low speed with an
early ``arrival_s``: at 3 km/h the 10 mm cleat is touched 0.15 s before it reaches the axle) has no static window
and is refused with the ``arrival_s`` it needs.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np

from ..parameters import load_parameter_set
from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines
from .schema import REQUIRED, ScenarioError
from .signals import amplitude_spectrum, peak_frequency

SCHEMA = sc.scenario("cleat on a drum (Sec. 3.4.3)", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the drum test rig", {
        "drum_diameter_m": keys.drum_diameter(2.0),
        "load_N": keys.load(),
        "speed_kmh": sc.number("drum surface speed", "km/h", REQUIRED, gt=0.0, le=360.0),
    }, required=True),
    "cleat": sc.table("the rectangular cleat on the drum", {
        "height_m": sc.number("cleat height", "m", REQUIRED, gt=0.0, le=0.1),
        "width_m": sc.number("cleat width (along the drum surface)", "m", REQUIRED, gt=0.0, le=1.0),
        "arrival_s": sc.number("time at which the cleat's leading edge is below the axle", "s", 0.05, ge=0.0),
    }, required=True),
    "simulation": sc.table("time stepping and model settings", {
        "duration_s": sc.number("simulated time", "s", 0.3, gt=0.0, le=100.0),
        "communication_step_s": sc.number("output sampling step (<= 2 ms: spectra up to 150 Hz)", "s", 5e-4,
                                          gt=0.0, le=2e-3),
        "internal_step_s": keys.internal_step(5e-4),
        "contact_mode": keys.contact_mode(),
        **keys.MESH_KEYS,
    }),
})


#: Time [s] between the end of the static window and the tire's first touch of the cleat.
STATIC_MARGIN_S = 0.005

#: Frequency bands [Hz] of the spectral peaks of Fz and Fx after the cleat.
FZ_BAND = (40.0, 150.0)
FX_BAND = (10.0, 60.0)
#: The Fz spectrum is drawn from this frequency on [Hz]: below it the broadband low-frequency content of the
#: cleat impulse (the Hann-windowed transient itself) would dwarf the tire's resonance.
FZ_PLOT_FROM_HZ = 20.0


def scenario_settings(spec: dict) -> tuple[dict, dict]:
    """Model settings (FMU-style) and run settings of a cleat scenario (validated against :data:`SCHEMA`).

    Raises:
        ScenarioError: a setting outside the schema, or a cleat that arrives after the end of the run.
    """
    spec = sc.validate(spec, SCHEMA)
    rig, cleat, sim = spec["rig"], spec["cleat"], spec["simulation"]
    speed = rig["speed_kmh"] / 3.6
    arrival = cleat["arrival_s"]
    if arrival >= sim["duration_s"]:
        raise ScenarioError(f"[cleat] arrival_s = {arrival:g} s must be before the end of the run "
                            f"([simulation] duration_s = {sim['duration_s']:g} s)")
    position = speed * arrival
    road = f"rectangular_cleat:height={cleat['height_m']},width={cleat['width_m']},position={position}"
    settings = {
        "parameter_set": spec["parameter_set"],
        "road_profile": road,
        "drum_radius": rig["drum_diameter_m"] / 2.0,
        "internal_step": sim["internal_step_s"],
        "contact_mode": sim["contact_mode"],
    }
    for k in ("n_nodes", "n_modes"):
        if k in sim:
            settings[k] = int(sim[k])
    run = {
        "speed": speed,
        "speed_kmh": rig["speed_kmh"],
        "load": rig["load_N"],
        "arrival": arrival,
        "duration": sim["duration_s"],
        "dt": sim["communication_step_s"],
        "cleat_mm": (cleat["height_m"] * 1e3, cleat["width_m"] * 1e3),
        "drum_diameter_m": rig["drum_diameter_m"],
    }
    return settings, run


def simulate_cleat(spec: dict, backend: str = "fmu", progress: bool = True, settings_override=None) -> dict:
    """Run a cleat scenario and return the traces, the axle height used and the wall times.

    Returns:
        ``traces`` (the runner's :meth:`~tire_fmu.simulation.runner.Runner.simulate` result), ``axle_z`` [m],
        ``run`` and ``settings`` (:func:`scenario_settings`), and ``timing``: ``instantiate_s``,
        ``initialise_s``, ``stepping_s``, ``simulated_s`` [s] and ``real_time_factor`` [-] as the module
        docstring defines them.
    """
    settings, run = scenario_settings(spec)
    if settings_override:
        settings.update(settings_override)
    t0 = time.perf_counter()
    runner = make_runner(backend)
    t1 = time.perf_counter()
    instantiate_s = runner.instantiate_s if runner.instantiated_at >= t0 else 0.0   # not a reused instance's
    z_a = runner.axle_height_for_load(settings, run["load"], run["speed"])
    search_s = time.perf_counter() - t1
    run["static_until"] = static_window_end(settings, run, z_a)
    n = int(round(run["duration"] / run["dt"]))
    inputs = {"road_height": 0.0, "axle_x": 0.0, "axle_z": np.full(n, z_a), "speed": run["speed"],
              "drive_torque": 0.0}
    res = runner.simulate(settings, inputs, run["dt"], progress=spec.get("name", "cleat") if progress else None)
    rt = runner.last_timing
    timing = {"instantiate_s": instantiate_s, "initialise_s": search_s + rt.initialise_s, "stepping_s": rt.stepping_s,
              "simulated_s": rt.simulated_s, "real_time_factor": rt.real_time_factor}
    return {"traces": res, "axle_z": z_a, "run": run, "settings": settings, "timing": timing}


def static_window_end(settings: dict, run: dict, axle_z: float) -> float:
    """End [s] of the static window: the tire's first touch of the cleat less :data:`STATIC_MARGIN_S` (module
    docstring).

    Raises:
        ScenarioError: the window is shorter than two communication steps (the cleat is under the tire at once).
    """
    p = load_parameter_set(settings["parameter_set"])
    R0, h = p.R + p.h0, run["cleat_mm"][0] * 1e-3
    x_touch = float(np.sqrt(max(R0 * R0 - (axle_z - h) ** 2, 0.0)))
    lead = x_touch / run["speed"]
    end = run["arrival"] - lead - STATIC_MARGIN_S
    if end < 2.0 * run["dt"]:
        need = lead + STATIC_MARGIN_S + 2.0 * run["dt"]
        raise ScenarioError(f"[cleat] arrival_s = {run['arrival']:g} s leaves no static window at "
                            f"{run['speed_kmh']:g} km/h: the tire touches the cleat {x_touch * 1e3:.0f} mm ahead of "
                            f"the axle, {lead:.3f} s before it arrives; set arrival_s >= {need:.3f} s (and "
                            "duration_s after it)")
    return end


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run a cleat scenario and write ``<name>.csv`` (the traces) and ``<name>.png`` to ``out_dir``.

    Args:
        spec: the scenario (tables ``rig``, ``cleat``, ``simulation``; see :data:`SCHEMA`).
        out_dir: output folder.
        name: file stem of the outputs.
        backend: ``"fmu"`` or ``"python"``.

    Returns:
        JSON-serialisable summary (see the module docstring) with the ``files`` written.
    """
    sim = simulate_cleat(spec, backend)
    res, runp = sim["traces"], sim["run"]
    t = res["time"]
    dt = runp["dt"]
    Fz, Fx = res["Fz"], res["Fx"]
    before = t < runp["static_until"]                 # before the tire touches the cleat (module docstring)
    Fz_static = float(Fz[before].mean()) if before.any() else float(Fz[0])
    after = t >= runp["arrival"] - 0.01
    fz_f, fz_a = amplitude_spectrum(Fz[after], dt)
    fx_f, fx_a = amplitude_spectrum(Fx[after], dt)
    summary = {
        "backend": backend,
        "speed_kmh": runp["speed_kmh"],
        "load_N": runp["load"],
        "cleat_height_mm": runp["cleat_mm"][0],
        "cleat_width_mm": runp["cleat_mm"][1],
        "drum_diameter_m": runp["drum_diameter_m"],
        "parameter_set": sim["settings"]["parameter_set"],
        "axle_height_m": sim["axle_z"],
        "Fz_static_N": Fz_static,
        "Fz_max_N": float(Fz.max()),
        "Fz_min_N": float(Fz.min()),
        "Fx_max_N": float(Fx.max()),
        "Fx_min_N": float(Fx.min()),
        "Fz_peak_freq_Hz": peak_frequency(fz_f, fz_a, *FZ_BAND),
        "Fx_peak_freq_Hz": peak_frequency(fx_f, fx_a, *FX_BAND),
        **sim["timing"],
    }
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    with csv_path.open("w", newline="") as fh:
        w = csv.writer(fh)
        cols = [k for k in ("time", "Fx", "Fz", "My", "omega", "contact_length", "loaded_radius", "belt_x", "belt_z")
                if k in res]
        w.writerow(cols)
        w.writerows(np.column_stack([res[k] for k in cols]).tolist())
    _plot(png_path, t, Fz, Fx, fz_f, fz_a, fx_f, fx_a, summary)
    summary["files"] = files_written(csv_path, png_path)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary of a cleat run: conditions, then forces and peak frequencies as a table."""
    head = (f"{s['scenario']} (cleat_drum, {s['backend']} backend): {s['load_N']:g} N at {s['speed_kmh']:g} km/h, "
            f"{s['cleat_height_mm']:g} x {s['cleat_width_mm']:g} mm cleat on a {s['drum_diameter_m']:g} m drum, "
            f"parameter set {s['parameter_set']}")
    rows = [("axle height", s["axle_height_m"], "m"),
            ("Fz static / max / min", [s["Fz_static_N"], s["Fz_max_N"], s["Fz_min_N"]], "N"),
            ("Fx max / min", [s["Fx_max_N"], s["Fx_min_N"]], "N"),
            (f"Fz peak frequency ({FZ_BAND[0]:g}-{FZ_BAND[1]:g} Hz)", s["Fz_peak_freq_Hz"], "Hz"),
            (f"Fx peak frequency ({FX_BAND[0]:g}-{FX_BAND[1]:g} Hz)", s["Fx_peak_freq_Hz"], "Hz"),
            ("simulated time", s["simulated_s"], "s"),
            ("wall time: instantiate / initialise / steps", [s["instantiate_s"], s["initialise_s"], s["stepping_s"]],
             "s"),
            ("real-time factor (steps' wall time / simulated)", s["real_time_factor"], "-")]
    return [head] + table_lines(("quantity", "value", "unit"), [(a, fmt(b), c) for a, b, c in rows])


def _plot(path, t, Fz, Fx, fz_f, fz_a, fx_f, fx_a, s):
    plt = pyplot()
    fig, ax = plt.subplots(2, 2, figsize=(12, 7))
    ax[0, 0].plot(t, Fz, "k-")
    ax[0, 0].set_ylabel("Fz [N]")
    ax[0, 0].set_title(f"Vertical force, {s['load_N']:.0f} N, {s['speed_kmh']:.0f} km/h")
    ax[1, 0].plot(t, Fx, "k-")
    ax[1, 0].set_ylabel("Fx [N]")
    ax[1, 0].set_xlabel("time [s]")
    ax[1, 0].set_title("Longitudinal force")
    panels = ((ax[0, 1], fz_f, fz_a, "Fz", s["Fz_peak_freq_Hz"], FZ_BAND, FZ_PLOT_FROM_HZ),
              (ax[1, 1], fx_f, fx_a, "Fx", s["Fx_peak_freq_Hz"], FX_BAND, 0.0))
    for a, f, A, lab, pk, band, f0 in panels:
        sel = (f >= f0) & (f <= 200)
        a.plot(f[sel], A[sel], "k-")
        a.axvspan(*band, color="0.9", zorder=0, label=f"peak search band {band[0]:g}-{band[1]:g} Hz")
        a.axvline(pk, color="r", ls="--", label=f"peak {pk:.1f} Hz")
        a.set_xlim(f0, 200)
        a.set_ylim(0, 1.15 * float(A[sel].max()))
        a.set_ylabel(f"|{lab}| [N]")
        a.legend()
        a.grid(alpha=0.3)
    ax[0, 1].set_xlabel(f"frequency [Hz] (from {FZ_PLOT_FROM_HZ:g} Hz: below it the cleat impulse's "
                        "low-frequency content)")
    ax[1, 1].set_xlabel("frequency [Hz]")
    ax[0, 1].set_title("Spectra after the cleat, mean removed (cf. Figs. 3.13-3.18)")
    for a in ax[:, 0]:
        a.grid(alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)
