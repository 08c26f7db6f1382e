"""FeelUnit: breakout and the two gradients, share between the units."""
import numpy as np
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.errors import InputError
from yaw_drake.systems.feel import FeelParams, FeelUnit


def test_ports():
    b = FeelUnit(FeelParams(), 1.0, 4.0)
    assert b.input_sizes == {"motion": 2} and b.output_specs == {"force": (1, True)}


@pytest.mark.parametrize("x", [-0.08, -0.02, -0.001, 0.0, 0.0005, 0.03, 0.08])
def test_force_against_closed_form(x):
    p = FeelParams()
    g = 4.122
    outs, _ = eval_block(FeelUnit(p, 0.6, g), {"motion": [g * x, 0.0]})
    k = p.push_gradient_N_per_m if x > 0 else p.pull_gradient_N_per_m
    s = np.tanh(x / p.breakout_width_m)
    k_blend = 0.5 * (p.push_gradient_N_per_m + p.pull_gradient_N_per_m) + \
        0.5 * (p.push_gradient_N_per_m - p.pull_gradient_N_per_m) * s
    expected = 0.6 * (p.breakout_N * s + k_blend * x)
    assert -outs["force"][0] * g == pytest.approx(expected, rel=1e-9, abs=1e-12)
    if abs(x) > 5 * p.breakout_width_m:   # far from neutral: breakout + the branch gradient
        assert abs(expected) == pytest.approx(0.6 * (p.breakout_N + k * abs(x)), rel=1e-3)


def test_gradient_is_higher_near_neutral():
    p = FeelParams()
    near = (p.force(1e-4) - p.force(-1e-4)) / 2e-4
    far = (p.force(0.06) - p.force(0.05)) / 0.01
    assert near > 5 * far


def test_fused_equals_readable():
    fused_equals_readable(lambda: FeelUnit(FeelParams(), 0.3, 2.0), {"motion": [0.01, 0.1]})


def test_bad_share():
    with pytest.raises(InputError, match="primary_share"):
        FeelParams(primary_share=1.2).check("feel")


def test_stored_energy_is_the_integral_of_the_centering_force():
    """E(x) = int_0^x F ds: zero at neutral, dE/dx = F, positive on both sides."""
    p = FeelParams()
    x = np.linspace(-0.05, 0.05, 1001)
    e = p.stored_energy(x, 0.95)
    assert e[500] == pytest.approx(0.0, abs=1e-12) and np.all(e >= -1e-12)
    de = np.gradient(e, x)
    f = np.array([float(p.force(v, 0.95)) for v in x])
    np.testing.assert_allclose(de[5:-5], f[5:-5], rtol=2e-3, atol=2e-2)
    # beyond the breakout: the linear part adds k x^2 / 2
    k = 0.95 * p.push_gradient_N_per_m
    big = p.stored_energy(np.array([0.04, 0.05]), 0.95)
    assert big[1] - big[0] == pytest.approx(
        0.95 * p.breakout_N * 0.01 + k * (0.05 ** 2 - 0.04 ** 2) / 2, rel=0.01)
