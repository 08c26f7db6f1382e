"""The posterior (diagnose/posterior.py): probabilities from what each candidate model leaves,
with the nuisance's discrepancy as the likelihood's scale, on hand-made inputs."""
import math

from yaw_drake.diagnose import posterior as P


def raw(models, s=1e-5, allow=2e-5, e0=1e-3):
    return {"records": [{"s": s, "allow": allow, "E0": e0}],
            "models": [{"keys": list(k), "excess": [v]} for k, v in models]}


def test_a_right_effect_far_better_than_the_rest_is_probable_but_not_certain():
    post = P.compute(raw([((), 1e-3), (("joint_friction@pedal",), 1.0e-5),
                          (("joint_friction@summing",), 3e-4), (("valve_deadband",), 5e-4)]))
    assert 0.5 < post["kind"]["joint_friction"] < 1.0
    loc = P.location(post, "joint_friction@pedal")
    assert loc["location_claimed"] and loc["location_set"] == ["joint_friction@pedal"]
    assert post["p_none"] < 1e-6


def test_two_locations_the_data_cannot_tell_share_the_kind_and_are_not_claimed():
    post = P.compute(raw([((), 1e-3), (("joint_friction@pedal",), 1.0e-5),
                          (("joint_friction@forward_cable",), 1.2e-5)]))
    loc = P.location(post, "joint_friction@pedal")
    assert 0.4 < loc["location_confidence"] < 0.7
    assert not loc["location_claimed"]
    assert set(loc["location_set"]) == {"joint_friction@pedal", "joint_friction@forward_cable"}


def test_a_difference_the_nuisance_alone_makes_gives_no_certainty():
    """Delta BIC on 12,000 samples called a 5 % difference of excess certain; here the
    likelihood's scale is the nuisance's residual, and the same difference is a coin toss."""
    post = P.compute(raw([((), 1e-3), (("a@x",), 1.00e-5), (("a@y",), 1.05e-5)]))
    c = P.location(post, "a@x")["location_confidence"]
    assert 0.45 < c < 0.6


def test_nothing_left_to_explain_is_none():
    post = P.compute(raw([((), 0.5e-5), (("joint_friction@pedal",), 0.4e-5)], e0=0.5e-5))
    assert post["p_none"] > 0.5
    assert post["p_unexplained"] < 0.2


def test_what_no_candidate_explains_is_unexplained():
    post = P.compute(raw([((), 1e-3), (("joint_friction@pedal",), 4e-4),
                          (("valve_deadband",), 6e-4)]))
    assert post["p_unexplained"] > 0.9


def test_a_pair_of_one_kind_has_no_prior_and_probabilities_sum_to_one():
    post = P.compute(raw([((), 1e-3), (("a@x",), 1e-4), (("a@x", "a@y"), 1e-6),
                          (("a@x", "b@z"), 2e-5)]))
    assert sum(m["probability"] for m in post["models"]) == __import__("pytest").approx(1.0)
    assert next(m for m in post["models"] if m["keys"] == ["a@x", "a@y"])["probability"] == 0.0


def test_temperature_softens():
    models = [((), 1e-3), (("a@x",), 1.0e-5), (("a@y",), 3.0e-5)]
    hot = P.location(P.compute(raw(models), {"temperature": 10.0}), "a@x")
    cold = P.location(P.compute(raw(models), {"temperature": 1.0}), "a@x")
    assert 0.5 < hot["location_confidence"] < cold["location_confidence"] < 0.95
    # at the assumed nuisance alone the odds would be exp(2 / T)
    assert cold["location_confidence"] < 1 / (1 + math.exp(-2.0))


def test_a_fitted_group_mate_keeps_its_own_excess():
    """The isolability group lends the named effect's excess only to members never fitted: a
    member fitted on a second record that it cannot explain keeps its own (larger) excess."""
    from types import SimpleNamespace as NS
    import numpy as np

    class Prob:
        def gap(self, r):
            return 0.01

        def noise_floor(self):
            return 0.002

    rec = NS(metadata={"maneuver": "static_sweep"}, t=np.array([0.0, 60.0]))
    thr = NS(calibrated_at=0.02, nuisance=0.02)
    cand = {"a@x": {"excess_after": [1e-7, 1e-6]}, "a@y": {"excess_after": [1e-7, 7e-5]}}
    d = NS(nuisance=0.02, records=[rec, rec], thresholds=[thr, thr], excess_before=[9e-5, 7e-5],
           excess_threshold=[1.4e-6, 1.6e-5], problems=[Prob(), Prob()], residuals_before=[{}, {}],
           calibration={}, isolability={"groups": [["a@x", "a@y", "a@z"]]},
           rounds=[{"screened": {}, "candidates": cand, "on_top": [],
                    "current_excess": [9e-5, 7e-5]},
                   {"screened": {"b@w": {"explained_predicted": 0.5}},
                    "candidates": {"c@v": {"excess_after": [0.8e-7, 0.8e-6]}},
                    "on_top": ["a@x"], "current_excess": [1e-7, 1e-6]}],
           model=(("a", "x", 1.0),), excess_after=[0.9e-7, 0.9e-6])
    models = {tuple(m["keys"]): m["excess"] for m in P.inputs(d)["models"]}
    assert models[("a@y",)] == [1e-7, 7e-5]
    assert models[("a@z",)] == [0.9e-7, 0.9e-6]        # never fitted: the named one's
    assert models[("a@x",)] == [0.9e-7, 0.9e-6]
    assert models[("a@x", "c@v")] == [0.8e-7, 0.8e-6]          # round 2: on top of a@x
    assert models[("a@x", "b@w")] == [0.5e-7, 0.5e-6]          # screened only


def test_nothing_fitted_is_not_called_unexplained_nor_certainly_none():
    """Nothing detected: an effect too small to tell keeps its prior share."""
    post = P.compute(raw([((), 1e-3)]))
    assert post["p_unexplained"] < 0.05
    p_sub = (P.PRIOR["single"] + P.PRIOR["pair"]) * P.BELOW_DETECTION
    assert post["p_none"] == __import__("pytest").approx(
        (1 - post["p_unexplained"]) * P.PRIOR["none"] / (P.PRIOR["none"] + p_sub))


def test_a_second_effect_must_explain_more_than_the_first_ones_misfit():
    """On a large gap a right effect leaves (3 F)^2 of it: a second effect taking up a part of
    that does not raise the posterior; one taking up several times the clean scale does."""
    recs = [{"s": 1e-6 + (3 * 0.02) ** 2 * 1e-3, "allow": 1e-5, "E0": 1e-3}]
    kinds = {"joint_friction": ["pedal", "summing"], "rod_end_backlash": ["front", "input"]}
    keys = ["joint_friction@summing", "rod_end_backlash@front"]
    assert not P.adds(recs, keys, [4.0e-6], [2.5e-6], kinds)
    assert P.adds(recs, keys, [4.0e-5], [2.0e-6], kinds)


def test_keys_no_record_can_tell_apart_are_pooled_and_never_claimed():
    """Two frictions one isolability group on the maneuver: their fits' difference is the
    search's and the nuisance's; pooled they share the kind and no location is claimed. A
    key of its own class keeps its own fit."""
    r = raw([((), 1e-3), (("joint_friction@pedal",), 1.0e-5),
             (("joint_friction@forward_cable",), 4.0e-5), (("joint_friction@summing",), 9e-5)])
    r["classes"] = {"joint_friction@pedal": "0", "joint_friction@forward_cable": "0",
                    "joint_friction@summing": "1"}
    post = P.compute(r, {"temperature": 1.0, "location_temperature": 0.3})
    loc = P.location(post, "joint_friction@pedal")
    assert loc["location_confidence"] == __import__("pytest").approx(0.5, abs=0.01)
    assert not loc["location_claimed"]
    assert set(loc["location_set"]) == {"joint_friction@pedal", "joint_friction@forward_cable"}
    unpooled = P.compute(dict(r, classes={}), {"temperature": 1.0, "location_temperature": 0.3})
    assert P.location(unpooled, "joint_friction@pedal")["location_claimed"]
