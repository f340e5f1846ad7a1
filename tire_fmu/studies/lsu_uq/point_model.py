"""The model of one collocation / Monte Carlo point of the stochastic LSU (Sec. 7.3), run in the workers.

Model of one point: the load F_z is converted to an axle height on the uniform tire's static
deflection-force curve; the run-out profile is reconstructed by harmonic superposition up to the 30th
order with the point's RRoc and RRoc1H (:func:`tire_fmu.physics.runout.reconstruct_runout`, FMU string
``random:rroc=..,rroc1h=..,seed=..``); the LSU drum run (60 rpm, 3 revolutions, the last analysed at 256
samples, :mod:`tire_fmu.scenarios.lsu`) gives RFV (peak-to-peak of the 12-harmonic-filtered F_z) and
RFV1H (peak-to-peak of its first harmonic).  Each point is **one FMU run** through fmpy (the worker's
instance is reused with ``fmi2Reset``).

- *Deflection curve.*  As in Sec. 7.3 ("the overall vertical displacement under a specified load can be
  derived by interpolating the deflection-force curve") the axle height is interpolated
  (``scipy.interpolate.PchipInterpolator`` of z(F)) on ``curve_nodes`` (40) static evaluations over the
  F_z support widened by 2 % of the mean on each side, computed once per sweep in the driver (through the
  same backend) and cached on disk in the output folder.  Against the exact root search
  (``Runner.axle_height_for_load``) the interpolated height reproduces the load within 0.01 N at 12 loads
  across the range (tests/studies/test_lsu_uq.py); it saves the 9-18 static solves of a search per run
  (~0.15 s of ~0.95 s).  ``height = "search"`` restores the exact search.
- *Profile shape.*  The thesis draws amplitudes and phases of harmonics 2..30 at random but says nothing
  about whether a new shape is drawn per collocation point.  Since the germ has n = 2 dimensions, the
  expansion can only represent a model that is a function of (F_z, RRoc): our default
  ``profile = "fixed"`` uses one shape realisation (``profile_seed``) for every point, so the model is a
  deterministic function of the germs.  ``profile = "per_point"`` draws a new shape per point (seed from
  ``(profile_seed, index)``); the shape is then an extra, unmodelled random source the expansion sees as
  noise (at the mean inputs, shapes 1-16 give RFV = 45.5 +- 3.4 N (41.3-55.7 N) with the uniform amplitude
  law, 59.4 +- 3.9 N with 1/k, while RFV1H = 37.09 N varies by 0.01 N): a 21-point PCM-Indep interpolates
  that noise (RFV std 64 N instead of 18 N), so per-point shapes need a Monte Carlo or a regression design.
- *Amplitude law.*  ``amplitude_law`` (``[uq]``, default ``"uniform"``) is passed to the reconstruction
  (FMU string ``random:...,law=...``, :data:`tire_fmu.physics.runout.AMPLITUDE_LAWS`) and is part of the
  results-file hash.

The stand-in (:func:`stand_in_model`) is an analytic surrogate with the FMU's slopes, for tests.
"""

from __future__ import annotations

import math
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from ...physics.runout import DEFAULT_AMPLITUDE_LAW

#: Linear stand-in of the LSU at the Table 7.2 means (slopes measured on the FMU, uniform amplitude law):
#: RFV / RRoc ~ 142 N/mm (mean over profile shapes 1-16; 134 N/mm for shape seed 7; it was 185 N/mm with the
#: former 1/k law), RFV1H / RRoc1H ~ 207.7 N/mm (any shape, any law).
STAND_IN = {"k_rfv": 142.0, "k_rfv1h": 207.7, "fz_ref": 3921.5}


# ---- deflection curve (Sec. 7.3) -------------------------------------------------------------------------------
def compute_deflection_curve(settings: dict, run: dict, f_min: float, f_max: float, nodes: int = 40,
                             backend: str = "fmu", fmu: str | None = None) -> dict:
    """Static deflection-force curve of the uniform tire on the drum (Sec. 7.3), as interpolation nodes.

    The exact axle heights of ``f_max`` and ``f_min`` are found by root search, the interval between them is
    sampled at ``nodes`` equally spaced heights and the static spindle force is evaluated there.

    Args:
        settings: model settings (the run-out is ignored: the uniform tire).
        run: LSU run settings (``speed`` [m/s], ``free_radius`` [m]).
        f_min, f_max: load range [N].
        nodes: number of static evaluations on the curve.
        backend: ``"fmu"`` or ``"python"``.
        fmu: FMU path (fmu backend; default the cached build).

    Returns:
        ``{"F": [...] (N, increasing), "z": [...] (m), "f_min_N", "f_max_N", "nodes", "wall_s"}``.
    """
    t0 = time.perf_counter()
    runner, uniform = _runner(backend, fmu), dict(settings, rro_profile="")
    z_lo = runner.axle_height_for_load(uniform, f_max, run["speed"])
    z_hi = runner.axle_height_for_load(uniform, f_min, run["speed"])
    zs = np.linspace(z_lo, z_hi, int(nodes))
    fs = np.array([runner.static(uniform, float(z), run["speed"])["Fz"] for z in zs])
    if not np.all(np.diff(fs) < 0):
        raise RuntimeError("the static deflection-force curve is not monotone over the load range")
    return {"F": fs[::-1].tolist(), "z": zs[::-1].tolist(), "f_min_N": float(f_min), "f_max_N": float(f_max),
            "nodes": int(nodes), "wall_s": time.perf_counter() - t0}


@lru_cache(maxsize=16)
def _interpolator(f_nodes: tuple, z_nodes: tuple):
    from scipy.interpolate import PchipInterpolator

    return PchipInterpolator(np.array(f_nodes), np.array(z_nodes), extrapolate=False)


def axle_height_from_curve(curve: dict, load: float) -> float | None:
    """Axle height [m] for ``load`` [N] interpolated on a :func:`compute_deflection_curve` (None outside)."""
    if not curve["F"][0] <= load <= curve["F"][-1]:
        return None
    return float(_interpolator(tuple(curve["F"]), tuple(curve["z"]))(load))


def _runner(name: str, fmu: str | None = None):
    from ...simulation.backends import make_runner

    return make_runner(name, fmu)


# ---- point models (run in the workers) ----------------------------------------------------------------------
def evaluate_lsu_at_height(settings: dict, run: dict, axle_z: float, backend: str = "fmu",
                           fmu: str | None = None) -> dict:
    """One LSU drum run with the axle held at ``axle_z`` (the simulation part of ``evaluate_lsu``).

    Args:
        settings: model settings including ``rro_profile``.
        run: LSU run settings (:func:`tire_fmu.scenarios.lsu.lsu_settings`).
        axle_z: axle height above the drum contact [m].
        backend: ``"fmu"`` (one FMU run through fmpy) or ``"python"``.
        fmu: FMU path (default: the cached build).

    Returns:
        ``{"rfv": ForceVariation, "tfv": ForceVariation, "Fz": array (spr,), "Fx": array (spr,)}``.
    """
    from ...scenarios.signals import force_variation

    from ...scenarios.lsu import drum_speed

    dt = 2 * math.pi / run["omega"] / run["spr"]
    n = run["revolutions"] * run["spr"]
    runner = _runner(backend, fmu)
    speed = drum_speed(runner, settings, run, axle_z)    # the tire at the test's spin at this point's load
    res = runner.simulate(settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": np.full(n, axle_z),
                                     "speed": speed, "drive_torque": 0.0}, dt)
    last = slice(n - run["spr"] + 1, n + 1)  # the last revolution (as in evaluate_lsu)
    fz, fx = res["Fz"][last], res["Fx"][last]
    rfv = force_variation(fz, lowpass_harmonic=run["lowpass_harmonic"], order=run["lowpass_order"])
    tfv = force_variation(fx, lowpass_harmonic=run["lowpass_harmonic"], order=run["lowpass_order"])
    return {"rfv": rfv, "tfv": tfv, "Fz": fz, "Fx": fx}


def lsu_point_model(task: dict) -> dict:
    """Model of one collocation / Monte Carlo point: F_z, RRoc, RRoc1H -> RFV, RFV1H (one LSU run).

    Args:
        task: sweep task; ``inputs`` = ``{"Fz_N", "RRoc_mm", "RRoc1H_mm", "profile_seed"}``, ``options`` =
            ``{"settings", "run", "backend", "fmu", "curve"}``.

    Returns:
        ``{"RFV_N", "RFV1H_N", "TFV_N", "Fz_mean_N", "axle_z_m", "height", "fmu"}`` (``height``: "curve" or
        "search"; ``fmu``: the FMU build, ``TireRing-<source hash>``, None for the Python backend).
    """
    o, x = task["options"], task["inputs"]
    settings = dict(o["settings"])
    run = o["run"]
    load = float(x["Fz_N"])
    z_a = axle_height_from_curve(o["curve"], load) if o.get("curve") else None
    how = "curve"
    if z_a is None:
        how = "search"
        z_a = _runner(o["backend"], o.get("fmu")).axle_height_for_load(dict(settings, rro_profile=""), load,
                                                                        run["speed"])
    rroc, rroc1h = float(x["RRoc_mm"]) * 1e-3, float(x["RRoc1H_mm"]) * 1e-3
    law = o.get("amplitude_law", DEFAULT_AMPLITUDE_LAW)
    settings["rro_profile"] = f"random:rroc={rroc!r},rroc1h={rroc1h!r},seed={int(x['profile_seed'])},law={law}"
    ev = evaluate_lsu_at_height(settings, run, z_a, o["backend"], o.get("fmu"))
    return {"RFV_N": ev["rfv"].peak_to_peak, "RFV1H_N": ev["rfv"].first_harmonic, "TFV_N": ev["tfv"].peak_to_peak,
            "Fz_mean_N": ev["rfv"].mean, "axle_z_m": float(z_a), "height": how,
            "fmu": Path(o["fmu"]).parent.name if o.get("fmu") else None}


def stand_in_response(fz, rroc, rroc1h):
    """Cheap analytic stand-in of the LSU (tests): RFV, RFV1H [N] from F_z [N], RRoc [mm], RRoc1H [mm].

    RFV = k_rfv RRoc (1 + 0.8 (F_z / F_ref - 1)) + 15 (RRoc - 0.3207)^2 and
    RFV1H = k_rfv1h RRoc1H (1 + 1.2 (F_z / F_ref - 1)), with the slopes of :data:`STAND_IN`.  Arrays broadcast.
    """
    fz, rroc, rroc1h = (np.asarray(v, dtype=float) for v in (fz, rroc, rroc1h))
    s = fz / STAND_IN["fz_ref"] - 1.0
    rfv = STAND_IN["k_rfv"] * rroc * (1.0 + 0.8 * s) + 15.0 * (rroc - 0.3207) ** 2
    rfv1h = STAND_IN["k_rfv1h"] * rroc1h * (1.0 + 1.2 * s)
    return rfv, rfv1h


def stand_in_model(task: dict) -> dict:
    """Point model using :func:`stand_in_response` (optionally sleeping ``options.sleep_s`` [s] to mimic cost)."""
    x = task["inputs"]
    sleep = float(task.get("options", {}).get("sleep_s", 0.0))
    if sleep > 0:
        time.sleep(sleep)
    rfv, rfv1h = stand_in_response(x["Fz_N"], x["RRoc_mm"], x["RRoc1H_mm"])
    return {"RFV_N": float(rfv), "RFV1H_N": float(rfv1h)}
