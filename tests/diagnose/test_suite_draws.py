"""The diagnosis suite's draws (diagnose.suite, diagnose.decoys): decoys only where the
maneuver can show them, hidden effects at a detectable location, deterministic by seed, and
the scoring of a hand-made set of rows."""
from yaw_drake.model.config import load_scenario
from yaw_drake.diagnose import decide, suite
from yaw_drake.diagnose.decoys import DECOYS, applicable, visible_decoys


def test_decoys_drawn_only_where_visible():
    base = load_scenario("static_sweep")
    entry = {"decoys": {"rudder_sensor_lag": {"visible": False},
                        "feel_damping_high": {"visible": True}}}
    assert visible_decoys(entry, base) == ["feel_damping_high"]
    assert set(visible_decoys({}, base)) == set(applicable(base))     # not measured: all
    assert "yaw_stiffness_low" not in applicable(base)                # ground: no aircraft


def test_committed_calibration_measures_every_decoy():
    """The calibration holds each applicable decoy's visibility; a 40 ms rudder-sensor lag
    cannot show on the slow static sweep, and shows on the pedal release."""
    cal = decide.load_calibration()
    sweep, release = cal["maneuvers"]["static_sweep"], cal["maneuvers"]["pedal_release"]
    for entry in (sweep, release):
        assert set(entry["decoys"]) <= set(DECOYS)
        for v in entry["decoys"].values():
            assert v["visible"] == (v["excess"] >= v["threshold"])
    assert not sweep["decoys"]["rudder_sensor_lag"]["visible"]
    assert release["decoys"]["rudder_sensor_lag"]["visible"]


def test_draws_are_deterministic_and_decoys_visible():
    cal = decide.load_calibration()
    specs = [suite.draw(0, i, list(suite.MANEUVERS), cal) for i in range(60)]
    assert specs == [suite.draw(0, i, list(suite.MANEUVERS), cal) for i in range(60)]
    for s in specs:
        if s["decoy"]:
            entry = suite.calibration_entry(cal, s["maneuver"], s["duration_s"])
            assert entry["decoys"][s["decoy"]]["visible"], s
        for h in s["hidden"]:
            entry = suite.calibration_entry(cal, s["maneuver"], s["duration_s"])
            assert entry["detection_thresholds"][h["key"]]["detectable"]
            assert 0.5 <= h["multiple"] <= 5.0
