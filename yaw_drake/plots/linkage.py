"""Plots of linkage runs, written as PNG files."""
import numpy as np

from ..units import INCH
from .common import plt
from .common import save as _save


def static_sweep(res, figures: dict, path):
    """Pedal force vs pedal position, with the fitted gradients and the breakout."""
    fig, ax = plt.subplots(figsize=(7, 5))
    x = res["pedal_pos_m"] / INCH
    ax.plot(x, res["pedal_force_N"], lw=1.2, label="model, 60 s sweep")
    xs = np.linspace(0, 3.3, 10)
    ax.plot(xs, figures["breakout_force_N"] + figures["push_gradient_N_per_m"] * xs * INCH, "k--",
            lw=0.8, label="push fit (breakout + gradient)")
    ax.plot(-xs, -figures["breakout_force_N"] - figures["pull_gradient_N_per_m"] * xs * INCH,
            "k:", lw=0.8, label="pull fit")
    if figures.get("friction_at_pedal_N", 0) > 0:
        ax.fill_between(x, res["pedal_force_N"] - figures["friction_at_pedal_N"],
                        res["pedal_force_N"] + figures["friction_at_pedal_N"], alpha=0.15,
                        label=f"friction band +-{figures['friction_at_pedal_N']:.1f} N")
    ax.set_xlabel("pedal displacement at 16 in (in)")
    ax.set_ylabel("pedal force (N)")
    ax.set_title("Static control sweep (thesis Fig. 4.38/4.39)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def kinematics(res, figures: dict, target_deg_per_in: float, path):
    fig, ax = plt.subplots(figsize=(7, 5))
    x = res["pedal_pos_m"] / INCH
    ax.plot(x, res["rudder_deg"], lw=1.2, label="model")
    xs = np.array([x.min(), x.max()])
    ax.plot(xs, target_deg_per_in * xs, "k--", lw=0.8, label=f"test {target_deg_per_in} deg/in")
    ax.set_xlabel("pedal displacement (in)")
    ax.set_ylabel("rudder (deg)")
    ax.set_title(f"Control kinematics: {figures['gradient_deg_per_in']:.3f} deg/in near neutral, "
                 f"{figures['full_travel_gradient_deg_per_in']:.3f} over the travel")
    ax.grid(alpha=0.3)
    ax.legend()
    return _save(fig, path)


def time_histories(res, channels, path, title=""):
    fig, axes = plt.subplots(len(channels), 1, figsize=(8, 2.2 * len(channels)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, ch in zip(axes, channels):
        v = np.asarray(res[ch])
        ax.plot(res.t, v, lw=1.0)
        ax.set_ylabel(ch, fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    if title:
        axes[0].set_title(title)
    return _save(fig, path)


def pcu_force_vs_rudder(res, path):
    """Thesis Fig. 4.36: PCU (three units) force over a full rudder sweep at take-off."""
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(res["rudder_deg"], res["piston_force_N"] / 1000.0, lw=1.1)
    ax.set_xlabel("rudder (deg)")
    ax.set_ylabel("PCU force, three units (kN)")
    ax.set_title("PCU force for a rudder sweep at take-off (thesis Fig. 4.36)")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def pedal_release(results: dict, release_time_s: float, path):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, res in results.items():
        ax.plot(res.t - release_time_s, res["rudder_deg"], lw=1.2, label=label)
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlim(-0.2, 1.0)
    ax.set_xlabel("time after release (s)")
    ax.set_ylabel("rudder (deg)")
    ax.set_title("Pedal release (thesis 4.4.6): test settles in 0.30 s / 0.35 s, no overshoot")
    ax.grid(alpha=0.3)
    ax.legend()
    return _save(fig, path)
