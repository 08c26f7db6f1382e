"""Scenario loading: named scenarios, overrides, and bad input named precisely."""
import numpy as np
import pytest

from yaw_drake.model.config import Scenario, load_scenario, scenario_names
from yaw_drake.model.simulate import run
from yaw_drake.errors import InputError
from yaw_drake.systems.clearance import RodEndClearance


def test_every_named_scenario_loads():
    """Every named scenario loads, builds and runs (0.1 s, on its own backend): every signal
    finite, the run at its end."""
    names = scenario_names()
    assert {"static_sweep", "pedal_release_one_third", "pedal_release_two_thirds"} <= set(names)
    for n in names:
        sc = load_scenario(n)
        assert isinstance(sc, Scenario)
        res = run(sc, duration_s=0.1)
        assert len(res.t) > 1 and res.t[-1] == pytest.approx(0.1, abs=1e-9), n
        bad = [k for k, v in res.signals.items() if not np.isfinite(np.asarray(v, float)).all()]
        assert not bad, f"{n}: non-finite {bad}"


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


def test_retired_key_is_accepted_with_a_deprecation_warning(tmp_path, caplog):
    """simulation.fuse_plant (retired: the fused form always fuses the plant) still loads,
    from --set and from a file, with a DeprecationWarning and a logged warning naming it."""
    with pytest.warns(DeprecationWarning, match=r"simulation\.fuse_plant is retired"):
        sc = load_scenario("kick_and_rest", overrides=["simulation.fuse_plant=false"])
    assert repr(sc) == repr(load_scenario("kick_and_rest"))     # SimulatorConfig has no ==
    assert any("simulation.fuse_plant is retired" in r.getMessage() and r.levelname == "WARNING"
               for r in caplog.records)
    f = tmp_path / "mine.yaml"
    f.write_text("simulation: {fuse_plant: true, duration_s: 2.0}\n")
    with pytest.warns(DeprecationWarning, match=r"mine\.yaml: scenario\.simulation\.fuse_plant"):
        assert load_scenario(str(f)).simulation.duration_s == 2.0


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


def test_joint_local_friction_maps_velocity_and_deformation_to_the_pedal():
    """referred_to: joint divides the joint-local transition velocity and deformation by
    r_surface * g_joint (m of surface per m of pedal); forces stay; 'pedal' is the identity."""
    from yaw_drake.model.config import FRICTION_JOINTS
    sc = load_scenario("ch5_kick")
    g = sc.linkage
    gains = g.gains_per_pedal_m()
    for loc, joint in FRICTION_JOINTS.items():
        local = getattr(sc.friction, loc)
        ped = sc.friction.pedal_referred(loc, g)
        rg = g.friction_surface_radius_m(joint) * gains[joint]
        assert ped.transition_velocity == pytest.approx(local.transition_velocity / rg)
        assert ped.max_stiction_deformation == pytest.approx(local.max_stiction_deformation / rg)
        assert ped.static_force == local.static_force
    assert sc.friction.joint_to_pedal("pedal", g) == pytest.approx(1.0)      # the 16 in arm
    assert sc.friction.joint_to_pedal("forward_cable", g) == pytest.approx(1 / 0.6282, rel=1e-3)
    nominal = load_scenario("nominal_friction")
    assert nominal.friction.pedal_referred("pedal", g) is nominal.friction.pedal
    wide = load_scenario("ch5_kick", overrides=["friction.surface_radius_m={summing: 0.1}"])
    assert wide.friction.joint_to_pedal("summing", g) == pytest.approx(
        1 / (0.1 * gains["torque_tube_pivot"]))


@pytest.mark.parametrize("override,match", [
    ("kick.loop=open", r"kick\.loop: must be one of two_step, closed"),
    ("kick.after_s=-1", r"kick\.after_s: must be >= 0"),
    ("friction.referred_to=rod", r"friction\.referred_to: must be 'pedal' or 'joint'"),
    ("friction.surface_radius_m={valve: 0.1}", r"surface_radius_m\.valve: unknown location"),
    ("actuator.friction=!ValveStiction {static_N: 1.0}", r"actuator\.friction\.static_N"),
])
def test_ch5_options_reject_bad_input(override, match):
    with pytest.raises(InputError, match=match):
        load_scenario("ch5_kick", overrides=[override])


def test_two_step_needs_a_flight():
    with pytest.raises(InputError, match="two_step replays a flight"):
        load_scenario("default", overrides=["kick={loop: two_step}"])


def test_stiction_damping_ratio_and_its_null():
    """stiction_damping_ratio 0 keeps stiction_damping; 1 sets it critical for the joint's body
    referred to the pedal (the forward quadrant: 4.9 kg)."""
    from yaw_drake.model.linkage import joint_inertias
    from yaw_drake.systems.friction import critical_stiction_damping
    sc = load_scenario("ch5_kick")
    g = sc.linkage
    p = sc.friction.resolved("forward_cable", g)
    m = (joint_inertias(g)["forward_quadrant_pivot"]
         * g.gains_per_pedal_m()["forward_quadrant_pivot"] ** 2)
    assert m == pytest.approx(4.9, rel=0.01)
    assert p.stiction_damping == pytest.approx(critical_stiction_damping(p, m))
    off = load_scenario("ch5_kick", overrides=["friction.forward_cable.stiction_damping_ratio=0.0",
                                               "friction.forward_cable.stiction_damping=123.0"])
    assert off.friction.resolved("forward_cable", g).stiction_damping == 123.0
