"""The effect library: the one table, every effect of the vocabulary at every location the model
has for it, inserted by the same --set a user writes, sizes nested in the baseline."""
import math

import pytest

from yaw_drake.model.config import load_scenario
from yaw_drake.diagnose import effects as E
from yaw_drake.errors import InputError

VOCABULARY = ("joint_friction", "rod_end_backlash", "cable_stretch", "valve_deadband",
              "valve_friction", "pcu_support_compliance")
INTERFACE_KEYS = {"joint_friction": {"static_N", "ratio"}, "rod_end_backlash": {"clearance_m"},
                  "cable_stretch": {"stiffness_factor"}, "valve_deadband": {"overlap_m"},
                  "valve_friction": {"static_N"}, "pcu_support_compliance": {"stiffness_N_per_m"}}


def test_vocabulary_and_keys():
    assert set(E.VOCABULARY) == set(VOCABULARY)
    for name, keys in INTERFACE_KEYS.items():
        e = E.EFFECTS[name]
        assert {p.key for p in e.params} == keys
        assert all(p.unit for p in e.params) and e.size_doc
    assert E.EFFECTS["joint_friction"].locations == (
        "forward_cable", "aft_cable", "pedal", "summing", "input_link")
    assert E.EFFECTS["rod_end_backlash"].locations == ("front", "summing", "input")


def test_each_place_has_its_own_switch():
    paths = [E.EFFECTS[e].path(loc) for e, loc in E.candidate_keys(load_scenario("kick_and_rest"))]
    assert len(paths) == len(set(paths)) == 12


@pytest.mark.parametrize("scenario", ["pedal_release_one_third", "static_sweep", "kick_and_rest"])
def test_every_candidate_loads_and_its_size_round_trips(scenario):
    sc = load_scenario(scenario)
    keys = E.candidate_keys(sc)
    if scenario == "static_sweep":       # ideal servo: no control valve
        assert not any(k[0].startswith("valve_") for k in keys)
        assert "no control valve" in E.EFFECTS["valve_deadband"].unavailable(sc)
    for effect, loc in keys:
        size = E.EFFECTS[effect].reference_size
        placed = E.at_size(sc, effect, loc, size)
        sc2 = load_scenario(scenario, overrides=placed.overrides(sc))
        assert math.isclose(E.EFFECTS[effect].size_of(dict(placed.values),
                                                      E.EFFECTS[effect].base(sc, loc)), size)
        assert E.EFFECTS[effect].base(sc2, loc)[E.EFFECTS[effect].primary()] == pytest.approx(
            placed.value(E.EFFECTS[effect].primary()))


def test_friction_keeps_the_law_and_sets_static_and_ratio():
    sc = load_scenario("pedal_release_one_third")
    p = E.parse_hide("joint_friction:static_N=12,ratio=1.4,location=summing", sc)
    f = load_scenario("pedal_release_one_third", overrides=p.overrides(sc)).friction.summing
    assert (f.static_force == pytest.approx(12.0)
            and f.mu_static / f.mu_dynamic == pytest.approx(1.4))
    assert f.transition_velocity == sc.friction.summing.transition_velocity
    # a location without friction takes the Fig. 4.11 law at the new force
    ss = load_scenario("static_sweep")
    q = E.parse_hide("joint_friction:static_N=5,location=pedal", ss)
    g = load_scenario("static_sweep", overrides=q.overrides(ss)).friction.pedal
    assert g.static_force == pytest.approx(5.0) and q.size(ss) == pytest.approx(5.0)


@pytest.mark.parametrize("text,needle", [
    ("dry_friction", "unknown effect"),
    ("joint_friction:static_N=5,location=hinge", "unknown location"),
    ("joint_friction:force=5", "key of static_N, ratio, location"),
    ("rod_end_backlash:clearance_m=abc", "not a number"),
    ("cable_stretch:stiffness_factor=1.5", "wrong side"),
    ("joint_friction:static_N=1,location=pedal", "wrong side"),
    ("joint_friction:static_N=9,ratio=0.8", "ratio must be >= 1"),
])
def test_bad_hide_names_the_problem(text, needle):
    with pytest.raises(InputError, match=needle):
        E.parse_hide(text, load_scenario("pedal_release_one_third"))


def test_valve_effects_need_a_valve():
    with pytest.raises(InputError, match="no control valve"):
        E.parse_hide("valve_deadband:overlap_m=5e-5", load_scenario("static_sweep"))
