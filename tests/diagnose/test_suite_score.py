"""The diagnosis suite's scoring (diagnose.suite.score, rescore): location claims and the
claims that were wrong, the expected calibration error of the reported probabilities and its
reliability bins, on hand-made results rows; a suite's results.jsonl scored again without
running anything (summary.json, summary.md, reliability.png)."""
import json

import pytest

from yaw_drake.diagnose import decide, effects as E, suite
from yaw_drake.runtime import outputs

CAL = decide.load_calibration()
PEDAL = "joint_friction@pedal"


def spec(i, hidden=(), decoy=None, maneuver="pedal_release"):
    """A results row's spec: ``hidden`` [(key, multiple)] at size 1 (primary parameter)."""
    hs = []
    for key, mult in hidden:
        eff, _, loc = key.partition("@")
        hs.append({"key": key, "effect": eff, "location": loc, "size": 1.0, "multiple": mult,
                   "parameters": {E.EFFECTS[eff].primary(): 1.0}})
    return {"id": i, "seed": i, "maneuver": maneuver, "duration_s": None, "hidden": hs,
            "decoy": decoy, "sets": [], "perturb": 0.03, "noise": 0.01, "size_factor": 2.5}


def entry(key, p, lc=1.0, partial=False, **kw):
    name = key.partition("@")[0]
    e = {"name": name, "key": key, "parameters": {E.EFFECTS[name].primary(): 1.1},
         "interval_95": {E.EFFECTS[name].primary(): [0.9, 1.2]}, "size": 1.0,
         "confidence": p, "ambiguity_set": [key], "alternatives": [], "probability": p,
         "location_confidence": lc, "location_claimed": lc >= 0.9, "location_set": [key],
         "partial": partial}
    e.update(kw)
    return e


def row(s, verdict, named=(), p_none=None):
    post = None if p_none is None else {"models": [], "p_none": p_none, "p_unexplained": 0.0,
                                        "method": "test"}
    return {"spec": s, "verdict": verdict, "named": list(named), "gap_before": 0.01,
            "gap_after": 0.001, "posterior": post, "nuisance": {"assumed": 0.02,
                                                               "source": "calibration"},
            "runs": 10, "wall_s": 1.0}


def test_claims_at_09_right_9_of_10_are_calibrated():
    rows = [row(spec(i, [("valve_friction", 2.0)]), "named", [entry("valve_friction", 0.9)])
            for i in range(9)]
    rows.append(row(spec(9, [("cable_stretch", 2.0)]), "named", [entry("valve_friction", 0.9)]))
    s = suite.score(rows, CAL)
    assert s["probability_n"] == 10
    assert s["probability_calibration_error"] == pytest.approx(0.0, abs=1e-12)
    (full,) = [b for b in s["reliability"] if b["n"]]
    assert (full["lo"], full["hi"], full["n"]) == (0.9, 1.0, 10)
    assert full["p_mean"] == pytest.approx(0.9) and full["right_rate"] == pytest.approx(0.9)
    assert len(s["reliability"]) == suite.BINS
    # the same claims at 1.00 ("confidence 1.00 nearly everywhere"): off by 0.1
    for r in rows:
        r["named"][0]["probability"] = 1.0
    assert suite.score(rows, CAL)["probability_calibration_error"] == pytest.approx(0.1)


def test_location_claims_and_the_overconfident_one():
    rows = [
        # claimed at the forward cable with 0.95, the pedal hidden: claimed and wrong
        row(spec(0, [(PEDAL, 2.0)]), "named", [entry("joint_friction@forward_cable", 0.9,
                                                     lc=0.95)]),
        # claimed at the pedal: right
        row(spec(1, [(PEDAL, 3.0)]), "named", [entry(PEDAL, 0.9, lc=0.99)]),
        # named with a set, not claimed (0.5): honest, not counted as a claim
        row(spec(2, [(PEDAL, 1.5)]), "named", [entry("joint_friction@summing", 0.9, lc=0.5)]),
        # kind missed: not claimed
        row(spec(3, [(PEDAL, 2.0)]), "none", p_none=0.4),
        # below 1x threshold: not scored for location
        row(spec(4, [(PEDAL, 0.7)]), "named", [entry("joint_friction@aft_cable", 0.9, lc=1.0)]),
        # a kind of one location: not a located effect
        row(spec(5, [("valve_friction", 2.0)]), "named", [entry("valve_friction", 0.9)]),
    ]
    s = suite.score(rows, CAL)
    assert s["location_located_n"] == 4
    assert s["location_claimed_rate"] == pytest.approx(2 / 4)
    assert s["location_claim_n"] == 2
    assert s["location_overconfident_rate"] == pytest.approx(0.5)
    # the row's own location_claimed wins over location_confidence; without either, >= 0.9
    rows[0]["named"][0]["location_claimed"] = False
    assert suite.score(rows, CAL)["location_overconfident_rate"] == 0.0
    del rows[0]["named"][0]["location_claimed"]
    assert suite.score(rows, CAL)["location_claim_n"] == 2
    # no claims at all: 0.0 wrong (the interface), and the claimed rate says the rest
    none_claimed = [rows[2], rows[3]]
    s = suite.score(none_claimed, CAL)
    assert (s["location_claim_n"], s["location_overconfident_rate"],
            s["location_claimed_rate"]) == (0, 0.0, 0.0)


def test_none_verdicts_claim_p_none():
    rows = [row(spec(0), "none", p_none=0.8),                            # clean: right
            row(spec(1, [(PEDAL, 2.0)]), "none", p_none=0.3),           # missed: wrong
            row(spec(2, decoy="feel_damping_high"), "none", p_none=0.6),  # decoy: wrong
            row(spec(3), "none")]                                        # no posterior: skipped
    s = suite.score(rows, CAL)
    assert s["probability_n"] == 3
    # bins 0.3 (0.3, wrong), 0.6 (0.6, wrong), 0.8 (0.8, right): (0.3 + 0.6 + 0.2) / 3
    assert s["probability_calibration_error"] == pytest.approx((0.3 + 0.6 + 0.2) / 3)
    assert [b["n"] for b in s["reliability"]] == [0, 0, 0, 1, 0, 0, 1, 0, 1, 0]


def test_partial_effects_and_old_rows():
    """A partial effect (verdict unexplained) claims at its probability; a row from before the
    posterior falls back to confidence, and a none without a posterior claims nothing."""
    rows = [row(spec(0, [(PEDAL, 2.0)]), "unexplained",
                [entry("joint_friction@summing", 0.7, partial=True)]),
            row(spec(1, decoy="feel_damping_high"), "unexplained",
                [entry("valve_friction", 0.2, partial=True)])]
    old = row(spec(2, [("valve_friction", 2.0)]), "named", [entry("valve_friction", None)])
    old["named"][0]["confidence"] = 1.0
    for k in ("probability", "location_confidence", "location_claimed", "location_set"):
        del old["named"][0][k]
    del old["posterior"], old["spec"]["perturb"], old["spec"]["noise"]
    s = suite.score(rows + [old], CAL)
    assert s["probability_n"] == 3
    assert s["probability_calibration_error"] == pytest.approx((0.3 + 0.2 + 0.0) / 3)
    assert s["isolation_rate_type"] == pytest.approx(0.5)      # partial is not named
    assert (s["perturb"], s["noise"]) == (None, None)          # the old row: other levels
    s = suite.score(rows, CAL)
    assert (s["perturb"], s["noise"]) == (0.03, 0.01)


def test_rescore_writes_the_summary_and_the_reliability_diagram(tmp_path, capsys):
    out = tmp_path / "suite"
    rows = [row(spec(i, [(PEDAL, 2.0)]), "named", [entry(PEDAL, 0.9, lc=0.95)])
            for i in range(3)] + [row(spec(3), "none", p_none=0.7),
                                  {"spec": spec(4), "error": "RunError: x", "wall_s": 1.0}]
    outputs.write_text(out, "results.jsonl", "".join(json.dumps(r) + "\n" for r in rows))
    s = suite.rescore(out)
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["probability_n"] == s["probability_n"] == 4
    assert on_disk["location_claimed_rate"] == 1.0 and on_disk["location_claim_n"] == 3
    assert on_disk["location_overconfident_rate"] == 0.0
    assert (on_disk["perturb"], on_disk["noise"]) == (0.03, 0.01)
    assert on_disk["records_failed"] == [{"id": 4, "error": "RunError: x"}]
    assert on_disk["size_factors"]["pedal_release"] >= 1.0
    assert on_disk["interval_coverage_95"] == 1.0                     # the kept keys
    assert on_disk["parameter_error_median"] == pytest.approx(0.1)
    md = (out / "summary.md").read_text()
    assert "probability calibration error" in md and "location claims wrong" in md
    assert "nuisance 0.03 and noise 0.01" in md
    assert (out / "reliability.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the module's command line: the same, and a folder without results is one line, exit 2
    assert suite.main(["--rescore", str(out)]) == 0
    assert "probability calibration error" in capsys.readouterr().out
    assert suite.main(["--rescore", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "results.jsonl" in err[0]
