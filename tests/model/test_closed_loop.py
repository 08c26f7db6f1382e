"""The closed-loop Diagram end to end (kick_and_rest: most effects on), short horizon;
fused equals readable."""
import numpy as np
import pytest

from tests.helpers import eval_block
from yaw_drake.model.build import build
from yaw_drake.model.config import load_scenario
from yaw_drake.errors import InputError
from yaw_drake.model.simulate import run
from yaw_drake.systems.rod import Mixer
from yaw_drake.systems.yaw_damper import YawDamper, YawDamperBlock


@pytest.fixture(scope="module")
def short_kick():
    # kick_and_rest has most effects: hydraulic PCU, friction, clearance, cables, hinge
    # moment, yaw damper, turbulence
    sc = load_scenario("kick_and_rest", overrides=["simulation.duration_s=1.5"])
    return run(sc)


def test_every_effect_is_in_the_diagram():
    sc = load_scenario("kick_and_rest")
    model = build(sc, fused=False)
    names = {s.get_name() for s in model.diagram.GetSystems()}
    for expected in ("aircraft", "turbulence_gust", "yaw_damper", "mixer", "hinge_moment",
                     "actuator", "cables", "friction_forward_cable", "front_rod", "plant"):
        assert expected in names, expected


def test_closed_loop_runs_and_couples(short_kick):
    r = short_kick
    assert r.t[-1] == pytest.approx(1.5)
    assert np.abs(r["rudder_deg"]).max() > 0.5            # the pedal kick moves the rudder
    assert np.abs(r["yaw_rate_radps"]).max() > 0.01      # ... which yaws the aircraft
    assert np.abs(r["yd_cmd_m"]).max() > 1e-4             # ... and the yaw damper reacts
    # the damper's actuator follows the yaw rate (same sign: positive x_yd gives positive rudder,
    # trailing edge left, which yaws the nose right against a negative, nose-left yaw rate)
    assert np.corrcoef(r["yd_cmd_m"], r["yaw_rate_radps"])[0, 1] > 0.5


def test_fused_equals_readable_closed_loop():
    # a tight explicit integrator, so both forms take (nearly) the same steps
    sc = load_scenario("kick_and_rest", overrides=[
        "simulation.duration_s=0.25", "turbulence=!NoTurbulence {}",
        "simulation.integrator={integration_scheme: runge_kutta3, accuracy: 1.0e-6}"])
    a = run(sc, fused=True).resample(0.01)
    b = run(sc, fused=False).resample(0.01)
    np.testing.assert_allclose(a["rudder_deg"], b["rudder_deg"], atol=1e-4)
    np.testing.assert_allclose(a["yaw_rate_radps"], b["yaw_rate_radps"], atol=1e-6)


def test_mixer_scales_by_ratio4():
    outs, _ = eval_block(Mixer(0.532855), {"yd_command": [0.002], "yd_command_rate": [0.01]})
    np.testing.assert_allclose(outs["offset"], [0.532855 * 0.002, 0.532855 * 0.01])


def test_yaw_damper_rate_output_is_the_actuator_derivative():
    blk = YawDamperBlock(YawDamper())
    x = np.array([0.05, 0.01, 0.001, 0.04, 0.0, -0.002])
    outs, xdot = eval_block(blk, {"yaw_rate": [0.05]}, t=1.0, x=x)
    assert outs["yd_command_rate"][0] == pytest.approx(xdot[2] + xdot[5], rel=1e-12)


@pytest.mark.parametrize("override,match", [
    ("flight_case=mars", "unknown flight case 'mars'; known: cruise, yaw_kick"),
    ("yaw_damper=!YawDamper {}", "needs a flight case"),
])
def test_bad_flight_setup(override, match):
    with pytest.raises(InputError, match=match):
        load_scenario("default", overrides=[override])
