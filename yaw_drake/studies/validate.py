"""The thesis' ground validation tests (sec. 4.4) run on the model, with the thesis figures beside.

Each ``*_figures`` function takes a finished ``Result`` and computes the figure the way the test
defines it; ``validate`` runs the scenarios and assembles the JSON of docs/interfaces.md.
"""
import logging

import numpy as np

from ..jsonable import jsonable
from ..model.config import load_scenario
from ..plots import linkage as plots
from ..runtime import outputs
from ..model.simulate import Result, run
from ..systems.aircraft import dimensional_matrices, flight_case
from ..units import INCH, DEG, G0
from .dutch_roll import simulate_rudder_step
from .pcu_bench import no_load_rate, stall_load_N
from .rigs import WEIGHT_1N_KG, breakaway, coulomb_stick_slip, stick_slip_period, stick_slip_simple
from .yaw_damper import linearized_dutch_roll

log = logging.getLogger(__name__)

# Thesis targets (docs/thesis-notes.md, sec. 4.4). The static-sweep absolute values are
# illegible; only the thesis model's errors against the test survive (Table 4.10).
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
    "rudder_step_0p5deg_jolt_ay_g": "not given (sec. 1.2: 'about 0.01 g', Fig. 1.3 illegible)",
    "rudder_step_for_0p01g_deg": 0.5,                               # sec. 1.2's reading
    "stick_slip_simple": {"cycles": "stick-slip present (Fig. 4.33); closed-form Coulomb count "
                                    "for 30 s of the sec. 4.4.2 rig: 7",
                          "period_s": "closed-form Coulomb stick-slip of the rig: 3.2006 "
                                      "(rigs.coulomb_stick_slip)",
                          "breakaway_force_N": 1.0},                # sec. 4.4.2: static 1 N
}


# How far each figure may be from its target and still agree with the thesis, and why. Where
# the thesis compared its own model with the test, that model's error is the yardstick: a
# model that misses the test by no more than the thesis' validated model did is as good a match
# as the thesis accepted. kind: "abs" |model - target| <= tol; "max" model <= target; "min"
# model >= target; "rel" |model / target - 1| <= tol. "tag": the source in a word or two (the
# stdout table), "source": in full.
_T = TARGETS
TOLERANCES = {
    "kinematic_gradient_deg_per_in": {
        "kind": "abs", "tag": "thesis model",
        "tol": abs(_T["kinematic_gradient_thesis_model_deg_per_in"] -
                   _T["kinematic_gradient_deg_per_in"]),
        "source": "the thesis model's own error against the ground test, 6.8 vs 6.3 deg/in "
                  "(T:2464-2465, 'within the tolerances of the VPFCS requirements')"},
    "kinematic_nonlinearity_fraction_of_span": {
        "kind": "max", "tag": "assumed", "tol": 0.01, "target_text": "linear",
        "source": "assumed: the test is 'linear' (T:2462); 1 % of the span is about the "
                  "least a plotted rudder-vs-pedal line shows"},
    "friction_at_pedal_N": {
        "kind": "max", "tag": "limit", "tol": 0.0,
        "source": "a limit: total friction at the pedals below 5 lbf (T:1639)"},
    "pedal_release_one_third_settle_time_s": {
        "kind": "abs", "tag": "thesis model",
        "tol": abs(_T["pedal_release"]["one_third"]["thesis_model_settle_time_s"] -
                   _T["pedal_release"]["one_third"]["settle_time_s"]),
        "source": "the thesis model's own error against the test, 0.344 vs 0.30 s (Table 4.11; "
                  "'reasonable', T:2572; the settle time 'was very hard to measure', T:2576)"},
    "pedal_release_two_thirds_settle_time_s": {
        "kind": "abs", "tag": "thesis model",
        "tol": abs(_T["pedal_release"]["two_thirds"]["thesis_model_settle_time_s"] -
                   _T["pedal_release"]["two_thirds"]["settle_time_s"]),
        "source": "the thesis model's own error against the test, 0.40 vs 0.35 s (Table 4.11)"},
    "pedal_release_overshoot_deg": {
        "kind": "max", "tag": "5 % band", "tol": 0.0,
        "source": "the test shows no overshoot (Table 4.11); an excursion inside the 5 % "
                  "settle band is not counted as one (pedal_release_figures)"},
    "stick_slip_cycles": {
        "kind": "abs", "tag": "window", "tol": 1.0,
        "source": "against the closed-form Coulomb count of the same rig (rigs."
                  "coulomb_stick_slip); the 30 s window can cut the last cycle"},
    "stick_slip_period_s": {
        "kind": "rel", "tag": "closed form", "tol": 0.01,
        "source": "the closed-form Coulomb stick-slip period of the same rig (rigs."
                  "coulomb_stick_slip, 3.2006 s): ADAMS friction's STEP to the dynamic force "
                  "over v_s..1.5 v_s and the creep are all that may differ (issue 11: 1 %)"},
    "stick_slip_breakaway_force_N": {
        "kind": "rel", "tag": "static force", "tol": 0.005,
        "source": "slip starts at the static friction, 1 N (sec. 4.4.2, T:2409; MSC Adams' "
                  "static regime holds the joint up to mu_s N): 0.5 %"},
    "pcu_stall_load_N": {
        "kind": "rel", "tag": "assumed", "tol": 0.01,
        "source": "assumed: the stall load is three pistons times the supply-return "
                  "difference, less only the leakage losses (no thesis value)"},
    "dutch_roll_yd_off_zeta": {
        "kind": "rel", "tag": "eigenvalue", "tol": 0.02,
        "source": "the eigenvalue's parts within 1 % each (the derivatives were chosen to "
                  "reproduce -0.0580 +- 1.7618i, T:458): 2 % on zeta = -Re/|lambda|"},
    "dutch_roll_yd_off_wn_radps": {
        "kind": "rel", "tag": "eigenvalue", "tol": 0.01,
        "source": "the eigenvalue's parts within 1 % each (T:458-460)"},
    "dutch_roll_yd_on_zeta": {
        "kind": "min", "tag": "requirement", "tol": 0.0,
        "source": "a requirement of this project (zeta >= 0.3 with the yaw damper on; the "
                  "supplier's law is unknown, sec. 1.2)"},
    "rudder_step_0p5deg_peak_ay_g": {
        "kind": "rel", "tag": "'about'", "tol": 0.5,
        "source": "'about 0.01 g' (T:154, from earlier flight-model work) read as +-50 %; "
                  "the thesis' own A and B matrices give 0.04-0.05 g (docs/validation.md)"},
}


def _at(tree, path):
    for key in path.split("."):
        tree = tree[key]
    return tree


# The rows of the check table: (label, figure path, target path, tolerance key, unit).
# Paths index the ``validate`` figures (targets under "targets").
CHECKS = (
    ("kinematic gradient near neutral", "kinematic_gradient_deg_per_in",
     "targets.kinematic_gradient_deg_per_in", "kinematic_gradient_deg_per_in", "deg/in"),
    ("kinematic nonlinearity (of span)", "kinematics.nonlinearity_fraction_of_span", None,
     "kinematic_nonlinearity_fraction_of_span", ""),
    ("friction at the pedal (Fig. 4.11)", "static_sweep.friction_at_pedal_N",
     "targets.static_sweep.friction_at_pedal_N_max", "friction_at_pedal_N", "N"),
    ("pedal release 1/3: settle time", "pedal_release.one_third.settle_time_s",
     "targets.pedal_release.one_third.settle_time_s", "pedal_release_one_third_settle_time_s",
     "s"),
    ("pedal release 2/3: settle time", "pedal_release.two_thirds.settle_time_s",
     "targets.pedal_release.two_thirds.settle_time_s",
     "pedal_release_two_thirds_settle_time_s", "s"),
    ("pedal release 1/3: overshoot", "pedal_release.one_third.overshoot_deg",
     "targets.pedal_release.one_third.overshoot_deg", "pedal_release_overshoot_deg", "deg"),
    ("pedal release 2/3: overshoot", "pedal_release.two_thirds.overshoot_deg",
     "targets.pedal_release.two_thirds.overshoot_deg", "pedal_release_overshoot_deg", "deg"),
    ("stick-slip cycles, sec. 4.4.2 rig", "stick_slip_simple.cycles",
     "stick_slip_simple.closed_form_cycles", "stick_slip_cycles", ""),
    ("stick-slip period, sec. 4.4.2 rig", "stick_slip_simple.period_s",
     "stick_slip_simple.closed_form_period_s", "stick_slip_period_s", "s"),
    ("stick-slip breakaway force", "stick_slip_simple.breakaway_force_N",
     "stick_slip_simple.static_force_N", "stick_slip_breakaway_force_N", "N"),
    ("PCU stall load (3 units)", "pcu.stall_load_N", "pcu.stall_load_closed_form_N",
     "pcu_stall_load_N", "N"),
    ("Dutch roll, YD off: zeta", "dutch_roll.yd_off.zeta", "targets.dutch_roll.yd_off.zeta",
     "dutch_roll_yd_off_zeta", ""),
    ("Dutch roll, YD off: wn", "dutch_roll.yd_off.wn_radps",
     "targets.dutch_roll.yd_off.wn_radps", "dutch_roll_yd_off_wn_radps", "rad/s"),
    ("Dutch roll, YD on: zeta (cruise)", "dutch_roll.yd_on.zeta",
     "targets.dutch_roll.yd_on.zeta_min", "dutch_roll_yd_on_zeta", ""),
    ("Dutch roll, YD on: zeta (yaw-kick case)", "dutch_roll.yaw_kick_case.yd_on.zeta",
     "targets.dutch_roll.yd_on.zeta_min", "dutch_roll_yd_on_zeta", ""),
    ("peak ay, 0.5 deg rudder step", "rudder_step_0p5deg_peak_ay_g",
     "targets.rudder_step_0p5deg_peak_ay_g", "rudder_step_0p5deg_peak_ay_g", "g"),
)


def check_figures(figures: dict) -> list:
    """Each ``CHECKS`` row against its target and tolerance: dicts with figure, model, target,
    unit, kind, tolerance, inside (bool), source."""
    rows = []
    for label, path, target_path, tol_key, unit in CHECKS:
        tol = TOLERANCES[tol_key]
        model = float(_at(figures, path))
        target = tol["tol"] if target_path is None else float(_at(figures, target_path))
        kind, t = tol["kind"], tol["tol"]
        if target_path is None:           # the tolerance is the bound itself
            inside = model <= t if kind == "max" else model >= t
        elif kind == "abs":
            inside = abs(model - target) <= t
        elif kind == "rel":
            inside = abs(model / target - 1.0) <= t
        elif kind == "max":
            inside = model <= target + t
        else:
            inside = model >= target - t
        rows.append({"figure": label, "key": path, "model": model, "target": target,
                     "target_text": tol.get("target_text", ""), "unit": unit, "kind": kind,
                     "tolerance": t, "tag": tol["tag"], "inside": bool(inside),
                     "source": tol["source"]})
    return rows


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
    out = {yd: linearized_dutch_roll("cruise", yd) for yd in ("off", "on")}
    out = {"yd_off": out["off"], "yd_on": out["on"]}
    out["yaw_kick_case"] = {f"yd_{yd}": linearized_dutch_roll("yaw_kick", yd)
                            for yd in ("off", "on")}
    return out


def rudder_step_figures(step_deg: float = 0.5) -> dict:
    """Lateral acceleration (g) after a rudder step, aircraft alone, yaw damper off (sec. 1.2):
    the peak at the c.g., the immediate jump (jolt: the D-matrix term, U0 B[beta, rudder] at the
    c.g., plus x r_dot - z p_dot at the pilot's seat), the step whose peak is 0.01 g (the
    response is linear), and the thesis' own kick (0.14 deg over 2 s, a ramp) for comparison."""
    from scipy.signal import lsim
    out = {}
    for case in ("yaw_kick", "cruise"):
        t, y, _ = simulate_rudder_step(case, step_deg * DEG, 10.0)
        ay = np.abs(y[5])
        _, _, _, D = dimensional_matrices(flight_case(case))
        peak = float(ay.max() / G0)
        A, B, C, _ = dimensional_matrices(flight_case(case))
        tt = np.arange(0.0, 10.0, 0.01)
        u = np.zeros((len(tt), 3))
        u[:, 1] = 0.14 * DEG * np.clip(tt / 2.0, 0.0, 1.0)
        _, yk, _ = lsim((A, B, C[5:7], D[5:7]), u, tt)
        out[case] = {"peak_ay_g": peak,
                     "peak_ay_first_1s_g": float(ay[t <= 1.0].max() / G0),
                     "time_of_peak_s": float(t[int(np.argmax(ay))]),
                     "jolt_ay_g": float(abs(D[5, 1]) * step_deg * DEG / G0),
                     "jolt_ay_cockpit_g": float(abs(D[6, 1]) * step_deg * DEG / G0),
                     "peak_ay_cockpit_g": float(np.abs(y[6]).max() / G0),
                     "step_for_0p01g_deg": float(step_deg * 0.01 / peak),
                     "kick_0p14deg_over_2s_peak_ay_g": float(np.abs(yk[:, 0]).max() / G0),
                     "kick_0p14deg_over_2s_peak_ay_cockpit_g": float(np.abs(yk[:, 1]).max() / G0)}
    return out


def pcu_figures(overrides=()):
    """Stall load and no-load rate of the three PCUs (standalone rig), and the take-off rudder
    sweep in the full linkage (thesis Fig. 4.36): PCU force against rudder angle."""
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


def validate(overrides=()) -> dict:
    """Ground validation. The kinematics come from the frictionless sweep (the test's gearing);
    the static sweep figures from the sweep with the friction of Fig. 4.11 distributed.
    Logs one line (INFO) per test as it starts."""
    log.info("  validate: static sweep, frictionless (kinematics, 60 s)")
    sweep = run_static_sweep(overrides)
    log.info("  validate: static sweep with the Fig. 4.11 friction")
    sweep_f = run_static_sweep_friction(overrides)
    kin = kinematic_figures(sweep)
    log.info("  validate: sec. 4.4.2 stick-slip rig (30 s)")
    rig = stick_slip_simple()
    releases = {}
    log.info("  validate: pedal releases at 1/3 and 2/3 (Table 4.11)")
    release_figures = run_pedal_release(overrides, releases)
    log.info("  validate: Dutch roll of the linearized closed loop, yaw damper off and on")
    out = {"kinematic_gradient_deg_per_in": kin["gradient_deg_per_in"],
           "kinematics": kin,
           "kinematics_with_friction": kinematic_figures(sweep_f),
           "static_sweep": static_sweep_figures(sweep_f),
           "static_sweep_frictionless": static_sweep_figures(sweep),
           "pedal_release": release_figures,
           "dutch_roll": dutch_roll_figures(),
           "stick_slip_simple": stick_slip_figures(rig),
           "targets": TARGETS}
    log.info("  validate: PCU stall load and rate; take-off rudder sweep (Fig. 4.36)")
    out["pcu"], takeoff = pcu_figures(overrides)
    log.info("  validate: 0.5 deg rudder steps, aircraft alone")
    steps = rudder_step_figures()
    out["rudder_step_0p5deg_peak_ay_g"] = steps["yaw_kick"]["peak_ay_g"]
    out["rudder_step_0p5deg_jolt_ay_g"] = steps["yaw_kick"]["jolt_ay_g"]
    out["rudder_step_0p5deg_jolt_ay_cockpit_g"] = steps["yaw_kick"]["jolt_ay_cockpit_g"]
    out["rudder_step_for_0p01g_deg"] = steps["yaw_kick"]["step_for_0p01g_deg"]
    out["rudder_step_0p5deg"] = steps
    out["checks"] = check_figures(out)
    return out, {"static_sweep": sweep, "static_sweep_friction": sweep_f, "releases": releases,
                 "rudder_sweep_takeoff": takeoff}


def stick_slip_figures(rig: dict) -> dict:
    """Sec. 4.4.2 rig: slip count, period between slips, the spring force at the first slip start
    (breakaway) and the creep before it, with the closed-form Coulomb figures beside."""
    p = rig["params"]
    t0, period, n = coulomb_stick_slip(p.static_force, p.dynamic_force, WEIGHT_1N_KG, 1.0, 0.1,
                                       float(rig["t"][-1]))
    b = breakaway(rig)
    return {"cycles": int(rig["cycles"]), "period_s": stick_slip_period(rig),
            "breakaway_force_N": b["force_N"], "breakaway_time_s": b["t_s"],
            "creep_before_breakaway_m": b["creep_m"],
            "max_stiction_deformation_m": p.max_stiction_deformation,
            "peak_slip_velocity_m_per_s": float(np.max(rig["v"])),
            "closed_form": {"cycles": n, "period_s": period, "breakaway_time_s": t0},
            "closed_form_cycles": n, "closed_form_period_s": period,
            "static_force_N": p.static_force,
            "steps": int(rig["steps"]), "derivative_evals": int(rig["derivative_evaluations"])}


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


def write_outputs(figures: dict, runs: dict, out_dir) -> list:
    """The validation's plots and ``validation.json`` in ``out_dir``; returns the paths."""
    import json
    from pathlib import Path
    out = Path(out_dir)
    files = [plots.static_sweep(runs["static_sweep_friction"], figures["static_sweep"],
                                out / "static_sweep.png"),
             plots.kinematics(runs["static_sweep"], figures["kinematics"],
                              TARGETS["kinematic_gradient_deg_per_in"], out / "kinematics.png"),
             plots.pcu_force_vs_rudder(runs["rudder_sweep_takeoff"],
                                       out / "pcu_force_vs_rudder.png"),
             plots.pedal_release({"1/3 deflection": runs["releases"]["one_third"],
                                  "2/3 deflection": runs["releases"]["two_thirds"]}, 1.5,
                                 out / "pedal_release.png")]
    outputs.write_text(out, "validation.json", json.dumps(jsonable(figures), indent=2))
    return [Path(f) for f in files] + [out / "validation.json"]
