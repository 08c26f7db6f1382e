"""The Block/Wiring framework: readable and fused forms compute the same thing."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from yaw_drake import mathfn as m
from yaw_drake.blocks import Block, Wiring, set_fused_default_state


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
