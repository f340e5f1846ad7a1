"""Inflation-pressure sweep (issue 24, item 4): vertical stiffness, deflection and contact length against pressure.

The tire rolls free at a load on a flat road; for each inflation pressure p0 = factor x p_ref (the FMU parameter
``p0``, with the sidewall stiffnesses at that pressure, :mod:`tire_fmu.parameters.pressure`) the axle height that
carries the load is searched and the tangent vertical stiffness -dF_z/dz of that state taken by a central
difference (:func:`.rig.tangent_stiffness`), as :mod:`.speed_stiffness` does against speed.

Field reference: MF 6.1 scales the vertical stiffness by (1 + PFZ1 dp_i), dp_i = (p - p_nom) / p_nom, with
PFZ1 = 0.71 in the MF 6.1 example set: +-14.2 % at +-20 %.  The JSON gives ``stiffness_change_at_plus_20pct``
(and at -20 %) as fractions of the stiffness at p_ref.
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
from .schema import ScenarioError

#: MF 6.1's pressure coefficient of the vertical stiffness in its example set (PFZ1), the field reference
MF61_PFZ1 = 0.71

SCHEMA = sc.scenario("inflation-pressure sweep of the vertical stiffness", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the rolling tire on a flat road", {
        "load_N": keys.load(4000.0),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, ge=0.0, le=360.0),
        "pressure_factors": sc.array(sc.number("inflation pressure over p_ref", "", gt=0.0, le=4.0),
                                     "inflation pressures as factors of the set's p_ref (must hold 0.8, 1, 1.2)",
                                     [0.8, 0.9, 1.0, 1.1, 1.2], min_items=3),
    }),
    "simulation": sc.table("model settings", {
        "internal_step_s": keys.internal_step(5e-4),
        "sidewall_pressure_share": sc.number("share of the sidewall stiffness proportional to the pressure "
                                             "(the FMU parameter; -1: the set's own)", "", -1.0, ge=-1.0, le=1.0),
        **keys.MESH_KEYS,
    }),
})


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Sweep the pressure; writes ``<name>.csv`` and ``<name>.png`` and returns the JSON summary.

    Returns:
        ``pressures_Pa``, ``pressure_factors``, ``stiffness_N_per_mm``, ``deflection_mm``, ``contact_length_mm``,
        ``stiffness_change_at_plus_20pct`` and ``..._minus_20pct`` (fractions), the MF 6.1 reference, ``files``.
    """
    spec = sc.validate(spec, SCHEMA)
    rig, sim = spec["rig"], spec["simulation"]
    factors = [float(f) for f in rig["pressure_factors"]]
    for need in (0.8, 1.0, 1.2):
        if not any(abs(f - need) < 1e-12 for f in factors):
            raise ScenarioError(f"[rig] pressure_factors = {factors} must hold {need:g} (the JSON's +-20 % points)")
    params = load_parameter_set(spec["parameter_set"])
    base = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"]}
    base.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    if sim["sidewall_pressure_share"] >= 0.0:
        base["sidewall_pressure_share"] = float(sim["sidewall_pressure_share"])
    runner = make_runner(backend)
    speed = rig["speed_kmh"] / 3.6
    rows = []
    for f in factors:
        settings = {**base, "p0": f * params.p_ref}
        free = free_rolling(runner, settings, rig["load_N"], speed)
        k = tangent_stiffness(runner, settings, free.axle_z, speed)
        rows.append((f * params.p_ref, f, k / 1e3, free.deflection * 1e3, free.contact_length * 1e3))
    p, fac, k, d, a = (np.array(c) for c in zip(*rows))
    k_ref = k[np.argmin(np.abs(fac - 1.0))]
    change = {s: float(k[np.argmin(np.abs(fac - (1.0 + x)))] / k_ref - 1.0) for s, x in (("plus", 0.2), ("minus", -0.2))}
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["pressure_Pa", "pressure_factor", "stiffness_N_per_mm", "deflection_mm", "contact_length_mm"],
                rows)
    summary = {
        "backend": backend, "parameter_set": spec["parameter_set"], "load_N": rig["load_N"],
        "speed_kmh": rig["speed_kmh"], "p_ref_Pa": params.p_ref,
        "sidewall_pressure_share": base.get("sidewall_pressure_share", params.sidewall_pressure_share),
        "pressures_Pa": p.tolist(), "pressure_factors": fac.tolist(), "stiffness_N_per_mm": k.tolist(),
        "deflection_mm": d.tolist(), "contact_length_mm": a.tolist(),
        "stiffness_change_at_plus_20pct": change["plus"], "stiffness_change_at_minus_20pct": change["minus"],
        "mf61_stiffness_change_at_20pct": MF61_PFZ1 * 0.2,
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary: one row per pressure, then the +-20 % changes against MF 6.1's."""
    head = (f"{s['scenario']} (pressure_sweep, {s['backend']} backend, parameter set {s['parameter_set']}): "
            f"{s['load_N']:g} N at {s['speed_kmh']:g} km/h, sidewall pressure share {fmt(s['sidewall_pressure_share'])}")
    rows = [(fmt(p / 1e5), fmt(k), fmt(d), fmt(a)) for p, k, d, a in
            zip(s["pressures_Pa"], s["stiffness_N_per_mm"], s["deflection_mm"], s["contact_length_mm"])]
    tail = (f"stiffness change at +20 % / -20 %: {s['stiffness_change_at_plus_20pct']:+.4f} / "
            f"{s['stiffness_change_at_minus_20pct']:+.4f} (MF 6.1, PFZ1 = {MF61_PFZ1}: +-{s['mf61_stiffness_change_at_20pct']:.3f})")
    return [head] + table_lines(("p0 [bar]", "k [N/mm]", "deflection [mm]", "contact length [mm]"), rows) + [tail]


def _plot(path, s):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    fac = np.array(s["pressure_factors"])
    k = np.array(s["stiffness_N_per_mm"])
    k_ref = k[np.argmin(np.abs(fac - 1.0))]
    ax.plot(np.array(s["pressures_Pa"]) / 1e5, k, "ko-", label="model (FMU): tangent stiffness")
    ax.plot(np.array(s["pressures_Pa"]) / 1e5, k_ref * (1.0 + MF61_PFZ1 * (fac - 1.0)), "b--",
            label=f"MF 6.1: k_ref (1 + PFZ1 dp), PFZ1 = {MF61_PFZ1}")
    ax.set_xlabel("inflation pressure p0 [bar]")
    ax.set_ylabel("vertical stiffness [N/mm]")
    ax.set_title(f"Vertical stiffness against inflation pressure, {s['load_N']:g} N, {s['speed_kmh']:g} km/h")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_png(fig, path)
