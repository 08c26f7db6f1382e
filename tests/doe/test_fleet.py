"""The fleet study end to end on a tiny case (yaw_drake.doe.fleet): a survey Monte Carlo of
the fleet's distributions, the threshold, an allocation of limits on a metamodel and a fresh
verification Monte Carlo at those limits, counted again here from the stores; resumed, it
computes nothing and says the same; bad input is exit 2 with one line."""
import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from yaw_drake import cli
from yaw_drake.doe import reliability
from yaw_drake.doe.runner import run_study
from .doe_helpers import dask_client  # noqa: F401 (fixture)

# pedal_kick over 0.3 s: the rudder's difference from the rigid twin grows with the summing
# clearance (about 0.6 deg per mm of gap); worn rod ends go past the threshold, new ones do not
TINY_FLEET = """\
description: tiny fleet study
scenario: pedal_kick
set: ["rods.summing=!RodEndClearance {}", "simulation.duration_s=0.3"]
reference:
  set: ["rods.summing=!RigidConnection {}"]
  per_run: true            # each run's twin has its own feel damping: the gap's effect alone
design: {type: latin_hypercube, samples: 30, seed: 3}
factors:
  - name: summing_clearance
    paths: [rods.summing.clearance_m]
    unit: m
    fleet:
      new: {type: uniform, low: 2.0e-5, high: 8.0e-5}
      wear: {type: lognormal, median: 2.0e-5, p95: 5.0e-5}
      limit: {side: upper, from: 2.6e-4, floor: 5.0e-5, unit: in}
  - name: feel_damping
    paths: [feel.damping_N_s_per_m]
    unit: N*s/m
    fleet: {new: {type: uniform, low: 150.0, high: 300.0}}
responses:
  - {max_abs_difference: {signal: rudder_deg, after_s: 0.15}}
objective: max_abs_difference_rudder_deg
fleet:
  response: max_abs_difference_rudder_deg
  two_sided: false
  threshold: {value: THRESHOLD}
  target_p: 0.25
  refine: {samples: 0, rounds: 0}
  verify: {samples: 20, rounds: 1, pass_probability: 0.9}
  sobol: {bootstrap: 20}
"""
THRESHOLD = 0.06      # deg


def rows(path):
    return [r for r in pq.read_table(path).to_pylist()]


def write(tmp_path, text=TINY_FLEET, **subs):
    text = text.replace("THRESHOLD", str(subs.get("threshold", THRESHOLD)))
    for a, b in subs.get("replace", []):
        text = text.replace(a, b)
    p = tmp_path / "fleet_tiny.yaml"
    p.write_text(text)
    return p


def test_fleet_study_counts_allocates_verifies_and_resumes(tmp_path, dask_client):  # noqa: F811
    study, out = write(tmp_path), tmp_path / "out"
    res = run_study(str(study), out, client=dask_client, progress=False)
    s = res["summary"]
    r, a = s["reliability"], s["allocation"]
    assert set(res) >= {"runs_total", "runs_done", "runs_succeeded", "runs_computed_now",
                        "results_path"} and res["runs_total"] == 50
    assert s["kick_deg_max"] >= s["kick_deg_min"]
    assert set(r) >= {"response", "threshold", "p_exceed", "ci95", "runs", "method"}
    # the survey's P is the exceedances counted in its store, with the exact interval
    survey = [x for x in rows(out / "survey" / "results.parquet") if x["status"] == "done"]
    y = np.array([x["max_abs_difference_rudder_deg"] for x in survey])
    k = int((y > THRESHOLD).sum())
    assert r["runs"] == len(survey) == 30 and r["exceedances"] == k
    assert r["p_exceed"] == pytest.approx(k / 30)
    assert r["ci95"] == pytest.approx(list(reliability.binomial_ci(k, 30)))
    assert 0 < k < 30, "the tiny case must straddle its threshold"
    # worn rod ends past the threshold: the allocation tightens the clearance limit
    t = a["tolerances"]["summing_clearance"]
    assert set(t) >= {"from", "to"} and 5.0e-5 <= t["to"] < t["from"] == 2.6e-4
    assert a["target_p"] == 0.25 and set(s["sobol"]) == {"summing_clearance", "feel_damping"}
    for d in s["sobol"].values():
        assert d["S1_ci95"][0] <= d["S1"] <= d["S1_ci95"][1]
    assert s["sobol"]["summing_clearance"]["ST"] > s["sobol"]["feel_damping"]["ST"]
    # the verification is a fresh Monte Carlo at the allocated limit, counted again here
    v = a["verified"]
    ver = [x for x in rows(out / "verify_1" / "results.parquet") if x["status"] == "done"]
    yv = np.array([x["max_abs_difference_rudder_deg"] for x in ver])
    assert v["runs"] == len(ver) == 20 and v["exceedances"] == int((yv > THRESHOLD).sum())
    assert v["ci95"] == pytest.approx(list(reliability.binomial_ci(v["exceedances"], 20)))
    assert v["passed"] == (v["ci95"][1] < 0.25)
    surveyed = {x["hash"] for x in survey}
    assert not surveyed & {x["hash"] for x in ver}
    # the worn parts are gone: no verified clearance beyond the limit plus one interval's wear
    c = np.array([x["summing_clearance"] for x in ver])
    assert c.max() < t["to"] + 2.0e-4 and np.median(c) < np.median(
        [x["summing_clearance"] for x in survey])
    page = (out / "fleet_report.html").read_text()
    assert "maintenance manual" in page and "in force" in page and "<img" in page
    assert json.loads((out / "fleet_summary.json").read_text())["allocation"]["target_p"] == 0.25
    again = run_study(str(study), out, client=dask_client, progress=False)
    assert again["runs_computed_now"] == 0
    assert again["summary"]["allocation"]["tolerances"] == a["tolerances"]


@pytest.mark.parametrize("edit, where", [
    (("response: max_abs_difference_rudder_deg\n  two", "response: kick_deg\n  two"),
     "fleet.response"),
    (("samples: 20, rounds: 1", "samples: 5, rounds: 1"), "fleet.verify.samples"),
    (("floor: 5.0e-5", "floor: 3.0e-4"), "fleet.limit.floor"),
])
def test_bad_fleet_input_is_one_line_and_exit_2(tmp_path, capsys, edit, where):
    study = write(tmp_path, replace=[edit])
    code = cli.main(["doe", "--study", str(study), "--out", str(tmp_path / "o"), "--json"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and where in err[0]
    assert not (tmp_path / "o").exists()
