"""Push-pull rod between two linkage joints, through a connection law (rigid or with clearance).

End a moves by ``arm_a * q_a`` (+ an optional offset, e.g. the yaw-damper input at the mixer),
end b by ``arm_b * q_b``; the rod stretch is ``delta = arm_a q_a + offset - arm_b q_b``. The rod
tension T (``clearance.connection_force``) pulls end a back and end b forward, so the generalized
forces are ``-arm_a T`` on joint a and ``+arm_b T`` on joint b (virtual work). For a prismatic
joint the arm is 1 (or a lever ratio) and the generalized force is in N.
"""

from ..engine import mathfn as m
from ..engine.blocks import Block
from .clearance import Connection, connection_force


class PushPullRod(Block):
    """Inputs ``end_a``, ``end_b`` (2: [q, qdot] of each joint) and, if ``with_offset``,
    ``offset`` (2: [m, m/s] added at end a). Outputs ``force_a``, ``force_b`` (1 each:
    generalized force on each joint) and ``tension`` (1, N)."""

    def __init__(self, arm_a: float, arm_b: float, connection: Connection, with_offset=False):
        inputs = {"end_a": 2, "end_b": 2}
        if with_offset:
            inputs["offset"] = 2
        super().__init__(inputs=inputs, outputs={"force_a": (1, True), "force_b": (1, True),
                                                 "tension": (1, True)})
        self.arm_a, self.arm_b = float(arm_a), float(arm_b)
        self.connection = connection
        self.with_offset = with_offset

    def _tension(self, u):
        qa, va = u["end_a"]
        qb, vb = u["end_b"]
        d = self.arm_a * qa - self.arm_b * qb
        dd = self.arm_a * va - self.arm_b * vb
        if self.with_offset:
            d = d + u["offset"][0]
            dd = dd + u["offset"][1]
        return connection_force(self.connection, d, dd)

    def output(self, name, t, x, u):
        T = self._tension(u)
        if name == "force_a":
            return m.vector(-self.arm_a * T)
        if name == "force_b":
            return m.vector(self.arm_b * T)
        return m.vector(T)


class JointSpring(Block):
    """Linear spring-damper of a joint to its neutral: input ``motion`` (2), output ``force`` (1).

    Used for the PCU centering spring (sec. 3.2.2.7) on the input link."""

    def __init__(self, stiffness: float, damping: float):
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, True)})
        self.k, self.c = float(stiffness), float(damping)

    def output(self, name, t, x, u):
        q, qd = u["motion"]
        return m.vector(-self.k * q - self.c * qd)


class Scale(Block):
    """[q, qdot] times a constant: joint motion to a displacement
    (input ``motion``, output ``scaled``)."""

    def __init__(self, gain: float):
        super().__init__(inputs={"motion": 2}, outputs={"scaled": (2, True)})
        self.gain = float(gain)

    def output(self, name, t, x, u):
        q, qd = u["motion"]
        return m.vector(self.gain * q, self.gain * qd)


class Lever(Block):
    """A force at a lever arm as a generalized force: input ``force`` (1, N), output ``torque``."""

    def __init__(self, arm: float):
        super().__init__(inputs={"force": 1}, outputs={"torque": (1, True)})
        self.arm = float(arm)

    def output(self, name, t, x, u):
        return m.vector(self.arm * u["force"][0])


class Difference(Block):
    """Relative motion of two points: inputs ``a``, ``b`` (2 each), output
    ``difference`` = a - b."""

    def __init__(self):
        super().__init__(inputs={"a": 2, "b": 2}, outputs={"difference": (2, True)})

    def output(self, name, t, x, u):
        a, b = u["a"], u["b"]
        return m.vector(a[0] - b[0], a[1] - b[1])


class Mixer(Block):
    """Yaw-damper/trim mixer (sec. 3.2.2.6): the yaw-damper actuator displacement and rate
    (inputs ``yd_command``, ``yd_command_rate``, m and m/s) times ratio4 (App. E) as the offset
    [m, m/s] added to the PCU command rod (output ``offset``)."""

    def __init__(self, ratio4: float):
        super().__init__(inputs={"yd_command": 1, "yd_command_rate": 1},
                         outputs={"offset": (2, True)})
        self.ratio4 = float(ratio4)

    def output(self, name, t, x, u):
        return m.vector(self.ratio4 * u["yd_command"][0], self.ratio4 * u["yd_command_rate"][0])
