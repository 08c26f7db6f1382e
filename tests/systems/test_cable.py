"""CableRuns: pretension, Fig. 4.14 curve, slack runs, torques by virtual work."""
import numpy as np
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.errors import InputError
from yaw_drake.systems.cable import CableParams, CableRuns
from yaw_drake.units import LBF

R1, R4 = 0.1524, 0.161544


def block(**kw):
    return CableRuns(CableParams(**kw), R1, R4)


def test_ports():
    b = block()
    assert set(b.input_sizes) == {"forward_quadrant", "aft_quadrant"}
    assert b.output_specs["tensions"] == (2, True) and b.num_states == 0


def test_pretension_at_rest():
    outs, _ = eval_block(block(), {"forward_quadrant": [0, 0], "aft_quadrant": [0, 0]})
    np.testing.assert_allclose(outs["tensions"], [100 * LBF] * 2, rtol=1e-9)
    assert outs["forward_quadrant_torque"][0] == pytest.approx(0.0, abs=1e-9)


def test_curve_passes_fig_4_14_point():
    p = CableParams()
    assert p.curve(0.004) == pytest.approx(400 * LBF, rel=1e-9)
    # slightly nonlinear: stiffening
    assert p.curve(0.002) < 0.5 * p.curve(0.004)


@pytest.mark.parametrize("th1", [-0.02, -0.005, 0.003, 0.01])
def test_tension_against_closed_form_on_a_grid(th1):
    p = CableParams()
    th2 = 0.3 * th1
    d = R1 * th1 - R4 * th2
    outs, _ = eval_block(block(), {"forward_quadrant": [th1, 0], "aft_quadrant": [th2, 0]})
    def T(delta):
        eps = max(delta / p.length_m + p.installed_strain, 0.0)
        return p.e1 * eps + p.e2 * eps ** 2
    np.testing.assert_allclose(outs["tensions"], [T(d), T(-d)], rtol=1e-9)
    # virtual work: torque on the forward quadrant = -R1 (T1 - T2)
    assert outs["forward_quadrant_torque"][0] == pytest.approx(-R1 * (T(d) - T(-d)), rel=1e-9)
    assert outs["aft_quadrant_torque"][0] == pytest.approx(R4 * (T(d) - T(-d)), rel=1e-9)


def test_slack_run_gives_zero_tension():
    p = CableParams()
    th1 = -2 * p.installed_strain * p.length_m / R1     # run 1 shortened beyond its pretension
    outs, _ = eval_block(block(), {"forward_quadrant": [th1, 0], "aft_quadrant": [0, 0]})
    assert outs["tensions"][0] == 0.0
    assert outs["tensions"][1] > 100 * LBF


def test_stiffness_factor_softens():
    assert CableParams(stiffness_factor=0.5).stiffness_N_per_m() < CableParams().stiffness_N_per_m()


def test_fused_equals_readable():
    fused_equals_readable(block, {"forward_quadrant": [0.01, 0.2], "aft_quadrant": [0.004, -0.1]})


@pytest.mark.parametrize("field,value", [("length_m", -1.0), ("pretension_N", 0.0),
                                         ("initial_slope_fraction", 1.5)])
def test_bad_parameters(field, value):
    with pytest.raises(InputError, match=field):
        CableParams(**{field: value}).check("cables")
