"""Exact Jacobians (engine.jacobian) and the tape (engine.tape) against finite differences and
the compiled code: every expression kind, and the closed loop along a run."""
import numpy as np
import pytest

from yaw_drake.engine.compiled import compile_functions, generate_function
from yaw_drake.engine.jacobian import generate_jacobian
from yaw_drake.engine.tape import Tape

from .test_compiled import _every_kind, t, x, y, z

NAMES = {t.get_id(): "t", x.get_id(): "x[0]", y.get_id(): "x[1]", z.get_id(): "x[2]"}
ARGS = "t, x, w, p, out"


def _central(f, u, h):
    """Central differences of f (R^n -> R^m) at u, step h (relative, floor 1)."""
    f0 = f(u)
    J = np.zeros((len(f0), len(u)))
    for j in range(len(u)):
        hj = h * max(1.0, abs(u[j]))
        up, um = u.copy(), u.copy()
        up[j] += hj
        um[j] -= hj
        J[:, j] = (f(up) - f(um)) / (2 * hj)
    return J


def _richardson(f, u, h):
    """Fourth-order differences (central at h and h/2 extrapolated) and the two estimates'
    disagreement, which is large where the step crosses a kink."""
    a, b = _central(f, u, h), _central(f, u, h / 2)
    return (4 * b - a) / 3, np.abs(a - b)


def _one_sided(f, u, h, side):
    """Second-order one-sided differences ((-3 f0 + 4 f1 - f2) / 2h) towards ``side`` (+-1)."""
    f0 = f(u)
    J = np.zeros((len(f0), len(u)))
    for j in range(len(u)):
        hj = side * h * max(1.0, abs(u[j]))
        u1, u2 = u.copy(), u.copy()
        u1[j] += hj
        u2[j] += 2 * hj
        J[:, j] = (-3 * f0 + 4 * f(u1) - f(u2)) / (2 * hj)
    return J


def _dense(rows, cols, vals, n_rows, n_cols):
    J = np.zeros((n_rows, n_cols))
    J[rows, cols] = vals
    return J


def test_every_kind_jacobian_equals_differences():
    exprs = _every_kind()
    src, p = generate_function("f", ARGS, NAMES, exprs)
    jsrc, jp, rows, cols = generate_jacobian("df", ARGS, NAMES, exprs, [x, y, z])
    f = Tape(src, 3, 0, len(p))
    df = Tape(jsrc, 3, 0, len(jp))
    w = np.zeros(0)

    def values(u):
        out = np.zeros(len(exprs))
        f(0.4, u, w, p, out)
        return out
    rng = np.random.default_rng(3)
    for _ in range(20):
        u = np.array([rng.uniform(0.2, 2.8), rng.uniform(-1.8, 1.8), rng.uniform(-0.8, 0.8)])
        vals = np.zeros(len(rows))
        df(0.4, u, w, jp, vals)
        J = _dense(rows, cols, vals, len(exprs), 3)
        Jfd, spread = _richardson(values, u, 1e-4)
        smooth = spread < 1e-6 * (1 + np.abs(Jfd))       # no kink within the step
        np.testing.assert_allclose(J[smooth], Jfd[smooth], rtol=1e-6, atol=1e-7)
        assert smooth.mean() > 0.95
    # structure: exactly the entries an expression depends on
    deps = [{v.get_id() for v in e.GetVariables()} for e in exprs]
    for r, c in zip(rows, cols):
        assert [x, y, z][c].get_id() in deps[r]


def test_tape_equals_compiled_code():
    exprs = _every_kind()
    src, p = generate_function("tape_check", ARGS, NAMES, exprs)
    compiled = compile_functions({"tape_check": src})["tape_check"]
    tape = Tape(src, 3, 0, len(p))
    rng = np.random.default_rng(5)
    for _ in range(20):
        u = np.array([rng.uniform(0.05, 3.0), rng.uniform(-2.0, 2.0), rng.uniform(-0.9, 0.9)])
        a, b = np.zeros(len(exprs)), np.zeros(len(exprs))
        compiled(0.4, u, np.zeros(0), p, a)
        tape(0.4, u, np.zeros(0), p, b)
        np.testing.assert_allclose(b, a, rtol=1e-13, atol=1e-15)


@pytest.fixture(scope="module")
def closed_loop_run():
    """kick_and_rest, 3 s (the kick, the release, the start of the rest), on CVODE."""
    from yaw_drake.model.build import build
    from yaw_drake.model.config import load_scenario
    from yaw_drake.model.simulate import compiled_ode, make_simulator
    sc = load_scenario("kick_and_rest", overrides=["simulation.duration_s=3.0"])
    model = build(sc)
    sim = make_simulator(model)
    ctx = sim.get_mutable_context()
    ode = compiled_ode(model, ctx)
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    from yaw_drake.engine.cvode import CvodeIntegrator
    out = CvodeIntegrator(ode, 1e-6, 1e-6, 0.05).integrate(0.0, 3.0, x0)
    return model, ode, out


def test_closed_loop_jacobian_equals_differences_along_a_run(closed_loop_run):
    """At 12 states along the closed-loop run: the compiled Jacobian equals differences of the
    compiled derivatives to 1e-6 relative (entries scaled by their row: a pressure rate and a
    bristle rate differ by ten orders of magnitude). Fourth-order central differences where
    the derivatives are smooth; where the state sits on a kink (a joint stuck at zero
    velocity, a contact at its onset: central differences average the two sides) the exact
    Jacobian is the one-sided derivative of the side its branches take, so it must equal the
    forward or the backward difference there; a contact just touching (its g^1.1 law) is
    resolved by shorter steps only. Measured: 8 % of the entries need either."""
    model, ode, out = closed_loop_run
    picks = np.linspace(5, len(out.t) - 1, 12).astype(int)
    kinks = total = 0
    for k in picks:
        tk, xk = float(out.t[k]), out.x[k].copy()

        def f(u):
            o = np.zeros(ode.n)
            ode.rhs(tk, u, o)
            return o
        J = ode.jacobian(tk, xk)
        row = np.abs(J).max(axis=1, keepdims=True) + 1e-300
        Jc, _ = _richardson(f, xk, 1e-6)
        central = np.abs(J - Jc) <= 1e-6 * row
        fine = central.copy()        # a contact just touching (g^1.1 at g ~ 1e-8 m) is
        for h in (1e-8, 1e-10):      # resolved only by shorter steps
            fine |= np.abs(J - _richardson(f, xk, h)[0]) <= 1e-6 * row
        one_sided = np.zeros_like(central)
        for h in (1e-7, 1e-9):
            for side in (1.0, -1.0):
                one_sided |= np.abs(J - _one_sided(f, xk, h, side)) <= 1e-6 * row
        ok = fine | one_sided
        assert ok.all(), (tk, [(ode.state_names[i], ode.state_names[j]) for i, j in
                               zip(*np.nonzero(~ok))][:5])
        structural = ode.sparsity() > 0
        assert np.all(J[~structural] == 0.0)
        assert np.all(np.abs(Jc[~structural]) <= 1e-9 * np.broadcast_to(row, J.shape)[~structural])
        kinks += int((~central & structural).sum())
        total += int(structural.sum())
    assert kinks <= 0.15 * total      # measured: 111 of 1,464 (joints stuck at rest)


def test_closed_loop_derivatives_and_logs_equal_the_diagram(closed_loop_run):
    """The flattened ODE's derivatives and logged signals are the diagram's (Drake's own
    evaluation of the same systems) at states along the run."""
    model, ode, out = closed_loop_run
    d = model.diagram
    ctx = d.CreateDefaultContext()
    der = d.AllocateTimeDerivatives()
    for k in np.linspace(0, len(out.t) - 1, 6).astype(int):
        ctx.SetTime(float(out.t[k]))
        ctx.SetContinuousState(out.x[k])
        d.CalcTimeDerivatives(ctx, der)
        want = der.CopyToVector()
        got = np.zeros(ode.n)
        ode.rhs(float(out.t[k]), out.x[k], got)
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * max(np.abs(want).max(), 1e-6))
        logged = ode.logged(float(out.t[k]), out.x[k])
        for sink in model.loggers.values():
            ref = sink.get_input_port().Eval(sink.GetMyContextFromRoot(ctx))
            np.testing.assert_allclose(logged[sink.get_name()], ref, rtol=1e-10, atol=1e-12)
