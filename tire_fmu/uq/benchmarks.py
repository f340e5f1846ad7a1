"""Analytic benchmark models for testing UQ methods (no physics; closed-form statistics)."""

from __future__ import annotations

import numpy as np

__all__ = ["ishigami", "ishigami_reference"]


def ishigami(x, a: float = 7.0, b: float = 0.1):
    """Ishigami function f = sin x1 + a sin^2 x2 + b x3^4 sin x1, inputs i.i.d. U(-pi, pi).

    Parameters
    ----------
    x : array_like, shape (n_points, 3) or (3,)
        Inputs (rad).
    a, b : float
        Parameters (classically 7 and 0.1).

    Returns
    -------
    numpy.ndarray, shape (n_points,), or float for a single point
    """
    x = np.asarray(x, dtype=float)
    single = x.ndim == 1
    x = x.reshape(-1, 3)
    y = np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])
    return float(y[0]) if single else y


def ishigami_reference(a: float = 7.0, b: float = 0.1) -> dict[str, float]:
    """Closed-form mean, variance and Sobol indices of :func:`ishigami` for U(-pi, pi) inputs.

    Returns
    -------
    dict
        ``mean, variance, S1, S2, S3, S13, ST1, ST2, ST3`` (Sobol indices are fractions of variance).
    """
    pi = np.pi
    v1 = 0.5 * (1.0 + b * pi**4 / 5.0) ** 2
    v2 = a**2 / 8.0
    v13 = b**2 * pi**8 * (1.0 / 18.0 - 1.0 / 50.0)
    var = v1 + v2 + v13
    return {
        "mean": a / 2.0, "variance": var,
        "S1": v1 / var, "S2": v2 / var, "S3": 0.0, "S13": v13 / var,
        "ST1": (v1 + v13) / var, "ST2": v2 / var, "ST3": v13 / var,
    }
