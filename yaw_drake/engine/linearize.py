"""Linearization of a whole diagram about a state, and the damping of a mode.

Finite differences of the diagram's time derivatives (central, per state): this works on the
fused and the readable forms alike, and on every effect that is smooth at the operating point.
"""
import numpy as np


def jacobian(diagram, context, rel_step: float = 1e-6):
    """df/dx of the diagram's continuous dynamics at the context's state (time frozen)."""
    ctx = context.Clone()
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    n = len(x0)
    J = np.zeros((n, n))
    for i in range(n):
        h = rel_step * max(1.0, abs(x0[i]))
        xp, xm = x0.copy(), x0.copy()
        xp[i] += h
        xm[i] -= h
        ctx.SetContinuousState(xp)
        fp = diagram.EvalTimeDerivatives(ctx).CopyToVector()
        ctx.SetContinuousState(xm)
        fm = diagram.EvalTimeDerivatives(ctx).CopyToVector()
        J[:, i] = (fp - fm) / (2 * h)
    return J


def zeta_wn(lam: complex):
    """(damping ratio, natural frequency rad/s) of an eigenvalue."""
    wn = abs(lam)
    return (-lam.real / wn if wn > 0 else 1.0), wn
