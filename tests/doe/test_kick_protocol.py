"""The kick protocol (thesis ch. 5, issue 11's model.kick): a study's run of the scenario's own
levels gives exactly what ``run_kick`` gives for that scenario, the reference (twin, step 1,
recording) computed once and passed as plain data."""
import pytest

from yaw_drake.model import kick


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["ch5_kick"])
def test_study_run_equals_run_kick(tmp_path, scenario):
    from yaw_drake.model.config import load_scenario
    from yaw_drake.doe.plan import make_plan
    from yaw_drake.doe.study import load_study
    from yaw_drake.doe.task import reference_task, run_task
    # the scenarios hold Table 5.4 trial 12's levels: a 1-run "design" at those levels
    (tmp_path / "t12.yaml").write_text(
        f"base: combined_open_loop\nscenario: {scenario}\n"
        "set: ['simulation.duration_s=4.3']\n"
        "factors:\n  - {name: summing_clearance, paths: [rods.summing.clearance_m], "
        "levels: [2.6416e-4, 2.0e-5]}\n"
        "thesis: {runs: [], main_effects: null, interactions: null}\n")
    plan = make_plan(load_study(str(tmp_path / "t12.yaml")))
    ref = reference_task(plan.reference_task())
    row = run_task(plan.task(plan.runs[0]), ref)
    assert row["status"] == "done", row["message"]
    expected = kick.run_kick(load_scenario(scenario, overrides=["simulation.duration_s=4.3"]))
    for key in ("kick_objective_deg", "kick_onset_s", "rest_angle_change_deg", "feel_energy_J"):
        assert row[key] == pytest.approx(expected["responses"][key], rel=1e-9, abs=1e-12), key
