"""Run a scenario: build, integrate with the scenario's error-controlled integrator, collect signals."""
import dataclasses as dc
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from .engine.blocks import set_fused_default_state
from .build import Model, build
from .config import Scenario
from .errors import RunError
from .engine.stepping import Stepper
from .linkage import JointIndex, apply_inertia_overrides
from .systems.turbulence import seed_turbulence
from .units import DEG


@dc.dataclass
class Result:
    t: np.ndarray                 # s, integrator step times (strictly increasing)
    signals: dict                 # name -> array (len(t),) or (len(t), k), SI
    steps: int
    derivative_evals: int
    wall_s: float
    scenario: Scenario
    statistics: dict = dc.field(default_factory=dict)   # integrator statistics (yaw_drake.engine.stepping)
    build_s: float = 0.0          # s wall, building the diagram (numba compile on a cold cache)

    def __getitem__(self, name):
        return self.signals[name]

    def resample(self, dt: float) -> "Result":
        """The same signals linearly interpolated on a uniform grid of step dt (s)."""
        t = np.arange(self.t[0], self.t[-1] + 0.5 * dt, dt)
        sig = {}
        for k, v in self.signals.items():
            v = np.asarray(v)
            sig[k] = (np.interp(t, self.t, v) if v.ndim == 1 else
                      np.stack([np.interp(t, self.t, v[:, i]) for i in range(v.shape[1])], 1))
        return dc.replace(self, t=t, signals=sig)


def make_simulator(model: Model):
    sim = Simulator(model.diagram)
    ApplySimulatorConfig(model.scenario.simulation.integrator, sim)
    ctx = sim.get_mutable_context()
    set_fused_default_state(model.diagram, ctx)
    seed_turbulence(model.diagram, ctx)
    if model.plant_in_diagram:
        apply_inertia_overrides(model.plant, model.plant.GetMyMutableContextFromRoot(ctx),
                                model.geometry)
    return sim


def run(sc: Scenario, fused: bool = None, duration_s: float = None, progress: bool = False) \
        -> Result:
    if duration_s is not None:       # the smooth gust is computed over the run's duration
        sc = dc.replace(sc, simulation=dc.replace(sc.simulation, duration_s=float(duration_s)))
    wall_build = time.perf_counter()
    model = build(sc, fused=fused)
    sim = make_simulator(model)
    wall_build = time.perf_counter() - wall_build
    t_end = sc.simulation.duration_s
    wall0 = time.perf_counter()
    ctx = sim.get_mutable_context()
    stepper = Stepper(sim, sc.simulation.integrator, sc.simulation.jacobian_refresh)
    try:
        sim.Initialize()
        stepper.advance_to(t_end, progress)
    except RuntimeError as e:
        raise RunError(_failure_message(model, ctx, e)) from None
    wall = time.perf_counter() - wall0
    res = collect(model, ctx, stepper.steps, stepper.evals, wall)
    res.statistics = stepper.statistics()
    res.build_s = wall_build
    return res


def _failure_message(model, ctx, err):
    x = model.linkage_state(ctx)
    ji = model.joint_index
    state = ", ".join(f"{j}={x[ji.q[j]]:.4g}" for j in ji.q)
    first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
    bad = [j for j in ji.q if not np.isfinite(x[ji.q[j]]) or not np.isfinite(x[ji.nq + ji.v[j]])]
    nan = f"; non-finite: {', '.join(bad)}" if bad else ""
    return (f"integrator gave up at t = {ctx.get_time():.6g} s ({first}); "
            f"linkage state: {state}{nan}")


def collect(model: Model, root_context, steps=0, evals=0, wall=0.0) -> Result:
    logs = {k: lg.FindLog(root_context) for k, lg in model.loggers.items()}
    t = logs["linkage_state"].sample_times()
    keep = np.concatenate([[True], np.diff(t) > 0])    # drop repeated sample times
    t = t[keep]
    ji, g = model.joint_index, model.geometry
    x = logs["linkage_state"].data()[:, keep]
    sig = {}
    for j in ji.q:
        sig[f"q:{j}"] = x[ji.q[j]]
        sig[f"v:{j}"] = x[ji.nq + ji.v[j]]
    if isinstance(ji, JointIndex):
        sig["pedal_pos_m"] = g.pedal_arm_m * sig["q:pedal_pivot"]
        sig["rudder_deg"] = sig["q:rudder_hinge"] / DEG
        sig["rudder_rate_degps"] = sig["v:rudder_hinge"] / DEG
        sig["pcu_xa_m"] = sig["q:pcu_piston_slide"]
        sig["pcu_command_m"] = g.input_link_arm_m * sig["q:pcu_input_link_pivot"]
    if "aircraft" in logs:
        y = logs.pop("aircraft").data()[:, keep]
        for i, name in enumerate(("beta_rad", "phi_rad", "roll_rate_radps", "psi_rad",
                                  "yaw_rate_radps", "ay_mps2", "ay_sensor_mps2")):
            sig[name] = y[i]
    for k, log in logs.items():
        if k == "linkage_state":
            continue
        d = log.data()[:, keep]
        sig[k] = d[0] if d.shape[0] == 1 else d.T
    if not isinstance(ji, JointIndex):     # the simplified plant (systems.two_mass.TwoMassIndex)
        sig.update(ji.signals(sig))
    return Result(t, sig, steps, evals, wall, model.scenario)
