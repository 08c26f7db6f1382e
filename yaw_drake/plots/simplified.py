"""The simplified plant (App. E) beside the full linkage: each curve overlaid, and the
difference below it (simplified minus full, at the full run's times)."""
import numpy as np

from ..units import INCH
from .common import plt
from .common import save as _save

# (title, x signal, x scale, x label, y signal, y label)
CURVES = {
    "kinematics": ("Kinematics (frictionless 60 s sweep)", "pedal_pos_m", 1 / INCH,
                   "pedal (in)", "rudder_deg", "rudder (deg)"),
    "static_sweep": ("Static sweep with the Fig. 4.11 friction", "pedal_pos_m", 1 / INCH,
                     "pedal (in)", "pedal_force_N", "pedal force (N)"),
    "release": ("Pedal release", "t", 1.0, "time (s)", "rudder_deg", "rudder (deg)"),
    "ch5": ("Chapter 5 kick, with the nonlinearities", "t", 1.0, "time (s)", "rudder_deg",
            "rudder (deg)"),
}


def _series(res, name):
    return np.asarray(res.t if name == "t" else res[name])


def side_by_side(pairs, path, title="Simplified (App. E) vs full model"):
    """``pairs``: list of (curve key of ``CURVES``, label, full Result, simplified Result).
    One column per pair: the two curves above, the difference below."""
    fig, axes = plt.subplots(2, len(pairs), figsize=(4.2 * len(pairs), 6.5), squeeze=False,
                             gridspec_kw={"height_ratios": [2, 1]})
    for j, (key, label, full, simp) in enumerate(pairs):
        name, xs, xk, xl, ys, yl = CURVES[key]
        top, bottom = axes[0, j], axes[1, j]
        xf = _series(full, xs) * xk
        top.plot(xf, _series(full, ys), lw=1.2, label="full linkage")
        top.plot(_series(simp, xs) * xk, _series(simp, ys), "--", lw=1.0, label="two-mass")
        top.set_title(f"{name}: {label}" if label else name, fontsize=9)
        top.set_ylabel(yl)
        top.grid(alpha=0.3)
        top.legend(fontsize=7)
        diff = np.interp(full.t, simp.t, _series(simp, ys)) - _series(full, ys)
        bottom.plot(xf, diff, lw=0.8, color="C3")
        bottom.set_xlabel(xl)
        bottom.set_ylabel(f"difference ({yl.split('(')[-1]}", fontsize=8)
        bottom.grid(alpha=0.3)
    fig.suptitle(title)
    return _save(fig, path)
