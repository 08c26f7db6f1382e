"""The next test, end to end on a synthetic case (issue 24, item 4).

1. A static_sweep record with joint friction hidden at a location the static sweep cannot tell
   from others (a member of a group of the calibrated static_sweep isolability table; the pedal
   by default, the issue's own case), diagnosed alone.
2. Its report's ``next_test`` (a named maneuver, or a designed pedal profile on the ground rig
   written as ``next_test.yaml``) synthesized with the same hidden friction (another seed).
3. Both records diagnosed together (``workflow.run_diagnosis([rec1, rec2])``): does the set
   collapse to the truth, or to an honest set of at most two holding it?

    PYTHONPATH=$PWD .venv/bin/python scripts/next_test_demo.py --out DIR [--location pedal]
        [--static-N 12] [--seed 3] [--workers 1]

Writes (through ``runtime.outputs``) DIR/rec1_static_sweep.csv, DIR/first/ (the first diagnosis,
with next_test.yaml and next_test.png when designed), DIR/rec2_next_test.csv, DIR/joint/ (both
records) and DIR/next_test_demo.json (the outcome and the simulation counts); prints a summary.
"""
import argparse
import logging
import sys
from pathlib import Path

from yaw_drake.diagnose import decide, next_test
from yaw_drake.diagnose.synth import synth
from yaw_drake.diagnose.workflow import Options, run_diagnosis
from yaw_drake.errors import InputError
from yaw_drake.jsonable import jsonable
from yaw_drake.runtime import outputs


def ambiguous_locations(calibration) -> list:
    """Friction locations the calibrated static_sweep table puts in a group of more than one."""
    iso = calibration["maneuvers"]["static_sweep"]["isolability"]
    return [k.split("@")[1] for g in iso["groups"] if len(g) > 1 for k in g
            if k.startswith("joint_friction@")]


def friction_entry(rep):
    return next((e for e in rep["missing_effects"] + rep["partial_effects"]
                 if e["name"] == "joint_friction"), None)


def outcome(rep, truth) -> dict:
    e = friction_entry(rep)
    if e is None:
        return {"verdict": rep["verdict"], "named": None, "set": [], "holds_truth": False,
                "collapsed": False, "honest": False}
    s = next_test.members(e)
    return {"verdict": rep["verdict"], "named": e["key"], "size_N": e["size"],
            "interval_95": e["interval_95"], "location_set": e.get("location_set"),
            "ambiguity_set": e.get("ambiguity_set"), "set": s,
            "location_confidence": e.get("location_confidence"),
            "holds_truth": truth in s, "collapsed": s == [truth],
            "honest": truth in s and len(s) <= 2,
            "others": [x["key"] for x in rep["missing_effects"] + rep["partial_effects"]
                       if x is not e]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--location", default="pedal")
    ap.add_argument("--static-N", type=float, default=12.0, dest="static_n")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    for name in ("distributed", "matplotlib", "numexpr"):
        logging.getLogger(name).setLevel(logging.WARNING)
    cal = decide.load_calibration()
    locs = ambiguous_locations(cal)
    if a.location not in locs:
        raise InputError("--location", f"{a.location!r}: the static sweep tells it apart (its "
                                       f"ambiguous friction locations: {', '.join(locs)})")
    out = Path(a.out)
    truth = f"joint_friction@{a.location}"
    hide = f"joint_friction:static_N={a.static_n:g},location={a.location}"
    rec1, _ = synth("static_sweep", out / "rec1_static_sweep.csv", hides=[hide], seed=a.seed)
    opts = Options(workers=a.workers, progress=True)
    r1 = run_diagnosis([str(rec1)], out / "first", opts)
    first = outcome(r1.report, truth)
    nt = r1.report["next_test"]
    result = {"truth": truth, "hidden": hide, "seed": a.seed, "first": first,
              "first_model_runs": r1.report["cost"]["model_runs"], "next_test": None}
    if nt is None or nt["kind"] is None:
        result["note"] = "no next test: " + (nt["reason"] if nt else "no set remained")
    else:
        test = nt["scenario_file"] if nt["kind"] == "designed" else nt["maneuver"]
        rec2, _ = synth(test, out / "rec2_next_test.csv", hides=[hide], seed=a.seed + 1)
        r2 = run_diagnosis([str(rec1), str(rec2)], out / "joint", opts)
        result.update({
            "next_test": {k: nt[k] for k in ("kind", "maneuver", "scenario_file", "members",
                                             "separates", "inseparable",
                                             "min_distance_thresholds", "reason", "cost")},
            "joint": outcome(r2.report, truth),
            "joint_model_runs": r2.report["cost"]["model_runs"],
            "joint_next_test": (None if r2.report["next_test"] is None else
                                {k: r2.report["next_test"][k] for k in ("kind", "maneuver",
                                                                        "members", "cost")})})
    outputs.write_json(out, "next_test_demo.json", jsonable(result), indent=2)
    print(f"truth {truth} ({hide}, seed {a.seed})")
    print(f"first (static sweep): {first['verdict']}, named {first['named']}, set "
          f"{first['set']} ({result['first_model_runs']} model runs)")
    if result["next_test"] is None:
        print(result["note"])
        return 0
    n = result["next_test"]
    print(f"next test: {n['kind']} {n['maneuver'] or n['scenario_file']}; separates "
          f"{len(n['separates'])} pairs, not {n['inseparable']}; "
          f"{n['cost']['simulations']} simulations")
    j = result["joint"]
    print(f"joint (both records): {j['verdict']}, named {j['named']}, set {j['set']} "
          f"({result['joint_model_runs']} model runs"
          + (f", its own next test {result['joint_next_test']['cost']['simulations']} "
             f"simulations" if result["joint_next_test"] else "") + ")")
    print(f"collapsed to the truth: {j['collapsed']}; honest set of <= 2 holding it: "
          f"{j['honest']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
