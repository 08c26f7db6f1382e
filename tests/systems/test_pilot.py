"""PilotInput: position servo, release, force profiles."""

import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.errors import InputError
from yaw_drake.systems.pilot import PedalForceProfile, PedalPositionProfile, PilotInput

ARM = 0.4064


def test_position_servo_force():
    p = PedalPositionProfile(times_s=[0, 1], positions_m=[0, 0.02])
    outs, _ = eval_block(PilotInput(p, ARM), {"pedal": [0.01 / ARM, 0.0]}, t=0.5)
    expected = p.leg_stiffness_N_per_m * (0.01 - 0.01) + p.leg_damping_N_s_per_m * 0.02
    assert outs["pedal_force"][0] == pytest.approx(expected)
    assert outs["pedal_torque"][0] == pytest.approx(expected * ARM)


def test_release_drops_force_to_zero():
    p = PedalPositionProfile(times_s=[0, 0.5], positions_m=[0, 0.03], release_time_s=1.0)
    before, _ = eval_block(PilotInput(p, ARM), {"pedal": [0.0, 0.0]}, t=0.99)
    after, _ = eval_block(PilotInput(p, ARM), {"pedal": [0.0, 0.0]}, t=1.0 + p.release_ramp_s)
    assert before["pedal_force"][0] > 1000 and after["pedal_force"][0] == 0.0


def test_force_profile_has_no_feedthrough():
    p = PedalForceProfile(times_s=[0, 1], forces_N=[0, 50])
    blk = PilotInput(p, ARM)
    assert blk.output_specs["pedal_force"] == (1, False)
    outs, _ = eval_block(blk, {"pedal": [0, 0]}, t=0.5)
    assert outs["pedal_force"][0] == pytest.approx(25.0)


def test_fused_equals_readable():
    p = PedalPositionProfile(times_s=[0, 1, 2], positions_m=[0, 0.02, -0.01], release_time_s=2.5)
    fused_equals_readable(lambda: PilotInput(p, ARM), {"pedal": [0.01, 0.1]}, t=1.3)


def test_bad_knots():
    with pytest.raises(InputError, match="times_s"):
        PedalPositionProfile(times_s=[0, 2, 1], positions_m=[0, 1, 2]).check("pilot")
    with pytest.raises(InputError, match="times_s"):
        PedalForceProfile(times_s=[0, 1], forces_N=[0]).check("pilot")
