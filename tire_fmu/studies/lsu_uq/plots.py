"""Figures of the Ch. 7 studies: PDFs (Figs. 7.5, 7.8, 7.11), convergence (Fig. 7.6), box plots (Fig. 7.7)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...scenarios.output import pyplot, save_png
from .problem import OUTPUTS


#: Lower end of the support of both outputs [N]: RFV and RFV1H are peak-to-peak values, never negative.
SUPPORT_MIN_N = 0.0


def _kde(samples: np.ndarray, grid: np.ndarray, lower: float | None = SUPPORT_MIN_N) -> np.ndarray:
    """Gaussian kernel density [1/unit of the samples] of ``samples`` on ``grid``, zero below ``lower``.

    A plain Gaussian KDE puts mass below the support's end (the RFV1H PDF reached -8 N): the density here is
    reflected at ``lower``, f(x) = k(x) + k(2 lower - x) for x >= lower, which keeps its integral 1 and its shape
    away from the boundary.  A sample below ``lower`` (the gPC surrogate's polynomial overshoots slightly near
    RFV1H = 0: 37 of 20000 samples, down to -2.8 N, in the pcm_lsu sweep) is thereby counted at its mirror image
    2 lower - x.  ``lower=None``: no boundary.
    """
    from scipy.stats import gaussian_kde

    s = np.asarray(samples, dtype=float)
    grid = np.asarray(grid, dtype=float)
    if np.ptp(s) <= 1e-12 * max(1.0, abs(float(s.mean()))):
        return np.zeros_like(grid)
    kde = gaussian_kde(s)
    if lower is None:
        return kde(grid)
    return np.where(grid >= lower, kde(grid) + kde(2.0 * lower - grid), 0.0)


def _folded(samples: np.ndarray, lower: float = SUPPORT_MIN_N) -> np.ndarray:
    """The samples with those below ``lower`` mirrored to 2 lower - x (the histogram of what :func:`_kde` shows)."""
    s = np.asarray(samples, dtype=float)
    return np.where(s < lower, 2.0 * lower - s, s)


def _grid(sets, lo_q=0.2, hi_q=99.8, n=400, lower: float | None = SUPPORT_MIN_N):
    """An evaluation grid of PDFs over the central 99.6 % of the samples plus 10 %, not below ``lower``."""
    allv = np.concatenate([np.asarray(s) for s in sets])
    lo, hi = np.percentile(allv, [lo_q, hi_q])
    pad = 0.1 * (hi - lo if hi > lo else 1.0)
    start = lo - pad if lower is None else max(lo - pad, lower)
    return np.linspace(start, hi + pad, n)


def _fig7_5(path: Path, sums: list[dict], mc: dict, prob) -> None:
    """Fig. 7.5: PDFs of RFV and RFV1H, MCS against PCM-Indep 21, LHS 84 and random 126."""
    plt = pyplot()
    pick = [s for s in sums if (s["method"], s["points"]) in
            (("mcs", mc["points"]), ("pcm-indep", 21), ("lhs", 84), ("random", 126))]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    for k, (ax, o) in enumerate(zip(axes, OUTPUTS)):
        grid = _grid([s["_samples"][:, k] for s in pick if s["method"] == "mcs"] or [pick[0]["_samples"][:, k]])
        for s in pick:
            lab = "MCS" if s["method"] == "mcs" else f"{s['method']} ({s['points']} pts)"
            ax.plot(grid, _kde(s["_samples"][:, k], grid), lw=2.2 if s["method"] == "mcs" else 1.4,
                    ls="-" if s["method"] in ("mcs", "pcm-indep") else "--",
                    label=f"{lab}: {s[f'{o}_mean_N']:.1f} +- {s[f'{o}_std_N']:.1f} N")
        if o == "RFV":
            ax.axvline(prob.measurement["RFV_mean_N"], color="r", ls=":",
                       label=f"measured mean {prob.measurement['RFV_mean_N']} N (200 tires)")
        ax.set_xlabel(f"{o} [N]")
        ax.set_ylabel("PDF [1/N]")
        ax.set_title(f"({'ab'[k]}) {o} (cf. Fig. 7.5)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_png(fig, path)


def _fig7_6(path: Path, sums: list[dict], mc: dict, prob) -> None:
    """Fig. 7.6: mean and std of RFV against the number of collocation points."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.3))
    for ax, key, meas in ((axes[0], "RFV_mean_N", "RFV_mean_N"), (axes[1], "RFV_std_N", "RFV_std_N")):
        for m, mk in (("random", "o-"), ("lhs", "s-"), ("pcm-indep", "D")):
            ss = sorted((s for s in sums if s["method"] == m), key=lambda s: s["points"])
            if ss:
                ax.plot([s["points"] for s in ss], [s[key] for s in ss], mk, label=m)
        ax.axhline(mc[key], color="k", lw=1.2, label=f"MCS ({mc['points']} runs)")
        ax.axhline(prob.measurement[meas], color="r", ls=":", label="measurement (Table 7.3)")
        ax.set_xlabel("number of collocation points")
        ax.set_ylabel(f"{key.replace('_N', '')} [N]")
        ax.set_yscale("log" if key == "RFV_std_N" else "linear")
        ax.legend(fontsize=8)
    axes[0].set_title("RFV mean vs collocation points (cf. Fig. 7.6)")
    axes[1].set_title("RFV std vs collocation points (log scale)")
    fig.tight_layout()
    save_png(fig, path)


def _fig7_7(path: Path, sums: list[dict], mc: dict, prob) -> None:
    """Fig. 7.7: box plots of the predicted RFV distributions by design."""
    plt = pyplot()
    order_ = [("random", 21), ("lhs", 21), ("pcm-indep", 21), ("random", 42), ("lhs", 42), ("random", 84),
              ("lhs", 84), ("random", 126), ("mcs", mc["points"])]
    cmap = {"random": "tab:blue", "lhs": "tab:orange", "pcm-indep": "gold", "mcs": "0.6"}
    picked = [(m, n, next((s for s in sums if s["method"] == m and s["points"] == n), None)) for m, n in order_]
    picked = [(m, n, s) for m, n, s in picked if s is not None]
    data = [s["_samples"][:, 0] for _, _, s in picked]
    fig, ax = plt.subplots(figsize=(12, 5))
    bp = ax.boxplot(data, tick_labels=[f"{'MCS' if m == 'mcs' else m}\n{n}" for m, n, _ in picked],
                    patch_artist=True, showfliers=True, flierprops={"markersize": 2, "alpha": 0.3})
    for patch, (m, _, _) in zip(bp["boxes"], picked):
        patch.set_facecolor(cmap[m])
    ax.axhline(prob.measurement["RFV_mean_N"], color="r", ls=":",
               label="measured mean 43.77 N (the median of the 200 tires is not printed)")
    lo, hi = np.percentile(np.concatenate(data), [0.5, 99.5])
    ax.set_ylim(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo))
    ax.set_ylabel("RFV [N]")
    ax.set_title("Predicted RFV by collocation design (cf. Fig. 7.7); PCE designs: surrogate samples")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, path)


#: The figures of the Table 7.3 study, by file name.
TABLE73_FIGURES = {"fig7_5_pdfs.png": _fig7_5, "fig7_6_convergence.png": _fig7_6, "fig7_7_boxplots.png": _fig7_7}


def plot_table73(out_dir: Path, sums: list[dict], mc: dict, prob) -> list[str]:
    """Figs. 7.5-7.7 of the Table 7.3 study in ``out_dir``; returns their file names.

    Args:
        out_dir: output folder.
        sums: the design summaries (with ``_samples``).
        mc: the Monte Carlo summary among them.
        prob: the problem (:class:`~.problem.LsuUqProblem`, for the measurement).
    """
    for name, fig in TABLE73_FIGURES.items():
        fig(out_dir / name, sums, mc, prob)
    return list(TABLE73_FIGURES)


def plot_pdfs(path: Path, cases: list[tuple[str, dict]], title: str, levels=None) -> None:
    """PDFs of RFV and RFV1H of several cases (Figs. 7.8, 7.11), optionally mean and std against the level.

    Args:
        path: PNG file.
        cases: (label, sweep summary with ``_samples``) per curve.
        title: figure title.
        levels: (level values, summaries) for the third panel (Fig. 7.11e), or None.
    """
    plt = pyplot()
    ncol = 3 if levels else 2
    fig, axes = plt.subplots(1, ncol, figsize=(6 * ncol, 4.6))
    for k, o in enumerate(OUTPUTS):
        ax = axes[k]
        grid = _grid([s["_samples"][:, k] for _, s in cases])
        widest = max(s[f"{o}_std_N"] for _, s in cases)
        top = 0.0
        for lab, s in cases:
            dens = _kde(s["_samples"][:, k], grid)
            narrow = s[f"{o}_std_N"] < 0.1 * widest
            if not narrow:
                top = max(top, float(dens.max()))
            ax.plot(grid, dens, label=f"{lab}: {s[f'{o}_mean_N']:.1f} +- {s[f'{o}_std_N']:.1f} N"
                    + (f" (peak {dens.max():.2f} 1/N, clipped)" if narrow else ""))
        if top > 0:  # a spike (one input random with little effect) would flatten the others
            ax.set_ylim(0, 1.5 * top)
        ax.set_xlabel(f"{o} [N]")
        ax.set_ylabel("PDF [1/N]")
        ax.set_title(f"{o}")
        ax.legend(fontsize=7)
    if levels:
        values, sums = levels
        ax = axes[2]
        for o, mk in zip(OUTPUTS, ("o", "s")):
            ax.plot(values, [s[f"{o}_mean_N"] for s in sums], mk + "-", label=f"{o} mean")
            ax.plot(values, [s[f"{o}_std_N"] for s in sums], mk + "--", label=f"{o} std")
        ax.set_xlabel("fraction of the original input range")
        ax.set_ylabel("[N]")
        ax.invert_xaxis()
        ax.set_title("mean and std (cf. Fig. 7.11e)")
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    save_png(fig, path)


def sweep_figure(s: dict, measurement: dict, reference: tuple[str, np.ndarray] | None = None):
    """The figure of one sweep (a matplotlib Figure): PDFs of RFV and RFV1H [1/N] over [0, inf) N.

    What each curve is, as its label says: for a collocation design the histogram and the black line are the
    *gPC surrogate* -- samples of the fitted expansion, not model runs (a histogram and its KDE); a Monte Carlo
    sweep's are its model runs; a Monte Carlo on the model of the same problem found beside the sweep
    (``reference``) replaces the surrogate's histogram.  One legend below the panels (the entries are the same
    in both), the statistics in the panel titles: nothing covers the curves or the measured band.

    Args:
        s: the sweep summary with ``_samples`` (surrogate samples of the expansion, or the model samples of a
            Monte Carlo sweep), ``method``, ``points`` and the statistics.
        measurement: ``RFV_mean_N``, ``RFV_std_N`` of the measured tires.
        reference: (label, model samples (n, 2)) of a Monte Carlo on the model of the same problem, or None.
    """
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 6.0), layout="constrained")
    mcs = s["method"] == "mcs"
    all_samples = np.asarray(s["_samples"], dtype=float)
    n = len(all_samples)
    if mcs:
        design, curve = f"Monte Carlo on the model, {s['points']} runs", "model runs"
    else:
        design = f"{s['method']} gPC expansion of order {s['order']} fitted to {s['points']} model runs"
        curve = "gPC"
    if reference is not None:
        hist_label = f"{reference[0]} (histogram)"
    elif mcs:
        hist_label = f"Monte Carlo on the model: its {n} runs (histogram)"
    else:
        hist_label = f"gPC surrogate: {n} samples of the fitted expansion, not model runs (histogram)"
    below = {o: int(np.sum(all_samples[:, k] < SUPPORT_MIN_N)) for k, o in enumerate(OUTPUTS)}
    note = "; ".join(f"{o}: {b} of {n} < 0 N, mirrored" for o, b in below.items() if b)
    if reference is not None and not mcs:
        kde_label = f"gPC surrogate: KDE of {n} samples of the fitted expansion"
    else:
        kde_label = f"KDE of the same {'runs' if mcs else 'samples'}"
    kde_label += ", reflected at 0 N (peak-to-peak values are >= 0)" + (f"; {note}" if note else "")
    for k, (ax, o) in enumerate(zip(axes, OUTPUTS)):
        samples = all_samples[:, k]
        ref = None if reference is None else np.asarray(reference[1], dtype=float)[:, k]
        hist = samples if ref is None else ref
        grid = _grid([samples] + ([ref] if ref is not None else []))
        bins = int(np.clip(2 * np.sqrt(len(hist)), 10, 50))
        ax.hist(_folded(hist), bins=bins, range=(grid[0], grid[-1]), density=True, color="0.75", label=hist_label)
        ax.plot(grid, _kde(samples, grid), "k-", lw=1.8, label=kde_label)
        runs = s.get("_model_values")
        if runs is not None and not mcs:
            ax.plot(np.asarray(runs)[:, k], np.zeros(len(runs)), "|", color="tab:blue", ms=14, mew=1.2,
                    label=f"the {len(runs)} model runs of the design (values only; not a sample of the law)")
        stats = f"{curve} {s[f'{o}_mean_N']:.1f} +- {s[f'{o}_std_N']:.1f} N"
        if ref is not None:
            stats += f"; model MC {ref.mean():.1f} +- {ref.std(ddof=1):.1f} N"
        if o == "RFV":
            m, sd = measurement["RFV_mean_N"], measurement["RFV_std_N"]
            ax.axvspan(m - sd, m + sd, color="r", alpha=0.12, label="measured mean +- std (200 tires, Table 7.3)")
            ax.axvline(m, color="r", ls=":")
            ax.set_title(f"RFV (cf. Fig. 7.5)\n{stats}; measured {m:g} +- {sd:g} N", fontsize=10)
        else:
            ax.set_title(f"{o} (no measured statistics in Table 7.3)\n{stats}", fontsize=10)
        ax.set_xlim(grid[0], grid[-1])
        ax.set_xlabel(f"{o} [N] (peak-to-peak)")
        ax.set_ylabel("PDF [1/N]")
    handles, labels = axes[0].get_legend_handles_labels()        # the RFV panel has every kind of entry
    fig.legend(handles, labels, loc="outside lower center", ncol=1, fontsize=8, frameon=False)
    fig.suptitle(f"Stochastic LSU {s.get('scenario') or ''}: {design}")
    return fig


def plot_sweep(path: Path, s: dict, measurement: dict, reference: tuple[str, np.ndarray] | None = None) -> None:
    """Write :func:`sweep_figure` of one sweep to the PNG file ``path`` (arguments as there)."""
    save_png(sweep_figure(s, measurement, reference), path)
