"""The thesis' ground validation tests (sec. 4.4) run on the model, with the thesis figures beside.

Each ``*_figures`` function takes a finished ``Result`` and computes the figure the way the test
defines it; ``validate`` runs the scenarios and assembles the JSON of interfaces.md.
"""
import numpy as np

from ..config import load_scenario
from ..simulate import Result, run
from ..units import INCH

# Thesis targets (thesis-figures.md). The static-sweep absolute values are illegible; only the
# thesis model's errors against the test survive (Table 4.10).
TARGETS = {
    "pedal_release": {"one_third": {"settle_time_s": 0.30, "overshoot_deg": 0.0,
                                    "thesis_model_settle_time_s": 0.344},
                      "two_thirds": {"settle_time_s": 0.35, "overshoot_deg": 0.0,
                                     "thesis_model_settle_time_s": 0.40}},   # Table 4.11
    "kinematic_gradient_deg_per_in": 6.3,             # sec. 4.4.4, ground test
    "kinematic_gradient_thesis_model_deg_per_in": 6.8,
    "static_sweep": {"friction_at_pedal_N_max": 22.2,  # sec. 4.2.5.6: total below 5 lbf
                     "absolute_values": "illegible in the thesis (Table 4.10 gives only errors)"},
    "dutch_roll": {"yd_off": {"zeta": 0.033, "wn_radps": 1.76},    # sec. 2.1.3.4, cruise
                   "yd_on": {"zeta_min": 0.3}},                    # issue requirement
    "rudder_step_0p5deg_peak_ay_g": 0.01,                           # sec. 1.2, Fig. 1.3
    "stick_slip_simple": {"cycles": "stick-slip present (Fig. 4.33); closed-form Coulomb count "
                                    "for 30 s of the sec. 4.4.2 rig: 7"},
}


def kinematic_figures(res: Result, rudder_window_deg: float = 1.0) -> dict:
    """Rudder per pedal displacement (deg/in) near neutral and the linearity over the travel."""
    x_in = res["pedal_pos_m"] / INCH
    r = res["rudder_deg"]
    near = np.abs(r) <= rudder_window_deg
    if near.sum() < 10:
        raise ValueError("too few samples within the rudder window for a gradient")
    g_near = np.polyfit(x_in[near], r[near], 1)[0]
    g_full, c_full = np.polyfit(x_in, r, 1)
    span = r.max() - r.min()
    nonlin = np.max(np.abs(r - (g_full * x_in + c_full))) / span
    return {"gradient_deg_per_in": float(g_near), "full_travel_gradient_deg_per_in": float(g_full),
            "nonlinearity_fraction_of_span": float(nonlin),
            "rudder_span_deg": float(span)}


def static_sweep_figures(res: Result) -> dict:
    """Fig. 4.38 characteristics of a slow full sweep: breakout, gradients, force at 3 in, friction.

    The breakout force is the zero-displacement intercept of the straight line fitted to the
    push branch between 1 and 3 in (outgoing stroke); the gradients are those fits' slopes. The
    friction at the pedal is half the force gap between the outgoing and returning strokes,
    averaged over 1..3 in on both sides.
    """
    x = res["pedal_pos_m"]
    f = res["pedal_force_N"]
    v = np.gradient(x, res.t)
    lo, hi = 1 * INCH, 3 * INCH
    push_out = (x > lo) & (x < hi) & (v > 0)
    push_back = (x > lo) & (x < hi) & (v < 0)
    pull_out = (x < -lo) & (x > -hi) & (v < 0)
    pull_back = (x < -lo) & (x > -hi) & (v > 0)
    for name, sel in (("push outgoing", push_out), ("push returning", push_back),
                      ("pull outgoing", pull_out), ("pull returning", pull_back)):
        if sel.sum() < 10:
            raise ValueError(f"static sweep has too few samples on the {name} stroke")
    kp, bp = np.polyfit(x[push_out], f[push_out], 1)
    kn, bn = np.polyfit(x[pull_out], f[pull_out], 1)
    kpb, bpb = np.polyfit(x[push_back], f[push_back], 1)
    knb, bnb = np.polyfit(x[pull_back], f[pull_back], 1)
    grid_p = np.linspace(lo, hi, 20)
    gap_push = (kp * grid_p + bp) - (kpb * grid_p + bpb)
    gap_pull = (knb * -grid_p + bnb) - (kn * -grid_p + bn)
    friction = 0.25 * (gap_push.mean() + gap_pull.mean())
    return {"breakout_force_N": float(0.5 * (bp - bn)),
            "push_gradient_N_per_m": float(kp), "pull_gradient_N_per_m": float(kn),
            "push_force_at_3in_N": float(kp * hi + bp),
            "pull_force_at_3in_N": float(-(kn * -hi + bn)),
            "friction_at_pedal_N": float(max(friction, 0.0))}


def run_static_sweep(overrides=()):
    sc = load_scenario("static_sweep", overrides=overrides)
    return run(sc).resample(0.01)


def run_static_sweep_friction(overrides=()):
    sc = load_scenario("static_sweep_friction", overrides=overrides)
    return run(sc).resample(0.01)


def run_pedal_release(overrides=(), results=None) -> dict:
    """Table 4.11: settle time and overshoot after release at 1/3 and 2/3 of full travel."""
    out = {}
    for key, name in (("one_third", "pedal_release_one_third"),
                      ("two_thirds", "pedal_release_two_thirds")):
        sc = load_scenario(name, overrides=overrides)
        res = run(sc).resample(0.001)
        if results is not None:
            results[key] = res
        out[key] = pedal_release_figures(res, sc.pilot.release_time_s)
        out[key].update(steps=res.steps, derivative_evals=res.derivative_evals)
    return out


def dutch_roll_figures() -> dict:
    """Dutch roll of the linearized closed loop, cruise and yaw-kick cases, damper off and on."""
    from .yaw_damper import linearized_dutch_roll
    out = {yd: linearized_dutch_roll("cruise", yd) for yd in ("off", "on")}
    out = {"yd_off": out["off"], "yd_on": out["on"]}
    out["yaw_kick_case"] = {f"yd_{yd}": linearized_dutch_roll("yaw_kick", yd)
                            for yd in ("off", "on")}
    return out


def rudder_step_figures(step_deg: float = 0.5) -> dict:
    """Peak lateral acceleration (g) at the c.g. after a rudder step, aircraft alone (sec. 1.2)."""
    from .dutch_roll import simulate_rudder_step
    from ..units import DEG, G0
    out = {}
    for case in ("yaw_kick", "cruise"):
        t, y, _ = simulate_rudder_step(case, step_deg * DEG, 10.0)
        ay = np.abs(y[5])
        out[case] = {"peak_ay_g": float(ay.max() / G0),
                     "peak_ay_first_1s_g": float(ay[t <= 1.0].max() / G0),
                     "time_of_peak_s": float(t[int(np.argmax(ay))])}
    return out


def pcu_figures(overrides=()):
    """Stall load and no-load rate of the three PCUs (standalone rig), and the take-off rudder
    sweep in the full linkage (thesis Fig. 4.36): PCU force against rudder angle."""
    from .pcu_bench import no_load_rate, stall_load_N
    sc = load_scenario("rudder_sweep_takeoff", overrides=overrides)
    h = sc.actuator.hydraulics
    stall_closed_form = sc.actuator.count * h.piston_area_m2 * (h.supply_pressure_Pa -
                                                                 h.return_pressure_Pa)
    v, rate = no_load_rate(sc.actuator)
    sweep = run(sc).resample(0.01)
    k = np.polyfit(sweep["rudder_deg"], sweep["piston_force_N"], 1)[0]
    return {"stall_load_N": stall_load_N(sc.actuator),
            "stall_load_closed_form_N": float(stall_closed_form),
            "no_load_rate_m_per_s": v, "no_load_rate_rudder_deg_per_s": rate,
            "takeoff_sweep_force_per_rudder_deg_N": float(k),
            "takeoff_sweep_peak_force_N": float(np.abs(sweep["piston_force_N"]).max())}, sweep


def validate(overrides=(), progress=False) -> dict:
    """Ground validation. The kinematics come from the frictionless sweep (the test's gearing);
    the static sweep figures from the sweep with the friction of Fig. 4.11 distributed."""
    from .rigs import stick_slip_simple
    sweep = run_static_sweep(overrides)
    sweep_f = run_static_sweep_friction(overrides)
    kin = kinematic_figures(sweep)
    rig = stick_slip_simple()
    releases = {}
    out = {"kinematic_gradient_deg_per_in": kin["gradient_deg_per_in"],
           "kinematics": kin,
           "kinematics_with_friction": kinematic_figures(sweep_f),
           "static_sweep": static_sweep_figures(sweep_f),
           "static_sweep_frictionless": static_sweep_figures(sweep),
           "pedal_release": run_pedal_release(overrides, releases),
           "dutch_roll": dutch_roll_figures(),
           "stick_slip_simple": {"cycles": int(rig["cycles"]), "steps": int(rig["steps"]),
                                 "derivative_evals": int(rig["derivative_evaluations"])},
           "targets": TARGETS}
    out["pcu"], takeoff = pcu_figures(overrides)
    steps = rudder_step_figures()
    out["rudder_step_0p5deg_peak_ay_g"] = steps["yaw_kick"]["peak_ay_g"]
    out["rudder_step_0p5deg"] = steps
    return out, {"static_sweep": sweep, "static_sweep_friction": sweep_f, "releases": releases,
                 "rudder_sweep_takeoff": takeoff}


def pedal_release_figures(res: Result, release_time_s: float, band: float = 0.05) -> dict:
    """Sec. 4.4.6: after the pedal force is released, the time until the rudder stays within
    ``band`` (fraction) of its held deflection around its final value, and the overshoot
    (deg beyond the final value, on the far side). ``beyond_neutral_deg``: how far past
    neutral the rudder went; with friction it can come to rest there, inside the stiction band."""
    t, r = res.t, res["rudder_deg"]
    i0 = int(np.searchsorted(t, release_time_s))
    held, final = r[i0 - 1], r[-1]
    after = r[i0:] - final
    outside = np.nonzero(np.abs(after) > band * abs(held - final))[0]
    settle = float(t[i0 + outside[-1] + 1] - release_time_s) if len(outside) else 0.0
    settled = bool(len(outside) == 0 or i0 + outside[-1] + 1 < len(t) - 1)
    overshoot = max(0.0, float(np.max(-np.sign(held - final) * after)))
    beyond_neutral = max(0.0, float(np.max(-np.sign(held) * r[i0:])))
    return {"settle_time_s": settle, "overshoot_deg": overshoot, "held_rudder_deg": float(held),
            "final_rudder_deg": float(final), "beyond_neutral_deg": beyond_neutral,
            "settled_within_run": settled}
