"""The discrepancy workflow end to end, on records synth writes here (seeded): what issue 12
must show. Each effect of the vocabulary on two maneuvers at 5x its measured detection
threshold; a clean record; two effects at once; a decoy; random draws; the written report.

Short horizons: pedal_release (3 s), static_sweep (60 s of a slow sweep: cheap steps),
rudder_doublet and kick_and_rest cut to 8 s and 10 s (their thresholds are calibrated at those
lengths). The parameter is checked where the effect was hidden: the named location, or, when
the isolability table cannot separate the locations, the fitted alternative at that location.
"""
import json
import math

import numpy as np
import pytest

# pytest fixtures from the helpers module. Ruff reads a test's parameter of the same name as
# a redefinition of this unused import (F811), hence the noqa on those tests.
from .diagnose_helpers import client, estimate_at, hide_at, run_diagnosis  # noqa: F401 (fixture)
from yaw_drake.model.config import load_scenario
from yaw_drake.diagnose import effects as E

CASES = [  # (candidate, maneuver, record length or None)
    ("joint_friction@summing", "pedal_release", None),
    ("joint_friction@pedal", "static_sweep", None),
    ("rod_end_backlash@input", "pedal_release", None),
    ("rod_end_backlash@summing", "static_sweep", None),   # @front there on the ch5 model:
    # named, but 2.20 mm for 1.74 mm (26 % off); open, see docs/diagnosis.md
    ("cable_stretch", "pedal_release", None),
    ("cable_stretch", "rudder_doublet", 8.0),
    ("valve_deadband", "pedal_release", None),
    ("valve_deadband", "rudder_doublet", 8.0),
    ("valve_friction", "kick_and_rest", 10.0),   # on pedal_release the stick state alone
    # shows, and the gap of a few N more stays near the nuisance floor (reduced 62-64 %)
    ("valve_friction", "rudder_doublet", 8.0),
    ("pcu_support_compliance", "rudder_doublet", 8.0),
    ("pcu_support_compliance", "kick_and_rest", 10.0),
]


def test_cases_cover_the_vocabulary_twice():
    for name in E.VOCABULARY:
        assert len({m for k, m, _ in CASES if E.split_key(k)[0] == name}) >= 2, name


@pytest.mark.slow      # a diagnosis: a minute or more each
@pytest.mark.parametrize("key,maneuver,duration", CASES,
                         ids=[f"{k}-{m}" for k, m, _ in CASES])
def test_each_effect_named_sized_and_added(tmp_path, client, key, maneuver, duration):  # noqa: F811
    hide, placed = hide_at(maneuver, key, 5.0, duration)
    rep, _ = run_diagnosis(tmp_path, client, maneuver, [hide], seed=11, duration=duration)
    assert rep["verdict"] == "named", (rep["verdict"], [c["key"] for c in rep["candidates"][:3]])
    assert len(rep["missing_effects"]) == 1
    named, est = estimate_at(rep, key)
    assert named is not None, [e["key"] for e in rep["missing_effects"]]
    assert key in named["ambiguity_set"] and est is not None
    prim = E.EFFECTS[placed.effect].primary()
    truth = placed.value(prim)
    assert est["parameters"][prim] == pytest.approx(truth, rel=0.25)
    assert rep["gap_reduction"] >= 0.7, (rep["gap_before"], rep["gap_after"])


@pytest.mark.slow
def test_clean_perturbed_noisy_record_names_nothing(tmp_path, client):  # noqa: F811
    rep, truth = run_diagnosis(tmp_path, client, "pedal_release", seed=21, noise=0.003,
                               perturb=0.02)
    assert truth.perturbation and rep["verdict"] == "none" and rep["missing_effects"] == []
    assert rep["gap_after"] == rep["gap_before"]


@pytest.mark.slow
def test_two_effects_both_named_and_the_report_written(tmp_path, client):  # noqa: F811
    a, pa = hide_at("pedal_release", "joint_friction@pedal", 5.0)
    b, pb = hide_at("pedal_release", "valve_deadband", 5.0)
    out = tmp_path / "out"
    rep, _ = run_diagnosis(tmp_path, client, "pedal_release", [a, b], seed=31, out=out)
    assert rep["verdict"] == "named"
    assert {e["name"] for e in rep["missing_effects"]} == {"joint_friction", "valve_deadband"}
    # a pair inside the run budget: baseline, signatures, two rounds, backward pass, intervals
    cost = rep["cost"]
    assert cost["model_runs"] <= cost["budget"]["run_budget"] == 50
    assert cost["budget"]["spent"] == cost["model_runs"]
    # the directory: report with the interface keys, a loadable augmented scenario, plots
    data = json.loads((out / "report.json").read_text())
    for k in ("verdict", "missing_effects", "gap_before", "gap_after", "gap_metric", "windows",
              "candidates", "thresholds", "ambiguity_sets", "isolability"):
        assert k in data
    assert all({"name", "parameters", "confidence", "interval_95"} <= set(e)
               for e in data["missing_effects"])
    assert all({"t0_s", "t1_s", "channel"} <= set(w) for w in data["windows"])
    sc = load_scenario(str(out / "augmented_scenario.yaml"))
    dead = next(e for e in rep["missing_effects"] if e["name"] == "valve_deadband")
    assert sc.actuator.hydraulics.overlap_m == pytest.approx(dead["parameters"]["overlap_m"])
    assert {p.name for p in out.iterdir()} >= {"report.json", "augmented_scenario.yaml",
                                                 "traces_rec.png", "residuals_rec.png",
                                                 "candidates.png"}
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


@pytest.mark.slow
def test_decoy_is_unexplained_not_forced_onto_a_name(tmp_path, client):  # noqa: F811
    base = load_scenario("pedal_release_one_third")
    rep, _ = run_diagnosis(tmp_path, client, "pedal_release", seed=41,
                           sets=[f"feel.breakout_N={base.feel.breakout_N * 1.5!r}"])
    assert rep["verdict"] == "unexplained" and rep["missing_effects"] == []
    assert rep["unexplained_where"]
    assert rep["cost"]["model_runs"] <= 50


@pytest.mark.slow
def test_random_draws_hit_rate(tmp_path, client):  # noqa: F811
    """12 draws from a seed: a detectable candidate of pedal_release, its size log-uniform in
    3-6x its threshold; each record diagnosed in a worker (the suite's record task)."""
    from .diagnose_helpers import threshold_size
    from yaw_drake.diagnose import decide, suite
    entry = decide.load_calibration()["maneuvers"]["pedal_release"]
    keys = sorted(k for k, v in entry["detection_thresholds"].items()
                  if v["detectable"] and k != "pcu_support_compliance")
    rng = np.random.default_rng(2024)
    base = load_scenario("pedal_release_one_third")
    specs = []
    for i in range(12):
        key = keys[int(rng.integers(len(keys)))]
        mult = math.exp(rng.uniform(math.log(3.0), math.log(6.0)))
        eff, loc = E.split_key(key)
        placed = E.at_size(base, eff, loc, mult * threshold_size("pedal_release", None, key))
        specs.append({"id": i, "seed": 100 + i, "maneuver": "pedal_release", "duration_s": None,
                      "decoy": None, "sets": [],
                      "hidden": [{"key": key, "effect": eff, "location": loc, "multiple": mult,
                                  "size": placed.size(base), "parameters": placed.parameters()}]})
    rows = client.gather(client.map(suite.run_record, [(s, str(tmp_path), None) for s in specs],
                                    pure=False))
    right = []
    for r in rows:
        h = r["spec"]["hidden"][0]
        named = [n for n in r.get("named", []) if n["name"] == h["effect"]]
        right.append(r.get("verdict") == "named" and bool(named)
                     and h["key"] in named[0]["ambiguity_set"])
    assert sum(right) >= 11, [(r["spec"]["hidden"][0]["key"], r.get("verdict"),
                               [n["key"] for n in r.get("named", [])]) for r in rows]
