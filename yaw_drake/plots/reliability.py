"""The reliability diagram of a diagnosis suite (pictures from its summary; nothing run here):
the share of claims that came true against the probability they were made at, per bin, beside
the diagonal a calibrated probability lies on, and the number of claims per bin."""
import numpy as np

from .common import plt
from .common import save as _save


def reliability(bins, path, title):
    """``bins``: [{"lo", "hi", "p_mean", "right_rate", "n"}] (``suite.calibration_error``);
    empty bins (n = 0) are left out of the curve."""
    bins = list(bins)
    fig, (ax, axn) = plt.subplots(2, 1, figsize=(5.6, 6.4), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1]})
    ax.plot([0, 1], [0, 1], "--", color="0.5", lw=1.0, label="calibrated (p = share right)")
    full = [b for b in bins if b["n"]]
    if full:
        p = np.array([b["p_mean"] for b in full])
        r = np.array([b["right_rate"] for b in full])
        n = np.array([b["n"] for b in full])
        ax.plot(p, r, "-", color="tab:blue", lw=1.0)
        ax.scatter(p, r, s=20 + 180 * n / n.max(), color="tab:blue", zorder=3,
                   label="claims (area: count)")
        for x, y, k in zip(p, r, n):
            ax.annotate(str(k), (x, y), textcoords="offset points", xytext=(6, -10), fontsize=7)
    else:
        ax.text(0.5, 0.5, "no claims scored", ha="center", va="center", color="0.4")
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.06, 1.04)
    ax.set_ylabel("share of claims right")
    ax.set_title(title, fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    lo = [b["lo"] for b in bins]
    width = [b["hi"] - b["lo"] for b in bins]
    axn.bar(lo, [b["n"] for b in bins], width=width, align="edge", color="tab:blue",
            alpha=0.6, edgecolor="white")
    axn.set_xlabel("probability reported (posterior of the claim)")
    axn.set_ylabel("claims")
    axn.grid(alpha=0.3)
    return _save(fig, path)
