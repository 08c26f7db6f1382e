"""next_test: the named maneuver that separates most of an ambiguity set, and a designed ground-rig
pedal profile within the rig's limits that separates what none does, written as a scenario file
``synth --maneuver FILE.yaml`` runs."""
import types

import numpy as np
import pytest

from yaw_drake import cli
from yaw_drake.jsonable import jsonable
from yaw_drake.diagnose import decide, next_test as N
from yaw_drake.diagnose.report import file_names
from yaw_drake.model import measured
from yaw_drake.model.config import load_scenario

A, B, C = "joint_friction@pedal", "joint_friction@forward_cable", "joint_friction@summing"


def _cal():
    """A hand-made calibration: static_sweep tells nothing apart, pedal_release tells the pedal
    from the summing lever only, rudder_doublet everything but cannot see the summing lever."""
    def iso(pairs, undetectable=()):
        return {"isolability": {"candidates": [A, B, C],
                                "detectable": {k: k not in undetectable for k in (A, B, C)},
                                "inseparable_pairs": [[a, b, 0.01] for a, b in pairs]}}
    return {"maneuvers": {"static_sweep": iso([(A, B), (A, C), (B, C)]),
                          "pedal_release": iso([(A, B), (B, C)]),
                          "rudder_doublet": iso([], undetectable=(C,)),
                          "kick_and_rest": iso([(A, B), (A, C)])}}


def test_maneuver_choice_counts_separable_pairs_and_needs_every_member_detectable():
    best = N.choose_maneuver([A, B, C], _cal(), flown={"static_sweep"})
    # rudder_doublet separates all three pairs but cannot see the summing lever: not chosen;
    # pedal_release and kick_and_rest separate one pair each: the first of MANEUVERS wins
    assert best["maneuver"] == "pedal_release"
    assert best["separates"] == [[A, C]]
    assert sorted(map(sorted, best["inseparable"])) == sorted(map(sorted, [[A, B], [B, C]]))
    assert N.choose_maneuver([A, B], _cal(), flown={"static_sweep"})["maneuver"] == \
        "rudder_doublet"             # both detectable there: the one pair separated
    assert N.choose_maneuver([A, B, C], _cal(), flown={"pedal_release", "static_sweep",
                                                       "kick_and_rest"}) is None


def test_the_set_is_the_effect_its_location_set_and_its_ambiguity_set():
    e = {"key": A, "location_set": [A, B], "ambiguity_set": [C, A, B]}
    assert N.members(e) == [A, B, C]
    assert N.members({"key": A, "ambiguity_set": [A]}) == [A]


def test_distance_allows_for_size_and_nuisance():
    tau, f = 1.0, 0.02
    s = np.array([1.0, 2.0, 3.0]) * 10.0
    other = np.array([3.0, -1.0, 0.5]) * 10.0
    d = N.distances({A: s, B: 2.0 * s, C: other}, tau, f)
    rows = {tuple(r["pair"]): r for r in d["pairs"]}
    assert rows[(A, B)]["distance_thresholds"] == pytest.approx(0.0, abs=1e-9)  # a size apart
    assert not rows[(A, B)]["separated"] and rows[(A, C)]["separated"]
    # the allowance: what a right effect may leave under the nuisance, 1 % of 5600 thresholds
    assert rows[(B, C)]["allowance_thresholds"] == pytest.approx(
        decide.explained_fraction(f) * float((2 * s) @ (2 * s)))


def test_profiles_stay_inside_the_rigs_limits_and_start_from_pedal_release():
    lim = N.limits()
    assert lim.travel_m == pytest.approx(3.3 * 0.0254)          # the static sweep's reach
    assert lim.travel_m <= load_scenario("ground").stops.pedal_travel_m
    assert lim.rate_m_per_s == pytest.approx(1.2 * 0.0254 / 0.5)
    for u in np.linspace(0.0, 1.0, 5):
        for v in np.linspace(0.0, 1.0, 5):
            p = N.profile_at([u, v, 1.0 - u], lim)
            assert N.check_limits(p, lim) == [], (u, v)
            ts, xs = p.knots()
            assert all(b >= a for a, b in zip(ts, ts[1:])) and p.release_s == ts[-1]
    start = N.profile_at(N.start_knobs(lim), lim)
    rel = load_scenario("pedal_release_one_third").pilot
    assert start.knots() == (rel.times_s + [rel.release_time_s],
                             rel.positions_m + [rel.positions_m[-1]])
    assert N.check_limits(N.Profile(0.1, 0.0, 0.01), lim)[0].startswith("travel")
    assert N.check_limits(start, lim, peak_force_N=250.0)[0].startswith("force")


def _fake_diagnosis():
    """What ``predict`` reads of a diagnosis: the first record's drive (sizes refer to its
    baseline: the static sweep has no friction), the nuisance, the calibration."""
    drive = types.SimpleNamespace(scenario_name="static_sweep", overrides=[])
    return types.SimpleNamespace(drives=[drive], nuisance=0.02,
                                 calibration=decide.load_calibration())


def test_designed_profile_separates_what_the_static_sweep_cannot():
    """Friction at the pedal and behind the forward cable, 12 N each: on the static sweep the
    signatures are one up to size; a reversal to near neutral on the ground rig tells them."""
    d = _fake_diagnosis()
    keys, sizes = [A, B], {A: 12.0, B: 12.0}
    sweep = N.evaluate(N.predict(d, "static_sweep", [], keys, sizes), d.nuisance)
    lim = N.limits()
    prof = N.profile_at([N.start_knobs(lim)[0], 0.25, 1.0], lim)
    pred = N.predict(d, N.RIG, [prof.override(), f"simulation.duration_s={prof.duration_s!r}"],
                     keys, sizes)
    ev = N.evaluate(pred, d.nuisance, lim, prof)
    assert ev["violations"] == [] and ev["peak_force_N"] <= lim.force_N
    assert ev["pairs"][0]["separation"] > 1.0 > sweep["pairs"][0]["separation"]
    assert ev["min_distance_thresholds"] > 10 * sweep["min_distance_thresholds"]


def test_a_profile_the_diagnosis_cannot_drive_fails_the_clean_check():
    """A reversal to near neutral and a hold there: the friction's stuck force depends on how
    the ramp ended, which the measured input's simplification rounds; pedal_release passes."""
    d = _fake_diagnosis()
    lim = N.limits()
    fragile = N.clean_check(d, N.profile_at([N.start_knobs(lim)[0], 0.25, 1.0], lim))
    plain = N.clean_check(d, N.profile_at(N.start_knobs(lim), lim))
    assert not fragile["ok"] and max(fragile["excess_thresholds"]) > 3.0
    assert plain["ok"] and len(plain["excess_thresholds"]) == len(N.CHECK_SEEDS)


def test_design_keeps_to_its_budget_and_logs_every_profile():
    d = _fake_diagnosis()
    des = N.design(d, [A, B], {A: 12.0, B: 12.0}, budget=10)
    assert des["cost"]["simulations"] <= 10 and des["cost"]["per_profile"] == 3
    assert len(des["evaluations"]) >= 2 and des["evaluation"] is not None
    assert N.check_limits(des["profile"], des["limits"]) == []
    assert not des["evaluation"]["violations"]
    assert des["evaluations"][0]["knobs"] == [round(v, 4) for v in N.start_knobs(des["limits"])]


def test_the_scenario_file_runs_through_synth_maneuver(tmp_path):
    lim = N.limits()
    prof = N.profile_at([0.25, 0.25, 1.0], lim)
    ev = {"separates": [[A, B]], "inseparable": [], "min_distance_thresholds": 3.0,
          "tau": 2.3e-5, "peak_force_N": 160.0}
    des = {"profile": prof, "limits": lim, "evaluation": ev}
    d = types.SimpleNamespace(records=[types.SimpleNamespace(path="first.csv")])
    text = N.scenario_file_text(d, {"reason": "a test"}, des)
    assert "base: ground" in text and "Limits" in text and "let go" in text
    f = tmp_path / N.SCENARIO_NAME
    f.write_text(text)
    sc = load_scenario(str(f))
    assert sc.pilot.times_s == prof.knots()[0] and sc.pilot.release_time_s == prof.release_s
    assert sc.simulation.duration_s == pytest.approx(prof.duration_s)
    rec = tmp_path / "next.csv"
    assert cli.main(["synth", "--maneuver", str(f), "-o", str(rec), "--seed", "4"]) == 0
    r = measured.read(rec)
    assert r.metadata["maneuver"] == "ground"
    assert float(r.t[-1]) == pytest.approx(prof.duration_s, abs=0.01)
    assert np.max(r["pedal_pos_m"]) == pytest.approx(prof.level_m, rel=0.05)


def test_build_and_write_a_designed_test_into_the_out_directory(tmp_path):
    """``build`` on a report whose named friction cannot be told from another on the static
    sweep; ``write`` puts the designed test's scenario file and plot into the directory."""
    d = _fake_diagnosis()
    d.model = (("joint_friction", "pedal", 12.0),)
    d.rounds, d.problems = [], []
    d.records = [types.SimpleNamespace(path=str(tmp_path / "first.csv"), t=np.array([0., 60.]),
                                       metadata={"maneuver": "static_sweep"})]
    entry = {"key": A, "size": 12.0, "ambiguity_set": [A, B],
             "alternatives": [{"key": B, "size": 12.0}]}
    rep = {"missing_effects": [entry], "partial_effects": []}
    nt = jsonable(N.build(d, rep, design_mode="always", budget=10))
    assert nt["members"] == [A, B] and nt["sizes"] == {A: 12.0, B: 12.0}
    assert nt["cost"]["simulations"] <= 10 + 2 * len(N.CHECK_SEEDS)
    assert nt["kind"] in ("maneuver", "designed") and nt["reason"]
    # no named maneuver tells these two apart (the packaged tables): no maneuver to choose
    assert all(m["separates"] == [] for m in nt["maneuvers"].values())
    assert nt["maneuver"] is None
    rep["next_test"] = nt
    paths = N.write(d, rep, tmp_path)
    assert [p.name for p in paths] == [N.SCENARIO_NAME, N.PLOT_NAME]
    assert nt["design"]["scenario_file"] == str(tmp_path / N.SCENARIO_NAME)
    sc = load_scenario(nt["design"]["scenario_file"])
    assert sc.pilot.times_s == nt["design"]["profile"]["times_s"]
    assert N.build(d, {"missing_effects": [dict(entry, ambiguity_set=[A])],
                       "partial_effects": []}) is None


def test_report_names_its_files_and_the_option_switches_it_off():
    assert {N.SCENARIO_NAME, N.PLOT_NAME} <= set(file_names(["a.csv"]))
    args = cli.parser().parse_args(["diagnose", "a.csv", "--no-next-test"])
    assert args.no_next_test is True
    assert cli.parser().parse_args(["diagnose", "a.csv"]).no_next_test is False
