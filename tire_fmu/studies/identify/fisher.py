"""Identifiability of a fit: Gauss-Newton (Fisher) covariance, the parameter combinations the data determine,
and the per-parameter rows of the reports.

After each fit the covariance of the log-parameters, sigma^2 (J^T J)^-1 (for an unweighted objective the
sandwich form), gives a 1-sigma relative uncertainty per parameter (x = ln p, so an absolute error in x is a
relative one in p); a parameter is *identifiable* from that test if it is below :data:`IDENTIFIABLE_SE`.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ...parameters import PARAMETER_SPECS
from .bounds import LogParameters

IDENTIFIABLE_SE = 0.10         # 1-sigma relative uncertainty below which a parameter counts as identifiable


def log_covariance(J: np.ndarray, noise_std: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Covariance of the log-parameter estimate of a least-squares fit with white noise.

    Args:
        J: Jacobian of the model trace w.r.t. the log-parameters, shape (m, n).
        noise_std: noise standard deviation per residual [trace unit], shape (m,) (or scalar).
        weights: weights of the squared residuals the estimator minimises, shape (m,) (default: 1/noise^2,
            the efficient estimator; Eq. 3.118 uses 1, which gives the sandwich form).

    Returns:
        Covariance, shape (n, n); directions the data do not determine get a huge (1e12) variance.
    """
    J = np.asarray(J, float)
    s2 = np.broadcast_to(np.asarray(noise_std, float) ** 2, (J.shape[0],))
    w = 1.0 / s2 if weights is None else np.broadcast_to(np.asarray(weights, float), (J.shape[0],))
    # Through the SVD of W^1/2 J = U S V^T, not the normal matrix A = J^T W J: forming A squares the
    # condition number, so a direction whose singular value is below ~1e-7 of the largest was lost to
    # rounding and floored to a variance of ~1e26 / lambda_max; round-off loadings of 1e-10 on it then gave
    # every parameter of the 14-parameter LSU recovery (s_min / s_max = 2e-9) the 1e6 cap as its 1-sigma
    # (">1000 %"), k_bz's true 390 % included.  The SVD resolves singular values down to eps * s_max.
    # A^-1 = V S^-2 V^T; B = J^T W^2 diag(s2) J = V S U^T diag(w s2) U S V^T, so A^-1 B A^-1 =
    # V S^-1 M S^-1 V^T with M = U^T diag(w s2) U (the identity for the efficient weights).
    Jw = np.sqrt(w)[:, None] * J
    U, S, Vt = np.linalg.svd(Jw, full_matrices=False)
    tol = max(float(S.max(initial=0.0)), 1e-300) * max(J.shape) * np.finfo(float).eps
    s_inv = np.where(S > tol, 1.0 / np.where(S > tol, S, 1.0), 1e6)    # undetermined: 1e12 variance
    M = U.T @ ((w * s2)[:, None] * U)
    VS = Vt.T * s_inv
    cov = VS @ M @ VS.T
    if len(S) < J.shape[1]:             # fewer residuals than parameters: the rest of the space is undetermined
        rest = np.linalg.svd(Jw, full_matrices=True)[2][len(S):]
        cov += 1e12 * rest.T @ rest
    return cov


def fisher_directions(J: np.ndarray, noise_std, names: Sequence[str]) -> tuple[list[dict], np.ndarray]:
    """Parameter combinations the data determine: SVD of the noise-weighted sensitivity matrix.

    Args:
        J: Jacobian of the model trace w.r.t. the log-parameters, shape (m, n).
        noise_std: noise standard deviation per residual (scalar or shape (m,)).
        names: parameter names, length n.

    Returns:
        (directions, conditional se): each direction v (unit vector in ln-parameter space) with its 1-sigma
        uncertainty 1/s (relative, since x = ln p), whether it is below :data:`IDENTIFIABLE_SE`, and its
        loadings |v_j| >= 0.1; the conditional se of each parameter alone (all others known),
        1 / ||J_j / sigma||, shape (n,).
    """
    Jw = J / np.broadcast_to(np.asarray(noise_std, float), (J.shape[0],))[:, None]
    _, S, Vt = np.linalg.svd(Jw, full_matrices=False)
    dirs = []
    for s, v in zip(S, Vt):
        v = v * np.sign(v[np.argmax(np.abs(v))])
        se = float(1.0 / s) if s > 0 else math.inf
        dirs.append({"se_relative": min(se, 1e6), "identifiable": bool(se < IDENTIFIABLE_SE),
                     "loadings": {n: float(c) for n, c in sorted(zip(names, v), key=lambda t: -abs(t[1]))
                                  if abs(c) >= 0.1},
                     "vector": [float(c) for c in v]})
    norms = np.linalg.norm(Jw, axis=0)
    cond = np.where(norms > 0, 1.0 / np.where(norms > 0, norms, 1.0), np.inf)
    return dirs, cond


def direction_errors(dirs: list[dict] | None, x_fit: np.ndarray, x_truth: np.ndarray) -> None:
    """Add to each direction the error of the recovered combination, v . (x_fit - x_truth), in place."""
    for d in dirs or []:
        err = float(np.dot(d["vector"], np.asarray(x_fit) - np.asarray(x_truth)))
        d["error"] = err
        d["error_in_se"] = err / d["se_relative"] if d["se_relative"] > 0 else None


def parameter_table(pmap: LogParameters, x_fit, cov, start=None, truth=None) -> list[dict]:
    """Per-parameter rows: start, truth, fitted values, relative errors and 1-sigma uncertainties.

    Args:
        pmap: the fitted parameters.
        x_fit: fitted vector, shape (n,).
        cov: covariance of x, shape (n, n).
        start, truth: values [SI] by name (optional columns).
    """
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    vals = pmap.values(x_fit)
    rows = []
    for i, n in enumerate(pmap.names):
        row = {"name": n, "unit": PARAMETER_SPECS[n].unit, "fitted": vals[n],
               "lower": pmap.lower[i], "upper": pmap.upper[i],
               "se_relative": float(min(se[i], 1e6)), "identifiable": bool(se[i] < IDENTIFIABLE_SE)}
        if start is not None:
            row["start"] = float(start[n])
        if truth is not None:
            row["truth"] = float(truth[n])
            row["error_relative"] = vals[n] / float(truth[n]) - 1.0
        rows.append(row)
    return rows


def mark_recovered(rows: list[dict], cond: np.ndarray | None) -> None:
    """Add ``recovered`` (identifiable and within 3 sigma + 1 % of the truth) and ``se_conditional`` to the
    rows of a recovery (:func:`parameter_table` with ``truth``), in place."""
    for i, r in enumerate(rows):
        r["recovered"] = bool(r["identifiable"] and abs(r["error_relative"]) < 3 * r["se_relative"] + 0.01)
        r["se_conditional"] = float(min(cond[i], 1e6)) if cond is not None else None


def name_lists(rows: list[dict]) -> dict:
    """The ``identifiable``, ``recovered`` and ``not_identifiable`` name lists of a recovery report."""
    return {"identifiable": [r["name"] for r in rows if r["identifiable"]],
            "recovered": [r["name"] for r in rows if r["recovered"]],
            "not_identifiable": [r["name"] for r in rows if not r["identifiable"]]}
