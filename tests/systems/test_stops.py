"""EndStop (BISTOP law of App. B)."""
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.systems.clearance import Bistop, bistop_force
from yaw_drake.systems.stops import EndStop, StopParams


def stop():
    return EndStop(StopParams(), 0.09, 1 / 0.4064)


def test_free_inside_the_slot():
    for q in (-0.2, 0.0, 0.2):
        outs, _ = eval_block(stop(), {"motion": [q, 1.0]})
        assert outs["force"][0] == 0.0


def test_pushes_back_beyond_the_stop():
    p = StopParams()
    g = 1 / 0.4064
    x_over = 0.09 + 1e-3
    outs, _ = eval_block(stop(), {"motion": [x_over * g, 0.0]})
    assert outs["force"][0] == pytest.approx(-p.stiffness_N_per_m * 1e-3 / g, rel=1e-9)
    outs, _ = eval_block(stop(), {"motion": [-x_over * g, 0.0]})
    assert outs["force"][0] == pytest.approx(p.stiffness_N_per_m * 1e-3 / g, rel=1e-9)


def test_never_pulls_when_leaving_fast():
    # leaving the stop quickly: damping would pull, BISTOP clamps at zero
    slot = Bistop(lower=-1, upper=1, stiffness=1e6, exponent=1.0, damping=1e4, penetration=1e-4)
    assert bistop_force(slot, 1.0 + 1e-6, -10.0) == 0.0


def test_fused_equals_readable():
    fused_equals_readable(stop, {"motion": [0.25, -0.3]})
