"""The flexible ring's node mesh on a rough road (issue 23, speed): the vehicle's tires run 180 nodes.

The thesis solves the ring on 360 nodes (Sec. 3.4.2), and the project's parameter sets keep that. ``n_nodes`` is a
discretisation parameter: the tread stiffness is given per arc length and each node takes the share of its own arc
(``parameters/sets.py``), so a coarser mesh is the same tire, discretised more coarsely.  The contact solve is most
of a rough-road step, and its cost grows with the nodes in contact (the Newton matrix is 3 n_a square), so the
vehicle package runs its tires on 180 nodes (``scenarios/vehicle_rough_road.toml``, ``[tire] n_nodes``).

These tests check that choice with the inputs a vehicle gave one of its tires. The file holds the front-left tire's
inputs from the vehicle's project master on the 4 mm random road at 60 km/h, 1.56 s at 1 ms (see
``recorded_tire.py``). The reference is the thesis's 360 nodes.
- The error falls as the mesh is refined (120 > 180 > 240 nodes): a mesh study, not a tuned pair.
- At 180 nodes the F_z history differs from 360 nodes by at most 0.5 % of its dynamic part (rms of the difference
  over the rms of F_z - mean). Measured on this file: 0.15 / 0.31 / 0.82 % at 240 / 180 / 120 nodes (about second
  order in the node spacing); 0.26 % on the benchmarks' single-tire rough road (3000 steps, 5.7 kN). The mean F_z
  moves by -0.04 % at 180 nodes.
- The ride band's F_z spectrum (0.5-30 Hz, Welch) agrees within 1 %.
The 0.5 % is a ride criterion: a 0.5 % error in the wheel load's dynamic part is below the spread of the tire
parameters themselves (Table 7.3's input uncertainties are several per cent). At vehicle level, the body
acceleration RMS of the full 8 s run differs by 0.003 % (README "A vehicle in 5 minutes").
"""

import numpy as np
import pytest
from recorded_tire import replay
from scipy import signal


@pytest.fixture(scope="module")
def histories() -> dict[int, np.ndarray]:
    return {n: replay(n_nodes=n)[1] for n in (360, 240, 180, 120)}


def _relative_error(fz: np.ndarray, ref: np.ndarray) -> float:
    """rms(F_z - F_z,ref) / rms(F_z,ref - mean), after the first 0.1 s (the start's transient is shared)."""
    a, b = fz[100:], ref[100:]
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.std(b))


def test_rough_road_fz_converges_with_the_mesh(histories):
    ref = histories[360]
    assert np.std(ref[100:]) > 300.0                       # a real ride excitation (about 880 N rms here)
    errors = {n: _relative_error(histories[n], ref) for n in (240, 180, 120)}
    assert errors[120] > errors[180] > errors[240] > 0.0   # refinement converges
    assert errors[180] <= 5e-3                             # the vehicle's mesh: 0.5 % of the dynamic load
    assert abs(np.mean(histories[180][100:]) / np.mean(ref[100:]) - 1.0) <= 1e-3    # static load to 0.1 %


def test_ride_band_spectrum_of_the_vehicle_mesh(histories):
    ref, fz = histories[360][100:], histories[180][100:]
    f, p_ref = signal.welch(ref - ref.mean(), fs=1000.0, nperseg=512)
    _, p = signal.welch(fz - fz.mean(), fs=1000.0, nperseg=512)
    band = (f >= 0.5) & (f <= 30.0)
    assert band.sum() >= 10
    assert p[band].sum() / p_ref[band].sum() == pytest.approx(1.0, abs=0.01)
