"""Scalar math that works on floats and on ``pydrake.symbolic`` expressions alike.

Every LeafSystem of yaw_drake writes its equations with these functions, so the
same readable Python code can run as a Python LeafSystem (floats) or be traced
once into symbolic expressions that Drake evaluates in C++ (see
``yaw_drake.engine.blocks.Wiring.build_fused``). Use only these for anything
nonlinear: a plain Python ``if`` on a state value breaks symbolic tracing.

The transitions offered here are smooth (C1 or better): error-controlled
integrators step over a smooth transition at the step size the physics allows,
whereas a kink makes them shrink the step and retry.
"""
from __future__ import annotations

import numpy as np
import pydrake.math as _pm
import pydrake.symbolic as _sym

_SYM_TYPES = (_sym.Expression, _sym.Variable)


def is_symbolic(*values) -> bool:
    """True if any value (scalar or array) holds a symbolic expression."""
    for v in values:
        if isinstance(v, _SYM_TYPES):
            return True
        if isinstance(v, np.ndarray) and v.dtype == object:
            return any(isinstance(e, _SYM_TYPES) for e in v.flat)
    return False


tanh = _pm.tanh
exp = _pm.exp
sqrt = _pm.sqrt
sin = _pm.sin
cos = _pm.cos
atan = _pm.atan


def abs(x):  # noqa: A001 - deliberately shadows the builtin inside this module's API
    return _pm.abs(x)


def max(a, b):  # noqa: A001
    return _pm.max(a, b)


def min(a, b):  # noqa: A001
    return _pm.min(a, b)


def where(cond, a, b):
    """``a if cond else b`` for a bool or a symbolic Formula."""
    if isinstance(cond, (bool, np.bool_)):
        return a if cond else b
    return _sym.if_then_else(cond, a, b)


def clamp(x, lo, hi):
    return min(max(x, lo), hi)


def step(x, x0, h0, x1, h1):
    """ADAMS STEP (App. B, Eqn. B.10-B.12): cubic from (x0, h0) to (x1, h1), C1."""
    a = (x - x0) / (x1 - x0)
    a = clamp(a, 0.0, 1.0)
    return h0 + (h1 - h0) * a * a * (3.0 - 2.0 * a)


def smooth_sign(v, v_eps):
    """tanh(v / v_eps): a sign function regularized over the velocity scale v_eps."""
    return tanh(v / v_eps)


def dead_zone(x, half_gap):
    """Signed penetration beyond +-half_gap (0 inside the gap); continuous, kinked at the edges."""
    return max(x - half_gap, 0.0) + min(x + half_gap, 0.0)


def soft_plus(x, width):
    """Smooth max(x, 0): width * log(1 + exp(x / width)).

    Written as max(x, 0) + width * log(1 + exp(-|x| / width)) so that exp never overflows,
    for floats and symbolic expressions alike (the same formula in both forms)."""
    return max(x, 0.0) + width * _pm.log(1.0 + exp(-abs(x) / width))


def signed_sqrt(x, x_lin):
    """sign(x) * sqrt(|x|), made linear for |x| < x_lin so its slope stays finite at 0.

    Used for turbulent orifice flow Q ~ sqrt(dp): the infinite slope of sqrt at
    dp = 0 would make the Jacobian singular and stall implicit integrators.
    The two branches meet with equal value and slope at |x| = x_lin.
    """
    # odd cubic a*x + b*x**3 with f(x_lin) = sqrt(x_lin), f'(x_lin) = 1/(2 sqrt(x_lin))
    s = np.sqrt(x_lin)
    lin = x / (4.0 * s) * (5.0 - (x * x) / (x_lin * x_lin))
    ax = abs(x)
    big = where(x >= 0.0, 1.0, -1.0) * sqrt(max(ax, x_lin))
    return where(ax < x_lin, lin, big)


def vector(*items):
    """Stack scalars (float or symbolic) into a numpy vector of the right dtype."""
    if is_symbolic(*items):
        return np.array([_sym.Expression(i) if not isinstance(i, _sym.Expression) else i
                         for i in items], dtype=object)
    return np.array(items, dtype=float)


def piecewise_linear(t, knots_t, knots_y):
    """Linear interpolation of (knots_t, knots_y) at t, held constant outside; and its slope.

    Returns (value, slope). Works for symbolic t (a chain of if_then_else).
    """
    ts = [float(v) for v in knots_t]
    ys = [float(v) for v in knots_y]
    value, slope = ys[0], 0.0
    for i in range(len(ts) - 1):
        t0, t1, y0, y1 = ts[i], ts[i + 1], ys[i], ys[i + 1]
        if t1 <= t0:
            continue
        k = (y1 - y0) / (t1 - t0)
        value = where(t >= t0, y0 + k * (t - t0), value)
        slope = where(t >= t0, k, slope)
    value = where(t >= ts[-1], ys[-1], value)
    slope = where(t >= ts[-1], 0.0, slope)
    return value, slope
