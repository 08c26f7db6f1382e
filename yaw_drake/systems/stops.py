"""End stops written as stiff force elements (a continuous MultibodyPlant does not enforce joint
limits; drake-notes). The law is BISTOP (thesis App. B, Eqn. B.9): free inside [lower, upper],
beyond it k * g^e with a STEP-ramped damping, never pulling (the force is clamped at zero)."""

import dataclasses as dc

from .. import mathfn as m
from ..blocks import Block
from ..errors import require, require_positive
from ..units import INCH


@dc.dataclass
class StopParams:
    """Limits in the joint's own unit (rad, or m for a slide), referred to the pedal in the YAML."""
    pedal_travel_m: float = 3.6 * INCH        # assumed: pedal stops at +-3.6 in (rudder about +-23 deg)
    torque_tube_travel_m: float = 3.75 * INCH # assumed: torque-tube stops just beyond the pedal stops,
                                              # in pedal-equivalent travel
    stiffness_N_per_m: float = 2.0e6          # assumed: stop stiffness at the pedal-equivalent point
    exponent: float = 1.0
    damping_N_s_per_m: float = 2.0e3          # assumed
    penetration_m: float = 1.0e-4             # depth at full damping (App. B STEP)

    def check(self, path):
        require_positive(self, path, "pedal_travel_m", "torque_tube_travel_m", "stiffness_N_per_m",
                         "exponent", "penetration_m")
        require_positive(self, path, "damping_N_s_per_m", allow_zero=True)
        require(self.torque_tube_travel_m >= self.pedal_travel_m, f"{path}.torque_tube_travel_m",
                "must not be inside the pedal travel")


def bistop(x, xdot, lower, upper, k, e, c_max, d):
    """App. B BISTOP force (pushing back into [lower, upper])."""
    g_lo = m.max(lower - x, 0.0)
    g_hi = m.max(x - upper, 0.0)
    f_lo = m.max(k * g_lo ** e - m.step(g_lo, 0.0, 0.0, d, c_max) * xdot, 0.0)
    f_hi = m.max(k * g_hi ** e + m.step(g_hi, 0.0, 0.0, d, c_max) * xdot, 0.0)
    return f_lo - f_hi


class EndStop(Block):
    """Stops at +-travel (pedal-equivalent m) on a joint that moves g per pedal metre.

    Input ``motion`` (2: [q, qdot]); output ``force`` (1: generalized force on the joint).
    """

    def __init__(self, params: StopParams, travel_m: float, joint_per_pedal_m: float):
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, True)})
        self.p, self.travel, self.g = params, float(travel_m), float(joint_per_pedal_m)

    def output(self, name, t, x, u):
        q, qd = u["motion"]
        p = self.p
        f = bistop(q / self.g, qd / self.g, -self.travel, self.travel, p.stiffness_N_per_m,
                   p.exponent, p.damping_N_s_per_m, p.penetration_m)
        return m.vector(f / self.g)
