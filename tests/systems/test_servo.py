"""Ideal servo, the null actuator variant (yaw_drake/systems/servo.py)."""
import numpy as np
import pytest

from yaw_drake.engine.blocks import Wiring
from yaw_drake.errors import InputError
from yaw_drake.studies.pcu_bench import Rig, simulate
from yaw_drake.systems.pcu import make_actuator_block
from yaw_drake.systems.servo import PRESSURE_LOG_SIZE, IdealServo, IdealServoBlock


def _eval(block, command, piston):
    ctx = block.CreateDefaultContext()
    block.input("command").FixValue(ctx, np.asarray(command, dtype=float))
    block.input("piston").FixValue(ctx, np.asarray(piston, dtype=float))
    return {n: block.GetOutputPort(n).Eval(ctx).copy() for n in block.output_specs}


def test_servo_structure_matches_the_hydraulic_variants():
    b = make_actuator_block(IdealServo())
    assert isinstance(b, IdealServoBlock) and b.num_states == 0
    assert b.input_sizes == {"command": 2, "piston": 2}
    assert b.output_specs["piston_force"] == (1, True)
    assert b.output_specs["pressures"][0] == PRESSURE_LOG_SIZE == 2


def test_servo_force_law_on_a_grid():
    p = IdealServo(time_constant_s=0.05, servo_damping_N_s_per_m=1e5)
    b = IdealServoBlock(p)
    for x_cmd, x_a, v_a in [(0.01, 0.0, 0.0), (-0.02, 0.005, 0.1), (0.0, 0.0, -0.3),
                            (0.03, 0.03, 0.0)]:
        o = _eval(b, [x_cmd, 0.7], [x_a, v_a])
        assert o["piston_force"][0] == pytest.approx(1e5 * ((x_cmd - x_a) / 0.05 - v_a))
        assert o["input_reaction"][0] == 0.0
        assert np.all(o["pressures"] == 0.0)


def test_servo_follows_a_step_with_a_first_order_lag():
    tau, amp = 0.04, 0.01
    r = simulate(IdealServo(time_constant_s=tau), Rig(),
                 dict(kind="step", amplitude_m=amp, rise_s=1e-4),
                 0.3, fused=True, log_period=1e-3, max_step=1e-3)
    t, x = r["t"], r["piston"][0]
    late = t > 0.05 + 0.02
    lag = amp * (1.0 - np.exp(-(t[late] - 0.05) / tau))
    assert np.max(np.abs(x[late] - lag)) < 0.03 * amp
    assert np.max(x) < 1.01 * amp                       # no overshoot beyond 1 %


def test_servo_fused_equals_readable():
    w = Wiring()
    w.add("servo", IdealServoBlock(IdealServo()))
    w.export_input("command", 2, "servo.command")
    w.export_input("piston", 2, "servo.piston")
    w.export_output("piston_force", "servo.piston_force")
    w.export_output("pressures", "servo.pressures")
    _, _, ins, _, outs, _ = w.trace()
    b = IdealServoBlock(IdealServo())
    for cmd, pis in [([0.01, 0.0], [0.002, 0.05]), ([-0.03, 0.1], [0.0, -0.2])]:
        env = dict(zip(ins["command"], cmd))
        env.update(zip(ins["piston"], pis))
        o = _eval(b, cmd, pis)
        assert outs["piston_force"][0].Evaluate(env) == pytest.approx(o["piston_force"][0])
        assert [e.Evaluate(env) for e in outs["pressures"]] == [0.0, 0.0]


@pytest.mark.parametrize("field", ["time_constant_s", "servo_damping_N_s_per_m"])
def test_servo_bad_input(field):
    with pytest.raises(InputError, match=rf"actuator\.{field}"):
        make_actuator_block(IdealServo(**{field: 0.0}))
