"""The checks of the validation figures against their targets and tolerances, and the
readable table of `yaw-drake run` (the run itself takes minutes: not run here)."""
import copy

import pytest

from yaw_drake.studies import validate
from yaw_drake.app.main_run import table


def _set(tree, path, value):
    keys = path.split(".")
    for k in keys[:-1]:
        tree = tree.setdefault(k, {})
    tree[keys[-1]] = value


def figures_at_target():
    """Figures equal to their targets (the nonlinearity at zero)."""
    f = {"targets": copy.deepcopy(validate.TARGETS)}
    _set(f, "stick_slip_simple.closed_form_cycles", 7)
    _set(f, "stick_slip_simple.closed_form_period_s", 3.2006)
    _set(f, "stick_slip_simple.static_force_N", 1.0)
    _set(f, "pcu.stall_load_closed_form_N", 38_700.0)
    for _, path, target, _, _ in validate.CHECKS:
        _set(f, path, 0.0 if target is None else validate._at(f, target))
    return f


def test_every_check_has_a_tolerance_with_its_source():
    for label, path, target, key, unit in validate.CHECKS:
        tol = validate.TOLERANCES[key]
        assert tol["kind"] in ("abs", "rel", "max", "min")
        assert tol["tol"] >= 0 and len(tol["source"]) > 20 and tol["tag"]


def test_figures_at_their_targets_are_inside():
    rows = validate.check_figures(figures_at_target())
    assert len(rows) == len(validate.CHECKS)
    assert all(r["inside"] for r in rows), [r["figure"] for r in rows if not r["inside"]]


def test_tolerance_is_the_thesis_models_own_error():
    tol = validate.TOLERANCES["kinematic_gradient_deg_per_in"]["tol"]
    assert tol == pytest.approx(0.5)          # 6.8 (thesis model) - 6.3 (test) deg/in
    assert validate.TOLERANCES["pedal_release_one_third_settle_time_s"]["tol"] == \
        pytest.approx(0.044)


@pytest.mark.parametrize("path,value,inside", [
    ("kinematic_gradient_deg_per_in", 6.75, True),
    ("kinematic_gradient_deg_per_in", 5.75, False),
    ("static_sweep.friction_at_pedal_N", 22.3, False),
    ("kinematics.nonlinearity_fraction_of_span", 0.02, False),
    ("dutch_roll.yd_on.zeta", 0.29, False),
    ("dutch_roll.yd_off.wn_radps", 1.76 * 1.009, True),
    ("rudder_step_0p5deg_peak_ay_g", 0.05, False),
    ("stick_slip_simple.period_s", 3.2006 * 1.009, True),
    ("stick_slip_simple.period_s", 3.061, False),         # the earlier law: -4.4 %
    ("stick_slip_simple.breakaway_force_N", 0.992, False),  # the earlier law's early slip
    ("stick_slip_simple.breakaway_force_N", 1.004, True),
])
def test_a_figure_moved_off_its_target(path, value, inside):
    f = figures_at_target()
    _set(f, path, value)
    (row,) = [r for r in validate.check_figures(f) if r["key"] == path]
    assert row["inside"] is inside


def fake_summary():
    f = figures_at_target()
    _set(f, "pedal_release.two_thirds.settle_time_s", 0.416)
    summary = dict(f, checks=validate.check_figures(f), wall_s=130.0,
                   summary_json="out/summary.json",
                   bench={"simulated_s": 60.0, "realtime_factor_closed_loop": 18.9,
                          "steps": 8323, "derivative_evals": 205635,
                          "rudder_error_vs_reference_deg": 4.5e-4, "speedup_vs_default": 3.6},
                   replay={"scenario": "kick_and_rest", "path": "out/kick_and_rest_replay.html",
                           "bytes": 4.9e6, "frames": 1801},
                   files={"validation": ["out/kinematics.png", "out/validation.json"],
                          "rigs": ["out/stick_slip.png"], "yaw_damper_study": ["out/yd"],
                          "bench": ["out/bench_kick_and_rest.json"],
                          "replay": ["out/kick_and_rest_replay.html"]})
    return summary


def test_table_fits_one_screen_and_names_outside_rows():
    text = table(fake_summary())
    lines = text.splitlines()
    assert len(lines) <= 45 and max(map(len, lines)) <= 100
    for label, *_ in validate.CHECKS:
        assert label in text
    outside = [ln for ln in lines if ln.rstrip().endswith("OUTSIDE")]
    assert len(outside) == 1 and outside[0].startswith("pedal release 2/3: settle time")
    assert "15 of 16 inside" in text and "8,323 steps" in text and "summary.json" in text


@pytest.mark.parametrize("as_json", [True, False])
def test_run_prints_the_table_or_one_json_object(monkeypatch, capsys, as_json, tmp_path):
    import json
    from yaw_drake import cli
    from yaw_drake.app import main_run
    monkeypatch.setattr(main_run, "run_all", lambda out, overrides: fake_summary())
    assert cli.main(["run", "--out", str(tmp_path)] + (["--json"] if as_json else [])) == 0
    out = capsys.readouterr().out
    if as_json:
        assert json.loads(out)["checks"][0]["figure"] == "kinematic gradient near neutral"
    else:
        assert out.startswith("yaw-drake run: the model against the thesis")


def test_table_has_the_simplified_plant_line():
    s = fake_summary()
    bad = ["dutch_roll.yd_on.zeta", "dutch_roll.yaw_kick_case.yd_on.zeta"]
    s["simplified_model"] = {
        "plant": "!TwoMassLinkage {backlash: !ClearanceLaw {}}", "outside_limits": bad,
        "comparison": {"a": {"within": True}, "dutch_roll": {
            "yd_on": {"zeta": {"within": False}},
            "yaw_kick_case": {"yd_on": {"zeta": {"within": False}}}}}}
    text = table(s)
    flat = " ".join(line.strip() for line in text.splitlines())
    assert "1 of 3 figures" in flat and "outside: " + ", ".join(bad) in flat
    assert max(map(len, text.splitlines())) <= 100


def test_table_has_the_lsoda_speedup_and_the_doe_line():
    s = fake_summary()
    text = table(s)
    assert "LSODA" not in text and "design of experiments" not in text
    s["bench"]["speedup_vs_lsoda"] = 7.2
    s["doe_demo"] = {"study": "demo", "runs_total": 4, "runs_done": 4, "runs_computed_now": 0,
                     "kick_deg_min": 0.012, "kick_deg_max": 0.034}
    s["files"]["doe"] = ["out/doe_demo/results.parquet", "out/doe_demo/pareto.png"]
    text = table(s)
    assert "7.2x faster than scipy's LSODA" in text
    assert "design of experiments demo: 4 of 4 runs done (0 computed now)" in text
    assert "0.012..0.034 deg" in text and "pareto.png" in text


def test_table_groups_the_simplified_plants_kick_figures():
    s = fake_summary()
    s["bench"]["speedup_vs_lsoda"] = 10.9
    bad = ["dutch_roll.yd_on.zeta"] + [f"ch5_kick.{k}" for k in ("a", "b", "c")] + \
        [f"ch5_kick_closed_loop.{k}" for k in ("a", "b")]
    s["simplified_model"] = {"plant": "!TwoMassLinkage {}", "outside_limits": bad,
                             "comparison": {"a": {"within": True}}}
    lines = table(s).splitlines()
    text = "\n".join(lines)
    assert max(map(len, lines)) <= 100
    assert "dutch_roll.yd_on.zeta, ch5_kick (3 figures), ch5_kick_closed_loop (2 figures)" in \
        " ".join(ln.strip() for ln in lines)
    assert "ch5_kick.a" not in text


def fake_stages(monkeypatch):
    """Every stage of run_all replaced by a stand-in that returns at once."""
    from types import SimpleNamespace
    from yaw_drake.app import main_run
    res = SimpleNamespace(steps=1, derivative_evals=2, wall_s=0.1)
    fakes = {"validate": lambda ov: ({}, {}), "simplified_validation": lambda f, r, ov: ({}, {}),
             "write_simplified_outputs": lambda r, s, out: [], "write_outputs": lambda f, r, o: [],
             "rig_plots": lambda out: [], "run_study": lambda d: {},
             "bench": lambda case, out_dir: {"plot": "bench.png"},
             "load_scenario": lambda name, overrides=(): name, "run": lambda sc, progress: res,
             "write_replay": lambda r, path: {"path": str(path)},
             "run_for_make": lambda out: {"results_path": "results.parquet", "plots": []},
             "run_demo": lambda out, progress: {"report": "report.json", "plots": []},
             "table": lambda summary: "THE TABLE"}
    for name, fake in fakes.items():
        monkeypatch.setattr(main_run, name, fake)


@pytest.mark.parametrize("flag", [None, "--quiet"])
def test_run_shows_each_stage_on_stderr_unless_quiet(flag, monkeypatch, capsys, tmp_path,
                                                      restore_logging):
    from yaw_drake import cli
    fake_stages(monkeypatch)
    assert cli.main(["run", "--out", str(tmp_path)] + ([flag] if flag else [])) == 0
    cap = capsys.readouterr()
    assert cap.out == "THE TABLE\n"
    stages = [ln for ln in cap.err.splitlines() if ln.startswith("[")]
    if flag == "--quiet":
        assert cap.err == ""
    else:
        assert [ln.split("]")[0] + "]" for ln in stages] == [f"[{n}/7]" for n in range(1, 8)]
        assert cap.err.count("done in") == 7
