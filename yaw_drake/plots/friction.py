"""Plots of the friction and clearance rigs (``yaw_drake.studies.rigs``): PNGs into a directory."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .common import plt, save


def _save(fig, out_dir, name):
    return str(save(fig, Path(out_dir) / name))


def plot_stick_slip(res, out_dir, name="stick_slip.png",
                    title="Stick-slip (sec. 4.4.2, Fig. 4.33)"):
    """Velocity, spring force and friction force against time."""
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax[0].plot(res["t"], res["v"] * 1e3)
    ax[0].set_ylabel("mass velocity (mm/s)")
    ax[0].set_title(f"{title}: {res['cycles']} slips, {res['steps']} steps")
    ax[1].plot(res["t"], res["spring"], label="spring force")
    ax[1].plot(res["t"], -res["friction"], label="friction (along v)")
    ax[1].set_ylabel("force (N)")
    ax[1].set_xlabel("time (s)")
    ax[1].legend()
    return _save(fig, out_dir, name)


def plot_hysteresis(res, out_dir, name="presliding_hysteresis.png"):
    """Friction force vs displacement (sec. 4.4.2, Fig. 4.32)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(res["x"] * 1e6, -res["friction"])
    ax.set_xlabel("displacement (um)")
    ax.set_ylabel("friction force (N)")
    ax.set_title("Pre-sliding hysteresis: force to 1.4 N and released")
    return _save(fig, out_dir, name)


def plot_backlash(res, out_dir, name="backlash_loop.png"):
    """Output vs input angle of the three-rod rig (sec. 4.4.1, Fig. 4.30)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(res["theta_in"], res["theta_out"])
    ax.set_xlabel("input angle (deg)")
    ax.set_ylabel("output angle (deg)")
    ax.set_title(f"Backlash loop: dead angle {res['dead_angle_deg']:.3f} deg "
                 f"(geometric {res['geometric_dead_angle_deg']:.3f})")
    ax.grid(True)
    return _save(fig, out_dir, name)


def plot_main_effects(fact, out_dir, name="table_5_2_main_effects.png"):
    """Main effects of the 2^3 factorial, normalized by the largest, beside the thesis'."""
    names = list(fact["effects"])
    ours = np.array([fact["effects"][n] for n in names])
    theirs = np.array([fact["thesis_effects"][n] for n in names])
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.bar(x - 0.2, ours / np.max(np.abs(ours)), 0.4, label="yaw-drake")
    ax.bar(x + 0.2, theirs / np.max(np.abs(theirs)), 0.4, label="thesis Table 5.2")
    ax.set_xticks(x, names)
    ax.set_ylabel("main effect on max KE (normalized)")
    ax.axhline(0, color="k", lw=0.5)
    ax.legend()
    return _save(fig, out_dir, name)
