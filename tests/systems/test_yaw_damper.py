"""Yaw damper: washout closed form, gyro dynamics, limits, fused form, closed-loop damping."""
import dataclasses as dc

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from yaw_drake.engine.blocks import Wiring
from yaw_drake.studies.dutch_roll import closed_loop_dutch_roll, simulate_rudder_step
from yaw_drake.errors import InputError
from yaw_drake.systems.yaw_damper import (NoYawDamper, YawDamper, YawDamperBlock, YawDamperChannel,
                                          linearize_yaw_damper)

CH = YawDamperChannel()


def _run(params, r, t_final, dt=0.01):
    b = DiagramBuilder()
    yd = b.AddSystem(YawDamperBlock(params))
    src = b.AddSystem(ConstantVectorSource([r]))
    b.Connect(src.get_output_port(), yd.input("yaw_rate"))
    lg = LogVectorOutput(yd.GetOutputPort("yd_command"), b, dt)
    d = b.Build()
    sim = Simulator(d)
    sim.get_mutable_integrator().set_target_accuracy(1e-8)
    sim.AdvanceTo(t_final)
    log = lg.FindLog(sim.get_context())
    return log.sample_times(), log.data()[0], yd, sim.get_context()


def test_structure():
    yd = YawDamperBlock(YawDamper())
    assert yd.num_continuous_states() == 6 and yd.GetOutputPort("yd_command").size() == 1
    assert not yd.HasDirectFeedthrough(0, 0)            # state-only output: no algebraic loop
    assert YawDamperBlock(NoYawDamper()).num_continuous_states() == 6


def test_washout_step_response_closed_form():
    """Small yaw-rate step, one channel, limits far away: x(t) from the 3-pole linear chain."""
    ch = dc.replace(CH, authority_m=10.0, rate_limit_m_per_s=100.0)
    p = YawDamper(channels=[ch])
    t, x, _, _ = _run(p, 1e-3, 8.0)
    Ay, By, Cy = linearize_yaw_damper(p)
    # closed form: x(t) = Cy (e^{At} - I) A^{-1} B r via eigen-decomposition
    ev, V = np.linalg.eig(Ay)
    Vi = np.linalg.inv(V)
    ref = [1e-3 * (Cy @ V @ np.diag((np.exp(ev * tt) - 1) / ev) @ Vi @ By).real for tt in t]
    np.testing.assert_allclose(x, ref, atol=1e-9 + 1e-4 * np.max(np.abs(ref)))
    # pure washout part: peak near K r (less the gyro/actuator lags), decays as exp(-t/tau_w)
    assert np.max(x) == pytest.approx(ch.gain_m_per_rad_s * 1e-3, rel=0.1)
    assert x[-1] == pytest.approx(
        ch.gain_m_per_rad_s * 1e-3 * np.exp(-8.0 / ch.washout_time_constant_s), rel=0.1)


def test_gyro_dynamics_first_order():
    p = YawDamper(channels=[CH])
    _, _, yd, ctx = _run(p, 0.02, 3 * CH.gyro_time_constant_s)
    g = yd.GetMyContextFromRoot(ctx).get_continuous_state_vector().CopyToVector()[0]
    assert g == pytest.approx(0.02 * (1 - np.exp(-3.0)), rel=1e-4)


def test_authority_and_rate_limits_hold():
    ch = dc.replace(CH, washout_time_constant_s=100.0)
    t, x, _, _ = _run(YawDamper(channels=[ch]), 5.0, 2.0, dt=0.001)      # huge yaw rate
    assert np.max(np.abs(x)) <= ch.authority_m * (1 + 1e-9)
    assert np.max(np.abs(x)) > 0.95 * ch.authority_m
    rate = np.diff(x) / np.diff(t)
    assert np.max(np.abs(rate)) <= ch.rate_limit_m_per_s * (1 + 1e-6)
    assert np.max(np.abs(rate)) > 0.9 * ch.rate_limit_m_per_s


def test_engage_switches():
    late = YawDamper(channels=[dc.replace(CH, engage_time_s=1.0), dc.replace(CH, enabled=False)])
    t, x, _, _ = _run(late, 0.01, 2.0)
    assert np.all(np.abs(x[t < 1.0]) < 1e-12) and abs(x[-1]) > 1e-5
    t, x, _, _ = _run(dc.replace(late, enabled=False), 0.01, 2.0)
    assert np.max(np.abs(x)) == 0.0
    t, x, _, _ = _run(NoYawDamper(), 0.01, 1.0)
    assert np.max(np.abs(x)) == 0.0


def test_fused_matches_readable():
    w = Wiring()
    blk = w.add("yd", YawDamperBlock(YawDamper(channels=[dc.replace(CH, engage_time_s=0.5), CH])))
    w.export_input("yaw_rate", 1, "yd.yaw_rate")
    w.export_output("yd_command", "yd.yd_command")
    t, states, in_vars, xdot, outs, x0 = w.trace()
    rng = np.random.default_rng(0)
    for tt in (0.2, 0.55, 3.0):
        x = rng.normal(scale=[0.05, 0.05, 0.004] * 2)
        r = rng.normal(scale=0.05)
        env = {t: tt, in_vars["yaw_rate"][0]: r, **dict(zip(states, x))}
        fused = np.array([e.Evaluate(env) for e in xdot])
        direct = blk.derivatives(tt, x, {"yaw_rate": np.array([r])})
        np.testing.assert_allclose(fused, direct, rtol=1e-12, atol=1e-15)
        assert outs["yd_command"][0].Evaluate(env) == pytest.approx(x[2] + x[5])


@pytest.mark.parametrize("case", ["cruise", "yaw_kick"])
def test_dutch_roll_damped_to_zeta_0p3(case):
    z, w, ev = closed_loop_dutch_roll(case, YawDamper())
    assert z >= 0.3 and 1.0 < w < 3.0
    assert max(ev.real) < 0.02           # only the (thesis') slow spiral stays unstable


def test_sustained_pedal_input_passes():
    """Washout: the yaw-damper command dies out and the steady yaw rate is the pilot's."""
    d = np.radians(0.5)
    t, y_off, _ = simulate_rudder_step("yaw_kick", d, 25.0)
    t, y_on, yd = simulate_rudder_step("yaw_kick", d, 25.0, YawDamper())
    assert abs(yd[-1]) < 0.5 * np.max(np.abs(yd))
    assert y_on[4, -1] == pytest.approx(y_off[4, -1], rel=0.2)
    assert np.sign(y_on[4, -1]) == np.sign(y_off[4, -1])


def test_bad_parameters():
    with pytest.raises(InputError, match="gain_m_per_rad_s"):
        YawDamperBlock(YawDamper(channels=[dc.replace(CH, gain_m_per_rad_s=-0.1)]))
    with pytest.raises(InputError, match="washout_time_constant_s"):
        YawDamperBlock(YawDamper(channels=[dc.replace(CH, washout_time_constant_s=0.0)]))
