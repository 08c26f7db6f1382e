"""The bench in pictures: rudder traces of the three runs, their differences from the
reference, and the step sizes each integrator took."""
from pathlib import Path

import numpy as np

from .common import plt
from .common import save as _save

_STYLE = {"run": ("C0", "-"), "reference": ("k", "--"), "default": ("C3", ":")}


def plot_bench(runs: dict, differences: dict, path, title: str = ""):
    """``runs``: ``bench`` figures by name (run, default, reference), each with ``_trace``;
    ``differences``: (t, |rudder - reference rudder|, deg) of each run but the reference."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for name in ("default", "reference", "run"):     # the run drawn on top
        r = runs[name]
        t, y = r["_trace"]
        c, ls = _STYLE[name]
        ig = r["integrator"]
        label = (f"{name}: {ig['scheme']} {ig['accuracy']:g}, "
                 f"{r['realtime_factor']:.1f}x real time, {r['steps']} steps")
        axes[0].plot(t, y, color=c, ls=ls, lw=1.0, label=label)
        if name != "reference":
            te, err = differences[name]
            axes[1].semilogy(te, np.maximum(err, 1e-9), color=c, lw=0.8,
                             label=f"|{name} - reference|, max {err.max():.2g} deg")
        h = np.diff(t)
        keep = h > 0
        axes[2].semilogy(t[1:][keep], h[keep], color=c, ls="none", marker=".", ms=1.5,
                         label=f"{name} step size")
    axes[0].set_ylabel("rudder (deg)")
    axes[1].set_ylabel("rudder difference (deg)")
    axes[1].axhline(0.005, color="gray", lw=0.8, ls="--")
    axes[1].text(0.0, 0.005, " 0.005 deg", va="bottom", fontsize=8, color="gray")
    axes[2].set_ylabel("step size (s)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="best", markerscale=6)
    axes[0].set_title(title)
    return _save(fig, Path(path))
