"""Plots of the aircraft-side systems: turbulence PSD, yaw-damper root locus, rudder-step responses.

Each writer takes the data it draws (``studies.yaw_damper.aircraft_plots`` computes it) and
writes one PNG into ``out_dir``: turbulence_psd.png, yaw_damper_locus.png, rudder_step_<case>.png.
"""
from __future__ import annotations

import os

import numpy as np

from ..systems.aircraft import flight_case
from ..systems.turbulence import VonKarmanLateral, filter_psd, von_karman_lateral_psd
from .common import plt, savefig


def plot_turbulence_psd(out_dir, case="yaw_kick"):
    v = flight_case(case).condition.true_airspeed_m_per_s
    w = np.logspace(-3, 2.5, 400)
    fig, ax = plt.subplots(figsize=(6, 4))
    p = VonKarmanLateral()
    ax.loglog(w, von_karman_lateral_psd(w, 1.0, p.scale_m, v), "k", label="Von Karman (exact)")
    for order in (5, 3):
        ax.loglog(w, filter_psd(VonKarmanLateral(filter_order=order), v, w), "--",
                  label=f"shaping filter order {order}")
    ax.set_xlabel("omega (rad/s)")
    ax.set_ylabel("PSD (m^2/s^2 per rad/s), sigma = 1 m/s")
    ax.set_title(f"Lateral gust, L = 2500 ft, V = {v:.1f} m/s")
    ax.legend()
    path = os.path.join(out_dir, "turbulence_psd.png")
    savefig(fig, path, dpi=120, bbox_inches="tight")
    return path


def plot_yaw_damper_locus(out_dir, sweeps: dict):
    """``sweeps``: case -> ``dutch_roll.gain_sweep`` rows (gain factors 0..2, 1 among them)."""
    fig, ax = plt.subplots(figsize=(6, 5))
    for case, mk in (("cruise", "o"), ("yaw_kick", "s")):
        rows = sweeps[case]
        ev = np.concatenate([r["eigenvalues"] for r in rows])
        ax.plot(ev.real, ev.imag, mk, ms=2, label=f"{case} (gain x 0..2)")
        z1 = [r for r in rows if abs(r["factor"] - 1) < 1e-9][0]
        ax.annotate(f"design: zeta {z1['zeta']:.2f}, wn {z1['wn']:.2f}",
                    (-3.9, 3.3 if case == "cruise" else 3.0))
    ax.set_xlim(-4, 0.5)
    ax.set_ylim(-0.2, 3.5)
    ax.set_xlabel("Re (1/s)")
    ax.set_ylabel("Im (rad/s)")
    ax.set_title("Yaw damper loop, ideal rudder actuator")
    ax.grid(True)
    ax.legend()
    path = os.path.join(out_dir, "yaw_damper_locus.png")
    savefig(fig, path, dpi=120, bbox_inches="tight")
    return path


def plot_rudder_step(out_dir, case, off, on):
    """``off`` = (t, y), ``on`` = (t, y, yd command) of ``dutch_roll.simulate_rudder_step``
    after a 0.5 deg rudder step, yaw damper off and on."""
    t, y0 = off
    t1, y1, yd = on
    fig, axs = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    axs[0].plot(t, np.degrees(y0[4]), label="YD off")
    axs[0].plot(t1, np.degrees(y1[4]), label="YD on")
    axs[0].set_ylabel("yaw rate (deg/s)")
    axs[1].plot(t, y0[5] / 9.80665, label="ay c.g., YD off")
    axs[1].plot(t1, y1[5] / 9.80665, label="ay c.g., YD on")
    axs[1].set_ylabel("lateral acceleration (g)")
    axs[2].plot(t1, yd * 1000)
    axs[2].set_ylabel("YD command (mm)")
    axs[2].set_xlabel("t (s)")
    for a in axs[:2]:
        a.legend()
    axs[0].set_title(f"0.5 deg rudder step, {case}")
    path = os.path.join(out_dir, f"rudder_step_{case}.png")
    savefig(fig, path, dpi=120, bbox_inches="tight")
    return path
