"""The numba-compiled form of the fused expressions equals Drake's symbolic evaluation and the
readable form."""
import dataclasses as dc

import numpy as np
import pydrake.symbolic as sym
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from yaw_drake.bench import perf
from yaw_drake.bench.bench import case_scenario
from yaw_drake.engine.blocks import Block, set_fused_default_state
from yaw_drake.model.build import build
from yaw_drake.engine.compiled import CompiledVectorSystem, add_state_function, generate
from yaw_drake.model.simulate import make_simulator, run

t = sym.Variable("t")
x, y, z = sym.Variable("x"), sym.Variable("y"), sym.Variable("z")


def _every_kind(a=1.7, b=0.3):
    """One expression per kind the Blocks use (and the rest the writer knows)."""
    return [
        a * x + b * y - 3.0 + t, x * y * z * a, x / (y + 2.5), x ** 2, y ** 3, sym.pow(x, 1.1),
        sym.sqrt(x), sym.pow(x, 0.5), sym.exp(-y), sym.log(x), sym.abs(y), sym.sin(x), sym.cos(y),
        sym.tan(z), sym.asin(z), sym.acos(z), sym.atan(y), sym.atan2(y, x), sym.sinh(y),
        sym.cosh(y), sym.tanh(a * y), sym.min(x, y), sym.max(x, y), sym.floor(a * y),
        sym.ceil(a * y),
        sym.if_then_else(x > y, x, y), sym.if_then_else(x >= a, 1.0, 0.0),
        sym.if_then_else(sym.logical_and(x < 2.0, y <= z), x, -y),
        sym.if_then_else(sym.logical_or(x == y, sym.logical_not(y != z)), 1.0, 2.0),
        # a branch that would throw if evaluated when not taken (sqrt of a negative number)
        sym.if_then_else(y > 0.0, sym.sqrt(y), 0.0),
        # Drake orders these two terms by their constants: a > b and a < b give swapped sums
        sym.tanh(a + x) + sym.tanh(b + y) * z,
    ]


def _compiled_values(exprs, u, time=0.4):
    s = CompiledVectorSystem(t, [x, y, z], exprs)
    ctx = s.CreateDefaultContext()
    ctx.SetTime(time)
    s.get_input_port().FixValue(ctx, u)
    return s.get_output_port().Eval(ctx)


def test_every_kind_equals_drake_evaluate():
    rng = np.random.default_rng(0)
    exprs = _every_kind()
    for _ in range(20):
        u = np.array([rng.uniform(0.05, 3.0), rng.uniform(-2.0, 2.0), rng.uniform(-0.9, 0.9)])
        env = {x: u[0], y: u[1], z: u[2], t: 0.4}
        want = np.array([e.Evaluate(env) for e in exprs])
        np.testing.assert_allclose(_compiled_values(exprs, u), want, rtol=1e-13, atol=1e-14)


def test_constants_are_parameters_not_code():
    """A tolerance study changes values, not structure: one compiled function serves them all,
    also where Drake orders the terms of a sum by the constants (a > b against a < b)."""
    src1, p1 = generate("f", t, [x, y, z], _every_kind(1.7, 0.3))
    src2, p2 = generate("f", t, [x, y, z], _every_kind(0.3, 1.7))
    assert src1 == src2 and not np.array_equal(p1, p2)
    assert "1.7" not in src1 and 1.7 in p1
    np.testing.assert_allclose(_compiled_values(_every_kind(0.3, 1.7), np.array([0.4, 0.2, 0.1])),
                               [e.Evaluate({x: 0.4, y: 0.2, z: 0.1, t: 0.4})
                                for e in _every_kind(0.3, 1.7)], rtol=1e-13, atol=1e-14)


def test_coinciding_values_do_not_change_the_code():
    """Two constants that happen to be equal are one node of the hash-consed DAG: a study whose
    sampled values coincide at one run and not at the next (a v/(r g) with r g one to the last
    bit) still gets the same code, with each use its own parameter."""
    def exprs(a, b):
        return [x / a + y, sym.sin(z) / b + x * y]
    src1, p1 = generate("f", t, [x, y, z], exprs(2.5, 2.5))
    src2, p2 = generate("f", t, [x, y, z], exprs(2.5, 2.5000000000000004))
    assert src1 == src2 and len(p1) == len(p2)
    u = np.array([0.4, 0.2, 0.1])
    np.testing.assert_allclose(_compiled_values(exprs(2.5, 3.5), u),
                               [e.Evaluate({x: 0.4, y: 0.2, z: 0.1, t: 0.4})
                                for e in exprs(2.5, 3.5)], rtol=1e-14)


def test_tolerance_variants_of_the_closed_loop_share_code():
    """Two kick_and_rest models whose clearances and one friction location differ in value
    (not from the nominal's coinciding values) compile to the same code."""
    from yaw_drake.systems.clearance import RodEndClearance
    import yaw_drake.engine.compiled as C
    base = _closed_loop(True)

    def variant(c_front, c_input, mu, preload):
        fr = base.friction
        return dc.replace(base, rods=dc.replace(base.rods,
                                                front=RodEndClearance(clearance_m=c_front),
                                                input=RodEndClearance(clearance_m=c_input)),
                          friction=dc.replace(fr, summing=dc.replace(fr.summing, mu_static=mu,
                                                                      preload=preload)))
    funcs = []
    for v in (variant(1.1e-4, 2.7e-5, 1.27, 2.6), variant(1.3e-4, 2.0e-5, 1.35, 3.1)):
        m = build(v)
        funcs.append([s.code()[0] for s in m.diagram.GetSystems()
                      if isinstance(s, C.CompiledVectorSystem)])
    assert len(funcs[0]) == 2 and all(a is b for a, b in zip(*funcs))


def test_unknown_variable_is_a_clear_error():
    with pytest.raises(ValueError, match="neither the time, a state nor an input"):
        generate("f", t, [x], [x + y])


def test_state_functions_linear_gain_else_compiled():
    b = DiagramBuilder()
    src = b.AddSystem(MatrixGain(np.eye(3)))
    lin = add_state_function(b, "lin", t, [x, y, z], [2.0 * x, y - z], src.get_output_port())
    non = add_state_function(b, "non", t, [x, y, z], [sym.sin(x)], src.get_output_port())
    assert isinstance(lin.get_system(), MatrixGain)
    assert isinstance(non.get_system(), CompiledVectorSystem)


def _closed_loop(compiled: bool, duration=60.0):
    """kick_and_rest, compiled or (``simulation.compiled=false``) readable."""
    sc = case_scenario("kick_and_rest", duration)
    return dc.replace(sc, simulation=dc.replace(sc.simulation, compiled=compiled))


def _state_names(model):
    """``perf.state_names``, the readable form's named as the fused form names them: the
    plant's states as LinkageDynamics', each Block's ``block.state`` (other systems' alike)."""
    names = perf.state_names(model)
    if not model.plant_in_diagram:
        return names
    plant = set(model.plant.GetStateNames(False))
    blocks = {s.get_name(): s for s in model.diagram.GetSystems() if isinstance(s, Block)}

    def fused_name(n):
        if n in plant:
            return f"linkage_dynamics.{n}"
        block, _, i = n[:-1].rpartition("[")
        return f"{block}.{blocks[block].state_names[int(i)]}" if block in blocks else n
    return [fused_name(n) for n in names]


def test_closed_loop_derivatives_equal_readable():
    """Full kick_and_rest model: the whole diagram's derivatives at states
    along a run (mid-kick, in the rest) agree to rounding; states matched by name."""
    models = {c: build(_closed_loop(c)) for c in (False, True)}
    assert not models[True].plant_in_diagram and models[False].plant_in_diagram
    names = {c: _state_names(m) for c, m in models.items()}
    assert sorted(names[False]) == sorted(names[True])
    ctxs = {}
    for c, m in models.items():
        ctxs[c] = m.diagram.CreateDefaultContext()
        set_fused_default_state(m.diagram, ctxs[c])
    sim = make_simulator(models[True])
    rng = np.random.default_rng(1)
    for t_s in (0.3, 1.2, 4.0):
        sim.AdvanceTo(t_s)
        xc = sim.get_context().get_continuous_state_vector().CopyToVector()
        for trial in range(3):
            xt = xc * (1 + (1e-3 * rng.standard_normal(len(xc)) if trial else 0.0))
            got = {}
            for c, m in models.items():
                ctx = ctxs[c]
                ctx.SetTime(t_s)
                full = dict(zip(names[True], xt))
                ctx.SetContinuousState([full.get(n, 0.0) for n in names[c]])
                d = m.diagram.EvalTimeDerivatives(ctx).CopyToVector()
                got[c] = dict(zip(names[c], d))
            for n in names[True]:
                a, b = got[True][n], got[False][n]
                assert a == pytest.approx(b, rel=1e-9, abs=1e-9 * (1 + abs(b))), n


def test_closed_loop_run_matches_readable():
    """2 s of kick_and_rest: the error-controlled runs of both forms agree within the run's
    accuracy. Their step sequences part at the first rounding difference (the readable form
    runs on Drake's Simulator), so the tolerance is the accuracy of a run, 3e-3 deg:
    the 60 s bench measures 2.4e-3 deg between a run and its 10x tighter reference (5e-4 before
    the friction law broke away at the static force; measured here: 1.04e-3)."""
    a = run(_closed_loop(True, 2.0)).resample(0.01)
    b = run(_closed_loop(False, 2.0)).resample(0.01)
    assert np.max(np.abs(a["rudder_deg"])) > 0.1                 # the kick moved the rudder
    assert np.max(np.abs(a["rudder_deg"] - b["rudder_deg"])) < 3e-3
