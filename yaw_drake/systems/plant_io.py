"""Glue between the MultibodyPlant and the force Blocks: joint states out, generalized forces in."""


from ..engine import mathfn as m
from ..engine.blocks import Block


class JointStates(Block):
    """Input ``linkage_state`` (nq + nv). One output per joint, named by the joint: [q, v]."""

    def __init__(self, joint_index):
        self.ji = joint_index
        super().__init__(inputs={"linkage_state": joint_index.nq + joint_index.nv},
                         outputs={j: (2, True) for j in joint_index.q})

    def output(self, name, t, x, u):
        s = u["linkage_state"]
        return m.vector(s[self.ji.q[name]], s[self.ji.nq + self.ji.v[name]])


class GeneralizedForces(Block):
    """Sums named contributions into the plant's generalized-force vector.

    ``contributions`` maps an input-port name to the joint it acts on; each input is 1 wide.
    Output ``generalized_force`` (nv).
    """

    def __init__(self, joint_index, contributions: dict):
        self.ji = joint_index
        self.targets = dict(contributions)
        super().__init__(inputs={k: 1 for k in self.targets},
                         outputs={"generalized_force": (joint_index.nv, True)})

    def output(self, name, t, x, u):
        tau = [0.0] * self.ji.nv
        for port, joint in self.targets.items():
            i = self.ji.v[joint]
            tau[i] = tau[i] + u[port][0]
        return m.vector(*tau)
