"""Plots of a design-of-experiments study (data in, PNG out; nothing simulated here): Pareto
chart, main-effect and interaction plots, runs beside the thesis' table, the objective's
distribution with its tolerance band, sensitivity indices, the worst run's time history and
energy breakdown (thesis Figs. 5.13-5.15), and two loops side by side."""
import numpy as np

from .common import plt
from .common import save as _save

OURS, THESIS = "tab:blue", "tab:orange"


def _nan(v):
    return np.nan if v is None else v


def pareto(rows, path, title, unit, t_critical):
    """``rows``: terms with effect, se and thesis_effect (``analysis.compare_rankings``)."""
    rows = sorted(rows, key=lambda r: abs(r["effect"]))
    y = np.arange(len(rows))
    fig, ax = plt.subplots(figsize=(8, 0.45 * len(rows) + 1.8))
    eff = np.array([abs(r["effect"]) for r in rows])
    err = np.array([t_critical * r["se"] if r["se"] == r["se"] else 0.0 for r in rows])
    has_thesis = any(r.get("thesis_effect") is not None for r in rows)
    h = 0.38 if has_thesis else 0.7
    ax.barh(y + (h / 2 if has_thesis else 0), eff, h, xerr=err, color=OURS, capsize=3,
            label="ours (error bar: 95 % interval)")
    if has_thesis:
        th = [abs(r["thesis_effect"]) if r.get("thesis_effect") is not None else 0 for r in rows]
        ax.barh(y - h / 2, th, h, color="none", edgecolor=THESIS, hatch="//",
                label="thesis (from its tabulated runs)")
    sign = ["+" if r["effect"] >= 0 else "-" for r in rows]
    ax.set_yticks(y, [f"{r['term']} ({s})" for r, s in zip(rows, sign)], fontsize=8)
    if len(err) and np.all(err == err[0]) and err[0] > 0:
        ax.axvline(err[0], color="k", ls=":", lw=1, label="significance (t x SE)")
    ax.set_xlim(left=0)
    ax.set_xlabel(f"|effect| ({unit})")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(axis="x", alpha=0.3)
    return _save(fig, path)


def main_effects(means, thesis_means, labels, path, ylabel):
    names = list(means)
    fig, axes = plt.subplots(1, len(names), figsize=(2.6 * len(names) + 1, 3.2), sharey=True,
                             squeeze=False)
    for ax, n in zip(axes[0], names):
        m = means[n]
        ax.plot([-1, 1], [_nan(m["low"]), _nan(m["high"])], "o-", color=OURS, label="ours")
        if thesis_means and n in thesis_means:
            t = thesis_means[n]
            ax.plot([-1, 1], [t["low"], t["high"]], "s--", color=THESIS, label="thesis")
        ax.set_xticks([-1, 1], labels.get(n, ("low", "high")), fontsize=7)
        ax.set_title(n, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(ylabel)
    axes[0][0].legend(fontsize=7)
    return _save(fig, path)


def interactions(cells, path, ylabel, thesis_cells=None):
    pairs = list(cells)
    if not pairs:
        return None
    ncol = min(3, len(pairs))
    nrow = int(np.ceil(len(pairs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.3 * ncol, 2.8 * nrow), squeeze=False,
                             sharey=True)
    for ax, pair in zip(axes.flat, pairs):
        a, b = pair.split(":")
        c = cells[pair]
        for sb, style in ((-1, "o-"), (1, "s-")):
            ax.plot([-1, 1], [_nan(c[f"-1{sb}"]), _nan(c[f"1{sb}"])], style, color=OURS,
                    alpha=0.55 if sb < 0 else 1.0, label=f"ours, {b} {'low' if sb < 0 else 'high'}")
            if thesis_cells and pair in thesis_cells:
                t = thesis_cells[pair]
                ax.plot([-1, 1], [t[f"-1{sb}"], t[f"1{sb}"]], style.replace("-", "--"),
                        color=THESIS, alpha=0.55 if sb < 0 else 1.0,
                        label=f"thesis, {b} {'low' if sb < 0 else 'high'}")
        ax.set_xticks([-1, 1], [f"{a} low", f"{a} high"], fontsize=7)
        ax.set_title(pair, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    for ax in axes.flat[len(pairs):]:
        ax.axis("off")
    axes[0][0].set_ylabel(ylabel)
    return _save(fig, path)


def runs_bars(run_ids, series, path, ylabel, title, thesis=None):
    """The objective per run: one bar per series (label, values; None is a run not done) and,
    hatched, the thesis' tabulated value."""
    x = np.arange(len(run_ids))
    n = len(series) + (thesis is not None)
    w = 0.8 / n
    fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(run_ids) + 2), 3.7))
    colors = (OURS, "tab:green", "tab:purple")
    for i, (label, vals) in enumerate(series):
        vals = np.array([_nan(v) for v in vals], dtype=float)
        ax.bar(x + (i - (n - 1) / 2) * w, vals, w, color=colors[i % 3], label=label)
    if thesis is not None:
        ax.bar(x + (n - 1) / 2 * w, thesis, w, color="none", edgecolor=THESIS, hatch="//",
               label="thesis")
    ax.set_xticks(x, [str(r) for r in run_ids], fontsize=7)
    ax.set_xlabel("run (trial)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, path)


def distribution(y, threshold, inside, path, xlabel, title):
    y = np.asarray(y, dtype=float)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    bins = min(50, max(10, len(y) // 10))
    a1.hist(y, bins=bins, color=OURS, alpha=0.6, label=f"all {len(y)} configurations")
    if inside is not None and np.any(inside) and not np.all(inside):
        a1.hist(y[inside], bins=bins, color="tab:green", alpha=0.7,
                label=f"inside the tolerance band ({int(np.sum(inside))})")
    for ax in (a1, a2):
        if threshold:
            ax.axvline(threshold, color="r", ls="--", lw=1, label=f"threshold {threshold:g}")
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    s = np.sort(y)
    a2.plot(s, np.arange(1, len(s) + 1) / len(s), color=OURS, label="all")
    if inside is not None and np.any(inside) and not np.all(inside):
        si = np.sort(y[inside])
        a2.plot(si, np.arange(1, len(si) + 1) / len(si), color="tab:green", label="inside band")
    a1.set_ylabel("configurations")
    a2.set_ylabel("cumulative share")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def sensitivity(sens, path, title):
    names = sens["factors"]
    keys = [k for k in ("S1", "ST", "delta", "src") if k in sens]
    if not keys:
        return None
    x = np.arange(len(names))
    w = 0.8 / len(keys)
    fig, ax = plt.subplots(figsize=(max(7, 0.6 * len(names) + 2), 4))
    for i, k in enumerate(keys):
        v = np.abs(sens[k]) if k == "src" else np.asarray(sens[k])
        err = sens.get(f"{k}_conf")
        ax.bar(x + (i - (len(keys) - 1) / 2) * w, v, w, yerr=err, capsize=2,
               label={"S1": "first order S1", "ST": "total ST", "delta": "delta (moment-free)",
                      "src": "|standardized regression coeff.|"}[k])
    ax.set_xticks(x, names, rotation=40, ha="right", fontsize=7)
    ax.set_ylabel("index")
    ax.set_title(f"{title}: {sens.get('method', '')}", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, path)


ENERGY_GROUPS = (("primary feel unit", ("potential:primary_feel",)),
                 ("secondary feel unit", ("potential:secondary_feel",)),
                 ("cable stretch", ("potential:cable_run_1", "potential:cable_run_2")))


def history(hist, path_history, path_energy, title, after_s=None):
    """``hist``: t, signals, energy (J arrays), reference_rudder_deg (optional)."""
    t, sig, en = hist["t"], hist["signals"], hist.get("energy", {})
    ref = hist.get("reference_rudder_deg")
    chans = [("pedal_pos_m", "pedal (m)"), ("rudder_deg", "rudder (deg)")]
    if "yd_cmd_m" in sig:
        chans.append(("yd_cmd_m", "yaw-damper cmd (m)"))
    fig, axes = plt.subplots(len(chans) + (ref is not None), 1, figsize=(9, 2.2 * len(chans) + 2),
                             sharex=True)
    for ax, (ch, label) in zip(axes, chans):
        if ch in sig:
            ax.plot(t, sig[ch], lw=1, color=OURS, label="with the nonlinearities")
        if ch == "rudder_deg" and ref is not None:
            ax.plot(t, ref, lw=1, color="k", ls="--", label="reference twin")
            ax.legend(fontsize=7)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    if ref is not None:
        axes[-1].plot(t, sig["rudder_deg"] - ref, color="tab:red", lw=1)
        axes[-1].set_ylabel("difference (deg)", fontsize=8)
        axes[-1].grid(alpha=0.3)
    for ax in axes:
        if after_s:
            ax.axvline(after_s, color="grey", ls=":", lw=1)
    axes[0].set_title(title, fontsize=10)
    axes[-1].set_xlabel("time (s)")
    p1 = _save(fig, path_history)
    if not en:
        return [p1]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for label, keys in ENERGY_GROUPS:
        v = sum(np.asarray(en[k]) for k in keys if k in en)
        a1.plot(t, v, lw=1, label=label)
    kin = [k for k in en if k.startswith("kinetic:")]
    for k in kin:
        if np.max(en[k]) > 1e-3 * max(np.max(en[j]) for j in kin) or k == "kinetic:rudder":
            a2.plot(t, en[k], lw=1, label=k.split(":")[1])
    a1.set_ylabel("potential energy (J)")
    a2.set_ylabel("kinetic energy (J)")
    a2.set_yscale("symlog", linthresh=1e-6)
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        if after_s:
            ax.axvline(after_s, color="grey", ls=":", lw=1)
    a1.set_title(f"{title}: linkage energy (thesis Figs. 5.14-5.15)", fontsize=10)
    a2.set_xlabel("time (s)")
    return [p1, _save(fig, path_energy)]


def effects_side_by_side(names, a, b, labels, path, ylabel, title):
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(max(6, 0.7 * len(names) + 2), 3.8))
    for i, (vals, lab, col) in enumerate(((a, labels[0], "tab:blue"), (b, labels[1], "tab:green"))):
        ax.bar(x + (i - 0.5) * 0.4, vals, 0.4, color=col, label=lab)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(x, names, rotation=30, ha="right", fontsize=7)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, path)
