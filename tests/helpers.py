"""Helpers the tests share (imported as ``tests.helpers``): a Block evaluated at fixed inputs
through a Drake context, and its traced (fused) form compared with that at one point."""
import numpy as np

from yaw_drake.engine.blocks import Wiring


def eval_block(block, inputs: dict, t=0.0, x=None):
    """Outputs (dict) and derivatives of a Block at fixed inputs, via a Drake context."""
    ctx = block.CreateDefaultContext()
    ctx.SetTime(t)
    for name, value in inputs.items():
        block.input(name).FixValue(ctx, np.atleast_1d(np.asarray(value, dtype=float)))
    if x is not None:
        ctx.SetContinuousState(np.asarray(x, dtype=float))
    outs = {name: block.GetOutputPort(name).Eval(ctx).copy() for name in block.output_specs}
    xdot = block.EvalTimeDerivatives(ctx).CopyToVector() if block.num_states else np.zeros(0)
    return outs, xdot


def fused_equals_readable(make_block, inputs: dict, t=0.0, x=None, rtol=1e-9):
    """Trace a Block symbolically and compare with its float evaluation at one point."""
    block = make_block()
    outs, xdot = eval_block(block, inputs, t, x)
    w = Wiring()
    w.add("b", make_block())
    for name, value in inputs.items():
        w.export_input(name, len(np.atleast_1d(value)), f"b.{name}")
    for name in block.output_specs:
        w.export_output(name, f"b.{name}")
    tv, states, in_vars, xd, out_exprs, x0 = w.trace()
    env = {tv: t}
    for name, value in inputs.items():
        for var, val in zip(in_vars[name], np.atleast_1d(value)):
            env[var] = float(val)
    xs = x0 if x is None else np.asarray(x, dtype=float)
    for var, val in zip(states, xs):
        env[var] = float(val)
    for name, exprs in out_exprs.items():
        got = np.array([e.Evaluate(env) for e in exprs])
        np.testing.assert_allclose(got, outs[name], rtol=rtol, atol=1e-12, err_msg=name)
    if len(xd):
        got = np.array([e.Evaluate(env) for e in xd])
        np.testing.assert_allclose(got, xdot, rtol=rtol, atol=1e-12)
    return outs, xdot
