"""Scenario loading: named scenarios, overrides, and bad input named precisely."""
import pytest

from yaw_drake.config import Scenario, load_scenario, scenario_names
from yaw_drake.errors import InputError
from yaw_drake.systems.clearance import RodEndClearance


def test_every_named_scenario_loads():
    names = scenario_names()
    assert {"static_sweep", "pedal_release_one_third", "pedal_release_two_thirds"} <= set(names)
    for n in names:
        assert isinstance(load_scenario(n), Scenario)


def test_override_switches_an_effect_by_tag():
    sc = load_scenario("default", overrides=["rods.front=!RodEndClearance {clearance_m: 8e-4}"])
    assert isinstance(sc.rods.front, RodEndClearance) and sc.rods.front.clearance_m == 8e-4
    assert sc.cables.length_m == 12.0   # untouched defaults survive


@pytest.mark.parametrize("override,match", [
    ("cables.lenght_m=3", r"cables\.lenght_m: unknown key .*did you mean 'length_m'"),
    ("cables.length_m=-3", r"cables\.length_m: must be > 0"),
    ("rods.front=!Foo {}", r"unknown variant !Foo"),
    ("rods.summing=!RodEndClearance {clearance_m: -1e-4}", r"summing\.clearance_m: must be >= 0"),
    ("linkage.inertia_overrides_kg_m2={rudder: -2}", r"rudder: must be a positive"),
    ("cables.length_m=abc", r"could not convert"),
])
def test_bad_overrides_name_the_field(override, match):
    with pytest.raises(InputError, match=match):
        load_scenario("default", overrides=[override])


def test_unknown_scenario_lists_known():
    with pytest.raises(InputError, match="known: .*static_sweep"):
        load_scenario("statik_sweep")


def test_yaml_file_with_typo(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("feel:\n  breakout_N: 30\n  primary_shar: 0.5\n")
    with pytest.raises(InputError, match=r"mine\.yaml.*feel\.primary_shar"):
        load_scenario(str(f))


def test_malformed_yaml_names_line(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("feel:\n  breakout_N: [1, 2\n")
    with pytest.raises(InputError, match=r"bad\.yaml line"):
        load_scenario(str(f))
