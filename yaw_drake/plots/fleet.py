"""The fleet study's pictures (from its results; nothing run here): the running P(exceed) with
its exact 95 % band against the target, the Sobol indices with their intervals, and the
inspection limits the allocation writes, with what each buys."""
import numpy as np

from .common import plt
from .common import save as _save


def convergence_plot(conv, target, threshold_label, path):
    """``conv``: ``reliability.convergence`` ({"n", "p", "lo", "hi"}); ``target``: the
    acceptable probability; ``threshold_label``: what exceeding means, e.g. "|kick| > 0.12 deg"."""
    n, p = np.asarray(conv["n"]), np.asarray(conv["p"])
    lo, hi = np.asarray(conv["lo"]), np.asarray(conv["hi"])
    fig, ax = plt.subplots(figsize=(6.0, 3.8))
    ax.fill_between(n, lo, hi, color="tab:blue", alpha=0.25, step=None,
                    label="exact 95 % interval (Clopper-Pearson)")
    ax.plot(n, p, "-", color="tab:blue", lw=1.4, label="running estimate")
    ax.axhline(target, color="tab:red", ls="--", lw=1.0, label=f"target {target:.3g}")
    ax.set_xscale("log")
    ax.set_xlabel("Monte Carlo runs")
    ax.set_ylabel(f"P({threshold_label})")
    ax.set_ylim(0, min(1.0, max(float(hi.max()), target) * 1.1))
    ax.set_title(f"P = {p[-1]:.3g} [{lo[-1]:.3g}, {hi[-1]:.3g}] after {n[-1]} runs",
                 fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    return _save(fig, path)


def sobol_plot(indices, path, labels=None):
    """``indices``: ``sobol.sobol_indices(...)["indices"]``; ``labels``: {factor: label}."""
    names = list(indices)
    labels = labels or {}
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(max(5.0, 0.55 * len(names) + 2), 3.8))
    for off, key, color in ((-0.2, "S1", "tab:blue"), (0.2, "ST", "tab:orange")):
        v = np.array([indices[f][key] for f in names])
        ci = np.array([indices[f][f"{key}_ci95"] for f in names])
        err = np.vstack([v - ci[:, 0], ci[:, 1] - v]).clip(min=0)
        ax.bar(x + off, v, width=0.4, color=color, yerr=err, capsize=2,
               label={"S1": "first order S1", "ST": "total ST"}[key] + " (95 % bootstrap)")
    ax.set_xticks(x, [labels.get(f, f) for f in names], rotation=35, ha="right", fontsize=7)
    ax.set_ylabel("share of the response's variance")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7)
    return _save(fig, path)


def allocation_plot(result, labels_units, path):
    """``result``: ``allocation.allocate``; ``labels_units``: {factor: (label, unit, scale)}
    with ``scale`` the factor from SI to that unit (e.g. 39.37 for m to in), or (label, unit).
    Left: each factor's limit, from -> to (as a share of its current limit, values in its
    unit); right: what each tightening alone buys in P(exceed)."""
    names = list(result["limits"])
    path_start = result["path"][0]["limits"]
    fig, (ax, axb) = plt.subplots(1, 2, figsize=(9.0, 0.5 * len(names) + 2.2), sharey=True)
    yy = np.arange(len(names))[::-1]
    for y, f in zip(yy, names):
        label, unit, *scale = labels_units.get(f, (f, "SI"))
        k = scale[0] if scale else 1.0
        a, b = path_start[f], result["limits"][f]
        ax.plot([1.0, b / a], [y, y], "-", color="0.6")
        ax.plot(1.0, y, "o", color="0.4")
        ax.plot(b / a, y, "o", color="tab:red" if b != a else "0.4")
        ax.annotate(f"{a * k:.4g} -> {b * k:.4g} {unit}", (min(1.0, b / a), y),
                    textcoords="offset points", xytext=(0, 6), fontsize=7)
    ax.set_yticks(yy, [labels_units.get(f, (f,))[0] for f in names], fontsize=8)
    ax.set_xlabel("limit / current limit")
    ax.grid(alpha=0.3)
    buys = np.array([result["buys"][f] for f in names])
    axb.barh(yy, buys, color="tab:green")
    axb.set_xlabel("P(exceed) reduction, that limit alone")
    axb.grid(alpha=0.3, axis="x")
    ok = "meets" if result["feasible"] else "does NOT meet"
    fig.suptitle(f"P {result['p_from']:.3g} -> {result['p']:.3g}: {ok} target "
                 f"{result['target']:.3g}", fontsize=9)
    return _save(fig, path)
