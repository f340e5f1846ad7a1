"""Monte Carlo simulation (MCS) of a model with seeded input sampling (the reference of Chs. 6-7)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ._rng import SeedLike, as_generator
from .distributions import InputMapping, JointDistribution
from .pce import MapFn, evaluate_model, kde_on_grid

__all__ = ["MonteCarloResult", "monte_carlo"]


@dataclass
class MonteCarloResult:
    """Outcome of :func:`monte_carlo`.

    Attributes
    ----------
    germ_samples : numpy.ndarray, shape (n_samples, n_dim)
        Germ samples drawn.
    inputs : numpy.ndarray, shape (n_samples, n_inputs)
        Physical inputs passed to the model.
    outputs : numpy.ndarray, shape (n_samples,) or (n_samples, n_outputs)
        Model outputs.
    mean : float or numpy.ndarray, shape (n_outputs,)
        Sample mean.
    std : float or numpy.ndarray, shape (n_outputs,)
        Sample standard deviation (ddof = 1).
    percentile_levels : numpy.ndarray, shape (n_q,)
        Percentile levels in [0, 100].
    percentiles : numpy.ndarray, shape (n_q,) or (n_q, n_outputs)
        Sample percentiles at ``percentile_levels``.
    """

    germ_samples: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    mean: float | np.ndarray
    std: float | np.ndarray
    percentile_levels: np.ndarray
    percentiles: np.ndarray

    @property
    def n_samples(self) -> int:
        """Number of model evaluations."""
        return int(self.outputs.shape[0])

    @property
    def standard_error(self):
        """Standard error of the mean, std / sqrt(n_samples) (same shape as ``mean``)."""
        return self.std / np.sqrt(self.n_samples)

    def pdf(self, y=None, *, output: int = 0, bw_method=None, n_grid: int = 256):
        """Kernel density estimate of one output (see :meth:`PolynomialChaosExpansion.pdf`).

        Returns
        -------
        y : numpy.ndarray, shape (m,)
        density : numpy.ndarray, shape (m,)
        """
        s = self.outputs.reshape(self.n_samples, -1)[:, output]
        return kde_on_grid(s, y, n_grid, bw_method)


def monte_carlo(model: Callable, joint: JointDistribution, n_samples: int, seed: SeedLike, *,
                mapping: InputMapping | None = None, vectorized: bool = False, map_fn: MapFn | None = None,
                as_dict: bool = False, percentiles: Sequence[float] = (2.5, 5.0, 50.0, 95.0, 97.5)
                ) -> MonteCarloResult:
    """Sample the inputs with a seed, evaluate the model, return sample statistics.

    Parameters
    ----------
    model : callable
        See :func:`tire_fmu.uq.pce.evaluate_model` (per point, or vectorized).
    joint : JointDistribution
        Random sources.
    n_samples : int
        Number of model evaluations.
    seed : int, SeedSequence or numpy.random.Generator
        Explicit seed (same seed, bit-identical inputs).
    mapping : InputMapping, optional
        Shared-germ mapping to physical inputs.
    vectorized : bool
        Call the model once with all samples.
    map_fn : callable, optional
        ``map``-like function, e.g. ``ProcessPoolExecutor().map``.
    as_dict : bool
        Pass ``{name: value}`` dicts.
    percentiles : sequence of float
        Percentile levels in [0, 100].

    Returns
    -------
    MonteCarloResult
    """
    rng = as_generator(seed, what="monte_carlo")
    z = joint.sample_germ(int(n_samples), rng)
    x = joint.from_germ(z) if mapping is None else mapping.to_array(z)
    names = (mapping.names if mapping is not None else joint.names) if as_dict else None
    y, scalar = evaluate_model(model, x, vectorized=vectorized, map_fn=map_fn, names=names)
    q = np.asarray(percentiles, dtype=float)
    mean = y.mean(axis=0)
    std = y.std(axis=0, ddof=1) if y.shape[0] > 1 else np.zeros(y.shape[1])
    pct = np.percentile(y, q, axis=0)
    if scalar:
        return MonteCarloResult(z, x, y[:, 0], float(mean[0]), float(std[0]), q, pct[:, 0])
    return MonteCarloResult(z, x, y, mean, std, q, pct)
