"""Seeded Monte Carlo helper: closed-form statistics, determinism, map_fn plug-in."""

import concurrent.futures as cf

import numpy as np
import pytest
from scipy import stats

from tire_fmu import uq

JOINT = uq.JointDistribution({"a": uq.Normal(1.0, 2.0), "b": uq.Uniform(0.0, 3.0), "c": uq.Gamma(2.0, 0.5)})


def linear(x):
    """2 a - b + 4 c for x of shape (n, 3)."""
    return 2.0 * x[:, 0] - x[:, 1] + 4.0 * x[:, 2]


def test_linear_model_statistics():
    n = 200_000
    res = uq.monte_carlo(linear, JOINT, n, seed=5, vectorized=True, percentiles=(50.0,))
    mean = 2 * 1.0 - 1.5 + 4 * 1.0  # E[c] = 2 * 0.5
    var = 4 * 4.0 + 9.0 / 12.0 + 16 * 2.0 * 0.25
    assert res.n_samples == n and res.outputs.shape == (n,)
    assert res.mean == pytest.approx(mean, abs=4 * np.sqrt(var / n))  # 4 standard errors
    assert res.std == pytest.approx(np.sqrt(var), rel=0.01)
    assert res.standard_error == pytest.approx(res.std / np.sqrt(n))
    assert res.percentiles.shape == (1,)
    assert res.percentiles[0] == pytest.approx(np.median(res.outputs))


def test_monte_carlo_determinism_and_seed_required():
    a = uq.monte_carlo(linear, JOINT, 1000, seed=9, vectorized=True)
    b = uq.monte_carlo(linear, JOINT, 1000, seed=9, vectorized=True)
    c = uq.monte_carlo(linear, JOINT, 1000, seed=10, vectorized=True)
    assert a.inputs.tobytes() == b.inputs.tobytes() and a.outputs.tobytes() == b.outputs.tobytes()
    assert not np.array_equal(a.inputs, c.inputs)
    np.testing.assert_array_equal(a.inputs, JOINT.sample(1000, 9))
    with pytest.raises(ValueError):
        uq.monte_carlo(linear, JOINT, 10, seed=None, vectorized=True)


def test_map_fn_and_per_point_calls_match_vectorized():
    vec = uq.monte_carlo(linear, JOINT, 300, seed=1, vectorized=True)
    per_point = uq.monte_carlo(lambda r: linear(r[None, :])[0], JOINT, 300, seed=1)
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        pooled = uq.monte_carlo(lambda r: linear(r[None, :])[0], JOINT, 300, seed=1, map_fn=ex.map)
    np.testing.assert_allclose(per_point.outputs, vec.outputs, rtol=1e-14)
    np.testing.assert_array_equal(pooled.outputs, per_point.outputs)


def test_multi_output_and_dicts_and_pdf():
    res = uq.monte_carlo(lambda d: [d["a"], d["b"] ** 2], JOINT, 20_000, seed=3, as_dict=True,
                         percentiles=(5.0, 95.0))
    assert res.outputs.shape == (20_000, 2) and res.mean.shape == (2,) and res.percentiles.shape == (2, 2)
    assert res.mean[1] == pytest.approx(3.0, rel=0.03)  # E[b^2] = 9/3
    y, dens = res.pdf(np.array([1.0]), output=0)
    assert dens[0] == pytest.approx(stats.norm(1.0, 2.0).pdf(1.0), rel=0.05)


def test_small_sample_statistics_are_the_unbiased_estimators():
    """On 5 samples the estimators' conventions show (at 2e5 samples ddof 0 and 1 differ by 2.5e-6, below any
    tolerance above): std is the sample standard deviation with ddof = 1, the standard error std / sqrt(n), the
    mean the plain average -- checked against the outputs themselves, to round-off."""
    res = uq.monte_carlo(linear, JOINT, 5, seed=3, vectorized=True)
    y = res.outputs
    assert res.mean == pytest.approx(y.sum() / 5, rel=1e-14)
    assert res.std == pytest.approx(np.sqrt(np.sum((y - y.mean()) ** 2) / 4), rel=1e-14)
    assert res.standard_error == pytest.approx(res.std / np.sqrt(5), rel=1e-14)
