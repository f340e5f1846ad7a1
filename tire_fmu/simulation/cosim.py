"""Quarter-car co-simulation master on fmpy: the TireRing FMU coupled with the QuarterCar FMU.

Coupling (fixed communication step ``dt``): the quarter car's ``axle_z`` (wheel-centre height) drives the
tire's ``axle_z`` input; the tire's ``Fz`` (vertical force on the axle) drives the quarter car's ``Fz``
input. The axle stays at ``axle_x = 0`` and the road moves under it at ``speed`` (the model's road
coordinate advances by the integral of ``speed``), so the cleat of ``road_profile`` arrives at
``position / speed``.

Coupling schemes (``coupling``):

- ``"jacobi"`` (default): both FMUs step [t_k, t_k + dt] from the values exchanged at t_k; the tire gets
  ``axle_z(t_k)`` (it extrapolates the axle motion with the slope of its last two input samples) and the
  quarter car holds ``Fz(t_k)`` over the step. Timing-consistent and parallelisable; one step of coupling
  delay in each direction.
- ``"gauss_seidel"``: the quarter car steps first with ``Fz(t_k)``; the tire then steps with the new
  ``axle_z(t_k + dt)`` (so the tire leads the axle by one step of its extrapolation).

Both are explicit (no iteration): stable here because dt = 1 ms is far below the wheel-hop period
(about 80 ms). Initialisation: the axle height that carries ``(m_s + m_u) g`` is found on the tire's
static equilibrium (its outputs are initial unknowns, read in initialisation mode); the quarter car starts
in its static equilibrium at that height.

The scenario ``scenarios/quarter_car_cleat.toml`` (kind ``quarter_car``) is :mod:`tire_fmu.scenarios.quarter_car`.

With ``backend="python"`` the same master loop drives the two models through Python runners (the tire's
:class:`~tire_fmu.models.instance.TireInstance` and ``fmu_build/quarter_car_model.QuarterCarModel``, the objects
the two FMUs wrap), in-process with no FMI layer: the two backends agree bit for bit.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Mapping

import numpy as np

from ..models import statics
from .runner import free_radius

COUPLINGS = ("jacobi", "gauss_seidel")

#: Quarter-car values of the demo (issue 4): sprung 350 kg, unsprung 40 kg, 20 kN/m, 1.5 kN.s/m.
DEFAULT_VEHICLE = {"m_s": 350.0, "m_u": 40.0, "k_s": 20000.0, "c_s": 1500.0, "g": 9.81}

TIRE_SIGNALS = ("Fz", "Fx", "My", "omega", "contact_length", "loaded_radius")
QC_SIGNALS = ("axle_z", "axle_vz", "body_z", "body_vz", "body_acc", "suspension_force")


# ---- components: the runners of the tire and the quarter car ---------------------------------------------------
def _components(backend: str, tire_fmu: str | Path | None = None, qc_fmu: str | Path | None = None):
    if backend == "fmu":
        from .fmu_runner import FmuRunner
        from .fmu_cache import ensure_fmu

        return (FmuRunner(Path(tire_fmu) if tire_fmu else ensure_fmu("TireRing"), instance_name="tire"),
                FmuRunner(Path(qc_fmu) if qc_fmu else ensure_fmu("QuarterCar"), instance_name="quarter_car"))
    if backend == "python":
        from fmu_build.quarter_car_model import QuarterCarModel

        from .python_runner import PythonRunner

        return PythonRunner(), PythonRunner(instance_factory=lambda log: QuarterCarModel(log=log))
    raise ValueError(f"unknown backend {backend!r}: use 'fmu' or 'python'")


def _initialise(tire, qc, tire_parameters: Mapping, veh: Mapping, load: float, speed: float):
    """Both in static equilibrium: the axle height that carries ``load`` on the tire, the car at rest on it.

    Returns:
        (axle height z0 [m], the first sample of every signal).
    """
    tire.enter_initialisation(tire_parameters)
    z0 = static_axle_height(tire, load, speed, free_radius(tire_parameters))
    tire.set({"axle_z": z0, "speed": speed, "axle_x": 0.0, "road_height": 0.0, "drive_torque": 0.0})
    tire.exit_initialisation()
    qc.enter_initialisation({**veh, "axle_z0": z0})
    first_tire = tire.get(TIRE_SIGNALS)
    qc.set({"Fz": first_tire["Fz"]})
    qc.exit_initialisation()
    return z0, {**first_tire, **qc.get(QC_SIGNALS)}


def _step_loop(tire, qc, rec: dict, first: Mapping, speed: float, dt: float, n: int, coupling: str) -> None:
    """n communication steps of the coupled pair (Jacobi or Gauss-Seidel, module docstring) into ``rec``."""
    fz, z = first["Fz"], first["axle_z"]
    road = {"speed": speed, "axle_x": 0.0, "road_height": 0.0, "drive_torque": 0.0}
    for k in range(n):
        t = k * dt
        _step(qc, t, dt, {"Fz": fz})
        if coupling == "jacobi":
            _step(tire, t, dt, {**road, "axle_z": z})
            q = qc.get(QC_SIGNALS)
        else:
            q = qc.get(QC_SIGNALS)
            _step(tire, t, dt, {**road, "axle_z": q["axle_z"]})
        tr = tire.get(TIRE_SIGNALS)
        fz, z = tr["Fz"], q["axle_z"]
        for name, value in tr.items():
            rec[name][k + 1] = value
        for name, value in q.items():
            rec[name][k + 1] = value


def _step(runner, t: float, dt: float, inputs: Mapping[str, float]) -> None:
    runner.time = t
    runner.step(dt, inputs)


# ---- the master ------------------------------------------------------------------------------------------------
def static_axle_height(tire, load: float, speed: float, free_radius: float) -> float:
    """Axle height [m] whose static tire force equals ``load`` [N]; ``tire`` is a runner in initialisation mode."""
    def fz(z):
        tire.set({"axle_z": z, "speed": speed, "axle_x": 0.0, "road_height": 0.0, "drive_torque": 0.0})
        return tire.get(["Fz"])["Fz"]

    return statics.axle_height_for_load(fz, load, free_radius)


def cosimulate(tire_parameters: Mapping, vehicle: Mapping, speed: float, duration: float, dt: float,
               coupling: str = "jacobi", backend: str = "fmu", tire_fmu: str | Path | None = None,
               qc_fmu: str | Path | None = None) -> dict[str, np.ndarray]:
    """Co-simulate the tire and the quarter car; return the exchanged and monitored signals.

    Args:
        tire_parameters: TireRing parameters (FMU variable names: parameter_set, road_profile, n_nodes, ...).
        vehicle: quarter-car parameters (m_s [kg], m_u [kg], k_s [N/m], c_s [N.s/m], g [m/s2]).
        speed: rolling speed [m/s].
        duration: simulated time [s].
        dt: communication step [s].
        coupling: "jacobi" or "gauss_seidel" (module docstring).
        backend: "fmu" (both FMUs through fmpy) or "python" (in-process objects, same loop).
        tire_fmu, qc_fmu: FMU paths (default: cached builds of the current sources).

    Returns:
        ``time`` (n + 1,) [s] and every signal of TIRE_SIGNALS / QC_SIGNALS (n + 1,), sample 0 after
        initialisation, plus scalars ``axle_z0`` [m], ``static_load`` [N] and the wall times [s]
        ``instantiate_s`` (both components' instantiations, not a build of an FMU), ``initialise_s`` (the axle-height search and both
        initialisations) and ``stepping_wall_s`` (the stepping loop: both components' steps and the exchange
        between them) as 0-d arrays.
    """
    if coupling not in COUPLINGS:
        raise ValueError(f"coupling = {coupling!r} must be one of {COUPLINGS}")
    veh = {**DEFAULT_VEHICLE, **{k: float(v) for k, v in vehicle.items()}}
    load = (veh["m_s"] + veh["m_u"]) * veh["g"]
    n = int(round(duration / dt))
    tire, qc = _components(backend, tire_fmu, qc_fmu)
    t_init = time.perf_counter()
    try:
        z0, first = _initialise(tire, qc, tire_parameters, veh, load, speed)
        initialise_s = time.perf_counter() - t_init
        rec = {k: np.empty(n + 1) for k in TIRE_SIGNALS + QC_SIGNALS}
        for k in rec:
            rec[k][0] = first[k]
        t_loop = time.perf_counter()
        _step_loop(tire, qc, rec, first, speed, dt, n, coupling)
        stepping_wall = time.perf_counter() - t_loop
    finally:
        tire.close()
        qc.close()
    rec["time"] = np.arange(n + 1) * dt
    rec["axle_z0"] = np.array(z0)
    rec["static_load"] = np.array(load)
    rec["stepping_wall_s"] = np.array(stepping_wall)
    rec["instantiate_s"] = np.array(tire.instantiate_s + qc.instantiate_s)
    rec["initialise_s"] = np.array(initialise_s)
    return rec
