"""End stops written as stiff force elements (a continuous MultibodyPlant parses joint limits
but does not enforce them). The law is BISTOP (thesis App. B, Eqn. B.9, ``clearance.bistop_force``):
free inside [lower, upper], beyond it k * g^e with a STEP-ramped damping, never pulling."""

import dataclasses as dc

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require, require_positive
from .clearance import Bistop, bistop_force
from ..units import INCH


@dc.dataclass
class StopParams:
    """Limits in the joint's own unit (rad, or m for a slide), referred to the pedal in the YAML."""
    pedal_travel_m: float = 3.6 * INCH        # assumed: pedal stops at +-3.6 in
                                              # (rudder about +-23 deg)
    torque_tube_travel_m: float = 3.75 * INCH # assumed: torque-tube stops just beyond the pedal
                                              # stops, in pedal-equivalent travel
    stiffness_N_per_m: float = 2.0e6          # assumed: stop stiffness at the pedal-equivalent
                                              # point
    exponent: float = 1.0
    damping_N_s_per_m: float = 2.0e3          # assumed
    penetration_m: float = 1.0e-4             # depth at full damping (App. B STEP)

    def check(self, path):
        require_positive(self, path, "pedal_travel_m", "torque_tube_travel_m", "stiffness_N_per_m",
                         "exponent", "penetration_m")
        require_positive(self, path, "damping_N_s_per_m", allow_zero=True)
        require(self.torque_tube_travel_m >= self.pedal_travel_m, f"{path}.torque_tube_travel_m",
                "must not be inside the pedal travel")


class EndStop(Block):
    """Stops at +-travel (pedal-equivalent m) on a joint that moves g per pedal metre.

    Input ``motion`` (2: [q, qdot]); output ``force`` (1: generalized force on the joint).
    """

    def __init__(self, params: StopParams, travel_m: float, joint_per_pedal_m: float):
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, True)})
        self.g = float(joint_per_pedal_m)
        self.slot = Bistop(lower=-float(travel_m), upper=float(travel_m),
                           stiffness=params.stiffness_N_per_m,
                           exponent=params.exponent, damping=params.damping_N_s_per_m,
                           penetration=params.penetration_m)

    def output(self, name, t, x, u):
        q, qd = u["motion"]
        f = bistop_force(self.slot, q / self.g, qd / self.g)
        return m.vector(f / self.g)
