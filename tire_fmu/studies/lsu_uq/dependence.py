"""The dependence of RRoc and RRoc1H (Table 7.2), estimated from the measurement it comes from (issue 24, item 6).

Sec. 7.3 drives RRoc and RRoc1H by one germ (rank correlation 1, ``[uq.dependence] model = "comonotone"``).
The thesis prints no joint statistic of the 200 tires, only the marginals of Table 7.2; Sec. 8.3 names the
independence/one-source assumptions as a shortcoming and lists the Nataf transform as a remedy.  Our estimate
reads the measurement (Sec. 4.1, 7.1: the LSU machine records the run-out trace of one revolution; RRoc is its
peak-to-peak, RRoc1H the peak-to-peak of its first Fourier component) with the profile model of Sec. 7.3
(harmonics up to the 30th, "amplitude and phase of each order chosen randomly"):

    lambda(theta) = RRoc1H / 2 cos(theta - phi_1) + s R(theta),     RRoc = pp(lambda)

* RRoc1H has its Table 7.2 law (clipped to >= 0, as in :mod:`.problem`);
* R is a unit peak-to-peak shape of orders 2-30, amplitudes by the run-out law of :mod:`tire_fmu.physics.runout`
  (uniform(0.2, 1) by default), phases uniform, independent of the first harmonic -- *our reading*: the thesis
  gives no link between the orders, and the first harmonic (eccentricity) and the higher orders (splices, local
  defects) are usually traced to different causes (Dorfi 2005, Vehicle System Dynamics 43 sup1, the thesis's
  ref. [72]);
* the tire-to-tire scale s of the higher orders is lognormal, its mean and coefficient of variation solved so
  that RRoc has Table 7.2's mean and standard deviation (our choice of family; a gamma law gives the same
  correlation within 0.002 at the same seed, :func:`estimate_rank_correlation` ``scale_law``).

The rank correlation of (RRoc, RRoc1H) in this model is the estimate; the Gaussian copula of
:class:`tire_fmu.uq.NatafJoint` then carries it with the Table 7.2 marginals kept exactly.  It is high because
Table 7.2 itself forces it: RRoc's spread (0.0877 mm) is no larger than RRoc1H's (0.0870 mm), so most of RRoc's
variance must come from the first harmonic it contains.
"""

from __future__ import annotations

import numpy as np
from scipy import optimize, stats

from ... import uq
from ...physics.runout import DEFAULT_AMPLITUDE_LAW, harmonic_amplitudes

_GRID = 1024          # samples per revolution for the peak-to-peak (30 orders: pp within 0.5 % of the dense value)
SCALE_LAWS = ("lognormal", "gamma")


def _shapes(n: int, rng: np.random.Generator, max_order: int, law: str) -> tuple[np.ndarray, np.ndarray]:
    """Unit first harmonics (pp 1) and unit-pp shapes of orders 2..K, each (n, _GRID)."""
    theta = np.linspace(0.0, 2.0 * np.pi, _GRID, endpoint=False)
    h1 = np.empty((n, _GRID))
    rest = np.empty((n, _GRID))
    k = np.arange(1, max_order + 1)
    for i in range(n):
        phases = rng.uniform(0.0, 2.0 * np.pi, size=max_order)
        amp = harmonic_amplitudes(rng, max_order, law)
        waves = np.cos(k[:, None] * theta[None, :] - phases[:, None])
        h1[i] = 0.5 * waves[0]
        r = amp[1:] @ waves[1:]
        rest[i] = r / np.ptp(r)
    return h1, rest


def _scale(mean: float, cov: float, g: np.ndarray, law: str) -> np.ndarray:
    """Scale samples with the given mean and coefficient of variation from uniform-rank draws ``g`` in (0, 1)."""
    cov = abs(cov)
    if law == "lognormal":
        s2 = np.log1p(cov ** 2)
        return mean * np.exp(-0.5 * s2 + np.sqrt(s2) * stats.norm.ppf(g))
    shape = 1.0 / max(cov, 1e-9) ** 2
    return stats.gamma.ppf(g, shape, scale=mean / shape)


def estimate_rank_correlation(entries: dict, n_samples: int = 4000, seed: int = 24, max_order: int = 30,
                              law: str = DEFAULT_AMPLITUDE_LAW, scale_law: str = "lognormal") -> dict:
    """Spearman correlation of RRoc and RRoc1H implied by Table 7.2 and the measurement model (module docstring).

    Args:
        entries: Table 7.2 rows (``{"RRoc": {...}, "RRoc1H": {...}}`` with mean, std, alpha, beta in mm).
        n_samples: simulated tires (4000: the estimate scatters by about 0.01 from seed to seed, 0.878 / 0.859
            for seeds 24 / 25; 20 000 tires, seed 24: 0.872).
        seed: seed of the simulated tires (same seed, bit-identical estimate).
        max_order: highest run-out order (Sec. 7.3: 30).
        law: amplitude law of orders 2..K (:data:`tire_fmu.physics.runout.AMPLITUDE_LAWS`).
        scale_law: family of the higher orders' scale, one of :data:`SCALE_LAWS`.

    Returns:
        ``{"rank_correlation", "pearson_correlation", "scale_mean_mm", "scale_cov", "rroc_mean_mm",
        "rroc_std_mm", "rroc_skewness", "table72_rroc_skewness", "n_samples", "seed"}``.
    """
    if scale_law not in SCALE_LAWS:
        raise ValueError(f"scale law {scale_law!r} must be one of {', '.join(SCALE_LAWS)}")
    rng = np.random.default_rng(seed)
    row, row1 = entries["RRoc"], entries["RRoc1H"]
    m1 = uq.Beta.from_moments(row1["mean"], row1["std"], row1["alpha"], row1["beta"])
    a1 = np.maximum(m1.sample(n_samples, rng), 0.0)
    g = rng.uniform(size=n_samples)
    h1, rest = _shapes(n_samples, rng, max_order, law)
    first = a1[:, None] * h1

    def rroc(p):
        return np.ptp(first + _scale(p[0], p[1], g, scale_law)[:, None] * rest, axis=1)

    def residual(p):
        x = rroc(p)
        return [x.mean() - row["mean"], x.std() - row["std"]]

    sol = optimize.fsolve(residual, [0.6 * row["mean"], 0.3], xtol=1e-12)
    x = rroc(sol)
    if np.max(np.abs(residual(sol))) > 1e-6 * row["mean"]:
        raise RuntimeError(f"no higher-order scale law reproduces RRoc's mean {row['mean']} and std {row['std']}")
    rm = uq.Beta.from_moments(row["mean"], row["std"], row["alpha"], row["beta"])
    return {"rank_correlation": float(stats.spearmanr(x, a1)[0]), "pearson_correlation": float(np.corrcoef(x, a1)[0, 1]),
            "scale_mean_mm": float(sol[0]), "scale_cov": float(abs(sol[1])), "rroc_mean_mm": float(x.mean()),
            "rroc_std_mm": float(x.std()), "rroc_skewness": float(stats.skew(x)),
            "table72_rroc_skewness": float(rm.frozen.stats(moments="s")), "n_samples": int(n_samples),
            "seed": int(seed), "amplitude_law": law, "scale_law": scale_law}
