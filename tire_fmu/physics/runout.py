"""Radial run-out of the tire (Ch. 4, 7): profiles of the tread-thickness variation lambda_R(theta).

Radial run-out of the centre line (RRoc) enters the contact model as a variation of the tread thickness,
h0 + lambda_R(theta) (Eq. 4.119), where theta is the material angle of the tire (the profile rotates with
the tire).  Profiles:

- :class:`RunoutProfile.from_samples` -- a trace over one revolution (e.g. 256 samples, as the rig
  records), interpolated onto any angle by a periodic cubic spline (Fig. 4.3a);
- :class:`RunoutProfile.from_harmonics` -- lambda(theta) = sum_k (pp_k / 2) cos(k theta - phase_k), with
  peak-to-peak amplitudes pp_k [m] and phases [rad];
- :func:`reconstruct_runout` -- the harmonic superposition of Sec. 7.3: a random profile with harmonics up
  to the 30th whose first harmonic has exactly the peak-to-peak RRoc1H and whose total peak-to-peak equals
  RRoc within 1e-4 mm.

Amplitude law of the reconstruction (:data:`AMPLITUDE_LAWS`).  Sec. 7.3: "a continuous curve of a
fluctuating radius in one period is constructed by superimposing the sinusoidal functions up to the 30th
order.  The amplitude and phase of each order of the sinusoidal function are chosen randomly" -- nothing
makes the amplitude depend on the order, so the default law is ``"uniform"``: the relative amplitudes of
orders 2..30 are independent uniform(0.2, 1) draws, then scaled together to the RRoc target.  The package's
first reading, ``"inverse_order"`` (the same draws divided by k, "so that the profile stays smooth"), and
``"inverse_order_squared"`` (divided by k^2) remain as options.  The law matters because the LSU machine
does not see all orders alike: the footprint and the 12-harmonic filter pass orders 1-8 at ~207 N/mm of
run-out and almost nothing above order 16 (GA set, 60 rpm), so a law that puts the profile's peak-to-peak
into high orders lowers the RFV of a given RRoc.  Evidence (README, "LSU run-out law"): with the uniform law
the mean RFV of Table 7.3 is within 10 % of the thesis's Monte Carlo, with 1/k it is 21-27 % high.  The draws
come after the phases and the same uniform(0.2, 1) numbers serve every law, so ``"inverse_order"``
reproduces the package's earlier profiles bit for bit.

The force-variation metrics of uniformity machines are in :mod:`tire_fmu.scenarios.signals`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from ..numerics.csvdata import read_numeric_csv

DENSE = 8192  # samples per revolution used to measure the peak-to-peak of a profile


#: Amplitude laws of the reconstruction: name -> exponent p of the relative amplitude u_k / k^p (module docstring).
AMPLITUDE_LAWS = {"uniform": 0, "inverse_order": 1, "inverse_order_squared": 2}
DEFAULT_AMPLITUDE_LAW = "uniform"


class RunoutError(ValueError):
    """A run-out profile or target is invalid."""


def harmonic_amplitudes(rng: np.random.Generator, max_order: int, law: str = DEFAULT_AMPLITUDE_LAW) -> np.ndarray:
    """Relative amplitudes of orders 1..max_order of a reconstructed profile: u_k / k^p, u_k ~ uniform(0.2, 1).

    Args:
        rng: the generator, right after the phases were drawn (the draws of every law are the same numbers).
        max_order: highest order K.
        law: a key of :data:`AMPLITUDE_LAWS` (p = 0, 1, 2).

    Returns:
        array (K,); entry 0 (the first harmonic) is replaced by RRoc1H in :func:`reconstruct_runout`.

    Raises:
        RunoutError: an unknown law.
    """
    if law not in AMPLITUDE_LAWS:
        raise RunoutError(f"run-out amplitude law {law!r} must be one of {', '.join(AMPLITUDE_LAWS)}")
    k = np.arange(1, max_order + 1)
    u = rng.uniform(0.2, 1.0, size=max_order)
    p = AMPLITUDE_LAWS[law]
    return u / k ** p if p else u


@dataclass
class RunoutProfile:
    """Radial run-out lambda_R(theta) [m] over one revolution of the tire (periodic in theta [rad])."""

    kind: str
    harmonics: np.ndarray | None = None     # (K, 3): order, peak-to-peak [m], phase [rad]
    spline: CubicSpline | None = None

    @classmethod
    def from_harmonics(cls, orders: Sequence[int], peak_to_peak: Sequence[float],
                       phases: Sequence[float]) -> "RunoutProfile":
        """Profile from harmonics: orders k >= 1, peak-to-peak amplitudes [m] and phases [rad]."""
        k = np.asarray(orders, dtype=float)
        a = np.asarray(peak_to_peak, dtype=float)
        ph = np.asarray(phases, dtype=float)
        if not (k.shape == a.shape == ph.shape) or k.ndim != 1:
            raise RunoutError("harmonic orders, amplitudes and phases must be 1-D arrays of equal length")
        if not (np.all(np.isfinite(k)) and np.all(np.isfinite(a)) and np.all(np.isfinite(ph))):
            raise RunoutError("harmonic orders, amplitudes and phases must be finite")
        if np.any(k < 1) or np.any(k != np.round(k)):
            raise RunoutError(f"harmonic orders must be integers >= 1, got {k.tolist()}")
        if np.any(a < 0) or np.any(a > 0.01):
            raise RunoutError(f"harmonic peak-to-peak amplitudes must be in [0, 0.01] m, got {a.tolist()}")
        return cls("harmonics", harmonics=np.column_stack([k, a, ph]))

    @classmethod
    def from_samples(cls, values: Sequence[float]) -> "RunoutProfile":
        """Profile from N >= 8 equally spaced samples over one revolution [m] (periodic cubic spline)."""
        v = np.asarray(values, dtype=float)
        if v.ndim != 1 or len(v) < 8:
            raise RunoutError(f"a run-out trace needs at least 8 samples over one revolution, got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise RunoutError("run-out samples must be finite")
        if np.ptp(v) > 0.01:
            raise RunoutError(f"run-out peak-to-peak {np.ptp(v) * 1e3:.3f} mm exceeds 10 mm")
        theta = 2 * np.pi * np.arange(len(v) + 1) / len(v)
        return cls("samples", spline=CubicSpline(theta, np.append(v, v[0]), bc_type="periodic"))

    @classmethod
    def from_csv(cls, path: str | Path) -> "RunoutProfile":
        """Read a trace: one column of run-out [m] (equally spaced), or two columns (angle [deg], run-out [m])."""
        arr = read_numeric_csv(path, (1, 2), RunoutError, "run-out")
        if arr.shape[1] == 1:
            return cls.from_samples(arr[:, 0])
        angle = np.deg2rad(arr[:, 0])
        if np.any(np.diff(angle) <= 0) or angle[0] < 0 or angle[-1] >= 2 * np.pi:
            raise RunoutError(f"{path}: angles must increase strictly within [0, 360) degrees")
        n = len(angle)
        grid = 2 * np.pi * np.arange(n) / n
        return cls.from_samples(np.interp(grid, angle, arr[:, 1], period=2 * np.pi))

    def __call__(self, theta: np.ndarray) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        if self.kind == "harmonics":
            k, a, ph = self.harmonics.T
            return (0.5 * a[:, None] * np.cos(k[:, None] * theta.reshape(1, -1) - ph[:, None])).sum(0).reshape(theta.shape)
        return self.spline(np.mod(theta, 2 * np.pi))

    def peak_to_peak(self) -> float:
        """Peak-to-peak of the profile [m], measured on 8192 points per revolution."""
        return float(np.ptp(self(2 * np.pi * np.arange(DENSE) / DENSE)))

    def first_harmonic_peak_to_peak(self) -> float:
        """Peak-to-peak of the profile's first harmonic [m]."""
        v = self(2 * np.pi * np.arange(DENSE) / DENSE)
        return float(4.0 * np.abs(np.fft.rfft(v)[1]) / DENSE)


def reconstruct_runout(rroc: float, rroc1h: float, seed: int, max_order: int = 30,
                       tol: float = 1e-7, amplitude_law: str = DEFAULT_AMPLITUDE_LAW) -> RunoutProfile:
    """Random run-out profile with given peak-to-peak RRoc and first-harmonic peak-to-peak RRoc1H (Sec. 7.3).

    Harmonics 2..max_order get random relative amplitudes (:func:`harmonic_amplitudes`: uniform(0.2, 1)
    divided by k^p of the ``amplitude_law``) and random phases; the first harmonic has exactly ``rroc1h``
    and a random phase; the higher harmonics are then scaled together (``scipy.optimize.brentq``) until the
    total peak-to-peak equals ``rroc`` within ``tol`` (1e-4 mm, the thesis's criterion).

    Args:
        rroc: target peak-to-peak run-out [m], > 0.
        rroc1h: target peak-to-peak of the first harmonic [m], 0 <= rroc1h <= rroc.
        seed: seed of the random amplitudes and phases (same seed -> identical profile).
        max_order: highest harmonic (30 in the thesis).
        tol: tolerance on the peak-to-peak [m].
        amplitude_law: ``"uniform"`` (the thesis's reading, default), ``"inverse_order"`` or
            ``"inverse_order_squared"`` (module docstring).

    Raises:
        RunoutError: impossible targets (rroc1h > rroc, negative or non-finite values).
    """
    for name, v in (("RRoc", rroc), ("RRoc1H", rroc1h)):
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
            raise RunoutError(f"{name} = {v!r} m must be finite and >= 0")
    if rroc <= 0 or rroc > 0.01:
        raise RunoutError(f"RRoc = {rroc!r} m must be in (0, 0.01] m")
    if rroc1h > rroc * (1 + 1e-12):
        raise RunoutError(f"impossible target: RRoc1H = {rroc1h * 1e3:.4f} mm exceeds RRoc = {rroc * 1e3:.4f} mm "
                          "(a profile's peak-to-peak is at least that of its first harmonic)")
    if not isinstance(seed, (int, np.integer)):
        raise RunoutError(f"seed = {seed!r} must be an integer")
    rng = np.random.default_rng(int(seed))
    k = np.arange(1, max_order + 1)
    phases = rng.uniform(0, 2 * np.pi, size=max_order)
    amps = harmonic_amplitudes(rng, max_order, amplitude_law)      # drawn after the phases (module docstring)
    theta = 2 * np.pi * np.arange(DENSE) / DENSE
    first = 0.5 * rroc1h * np.cos(theta - phases[0])
    higher = (0.5 * amps[1:, None] * np.cos(k[1:, None] * theta[None, :] - phases[1:, None])).sum(0)

    def pp(c):
        return float(np.ptp(first + c * higher)) - rroc

    if abs(pp(0.0)) <= tol:
        c = 0.0
    else:
        hi = 1.0
        while pp(hi) < 0:
            hi *= 2.0
        c = brentq(pp, 0.0, hi, xtol=1e-15, rtol=1e-15, maxiter=500)
    pp_amps = np.concatenate([[rroc1h], c * amps[1:]])
    prof = RunoutProfile.from_harmonics(k, pp_amps, phases)
    if abs(prof.peak_to_peak() - rroc) > tol:  # pragma: no cover - guarded by brentq
        raise RunoutError("reconstruction did not reach the peak-to-peak tolerance")
    return prof


def runout_from_spec(spec) -> RunoutProfile | None:
    """Build a run-out profile from an FMU/scenario specification.

    Accepted: ``""``/None (uniform tire); a CSV path; ``"harmonics:1=PP@PHASE_DEG,2=..."`` (PP in m);
    ``"random:rroc=M,rroc1h=M,seed=N[,law=LAW]"`` (Sec. 7.3 reconstruction, metres; LAW one of
    :data:`AMPLITUDE_LAWS`, default ``uniform``); a :class:`RunoutProfile`.
    """
    if spec is None or spec == "":
        return None
    if isinstance(spec, RunoutProfile):
        return spec
    if not isinstance(spec, str):
        raise RunoutError(f"run-out spec must be a string, got {spec!r}")
    text = spec.strip()
    if text.startswith("harmonics:"):
        orders, pps, phs = [], [], []
        for item in filter(None, (s.strip() for s in text[len("harmonics:"):].split(","))):
            try:
                k, rest = item.split("=")
                pp, _, ph = rest.partition("@")
                orders.append(int(k))
                pps.append(float(pp))
                phs.append(math.radians(float(ph or 0.0)))
            except ValueError:
                raise RunoutError(f"run-out spec {spec!r}: item {item!r} is not K=PP[@PHASE_DEG]") from None
        return RunoutProfile.from_harmonics(orders, pps, phs)
    if text.startswith("random:"):
        fields = {}
        for item in filter(None, (s.strip() for s in text[len("random:"):].split(","))):
            key, eq, val = item.partition("=")
            if not eq:
                raise RunoutError(f"run-out spec {spec!r}: {item!r} is not key=value")
            fields[key.strip()] = val.strip()
        if not {"rroc", "rroc1h", "seed"} <= set(fields) <= {"rroc", "rroc1h", "seed", "law"}:
            raise RunoutError(f"run-out spec {spec!r} needs rroc, rroc1h and seed (and optionally law)")
        try:
            return reconstruct_runout(float(fields["rroc"]), float(fields["rroc1h"]), int(fields["seed"]),
                                      amplitude_law=fields.get("law", DEFAULT_AMPLITUDE_LAW))
        except ValueError as exc:
            raise RunoutError(f"run-out spec {spec!r}: {exc}") from None
    return RunoutProfile.from_csv(text)
