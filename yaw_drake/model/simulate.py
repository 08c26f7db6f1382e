"""Run a scenario: build, integrate with the scenario's error-controlled integrator,
collect signals."""
import dataclasses as dc
import logging
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from ..engine.blocks import set_fused_default_state
from ..engine.compiled import CompiledVectorSystem
from ..engine.cvode import IntegrationFailed, make_integrator
from ..engine.flatten import NotFlattenable, flatten
from ..engine.ode import CompiledOde
from .build import Model, Recording, build
from .config import Scenario
from ..errors import RunError
from ..engine.stepping import Stepper
from .linkage import JointIndex, apply_inertia_overrides
from ..systems.turbulence import seed_turbulence
from ..units import DEG

log = logging.getLogger(__name__)


@dc.dataclass
class Result:
    t: np.ndarray                 # s, integrator step times (strictly increasing)
    signals: dict                 # name -> array (len(t),) or (len(t), k), SI
    steps: int
    derivative_evals: int
    wall_s: float
    scenario: Scenario
    statistics: dict = dc.field(default_factory=dict)   # integrator statistics
                                                        # (yaw_drake.engine.stepping)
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


def run(sc: Scenario, fused: bool = None, duration_s: float = None, progress: bool = False,
        replay: Recording = None, prescribe_yaw_damper: bool = True) -> Result:
    """Build and run ``sc`` on its backend (``simulation.backend``: CVODE on the flattened
    diagram, or Drake's Simulator; a diagram that cannot be flattened runs on Drake's).
    ``replay`` (a ``Recording``, see ``recording``): step 2 of the two-step replay, the linkage
    alone driven by the recorded aircraft motion and yaw-damper command. ``progress``: log the
    simulated time as the run goes (INFO; on Drake's Simulator the run advances in 20 pieces)."""
    if duration_s is not None:       # the smooth gust is computed over the run's duration
        sc = dc.replace(sc, simulation=dc.replace(sc.simulation, duration_s=float(duration_s)))
    if replay is not None and replay.t[-1] < sc.simulation.duration_s - 1e-9:
        raise RunError(f"the recording ends at {replay.t[-1]:.6g} s, before the replay's "
                       f"{sc.simulation.duration_s:.6g} s")
    wall_build = time.perf_counter()
    model = build(sc, fused=fused, replay=replay, prescribe_yaw_damper=prescribe_yaw_damper)
    sim = make_simulator(model)
    if sc.simulation.backend == "cvode":
        try:
            ode = compiled_ode(model, sim.get_context())
        except NotFlattenable as e:
            (log.info if progress else log.debug)("backend cvode: %s; running Drake's "
                                                  "Simulator", e)
        else:
            return run_cvode(model, sim.get_mutable_context(), ode, progress,
                             time.perf_counter() - wall_build)
    warm_up(model.diagram)
    wall_build = time.perf_counter() - wall_build
    t_end = sc.simulation.duration_s
    wall0, cpu0 = time.perf_counter(), time.process_time()
    ctx = sim.get_mutable_context()
    stepper = Stepper(sim, sc.simulation.integrator, sc.simulation.jacobian_refresh)
    try:
        sim.Initialize()
        stepper.advance_to(t_end, progress)
    except RuntimeError as e:
        raise RunError(failure_message(model, ctx, e)) from None
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    log.debug("Drake's %s (accuracy %g): %d steps, %d derivative evaluations, %.2f s wall "
              "(built in %.2f s)", sc.simulation.integrator.integration_scheme,
              sc.simulation.integrator.accuracy, stepper.steps, stepper.evals, wall, wall_build)
    res = collect(model, ctx, stepper.steps, stepper.evals, wall)
    res.statistics = stepper.statistics()
    res.statistics["cpu_s"] = cpu     # s of this process's CPU: what a loaded machine's wall
                                      # time hides
    res.build_s = wall_build
    return res


def warm_up(diagram):
    """Compile (or load) every compiled system's code now, not inside the timed run."""
    for s in diagram.GetSystems():
        if isinstance(s, CompiledVectorSystem):
            s.warm_up()


def compiled_ode(model: Model, root_context):
    """The model's diagram flattened and compiled (``yaw_drake.engine.ode``); raises
    ``NotFlattenable`` when it cannot be."""
    ode = CompiledOde(flatten(model.diagram), root_context)
    x0 = root_context.get_continuous_state_vector().CopyToVector()
    ode.rhs(root_context.get_time(), x0, np.zeros(len(x0)))     # compile or load now
    ode.jacobian(root_context.get_time(), x0)
    ode.evaluations = ode.jacobian_evaluations = 0
    return ode


def run_cvode(model: Model, ctx, ode, progress: bool = False, build_s: float = 0.0) -> Result:
    """Integrate the model from the state in ``ctx`` with CVODE (``simulation.cvode``) to the
    scenario's duration; the same Result as Drake's Simulator gives (every step logged, or
    every ``log_period_s``), failures as ``RunError`` with the time and the linkage state."""
    sim = model.scenario.simulation
    ig = sim.integrator
    rtol, atol = sim.cvode.tolerances(ig.accuracy)
    integ = make_integrator(ode, sim.cvode, ig.accuracy)
    t0 = ctx.get_time()
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    wall0, cpu0 = time.perf_counter(), time.process_time()
    try:
        out = integ.integrate(t0, sim.duration_s, x0, progress, sim.log_period_s)
    except IntegrationFailed as e:
        ctx.SetTime(e.t)
        ctx.SetContinuousState(e.x)
        raise RunError(failure_message(model, ctx, e)) from None
    data = ode.logged_many(out.t, out.x)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    log.debug("CVODE (%s, rtol %.3g): %d steps, %d derivative evaluations, %.2f s wall "
              "(built in %.2f s)", type(integ).__name__, rtol, out.steps, out.evaluations, wall,
              build_s)
    ctx.SetTime(float(out.t[-1]))
    ctx.SetContinuousState(out.x[-1])
    names = {lg.get_name(): k for k, lg in model.loggers.items()}
    res = collect_arrays(model, out.t, {names[n]: d for n, d in data.items() if n in names},
                         out.steps, out.evaluations, wall)
    res.statistics = {"backend": "cvode", "driver": type(integ).__name__, "rtol": rtol,
                      "atol": atol,
                      "jacobian": sim.cvode.jacobian,
                      "jacobian_evaluations": out.jacobian_evaluations,
                      "segments": out.segments, "cpu_s": cpu}
    res.build_s = build_s
    return res


def recording(res: Result) -> Recording:
    """Step 1's signals for step 2 (``build.Recording``) from a closed-loop Result."""
    if "aircraft_input" not in res.signals:
        raise RunError("the run to record has no aircraft (flight_case 'ground')")
    y = np.stack([res[n] for n in AIRCRAFT_OUTPUTS], 1)
    yd = res.signals.get("yd_cmd_m")
    return Recording(np.asarray(res.t, dtype=float), y, np.asarray(res["aircraft_input"]),
                     None if yd is None else np.asarray(yd),
                     None if yd is None else np.asarray(res["yd_cmd_rate_mps"]))


AIRCRAFT_OUTPUTS = ("beta_rad", "phi_rad", "roll_rate_radps", "psi_rad", "yaw_rate_radps",
                    "ay_mps2", "ay_sensor_mps2")


def failure_message(model, ctx, err):
    x = model.linkage_state(ctx)
    ji = model.joint_index
    state = ", ".join(f"{j}={x[ji.q[j]]:.4g}" for j in ji.q)
    first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
    bad = [j for j in ji.q if not np.isfinite(x[ji.q[j]]) or not np.isfinite(x[ji.nq + ji.v[j]])]
    nan = f"; non-finite: {', '.join(bad)}" if bad else ""
    return (f"integrator gave up at t = {ctx.get_time():.6g} s ({first}); "
            f"linkage state: {state}{nan}")


def collect(model: Model, root_context, steps=0, evals=0, wall=0.0) -> Result:
    """The Result of a run from the loggers' logs in ``root_context``."""
    logs = {k: lg.FindLog(root_context) for k, lg in model.loggers.items()}
    t = logs["linkage_state"].sample_times()
    return collect_arrays(model, t, {k: log.data() for k, log in logs.items()}, steps, evals,
                          wall)


def collect_arrays(model: Model, t, data: dict, steps=0, evals=0, wall=0.0) -> Result:
    """The Result of a run from its sample times ``t`` and each logger's data (by the names of
    ``model.loggers``: (size, len(t)) arrays)."""
    keep = np.concatenate([[True], np.diff(t) > 0])    # drop repeated sample times
    t = t[keep]
    ji, g = model.joint_index, model.geometry
    logs = dict(data)
    x = logs["linkage_state"][:, keep]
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
        y = logs.pop("aircraft")[:, keep]
        for i, name in enumerate(AIRCRAFT_OUTPUTS):
            sig[name] = y[i]
    for k, log in logs.items():
        if k == "linkage_state":
            continue
        d = log[:, keep]
        sig[k] = d[0] if d.shape[0] == 1 else d.T
    if not isinstance(ji, JointIndex):     # the simplified plant (systems.two_mass.TwoMassIndex)
        sig.update(ji.signals(sig))
    return Result(t, sig, steps, evals, wall, model.scenario)
