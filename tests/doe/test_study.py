"""Study files: the named studies load, and bad input is one clear InputError naming the file
and the field, before anything runs."""
import pytest

from yaw_drake.doe.plan import make_plan
from yaw_drake.doe.study import load_study, study_names
from yaw_drake.errors import InputError
# pytest fixtures from the helpers module. Ruff reads a test's parameter of the same name as
# a redefinition of this unused import (F811), hence the noqa on those tests.
from .doe_helpers import tiny  # noqa: F401 (fixtures)


NAMED = ("clearance_screening", "friction_full", "combined", "combined_open_loop",
         "combined_yd_off", "combined_gravity", "monte_carlo")


def test_named_studies_exist():
    assert set(NAMED) | {"demo"} <= set(study_names())


@pytest.mark.parametrize("name", NAMED)
def test_named_study_loads_and_plans(name):
    plan = make_plan(load_study(name))
    runs = {"clearance_screening": 8, "friction_full": 8, "monte_carlo": 1000}.get(name, 16)
    assert len(plan.runs) == runs
    assert len({r.hash for r in plan.runs}) == runs


def test_demo_plans_four_checked_runs():
    plan = make_plan(load_study("demo"))
    assert len(plan.runs) == 4 and plan.reference is not None
    assert plan.runs[0].values == {"summing_clearance": 2.032e-5, "input_clearance": 1.016e-5}
    assert "clearance_m: 0.00026416" in plan.runs[3].scenario_yaml


def test_study_inherits_its_base_and_can_clear_the_thesis(tmp_path):
    (tmp_path / "child.yaml").write_text(
        "base: combined_open_loop\nscenario: kick_and_rest\n"
        "thesis: {runs: [], main_effects: null, interactions: null, findings: [x]}\n")
    s = load_study(str(tmp_path / "child.yaml"))
    assert [f.name for f in s.factors][0] == "cable_ratio" and s.thesis.main_effects == {}


@pytest.fixture
def bad(tmp_path, tiny):  # noqa: F811
    return lambda replace=None: _bad(tmp_path, tiny, replace)


def _bad(tmp_path, tiny, replace=None):  # noqa: F811
    p = tiny(tmp_path / "bad.yaml")
    if replace:
        p.write_text(p.read_text().replace(*replace))
    with pytest.raises(InputError) as e:
        make_plan(load_study(str(p)))
    msg = str(e.value)
    assert "\n" not in msg and str(p) in msg
    return msg


def test_unknown_factor_path(bad):
    msg = bad(("rods.summing.clearance_m", "rods.summing.clearence_m"))
    assert "factors.summing_clearance" in msg and "did you mean 'clearance_m'" in msg


def test_unknown_top_level_path(bad):
    assert "did you mean 'feel'" in bad(("feel.damping", "feal.damping"))


def test_range_with_low_above_high(tmp_path, tiny):  # noqa: F811
    p = tiny(tmp_path / "mc.yaml")
    text = p.read_text().replace("{type: full_factorial}", "{type: latin_hypercube, samples: 4}")
    text = text.replace("levels: [2.0e-5, 2.6e-4]", "range: [2.6e-4, 2.0e-5]")
    text = text.replace("levels: [150.0, 300.0]", "range: [150.0, 300.0]")
    p.write_text(text)
    with pytest.raises(InputError, match=r"range: low 0.00026 is not below high 2e-05"):
        make_plan(load_study(str(p)))


def test_level_that_fails_the_scenarios_checks(bad):
    msg = bad(("levels: [150.0, 300.0]", "levels: [150.0, -3.0]"))
    assert "factors.feel_damping" in msg and "value -3.0" in msg and "must be >= 0" in msg


def test_unknown_response_design_and_objective(bad):
    assert "did you mean 'peak_abs'" in bad(("{peak_abs:", "{peek_abs:"))
    assert "unknown design" in bad(("full_factorial", "ful_factorial"))
    assert "not a response column" in bad(("objective: max_abs", "objective: min_abs"))
    assert "unknown parameter" in bad(("signal: rudder_deg, after_s", "signl: rudder_deg, after_s"))


def test_unknown_study_and_scenario(bad):
    with pytest.raises(InputError, match="did you mean 'combined'"):
        load_study("combind")
    assert "no scenario 'pedal_kik'" in bad(("scenario: pedal_kick", "scenario: pedal_kik"))
