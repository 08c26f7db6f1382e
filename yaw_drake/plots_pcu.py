"""Plots of the PCU actuator family on the standalone rig (``pcu_bench.py``).

    python -m yaw_drake.plots_pcu OUT_DIR

* ``pcu_force_vs_rudder.png``: PCU force over a full rudder sweep against a
  take-off hinge moment (the thesis' Fig. 4.36), lumped vs three units;
* ``pcu_steps.png``: small and large command steps, rudder and chamber pressures;
* ``pcu_failures.png``: a 5 deg step with one system lost / one valve jammed;
* ``pcu_integrators.png``: derivative evaluations per integrator (optional).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .plots_friction import _save  # noqa: E402  (shared PNG writer)
from .pcu_bench import RAD_PER_M, SCENARIOS, Rig, integrator_table, simulate  # noqa: E402
from .systems.pcu import HydraulicPcu, PcuUnit, ThreeHydraulicPcus  # noqa: E402
from .units import DEG, PSI  # noqa: E402

TAKEOFF_HINGE_N_M_PER_RAD = 3000.0   # assumed take-off hinge stiffness (brief: a few kN*m/rad)


def _run(actuator, prof, t_end, k_hinge=TAKEOFF_HINGE_N_M_PER_RAD):
    return simulate(actuator, Rig(hinge_stiffness_N_m_per_rad=k_hinge), prof, t_end, fused=True,
                    log_period=2e-3, max_step=0.02)


def plot_force_vs_rudder(out_dir):
    prof = dict(kind="sweep", amplitude_m=28.0 * DEG / RAD_PER_M, period_s=8.0)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, act, style in [("lumped x3 (HydraulicPcu)", HydraulicPcu(), "-"),
                              ("three units", ThreeHydraulicPcus(), "--")]:
        r = _run(act, prof, 8.0)
        ax.plot(r["rudder_deg"][0], r["piston_force"][0] / 1e3, style, label=label)
    stall = 3 * HydraulicPcu().hydraulics.stall_force_N() / 1e3
    ax.axhline(stall, color="grey", lw=0.8, ls=":")
    ax.axhline(-stall, color="grey", lw=0.8, ls=":", label=f"stall +-{stall:.1f} kN")
    ax.set_xlabel("rudder (deg)")
    ax.set_ylabel("PCU force on the piston (kN)")
    ax.set_title(f"Full rudder sweep, take-off hinge {TAKEOFF_HINGE_N_M_PER_RAD:g} N*m/rad (cf. Fig. 4.36)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return _save(fig, out_dir, "pcu_force_vs_rudder.png")


def plot_steps(out_dir):
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for col, deg in enumerate([1.5, 20.0]):
        r = _run(HydraulicPcu(), dict(kind="step", amplitude_m=deg * DEG / RAD_PER_M), 0.8)
        axes[0, col].plot(r["t"], r["rudder_deg"][0], label="rudder")
        axes[0, col].plot(r["t"], r["command"][0] * RAD_PER_M / DEG, ":", label="command")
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


def plot_failures(out_dir):
    h = HydraulicPcu().hydraulics
    cases = [("healthy", []), ("unit 1 system lost", [PcuUnit(system_lost=True)]),
             ("unit 1 valve jammed centred", [PcuUnit(valve_jammed_at_m=0.0)]),
             ("unit 1 valve jammed 80 % open", [PcuUnit(valve_jammed_at_m=0.8 * h.valve_travel_m)])]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for label, first in cases:
        units = first + [PcuUnit() for _ in range(3 - len(first))]
        r = _run(ThreeHydraulicPcus(units=units), dict(kind="step", amplitude_m=5 * DEG / RAD_PER_M), 0.8)
        a1.plot(r["t"], r["rudder_deg"][0], label=label)
        a2.plot(r["t"], r["input_reaction"][0], label=label)
    a1.set_ylabel("rudder (deg)")
    a2.set_ylabel("input reaction (N)")
    a2.set_xlabel("t (s)")
    a1.legend()
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    return _save(fig, out_dir, "pcu_failures.png")


def plot_integrators(out_dir, rows=None):
    rows = rows or integrator_table(HydraulicPcu(), {"sweep_28deg": SCENARIOS["sweep_28deg"]})
    labels = [f"{r['scheme']}\n{'fix ' + str(r['fixed_step_s']) if r['fixed_step_s'] else r['accuracy']}"
              f"{'' if r['fused'] else ' py'}{' Pa' if r['pressure_states'] == 'Pa' else ''}" for r in rows]
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.bar(np.arange(len(rows)), [r["derivative_evals"] for r in rows])
    ax.set_xticks(np.arange(len(rows)), labels, fontsize=7)
    ax.set_yscale("log")
    ax.set_ylabel("derivative evaluations")
    ax.set_title("PCU rig, 4 s rudder sweep")
    return _save(fig, out_dir, "pcu_integrators.png")


def plot_all(out_dir, integrators=False):
    paths = [plot_force_vs_rudder(out_dir), plot_steps(out_dir), plot_failures(out_dir)]
    if integrators:
        paths.append(plot_integrators(out_dir))
    return paths


if __name__ == "__main__":
    for p in plot_all(sys.argv[1] if len(sys.argv) > 1 else "out/pcu", integrators=True):
        print(p)
