"""PushPullRod, JointSpring, Scale, Lever."""
import numpy as np
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.systems.clearance import RigidConnection, RodEndClearance
from yaw_drake.systems.rod import JointSpring, Lever, PushPullRod, Scale


def test_rigid_rod_forces_by_virtual_work():
    c = RigidConnection()
    rod = PushPullRod(0.2, 0.1, c)
    qa, qb = 0.01, 0.015
    outs, _ = eval_block(rod, {"end_a": [qa, 0.0], "end_b": [qb, 0.0]})
    T = c.stiffness_N_per_m * (0.2 * qa - 0.1 * qb)
    assert outs["tension"][0] == pytest.approx(T)
    assert outs["force_a"][0] == pytest.approx(-0.2 * T)
    assert outs["force_b"][0] == pytest.approx(0.1 * T)


def test_balanced_rod_carries_nothing():
    outs, _ = eval_block(PushPullRod(0.2, 0.1, RigidConnection()),
                         {"end_a": [0.01, 0.3], "end_b": [0.02, 0.6]})
    assert outs["tension"][0] == pytest.approx(0.0, abs=1e-9)


def test_offset_enters_the_stretch():
    rod = PushPullRod(1.0, 1.0, RodEndClearance(clearance_m=0.0), with_offset=True)
    outs, _ = eval_block(rod, {"end_a": [0, 0], "end_b": [0, 0], "offset": [1e-5, 0.0]})
    assert outs["tension"][0] > 0


def test_spring_scale_lever():
    o, _ = eval_block(JointSpring(10.0, 2.0), {"motion": [0.1, 0.5]})
    assert o["force"][0] == pytest.approx(-2.0)
    o, _ = eval_block(Scale(0.05), {"motion": [2.0, -1.0]})
    np.testing.assert_allclose(o["scaled"], [0.1, -0.05])
    o, _ = eval_block(Lever(0.05), {"force": [100.0]})
    assert o["torque"][0] == pytest.approx(5.0)


def test_fused_equals_readable():
    fused_equals_readable(lambda: PushPullRod(0.2, 0.1, RodEndClearance(), with_offset=True),
                          {"end_a": [0.003, 0.1], "end_b": [0.001, 0.0], "offset": [1e-4, 0.0]})
