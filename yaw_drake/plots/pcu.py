"""Plots of the PCU actuator family on the standalone rig (``studies.pcu_bench``).

Each writer takes the rig runs it draws (``studies.pcu_bench.write_plots`` makes them):

* ``pcu_force_vs_rudder.png``: PCU force over a full rudder sweep against a take-off hinge
  moment (the thesis' Fig. 4.36), lumped vs three units;
* ``pcu_steps.png``: small and large command steps, rudder and chamber pressures;
* ``pcu_failures.png``: a 5 deg step with one system lost / one valve jammed;
* ``pcu_integrators.png``: derivative evaluations per integrator.
"""
import numpy as np

from ..units import DEG, PSI
from .common import plt
from .friction import _save

def plot_force_vs_rudder(out_dir, runs, stall_kN, hinge_N_m_per_rad):
    """``runs``: [(label, rig result, line style)]; ``stall_kN``: the three units' stall force."""
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, r, style in runs:
        ax.plot(r["rudder_deg"][0], r["piston_force"][0] / 1e3, style, label=label)
    ax.axhline(stall_kN, color="grey", lw=0.8, ls=":")
    ax.axhline(-stall_kN, color="grey", lw=0.8, ls=":", label=f"stall +-{stall_kN:.1f} kN")
    ax.set_xlabel("rudder (deg)")
    ax.set_ylabel("PCU force on the piston (kN)")
    ax.set_title(f"Full rudder sweep, take-off hinge {hinge_N_m_per_rad:g} N*m/rad (cf. Fig. 4.36)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return _save(fig, out_dir, "pcu_force_vs_rudder.png")


def plot_steps(out_dir, runs, rad_per_m):
    """``runs``: [(step deg, rig result)], two of them (small and large)."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for col, (deg, r) in enumerate(runs):
        axes[0, col].plot(r["t"], r["rudder_deg"][0], label="rudder")
        axes[0, col].plot(r["t"], r["command"][0] * rad_per_m / DEG, ":", label="command")
        axes[0, col].set_title(f"{deg:g} deg step")
        axes[0, col].set_ylabel("deg")
        axes[0, col].legend()
        axes[1, col].plot(r["t"], r["pressures"][0] / PSI, label="p_A")
        axes[1, col].plot(r["t"], r["pressures"][1] / PSI, label="p_B")
        axes[1, col].set_ylabel("psi")
        axes[1, col].set_xlabel("t (s)")
        axes[1, col].legend()
    for a in axes.flat:
        a.grid(True, alpha=0.3)
    return _save(fig, out_dir, "pcu_steps.png")


def plot_failures(out_dir, runs):
    """``runs``: [(label, rig result)] of the 5 deg step, healthy and failed units."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for label, r in runs:
        a1.plot(r["t"], r["rudder_deg"][0], label=label)
        a2.plot(r["t"], r["input_reaction"][0], label=label)
    a1.set_ylabel("rudder (deg)")
    a2.set_ylabel("input reaction (N)")
    a2.set_xlabel("t (s)")
    a1.legend()
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    return _save(fig, out_dir, "pcu_failures.png")


def plot_integrators(out_dir, rows):
    """``rows``: ``studies.pcu_bench.integrator_table`` rows."""
    labels = [f"{r['scheme']}\n"
              f"{'fix ' + str(r['fixed_step_s']) if r['fixed_step_s'] else r['accuracy']}"
              f"{'' if r['fused'] else ' py'}{' Pa' if r['pressure_states'] == 'Pa' else ''}"
              for r in rows]
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.bar(np.arange(len(rows)), [r["derivative_evals"] for r in rows])
    ax.set_xticks(np.arange(len(rows)), labels, fontsize=7)
    ax.set_yscale("log")
    ax.set_ylabel("derivative evaluations")
    ax.set_title("PCU rig, 4 s rudder sweep")
    return _save(fig, out_dir, "pcu_integrators.png")
