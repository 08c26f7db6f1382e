"""The bench in pictures: rudder traces of the runs, their differences from the tight
reference, and the step sizes each integrator took."""
from pathlib import Path

import numpy as np

from .common import plt
from .common import save as _save

_STYLE = {"run": ("C0", "-"), "tight_reference": ("k", "--"), "reference": ("k", "--"),
          "default": ("C3", ":"), "lsoda": ("C2", "-."), "drake_radau3": ("C1", "-")}


def _label(name, r):
    ig = r["integrator"]
    if "rtol" in ig:
        tol = f"rtol {ig['rtol']:g}"
    else:
        tol = f"accuracy {ig['accuracy']:g}"
    return (f"{name}: {ig['scheme']} {tol}, {r['realtime_factor']:.1f}x real time, "
            f"{r['steps']} steps, {r['derivative_evals']} evals")


def plot_bench(runs: dict, differences: dict, path, title: str = ""):
    """``runs``: ``bench`` figures by name (run, default, lsoda, drake_radau3, and the reference
    the differences are taken from), each with ``_trace``; ``differences``: (t, |rudder -
    reference rudder|, deg) of each run but the reference."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 10), sharex=True)
    order = [k for k in runs if k not in differences] + [k for k in runs if k in differences
                                                          and k != "run"] + ["run"]
    for name in order:                    # the run drawn on top
        if name not in runs:
            continue
        r = runs[name]
        t, y = r["_trace"]
        c, ls = _STYLE.get(name, ("C4", "-"))
        axes[0].plot(t, y, color=c, ls=ls, lw=1.0, label=_label(name, r))
        if name in differences:
            te, err = differences[name]
            axes[1].semilogy(te, np.maximum(err, 1e-9), color=c, lw=0.8,
                             label=f"|{name} - tight reference|, max {err.max():.2g} deg")
        h = np.diff(t)
        keep = h > 0
        axes[2].semilogy(t[1:][keep], h[keep], color=c, ls="none", marker=".", ms=1.5,
                         label=f"{name} step size")
    axes[0].set_ylabel("rudder (deg)")
    axes[1].set_ylabel("rudder difference (deg)")
    for level, text in ((0.001, " 0.001 deg (equal-accuracy bar)"), (0.005, " 0.005 deg")):
        axes[1].axhline(level, color="gray", lw=0.8, ls="--")
        axes[1].text(0.0, level, text, va="bottom", fontsize=8, color="gray")
    axes[2].set_ylabel("step size (s)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="best", markerscale=6)
    axes[0].set_title(title)
    return _save(fig, Path(path))
