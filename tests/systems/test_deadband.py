"""Dead bands of the simplified plant (App. E): closed form on a grid, force back through the
gap, the relative form, width 0 = identity, fused = readable, variants."""
import numpy as np
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.errors import InputError
from yaw_drake.systems.deadband import (ClearanceLaw, DeadBands, DeadZone, DeadZoneForce,
                                        NoBacklash, RelativeDeadZone)

W = 0.000866667        # Table E.1 front


def closed_form(x, w):
    """Simulink's Dead Zone from -w/2 to w/2, written out."""
    if x > w / 2:
        return x - w / 2
    if x < -w / 2:
        return x + w / 2
    return 0.0


def test_ports():
    assert DeadZone(W).input_sizes == {"motion": 2}
    assert DeadZone(W).output_specs == {"output": (2, True)}
    assert DeadZoneForce(W).input_sizes == {"motion": 2, "load": 1}
    assert RelativeDeadZone(W).input_sizes == {"motion": 2, "reference": 2}
    assert all(b.num_states == 0 for b in (DeadZone(W), DeadZoneForce(W), RelativeDeadZone(W)))


@pytest.mark.parametrize("x", np.linspace(-3 * W, 3 * W, 25))
def test_dead_zone_against_closed_form(x):
    outs, _ = eval_block(DeadZone(W), {"motion": [x, 0.2]})
    assert outs["output"][0] == pytest.approx(closed_form(x, W), abs=1e-15)
    inside = abs(x) <= W / 2
    assert outs["output"][1] == (0.0 if inside else 0.2)
    f, _ = eval_block(DeadZoneForce(W), {"motion": [x, 0.2], "load": [-7.0]})
    assert f["force"][0] == (0.0 if inside else -7.0)     # no force across the open gap


def test_force_is_the_virtual_work_of_the_output():
    """s F is F times dy/dx: the power at the output equals the power at the input."""
    for x in (-2 * W, -0.3 * W, 0.0, 0.4 * W, 5 * W):
        out, _ = eval_block(DeadZone(W), {"motion": [x, 0.3]})
        f, _ = eval_block(DeadZoneForce(W), {"motion": [x, 0.3], "load": [11.0]})
        assert f["force"][0] * 0.3 == pytest.approx(11.0 * out["output"][1])


@pytest.mark.parametrize("e", np.linspace(-2 * W, 2 * W, 17))
def test_relative_dead_zone_against_closed_form(e):
    r, rd = 0.013, -0.05
    outs, _ = eval_block(RelativeDeadZone(W), {"motion": [r + e, 0.1], "reference": [r, rd]})
    assert outs["output"][0] == pytest.approx(r + closed_form(e, W), abs=1e-15)
    # inside the gap the output follows the reference, beyond it the motion
    assert outs["output"][1] == pytest.approx(rd if abs(e) <= W / 2 else 0.1)


def test_width_zero_is_the_identity():
    for x in (-1e-3, 0.0, 2e-4):
        out, _ = eval_block(DeadZone(0.0), {"motion": [x, 0.4]})
        np.testing.assert_array_equal(out["output"], [x, 0.4])
        f, _ = eval_block(DeadZoneForce(0.0), {"motion": [x, 0.4], "load": [3.0]})
        assert f["force"][0] == 3.0
        rel, _ = eval_block(RelativeDeadZone(0.0), {"motion": [x, 0.4], "reference": [0.1, 2.0]})
        np.testing.assert_allclose(rel["output"], [x, 0.4], atol=1e-16)


@pytest.mark.parametrize("x", [-2 * W, 0.1 * W, 3 * W])
def test_fused_equals_readable(x):
    fused_equals_readable(lambda: DeadZone(W), {"motion": [x, 0.2]})
    fused_equals_readable(lambda: DeadZoneForce(W), {"motion": [x, 0.2], "load": [4.0]})
    fused_equals_readable(lambda: RelativeDeadZone(W), {"motion": [x, 0.2],
                                                         "reference": [0.5 * W, -0.1]})


def test_variants():
    assert DeadBands().front_m == 0.000866667 and DeadBands().aft_m == 0.000254  # Table E.1
    for v in (DeadBands(), ClearanceLaw(), NoBacklash(), DeadBands(front_m=0.0, aft_m=0.0)):
        v.check("backlash")
    with pytest.raises(InputError, match="backlash.aft_m"):
        DeadBands(aft_m=-1e-4).check("backlash")
