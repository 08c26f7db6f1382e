"""Push-pull connections between linkage bodies: rigid rod or rod end with clearance.

A connection joins two attachment points whose relative displacement along the
rod is the *stretch* ``delta`` (m, positive when the rod is extended) and its
rate. The force it transmits is ``force`` (N, tension positive: it pulls the two
ends together). Variants (a YAML tag each):

* ``RigidConnection`` (null variant): linear rod spring and damper, no gap.
* ``RodEndClearance``: a dead zone of the diametric clearance, then on each
  side the IMPACT contact law of App. B (Eqn. B.6):
  F = max(k g^e + STEP(g, 0, 0, d_max, c_max) g', 0), with g the penetration
  beyond half the clearance and g' its rate; the max keeps the contact from
  pulling (ADAMS IMPACT clamps the same way).

End stops (a slot [lower, upper]) use the same law as ADAMS BISTOP (App. B,
Eqn. B.9): ``Bistop`` parameters, ``bistop_force`` and the ``StopForce`` Block
(null variant ``NoStop``).
"""

import dataclasses as dc
import typing

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require, require_positive


@dc.dataclass
class RigidConnection:
    """Rod without clearance (the thesis' rigid push-pull rods, made continuous)."""
    stiffness_N_per_m: float = 2.0e7   # assumed: axial stiffness of a ~1 m Al push-pull tube with
                                       # its rod ends
    damping_N_s_per_m: float = 2.0e3   # assumed: 0.1-0.3 of critical for the linkage bodies;
                                       # more would make a fast overdamped pole
                                       # (-c/m) on the light input link

    def check(self, path):
        require_positive(self, path, "stiffness_N_per_m")
        require_positive(self, path, "damping_N_s_per_m", allow_zero=True)


@dc.dataclass
class RodEndClearance:
    """Rod end with diametric clearance; contact law of thesis Table 4.7 / App. B."""
    clearance_m: float = 6.6e-5          # diametric; thesis sec. 4.3.3.1:
                                         # 0.0002-0.0026 in (this: 0.0026 in)
    stiffness_N_per_m: float = 1.397e8   # Table 4.7: 7.0e4 N/mm^e with e = 1.1, converted:
                                         # 7e4 * 1000^1.1 N/m^1.1
    exponent: float = 1.1                # Table 4.7 force exponent
    damping_N_s_per_m: float = 1.0e4     # Table 4.7: 10 N*s/mm
    penetration_m: float = 1.0e-9        # depth at full damping: Table 4.7's 1e-9 mm is below any
                                         # motion resolved here; 1e-9 m keeps it "at contact".
                                         # Measured on the 60 s kick_and_rest: 1e-6 m lets the gaps
                                         # rattle (0.0085 deg off the tight reference, 13.5k steps);
                                         # 1e-9 m: 0.0016 deg, 11.1k steps

    def check(self, path):
        require_positive(self, path, "clearance_m", allow_zero=True)
        require_positive(self, path, "stiffness_N_per_m", "exponent", "penetration_m")
        require_positive(self, path, "damping_N_s_per_m", allow_zero=True)
        require(self.exponent >= 1.0, f"{path}.exponent", f"must be >= 1, got {self.exponent}")


Connection = typing.Union[RigidConnection, RodEndClearance]


def impact(g, g_dot, k, e, c_max, d):
    """App. B IMPACT normal force (N) at penetration g >= 0 (m) and rate g_dot (m/s), never pulling.

    k g^e plus a damping c(g) g_dot whose coefficient rises from 0 at g = 0 to
    c_max at g = d by the ADAMS STEP (Eqn. B.6); clamped at zero (no adhesion).
    """
    spring = k * g if e == 1.0 else k * g ** e
    return m.max(spring + m.step(g, 0.0, 0.0, d, c_max) * g_dot, 0.0)


def connection_force(p, delta, delta_dot):
    """Tension (N) in a connection of parameters ``p`` at stretch ``delta`` (m) and rate (m/s)."""
    if isinstance(p, RigidConnection):
        return p.stiffness_N_per_m * delta + p.damping_N_s_per_m * delta_dot
    half = 0.5 * p.clearance_m
    args = (p.stiffness_N_per_m, p.exponent, p.damping_N_s_per_m, p.penetration_m)
    pull = impact(m.max(delta - half, 0.0), delta_dot, *args)     # extension side: tension
    push = impact(m.max(-delta - half, 0.0), -delta_dot, *args)   # compression side
    return pull - push


@dc.dataclass
class NoStop:
    """No end stop (null variant)."""

    def check(self, path):
        pass


@dc.dataclass
class Bistop:
    """A slot [lower, upper] with BISTOP contacts at its ends (App. B, Eqn. B.9).

    Units follow the joint: m and N on a slide, rad and N*m on a revolute joint.
    """
    lower: float = -1.0e-3        # m (rad); assumed slot ends, set per use
    upper: float = 1.0e-3         # m (rad)
    stiffness: float = 1.397e8    # N/m^e (N*m/rad^e); Table 4.7 contact, as RodEndClearance
    exponent: float = 1.1         # Table 4.7
    damping: float = 1.0e4        # N*s/m (N*m*s/rad); Table 4.7
    penetration: float = 1.0e-6   # m (rad); depth at full damping,
                                  # raised from Table 4.7 as in RodEndClearance

    def check(self, path):
        require(self.upper > self.lower, f"{path}.upper",
                f"must be above lower ({self.lower}), got {self.upper}")
        require_positive(self, path, "stiffness", "exponent", "penetration")
        require_positive(self, path, "damping", allow_zero=True)
        require(self.exponent >= 1.0, f"{path}.exponent", f"must be >= 1, got {self.exponent}")


Stop = typing.Union[NoStop, Bistop]


def bistop_force(p, x, xdot):
    """BISTOP force (N or N*m) pushing x back into [lower, upper]: > 0 below, < 0 above,
    0 inside."""
    if isinstance(p, NoStop):
        return 0.0 * x
    args = (p.stiffness, p.exponent, p.damping, p.penetration)
    return (impact(m.max(p.lower - x, 0.0), -xdot, *args)
            - impact(m.max(x - p.upper, 0.0), xdot, *args))


class StopForce(Block):
    """End stops on one joint. Input ``motion``: [x, xdot]; output ``force``:
    [push into the slot]."""

    def __init__(self, params: Stop):
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, True)})
        self.params = params

    def output(self, name, t, x, u):
        q, qd = u["motion"]
        return m.vector(bistop_force(self.params, q, qd))


class ConnectionForce(Block):
    """Force in one push-pull connection.

    Input ``stretch``: [delta (m), delta_dot (m/s)]. Output ``force``: [tension (N)].
    """

    def __init__(self, params: Connection):
        super().__init__(inputs={"stretch": 2}, outputs={"force": (1, True)})
        self.params = params

    def output(self, name, t, x, u):
        d, dd = u["stretch"]
        return m.vector(connection_force(self.params, d, dd))
