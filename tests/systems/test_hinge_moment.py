"""Rudder hinge moment: formula on a grid, spline, null variant, fused form, bad input."""
import numpy as np
import pytest

from yaw_drake.engine.blocks import Wiring
from yaw_drake.errors import InputError
from yaw_drake.systems.aircraft import flight_case
from yaw_drake.systems.hinge_moment import (HingeMomentBlock, LinearHingeMoment, NullHingeMoment,
                                            hinge_moment)


def _eval(block, d, dd, beta):
    ctx = block.CreateDefaultContext()
    block.input("rudder").FixValue(ctx, [d, dd])
    block.input("sideslip").FixValue(ctx, [beta])
    return block.GetOutputPort("hinge_moment").Eval(ctx)[0]


def test_structure_and_null_variant():
    blk = HingeMomentBlock(NullHingeMoment())
    assert blk.input("rudder").size() == 2 and blk.input("sideslip").size() == 1
    assert blk.GetOutputPort("hinge_moment").size() == 1 and blk.num_continuous_states() == 0
    assert _eval(blk, 0.1, 0.5, 0.02) == 0.0
    assert _eval(HingeMomentBlock(LinearHingeMoment()), 0.1, 0.5, 0.02) == 0.0   # ground: q = 0


def test_linear_formula_on_grid_with_flight_case_q():
    p = LinearHingeMoment(flight_case="yaw_kick", C_h_rate=-0.3)
    blk = HingeMomentBlock(p)
    fc = flight_case("yaw_kick").condition
    q, v = fc.dynamic_pressure(), fc.true_airspeed_m_per_s
    for d in np.radians([-5, -1, 0, 0.5, 3]):
        for beta in np.radians([-2, 0, 1]):
            ref = q * p.rudder_area_m2 * p.rudder_chord_m * (
                p.C_h_delta_per_rad * d + p.C_h_beta_per_rad * beta
                - 0.3 * 0.2 * p.rudder_chord_m / (2 * v))
            assert _eval(blk, d, 0.2, beta) == pytest.approx(ref, rel=1e-12, abs=1e-12)
    assert _eval(blk, np.radians(1), 0, 0) < 0          # restoring


def test_spline_table_interpolates_and_extrapolates_linearly():
    xs = list(np.radians([-10, -3, 0, 3, 10]))
    ys = [0.09, 0.02, 0.0, -0.02, -0.09]
    p = LinearHingeMoment(dynamic_pressure_Pa=3200.0, C_h_beta_per_rad=0.0, rudder_table_rad=xs,
                          C_h_table=ys)
    scale = 3200.0 * p.rudder_area_m2 * p.rudder_chord_m
    for x, y in zip(xs, ys):
        assert hinge_moment(p, x, 0.0, 0.0) == pytest.approx(scale * y, rel=1e-9, abs=1e-9)
    far = [hinge_moment(p, np.radians(a), 0.0, 0.0) for a in (12, 14, 16)]
    assert far[2] - far[1] == pytest.approx(far[1] - far[0], rel=1e-9)    # linear beyond the table
    # smooth through a knot: left and right slopes agree
    e = 1e-6
    sl = (hinge_moment(p, xs[1], 0, 0) - hinge_moment(p, xs[1] - e, 0, 0)) / e
    sr = (hinge_moment(p, xs[1] + e, 0, 0) - hinge_moment(p, xs[1], 0, 0)) / e
    assert sl == pytest.approx(sr, rel=1e-3)


def test_fused_matches_readable():
    p = LinearHingeMoment(dynamic_pressure_Pa=3200.0,
                          rudder_table_rad=list(np.radians([-10, 0, 4, 10])),
                          C_h_table=[0.08, 0.0, -0.03, -0.1])
    w = Wiring()
    blk = w.add("hm", HingeMomentBlock(p))
    w.export_input("rudder", 2, "hm.rudder")
    w.export_input("sideslip", 1, "hm.sideslip")
    w.export_output("hinge_moment", "hm.hinge_moment")
    t, states, iv, xdot, outs, x0 = w.trace()
    for d in np.radians([-12, -4, 2, 7, 11]):
        env = {iv["rudder"][0]: d, iv["rudder"][1]: 0.1, iv["sideslip"][0]: 0.01}
        assert outs["hinge_moment"][0].Evaluate(env) == pytest.approx(_eval(blk, d, 0.1, 0.01),
                                                                      rel=1e-12)


def test_bad_input():
    with pytest.raises(InputError, match="C_h_delta_per_rad"):
        HingeMomentBlock(LinearHingeMoment(C_h_delta_per_rad=0.3))
    with pytest.raises(InputError, match="known: cruise"):
        HingeMomentBlock(LinearHingeMoment(flight_case="approach"))
    with pytest.raises(InputError, match="strictly increasing"):
        HingeMomentBlock(LinearHingeMoment(rudder_table_rad=[0.0, 0.2, 0.1], C_h_table=[0, 1, 2]))
