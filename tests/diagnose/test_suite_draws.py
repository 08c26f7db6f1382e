"""The diagnosis suite's draws (diagnose.suite, diagnose.decoys): decoys only where the
maneuver can show them, hidden effects at a detectable location, deterministic by seed, and
at the levels asked (sizes relative to the detection threshold there; unchanged at the
calibration's), and a resume at other levels refused."""
import json
import math

import pytest

from yaw_drake import cli
from yaw_drake.model.config import load_scenario
from yaw_drake.diagnose import decide, effects as E, suite
from yaw_drake.runtime import outputs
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


# the draws of suite.draw before the levels existed (commit 1c0199c), seed 0 and 1: id ->
# (maneuver, duration, record seed, decoy, [(key, size)])
TODAY = {
    (0, 0): ("static_sweep", None, 176383789, None,
             [("rod_end_backlash@front", 0.0010286245436812763)]),
    (0, 1): ("pedal_release", None, 783615390, None,
             [("valve_friction", 11.17578709662543),
              ("rod_end_backlash@summing", 7.026281953575108e-05)]),
    (0, 4): ("rudder_doublet", 8.0, 840899047, "rudder_sensor_lag", []),
    (0, 5): ("static_sweep", None, 42688421, None,
             [("joint_friction@summing", 1.8639719173055702)]),
    (0, 8): ("rudder_doublet", 8.0, 199045992, None, [("valve_deadband", 3.079458373398285e-06)]),
    (1, 8): ("rudder_doublet", 8.0, 762003069, None,
             [("pcu_support_compliance", 1.377298344357995), ("cable_stretch", 2.147232661168586)]),
}


def test_draws_at_the_calibration_levels_are_todays():
    """The same records as before the levels, except the static sweep's sizes: its noise floor
    (0.002) lies above the gap its excess threshold makes (0.0012), and a gap below the noise
    floor is never named, so its sizes are 0.002 / sqrt(tau) = 1.67 times before."""
    cal = decide.load_calibration()
    sweep = cal["noise"] / math.sqrt(cal["maneuvers"]["static_sweep"]["excess_threshold"])
    assert 1.6 < sweep < 1.8
    for (seed, i), (man, dur, rseed, decoy, hidden) in TODAY.items():
        k = sweep if man == "static_sweep" else 1.0
        for s in (suite.draw(seed, i, list(suite.MANEUVERS), cal),
                  suite.draw(seed, i, list(suite.MANEUVERS), cal, cal["nuisance"], cal["noise"])):
            assert (s["maneuver"], s["duration_s"], s["seed"], s["decoy"]) == (man, dur, rseed,
                                                                                decoy)
            assert [h["key"] for h in s["hidden"]] == [h[0] for h in hidden]
            assert [h["size"] for h in s["hidden"]] == pytest.approx([k * h[1] for h in hidden],
                                                                     rel=1e-12)
            assert (s["perturb"], s["noise"]) == (cal["nuisance"], cal["noise"])
            assert s["size_factor"] == pytest.approx(k)


def expected_factor(cal, s, perturb, noise):
    """The module doc's factor, written out again: max(1, F/F_cal, N/sqrt(tau))."""
    tau = suite.calibration_entry(cal, s["maneuver"], s["duration_s"])["excess_threshold"]
    return max(1.0, perturb / cal["nuisance"], noise / math.sqrt(tau))


@pytest.mark.parametrize("perturb,noise", [(0.03, 0.01), (0.03, 0.002), (0.02, 0.006)])
def test_draws_at_other_levels_scale_the_sizes_by_the_factor(perturb, noise):
    cal = decide.load_calibration()
    mans = list(suite.MANEUVERS)
    scaled = 0
    for i in range(40):
        at_cal, s = suite.draw(0, i, mans, cal), suite.draw(0, i, mans, cal, perturb, noise)
        assert (s["perturb"], s["noise"]) == (perturb, noise)
        assert s["size_factor"] == pytest.approx(expected_factor(cal, s, perturb, noise))
        assert (s["maneuver"], s["seed"], s["decoy"]) == (at_cal["maneuver"], at_cal["seed"],
                                                          at_cal["decoy"])
        thr = suite.calibration_entry(cal, s["maneuver"], s["duration_s"])["detection_thresholds"]
        for h in s["hidden"]:
            size = thr[h["key"]]["size"] * s["size_factor"]
            assert h["size"] == pytest.approx(size * h["multiple"], rel=1e-12)
            assert 0.5 <= h["multiple"] <= 5.0
            assert 5.0 * size <= E.EFFECTS[h["effect"]].size_bounds[1]
        for h, h0 in zip(s["hidden"], at_cal["hidden"]):
            if h["key"] == h0["key"]:      # same rng: same multiple, size times the factor
                k = s["size_factor"] / at_cal["size_factor"]
                assert h["size"] == pytest.approx(h0["size"] * k, rel=1e-12)
                scaled += k > 1.0
    assert scaled >= 10


def test_factor_at_1pct_noise_3pct_nuisance():
    """At 3 % nuisance and 1 % noise the noise floor decides on every default maneuver: the
    pedal release's calibrated size makes a gap sqrt(1.64e-5) = 0.0040, so 0.01 / 0.0040 = 2.5;
    the static sweep's sqrt(1.43e-6) = 0.0012, so 8.4."""
    cal = decide.load_calibration()
    for man in ("pedal_release", "static_sweep"):
        entry = suite.calibration_entry(cal, man, None)
        want = 0.01 / math.sqrt(cal["maneuvers"][man]["excess_threshold"])
        assert suite.size_factor(entry, cal, 0.03, 0.01) == pytest.approx(want)
        assert suite.size_factor(entry, cal, 0.03, 0.01) > 0.03 / cal["nuisance"]


def test_resume_at_other_levels_refused(tmp_path, capsys, monkeypatch):
    """A suite's results.jsonl made at the calibration levels, resumed at --perturb 0.03: exit
    2 with one line naming the file and both levels, before any cluster or record."""
    monkeypatch.setenv("DASK_LOGGING__DISTRIBUTED", "warning")
    cal = decide.load_calibration()
    out = tmp_path / "suite"
    spec = suite.draw(0, 0, ["pedal_release"], cal)
    outputs.write_text(out, "results.jsonl",
                       json.dumps({"spec": spec, "error": "stopped", "wall_s": 0.0}) + "\n")
    code = cli.main(["diagnosis-suite", "--out", str(out), "--records", "2", "--workers", "0",
                     "--maneuver", "pedal_release", "--perturb", "0.03"])
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert code == 2
    assert "results.jsonl" in err[-1] and "--perturb 0.02" in err[-1]
    assert "--perturb 0.03" in err[-1] and "Traceback" not in "\n".join(err)
    assert not (out / "records").exists()
    assert (out / "results.jsonl").read_text().count("\n") == 1
