"""JointStates and GeneralizedForces glue."""
import numpy as np
from pydrake.systems.framework import DiagramBuilder

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.model.linkage import JointIndex, LinkageGeometry, add_linkage_plant
from yaw_drake.systems.plant_io import GeneralizedForces, JointStates


def _ji():
    plant, _, _ = add_linkage_plant(DiagramBuilder(), LinkageGeometry())
    return JointIndex(plant)


def test_joint_states_split_the_plant_state():
    ji = _ji()
    x = np.arange(14.0) + 1
    outs, _ = eval_block(JointStates(ji), {"linkage_state": x})
    for j in ji.q:
        np.testing.assert_allclose(outs[j], [x[ji.q[j]], x[ji.nq + ji.v[j]]])


def test_generalized_forces_sum_by_joint():
    ji = _ji()
    gf = GeneralizedForces(ji, {"a": "rudder_hinge", "b": "rudder_hinge", "c": "pedal_pivot"})
    outs, _ = eval_block(gf, {"a": [1.0], "b": [2.5], "c": [-4.0]})
    tau = outs["generalized_force"]
    assert tau[ji.v["rudder_hinge"]] == 3.5 and tau[ji.v["pedal_pivot"]] == -4.0
    assert np.count_nonzero(tau) == 2


def test_fused_equals_readable():
    ji = _ji()
    fused_equals_readable(lambda: JointStates(ji), {"linkage_state": np.linspace(-1, 1, 14)})
