"""Plots of a diagnosis (pictures from arrays; nothing simulated here): measured against the
baseline and the augmented model, the residual before and after with the windows shaded, and
the candidate ranking."""
import numpy as np

from .common import plt
from .common import save as _save


def _shade(ax, windows, channel=None):
    for w in windows:
        if channel is None or w["channel"] == channel:
            ax.axvspan(w["t0_s"], w["t1_s"], color="tab:orange", alpha=0.15, lw=0)


def traces(t, channels: dict, windows, path, title):
    """``channels``: name -> (measured, baseline, augmented or None, mask)."""
    n = len(channels)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.9 * n + 0.6), sharex=True, squeeze=False)
    for ax, (name, (meas, base, aug, mask)) in zip(axes[:, 0], channels.items()):
        ax.plot(t, meas, ".", ms=1.5, color="0.45", label="measured")
        ax.plot(t, base, "-", lw=1.0, color="tab:blue", label="baseline")
        if aug is not None:
            ax.plot(t, aug, "--", lw=1.0, color="tab:red", label="augmented")
        _shade(ax, windows, name)
        ax.set_ylabel(name, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="best")
    axes[0, 0].set_title(title, fontsize=9)
    axes[-1, 0].set_xlabel("time (s)")
    return _save(fig, path)


def residuals(t, channels: dict, windows, path, title):
    """``channels``: name -> (residual before, residual after or None, span), NaN off the
    compared samples; plotted as fractions of the span."""
    n = len(channels)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.7 * n + 0.6), sharex=True, squeeze=False)
    for ax, (name, (before, after, span)) in zip(axes[:, 0], channels.items()):
        ax.plot(t, np.asarray(before) / span, lw=0.9, color="tab:blue", label="baseline")
        if after is not None:
            ax.plot(t, np.asarray(after) / span, lw=0.9, color="tab:red", label="augmented")
        _shade(ax, windows, name)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(f"{name}\n/ span", fontsize=7)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="best")
    axes[0, 0].set_title(title, fontsize=9)
    axes[-1, 0].set_xlabel("time (s)  (shaded: windows where the baseline's residual stands "
                           "above noise and nuisance)")
    return _save(fig, path)


def candidates(rows, path, title):
    """``rows``: [(label, score or None, explained share, named?)] best first."""
    rows = list(rows)[:16]
    fig, axes = plt.subplots(1, 2, figsize=(10, 0.32 * len(rows) + 1.4), sharey=True)
    y = np.arange(len(rows))[::-1]
    labels = [r[0] for r in rows]
    score = [r[1] if r[1] is not None else 0.0 for r in rows]
    colors = ["tab:red" if r[3] else ("tab:blue" if r[1] is not None else "0.7") for r in rows]
    axes[0].barh(y, np.sign(score) * np.log10(1.0 + np.abs(score)), color=colors)
    axes[0].set_yticks(y)
    axes[0].set_yticklabels(labels, fontsize=7)
    axes[0].set_xlabel("sign * log10(1 + |Delta BIC_eff|) over the model before it\n"
                       "(red: named; grey: screened only)", fontsize=7)
    axes[0].axvline(np.log10(11.0), color="k", ls=":", lw=0.8)
    axes[1].barh(y, [r[2] for r in rows], color=colors)
    axes[1].set_xlabel("share of the weighted residual explained", fontsize=7)
    axes[1].set_xlim(0, 1)
    axes[0].set_title(title, fontsize=9)
    for ax in axes:
        ax.grid(alpha=0.3, axis="x")
    return _save(fig, path)
