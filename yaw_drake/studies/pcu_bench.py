"""Standalone PCU rig: an actuator Block driving a 1-DOF piston + rudder mass.

Used to measure the actuator family apart from the linkage: stall load,
no-load rate, a step response, the full rudder sweep against a take-off hinge
moment (thesis Fig. 4.36), and the cost of the stiff pressure states for
error-controlled explicit and implicit integrators, readable vs fused.

    python -m yaw_drake.studies.pcu_bench [--json] [--quick] [--plots DIR]

Measured (defaults, HydraulicPcu x3, valve friction on the spool, drake 1.51):

* stall load 38.6 kN (closed form 3 A (ps - pr) = 38.7 kN; ~4.0 kN*m at the horn);
  no-load rate 0.0837 m/s = 46 deg/s (closed form with the dampings 0.0843 m/s);
  1.5 deg step against 3 kN*m/rad: no overshoot, 10-90 % rise 0.106 s, 5 % settle
  0.17 s, steady error 0.044 deg (overlap dead band under the hinge load).
* Linearization: oil-column mode -45 +- 388j 1/s at null, -80 +- 409j and -66 at
  full rate: not stiff while the relief/anti-cavitation valves are shut.
* 4 s full sweep, error-controlled 1e-3, fused: RK3 968 steps / 3426 derivative
  evaluations / 0.065 s, 8e-4 deg; implicit Euler 430 / 6045 / 0.11 s, 0.027 deg;
  Radau3 459 / 7525 / 0.14 s, 1e-3 deg. Pressure states in Pa instead of p / p_supply:
  RK3 46252 steps (48x); implicit Euler 361k steps on a 1 s step (2500x, 69 s).
  Python (readable) blocks: same steps, ~10x the wall time.
* Jammed-centred valve (relief valves working): RK3 2040 steps / 6753 evaluations,
  Radau3 138 / 2822, implicit Euler 149 / 2206: the only case where implicit wins.
Default picked: RK3 error-controlled (accuracy 1e-3) with scaled pressure states;
Radau3 error-controlled for valve-jam runs. Implicit Jacobians are finite
differences (Drake 1.51's Python API does not expose the scheme): with the
fused system a derivative evaluation costs ~10-20 us, so they are cheap.
"""
from __future__ import annotations

import argparse
import dataclasses as dc
import json
import sys
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from ..engine import mathfn as m
from ..engine.blocks import Block, Wiring, set_fused_default_state
from ..plots import pcu as pp
from ..systems.pcu import (Actuator, HydraulicPcu, HydraulicPcuBlock, make_actuator_block, PcuUnit,
                           ThreeHydraulicPcus)
from ..units import DEG, INCH

RAD_PER_M = 13.94451 * DEG / INCH   # App. E ratio3: rudder rotation per piston displacement
                                    # (deg/in)


@dc.dataclass
class Rig:
    """1-DOF rudder + piston referred to the piston (brief: assumed values)."""
    horn_radius_m: float = 1.0 / RAD_PER_M        # 0.104 m, from App. E ratio3 13.94 deg/in
    rudder_inertia_kg_m2: float = 4.0             # assumed
    piston_mass_kg: float = 4.5                   # assumed: piston + rod
    hinge_stiffness_N_m_per_rad: float = 0.0      # take-off case: a few kN*m/rad (assumed)
    hinge_damping_N_m_s_per_rad: float = 0.0

    def mass_kg(self):
        return self.rudder_inertia_kg_m2 / self.horn_radius_m ** 2 + self.piston_mass_kg


class RudderMass(Block):
    """Piston + rudder mass. Input ``piston_force`` (1, N);
    output ``piston`` [x_a, v_a], ``rudder_deg``."""

    def __init__(self, rig: Rig):
        super().__init__(inputs={"piston_force": 1},
                         outputs={"piston": (2, False), "rudder_deg": (1, False)},
                         num_states=2, state_names=["x_a", "v_a"])
        self.rig = rig

    def derivatives(self, t, x, u):
        r = self.rig
        k = r.hinge_stiffness_N_m_per_rad / r.horn_radius_m ** 2
        c = r.hinge_damping_N_m_s_per_rad / r.horn_radius_m ** 2
        f = u["piston_force"][0] - k * x[0] - c * x[1]
        return m.vector(x[1], f / r.mass_kg())

    def output(self, name, t, x, u):
        if name == "piston":
            return m.vector(x[0], x[1])
        return m.vector(x[0] / self.rig.horn_radius_m / DEG)


class CommandProfile(Block):
    """Command [x, xdot] (m, m/s): smooth step of ``amplitude_m`` over ``rise_s`` from t0, or a
    triangle sweep of ``amplitude_m`` and ``period_s`` (``kind`` = "step" or "sweep")."""

    def __init__(self, kind="step", amplitude_m=0.005, t0=0.05, rise_s=0.005, period_s=8.0):
        super().__init__(inputs={}, outputs={"command": (2, False)})
        self.kind, self.amp, self.t0, self.rise, self.period = (kind, amplitude_m, t0, rise_s,
                                                                period_s)

    def output(self, name, t, x, u):
        if self.kind == "step":
            a = m.clamp((t - self.t0) / self.rise, 0.0, 1.0)
            return m.vector(self.amp * a * a * (3.0 - 2.0 * a),
                            self.amp * 6.0 * a * (1.0 - a) / self.rise)
        # triangle 0 -> +A -> -A -> 0 over one period, made with clamps (continuous)
        q = self.period / 4.0
        rate = self.amp / q
        x_c = rate * (m.clamp(t, 0.0, q) - m.clamp(t - q, 0.0, 2 * q) + m.clamp(t - 3 * q, 0.0, q))
        v_c = rate * m.where(t < q, 1.0, m.where(t < 3 * q, -1.0, m.where(t < 4 * q, 1.0, 0.0)))
        return m.vector(x_c, v_c)


def rig_wiring(actuator: Actuator, rig: Rig, profile: dict, pressure_scale_Pa=None) -> Wiring:
    """The rig as a Wiring; ``profile`` holds CommandProfile keyword arguments."""
    w = Wiring()
    w.add("cmd", CommandProfile(**profile))
    if pressure_scale_Pa is not None:        # measurement only: unscaled pressure states
        w.add("pcu", HydraulicPcuBlock(actuator, pressure_scale_Pa))
    else:
        w.add("pcu", make_actuator_block(actuator))
    w.add("rudder", RudderMass(rig))
    w.connect("cmd.command", "pcu.command")
    w.connect("rudder.piston", "pcu.piston")
    w.connect("pcu.piston_force", "rudder.piston_force")
    for name, src in [("piston", "rudder.piston"), ("rudder_deg", "rudder.rudder_deg"),
                      ("piston_force", "pcu.piston_force"), ("pressures", "pcu.pressures"),
                      ("input_reaction", "pcu.input_reaction"), ("command", "cmd.command")]:
        w.export_output(name, src)
    return w


def simulate(actuator: Actuator, rig: Rig, profile: dict, t_end: float,
             scheme="runge_kutta3", accuracy=1e-3, fused=False, max_step=0.01, fixed_step=None,
             log_period=1e-3, pressure_scale_Pa=None):
    """Run the rig; returns a dict of logged signals and integrator figures."""
    w = rig_wiring(actuator, rig, profile, pressure_scale_Pa)
    b = DiagramBuilder()
    if fused:
        _, outs, _ = w.build_fused(b, name="pcu_rig")
    else:
        _, outs = w.build_readable(b)
    logs = {n: LogVectorOutput(p, b, publish_period=log_period) for n, p in outs.items()}
    diagram = b.Build()
    sim = Simulator(diagram)
    cfg = SimulatorConfig(integration_scheme=scheme, accuracy=accuracy,
                          max_step_size=fixed_step or max_step,
                          use_error_control=fixed_step is None)
    ApplySimulatorConfig(cfg, sim)
    ctx = sim.get_mutable_context()
    if fused:
        set_fused_default_state(diagram, ctx)
    sim.Initialize()
    t0 = time.perf_counter()
    sim.AdvanceTo(t_end)
    wall = time.perf_counter() - t0
    integ = sim.get_integrator()
    res = {n: lg.FindLog(ctx).data() for n, lg in logs.items()}
    res["t"] = logs["piston"].FindLog(ctx).sample_times()
    res.update(wall_s=wall, steps=integ.get_num_steps_taken(),
               derivative_evals=integ.get_num_derivative_evaluations(),
               step_shrinkages=integ.get_num_step_shrinkages_from_error_control())
    return res


def stall_load_N(actuator: Actuator, hold_s=0.3) -> float:
    """Piston force with the piston held at 0 and the command far beyond the rate stop."""
    rig = Rig(hinge_stiffness_N_m_per_rad=1e9)    # effectively held
    r = simulate(actuator, rig, dict(kind="step", amplitude_m=0.01), hold_s,
                 scheme="implicit_euler", accuracy=1e-4)
    p = r["pressures"][:, -1]
    h, n = _hydraulics(actuator)
    return float(n * h.piston_area_m2 * (p[0] - p[1]))     # hydraulic part (rate stop excluded)


def _input_damping(pcu):
    """Viscous valve friction that acts on the piston at a held command (N*s/m per PCU)."""
    f = pcu.friction
    viscous = getattr(f, "viscous_N_s_per_m", 0.0)
    return viscous * (1.0 if getattr(f, "location", "spool") == "input"
                      else pcu.hydraulics.feedback_gain ** 2)


def _hydraulics(actuator):
    if isinstance(actuator, HydraulicPcu):
        return actuator.hydraulics, actuator.count
    return actuator.hydraulics, 3


def no_load_rate(actuator: Actuator):
    """Steady piston speed (m/s) and rudder rate (deg/s) for a large command step, no hinge load."""
    r = simulate(actuator, Rig(), dict(kind="step", amplitude_m=0.04), 0.4,
                 scheme="implicit_euler", accuracy=1e-4)
    late = r["t"] > 0.25                          # past the start transient (oil-column ringing)
    v = float(np.mean(r["piston"][1][late]))
    return v, v * RAD_PER_M / DEG


def step_metrics(r, amplitude_m, t_start=0.05):
    """Overshoot (fraction), 5 % settle time from the step start (s) and rise time 10-90 % (s)."""
    t, x = r["t"], r["piston"][0]
    over = max(0.0, float(np.max(x)) / amplitude_m - 1.0)
    outside = np.nonzero(np.abs(x - amplitude_m) > 0.05 * amplitude_m)[0]
    settle = float(t[outside[-1]]) - t_start if len(outside) else 0.0
    t10 = float(t[np.argmax(x >= 0.1 * amplitude_m)])
    t90 = float(t[np.argmax(x >= 0.9 * amplitude_m)])
    return {"overshoot": over, "settle_time_s": settle, "rise_10_90_s": t90 - t10,
            "final_error_m": float(x[-1] - amplitude_m)}


SCENARIOS = {   # name: (rig hinge stiffness N*m/rad, profile, duration s)
    "step_1p5deg": (3000.0, dict(kind="step", amplitude_m=1.5 * DEG / RAD_PER_M), 1.0),
    "step_20deg": (3000.0, dict(kind="step", amplitude_m=20.0 * DEG / RAD_PER_M), 1.0),
    "sweep_28deg": (3000.0, dict(kind="sweep", amplitude_m=28.0 * DEG / RAD_PER_M, period_s=4.0),
                    4.0),
}

CASES = [  # (scheme, accuracy or None, fused, fixed step or None, pressure scale or None)
    ("runge_kutta3", 1e-3, False, None, None), ("runge_kutta3", 1e-3, True, None, None),
    ("runge_kutta3", 1e-3, True, None, 1.0),
    ("implicit_euler", 1e-3, True, None, None),   # with Pa states: 361k steps for step_20deg, 69 s
    ("radau3", 1e-3, True, None, None), ("radau3", None, True, 1e-3, None),
    ("runge_kutta2", None, True, 2e-4, None),
]


def integrator_table(actuator: Actuator, scenarios=SCENARIOS, cases=CASES):
    """Steps, derivative evaluations, wall time and rudder error vs a tight RK3 reference."""
    rows = []
    for sname, (k_hinge, prof, t_end) in scenarios.items():
        rig = Rig(hinge_stiffness_N_m_per_rad=k_hinge)
        opts = dict(log_period=0.01, max_step=0.05)      # logging must not cap the step size
        ref = simulate(actuator, rig, prof, t_end, scheme="runge_kutta3", accuracy=1e-7,
                       fused=True, log_period=0.01, max_step=1e-3)
        for scheme, acc, fused, fixed, scale in cases:
            r = simulate(actuator, rig, prof, t_end, scheme=scheme, accuracy=acc or 1e-3,
                         fused=fused, fixed_step=fixed, pressure_scale_Pa=scale, **opts)
            n = min(len(r["t"]), len(ref["t"]))
            err = float(np.max(np.abs(r["rudder_deg"][0, :n] - ref["rudder_deg"][0, :n])))
            rows.append({"scenario": sname, "scheme": scheme, "accuracy": acc,
                         "fixed_step_s": fixed, "fused": fused,
                         "pressure_states": "Pa" if scale else "p/p_supply",
                         "steps": r["steps"], "derivative_evals": r["derivative_evals"],
                         "wall_s": round(r["wall_s"], 3), "rudder_error_deg": err})
    return rows


TAKEOFF_HINGE_N_M_PER_RAD = 3000.0   # assumed take-off hinge stiffness (brief: a few kN*m/rad)


def _plot_run(actuator, prof, t_end, k_hinge=TAKEOFF_HINGE_N_M_PER_RAD):
    return simulate(actuator, Rig(hinge_stiffness_N_m_per_rad=k_hinge), prof, t_end, fused=True,
                    log_period=2e-3, max_step=0.02)


def write_plots(out_dir, integrators=False) -> list:
    """Run the rig cases of ``plots.pcu`` and write their pictures into ``out_dir``:
    a full rudder sweep at take-off (lumped vs three units), 1.5 and 20 deg steps, a 5 deg step
    with failed units, and (``integrators``) the integrator table."""
    sweep = dict(kind="sweep", amplitude_m=28.0 * DEG / RAD_PER_M, period_s=8.0)
    sweeps = [(label, _plot_run(act, sweep, 8.0), style) for label, act, style in
              [("lumped x3 (HydraulicPcu)", HydraulicPcu(), "-"),
               ("three units", ThreeHydraulicPcus(), "--")]]
    stall_kN = 3 * HydraulicPcu().hydraulics.stall_force_N() / 1e3
    paths = [pp.plot_force_vs_rudder(out_dir, sweeps, stall_kN, TAKEOFF_HINGE_N_M_PER_RAD)]
    steps = [(deg, _plot_run(HydraulicPcu(), dict(kind="step", amplitude_m=deg * DEG / RAD_PER_M),
                             0.8)) for deg in (1.5, 20.0)]
    paths.append(pp.plot_steps(out_dir, steps, RAD_PER_M))
    h = HydraulicPcu().hydraulics
    cases = [("healthy", []), ("unit 1 system lost", [PcuUnit(system_lost=True)]),
             ("unit 1 valve jammed centred", [PcuUnit(valve_jammed_at_m=0.0)]),
             ("unit 1 valve jammed 80 % open", [PcuUnit(valve_jammed_at_m=0.8 * h.valve_travel_m)])]
    failures = []
    for label, first in cases:
        units = first + [PcuUnit() for _ in range(3 - len(first))]
        failures.append((label, _plot_run(ThreeHydraulicPcus(units=units),
                                          dict(kind="step", amplitude_m=5 * DEG / RAD_PER_M), 0.8)))
    paths.append(pp.plot_failures(out_dir, failures))
    if integrators:
        paths.append(pp.plot_integrators(out_dir, integrator_table(
            HydraulicPcu(), {"sweep_28deg": SCENARIOS["sweep_28deg"]})))
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--quick", action="store_true", help="skip the integrator table")
    ap.add_argument("--plots", default=None, metavar="DIR",
                    help="also write the rig's plots to DIR")
    a = ap.parse_args(argv)
    pcu = HydraulicPcu()
    h = pcu.hydraulics
    v, rate = no_load_rate(pcu)
    out = {"stall_load_N": stall_load_N(pcu), "stall_load_closed_form_N": 3 * h.stall_force_N(),
           "no_load_rate_m_per_s": v, "no_load_rate_rudder_deg_per_s": rate,
           "no_load_rate_closed_form_m_per_s": h.no_load_rate_m_per_s(_input_damping(pcu))}
    amp = 1.5 * DEG / RAD_PER_M
    r = simulate(pcu, Rig(hinge_stiffness_N_m_per_rad=3000.0), dict(kind="step", amplitude_m=amp),
                 0.5, scheme="implicit_euler")
    out["step_1p5deg"] = step_metrics(r, amp)
    if not a.quick:
        out["integrators"] = integrator_table(pcu)
    if a.plots:
        out["plots"] = [str(p) for p in write_plots(a.plots, integrators=not a.quick)]
    if a.json:
        print(json.dumps(out))
    else:
        for k, val in out.items():
            print(k, val, file=sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
