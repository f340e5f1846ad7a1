"""Road surfaces sampled by the contact solver at each contact node's own position.

Conventions (TYDEX-like road frame): ``s`` [m] is the road coordinate, increasing in the direction of
travel; heights are in metres, up positive, relative to the reference plane.  A :class:`Road` combines

- a *base surface* under the wheel: flat, or a drum of radius R_d (convex circle, for drum rigs), expressed
  as height versus the horizontal offset x from the point below the axle, and
- a *profile* of obstacles along the road coordinate (cleats, steps, potholes, a CSV trace), which moves
  under the wheel as it travels (on a drum: wrapped on the drum surface).

The contact solver asks for ``road.height(s_axle, x_offsets)``: the height of the road at horizontal offsets
``x_offsets`` (forward positive) from the axle when the point of the road under the axle is ``s_axle``.
"""

from __future__ import annotations

import csv
import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ..numerics._jit import kernel
from ..numerics.csvdata import read_numeric_csv


class RoadError(ValueError):
    """A road or profile definition is invalid."""


def _check_positive(name: str, value: float, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise RoadError(f"road parameter {name!r} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise RoadError(f"road parameter {name!r} = {value!r} must be finite and {bound}")
    return v


def _check_finite(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise RoadError(f"road parameter {name!r} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise RoadError(f"road parameter {name!r} = {value!r} must be finite")
    return v


class Profile:
    """Obstacle profile z(s) along the road coordinate; subclasses implement :meth:`height`.

    Attributes:
        cross_slope: dz/dy [1] of the world road across it (y to the left): the road at lateral position y is the
            profile plus cross_slope * y (``cross_slope=`` in a profile spec; 0: constant across y).
    """

    cross_slope = 0.0

    def height(self, s: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def extent(self) -> tuple[float, float]:
        """Road-coordinate interval outside of which the profile is flat (height 0)."""
        return (-math.inf, math.inf)

    def max_height(self) -> float:
        """Largest height of the profile [m] (used to bound the contact search)."""
        return 0.0

    def mean_height(self, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
        """Mean height over [s0, s1] (elementwise, s1 > s0); default: 8-point Gauss-Legendre."""
        s0 = np.asarray(s0, dtype=float)
        s1 = np.asarray(s1, dtype=float)
        xg, wg = _GAUSS8
        mid = 0.5 * (s0 + s1)
        half = 0.5 * (s1 - s0)
        pts = mid[..., None] + half[..., None] * xg
        return 0.5 * (self.height(pts) * wg).sum(-1)

    def constant_regions(self) -> tuple[float, float, float, float, float, float]:
        """The two regions where the profile is known to be constant, as :func:`region_level` takes them.

        ``(lo_end, lo_closed, lo_level, hi_start, hi_closed, hi_level)``: an interval [s0, s1] with s1 < lo_end
        (s1 <= lo_end if lo_closed) sees the height lo_level, one with s0 > hi_start (>= if hi_closed) sees
        hi_level.  Default: outside :meth:`extent` the profile is flat at height 0.
        """
        e0, e1 = self.extent()
        return float(e0), 0.0, 0.0, float(e1), 0.0, 0.0

    def constant_on(self, s0: float, s1: float) -> float | None:
        """The profile's height if it is constant on [s0, s1] (one of :meth:`constant_regions`), else None."""
        found, level = region_level(float(s0), float(s1), *self.constant_regions())
        return level if found else None


_GAUSS8 = np.polynomial.legendre.leggauss(8)


@kernel
def region_level(s0, s1, lo_end, lo_closed, lo_level, hi_start, hi_closed, hi_level):
    """(True, height) if [s0, s1] [m] lies in one of a profile's constant regions (:meth:`Profile.constant_regions`),
    else (False, 0.0).  Compiled: the model's communication step (:mod:`.ring_step`) decides with it whether the
    footprint sees a level road (the flat-road table) or needs a full contact solve, as :meth:`Profile.constant_on`
    does."""
    if s1 < lo_end or (lo_closed != 0.0 and s1 <= lo_end):
        return True, lo_level
    if s0 > hi_start or (hi_closed != 0.0 and s0 >= hi_start):
        return True, hi_level
    return False, 0.0


#: intervals within which :func:`_interp_mean` hunts a point's interval from the previous point's; farther, it bisects
HUNT_STEPS = 16


@kernel
def _interp_mean(s0, s1, s, z, period, xg, wg):
    """Mean height over [s0_i, s1_i] of the piecewise-linear profile (s, z): the 8-point Gauss-Legendre rule of
    :meth:`Profile.mean_height` on the linear interpolation of ``np.interp`` (held constant beyond the ends).

    Compiled: tabulated and random roads are sampled under every band node at every step.  The interval of
    each point is hunted from the previous point's (the points of neighbouring segments are close).

    Args:
        s0, s1: segment ends [m], shape (n,).
        s, z: samples of the profile, s strictly increasing, shape (M,), M >= 2.
        period: the profile's period [m] (the coordinate is taken modulo it), or 0 for none.
        xg, wg: Gauss-Legendre nodes and weights on [-1, 1], shape (8,).

    Returns:
        Mean heights [m], shape (n,).
    """
    n = len(s0)
    M = len(s)
    out = np.empty(n)
    t = np.empty(8)
    j = -1
    for i in range(n):
        mid = 0.5 * (s0[i] + s1[i])
        half = 0.5 * (s1[i] - s0[i])
        for k in range(8):
            x = mid + half * xg[k]
            if period > 0.0 and (x < 0.0 or x >= period):
                x = np.mod(x, period)            # (np.mod is the identity on [0, period))
            if x < s[0]:
                h = z[0]
            elif x >= s[M - 1]:
                h = z[M - 1]
            else:
                # hunted from the previous point's interval, bisected when that is far: where the points wrap
                # around a periodic profile's seam (a footprint over road coordinate 0) the hunt would cross the
                # whole profile sample by sample (100 000 samples of the benchmarks' random road: 0.15 ms a call)
                if j < 0 or x < s[max(j - HUNT_STEPS, 0)] or x >= s[min(j + HUNT_STEPS + 1, M - 1)]:
                    j = np.searchsorted(s, x, side="right") - 1
                while s[j + 1] <= x:
                    j += 1
                while s[j] > x:
                    j -= 1
                # np.interp's formula: slope times the offset from the left sample
                slope = (z[j + 1] - z[j]) / (s[j + 1] - s[j])
                h = slope * (x - s[j]) + z[j]
            t[k] = h * wg[k]
        # the pairwise order of numpy's sum over 8 terms
        out[i] = 0.5 * (((t[0] + t[1]) + (t[2] + t[3])) + ((t[4] + t[5]) + (t[6] + t[7])))
    return out


@kernel
def remainder(a, b):
    """``numpy.mod(a, b)`` of two floats, bit for bit (numpy's npy_remainder: fmod with the sign of b)."""
    mod = np.fmod(a, b)                                 # exact (fmod never rounds)
    if b == 0.0:
        return mod
    if mod != 0.0:
        if (b < 0.0) != (mod < 0.0):
            mod += b
    else:
        mod = math.copysign(0.0, b)
    return mod


@kernel
def interp_point(x, xp, fp):
    """``numpy.interp(x, xp, fp)`` at one point, bit for bit (numpy's arr_interp: the ends held, the slope
    formula and its NaN fallbacks); xp strictly increasing, len >= 2."""
    n = len(xp)
    if np.isnan(x):
        return x
    if x > xp[n - 1]:
        return fp[n - 1]
    if x < xp[0]:
        return fp[0]
    j = np.searchsorted(xp, x, side="right") - 1          # the last j with xp[j] <= x
    if j == n - 1 or xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    r = slope * (x - xp[j]) + fp[j]
    if np.isnan(r):
        r = slope * (x - xp[j + 1]) + fp[j + 1]
        if np.isnan(r) and fp[j] == fp[j + 1]:
            r = fp[j]
    return r


#: the compiled segment mean and its Gauss-Legendre rule (public names, for the model's compiled step)
interp_mean = _interp_mean
GAUSS8 = _GAUSS8


# ---- analytic obstacles: a box (rectangular cleat, pothole) and a step --------------------------------------
@kernel
def box_height(s, start, end, height):
    """Height [m] at road coordinate s [m] of a box of ``height`` [m] on [start, end] (ends included), else 0."""
    return height if (s >= start and s <= end) else 0.0


@kernel
def box_mean(s0, s1, start, end, height):
    """Mean height [m] over [s0, s1] (s1 > s0) of a box of ``height`` [m] on [start, end]: the overlap's share."""
    overlap = min(s1, end) - max(s0, start)
    if overlap < 0.0:
        overlap = 0.0
    return height * overlap / (s1 - s0)


@kernel
def step_height(s, position, height):
    """Height [m] at road coordinate s [m] of a step of ``height`` [m] at ``position`` [m] (included)."""
    return height if s >= position else 0.0


@kernel
def step_mean(s0, s1, position, height):
    """Mean height [m] over [s0, s1] (s1 > s0) of a step of ``height`` [m] at ``position`` [m]."""
    frac = (s1 - position) / (s1 - s0)
    frac = min(max(frac, 0.0), 1.0)
    return height * frac


@kernel
def _box_heights(s, start, end, height):
    out = np.empty(len(s))
    for i in range(len(s)):
        out[i] = box_height(s[i], start, end, height)
    return out


@kernel
def _box_means(s0, s1, start, end, height):
    out = np.empty(len(s0))
    for i in range(len(s0)):
        out[i] = box_mean(s0[i], s1[i], start, end, height)
    return out


@kernel
def _step_heights(s, position, height):
    out = np.empty(len(s))
    for i in range(len(s)):
        out[i] = step_height(s[i], position, height)
    return out


@kernel
def _step_means(s0, s1, position, height):
    out = np.empty(len(s0))
    for i in range(len(s0)):
        out[i] = step_mean(s0[i], s1[i], position, height)
    return out


def _points(s):
    """s as a contiguous 1-D float array, and its shape."""
    s = np.asarray(s, dtype=float)
    return np.ascontiguousarray(s).reshape(-1), s.shape


def _segment_ends(s0, s1):
    """(s0, s1) as contiguous 1-D float arrays of their broadcast shape, and that shape."""
    if (type(s0) is np.ndarray and type(s1) is np.ndarray and s0.ndim == 1 and s0.shape == s1.shape
            and s0.dtype == np.float64 and s1.dtype == np.float64
            and s0.flags.c_contiguous and s1.flags.c_contiguous):
        return s0, s1, s0.shape                  # the per-step case: no copies
    s0 = np.asarray(s0, dtype=float)
    s1 = np.asarray(s1, dtype=float)
    shape = np.broadcast_shapes(s0.shape, s1.shape)
    return (np.ascontiguousarray(np.broadcast_to(s0, shape)).reshape(-1),
            np.ascontiguousarray(np.broadcast_to(s1, shape)).reshape(-1), shape)


def piecewise_linear_mean(s0, s1, s: np.ndarray, z: np.ndarray, period: float = 0.0) -> np.ndarray:
    """Mean height over segments [s0, s1] [m] of the profile interpolating (s, z) linearly (8-point Gauss).

    The same rule as :meth:`Profile.mean_height` on ``np.interp`` (held constant beyond the ends), compiled.

    Args:
        s0, s1: segment ends [m] (broadcast together).
        s, z: samples [m], s strictly increasing, shape (M,), M >= 2.
        period: period [m] of a periodic profile (coordinates taken modulo it), 0 for none.
    """
    a, b, shape = _segment_ends(s0, s1)
    return _interp_mean(a, b, s, z, float(period), *_GAUSS8).reshape(shape)


class FlatProfile(Profile):
    """No obstacle."""

    def height(self, s):
        return np.zeros_like(np.asarray(s, dtype=float))

    def extent(self):
        return (0.0, 0.0)

    def mean_height(self, s0, s1):
        return np.zeros_like(np.asarray(s0, dtype=float))

    def constant_regions(self):
        return math.inf, 0.0, 0.0, math.inf, 0.0, 0.0             # level everywhere


@dataclass
class RectangularCleat(Profile):
    """Rectangular cleat: ``height`` [m] over ``width`` [m] starting at road coordinate ``position`` [m]."""

    height_m: float
    width: float
    position: float

    def __post_init__(self):
        self.height_m = _check_finite("height", self.height_m)
        self.width = _check_positive("width", self.width)
        self.position = _check_finite("position", self.position)

    def box(self) -> tuple[float, float, float]:
        """(start [m], end [m], height [m]) of the box (:func:`box_height`, :func:`box_mean`)."""
        return self.position, self.position + self.width, self.height_m

    def height(self, s):
        pts, shape = _points(s)
        return _box_heights(pts, *self.box()).reshape(shape)

    def extent(self):
        return (self.position, self.position + self.width)

    def max_height(self):
        return max(self.height_m, 0.0)

    def mean_height(self, s0, s1):
        a, b, shape = _segment_ends(s0, s1)
        return _box_means(a, b, *self.box()).reshape(shape)


@dataclass
class TrapezoidalCleat(Profile):
    """Trapezoidal cleat: top ``top_width`` [m], ramps of ``ramp_length`` [m] each side, start ``position``."""

    height_m: float
    top_width: float
    ramp_length: float
    position: float

    def __post_init__(self):
        self.height_m = _check_finite("height", self.height_m)
        self.top_width = _check_positive("top_width", self.top_width, allow_zero=True)
        self.ramp_length = _check_positive("ramp_length", self.ramp_length)
        self.position = _check_finite("position", self.position)

    def height(self, s):
        s = np.asarray(s, dtype=float) - self.position
        r, w = self.ramp_length, self.top_width
        frac = np.clip(np.minimum(s / r, (2 * r + w - s) / r), 0.0, 1.0)
        return self.height_m * frac

    def extent(self):
        return (self.position, self.position + 2 * self.ramp_length + self.top_width)

    def max_height(self):
        return max(self.height_m, 0.0)


@dataclass
class HalfRoundCleat(Profile):
    """Half-round (semicircular) cleat of radius ``radius`` [m] centred at road coordinate ``centre``."""

    radius: float
    centre: float

    def __post_init__(self):
        self.radius = _check_positive("radius", self.radius)
        self.centre = _check_finite("centre", self.centre)

    def height(self, s):
        d = np.asarray(s, dtype=float) - self.centre
        return np.sqrt(np.clip(self.radius ** 2 - d * d, 0.0, None))

    def extent(self):
        return (self.centre - self.radius, self.centre + self.radius)

    def max_height(self):
        return self.radius


@dataclass
class Step(Profile):
    """Step of ``height`` [m] (negative: step down) at road coordinate ``position`` [m]."""

    height_m: float
    position: float

    def __post_init__(self):
        self.height_m = _check_finite("height", self.height_m)
        self.position = _check_finite("position", self.position)

    def height(self, s):
        pts, shape = _points(s)
        return _step_heights(pts, self.position, self.height_m).reshape(shape)

    def extent(self):
        return (self.position, math.inf)

    def mean_height(self, s0, s1):
        a, b, shape = _segment_ends(s0, s1)
        return _step_means(a, b, self.position, self.height_m).reshape(shape)

    def constant_regions(self):
        return float(self.position), 0.0, 0.0, float(self.position), 1.0, float(self.height_m)

    def max_height(self):
        return max(self.height_m, 0.0)


@dataclass
class Pothole(Profile):
    """Rectangular pothole of ``depth`` [m] (> 0) and ``length`` [m] starting at ``position`` [m]."""

    depth: float
    length: float
    position: float

    def __post_init__(self):
        self.depth = _check_positive("depth", self.depth)
        self.length = _check_positive("length", self.length)
        self.position = _check_finite("position", self.position)

    def box(self) -> tuple[float, float, float]:
        """(start [m], end [m], height [m]) of the box (:func:`box_height`, :func:`box_mean`)."""
        return self.position, self.position + self.length, -self.depth

    def height(self, s):
        pts, shape = _points(s)
        return _box_heights(pts, *self.box()).reshape(shape)

    def extent(self):
        return (self.position, self.position + self.length)

    def mean_height(self, s0, s1):
        a, b, shape = _segment_ends(s0, s1)
        return _box_means(a, b, *self.box()).reshape(shape)


class TabulatedProfile(Profile):
    """Profile from samples (s_i, z_i), linear interpolation, held constant beyond the ends.

    Args:
        s: road coordinates [m], strictly increasing, shape (M,), M >= 2.
        z: heights [m], shape (M,).
    """

    def __init__(self, s: Sequence[float], z: Sequence[float], label: str = "profile"):
        s = np.asarray(s, dtype=float)
        z = np.asarray(z, dtype=float)
        if s.ndim != 1 or z.ndim != 1 or len(s) != len(z):
            raise RoadError(f"{label}: s and z must be 1-D arrays of equal length, got {s.shape} and {z.shape}")
        if len(s) < 2:
            raise RoadError(f"{label}: needs at least 2 samples, got {len(s)}")
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(z))):
            bad = int(np.flatnonzero(~(np.isfinite(s) & np.isfinite(z)))[0])
            raise RoadError(f"{label}: non-finite value at row {bad}: s = {s[bad]!r}, z = {z[bad]!r}")
        ds = np.diff(s)
        if np.any(ds <= 0):
            bad = int(np.flatnonzero(ds <= 0)[0])
            raise RoadError(f"{label}: s must be strictly increasing; s[{bad}] = {s[bad]!r} >= "
                            f"s[{bad + 1}] = {s[bad + 1]!r}")
        self.s = s
        self.z = z
        self.label = label
        self._max = float(max(z.max(), 0.0))

    @classmethod
    def from_csv(cls, path: str | Path) -> "TabulatedProfile":
        """Read a CSV of two columns (s [m], z [m]); a header row is allowed."""
        arr = read_numeric_csv(path, (2,), RoadError, "road profile")
        return cls(arr[:, 0], arr[:, 1], label=str(path))

    def height(self, s):
        return np.interp(np.asarray(s, dtype=float), self.s, self.z)

    def mean_height(self, s0, s1):
        return piecewise_linear_mean(s0, s1, self.s, self.z)

    def extent(self):
        return (float(self.s[0]), float(self.s[-1]))

    def max_height(self):
        return self._max

    def constant_regions(self):
        # held constant beyond the ends (also the regions of a preview road, which has s and z too)
        return float(self.s[0]), 1.0, float(self.z[0]), float(self.s[-1]), 1.0, float(self.z[-1])

    def constant_on(self, s0, s1):
        found, level = region_level(float(s0), float(s1), *TabulatedProfile.constant_regions(self))
        if found:
            return level
        i0, i1 = np.searchsorted(self.s, [s0, s1])
        window = self.z[max(i0 - 1, 0):min(i1 + 1, len(self.z))]
        return float(window[0]) if np.all(window == window[0]) else None


class RandomProfile(Profile):
    """Seeded, band-limited Gaussian random road of a given RMS height (a rough-road surface).

    The heights z_i on a grid of ``spacing`` over one period ``length`` are the inverse real FFT of complex
    normal coefficients (``numpy.random.default_rng(seed)``) with amplitudes proportional to 1/n, i.e. a
    displacement PSD G_d(n) ~ n^-2 (ISO 8608's waviness w = 2), at the spatial frequencies
    n = k / length inside [1/wavelength_max, 1/wavelength_min] and zero elsewhere (no mean); then scaled so
    that the RMS over the period is exactly ``rms``.  Between samples the height is interpolated linearly, and
    the profile repeats with the period ``length`` (a road without end, no flat part). The same arguments give
    the same road on every machine (numpy's PCG64 stream and pocketfft).

    Args:
        rms: RMS height [m], > 0.
        seed: seed of the random generator (an integer >= 0).
        wavelength_min: shortest wavelength [m] (>= 4 spacing).
        wavelength_max: longest wavelength [m] (> wavelength_min, <= length).
        length: period [m].
        spacing: sample spacing [m].
    """

    def __init__(self, rms: float, seed: float, wavelength_min: float = 0.05, wavelength_max: float = 5.0,
                 length: float = 200.0, spacing: float = 0.002):
        self.rms = _check_positive("rms", rms)
        seed_f = _check_positive("seed", seed, allow_zero=True)
        if seed_f != int(seed_f):
            raise RoadError(f"road parameter 'seed' = {seed!r} must be an integer >= 0")
        self.seed = int(seed_f)
        self.spacing = _check_positive("spacing", spacing)
        self.length = _check_positive("length", length)
        self.wavelength_min = _check_positive("wavelength_min", wavelength_min)
        self.wavelength_max = _check_positive("wavelength_max", wavelength_max)
        n = round(self.length / self.spacing)
        if abs(n * self.spacing - self.length) > 1e-9 * self.length or n > 10_000_000:
            raise RoadError(f"random road: length = {length!r} m must be a whole number of spacings "
                            f"({spacing!r} m), at most 1e7 of them")
        if not 4 * self.spacing <= self.wavelength_min < self.wavelength_max <= self.length:
            raise RoadError(f"random road: needs 4 spacing <= wavelength_min < wavelength_max <= length, got "
                            f"spacing {spacing!r}, wavelength_min {wavelength_min!r}, "
                            f"wavelength_max {wavelength_max!r}, length {length!r} m")
        self.s, self.z = _random_samples(self.rms, self.seed, self.wavelength_min, self.wavelength_max,
                                         self.length, n, self.spacing)
        self._max = float(max(self.z.max(), 0.0))

    def height(self, s):
        s = np.asarray(s, dtype=float)
        return np.interp(np.mod(s, self.length), self.s, self.z)

    def mean_height(self, s0, s1):
        return piecewise_linear_mean(s0, s1, self.s, self.z, self.length)

    def max_height(self):
        return self._max


@functools.lru_cache(maxsize=8)
def _random_samples(rms: float, seed: int, wavelength_min: float, wavelength_max: float, length: float, n: int,
                    spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """The samples (s, z) [m] of :class:`RandomProfile` (its period ``length``: n intervals of ``spacing``).

    Remembered for the last few parameter sets: the same road is drawn again for every instance and every
    reset of one (a 200 m road at 2 mm: 3.5 ms of random numbers and FFT under the GIL, as long as the rest of
    an initialisation), and the samples are a pure function of the parameters.  The profiles of one parameter
    set share the arrays, which nothing writes to.  (They are not flagged read-only: ``np.interp`` copies a
    read-only sample array on every call, 0.1 ms for these.)
    """
    rng = np.random.default_rng(seed)
    k = np.arange(n // 2 + 1)
    freq = k / length                                       # spatial frequency [cycles/m]
    band = (freq >= 1.0 / wavelength_max) & (freq <= 1.0 / wavelength_min)
    coef = rng.standard_normal(len(k)) + 1j * rng.standard_normal(len(k))
    coef = np.where(band, coef / np.where(band, freq, 1.0), 0.0)   # amplitude ~ 1/n: PSD ~ n^-2
    z = np.fft.irfft(coef, n)
    z *= rms / np.sqrt(np.mean(z * z))
    # one sample more, the first again, so that interpolation wraps around the period
    return spacing * np.arange(n + 1), np.append(z, z[0])


class Road:
    """Road = base surface (flat or drum) + obstacle profile.

    Args:
        profile: obstacle profile along the road coordinate (default flat).
        drum_radius: radius of a drum rig [m]; 0 for a flat road. On a drum the profile is wrapped on the
            drum surface (road coordinate = arc length), and the surface falls away from the top as
            sqrt(R_d^2 - x^2) - R_d.
    """

    def __init__(self, profile: Profile | None = None, drum_radius: float = 0.0):
        self.profile = profile if profile is not None else FlatProfile()
        self.drum_radius = _check_positive("drum_radius", drum_radius, allow_zero=True)
        if 0 < self.drum_radius < 0.3:
            raise RoadError(f"road parameter 'drum_radius' = {drum_radius!r} m is too small for a tire "
                            "drum (>= 0.3 m, or 0 for a flat road)")

    def base(self, x: np.ndarray) -> np.ndarray:
        """Height of the base surface at horizontal offset x [m] from below the axle."""
        x = np.asarray(x, dtype=float)
        if self.drum_radius == 0.0:
            return np.zeros_like(x)
        Rd = self.drum_radius
        return np.sqrt(np.clip(Rd * Rd - x * x, 0.0, None)) - Rd

    def height(self, s_axle: float, x: np.ndarray) -> np.ndarray:
        """Road height [m] at forward offsets ``x`` [m] from the axle, the axle being over road coordinate ``s_axle``."""
        x = np.asarray(x, dtype=float)
        if self.drum_radius:
            arc = self.drum_radius * np.arcsin(np.clip(x / self.drum_radius, -1.0, 1.0))
        else:
            arc = x
        return self.base(x) + self.profile.height(s_axle + arc)

    def segment_geometry(self, x: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(base height [m], start and end arc [m] relative to the centre) of tread segments of ``length`` [m]
        centred at forward offsets ``x`` [m]: what :meth:`segment_height` adds the profile's mean to."""
        x = np.asarray(x, dtype=float)
        if self.drum_radius:
            arc0 = self.drum_radius * np.arcsin(np.clip((x - 0.5 * length) / self.drum_radius, -1.0, 1.0))
            arc1 = self.drum_radius * np.arcsin(np.clip((x + 0.5 * length) / self.drum_radius, -1.0, 1.0))
        else:
            arc0, arc1 = x - 0.5 * length, x + 0.5 * length
        return self.base(x), arc0, arc1

    def segment_height(self, s_centre: float, x: np.ndarray, length: float) -> np.ndarray:
        """Mean road height over tread segments of ``length`` [m] centred at forward offsets ``x`` [m].

        Each contact node stands for a tread element of one node spacing; averaging the profile over it
        turns a sharp cleat edge into a force that grows continuously as a node rolls onto it, instead of a
        jump when the node's centre crosses the edge.
        """
        base, arc0, arc1 = self.segment_geometry(x, length)
        return base + self.profile.mean_height(s_centre + arc0, s_centre + arc1)

    def max_height(self) -> float:
        """Upper bound of the road height [m]."""
        return self.profile.max_height()


#: road types built by other modules of the road layer: type -> builder of the spec's fields (``"crg"``:
#: :mod:`.crg`, registered when the package is imported); their string form is ``"TYPE:PATH"``
ROAD_TYPES: dict = {}


def profile_from_spec(spec: dict | str | None) -> Profile:
    """Build a profile from a scenario/FMU specification.

    Accepted forms: ``None``/``""``/``"flat"``; a dict with ``type`` in {flat, rectangular_cleat,
    trapezoidal_cleat, half_round_cleat, step, pothole, random, csv} and the type's fields (SI units:
    ``height``, ``width``, ``position``, ``top_width``, ``ramp_length``, ``radius``, ``centre``, ``depth``,
    ``length``, ``path``; ``grid`` (:class:`GridProfile`, :func:`read_grid_csv`) and ``crg`` (an OpenCRG file,
    :mod:`.crg`; also ``"crg:PATH"``) take ``path``; every type takes ``cross_slope`` [1], dz/dy of the world road,
    |cross_slope| <= 0.5; for ``random`` (:class:`RandomProfile`): ``rms`` and ``seed``, optionally
    ``wavelength_min``, ``wavelength_max``, ``length``, ``spacing``); a string
    ``"rectangular_cleat:height=0.01,width=0.02,position=1.0"`` or ``"random:rms=0.004,seed=1"``; or a
    path to a CSV file (s, z).
    """
    if spec is None or spec == "" or spec == "flat":
        return FlatProfile()
    if isinstance(spec, str) and spec.partition(":")[0].strip().lower() in ROAD_TYPES:
        kind, _, rest = spec.partition(":")               # "crg:PATH": the rest is the path
        return profile_from_spec({"type": kind.strip().lower(), "path": rest.strip()})
    if isinstance(spec, str):
        text = spec.strip()
        if ":" in text and not Path(text).is_file():
            kind, _, rest = text.partition(":")
            fields = {}
            for item in filter(None, (p.strip() for p in rest.split(","))):
                key, eq, val = item.partition("=")
                if not eq:
                    raise RoadError(f"road spec {spec!r}: field {item!r} is not key=value")
                if key.strip() == "path":
                    fields["path"] = val.strip()
                    continue
                try:
                    fields[key.strip()] = float(val)
                except ValueError:
                    raise RoadError(f"road spec {spec!r}: {key.strip()} = {val!r} is not a number") from None
            return profile_from_spec({"type": kind.strip(), **fields})
        if text.lower().endswith(".csv") or Path(text).is_file():
            return TabulatedProfile.from_csv(text)
        raise RoadError(f"unknown road spec {spec!r}: use 'flat', 'TYPE:key=value,...' or a CSV path")
    if not isinstance(spec, dict):
        raise RoadError(f"road spec must be a table or a string, got {spec!r}")
    spec = dict(spec)
    if "cross_slope" in spec:
        slope = _check_finite("cross_slope", spec.pop("cross_slope"))
        if abs(slope) > 0.5:
            raise RoadError(f"road parameter 'cross_slope' = {slope!r} must be within [-0.5, 0.5] (dz/dy [1])")
        profile = profile_from_spec(spec)
        profile.cross_slope = slope
        return profile
    kind = spec.pop("type", None)
    builders = {
        "flat": (FlatProfile, []),
        "rectangular_cleat": (RectangularCleat, ["height", "width", "position"]),
        "trapezoidal_cleat": (TrapezoidalCleat, ["height", "top_width", "ramp_length", "position"]),
        "half_round_cleat": (HalfRoundCleat, ["radius", "centre"]),
        "step": (Step, ["height", "position"]),
        "pothole": (Pothole, ["depth", "length", "position"]),
    }
    if kind == "random":
        required, optional = {"rms", "seed"}, {"wavelength_min", "wavelength_max", "length", "spacing"}
        if not required <= set(spec) <= required | optional:
            raise RoadError(f"road type 'random' needs fields {sorted(required)} and takes "
                            f"{sorted(optional)}, got {sorted(spec)}")
        return RandomProfile(**spec)
    if kind == "csv":
        if set(spec) != {"path"}:
            raise RoadError(f"road type 'csv' takes exactly 'path', got {sorted(spec)}")
        return TabulatedProfile.from_csv(spec["path"])
    if kind == "grid":
        if set(spec) != {"path"}:
            raise RoadError(f"road type 'grid' takes exactly 'path' (and 'cross_slope'), got {sorted(spec)}")
        return GridProfile.from_csv(spec["path"])
    if kind in ROAD_TYPES:
        return ROAD_TYPES[kind](spec)
    if kind not in builders:
        raise RoadError(f"unknown road type {kind!r}; known: {sorted([*builders, *ROAD_TYPES, 'csv', 'grid', 'random'])}")
    cls, fields = builders[kind]
    if set(spec) != set(fields):
        raise RoadError(f"road type {kind!r} needs fields {fields}, got {sorted(spec)}")
    args = [spec[f] for f in fields]
    return cls(*args)


# ---- the world road's lateral variation (issue 22 "One world road") -------------------------------------------
@kernel
def grid_cell(v, grid):
    """(j, t): the cell j of ``grid`` (strictly increasing, len >= 2) holding v and the fraction t in [0, 1] of the
    way across it; held constant beyond the ends (t = 0 at the first point, t = 1 at the last)."""
    n = len(grid)
    if v <= grid[0]:
        return 0, 0.0
    if v >= grid[n - 1]:
        return n - 2, 1.0
    j = np.searchsorted(grid, v, side="right") - 1
    return j, (v - grid[j]) / (grid[j + 1] - grid[j])


@kernel
def grid_section(xs, ys, Z, y, out):
    """The section z_i(y) [m] of the grid road Z[i, j] at the lateral position y [m] into ``out`` (len(xs)).

    Bilinear interpolation at a fixed y is linear interpolation along x of this section, so the contact samples
    the grid road at y as the tabulated profile (xs, section) with the compiled tabulated route.
    """
    j, t = grid_cell(y, ys)
    for i in range(len(xs)):
        out[i] = (1.0 - t) * Z[i, j] + t * Z[i, j + 1]


@kernel
def grid_height_slope(x, y, xs, ys, Z):
    """(z [m], dz/dy [1]) of the grid road at the world point (x, y) [m]: bilinear interpolation (held constant
    beyond the grid's ends, where dz/dy is 0 across y)."""
    i, u = grid_cell(x, xs)
    j, t = grid_cell(y, ys)
    z0 = (1.0 - u) * Z[i, j] + u * Z[i + 1, j]
    z1 = (1.0 - u) * Z[i, j + 1] + u * Z[i + 1, j + 1]
    inside = ys[0] < y < ys[len(ys) - 1]
    slope = (z1 - z0) / (ys[j + 1] - ys[j]) if inside else 0.0
    return (1.0 - t) * z0 + t * z1, slope


def _grid_axis(values, path, what: str, row: int, first_col: int) -> np.ndarray:
    """A grid axis [m] (strictly increasing, >= 2 values); errors name the file, row and column."""
    axis = np.asarray(values, dtype=float)
    if len(axis) < 2:
        raise RoadError(f"{path}: the grid road needs at least 2 {what} values, got {len(axis)}")
    bad = np.flatnonzero(np.diff(axis) <= 0)
    if len(bad):
        k = int(bad[0]) + 1
        r, c = (row, first_col + k) if what == "y" else (first_col + k, 1)
        raise RoadError(f"{path}: row {r}, column {c}: {what} = {float(axis[k])!r} m must be greater than the "
                        f"previous {what} = {float(axis[k - 1])!r} m ({what} strictly increasing)")
    return axis


def read_grid_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a grid road z(x, y) from CSV: (x [m], y [m], Z [m] of shape (len(x), len(y))).

    Format: the first (non-comment) row is a corner cell (any text, e.g. ``x\\y``) followed by the lateral
    positions y [m]; every further row is a road coordinate x [m] followed by the heights z [m] at each y.  x and
    y strictly increasing, at least 2 of each; ``#`` lines are comments.  Errors name the file, row and column
    (1-based, as a spreadsheet shows them).
    """
    path = Path(path)
    if not path.is_file():
        raise RoadError(f"grid road file {str(path)!r} does not exist")
    rows = []
    with path.open(newline="") as fh:
        for i, row in enumerate(csv.reader(fh)):
            if row and not row[0].strip().startswith("#") and any(c.strip() for c in row):
                rows.append((i + 1, row))
    if len(rows) < 3:
        raise RoadError(f"{path}: a grid road needs a header row of y values and at least 2 rows of x, z values")

    def number(r, c, text, what):
        try:
            v = float(text)
        except ValueError:
            raise RoadError(f"{path}: row {r}, column {c}: {what} {text.strip()!r} is not a number") from None
        if not math.isfinite(v):
            raise RoadError(f"{path}: row {r}, column {c}: {what} = {v!r} is not finite")
        return v
    head_row, head = rows[0]
    ys = _grid_axis([number(head_row, c + 2, t, "y") for c, t in enumerate(head[1:])], path, "y", head_row, 2)
    xs, Z = [], []
    for r, row in rows[1:]:
        if len(row) != len(ys) + 1:
            raise RoadError(f"{path}: row {r} has {len(row)} columns, expected {len(ys) + 1} (x and one z per y "
                            f"of the header row {head_row})")
        xs.append(number(r, 1, row[0], "x"))
        Z.append([number(r, c + 2, t, "z") for c, t in enumerate(row[1:])])
    xs = np.asarray(xs)
    bad = np.flatnonzero(np.diff(xs) <= 0)
    if len(bad):
        r = rows[int(bad[0]) + 2][0]
        raise RoadError(f"{path}: row {r}, column 1: x = {float(xs[bad[0] + 1])!r} m must be greater than the "
                        f"previous x = {float(xs[bad[0]])!r} m (x strictly increasing)")
    return xs, ys, np.ascontiguousarray(Z, dtype=float)


@kernel
def grid_height(x, y, xs, ys, Z):
    """z [m] of the grid road at the world point (x, y) [m]: bilinear, held constant beyond the grid's ends (the
    height of :func:`grid_height_slope`, the same arithmetic)."""
    i, u = grid_cell(x, xs)
    j, t = grid_cell(y, ys)
    z0 = (1.0 - u) * Z[i, j] + u * Z[i + 1, j]
    z1 = (1.0 - u) * Z[i, j + 1] + u * Z[i + 1, j + 1]
    return (1.0 - t) * z0 + t * z1


@kernel
def grid_gradient(x, y, xs, ys, Z):
    """(dz/dx, dz/dy) [1] of the grid road at the world point (x, y) [m]: the bilinear cell's derivatives, 0 along an
    axis beyond the grid's ends on it (held constant there)."""
    i, u = grid_cell(x, xs)
    j, t = grid_cell(y, ys)
    dx = xs[i + 1] - xs[i]
    dy = ys[j + 1] - ys[j]
    gx = 0.0
    if xs[0] < x < xs[len(xs) - 1]:
        gx = ((1.0 - t) * (Z[i + 1, j] - Z[i, j]) + t * (Z[i + 1, j + 1] - Z[i, j + 1])) / dx
    gy = 0.0
    if ys[0] < y < ys[len(ys) - 1]:
        gy = ((1.0 - u) * (Z[i, j + 1] - Z[i, j]) + u * (Z[i + 1, j + 1] - Z[i + 1, j])) / dy
    return gx, gy


@kernel
def _line_crossings(grid, ref, direction, d_lo, d_hi, out, m):
    """Append to out[m:] the parameters d (ref + d direction on the grid line) in (d_lo, d_hi) where the line
    crosses a value of ``grid`` (strictly inside); returns the new count, or -1 if out has no room."""
    if abs(direction) < 1e-12:
        return m
    a, b = ref + d_lo * direction, ref + d_hi * direction
    lo, hi = min(a, b), max(a, b)
    i0 = np.searchsorted(grid, lo, side="right")
    i1 = np.searchsorted(grid, hi, side="left")
    for i in range(i0, i1):
        if m >= len(out):
            return -1
        out[m] = (grid[i] - ref) / direction
        m += 1
    return m


@kernel
def grid_line(xs, ys, Z, x_ref, y_ref, cos_psi, sin_psi, s_ref, s_lo, s_hi, spacing, cross, y_lift, s_out, z_out):
    """The grid road along the line through the world point (x_ref, y_ref) [m] at heading psi, as a tabulated
    profile in the model's road coordinate s [m] on [s_lo, s_hi]: the point at s is (x_ref + (s - s_ref) cos psi,
    y_ref + (s - s_ref) sin psi); its height plus the cross slope's ramp cross (y - y_lift) [m].

    Sampled at every crossing of a grid line (x = xs[i] or y = ys[j]: the kinks of the bilinear road along the line,
    so that the linear interpolation between samples is exact at them) and at ``spacing`` [m] between (the line
    crosses a cell's twist, quadratic along it); where that needs more than the arrays hold, uniformly on all of
    them.  Samples closer than 1e-9 m are merged.  The samples beyond the n used hold the last height at 1 m spacing
    (a held end, as beyond a tabulated profile's).

    Returns:
        (n, i_lo, i_hi): the samples used, and the ends of the leading and trailing runs of equal heights (the line's
        level regions: at or before s[i_lo] the height is z[0], at or after s[i_hi] it is z[n - 1]).
    """
    cap = len(s_out)
    d_lo, d_hi = s_lo - s_ref, s_hi - s_ref
    nu = max(2, int(math.ceil((s_hi - s_lo) / spacing)) + 1)
    d = np.empty(cap)
    m = -1
    if nu <= cap:
        for k in range(nu):
            d[k] = d_lo + (d_hi - d_lo) * k / (nu - 1)
        m = _line_crossings(xs, x_ref, cos_psi, d_lo, d_hi, d, nu)
        if m > 0:
            m = _line_crossings(ys, y_ref, sin_psi, d_lo, d_hi, d, m)
    if m < 0:                                            # too many: uniformly on the whole capacity
        m = cap
        for k in range(cap):
            d[k] = d_lo + (d_hi - d_lo) * k / (cap - 1)
    d[:m] = np.sort(d[:m])
    n = 0
    for k in range(m):
        if n == 0 or d[k] > d[n - 1] + 1e-9:
            d[n] = d[k]
            n += 1
    for k in range(n):
        y = y_ref + d[k] * sin_psi
        s_out[k] = s_ref + d[k]
        z_out[k] = grid_height(x_ref + d[k] * cos_psi, y, xs, ys, Z) + cross * (y - y_lift)
    for k in range(n, cap):
        s_out[k] = s_out[n - 1] + (k - n + 1) * 1.0
        z_out[k] = z_out[n - 1]
    i_lo = 0
    while i_lo + 1 < n and z_out[i_lo + 1] == z_out[0]:
        i_lo += 1
    i_hi = n - 1
    while i_hi > 0 and z_out[i_hi - 1] == z_out[n - 1]:
        i_hi -= 1
    return n, i_lo, i_hi


#: samples of a grid road's section (:class:`GridProfile`): at least this many, so that a section along a heading
#: (:meth:`GridProfile.set_line`) has room for its window at :data:`LINE_SPACING` (beyond the samples in use the
#: section holds its last height; a grid of fewer x values is padded so at heading 0 too, without a change of value)
LINE_CAPACITY = 2048
#: the largest spacing [m] of the samples along a heading between the grid lines it crosses (a tenth of a 205/55R16's
#: half contact length at 4 kN, a third of a tread segment of 120 nodes)
LINE_SPACING = 0.005


class GridProfile(TabulatedProfile):
    """A grid road z(x, y) [m] (bilinear, held constant beyond the grid): seen at one lateral position y as the
    tabulated profile (x, z(x, y)) -- its section, which :meth:`set_lateral_position` recomputes in place (the
    compiled route's arrays stay the same objects); along a heading, as the line through the axle
    (:meth:`set_line`), in the same arrays.

    The section arrays hold max(nx, :data:`LINE_CAPACITY`) samples: the grid's nx x values first, then (for a small
    grid) samples 1 m apart beyond the last that hold its height -- the value np.interp and the compiled
    interpolation hold beyond the end anyway (slope 0: the same numbers); :meth:`constant_regions` and
    :meth:`extent` are those of the samples in use.

    Args:
        xs: road coordinates x [m], strictly increasing, (nx,) >= 2; ys: lateral positions y [m], (ny,) >= 2.
        Z: heights [m], (nx, ny).
    """

    def __init__(self, xs, ys, Z, label: str = "grid road"):
        self.xs = np.ascontiguousarray(xs, dtype=float)
        self.ys = np.ascontiguousarray(ys, dtype=float)
        self.Z = np.ascontiguousarray(Z, dtype=float)
        if self.Z.shape != (len(self.xs), len(self.ys)):
            raise RoadError(f"{label}: Z has shape {self.Z.shape}, expected ({len(self.xs)}, {len(self.ys)})")
        nx = len(self.xs)
        pad = max(LINE_CAPACITY - nx, 0)
        s = np.concatenate([self.xs, self.xs[-1] + np.arange(1, pad + 1, dtype=float)]) if nx >= 2 else self.xs
        super().__init__(s, np.zeros(len(s)), label)
        self._n = nx                                        # samples in use (the rest hold the last height)
        self._on_line = False                               # the samples are a line's (set_line), not the x values
        self.y = math.nan
        self.set_lateral_position(0.0)
        self._max = self._max_grid = float(max(self.Z.max(), 0.0))      # a bound over every y
        self._levels = (0, nx - 1)                          # the used samples' level ends (:meth:`set_line`)
        #: the spacing [m] of the samples along a heading between the grid lines (:meth:`set_line`)
        self.line_spacing = LINE_SPACING

    @classmethod
    def from_csv(cls, path: str | Path) -> "GridProfile":
        xs, ys, Z = read_grid_csv(path)
        return cls(xs, ys, Z, label=str(path))

    def set_lateral_position(self, y: float) -> None:
        """See the road at the lateral position y [m] (the section z(x, y), in place)."""
        if y != self.y:
            nx = len(self.xs)
            if self._on_line:                               # back from a line: the grid's x values again
                self.s[:nx] = self.xs
                self.s[nx:] = self.xs[-1] + np.arange(1, len(self.s) - nx + 1, dtype=float)
                self._n = nx
                self._on_line = False
            grid_section(self.xs, self.ys, self.Z, float(y), self.z[:nx])
            self.z[nx:] = self.z[nx - 1]
            self.y = float(y)
            self._levels = (0, nx - 1)
            if hasattr(self, "_max_grid"):
                self._max = self._max_grid

    def set_line(self, x_ref: float, y_ref: float, psi: float, s_ref: float, s_lo: float, s_hi: float,
                 cross: float = 0.0, y_lift: float = 0.0) -> None:
        """See the road along the heading psi [rad] (from world +x about +z): the road coordinate s [m] is at the
        world point (x_ref + (s - s_ref) cos psi, y_ref + (s - s_ref) sin psi) [m]; sampled on [s_lo, s_hi] at the
        grid lines it crosses and :attr:`line_spacing` between (:func:`grid_line`), in place; its level regions are
        the runs of equal heights at the window's ends.  ``cross`` [1] adds the cross slope's ramp cross (y - y_lift)
        along the line (y_lift [m]: where the model's uniform lift took the cross slope's height)."""
        n, i_lo, i_hi = grid_line(self.xs, self.ys, self.Z, float(x_ref), float(y_ref), math.cos(psi), math.sin(psi),
                                  float(s_ref), float(s_lo), float(s_hi), float(self.line_spacing), float(cross),
                                  float(y_lift), self.s, self.z)
        self._n = n
        self._levels = (i_lo, i_hi)
        self._on_line = True
        self.y = math.nan                                   # the lateral section is to be recomputed
        # the bound of the contact search: the cross slope's ramp may rise above the grid's own heights
        self._max = max(self._max_grid, float(self.z[:n].max())) if cross != 0.0 else self._max_grid

    def constant_regions(self):
        # the ends of the used samples (the grid's x values: its ends, as a tabulated profile's), or along a line the
        # runs of equal heights at the window's ends
        n, (i_lo, i_hi) = self._n, self._levels
        return float(self.s[i_lo]), 1.0, float(self.z[0]), float(self.s[i_hi]), 1.0, float(self.z[n - 1])

    def constant_on(self, s0, s1):
        found, level = region_level(float(s0), float(s1), *self.constant_regions())
        if found:
            return level
        i0, i1 = np.searchsorted(self.s, [s0, s1])
        window = self.z[max(i0 - 1, 0):min(i1 + 1, len(self.z))]
        return float(window[0]) if np.all(window == window[0]) else None

    def extent(self):
        return float(self.s[0]), float(self.s[self._n - 1])

    def height_slope(self, x: float, y: float) -> tuple[float, float]:
        """(z [m], dz/dy [1]) at the world point (x, y) [m]."""
        return grid_height_slope(float(x), float(y), self.xs, self.ys, self.Z)

    def gradient(self, x: float, y: float) -> tuple[float, float]:
        """(dz/dx, dz/dy) [1] at the world point (x, y) [m] (:func:`grid_gradient`)."""
        return grid_gradient(float(x), float(y), self.xs, self.ys, self.Z)


def varies_across(profile: Profile) -> bool:
    """True if the road of ``profile`` changes with the lateral position y (a cross slope or a grid road)."""
    return getattr(profile, "cross_slope", 0.0) != 0.0 or isinstance(profile, GridProfile)


def cross_slope_at(profile: Profile, x: float, y: float) -> float:
    """The road's cross slope dz/dy [1] at the world point (x, y) [m] (0 on a road constant across y)."""
    slope = getattr(profile, "cross_slope", 0.0)
    if isinstance(profile, GridProfile):
        slope += profile.height_slope(x, y)[1]
    return float(slope)


def cross_slope_along(profile: Profile, x: float, y: float, psi: float) -> float:
    """The road's slope across a wheel plane of heading psi [rad] at the world point (x, y) [m]: dz/dn [1] along the
    plane's left normal n = (-sin psi, cos psi) (at psi = 0, dz/dy: :func:`cross_slope_at`); 0 on a road constant
    across y."""
    c = getattr(profile, "cross_slope", 0.0)
    gx, gy = profile.gradient(x, y) if isinstance(profile, GridProfile) else (0.0, 0.0)
    return float(-math.sin(psi) * gx + math.cos(psi) * (gy + c))
