"""The chapter 5 runs side by side (``yaw-drake study ch5 --out DIR``): the kick of each ch. 5
scenario against the thesis' figures, and the sensitivities the thesis leaves open.

Cases (scenario, overrides):

* ``ch5_kick``: Table 5.4 trial 12 in the two-step replay (the thesis' conditions);
* ``ch5_kick_closed_loop``: the same in the closed loop;
* ``ch5_kick_yd_off``: yaw-damper motion removed (Fig. 5.17); ``ch5_kick_gravity``: 1 g down
  instead of the aircraft accelerations (Fig. 5.18);
* ``ch5_kick_input_at_pcu``: the input-mechanism clearance at the torque tube / PCU input rod
  (the earlier placement) instead of the pedal-side rod;
* ``ch5_kick_reference_no_coulomb``: the twin without any friction (the other reading of
  "without nonlinearities");
* ``ch5_kick_feel_damping_*``: the feel units' viscous damper (220 N*s/m at the pedal, an
  assumption with no thesis source) at 0, 110 and 440 N*s/m.

Each finished case is written to ``DIR/<case>.json`` (responses, counts, overrides) with its plot
``DIR/<case>.png`` as it completes; a rerun skips the cases already there with the same
scenario and overrides. ``DIR/summary.json`` holds them all with the thesis' figures beside.
``sets`` (the command's ``--set``) apply to every case, after its scenario and before its own
overrides (so a feel-damping case keeps its damping), all checked before the first run.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np

from ..model.config import load_scenario
from ..jsonable import jsonable
from ..model.linkage import joint_inertias
from ..plots.kick import plot_kick
from ..runtime import outputs
from ..model.kick import KICK_THESIS, feel_energy, run_kick, summary
from ..units import DEG

log = logging.getLogger(__name__)

CASES = {
    "ch5_kick": ("ch5_kick", []),
    "ch5_kick_closed_loop": ("ch5_kick_closed_loop", []),
    "ch5_kick_yd_off": ("ch5_kick_yd_off", []),
    "ch5_kick_gravity": ("ch5_kick_gravity", []),
    "ch5_kick_input_at_pcu": ("ch5_kick_input_at_pcu", []),
    "ch5_kick_reference_no_coulomb": ("ch5_kick", ["kick.keep_coulomb=false"]),
    "ch5_kick_feel_damping_0": ("ch5_kick", ["feel.damping_N_s_per_m=0.0"]),
    "ch5_kick_feel_damping_110": ("ch5_kick", ["feel.damping_N_s_per_m=110.0"]),
    "ch5_kick_feel_damping_440": ("ch5_kick", ["feel.damping_N_s_per_m=440.0"]),
}


def case_overrides(name: str, duration_s: float = None, sets=()) -> list:
    """The --set of case ``name``: the user's, the case's own, its duration."""
    return (list(sets) + list(CASES[name][1])
            + ([f"simulation.duration_s={duration_s}"] if duration_s else []))


def run_case(name: str, out_dir: Path, duration_s: float = None, sets=()) -> dict:
    scenario = CASES[name][0]
    overrides = case_overrides(name, duration_s, sets)
    path = out_dir / f"{name}.json"
    if path.is_file():
        outputs.check(path)      # resume from our own record only (a user's: exit 2)
        done = json.loads(path.read_text())
        if done.get("scenario") == scenario and done.get("overrides") == overrides:
            return done
    sc = load_scenario(scenario, overrides=overrides)
    out = run_kick(sc, progress=True)
    rec = {"case": name, "scenario": scenario, "overrides": overrides,
           "loop": sc.kick.loop, **jsonable(summary(out))}
    with_run, without = out["with_run"], out["without_run"]
    t = np.asarray(with_run.t)
    r_wo = np.interp(t, without.t, without["rudder_deg"])
    inertia = joint_inertias(sc.linkage)["rudder_hinge"]
    rec["plot"] = str(plot_kick(t, with_run["rudder_deg"], r_wo, with_run["rudder_deg"] - r_wo,
                                feel_energy(with_run, sc),
                                0.5 * inertia * (with_run["rudder_rate_degps"] * DEG) ** 2,
                                rec, out_dir / f"{name}.png", title=name,
                                secondary_feel_energy=feel_energy(with_run, sc, "secondary")))
    outputs.write_text(out_dir, path.name, json.dumps(rec, indent=1))
    return rec


def run_study(out_dir, cases=None, duration_s: float = None, sets=()) -> dict:
    """Every case (or ``cases``) into ``out_dir``; returns the summary (also summary.json)."""
    for name in cases or CASES:                  # bad --set: exit 2 before anything runs
        load_scenario(CASES[name][0], overrides=case_overrides(name, duration_s, sets))
    out_dir = Path(out_dir)
    rows = {}
    for name in cases or CASES:
        log.info("ch5: %s", name)
        rows[name] = run_case(name, out_dir, duration_s, sets)
    keys = ("kick_objective_deg", "kick_onset_s", "kick_rise_s", "rest_angle_change_deg",
            "kick_2s_step_deg", "kick_2s_step_end_s", "offset_deg",
            "feel_energy_J", "feel_energy_release_J", "peak_ay_cg_g", "peak_ay_cockpit_g")
    table = {n: {k: r.get(k) for k in keys} for n, r in rows.items()}
    out = {"cases": table, "thesis": KICK_THESIS, "out": str(out_dir)}
    outputs.write_text(out_dir, "summary.json", json.dumps(jsonable(out), indent=1))
    return out
