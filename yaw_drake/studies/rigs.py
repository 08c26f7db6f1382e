"""The thesis' friction and clearance test rigs as small Drake Diagrams.

* ``stick_slip_simple``: sec. 4.4.2, Fig. 4.31/4.33: a 1 N weight pulled through
  a 1 N/m spring whose end moves at constant speed, ADAMS-style friction.
* ``presliding_hysteresis``: sec. 4.4.2, Fig. 4.32: static 1.5 N, dynamic 1 N,
  an external force ramped to 1.4 N and released.
* ``lugre_stick_slip``: App. E.3, Fig. E.3/E.4: unit mass, 2 N/m, 0.1 m/s, LuGre.
* ``three_rod_clearance``: sec. 4.4.1, Fig. 4.29/4.30: two vertical rods on
  revolute joints and a middle rod with a rod-end clearance at the driven rod.
* ``table_5_2_factorial``: sec. 5.3.2.1, Table 5.2: 2^3 full factorial on the
  simple rig, objective max kinetic energy.

Each rig is a ``Wiring`` of Blocks (a 1-DOF body Block with 2 states plus the
friction or clearance Block under test), built fused (traced and compiled by
numba, ``yaw_drake.engine.compiled``) by default (``fused=False`` gives the
readable form), run on Drake's Simulator with an error-controlled integrator;
every result dict carries ``steps`` and ``derivative_evaluations`` of that
integrator.
"""

import itertools
import logging
import math
import time

import numpy as np
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from ..engine import mathfn as m
from ..engine.blocks import Block, Wiring, set_fused_default_state
from ..plots import friction as pf
from ..systems.clearance import Connection, ConnectionForce, RodEndClearance
from ..systems.friction import (AdamsFriction, Friction, LuGreFriction, NullFriction,
                               critical_stiction_damping, make_friction_block)

log = logging.getLogger(__name__)

G = 9.80665                    # m/s^2
WEIGHT_1N_KG = 1.0 / G         # sec. 4.4.2: "a 1 N weight"


class SpringMass(Block):
    """A mass on a spring whose far end moves at ``pull_speed``, plus a triangular external force.

    States [x (m), v (m/s)]. Input ``friction`` (N). Outputs ``motion`` [x, v],
    ``spring_force`` (N, k (V t - x)) and ``external_force`` (N), state/time only.
    The external force rises linearly to ``force_peak`` over ``ramp_time`` and is
    released linearly over the next ``ramp_time``.
    """

    def __init__(self, mass, stiffness, pull_speed=0.0, force_peak=0.0, ramp_time=1.0):
        super().__init__(inputs={"friction": 1},
                         outputs={"motion": (2, False), "spring_force": (1, False),
                                  "external_force": (1, False)},
                         num_states=2, state_names=["x", "v"])
        self.mass, self.k, self.V = float(mass), float(stiffness), float(pull_speed)
        self.F, self.T = float(force_peak), float(ramp_time)

    def _spring(self, t, x):
        return self.k * (self.V * t - x[0])

    def _external(self, t):
        return self.F * m.max(1.0 - m.abs(t - self.T) / self.T, 0.0)

    def derivatives(self, t, x, u):
        a = (self._spring(t, x) + self._external(t) + u["friction"][0]) / self.mass
        return m.vector(x[1], a)

    def output(self, name, t, x, u):
        if name == "motion":
            return m.vector(x[0], x[1])
        if name == "spring_force":
            return m.vector(self._spring(t, x))
        return m.vector(self._external(t))


class RockerRig(Block):
    """Sec. 4.4.1 rig: output rod (length L, inertia J, joint damping b) linked to a driven rod.

    The driven rod turns theta_in(t) = A sin(2 pi t / P); the middle rod's stretch is
    L (sin theta_in - sin theta_out). States [theta_out (rad), omega (rad/s)].
    Inputs ``tension`` (N, middle rod), ``friction`` (N*m on the output joint).
    Outputs ``stretch`` [delta, delta_dot], ``motion`` [theta_out, omega], ``angles``
    [theta_in, theta_out] (rad), all state/time only.
    """

    def __init__(self, length, inertia, damping, amplitude, period):
        super().__init__(inputs={"tension": 1, "friction": 1},
                         outputs={"stretch": (2, False), "motion": (2, False),
                                  "angles": (2, False)},
                         num_states=2, state_names=["theta", "omega"])
        self.L, self.J, self.b = float(length), float(inertia), float(damping)
        self.A, self.w = float(amplitude), 2.0 * math.pi / float(period)

    def _input(self, t):
        return self.A * m.sin(self.w * t), self.A * self.w * m.cos(self.w * t)

    def derivatives(self, t, x, u):
        torque = u["tension"][0] * self.L * m.cos(x[0]) - self.b * x[1] + u["friction"][0]
        return m.vector(x[1], torque / self.J)

    def output(self, name, t, x, u):
        th_in, w_in = self._input(t)
        if name == "stretch":
            return m.vector(self.L * (m.sin(th_in) - m.sin(x[0])),
                            self.L * (m.cos(th_in) * w_in - m.cos(x[0]) * x[1]))
        if name == "motion":
            return m.vector(x[0], x[1])
        return m.vector(th_in, x[0])


def simulate(wiring: Wiring, duration, accuracy=1e-3, integrator="runge_kutta3",
             max_step=0.1, fused=True):
    """Run a Wiring with no inputs; log every exported output at every integrator step.

    Returns {"t", <output>: (n, size) array, "steps", "derivative_evaluations", "wall_s"}.
    """
    builder = DiagramBuilder()
    if fused:
        _, outputs, _ = wiring.build_fused(builder, name="rig")
    else:
        _, outputs = wiring.build_readable(builder)
    loggers = {n: LogVectorOutput(p, builder) for n, p in outputs.items()}
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    set_fused_default_state(diagram, ctx)
    ResetIntegratorFromFlags(sim, integrator, max_step)
    ig = sim.get_mutable_integrator()
    ig.set_target_accuracy(accuracy)
    t0 = time.perf_counter()
    sim.AdvanceTo(duration)
    wall = time.perf_counter() - t0
    out = {"steps": ig.get_num_steps_taken(),
           "derivative_evaluations": ig.get_num_derivative_evaluations(), "wall_s": wall}
    for n, lg in loggers.items():
        log = lg.FindLog(ctx)
        out["t"] = log.sample_times()
        out[n] = log.data().T
    return out


def _mass_friction_rig(friction: Friction, mass, stiffness, **drive):
    w = Wiring()
    w.add("body", SpringMass(mass, stiffness, **drive))
    w.add("friction", make_friction_block(friction))
    w.connect("body.motion", "friction.motion")
    w.connect("friction.force", "body.friction")
    w.export_output("motion", "body.motion")
    w.export_output("spring_force", "body.spring_force")
    w.export_output("external_force", "body.external_force")
    w.export_output("friction_force", "friction.force")
    return w


def count_slips(v, v_slip, v_stick):
    """Slip events in a velocity history: |v| above v_slip after having been below v_stick."""
    return len(slip_starts(np.zeros(len(v)), v, v_slip, v_stick))


def slip_starts(t, v, v_slip, v_stick):
    """Times at which slips start (|v| above v_slip after having been below v_stick)."""
    out, stuck = [], True
    for ti, s in zip(t, np.abs(v)):
        if stuck and s > v_slip:
            out.append(float(ti))
            stuck = False
        elif not stuck and s < v_stick:
            stuck = True
    return out


def stick_slip_period(res) -> float:
    """Mean time between slip starts after the first (s); nan with fewer than two slips."""
    starts = slip_starts(res["t"], res["v"], res["v_slip"], res["v_stick"])
    return float(np.mean(np.diff(starts))) if len(starts) >= 2 else float("nan")


def breakaway(res) -> dict:
    """The first breakaway of a stick-slip run: ``force_N``, the spring force when the mass first
    moves faster than the stiction transition velocity (slip starts); ``t_s``, that time; and
    ``creep_m``, how far the mass had crept when the spring force first reached the static force
    (or at the slip start, if that came first)."""
    p = res["params"]
    vs = getattr(p, "transition_velocity", getattr(p, "vs", 0.0))
    f_s = getattr(p, "static_force", float("nan"))
    i = int(np.argmax(np.abs(res["v"]) > vs))
    reached = np.nonzero(res["spring"][:i + 1] >= f_s)[0]
    j = int(reached[0]) if len(reached) else i
    return {"force_N": float(res["spring"][i]), "t_s": float(res["t"][i]),
            "creep_m": float(abs(res["x"][j] - res["x"][0]))}


def coulomb_stick_slip(f_static, f_dynamic, mass, stiffness, pull_speed, duration):
    """Closed-form stick-slip of the undamped rig under ideal Coulomb friction.

    Returns (first breakaway time, cycle period, number of slips started before ``duration``).
    Slip: net force s = (Fs-Fd) cos wt + (kV/w) sin wt; it ends when
    x' = V (1 - cos wt) + (Fs-Fd) w/k sin wt returns to 0, i.e. wt = 2 pi - 2 atan(A/V).
    """
    w = math.sqrt(stiffness / mass)
    a = (f_static - f_dynamic) * w / stiffness
    th = 2.0 * math.pi - 2.0 * math.atan(a / pull_speed)
    f_end = (f_dynamic + (f_static - f_dynamic) * math.cos(th)
             + stiffness * pull_speed / w * math.sin(th))
    period = th / w + (f_static - f_end) / (stiffness * pull_speed)
    t0 = f_static / (stiffness * pull_speed)
    n = 0 if duration < t0 else int((duration - t0) // period) + 1
    return t0, period, n


def _stick_slip_result(res, friction, v_slip, v_stick):
    x, v = res["motion"][:, 0], res["motion"][:, 1]
    res.update(x=x, v=v, spring=res["spring_force"][:, 0], friction=res["friction_force"][:, 0],
               cycles=count_slips(v, v_slip, v_stick), params=friction, v_slip=v_slip,
               v_stick=v_stick)
    return res


def stick_slip_simple(friction: AdamsFriction = None, mass=WEIGHT_1N_KG, stiffness=1.0,
                      pull_speed=0.1, duration=30.0, accuracy=None, fused=True,
                      integrator="runge_kutta3"):
    """Sec. 4.4.2 stick-slip rig (static 1 N, dynamic 0.9 N, 0.1 mm/s, 0.01 mm by default).

    ``accuracy`` defaults to min(1e-4, v_s / 2): Drake's error control weighs every state
    alike and the velocity must be resolved below the stiction transition velocity v_s, or
    the integrator steps through the stiction regime and breaks away early.

    Returns time histories (t, x, v, spring, friction), ``cycles`` (slip events),
    ``kinetic_energy_max`` (J) and the integrator counts.
    """
    if friction is None:
        friction = AdamsFriction()
        friction.stiction_damping = critical_stiction_damping(friction, mass)
    v_stick = 1.5 * getattr(friction, "transition_velocity", 1e-4)
    if accuracy is None:
        accuracy = min(1e-4, v_stick / 3.0)
    w = _mass_friction_rig(friction, mass, stiffness, pull_speed=pull_speed)
    res = simulate(w, duration, accuracy, integrator, fused=fused)
    res = _stick_slip_result(res, friction, max(pull_speed, 2 * v_stick), v_stick)
    res["kinetic_energy_max"] = float(np.max(0.5 * mass * res["v"] ** 2))
    return res


def presliding_hysteresis(friction: AdamsFriction = None, mass=WEIGHT_1N_KG, force_peak=1.4,
                          ramp_time=2.0, accuracy=1e-4, fused=True):
    """Sec. 4.4.2 second case: static 1.5 N, dynamic 1 N; force ramped to 1.4 N and released.

    Returns x (m), friction force (N, the force the friction puts on the mass),
    external force, ``max_displacement`` and ``residual_displacement`` (m) and the
    enclosed ``loop_area`` (J) of friction force vs displacement.
    """
    if friction is None:
        friction = AdamsFriction(mu_static=1.5, mu_dynamic=1.0)
        friction.stiction_damping = critical_stiction_damping(friction, mass)
    w = _mass_friction_rig(friction, mass, 0.0, force_peak=force_peak, ramp_time=ramp_time)
    res = simulate(w, 2.0 * ramp_time + 0.5, accuracy, fused=fused, max_step=0.02)
    x, f = res["motion"][:, 0], res["friction_force"][:, 0]
    res.update(x=x, friction=f, external=res["external_force"][:, 0],
               max_displacement=float(np.max(x)), residual_displacement=float(x[-1]),
               loop_area=float(abs(np.trapezoid(-f, x))), params=friction)
    return res


def lugre_stick_slip(friction: LuGreFriction = None, mass=1.0, stiffness=2.0, pull_speed=0.1,
                     duration=30.0, accuracy=1e-4, fused=True, integrator="implicit_euler"):
    """App. E.3 rig: unit mass, 2 N/m spring pulled at 0.1 m/s, LuGre friction.

    LuGre is stiff in slip (bristle relaxation rate sigma0 |v| / g(v), ~5e4 1/s here), so an
    explicit RK3 needs ~1e5 steps for 30 s; error-controlled implicit Euler needs ~700.
    """
    friction = friction or LuGreFriction()
    w = _mass_friction_rig(friction, mass, stiffness, pull_speed=pull_speed)
    res = simulate(w, duration, accuracy, integrator, fused=fused)
    return _stick_slip_result(res, friction, pull_speed, friction.vs)


def three_rod_clearance(connection: Connection = None, length=0.1, rod_mass=0.2,
                        contact_deg=0.8, amplitude_deg=3.0, period=2.0, cycles=1.5,
                        time_constant=0.01, joint_friction: Friction = None,
                        accuracy=1e-4, integrator="runge_kutta3", fused=True):
    """Sec. 4.4.1 rig. By default the clearance is chosen so that, from mid-gap, contact comes
    at ``contact_deg`` of input (the thesis saw 0.8 deg); contact law: Table 4.7.

    Returns theta_in, theta_out (deg), ``contact_angle_deg`` (input angle when the output
    first moves), ``dead_angle_deg`` (loop width: input difference between the rising and
    falling branches where the output crosses 0) and ``geometric_dead_angle_deg``
    (2 asin(c / 2L)), and the integrator counts.
    """
    if connection is None:
        connection = RodEndClearance(clearance_m=2.0 * length * math.sin(math.radians(contact_deg)))
    connection.check("connection")
    inertia = rod_mass * length ** 2 / 3.0
    w = Wiring()
    w.add("rig", RockerRig(length, inertia, inertia / time_constant, math.radians(amplitude_deg),
                           period))
    w.add("rod", ConnectionForce(connection))
    w.add("joint", make_friction_block(joint_friction or NullFriction()))
    w.connect("rig.stretch", "rod.stretch")
    w.connect("rod.force", "rig.tension")
    w.connect("rig.motion", "joint.motion")
    w.connect("joint.force", "rig.friction")
    w.export_output("angles", "rig.angles")
    w.export_output("tension", "rod.force")
    res = simulate(w, cycles * period, accuracy, integrator, max_step=period / 50, fused=fused)
    th_in, th_out = np.degrees(res["angles"][:, 0]), np.degrees(res["angles"][:, 1])
    c = getattr(connection, "clearance_m", 0.0)
    geo = 2.0 * math.degrees(math.asin(c / (2.0 * length)))
    moved = np.nonzero(np.abs(th_out) > 1e-3 * amplitude_deg)[0]
    res.update(theta_in=th_in, theta_out=th_out, geometric_dead_angle_deg=geo,
               contact_angle_deg=float(th_in[moved[0]]) if len(moved) else float("nan"),
               dead_angle_deg=_loop_width(res["t"], th_in, th_out, period))
    return res


def _loop_width(t, th_in, th_out, period):
    """Input-angle gap between the falling and the rising branch where the output crosses 0."""
    def crossing(sel, rising):
        idx = np.nonzero(sel)[0]
        for i in idx[:-1]:
            a, b = th_out[i], th_out[i + 1]
            if (a < 0.0 <= b) if rising else (a > 0.0 >= b):
                s = -a / (b - a)
                return th_in[i] + s * (th_in[i + 1] - th_in[i])
        return float("nan")
    falling = crossing((t > 0.25 * period) & (t < 0.75 * period), rising=False)
    rising = crossing((t > 0.75 * period) & (t < 1.25 * period), rising=True)
    return float(rising - falling)


TABLE_5_2_THESIS = [  # (pre-sliding m, static ratio, transition m/s, max KE N*mm); Table 5.2,
    # displacement and velocity columns read as inches and in/s
    # (1 um = 3.94e-5 in, 1e-5 m/s = 4e-4 in/s)
    (1e-6, 1.1, 1e-5, 1.3928e-4), (1e-6, 1.1, 1e-2, 5.4362e-6), (1e-6, 1.5, 1e-5, 1e-5),
    (1e-6, 1.5, 1e-2, 1.4256e-3), (5e-6, 1.1, 1e-5, 1.386e-4), (5e-6, 1.1, 1e-2, 3.0187e-5),
    (5e-6, 1.5, 1e-5, 1e-5), (5e-6, 1.5, 1e-2, 1.4247e-3)]


def main_effects(rows, factors, objective):
    """Two-level main effects: mean objective at the high level minus at the low level."""
    eff = {}
    for f in factors:
        lo, hi = min(r[f] for r in rows), max(r[f] for r in rows)
        eff[f] = (np.mean([r[objective] for r in rows if r[f] == hi])
                  - np.mean([r[objective] for r in rows if r[f] == lo]))
    return eff


def table_5_2_factorial(f_dynamic=0.9, ratios=(1.1, 1.5), presliding=(1e-6, 5e-6),
                        transition=(1e-5, 1e-2), pull_speed=0.1, duration=16.0, accuracy=None,
                        fused=True, integrator="implicit_euler"):
    """Sec. 5.3.2.1 / Table 5.2: 2^3 full factorial on the simple rig (dynamic friction
    ``f_dynamic`` N; static = ratio * dynamic). Objective: max kinetic energy (reported in N*mm
    like the thesis). Returns {"rows", "effects", "thesis_rows", "thesis_effects", counts}.
    ``integrator``: error-controlled implicit Euler; the 1 um bristles are stiff (k_0 up to
    1.75e6 N/m on 0.1 kg) and hold RK3 to its stability limit: measured, the eight runs took
    2.19M evaluations with RK3 and 138k with implicit Euler, the kinetic energies within 2 %."""
    rows, steps, evals = [], 0, 0
    for d, r, vs in itertools.product(presliding, ratios, transition):
        p = AdamsFriction(mu_static=r * f_dynamic, mu_dynamic=f_dynamic, preload=1.0,
                          transition_velocity=vs, max_stiction_deformation=d)
        p.stiction_damping = critical_stiction_damping(p, WEIGHT_1N_KG)
        res = stick_slip_simple(p, pull_speed=pull_speed, duration=duration, accuracy=accuracy,
                                fused=fused, integrator=integrator)
        rows.append({"presliding_m": d, "static_ratio": r, "transition_m_per_s": vs,
                     "ke_max_Nmm": res["kinetic_energy_max"] * 1e3, "cycles": res["cycles"],
                     "steps": res["steps"],
                     "derivative_evaluations": res["derivative_evaluations"]})
        steps += res["steps"]
        evals += res["derivative_evaluations"]
    factors = ["static_ratio", "transition_m_per_s", "presliding_m"]
    thesis = [{"presliding_m": a, "static_ratio": b, "transition_m_per_s": c, "ke_max_Nmm": e}
              for a, b, c, e in TABLE_5_2_THESIS]
    return {"rows": rows, "effects": main_effects(rows, factors, "ke_max_Nmm"),
            "thesis_rows": thesis, "thesis_effects": main_effects(thesis, factors, "ke_max_Nmm"),
            "steps": steps, "derivative_evaluations": evals}


def write_plots(out_dir, factorial=True):
    """Run the rigs and write all plots; returns the list of PNG paths. Logs one line (INFO)
    per rig as it starts."""
    log.info("  rig: stick-slip, sec. 4.4.2 (ADAMS friction)")
    paths = [pf.plot_stick_slip(stick_slip_simple(), out_dir)]
    log.info("  rig: stick-slip, App. E.3 (LuGre)")
    paths.append(pf.plot_stick_slip(lugre_stick_slip(), out_dir, "lugre_stick_slip.png",
                                    "LuGre stick-slip (App. E.3)"))
    log.info("  rig: pre-sliding hysteresis, sec. 4.4.2")
    paths.append(pf.plot_hysteresis(presliding_hysteresis(), out_dir))
    log.info("  rig: three-rod linkage with one clearance, sec. 4.4.1")
    paths.append(pf.plot_backlash(three_rod_clearance(), out_dir))
    if factorial:
        log.info("  rig: Table 5.2 factorial (2^3 runs of the mass-spring rig)")
        paths.append(pf.plot_main_effects(table_5_2_factorial(), out_dir))
    return paths
