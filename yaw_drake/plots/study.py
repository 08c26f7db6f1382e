"""Plots of the yaw-damper study."""
import numpy as np

from .common import plt
from .common import save as _save


def on_off(runs, maneuver, path, title, fits=None):
    """Time histories with the damper off and on; ``fits`` (``{"off"|"on": TransientFit}``)
    draws each fitted transient over its window on the yaw rate, with its zeta."""
    chans = [("pedal_force_N", "pedal force (N)"), ("rudder_deg", "rudder (deg)"),
             ("yaw_rate_radps", "yaw rate (rad/s)"), ("ay_mps2", "ay at c.g. (m/s^2)")]
    fig, axes = plt.subplots(len(chans), 1, figsize=(8, 9), sharex=True)
    for yd, style in (("off", "-"), ("on", "--")):
        r = runs[yd][maneuver]
        for ax, (ch, label) in zip(axes, chans):
            line, = ax.plot(r.t, r[ch], style, lw=1.1, label=f"yaw damper {yd}")
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3)
            fit = (fits or {}).get(yd)
            if ch == "yaw_rate_radps" and fit is not None:
                tw = np.linspace(*fit.window_s, 200)
                ax.plot(tw, fit.curve(tw), ":", color="k", lw=1.0)
                ax.text(0.99, 0.93 if yd == "off" else 0.80,
                        f"damper {yd}: fit (dotted) {fit.window_s[0]:.1f}-{fit.window_s[1]:.1f} "
                        f"s, zeta {fit.zeta:.3f}", transform=ax.transAxes, ha="right",
                        va="top", fontsize=7, color=line.get_color())
    axes[0].legend(fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time (s)")
    return _save(fig, path)


def root_locus(rows, path, case):
    fig, ax = plt.subplots(figsize=(6, 5))
    re = [r["eigenvalue"][0] for r in rows]
    im = [r["eigenvalue"][1] for r in rows]
    ax.plot(re, im, "o-")
    for r, x, y in zip(rows, re, im):
        ax.annotate(f"x{r['gain_factor']:g} (zeta {r['zeta']:.2f})", (x, y), fontsize=7,
                    xytext=(4, 4), textcoords="offset points")
    for z in (0.1, 0.3, 0.5):
        ang = np.arccos(z)
        ax.plot([0, -3 * np.cos(ang)], [0, 3 * np.sin(ang)], "k:", lw=0.6)
        ax.annotate(f"zeta {z}", (-2.5 * np.cos(ang), 2.5 * np.sin(ang)), fontsize=7)
    ax.set_xlabel("real (1/s)")
    ax.set_ylabel("imag (rad/s)")
    ax.set_title(f"{case}: Dutch roll of the linearized closed loop vs yaw-damper gain")
    ax.grid(alpha=0.3)
    return _save(fig, path)
