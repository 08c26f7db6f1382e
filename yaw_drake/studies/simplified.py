"""The simplified plant (thesis App. E, ``plant: !TwoMassLinkage``) beside the full linkage.

The thesis' Figs. E.6-E.8 repeat sec. 4.4's kinematic, static and dynamic tests on its
simplified model to show that it reproduces the detailed one. Here the same scenarios run on
both plants and every figure is reported side by side with the difference:

* the ground tests of ``validate`` (kinematic gradient, static sweep figures with the Fig. 4.11
  friction, pedal release at 1/3 and 2/3), the full model's runs reused;
* the linearized closed-loop Dutch roll, yaw damper off and on (cruise and the yaw-kick case);
* the kick responses of the chapter 5 scenarios (``model/kick.py``): ``ch5_kick`` (the
  thesis' two-step replay, each plant with its own step 1) and ``ch5_kick_closed_loop``, each
  against its twin without clearance and stiction on the same plant (``kick.run_kick``): the
  objective of T:2866-2868, onset, rise, amplitude, rest-angle change, peak rates, feel
  energies, lateral accelerations (``CH5_KEYS``), with the with-runs' rudder difference between
  the plants.

Like for like, the simplified plant takes the scenario's own rod-end clearances
(``backlash: !ClearanceLaw {}``, ``LIKE_FOR_LIKE``); App. E's dead bands (``!DeadBands``, the
variant's default) are reported too, against the same full-model figures (``app_e_dead_bands``).
Limits: kinematics within 3 %, everything else within 10 % (``LIMITS_PCT``); a figure whose
full-model value is 0 is compared in absolute terms (``ABS_TOL``).
"""
import logging

import numpy as np

from ..model.config import load_scenario
from ..model.build_simplified import LIKE_FOR_LIKE, two_mass_index
from ..model.kick import kick_config, run_kick
from ..plots.simplified import side_by_side
from . import validate as v
from .yaw_damper import linearized_dutch_roll

log = logging.getLogger(__name__)

APP_E = "plant=!TwoMassLinkage {}"
LIMITS_PCT = {"kinematic_gradient_deg_per_in": 3.0, "gradient_deg_per_in": 3.0,
              "full_travel_gradient_deg_per_in": 3.0}
DEFAULT_LIMIT_PCT = 10.0
ABS_TOL = {"overshoot_deg": 0.05}
CH5_SCENARIOS = ("ch5_kick", "ch5_kick_closed_loop")
SUMMING_RIGID = "rods.summing=!RigidConnection {}"
SUMMING_RIGID_SCENARIO = "ch5_kick_closed_loop"
CH5_KEYS = ("kick_objective_deg", "kick_onset_s", "kick_rise_s", "kick_amplitude_deg",
            "kick_peak_time_s", "offset_deg", "rest_angle_change_deg", "kick_2s_step_deg",
            "peak_rudder_rate_degps", "peak_kick_rate_degps", "feel_energy_J",
            "secondary_feel_energy_J", "peak_ay_cg_g", "peak_ay_cockpit_g", "loop_peak_ay_cg_g")


def ground(overrides=()):
    """The ground figures of ``validate`` on a plant (``overrides`` choose it). Returns
    (figures, runs) with the keys of ``validate``'s JSON and its runs."""
    sweep = v.run_static_sweep(overrides)
    sweep_f = v.run_static_sweep_friction(overrides)
    releases = {}
    kin = v.kinematic_figures(sweep)
    figs = {"kinematic_gradient_deg_per_in": kin["gradient_deg_per_in"], "kinematics": kin,
            "static_sweep": v.static_sweep_figures(sweep_f),
            "pedal_release": v.run_pedal_release(overrides, releases)}
    return figs, {"static_sweep": sweep, "static_sweep_friction": sweep_f, "releases": releases}


def dutch_roll(overrides=()):
    """The linearized closed-loop Dutch roll (``validate.dutch_roll_figures``) on a plant."""
    out = {f"yd_{yd}": linearized_dutch_roll("cruise", yd, overrides) for yd in ("off", "on")}
    out["yaw_kick_case"] = {f"yd_{yd}": linearized_dutch_roll("yaw_kick", yd, overrides)
                            for yd in ("off", "on")}
    return out


def ch5_kick(name, overrides=()):
    """``kick.run_kick`` of the chapter 5 scenario ``name`` on a plant (``overrides`` choose it):
    the run_kick output (runs and responses), each run logging its simulated time."""
    return run_kick(load_scenario(name, overrides=list(overrides)), progress=True)


def ch5_figures(out) -> dict:
    """The kick responses of ``CH5_KEYS`` of a ``run_kick`` output, with its runs' costs
    (``steps``/``derivative_evals`` summed over step 1, the twin and the with-run)."""
    resp = out["responses"]
    figs = {k: float(resp[k]) for k in CH5_KEYS if k in resp}
    runs = [r for r in (out["with_run"], out["without_run"], out["step1_run"]) if r is not None]
    figs["steps"] = int(sum(r.steps for r in runs))
    figs["derivative_evals"] = int(sum(r.derivative_evals for r in runs))
    return figs


def summing_gap(res, at_s) -> dict:
    """Where the summing clearance (the full model's ``rods.summing``; the two-mass plant's aft
    dead band) sits in ``res`` at ``at_s`` and at the end, in mm of pedal-equivalent travel:
    its upstream side (the aft quadrant; M2), its downstream side (the torque tube; the dead
    band's output, G2 y2 the PCU command without the yaw damper) and half its width.

    The full model's torque tube is a body: friction can hold it anywhere in the gap and the
    secondary feel unit on it can creep it back (the ch. 5 kick). The two-mass plant's dead band
    has no mass behind it: its output is dz(x2) of M2's position alone, 0 while |x2| is inside
    the half-width, so it keeps no offset of its own."""
    sc = res.scenario
    t = np.asarray(res.t)
    out = {}
    if "q:aft_mass" in res.signals:
        k = two_mass_index(sc).kin
        half = 0.5 * k.aft_play_m / k.aft_per_pedal
        up = np.asarray(res["q:aft_mass"]) / k.aft_per_pedal
        down = np.sign(up) * np.maximum(np.abs(up) - half, 0.0)
    else:
        g = sc.linkage.gains_per_pedal_m()
        up = np.asarray(res["q:aft_quadrant_pivot"]) / g["aft_quadrant_pivot"]
        down = np.asarray(res["q:torque_tube_pivot"]) / g["torque_tube_pivot"]
        c = getattr(sc.rods.summing, "clearance_m", 0.0)
        half = 0.5 * c / (g["aft_quadrant_pivot"] * sc.linkage.aft_rod_radius_m)
    for label, when in (("after", at_s), ("end", t[-1])):
        out[f"upstream_pedal_mm_{label}"] = 1e3 * float(np.interp(when, t, up))
        out[f"downstream_pedal_mm_{label}"] = 1e3 * float(np.interp(when, t, down))
    out["half_gap_pedal_mm"] = 1e3 * float(half)
    return out


def rudder_difference(full, simp) -> dict:
    """Max and RMS |rudder(simplified) - rudder(full)| (deg) over the full run's times."""
    d = np.abs(np.interp(full.t, simp.t, simp["rudder_deg"]) - full["rudder_deg"])
    return {"max_deg": float(d.max()), "rms_deg": float(np.sqrt(np.mean(d * d))),
            "full_peak_deg": float(np.abs(full["rudder_deg"]).max())}


def compare(full, simp, path="") -> dict:
    """Each number in ``full`` (a nested dict) beside the same key of ``simp``: full,
    simplified, difference, difference_pct, limit_pct, within."""
    out = {}
    for key, f in full.items():
        if key not in simp:
            continue
        s, name = simp[key], f"{path}.{key}" if path else key
        if isinstance(f, dict):
            sub = compare(f, s, name)
            if sub:
                out[key] = sub
        elif isinstance(f, (int, float)) and not isinstance(f, bool) and key not in (
                "steps", "derivative_evals"):
            limit = LIMITS_PCT.get(key, DEFAULT_LIMIT_PCT)
            diff = float(s) - float(f)
            pct = 100.0 * diff / abs(f) if f != 0 else None
            within = abs(pct) <= limit if pct is not None else abs(diff) <= ABS_TOL.get(key, 1e-9)
            out[key] = {"full": float(f), "simplified": float(s), "difference": diff,
                        "difference_pct": pct, "limit_pct": limit, "within": bool(within)}
    return out


def outside(comparison, path="") -> list:
    """The keys (dotted paths) of a ``compare`` table that are not within their limit."""
    bad = []
    for key, item in comparison.items():
        name = f"{path}.{key}" if path else key
        if "within" in item:
            if not item["within"]:
                bad.append(name)
        else:
            bad += outside(item, name)
    return bad


COMPARED = ("kinematic_gradient_deg_per_in", "kinematics", "static_sweep", "pedal_release",
            "dutch_roll") + CH5_SCENARIOS

NOTES = {
    "dutch_roll.yd_on": "the full model's yaw damper pushes against stuck friction on both "
    "sides of the mixer (input link downstream, torque tube and aft quadrant upstream) through "
    "rods of 2e7 N/m; the two-mass plant lumps the aft quadrant and the torque tube rigidly in "
    "M2, so its upstream side is stiffer and more of the yaw-damper stroke reaches the PCU. "
    "Each friction alone gives the same damping on both plants (cruise, damper on: input link "
    "alone 0.039 / 0.039, summing alone 0.444 / 0.450); aft cable + input link: 0.289 / 0.335",
    "ch5_kick": "the full model's kick is the torque tube's slow return through the summing "
    "clearance: when the pedal motion ends (4 s) it sits 0.335 mm of pedal-equivalent travel "
    "ahead of the aft quadrant (the half gap is 0.334 mm), held there by friction, and creeps "
    "back 0.22 mm by 20 s under the secondary feel unit on it (summing_gap). The two-mass plant "
    "has no body behind its aft dead band: the band's output is dz(x2) of M2 alone, 0 while M2 "
    "(0.30 mm) is inside the half-width, so the clearance leaves no offset (0.004 against 0.161 "
    "deg) and nothing creeps back. Likewise the primary feel unit is on M1, the pedal side of "
    "rods.front, where the full model's sits on the forward quadrant 0.115 mm beyond it (the "
    "front half gap): its energy is 94 % lower. With the summing clearance rigid on both plants "
    "(summing_clearance_rigid) the offset agrees within 3 % and the objective within 10 %, the "
    "kick proper not (amplitude -0.011 against -0.024 deg: a 0.25 s transient right after the "
    "pedal stops on the full model, an 8 s creep on the two-mass one; not explained here)",
    "ch5_kick_closed_loop": "as ch5_kick (the same clearance, the same mechanism)",
    "kinematic_gradient_deg_per_in (app_e_dead_bands)": "App. E's front dead band is 0.87 mm of "
    "pedal and the aft one 0.64 mm of pedal-equivalent travel: 1.5 mm of a +-4 mm window "
    "(rudder +-1 deg) does not move the rudder. The full model's scenarios have rigid rods",
}


def simplified_validation(full: dict, full_runs: dict, overrides=(), with_app_e=True,
                          summing_rigid=True):
    """The ``simplified_model`` entry of ``validate --json`` and the runs behind it. ``full``:
    the full model's ``validate`` figures, ``full_runs`` its runs (reused, not rerun).
    ``summing_rigid``: also the closed-loop ch. 5 kick with the summing clearance rigid on both
    plants (``summing_clearance_rigid``: what is left when the clearance the two-mass plant
    cannot hold is gone; ``summing_gap`` says why it cannot)."""
    ov = list(overrides)
    log.info("simplified model: ground tests (ClearanceLaw: the scenario's clearances)")
    figs, runs = ground(ov + [LIKE_FOR_LIKE])
    log.info("simplified model: linearized Dutch roll")
    figs["dutch_roll"] = dutch_roll(ov + [LIKE_FOR_LIKE])
    full, gaps = dict(full), {}
    for name in CH5_SCENARIOS:
        log.info("simplified model: %s on both plants, each with its twin", name)
        f_out, s_out = ch5_kick(name, ov), ch5_kick(name, ov + [LIKE_FOR_LIKE])
        full[name], figs[name] = ch5_figures(f_out), ch5_figures(s_out)
        runs.update({name: s_out["with_run"], f"full_{name}": f_out["with_run"]})
        figs[f"{name}_rudder_difference"] = rudder_difference(f_out["with_run"], s_out["with_run"])
        after = kick_config(load_scenario(name, overrides=ov)).after_s
        gaps[name] = {"full": summing_gap(f_out["with_run"], after),
                      "simplified": summing_gap(s_out["with_run"], after)}
    table = compare({k: full[k] for k in COMPARED}, figs)
    out = {"plant": LIKE_FOR_LIKE.split("=", 1)[1], **figs,
           **{f"{name}_full_model": full[name] for name in CH5_SCENARIOS},
           "comparison": table, "outside_limits": outside(table), "notes": NOTES,
           "summing_gap": gaps}
    if summing_rigid:
        log.info("simplified model: %s with the summing clearance rigid, both plants",
                 SUMMING_RIGID_SCENARIO)
        rigid = ov + [SUMMING_RIGID]
        f_out = ch5_kick(SUMMING_RIGID_SCENARIO, rigid)
        s_out = ch5_kick(SUMMING_RIGID_SCENARIO, rigid + [LIKE_FOR_LIKE])
        f, s = ch5_figures(f_out), ch5_figures(s_out)
        t = compare(f, s)
        out["summing_clearance_rigid"] = {
            "scenario": SUMMING_RIGID_SCENARIO, "override": SUMMING_RIGID, "full": f,
            "simplified": s, "comparison": t, "outside_limits": outside(t)}
    if with_app_e:
        log.info("simplified model: ground tests with App. E's dead bands")
        app_e, app_runs = ground(ov + [APP_E])
        t = compare({k: full[k] for k in app_e}, app_e)
        out["app_e_dead_bands"] = {"plant": APP_E.split("=", 1)[1], **app_e, "comparison": t,
                                   "outside_limits": outside(t)}
        runs["app_e"] = app_runs
    return out, runs


def write_simplified_outputs(runs: dict, simplified: dict, out_dir) -> list:
    """``simplified_vs_full.png`` (and, with App. E's dead bands run, its own picture) in
    ``out_dir``: each curve of both plants and the difference (``plots.simplified``).
    ``runs``: the full model's validation runs, ``simplified``: ``simplified_validation``'s."""
    from pathlib import Path
    out = Path(out_dir)
    rel, srel = runs["releases"], simplified["releases"]
    files = [side_by_side([
        ("kinematics", "", runs["static_sweep"], simplified["static_sweep"]),
        ("static_sweep", "", runs["static_sweep_friction"], simplified["static_sweep_friction"]),
        ("release", "1/3", rel["one_third"], srel["one_third"]),
        ("release", "2/3", rel["two_thirds"], srel["two_thirds"]),
        *[("ch5", name, simplified[f"full_{name}"], simplified[name]) for name in CH5_SCENARIOS]],
        out / "simplified_vs_full.png")]
    app = simplified.get("app_e")
    if app:
        files.append(side_by_side([
            ("kinematics", "", runs["static_sweep"], app["static_sweep"]),
            ("static_sweep", "", runs["static_sweep_friction"], app["static_sweep_friction"]),
            ("release", "1/3", rel["one_third"], app["releases"]["one_third"])],
            out / "simplified_app_e_dead_bands_vs_full.png",
            "Simplified with App. E's dead bands vs full model (rigid rods)"))
    return files
