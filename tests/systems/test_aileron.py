"""AileronInput: the null variant and the piecewise-linear profile; in flight, an aileron step
rolls and yaws the aircraft as its control derivatives say."""
import numpy as np
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.errors import InputError
from yaw_drake.model.config import load_scenario
from yaw_drake.model.simulate import run
from yaw_drake.systems.aileron import AileronInput, AileronProfile, NoAileron
from yaw_drake.systems.aircraft import dimensional_matrices, flight_case
from yaw_drake.units import DEG


def test_no_aileron_is_neutral_and_the_profile_interpolates():
    outs, _ = eval_block(AileronInput(NoAileron()), {}, t=3.0)
    assert outs["aileron"][0] == 0.0
    p = AileronProfile(times_s=[1.0, 2.0, 4.0], angles_rad=[0.0, 0.1, -0.05])
    blk = AileronInput(p)
    assert blk.output_specs["aileron"] == (1, False)          # time alone, no feedthrough
    for t, want in ((0.0, 0.0), (1.5, 0.05), (3.0, 0.025), (9.0, -0.05)):
        outs, _ = eval_block(blk, {}, t=t)
        assert outs["aileron"][0] == pytest.approx(want), t


def test_fused_equals_readable():
    p = AileronProfile(times_s=[0.0, 0.5, 1.5], angles_rad=[0.0, 0.08, -0.02])
    fused_equals_readable(lambda: AileronInput(p), {}, t=0.9)


@pytest.mark.parametrize("profile,match", [
    (AileronProfile(times_s=[0, 1], angles_rad=[0.0]), r"aileron\.times_s: needs as many"),
    (AileronProfile(times_s=[1, 0], angles_rad=[0.0, 0.1]), r"aileron\.times_s: must be non-"),
    (AileronProfile(times_s=[0], angles_rad=[10.0]), r"aileron\.angles_rad: must be in rad"),
    (AileronProfile(times_s=[0], angles_rad=[float("nan")]), r"aileron\.angles_rad: .*finite"),
])
def test_bad_profiles(profile, match):
    with pytest.raises(InputError, match=match):
        profile.check("aileron")


STEP_S, RAMP_S, ANGLE_RAD = 0.5, 0.001, 0.02


@pytest.fixture(scope="module")
def step_response():
    """The flight rig (yaw damper off) with a 0.02 rad aileron step at 0.5 s, and without."""
    sets = ["simulation.duration_s=2.0", "yaw_damper.enabled=false"]
    step = (f"aileron=!AileronProfile {{times_s: [0.0, {STEP_S}, {STEP_S + RAMP_S}], "
            f"angles_rad: [0.0, 0.0, {ANGLE_RAD}]}}")
    return run(load_scenario("flight", overrides=sets + [step])), \
        run(load_scenario("flight", overrides=sets))


def test_aileron_step_rolls_and_yaws_as_the_control_derivatives_say(step_response):
    """Just after the step (5 ms, before the roll rate feeds the yaw) p and r grow at
    B[p, aileron] and B[r, aileron] times the step: the signs of C_l_da and C_n_da; later the
    aircraft banks the same way. The aileron is logged in deg, and only when it is an input."""
    res, neutral = step_response
    case = flight_case("yaw_kick")
    _, b, _, _ = dimensional_matrices(case)
    d = case.derivatives
    h = 0.005
    t = STEP_S + h
    elapsed = h - RAMP_S / 2       # s at the full step, the ramp counted at half
    p = float(np.interp(t, res.t, res["roll_rate_radps"]))
    r = float(np.interp(t, res.t, res["yaw_rate_radps"]))
    assert np.sign(p) == np.sign(d.C_l_da) and np.sign(r) == np.sign(d.C_n_da)
    assert p == pytest.approx(b[2, 0] * ANGLE_RAD * elapsed, rel=0.05)
    assert r == pytest.approx(b[4, 0] * ANGLE_RAD * elapsed, rel=0.25)
    phi = float(np.interp(2.0, res.t, res["phi_rad"]))
    assert np.sign(phi) == np.sign(d.C_l_da) and abs(phi) > 0.01
    assert abs(float(np.interp(2.0, neutral.t, neutral["phi_rad"]))) < 1e-9
    assert np.interp(1.0, res.t, res["aileron_deg"]) == pytest.approx(ANGLE_RAD / DEG)
    assert np.interp(1.0, res.t, res["aircraft_input"][:, 0]) == pytest.approx(ANGLE_RAD)
    assert "aileron_deg" not in neutral.signals


def test_the_readable_form_on_drakes_simulator_gives_the_same_step():
    """The Block is a readable LeafSystem too: Drake's Simulator on the readable diagram."""
    step = (f"aileron=!AileronProfile {{times_s: [0.0, 0.1, {0.1 + RAMP_S}], "
            f"angles_rad: [0.0, 0.0, {ANGLE_RAD}]}}")
    sets = ["simulation.duration_s=0.4", "yaw_damper.enabled=false", step]
    cv = run(load_scenario("flight", overrides=sets))
    dr = run(load_scenario("flight", overrides=sets + ["simulation.backend=drake",
                                                      "simulation.fused=false"]))
    for res in (cv, dr):
        assert np.interp(0.4, res.t, res["phi_rad"]) > 0.0
    assert np.interp(0.4, dr.t, dr["phi_rad"]) == pytest.approx(
        np.interp(0.4, cv.t, cv["phi_rad"]), rel=0.02)
