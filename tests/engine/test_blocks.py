"""The Block/Wiring framework: readable and fused forms compute the same thing."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from yaw_drake.engine import mathfn as m
from yaw_drake.engine.blocks import Block, Wiring, set_fused_default_state


class Spring(Block):
    def __init__(self, k):
        super().__init__(inputs={"pos": 1}, outputs={"force": (1, True)})
        self.k = k

    def output(self, name, t, x, u):
        return m.vector(-self.k * m.tanh(u["pos"][0]) + m.where(t > 1.0, 0.1, 0.0))


class Mass(Block):
    def __init__(self):
        super().__init__(inputs={"force": 1}, outputs={"pos": (1, False)}, num_states=2,
                         initial_state=[1.0, 0.0], state_names=["q", "v"])

    def derivatives(self, t, x, u):
        return m.vector(x[1], u["force"][0] - 0.3 * x[1])

    def output(self, name, t, x, u):
        return m.vector(x[0])


def _oscillator(mode):
    w = Wiring()
    w.add("s", Spring(2.0))
    w.add("m", Mass())
    w.connect("s.force", "m.force")
    w.connect("m.pos", "s.pos")
    w.export_output("pos", "m.pos")
    b = DiagramBuilder()
    outs = w.build_readable(b)[1] if mode == "readable" else w.build_fused(b)[1]
    d = b.Build()
    sim = Simulator(d)
    set_fused_default_state(d, sim.get_mutable_context())
    sim.AdvanceTo(3.0)
    port = outs["pos"]
    return port.Eval(port.get_system().GetMyContextFromRoot(sim.get_context()))[0]


def test_fused_and_readable_simulate_alike():
    a, b = _oscillator("readable"), _oscillator("fused")
    assert abs(a - 1.0) > 0.1          # it moved
    assert a == pytest.approx(b, rel=1e-6)


def test_unconnected_input_is_an_error():
    w = Wiring()
    w.add("m", Mass())
    w.export_output("pos", "m.pos")
    with pytest.raises(ValueError, match="not connected"):
        w.build_readable(DiagramBuilder())


def test_unknown_port_named():
    w = Wiring()
    w.add("m", Mass())
    with pytest.raises(ValueError, match="no input 'forse'"):
        w.export_input("f", 1, "m.forse")


def test_algebraic_loop_detected():
    w = Wiring()
    w.add("a", Spring(1.0))
    w.add("b", Spring(1.0))
    w.connect("a.force", "b.pos")
    w.connect("b.force", "a.pos")
    w.export_output("f", "a.force")
    with pytest.raises(ValueError, match="algebraic loop"):
        w.trace()


def test_signed_sqrt_is_continuous_with_finite_slope():
    xl = 1e-3
    for x in (0.5 * xl, 2 * xl):
        assert m.signed_sqrt(-x, xl) == pytest.approx(-m.signed_sqrt(x, xl))
    assert m.signed_sqrt(xl * (1 - 1e-9), xl) == pytest.approx(np.sqrt(xl), rel=1e-6)
    slope0 = (m.signed_sqrt(1e-9, xl) - m.signed_sqrt(-1e-9, xl)) / 2e-9
    assert np.isfinite(slope0) and slope0 == pytest.approx(5 / (4 * np.sqrt(xl)), rel=1e-6)
    assert m.signed_sqrt(4.0, xl) == pytest.approx(2.0)


def test_piecewise_linear_value_and_slope():
    v, s = m.piecewise_linear(1.5, [0, 1, 3], [0, 2, 0])
    assert (v, s) == pytest.approx((1.5, -1.0))
    assert m.piecewise_linear(5.0, [0, 1, 3], [0, 2, 0]) == pytest.approx((0.0, 0.0))


def test_step_matches_adams_definition():
    # App. B Eqn. B.12: h0 + a * D^2 (3 - 2 D)
    assert m.step(0.5, 0, 1, 1, 3) == pytest.approx(1 + 2 * 0.25 * 2)
    assert m.step(-1, 0, 1, 1, 3) == 1 and m.step(2, 0, 1, 1, 3) == 3


# ---- build_fused (compiled): shared subexpressions computed once, the readable form's numbers --
class Shared(Block):
    """One costly subexpression used by two outputs and a derivative."""

    def __init__(self):
        super().__init__(inputs={"u": 1}, outputs={"a": (1, True), "b": (1, True)}, num_states=1,
                         initial_state=[0.5], state_names=["z"])

    def _g(self, x, u):
        return m.tanh(2.0 * u["u"][0] + m.exp(-x[0]) + 1.0)

    def derivatives(self, t, x, u):
        return m.vector(-self._g(x, u) * x[0])

    def output(self, name, t, x, u):
        g = self._g(x, u)
        return m.vector(3.0 * g) if name == "a" else m.vector(g + x[0] + m.where(t > 1.0, 1, 0))


def _state_names(diagram):
    """Names of the diagram's continuous states in state-vector order (a readable Block's
    ``block.state``, as the fused form names them)."""
    names = []
    for s in diagram.GetSystems():
        n = s.num_continuous_states()
        if isinstance(s, Block):
            names += [f"{s.get_name()}.{v}" for v in s.state_names[:n]]
        else:
            names += list(getattr(s, "_yaw_state_names",
                                  [f"{s.get_name()}[{i}]" for i in range(n)]))
    return names


def _diagram(wiring, fused):
    b = DiagramBuilder()
    if fused:
        ins, outs, holder = wiring.build_fused(b)
    else:
        (ins, outs), holder = wiring.build_readable(b), None
    for n, p in ins.items():
        b.ExportInput(p, n)
    for n, p in outs.items():
        b.ExportOutput(p, n)
    d = b.Build()
    return d, holder


def _eval_fused(d, t, states: dict, inputs: dict):
    """Outputs (name -> array) and derivatives (state name -> value) of a built fused diagram."""
    ctx = d.CreateDefaultContext()
    set_fused_default_state(d, ctx)
    ctx.SetTime(t)
    names = _state_names(d)
    x = ctx.get_continuous_state_vector().CopyToVector()
    for i, n in enumerate(names):
        x[i] = states.get(n, x[i])
    ctx.SetContinuousState(x)
    for i in range(d.num_input_ports()):
        p = d.get_input_port(i)
        p.FixValue(ctx, inputs[p.get_name()])
    outs = {d.get_output_port(i).get_name(): d.get_output_port(i).Eval(ctx).copy()
            for i in range(d.num_output_ports())}
    xdot = dict(zip(names, d.EvalTimeDerivatives(ctx).CopyToVector()))
    return outs, xdot


def _compare_fused_readable(make_wiring, points, rtol=1e-9):
    (dp, _), (dc, hc) = _diagram(make_wiring(), False), _diagram(make_wiring(), True)
    assert sorted(hc._yaw_state_names) == sorted(_state_names(dp))
    for t, states, inputs in points:
        op, xp = _eval_fused(dp, t, states, inputs)
        oc, xc = _eval_fused(dc, t, states, inputs)
        assert set(op) == set(oc)
        for n in op:
            np.testing.assert_allclose(oc[n], op[n], rtol=rtol,
                                       atol=1e-9 * (1 + np.abs(op[n]).max()), err_msg=n)
        assert set(xc) == set(xp)
        for n, v in xp.items():
            assert xc[n] == pytest.approx(v, rel=rtol, abs=1e-9 * (1 + abs(v))), n
    return dp, dc


def _shared_wiring():
    w = Wiring()
    w.add("s", Shared())
    w.export_input("u", 1, "s.u")
    w.export_output("a", "s.a")
    w.export_output("b", "s.b")
    return w


def _tanh_nodes(e):
    import pydrake.symbolic as sym
    if isinstance(e, sym.Expression) and e.get_kind() in (sym.ExpressionKind.Var,
                                                          sym.ExpressionKind.Constant):
        return 0
    _, args = e.Unapply()
    own = int(isinstance(e, sym.Expression) and e.get_kind() == sym.ExpressionKind.Tanh)
    return own + sum(_tanh_nodes(a) for a in args if isinstance(a, (sym.Expression, sym.Formula)))


def test_fused_shared_subexpression_computed_once():
    import pydrake.symbolic as sym
    from yaw_drake.bench import perf
    from yaw_drake.engine.cse import Dag
    points = [(t, {"s.z": z}, {"u": np.array([u])}) for t, z, u in
              [(0.3, 0.5, -0.2), (1.5, -1.2, 0.7), (2.0, 2.0, 3.0)]]
    dp, dc = _compare_fused_readable(_shared_wiring, points)
    fused = perf.fused_systems(dc)
    assert fused and not perf.fused_systems(dp)             # the compiled form was built
    exprs = [e for s in fused for e in s._yaw_exprs]
    assert sum(_tanh_nodes(e) for e in exprs) == 3          # traced: once per use
    dag = Dag(exprs)                                        # what the compiled code computes
    assert sum(1 for n in dag.nodes if n.is_expr and n.kind == sym.ExpressionKind.Tanh) == 1


def _linkage():
    from yaw_drake.model.build import build, linkage_wiring
    from yaw_drake.model.config import load_scenario
    sc = load_scenario("kick_and_rest")
    ji = build(sc, fused=False).joint_index
    return sc, ji, (lambda: linkage_wiring(sc, ji))


def test_fused_linkage_matches_readable_at_random_points():
    _, ji, make = _linkage()
    w = make()
    _, states, in_vars, _, _, x0 = w.trace()
    rng = np.random.default_rng(7)
    points = []
    for k in range(4):
        st = {v.get_name(): x0i + 0.3 * rng.standard_normal() * (1 + abs(x0i))
              for v, x0i in zip(states, x0)}
        ins = {n: 0.02 * rng.standard_normal(len(v)) for n, v in in_vars.items()}
        points.append((0.5 * k, st, ins))
    _compare_fused_readable(make, points, rtol=1e-8)


def test_linkage_dag_shares_what_the_trees_repeat():
    from yaw_drake.bench.perf import expression_nodes
    from yaw_drake.engine import cse
    _, _, make = _linkage()
    w = make()
    _, _, _, xdot, outs, _ = w.trace()
    roots = list(xdot) + [e for v in outs.values() for e in v]
    dag = cse.Dag(roots)                       # what the compiled code computes, once each
    tree_total = expression_nodes(w)["total"]
    assert tree_total == sum(cse.tree_nodes(e) for e in roots)
    assert tree_total > 3 * len(dag.nodes)     # the traced trees repeat a lot
    assert sum(dag.nodes[r].size for r in dag.roots) == tree_total


def test_fused_nodes_counts_the_compiled_systems():
    from yaw_drake.bench import perf
    dp, dc = _diagram(_shared_wiring(), False)[0], _diagram(_shared_wiring(), True)[0]
    assert perf.fused_nodes(dp)["total"] == 0                 # the readable form has none
    n = perf.fused_nodes(dc)
    assert n["total"] > 0 and n["total"] == sum(v for k, v in n.items() if k != "total")
