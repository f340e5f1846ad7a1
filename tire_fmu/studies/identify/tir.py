"""A ring parameter set fitted to an MF 6.1 / MF-Swift property file (``tire-fmu identify tir FILE.tir``).

The quantities both models have, the file's from its coefficients (:mod:`.mf61`, with the MF 6.1 equation
numbers), the ring's from the model itself at the file's LONGVL on a flat road (the Python backend; the same
model the FMU runs, bit for bit):

- the tangent vertical stiffness at FNOMIN: ``scenarios.rig.tangent_stiffness`` of free rolling;
- C_Fkappa at 0.5, 1, 1.5 FNOMIN: the ring's slip stiffness dF_x/dkappa at free rolling with kappa relative to the
  free-rolling R_e, as the slip sweep defines and measures it (``scenarios/slip_sweep.py``): C_x R / R_e (1 -
  |z_0|)^2 with C_x = k_tx 2 a^2 of Eq. (3.107), 2a the contact length and z_0 = F_s0 / (3 F_max) the brush state
  of free rolling (the sweep's Richardson figure agrees with it to 3e-6, ``tests/scenarios/test_slip_sweep.py``);
- C_Falpha at the same loads: the cornering rig's Richardson extrapolation of F_y at +-0.25, +-0.5 deg
  (``scenarios.cornering.sweep_load``);
- the longitudinal relaxation length sigma_kappa = a + C_Fkappa / k_bx: the tread brush's lag length a (Eqs.
  3.105-3.108) plus the belt's sidewall spring in series.  This is the relaxation length of the single contact
  point model, sigma = C_Fkappa / C with C the stiffness between rim and road (Pacejka, Tire and Vehicle Dynamics,
  3rd ed., Ch. 7), here 1/C = 1/(k_tx 2a) + 1/k_bx (the tread's spring k_tx 2a and the sidewall; our reading, not
  checked against a transient run of the ring);
- the belt's mass and inertias and the in-plane belt frequencies with the rim fixed, sqrt(k_bx/m_b)/2pi
  (FREQ_LONG) and sqrt(k_btheta/I_by)/2pi (FREQ_WINDUP).

Free parameters (a choice; the thesis has no such fit):

- taken from the file directly: m_b = BELT_MASS, I_by = BELT_IYY, k_btheta from FREQ_WINDUP, b = WIDTH,
  p0 = NOMPRES, R = UNLOADED_RADIUS - h0, c_bz, c_bx, c_btheta (``parameters/tir.py``'s mapping);
- fitted by least squares (``scipy.optimize.least_squares``, in ln p, relative residuals, all weights 1):
  a factor s on the sidewall foundation k_u, k_v (and on k_bz, which keeps the coupling margin of
  ``sets.check_coupling``), k_tx, and k_bx; to the vertical stiffness (1 residual, weight :data:`VERTICAL_WEIGHT`),
  C_Fkappa and C_Falpha (3 each), sigma_kappa (3) and FREQ_LONG (1).  The lateral tread stiffness is not a free parameter: the out-of-plane layer
  takes c_py = k_tx (lead's decision, ``parameters/out_of_plane.py`` item 4), so one k_tx serves C_Fkappa and
  C_Falpha and the fit balances them;
- reported, not fitted: the lateral relaxation length (``scenarios.lateral_relaxation.step_response``, equal-area
  lag of a 1 deg step), BELT_IXX, FREQ_LAT and FREQ_YAW (the out-of-plane sidewall comes from the 3D ring set,
  ``parameters/out_of_plane.py``, with c_py = k_tx).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from ...parameters import DEFAULT_SET, PARAMETER_SPECS, TireParameters
from ...parameters.tir import read_tir, tir_parameters
from ...scenarios import cornering, lateral_relaxation
from ...scenarios import schema as sc
from ...scenarios.rig import tangent_stiffness
from ...simulation.backends import make_runner
from .mf61 import MFFile
from .result import IdentificationResult

#: Loads of the comparison, as fractions of FNOMIN (issue 25).
LOAD_FRACTIONS = (0.5, 1.0, 1.5)
#: Weight of the vertical stiffness's residual (the others 1): the one quantity the ring matches exactly, so the
#: static stiffness is the file's and the tread and sidewall parameters share the rest (a choice).
VERTICAL_WEIGHT = 10.0
#: The fitted parameters (ln p): the foundation factor's reference names and the two stiffnesses.
FIT_NAMES = ("foundation_factor", "k_tx", "k_bx")


def _settings(params: TireParameters) -> dict[str, Any]:
    """Runner settings of a parameter set: every parameter as an override of the default set."""
    return {"parameter_set": DEFAULT_SET, "internal_step": 5e-4, **params.as_dict()}


def _cornering_spec(hold_s: float) -> dict:
    return sc.validate({"kind": "cornering", "slip": {"slip_angles_deg": [1.0], "hold_s": hold_s}},
                       cornering.SCHEMA)


def ring_quantities(params: TireParameters, loads, speed: float, runner=None, hold_s: float = 0.3) -> dict:
    """The ring's quantities of the comparison (module docstring) at ``loads`` [N] and ``speed`` [m/s].

    Returns:
        ``{"vertical_stiffness": N/m at loads[1], "slip_stiffness": [N], "cornering_stiffness": [N/rad],
        "relaxation_kappa": [m], "contact_length": [m], "freq_long": Hz, "freq_windup": Hz}``.
    """
    runner = runner or make_runner("python")
    settings, spec = _settings(params), _cornering_spec(hold_s)
    out = {"slip_stiffness": [], "cornering_stiffness": [], "relaxation_kappa": [], "contact_length": []}
    for i, load in enumerate(loads):
        sweep = cornering.sweep_load(runner, settings, float(load), speed, spec)
        a = 0.5 * sweep["free"].contact_length
        c_x = slip_stiffness(params, float(load), speed)
        out["slip_stiffness"].append(c_x)
        out["cornering_stiffness"].append(cornering.cornering_stiffness(sweep["stiffness"])[0])
        out["relaxation_kappa"].append(a + c_x / params.k_bx)
        out["contact_length"].append(2 * a)
        if i == 1:
            out["vertical_stiffness"] = tangent_stiffness(runner, settings, sweep["free"].axle_z, speed)
    out["freq_long"] = math.sqrt(params.k_bx / params.m_b) / (2 * math.pi)
    out["freq_windup"] = math.sqrt(params.k_btheta / params.I_by) / (2 * math.pi)
    return out


def slip_stiffness(params: TireParameters, load: float, speed: float) -> float:
    """The ring's slip stiffness dF_x/dkappa [N] at free rolling, kappa relative to the free-rolling R_e
    (module docstring): C_x R_s / R_e (1 - |z_0|)^2, C_x = k_tx 2 a^2 (Eq. 3.107), z_0 = F_s0 / (3 F_max), R_s the
    brush slip's rolling radius R_e(F_z) (issue 24, :mod:`tire_fmu.models.rolling_radius`; R before it).

    Args:
        params: the set; load: F_z [N]; speed: V [m/s] > 0.
    """
    from ...models.config import ModelConfig
    from ...models.coupled import CoupledTireModel
    from ...models.rolling_radius import law, rolling_radius_law
    from ...physics.longitudinal import friction_limit

    model = CoupledTireModel(params, ModelConfig())
    model.initialise(axle_z=model.axle_height_for_load(load, speed), speed=speed)
    y, c = model.grid.y, model.grid.contact                # y = (dx, dz, vx, vz, theta_r, omega_b, omega_a, F_cx, F_s)
    c_x = params.k_tx * 2.0 * (0.5 * c.length) ** 2
    z0 = abs(y[8]) / (3.0 * friction_limit(params.mu, c.Fz, y[8], y[7])[0])
    R_e = speed / y[6]                                     # free rolling: V / omega
    R_s = law(c.Fz, *rolling_radius_law(params))           # the slip velocity's R_s omega_b
    return float(c_x * R_s / R_e * (1.0 - z0) ** 2)


def file_quantities(mf: MFFile, loads) -> dict:
    """The file's quantities of the comparison (:mod:`.mf61`)."""
    relax = [mf.relaxation_lengths(L) for L in loads]
    return {"vertical_stiffness": mf.vertical_stiffness(),
            "slip_stiffness": [mf.slip_stiffness(L) for L in loads],
            "cornering_stiffness": [mf.cornering_stiffness(L) for L in loads],
            "relaxation_kappa": [r[0] for r in relax], "relaxation_alpha": [r[1] for r in relax],
            **mf.structural()}


def _with(start: TireParameters, x: np.ndarray) -> TireParameters:
    """The start set with the fitted values ``exp(x)`` (foundation factor, k_tx, k_bx)."""
    s, k_tx, k_bx = np.exp(x)
    return start.replace(k_u=start.k_u * s, k_v=start.k_v * s, k_bz=start.k_bz * s, k_tx=float(k_tx),
                         k_bx=float(k_bx))


def _residuals(ring: dict, target: dict) -> np.ndarray:
    """Relative residuals ring / file - 1 of the fitted quantities (module docstring)."""
    r = [VERTICAL_WEIGHT * (ring["vertical_stiffness"] / target["vertical_stiffness"] - 1.0)]
    for key in ("slip_stiffness", "cornering_stiffness", "relaxation_kappa"):
        r += [a / b - 1.0 for a, b in zip(ring[key], target[key])]
    if "FREQ_LONG" in target:
        r.append(ring["freq_long"] / target["FREQ_LONG"] - 1.0)
    return np.array(r)


def _bounds(start: TireParameters) -> tuple[list, list]:
    """ln-bounds: the foundation factor within [0.1, 10] and the specs' ranges of k_u, k_bz, k_tx, k_bx."""
    lo_s = max(0.1, PARAMETER_SPECS["k_u"].minimum / start.k_u, PARAMETER_SPECS["k_bz"].minimum / start.k_bz)
    hi_s = min(10.0, PARAMETER_SPECS["k_u"].maximum / start.k_u, PARAMETER_SPECS["k_bz"].maximum / start.k_bz)
    lo = [math.log(lo_s)] + [math.log(PARAMETER_SPECS[k].minimum) for k in ("k_tx", "k_bx")]
    hi = [math.log(hi_s)] + [math.log(PARAMETER_SPECS[k].maximum) for k in ("k_tx", "k_bx")]
    return lo, hi


def fit_tir(path: str | Path, base: str = DEFAULT_SET, hold_s: float = 0.3, max_nfev: int = 60,
            fmu_check: bool = True) -> IdentificationResult:
    """Fit a ring set to an MF 6.1 / MF-Swift file (module docstring); the result's report is the JSON's content.

    Args:
        path: the ``.tir`` file.
        base: the set that supplies what the file does not map (``parameters/tir.py``).
        hold_s: hold of each slip angle of the cornering rig [s] (0.3 s: C_Falpha within 0.1 % of 0.6 s).
        max_nfev: budget of model evaluations of the least squares.
        fmu_check: evaluate the fitted set once through the FMU as well (cornering and vertical stiffness at
            FNOMIN) and report the difference to the Python route.
    """
    t0 = time.perf_counter()
    tf = read_tir(path)
    start, loader = tir_parameters(tf, base=base)
    mf = MFFile(tf)
    fnom, speed = mf.get("FNOMIN", unit="N"), mf.get("LONGVL", 16.7, unit="m/s")
    loads = [f * fnom for f in LOAD_FRACTIONS]
    target = file_quantities(mf, loads)
    runner = make_runner("python")
    x0 = np.array([0.0, math.log(start.k_tx), math.log(start.k_bx)])

    def fun(x):
        return _residuals(ring_quantities(_with(start, x), loads, speed, runner, hold_s), target)

    sol = least_squares(fun, x0, bounds=_bounds(start), diff_step=1e-3, x_scale=1.0, xtol=1e-8, ftol=1e-10,
                        max_nfev=max_nfev)
    fitted = _with(start, sol.x).replace(name=f"{Path(tf.path).stem}_ring")
    ring = ring_quantities(fitted, loads, speed, runner, hold_s)
    ring.update(_out_of_plane(fitted, loads, speed, runner))
    report = _report(tf.path, loads, speed, start, fitted, sol, target, ring, loader.as_dict())
    if fmu_check:
        report["fmu_check"] = _fmu_check(fitted, loads[1], speed, ring, hold_s)
    report["wall_s"] = time.perf_counter() - t0
    return IdentificationResult("tir", fitted, report, _table(report))


def _out_of_plane(params: TireParameters, loads, speed: float, runner) -> dict:
    """The ring's lateral relaxation lengths (step response) and its out-of-plane belt figures."""
    from ...parameters.out_of_plane import derive_out_of_plane
    from ...parameters.ring3d import load_parameters

    spec = sc.validate({"kind": "lateral_relaxation"}, lateral_relaxation.SCHEMA)
    settings = _settings(params)
    sigma = [lateral_relaxation.step_response(runner, settings, float(L), speed, spec)["sigma"] for L in loads]
    op = derive_out_of_plane(load_parameters().replace(R=params.R), params, lateral_tread="k_tx")
    return {"relaxation_alpha": sigma, "belt_ixx": op.I_bx,
            "freq_lat": math.sqrt(op.K_y / op.m_b) / (2 * math.pi),
            "freq_yaw": math.sqrt(op.K_psi / op.I_bz) / (2 * math.pi)}


def _fmu_check(params: TireParameters, load: float, speed: float, ring: dict, hold_s: float) -> dict:
    """C_Falpha and the vertical stiffness at FNOMIN of the fitted set through the FMU, beside the Python route's."""
    runner = make_runner("fmu")
    settings = _settings(params)
    sweep = cornering.sweep_load(runner, settings, load, speed, _cornering_spec(hold_s))
    c_alpha = cornering.cornering_stiffness(sweep["stiffness"])[0]
    k_z = tangent_stiffness(runner, settings, sweep["free"].axle_z, speed)
    return {"load_N": load, "cornering_stiffness_N_per_rad": {"fmu": c_alpha, "python": ring["cornering_stiffness"][1]},
            "vertical_stiffness_N_per_m": {"fmu": k_z, "python": ring["vertical_stiffness"]},
            "contact_length_m": {"fmu": sweep["free"].contact_length, "python": ring["contact_length"][1]}}


def _pair(file_value, ring_value) -> dict:
    """``{file, ring, relative_error}`` of a scalar or a list."""
    if isinstance(file_value, list):
        return {"file": file_value, "ring": ring_value,
                "relative_error": [r / f - 1.0 for f, r in zip(file_value, ring_value)]}
    return {"file": file_value, "ring": ring_value, "relative_error": ring_value / file_value - 1.0}


def _report(path, loads, speed, start, fitted, sol, target, ring, loader) -> dict:
    """The JSON report: every quantity beside the file's own value, the fit, the loader's report."""
    rep = {"description": f"ring set fitted to the MF property file {path}", "file": str(path), "loads_N": loads,
           "speed_m_per_s": speed,
           "vertical_stiffness_N_per_m": _pair(target["vertical_stiffness"], ring["vertical_stiffness"]),
           "slip_stiffness_N": _pair(target["slip_stiffness"], ring["slip_stiffness"]),
           "cornering_stiffness_N_per_rad": _pair(target["cornering_stiffness"], ring["cornering_stiffness"]),
           "relaxation_length_m": {"longitudinal": _pair(target["relaxation_kappa"], ring["relaxation_kappa"]),
                                   "lateral": _pair(target["relaxation_alpha"], ring["relaxation_alpha"])},
           "contact_length_m": ring["contact_length"]}
    belt = {"BELT_MASS": ("belt_mass_kg", fitted.m_b), "BELT_IYY": ("belt_iyy_kg_m2", fitted.I_by),
            "BELT_IXX": ("belt_ixx_kg_m2", ring["belt_ixx"]), "FREQ_LONG": ("freq_long_Hz", ring["freq_long"]),
            "FREQ_WINDUP": ("freq_windup_Hz", ring["freq_windup"]), "FREQ_LAT": ("freq_lat_Hz", ring["freq_lat"]),
            "FREQ_YAW": ("freq_yaw_Hz", ring["freq_yaw"])}
    for entry, (key, value) in belt.items():
        if entry in target:
            rep[key] = _pair(target[entry], value)
    rep["fit"] = {"free": list(FIT_NAMES), "start": _free_values(start, start), "fitted": _free_values(start, fitted),
                  "residuals": [float(r) for r in sol.fun], "rms_relative_residual": float(np.sqrt(np.mean(sol.fun ** 2))), "vertical_weight": VERTICAL_WEIGHT,
                  "nfev": int(sol.nfev), "status": sol.message,
                  "fitted_to": ["vertical_stiffness", "slip_stiffness x3", "cornering_stiffness x3",
                                "relaxation_length longitudinal x3"] + (["FREQ_LONG"] if "FREQ_LONG" in target else []),
                  "not_fitted": ["relaxation_length lateral", "BELT_IXX", "FREQ_LAT", "FREQ_YAW"]}
    rep["parameters"] = [{"name": k, "unit": PARAMETER_SPECS[k].unit, "start": getattr(start, k),
                           "fitted": getattr(fitted, k)} for k in ("k_u", "k_v", "k_bz", "k_tx", "k_bx")]
    rep["loader"] = loader
    return rep


def _free_values(start: TireParameters, p: TireParameters) -> dict:
    return {"foundation_factor": p.k_u / start.k_u, "k_u": p.k_u, "k_v": p.k_v, "k_bz": p.k_bz, "k_tx": p.k_tx,
            "k_bx": p.k_bx}


def _table(rep: dict) -> list[dict]:
    """Rows (quantity, load, file, ring, relative error) of the comparison, for the CSV and the CLI table."""
    rows = []

    def add(name, pair, loads=None):
        if isinstance(pair["file"], list):
            for L, f, r, e in zip(loads, pair["file"], pair["ring"], pair["relative_error"]):
                rows.append({"quantity": name, "load_N": L, "file": f, "ring": r, "relative_error": e})
        else:
            rows.append({"quantity": name, "load_N": "", "file": pair["file"], "ring": pair["ring"],
                         "relative_error": pair["relative_error"]})

    add("vertical stiffness at FNOMIN [N/m]", rep["vertical_stiffness_N_per_m"])
    add("C_Fkappa [N]", rep["slip_stiffness_N"], rep["loads_N"])
    add("C_Falpha [N/rad]", rep["cornering_stiffness_N_per_rad"], rep["loads_N"])
    add("sigma_kappa [m]", rep["relaxation_length_m"]["longitudinal"], rep["loads_N"])
    add("sigma_alpha [m] (not fitted)", rep["relaxation_length_m"]["lateral"], rep["loads_N"])
    for key, label in (("belt_mass_kg", "BELT_MASS [kg]"), ("belt_iyy_kg_m2", "BELT_IYY [kg.m2]"),
                       ("belt_ixx_kg_m2", "BELT_IXX [kg.m2] (not fitted)"), ("freq_long_Hz", "FREQ_LONG [Hz]"),
                       ("freq_windup_Hz", "FREQ_WINDUP [Hz]"), ("freq_lat_Hz", "FREQ_LAT [Hz] (not fitted)"),
                       ("freq_yaw_Hz", "FREQ_YAW [Hz] (not fitted)")):
        if key in rep:
            add(label, rep[key])
    return rows


def export_tir(parameter_set: str | Path, path: str | Path, fnomin: float = 4000.0, speed: float = 60 / 3.6) -> Path:
    """Write a parameter set as a ``.tir`` (``parameters/tir.py``) with its informational MF-Swift entries:
    FNOMIN, LONGVL and the ring's tangent vertical stiffness there (``scenarios.rig.tangent_stiffness`` of free
    rolling, the Python backend).

    Args:
        parameter_set: a built-in set, a TOML or a ``.tir`` file.
        path: the file to write.
        fnomin: nominal load of the informational entries [N] (default 4 kN: the built-in sets' reference load
            of k_tx, C_x = 20 F_z at 4 kN).
        speed: LONGVL [m/s] (default 60 km/h, the validation scenarios' speed).
    """
    from ...parameters import load_parameter_set
    from ...parameters.tir import write_tir
    from ...scenarios.rig import free_rolling

    params = load_parameter_set(parameter_set)
    runner = make_runner("python")
    settings = _settings(params)
    free = free_rolling(runner, settings, fnomin, speed)
    k_z = tangent_stiffness(runner, settings, free.axle_z, speed)
    return write_tir(params, path, {"FNOMIN": float(fnomin), "LONGVL": float(speed), "VERTICAL_STIFFNESS": k_z},
                     description=f"tire-fmu parameter set {params.name} (tire-fmu tir export)")
