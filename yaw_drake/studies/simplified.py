"""The simplified plant (thesis App. E, ``plant: !TwoMassLinkage``) beside the full linkage.

The thesis' Figs. E.6-E.8 repeat sec. 4.4's kinematic, static and dynamic tests on its
simplified model to show that it reproduces the detailed one. Here the same scenarios run on
both plants and every figure is reported side by side with the difference:

* the ground tests of ``validate`` (kinematic gradient, static sweep figures with the Fig. 4.11
  friction, pedal release at 1/3 and 2/3), the full model's runs reused;
* the linearized closed-loop Dutch roll, yaw damper off and on (cruise and the yaw-kick case);
* the kick responses of ``kick_and_rest`` (the chapter 5 conditions in one closed loop; the
  chapter 5 scenario of ``studies/kick.py`` is not on this branch): the objective of thesis
  T:2866-2868, max |rudder - rudder of the twin without friction and clearance| after the
  pedal kick, with the rest angle, the peaks and the rudder difference between the plants.

Like for like, the simplified plant takes the scenario's own rod-end clearances
(``backlash: !ClearanceLaw {}``, ``LIKE_FOR_LIKE``); App. E's dead bands (``!DeadBands``, the
variant's default) are reported too, against the same full-model figures (``app_e_dead_bands``).
Limits: kinematics within 3 %, everything else within 10 % (``LIMITS_PCT``); a figure whose
full-model value is 0 is compared in absolute terms (``ABS_TOL``).
"""
import sys

import numpy as np

from ..config import load_scenario
from ..simulate import run
from ..units import G0
from . import validate as v

LIKE_FOR_LIKE = "plant=!TwoMassLinkage {backlash: !ClearanceLaw {}}"
APP_E = "plant=!TwoMassLinkage {}"
LIMITS_PCT = {"kinematic_gradient_deg_per_in": 3.0, "gradient_deg_per_in": 3.0,
              "full_travel_gradient_deg_per_in": 3.0}
DEFAULT_LIMIT_PCT = 10.0
ABS_TOL = {"overshoot_deg": 0.05}
KICK_SCENARIO = "kick_and_rest"
KICK_AFTER_S = 2.0             # the pedal kick of kick_and_rest ends at 2.0 s
REST_AFTER_S = 5.0             # ... and its rudder transient is over by 5 s: the rest
TWIN = ["friction={" + ", ".join(f"{loc}: !NullFriction {{}}" for loc in (
    "forward_cable", "aft_cable", "pedal", "summing", "input_link")) + "}",
    "rods.front=!RigidConnection {}", "rods.summing=!RigidConnection {}",
    "rods.input=!RigidConnection {}"]


def _say(progress, text):
    if progress:
        print(f"simplified model: {text}", file=sys.stderr, flush=True)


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
    from .yaw_damper import linearized_dutch_roll
    out = {f"yd_{yd}": linearized_dutch_roll("cruise", yd, overrides) for yd in ("off", "on")}
    out["yaw_kick_case"] = {f"yd_{yd}": linearized_dutch_roll("yaw_kick", yd, overrides)
                            for yd in ("off", "on")}
    return out


def kick_runs(overrides=(), twin_overrides=TWIN):
    """``kick_and_rest`` and its twin without the nonlinearities, on a plant (resampled 10 ms)."""
    sc = load_scenario(KICK_SCENARIO, overrides=list(overrides))
    twin = load_scenario(KICK_SCENARIO, overrides=list(overrides) + list(twin_overrides))
    return run(sc).resample(0.01), run(twin).resample(0.01)


def kick_figures(res, twin) -> dict:
    """Kick responses of one plant: the thesis objective (T:2866-2868) after the pedal kick,
    when it happens, the same over the rest only (from ``REST_AFTER_S``), the rest angle, the
    peaks; with the run's cost."""
    t, r = res.t, res["rudder_deg"]
    d = np.abs(r - np.interp(t, twin.t, twin["rudder_deg"]))
    after = t > KICK_AFTER_S
    i = int(np.argmax(np.where(after, d, -1.0)))
    rest = t >= REST_AFTER_S
    return {"kick_objective_deg": float(d[i]), "kick_time_s": float(t[i]),
            "objective_in_rest_deg": float(d[rest].max()) if rest.any() else None,
            "rest_rudder_deg": float(r[-1]), "peak_rudder_deg": float(np.abs(r).max()),
            "peak_yaw_rate_radps": float(np.abs(res["yaw_rate_radps"]).max()),
            "peak_ay_g": float(np.abs(res["ay_mps2"]).max() / G0),
            "heading_end_deg": float(np.degrees(res["psi_rad"][-1])),
            "steps": int(res.steps), "derivative_evals": int(res.derivative_evals)}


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
            "dutch_roll", "kick_and_rest")

NOTES = {
    "dutch_roll.yd_on": "the full model's yaw damper pushes against stuck friction on both "
    "sides of the mixer (input link downstream, torque tube and aft quadrant upstream) through "
    "rods of 2e7 N/m; the two-mass plant lumps the aft quadrant and the torque tube rigidly in "
    "M2, so its upstream side is stiffer and more of the yaw-damper stroke reaches the PCU. "
    "Each friction alone gives the same damping on both plants (cruise, damper on: input link "
    "alone 0.039 / 0.039, summing alone 0.444 / 0.450); aft cable + input link: 0.289 / 0.335",
    "kinematic_gradient_deg_per_in (app_e_dead_bands)": "App. E's front dead band is 0.87 mm of "
    "pedal and the aft one 0.64 mm of pedal-equivalent travel: 1.5 mm of a +-4 mm window "
    "(rudder +-1 deg) does not move the rudder. The full model's scenarios have rigid rods",
}


def simplified_validation(full: dict, full_runs: dict, overrides=(), progress=False,
                          with_app_e=True):
    """The ``simplified_model`` entry of ``validate --json`` and the runs behind it. ``full``:
    the full model's ``validate`` figures, ``full_runs`` its runs (reused, not rerun)."""
    ov = list(overrides)
    _say(progress, "ground tests (ClearanceLaw: the scenario's clearances)")
    figs, runs = ground(ov + [LIKE_FOR_LIKE])
    _say(progress, "linearized Dutch roll")
    figs["dutch_roll"] = dutch_roll(ov + [LIKE_FOR_LIKE])
    _say(progress, f"{KICK_SCENARIO} on both plants, with the twins")
    full_kick, full_twin = kick_runs(ov)
    simp_kick, simp_twin = kick_runs(ov + [LIKE_FOR_LIKE])
    figs["kick_and_rest"] = kick_figures(simp_kick, simp_twin)
    full = dict(full, kick_and_rest=kick_figures(full_kick, full_twin))
    runs.update(kick_and_rest=simp_kick, full_kick_and_rest=full_kick)
    table = compare({k: full[k] for k in COMPARED}, figs)
    out = {"plant": LIKE_FOR_LIKE.split("=", 1)[1], **figs,
           "kick_and_rest_full_model": full["kick_and_rest"],
           "kick_and_rest_rudder_difference": rudder_difference(full_kick, simp_kick),
           "comparison": table, "outside_limits": outside(table),
           "notes": NOTES, "kick_scenario": KICK_SCENARIO + " (the chapter 5 scenario is not "
           "on this branch)"}
    if with_app_e:
        _say(progress, "ground tests with App. E's dead bands")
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
    from ..plots.simplified import side_by_side
    out = Path(out_dir)
    rel, srel = runs["releases"], simplified["releases"]
    files = [side_by_side([
        ("kinematics", "", runs["static_sweep"], simplified["static_sweep"]),
        ("static_sweep", "", runs["static_sweep_friction"], simplified["static_sweep_friction"]),
        ("release", "1/3", rel["one_third"], srel["one_third"]),
        ("release", "2/3", rel["two_thirds"], srel["two_thirds"]),
        ("kick_and_rest", "", simplified["full_kick_and_rest"], simplified["kick_and_rest"])],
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
