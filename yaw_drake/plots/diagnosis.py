"""Plots of a diagnosis (pictures from arrays; nothing simulated here): measured against the
baseline and the augmented model, the residual before and after with the windows shaded, and
the candidate ranking. Axes in engineering units: time in s, each channel in the unit it is
shown in (``channel_label``: rudder in deg, force in N, positions in mm), probabilities and
shares of the gap in %."""
import numpy as np

from ..model.vocabulary import UNITS, split_column
from .common import plt
from .common import save as _save

# a channel's signal -> its name in words
CHANNEL_WORDS = {"pedal_force": "pedal force", "pedal_pos": "pedal position",
                 "rudder": "rudder", "pcu_xa": "PCU piston position", "yaw_rate": "yaw rate",
                 "beta": "sideslip", "ay": "lateral acceleration",
                 "yd_cmd": "yaw damper command", "aileron": "aileron"}
# a channel's unit suffix (model.vocabulary.UNITS) -> the suffix it is shown in, and its text
SHOWN = {"m": "mm", "rad": "deg", "radps": "degps"}
UNIT_TEXT = {"degps": "deg/s", "mps2": "m/s^2", "mps": "m/s", "radps": "rad/s"}


def channel_label(column: str) -> tuple:
    """(label, factor): a channel column (``rudder_deg``) in words with the unit it is shown in
    (``'rudder (deg)'``, ``'pedal position (mm)'``) and the factor from the channel's values to
    that unit (through ``model.vocabulary.UNITS``)."""
    signal, unit = split_column(column)
    to = SHOWN.get(unit, unit)
    factor = UNITS[unit][1] / UNITS[to][1] if unit in UNITS and to in UNITS else 1.0
    words = CHANNEL_WORDS.get(signal, signal.replace("_", " "))
    return (f"{words} ({UNIT_TEXT.get(to, to)})" if to else words), factor


def _shade(ax, windows, channel=None):
    for w in windows:
        if channel is None or w["channel"] == channel:
            ax.axvspan(w["t0_s"], w["t1_s"], color="tab:orange", alpha=0.15, lw=0)


def traces(t, channels: dict, windows, path, title):
    """``channels``: name -> (measured, baseline, augmented or None, mask)."""
    n = len(channels)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.9 * n + 0.6), sharex=True, squeeze=False)
    for ax, (name, (meas, base, aug, mask)) in zip(axes[:, 0], channels.items()):
        label, k = channel_label(name)
        ax.plot(t, k * np.asarray(meas), ".", ms=1.5, color="0.45", label="measured")
        ax.plot(t, k * np.asarray(base), "-", lw=1.0, color="tab:blue", label="baseline")
        if aug is not None:
            ax.plot(t, k * np.asarray(aug), "--", lw=1.0, color="tab:red", label="augmented")
        _shade(ax, windows, name)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="best")
    axes[0, 0].set_title(title, fontsize=9)
    axes[-1, 0].set_xlabel("time (s)")
    return _save(fig, path)


def residuals(t, channels: dict, windows, path, title):
    """``channels``: name -> (residual before, residual after or None, span), NaN off the
    compared samples; plotted in the channel's unit (``channel_label``), the span on a second
    axis in %."""
    n = len(channels)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.7 * n + 0.6), sharex=True, squeeze=False)
    for ax, (name, (before, after, span)) in zip(axes[:, 0], channels.items()):
        label, k = channel_label(name)
        ax.plot(t, k * np.asarray(before), lw=0.9, color="tab:blue", label="baseline")
        if after is not None:
            ax.plot(t, k * np.asarray(after), lw=0.9, color="tab:red", label="augmented")
        _shade(ax, windows, name)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(label.replace(" (", "\nresidual ("), fontsize=7)
        if span and np.isfinite(span) and span > 0:
            sec = ax.secondary_yaxis("right", functions=(lambda v, s=k * span: 100.0 * v / s,
                                                         lambda p, s=k * span: p * s / 100.0))
            sec.set_ylabel("% of span", fontsize=7)
            sec.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="best")
    axes[0, 0].set_title(title, fontsize=9)
    axes[-1, 0].set_xlabel("time (s)  (shaded: windows where the baseline's residual stands "
                           "above noise and nuisance)")
    return _save(fig, path)


def candidates(rows, path, title):
    """``rows``: [(label, probability or None, share of the gap it removes or None, share
    predicted by the screening or None, named?)] best first. Left: the probability (%) where
    any row has one; right (or alone): the share of the gap removed when it is added (%), the
    screening's prediction (hatched) for a candidate not fitted."""
    rows = list(rows)[:16]
    probs = any(r[1] is not None for r in rows)
    npan = 2 if probs else 1
    fig, axes = plt.subplots(1, npan, figsize=(5 + 4 * npan, 0.32 * len(rows) + 1.5),
                             sharey=True, squeeze=False)
    axes = axes[0]
    y = np.arange(len(rows))[::-1]
    colors = ["tab:red" if r[4] else ("tab:blue" if r[2] is not None else "0.7") for r in rows]
    if probs:
        axes[0].barh(y, [100.0 * (r[1] or 0.0) for r in rows], color=colors)
        axes[0].set_xlabel("probability (%)", fontsize=8)
        axes[0].set_xlim(0, 100)
    ax = axes[-1]
    fitted = [100.0 * r[2] if r[2] is not None else 0.0 for r in rows]
    screened = [100.0 * r[3] if r[2] is None and r[3] is not None else 0.0 for r in rows]
    ax.barh(y, fitted, color=colors)
    ax.barh(y, screened, color="none", edgecolor="0.5", hatch="///", lw=0.5)
    ax.set_xlabel("share of the gap removed when it is added (%)\n(red: named; hatched: "
                  "predicted by the screening, not fitted)", fontsize=7)
    ax.set_xlim(min(0.0, min(fitted + screened)), 100)
    axes[0].set_yticks(y)
    axes[0].set_yticklabels([r[0] for r in rows], fontsize=7)
    axes[0].set_title(title, fontsize=9)
    for a in axes:
        a.grid(alpha=0.3, axis="x")
    return _save(fig, path)
