"""Lateral stiffness of a standing tire (issue 22): a lateral push of the rim, against the 3D ring's closed form.

The rig: speed 0 on a flat road, the axle at the height of the load; the rim moves sideways at ``push_speed_m_per_s``
for ``push_s`` (the FMU's ``lateral_velocity`` input; the footprint sticks: at standstill the brush has no
relaxation, F_a = -2 a c_py int V_sy dt), then rests for ``rest_s``; the lateral stiffness is -F_y / Delta at the
end, with Delta the rim's displacement.  Closed form (the series of the sidewall and the tread, Pacejka, Tire and
Vehicle Dynamics, 3rd ed. 2012, Sec. 5.3's standing string with a carcass spring):

    1 / k = 1 / C_cy + 1 / (2 a c_py),   1 / C_cy = 1 / K_y + R_l^2 / (K_gamma - R_l F_z)

with K_y = 2 pi R k_w and K_gamma = pi R^3 k_w + pi R k_u b_op^2 / 4 of the 3D ring's foundation (n = 0 and n = 1 of
Eq. 2.12, ``parameters/out_of_plane.py``), R_l the belt centre's height and 2a the contact length
(``closed_form_N_per_m``).  The model adds the pressure centre's shift under the rolled belt, a restoring roll
moment K_z w^2 / 12 per radian (``closed_form_with_pressure_shift_N_per_m``).  The push is small (0.1 mm) so that the
trailing edge of the brush, where the parabolic pressure vanishes, stays adhesive.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..parameters import load_parameter_set
from ..parameters.out_of_plane import derive_out_of_plane
from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines, write_table
from .rig import SteppedRig, free_rolling, tangent_stiffness

SCHEMA = sc.scenario("lateral stiffness of a standing tire", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the rig (flat road, standstill)", {
        "load_N": keys.load(4000.0, "load"),
    }),
    "push": sc.table("the lateral push of the rim", {
        "push_speed_m_per_s": sc.number("lateral speed of the rim during the push", "m/s", 1e-3, gt=0.0, le=1.0),
        "push_s": sc.number("duration of the push", "s", 0.1, gt=0.0, le=10.0),
        "rest_s": sc.number("time at rest after the push", "s", 1.0, gt=0.0, le=10.0),
    }),
    "simulation": sc.table("time stepping and model settings", {
        "communication_step_s": sc.number("communication step", "s", 1e-3, gt=0.0, le=5e-3),
        "internal_step_s": keys.internal_step(5e-4),
        **keys.MESH_KEYS,
    }),
})


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Push the standing tire; writes ``<name>.csv`` (F_y(t)) and ``<name>.png``.

    Returns:
        JSON summary: ``lateral_stiffness_N_per_m`` (-F_y / Delta), ``closed_form_N_per_m`` (3D ring, module
        docstring), ``closed_form_with_pressure_shift_N_per_m``, the displacement and the parts of the closed form.
    """
    spec = sc.validate(spec, SCHEMA)
    rig, sim, push = spec["rig"], spec["simulation"], spec["push"]
    settings = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"]}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    params = load_parameter_set(spec["parameter_set"])
    runner = make_runner(backend)
    load, dt = rig["load_N"], sim["communication_step_s"]
    free = free_rolling(runner, settings, load, 0.0)
    K_z = tangent_stiffness(runner, settings, free.axle_z, 0.0)
    stand = SteppedRig(runner, settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": free.axle_z, "speed": 0.0,
                                          "drive_torque": 0.0, "lateral_velocity": 0.0}, dt)
    R_l = stand.outputs["belt_z"]
    n_push, n_rest = round(push["push_s"] / dt), round(push["rest_s"] / dt)
    rows = []
    delta = 0.0
    for i in range(n_push + n_rest):
        v = push["push_speed_m_per_s"] if i < n_push else 0.0
        o = stand.step(lateral_velocity=v)
        delta += v * dt
        rows.append((stand.time, delta, o["Fy"], o["Mz"], o["Mx"], o["Fz"]))
    Fy_end = rows[-1][2]
    k = -Fy_end / delta
    q = derive_out_of_plane(tire=params, lateral_tread="k_tx")
    a = 0.5 * free.contact_length
    tread = 2.0 * a * q.c_py
    roll = q.K_gamma - R_l * free.Fz
    C_cy = 1.0 / (1.0 / q.K_y + R_l ** 2 / roll)
    C_cy_p = 1.0 / (1.0 / q.K_y + R_l ** 2 / (roll + K_z * q.w_tread ** 2 / 12.0))
    closed = 1.0 / (1.0 / C_cy + 1.0 / tread)
    closed_p = 1.0 / (1.0 / C_cy_p + 1.0 / tread)
    csv_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["time_s", "rim_displacement_m", "Fy_N", "Mz_Nm", "Mx_Nm", "Fz_N"], rows)
    summary = {
        "backend": backend, "parameter_set": spec["parameter_set"], "load_N": load,
        "displacement_m": delta, "Fy_N": Fy_end,
        "lateral_stiffness_N_per_m": k, "closed_form_N_per_m": closed,
        "closed_form_with_pressure_shift_N_per_m": closed_p,
        "sidewall_contact_point_stiffness_N_per_m": C_cy, "tread_stiffness_N_per_m": tread,
        "loaded_radius_belt_m": R_l, "contact_length_m": free.contact_length, "vertical_stiffness_N_per_m": K_z,
        "files": files_written(csv_path, png_path),
    }
    _plot(png_path, summary, np.array(rows))
    return summary


def summary_lines(s: dict) -> list[str]:
    head = [f"{s['scenario']} (lateral_stiffness, {s['backend']} backend, parameter set {s['parameter_set']}): "
            f"{fmt(s['load_N'])} N, push {s['displacement_m'] * 1e3:.3g} mm"]
    return head + table_lines(("k [N/m]", "closed form [N/m]", "with pressure shift [N/m]"),
                              [(s["lateral_stiffness_N_per_m"], s["closed_form_N_per_m"],
                                s["closed_form_with_pressure_shift_N_per_m"])], digits=5)


def _plot(path, s, rows):
    plt = pyplot()
    fig, a = plt.subplots(figsize=(7, 4.5))
    a.plot(rows[:, 0], -rows[:, 2], label="-Fy")
    a.plot(rows[:, 0], s["closed_form_N_per_m"] * rows[:, 1], ":", label="closed form x displacement")
    a.set_xlabel("time [s]")
    a.set_ylabel("-Fy [N]")
    a.set_title(f"Lateral push of the standing tire, {s['load_N']:g} N")
    a.grid(alpha=0.3)
    a.legend()
    fig.tight_layout()
    save_png(fig, path)
