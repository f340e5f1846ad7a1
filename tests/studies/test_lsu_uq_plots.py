"""The sweep figure of ``tire-fmu sweep`` (issue 21): PDFs of RFV and RFV1H on their support [0, inf) N, one
legend outside the panels, and labels that say what was sampled (the gPC surrogate, not the model)."""

import numpy as np
import pytest

from tire_fmu.studies.lsu_uq.plots import _grid, _kde, sweep_figure


def _trapezoid(y, x):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def test_kde_has_the_support_of_a_peak_to_peak_value():
    rng = np.random.default_rng(0)
    samples = np.abs(rng.normal(3.0, 8.0, 4000))            # a peak-to-peak law with much mass near 0 N
    grid = np.linspace(-20.0, 80.0, 2001)
    dens = _kde(samples, grid)
    assert np.all(dens[grid < 0] == 0.0) and dens[np.searchsorted(grid, 0.0)] > 0
    inside = grid >= 0
    assert _trapezoid(dens[inside], grid[inside]) == pytest.approx(1.0, abs=1e-3)   # reflected: still a density
    plain = _kde(samples, grid, lower=None)                 # the plain Gaussian KDE leaks below 0 N
    assert _trapezoid(plain[grid < 0], grid[grid < 0]) > 0.02
    assert _grid([samples])[0] == 0.0 and _grid([samples + 50.0])[0] > 0.0


def _summary(method="pcm-indep", n=5000, seed=1):
    rng = np.random.default_rng(seed)
    rfv = rng.gamma(6.0, 7.0, n)
    rfv1h = rng.normal(30.0, 18.0, n)                       # a surrogate whose polynomial overshoots below 0 N
    s = {"method": method, "points": 21 if method != "mcs" else n, "order": 5, "scenario": "pcm_lsu",
         "_samples": np.column_stack([rfv, rfv1h])}
    if method != "mcs":
        s["_model_values"] = np.abs(s["_samples"][:21])       # model runs: peak-to-peak values, >= 0
    for k, o in enumerate(("RFV", "RFV1H")):
        s[f"{o}_mean_N"], s[f"{o}_std_N"] = float(s["_samples"][:, k].mean()), float(s["_samples"][:, k].std())
    return s


@pytest.mark.parametrize("case", ["surrogate", "surrogate_and_model_mc", "mcs"])
def test_sweep_figure_support_legend_and_labels(case):
    s = _summary("mcs" if case == "mcs" else "pcm-indep")
    reference = ("Monte Carlo on the model (300 runs)", _summary("mcs", 300, seed=2)["_samples"]) \
        if case == "surrogate_and_model_mc" else None
    fig = sweep_figure(s, {"RFV_mean_N": 43.77, "RFV_std_N": 13.46}, reference)
    fig.canvas.draw()
    axes = fig.axes
    assert len(axes) == 2
    for ax in axes:
        assert ax.get_xlim()[0] >= 0.0
        for line in ax.get_lines():                          # the KDE and the model runs' ticks
            assert np.min(line.get_xdata()) >= 0.0
        (bars,) = ax.containers                              # the histogram
        assert min(bar.get_x() for bar in bars) >= -1e-9        # from 0 N (to rounding of the bin edges)
        assert ax.get_legend() is None                       # no legend inside a panel ...
    (legend,) = fig.legends                                  # ... one below both
    box = legend.get_window_extent()
    for ax in axes:
        assert not box.overlaps(ax.get_window_extent()), "the legend covers a panel"
    labels = [t.get_text() for t in legend.get_texts()]
    if case == "mcs":
        assert labels[0].startswith("Monte Carlo on the model")
    else:
        # the surrogate is named as such; "Monte Carlo" only for a Monte Carlo on the model
        assert any(x.startswith("gPC surrogate") for x in labels)
        assert all("Monte Carlo" not in x or x.startswith("Monte Carlo on the model") for x in labels)
        assert (case == "surrogate_and_model_mc") == any(x.startswith("Monte Carlo on the model") for x in labels)
        below = int(np.sum(s["_samples"][:, 1] < 0))
        assert below > 0 and f"RFV1H: {below} of {len(s['_samples'])} < 0 N, mirrored" in " ".join(labels)
    import matplotlib.pyplot as plt

    plt.close(fig)
