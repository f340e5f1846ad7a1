"""A vehicle's recorded tire on the rough road: the front-left tire's inputs from the vehicle's project master on the
4 mm random road at 60 km/h (``scenarios/vehicle_rough_road.toml`` at the tires' 0.5 ms step, 1 ms communication
steps, t = 0 .. 1.56 s; the other inputs were 0 or, for the lateral ones, below 3e-16), replayed through the FMU's
model (shared by ``test_rough_road_restart.py`` and ``test_mesh_convergence.py``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tire_fmu.models.config import ModelConfig
from tire_fmu.models.registry import create_model
from tire_fmu.parameters import load_parameter_set

DATA = Path(__file__).parent / "data" / "rough_road_tire_fl.npz"


def replay(internal_step: float = 5e-4, n_nodes: int = 360) -> tuple[np.ndarray, np.ndarray]:
    """Run the recorded inputs through the FMU's model (``coupled``: the ring with its out-of-plane layer) at
    ``internal_step`` [s] on ``n_nodes`` ring nodes; (times [s], F_z [N]) at the ends of the communication steps."""
    d = np.load(DATA)
    params = load_parameter_set("thesis_205_55R16_identified", n_nodes=n_nodes)
    config = ModelConfig(internal_step=internal_step, road_profile="random:rms=0.004,seed=1", spin_mode="torque")
    model = create_model("coupled", params, config)
    model.inner.set_lateral_position(float(d["axle_y"]))
    x, z, v, tq = d["axle_x"], d["axle_z"], d["speed"], d["drive_torque"]
    model.initialise(axle_x=x[0], axle_z=z[0], speed=v[0], road_height=0.0, drive_torque=tq[0], time=0.0)
    fz = np.empty(len(x))
    for k in range(len(x)):             # inputs sampled at t_k, held over [t_k, t_k + 1 ms] (the master's Jacobi step)
        fz[k] = model.step(1e-3, 0.0, float(x[k]), float(z[k]), float(v[k]), float(tq[k])).Fz
    return d["time"] + 1e-3, fz
