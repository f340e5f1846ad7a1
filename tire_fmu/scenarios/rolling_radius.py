"""Effective rolling radius against load (issue 24, item 1): the free-rolling spin of the full model, the
kinematic law of the footprint it uses, the loaded and the free radius.

Rig: a flat road at ``speed_kmh`` (default 60 km/h), the axle height searched per load so that the static spindle
force is the load, free rolling (no drive torque).  Per load the summary holds

- ``effective_radius_m``: V / omega of the full model's steady free rolling (the FMU's static state, the spin that
  the brush slip, the rolling moments and the sidewall settle to: :meth:`tire_fmu.physics.rigid_ring.RigidRing.
  static_state`);
- ``kinematic_radius_m``: the law R_e(F_z) of the footprint's belt kinematics that the brush slip uses
  (:mod:`tire_fmu.models.rolling_radius`) at the contact force of that state;
- ``loaded_radius_m`` (the belt-centre height above the road plus the tread: the axle height less the sidewall's
  deflection, as the model reports it) and ``free_radius_m`` (R + h0);
- ``slip_part_m``: effective - kinematic, the steady slip that balances the rolling moments
  (V / omega = R_e / (1 + kappa), kappa = F_slip / C_x);
- ``deflection_fraction``: (free - effective) / (free - loaded), the field's "about a third" (Pacejka, Tire and
  Vehicle Dynamics, 3rd ed. 2012, Sec. 7.2.1 / 9.2: R_e ~ R_0 - rho / 3 for a radial tire);
- ``reference_mf61_m``: the MF 6.1 law of :mod:`.speed_stiffness` (the MF 6.1 example coefficients, scaled to this
  tire's deflection at the nominal load), for comparison.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..models.rolling_radius import law, rolling_radius_law
from ..parameters import load_parameter_set
from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines, write_table
from .rig import free_rolling
from .speed_stiffness import MF_REFF, model_settings, reference_effective_radius

SCHEMA = sc.scenario("effective rolling radius against load, free rolling on a flat road", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the load sweep (flat road, free rolling)", {
        "loads_N": sc.array(keys.load(description="load"), "loads",
                            [2000.0, 3000.0, 4000.0, 5000.0, 6000.0, 7000.0], min_items=2),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, gt=0.0, le=360.0),
        "nominal_load_N": sc.number("nominal load of the MF 6.1 reference law (its rho_0 is this tire's deflection "
                                    "there)", "N", 4000.0, gt=0.0, le=20000.0),
    }),
    "simulation": sc.table("model settings", {"internal_step_s": keys.internal_step(5e-4), **keys.MESH_KEYS}),
})


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run the load sweep; writes ``<name>.csv`` and ``<name>.png`` (module docstring for the summary's entries)."""
    spec = sc.validate(spec, SCHEMA)
    rig = spec["rig"]
    settings = model_settings(spec)
    runner = make_runner(backend)
    V = rig["speed_kmh"] / 3.6
    loads = [float(L) for L in rig["loads_N"]]
    states = [free_rolling(runner, settings, L, V) for L in loads]
    coeffs = rolling_radius_law(load_parameter_set(settings["parameter_set"]))
    R0 = states[0].free_radius
    eff = [s.effective_rolling_radius for s in states]
    kin = [float(law(s.Fz, *coeffs)) for s in states]
    rl = [s.loaded_radius for s in states]
    nominal = free_rolling(runner, settings, rig["nominal_load_N"], V)
    ref = reference_effective_radius(loads, R0, nominal.deflection, rig["nominal_load_N"], **MF_REFF).tolist()
    frac = [(R0 - e) / (R0 - r) for e, r in zip(eff, rl)]
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["load_N", "Fz_N", "effective_radius_m", "kinematic_radius_m", "loaded_radius_m",
                           "free_radius_m", "reference_mf61_m", "deflection_fraction"],
                [(L, s.Fz, e, k, r, R0, f_ref, f) for L, s, e, k, r, f_ref, f in
                 zip(loads, states, eff, kin, rl, ref, frac)])
    summary = {
        "backend": backend,
        "parameter_set": settings["parameter_set"],
        "speed_kmh": rig["speed_kmh"],
        "loads_N": loads,
        "effective_radius_m": eff,
        "kinematic_radius_m": kin,
        "slip_part_m": [e - k for e, k in zip(eff, kin)],
        "loaded_radius_m": rl,
        "free_radius_m": R0,
        "ring_radius_m": load_parameter_set(settings["parameter_set"]).R,
        "deflection_fraction": frac,
        "effective_radius_drop_mm": (eff[0] - eff[-1]) * 1e3,
        "reference_mf61_m": ref,
        "rolling_radius_law": dict(zip(("R_0_m", "b_m", "c_per_N", "d_m_per_N"), coeffs)),
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary: the radii against load as a table."""
    head = [f"{s['scenario']} (rolling_radius, {s['backend']} backend, parameter set {s['parameter_set']}): free "
            f"rolling at {s['speed_kmh']:g} km/h, free radius {fmt(s['free_radius_m'])} m"]
    rows = [(L, f"{e:.5f}", f"{k:.5f}", f"{r:.5f}", f"{f:.3f}", f"{m:.5f}") for L, e, k, r, f, m in zip(
        s["loads_N"], s["effective_radius_m"], s["kinematic_radius_m"], s["loaded_radius_m"],
        s["deflection_fraction"], s["reference_mf61_m"])]
    head += table_lines(("load [N]", "R_e = V/omega [m]", "kinematic law [m]", "loaded radius [m]",
                         "(R0-R_e)/(R0-R_l)", "MF 6.1 law [m]"), rows)
    return head


def _plot(path, s):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    L = np.array(s["loads_N"]) / 1e3
    ax.plot(L, np.array(s["effective_radius_m"]) * 1e3, "ko-", label="R_e = V / omega (full model)")
    ax.plot(L, np.array(s["kinematic_radius_m"]) * 1e3, "r.--", label="kinematic law of the footprint")
    ax.plot(L, np.array(s["loaded_radius_m"]) * 1e3, "bs-", label="loaded radius")
    ax.plot(L, np.array(s["reference_mf61_m"]) * 1e3, "g^--", label="MF 6.1 law (scaled)")
    ax.axhline(s["free_radius_m"] * 1e3, color="0.5", ls=":", label="free radius")
    ax.axhline(s["ring_radius_m"] * 1e3, color="m", ls=":", lw=0.8, label="belt radius R")
    ax.set_xlabel("load [kN]")
    ax.set_ylabel("radius [mm]")
    ax.set_title(f"Radii against load at {s['speed_kmh']:g} km/h")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)
