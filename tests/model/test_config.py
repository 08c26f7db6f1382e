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


def test_user_file_base_names_package_scenarios(tmp_path):
    """A one-scenario file's ``base:`` (a name or a list) names package scenarios, merged in
    order under the file's own keys, tags and all; the same with --set on top."""
    from yaw_drake.model.config import same_scenario
    f = tmp_path / "mine.yaml"
    f.write_text("base: [kick_and_rest]\nsimulation: {duration_s: 5.0}\n"
                 "rods: {front: !RigidConnection {}}\n")
    sc = load_scenario(str(f))
    ref = load_scenario("kick_and_rest", overrides=["simulation.duration_s=5.0",
                                                    "rods.front=!RigidConnection {}"])
    assert same_scenario(sc, ref)
    assert isinstance(sc.rods.summing, RodEndClearance)       # kept from the base
    assert sc.simulation.integrator.max_step_size == 0.01     # merged below, not replaced
    f.write_text("base: pedal_release_one_third\n")
    assert same_scenario(load_scenario(str(f), overrides=["feel.breakout_N=40"]),
                         load_scenario("pedal_release_one_third", overrides=["feel.breakout_N=40"]))


def test_user_file_of_named_scenarios_bases_in_the_file_first(tmp_path):
    """In a file of named scenarios a base resolves in the file first (a name the package also
    has is the file's), then in the package; FILE.yaml:NAME picks one, FILE.yaml alone takes
    a file's single scenario."""
    f = tmp_path / "mine.yaml"
    f.write_text("nominal_friction:\n  description: mine\n  feel: {breakout_N: 41.0}\n"
                 "rig:\n  base: [ground, nominal_friction]\n  simulation: {duration_s: 4.0}\n")
    rig = load_scenario(f"{f}:rig")
    assert rig.feel.breakout_N == 41.0 and rig.simulation.duration_s == 4.0
    assert type(rig.actuator).__name__ == "HydraulicPcu"            # the package's ground
    assert rig.friction.pedal == load_scenario("ground").friction.pedal
    assert load_scenario(f"{f}:nominal_friction").description == "mine"
    one = tmp_path / "one.yaml"
    one.write_text("rig:\n  base: flight\n  simulation: {duration_s: 4.0}\n")
    sc = load_scenario(str(one))
    assert sc.flight_case == "yaw_kick" and sc.simulation.duration_s == 4.0
    one.write_text("")                                  # an empty file: the defaults
    assert repr(load_scenario(str(one))) == repr(Scenario())


@pytest.mark.parametrize("text,ref,match", [
    ("base: nominal_frictoin\n", "{f}", r"mine\.yaml: scenario\.base: no scenario "
                                        r"'nominal_frictoin'.*did you mean 'nominal_friction'"),
    ("base: {a: 1}\n", "{f}", r"mine\.yaml: scenario\.base: must be a scenario name"),
    ("a:\n  base: b\nb:\n  base: a\n", "{f}:a", r"mine\.yaml \[.\]\.base: inheritance loop"),
    ("a:\n  base: nowhere\n", "{f}:a", r"mine\.yaml \[a\]\.base: no scenario 'nowhere'"),
    ("a: {}\nb: {}\n", "{f}", r"mine\.yaml: holds 2 scenarios \(a, b\): name one as"),
    ("a: {}\n", "{f}:c", r"mine\.yaml: no scenario 'c'"),
    ("feel: {breakout_N: 30}\n", "{f}:a", r"mine\.yaml:a: the file holds one scenario mapping"),
    ("a:\n  base: ground\n  pilto: !PedalForceProfile {}\n", "{f}:a",
     r"mine\.yaml \[a\]: scenario\.pilto: unknown key.*did you mean 'pilot'"),
    ("- 1\n", "{f}", r"mine\.yaml: expected a mapping"),
])
def test_user_file_bad_base_names_file_and_key(tmp_path, text, ref, match):
    f = tmp_path / "mine.yaml"
    f.write_text(text)
    with pytest.raises(InputError, match=match):
        load_scenario(ref.format(f=f))


def test_scenario_file_refs_and_record_maneuver(tmp_path):
    """What names a scenario file, and the maneuver a record of a scenario says: a package
    scenario's name, else ground or flight by whether it flies."""
    from yaw_drake.model.config import record_maneuver, scenario_file_ref
    from pathlib import Path
    assert scenario_file_ref("a/b.yaml") == (Path("a/b.yaml"), None)
    assert scenario_file_ref("a/b.YML:rig") == (Path("a/b.YML"), "rig")
    assert scenario_file_ref("kick_and_rest") is None and scenario_file_ref("x:y") is None
    f = tmp_path / "mine.yaml"
    f.write_text("base: kick_and_rest\n")
    assert record_maneuver("kick_and_rest", load_scenario("kick_and_rest")) == "kick_and_rest"
    assert record_maneuver(str(f), load_scenario(str(f))) == "flight"
    f.write_text("base: pedal_release_one_third\n")
    assert record_maneuver(str(f), load_scenario(str(f))) == "ground"


def test_ground_and_flight_rigs_have_no_schedule():
    """ground: the pedal-release rig (nominal friction, hydraulic PCUs, no aircraft) with the
    pedal held at neutral, never released; flight: kick_and_rest's closed loop, feet off,
    no turbulence, no clearance. Both are maneuvers a record may name."""
    from yaw_drake.model import measured
    from yaw_drake.systems.pilot import PedalForceProfile, PedalPositionProfile
    from yaw_drake.systems.turbulence import NoTurbulence
    from yaw_drake.systems.yaw_damper import NoYawDamper, YawDamper
    from yaw_drake.systems.clearance import RigidConnection
    ground, flight = load_scenario("ground"), load_scenario("flight")
    rig = load_scenario("pedal_release_one_third")
    assert ground.flight_case == "ground" and isinstance(ground.yaw_damper, NoYawDamper)
    assert ground.friction == rig.friction and ground.actuator == rig.actuator
    assert isinstance(ground.pilot, PedalPositionProfile) and ground.pilot.positions_m == [0.0]
    assert ground.pilot.release_time_s == float("inf")
    assert ground.pilot.leg_stiffness_N_per_m == rig.pilot.leg_stiffness_N_per_m
    kick = load_scenario("kick_and_rest")
    assert flight.flight_case == kick.flight_case and flight.friction == kick.friction
    assert flight.actuator == kick.actuator and flight.hinge_moment == kick.hinge_moment
    assert isinstance(flight.yaw_damper, YawDamper) and isinstance(flight.turbulence, NoTurbulence)
    assert isinstance(flight.pilot, PedalForceProfile) and flight.pilot.forces_N == [0.0]
    assert isinstance(flight.rods.front, RigidConnection)
    assert {"ground", "flight"} <= set(measured.known_maneuvers())


def test_aileron_needs_a_flight_and_is_switchable():
    from yaw_drake.systems.aileron import AileronProfile, NoAileron
    assert isinstance(load_scenario("flight").aileron, NoAileron)
    sc = load_scenario("flight", overrides=[
        "aileron=!AileronProfile {times_s: [0, 1], angles_rad: [0, 0.05]}"])
    assert sc.aileron == AileronProfile(times_s=[0.0, 1.0], angles_rad=[0.0, 0.05])
    with pytest.raises(InputError, match=r"scenario\.aileron: needs a flight case"):
        load_scenario("ground", overrides=["aileron=!AileronProfile {times_s: [0], "
                                           "angles_rad: [0.1]}"])
    with pytest.raises(InputError, match=r"aileron\.angles_rad: must be in rad"):
        load_scenario("flight", overrides=["aileron=!AileronProfile {times_s: [0], "
                                           "angles_rad: [5.0]}"])
