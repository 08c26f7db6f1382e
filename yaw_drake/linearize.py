"""Linearization of a whole closed-loop diagram about a state, and its Dutch-roll mode.

Finite differences of the diagram's time derivatives (central, per state): this works on the
fused and the readable forms alike, and on every effect that is smooth at the operating point.
The Dutch roll is the oscillatory mode whose eigenvector carries the most aircraft yaw rate.
"""
import numpy as np

from .dutch_roll import zeta_wn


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


def aircraft_state_slice(diagram, context):
    """Indices of the aircraft's 5 states [beta, phi, p, psi, r] in the diagram's state vector."""
    aircraft = diagram.GetSubsystemByName("aircraft")
    marker = diagram.CreateDefaultContext()
    xc = marker.get_mutable_continuous_state_vector()
    xc.SetFromVector(np.zeros(xc.size()))
    sub = aircraft.GetMyMutableContextFromRoot(marker)
    sub.SetContinuousState(np.arange(1.0, 6.0))
    full = marker.get_continuous_state_vector().CopyToVector()
    idx = [int(np.nonzero(full == k)[0][0]) for k in range(1, 6)]
    return idx


def dutch_roll_of(diagram, context, wn_range=(0.5, 6.0)):
    """(zeta, wn, eigenvalue, all eigenvalues) of the closed-loop Dutch roll at the context."""
    J = jacobian(diagram, context)
    lam, vec = np.linalg.eig(J)
    idx = aircraft_state_slice(diagram, context)
    r_i, beta_i = idx[4], idx[0]
    best, score = None, -1.0
    for k, l in enumerate(lam):
        if l.imag <= 0:
            continue
        z, w = zeta_wn(l)
        if not (wn_range[0] <= w <= wn_range[1]):
            continue
        v = vec[:, k] / np.linalg.norm(vec[:, k])
        s = abs(v[r_i]) + abs(v[beta_i])
        if s > score:
            best, score = l, s
    if best is None:
        raise ValueError("no oscillatory mode in the Dutch-roll frequency range")
    z, w = zeta_wn(best)
    return z, w, best, lam
