"""The pilot's input at the pedal (thesis 4.2.4.1 "simulation drivers").

* ``PedalPositionProfile``: the pedal is driven in position (the ground-test rig, or a pilot's
  leg) by a stiff spring-damper towards a piecewise-linear reference; the force it takes is the
  measured pedal force. Optionally released at ``release_time_s``: the force then drops to zero
  over ``release_ramp_s`` (the pedal-release test, sec. 4.4.6).
* ``PedalForceProfile``: a piecewise-linear pedal force (N) against time, feet off otherwise.

Both as one Block ``PilotInput``: input ``pedal`` (2: [pedal arm angle (rad), rate]); outputs
``pedal_force`` (1: N at the pedal, positive pushes the left pedal forward) and ``pedal_torque``
(1: the same as a generalized force on the pedal pivot, N*m).
"""

import dataclasses as dc
import math
import typing

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require, require_positive


def _check_knots(path, times, values, what):
    require(len(times) >= 1 and len(times) == len(values), f"{path}.times_s",
            f"needs as many entries as {what} (got {len(times)} and {len(values)})")
    require(all(b >= a for a, b in zip(times, times[1:])), f"{path}.times_s",
            "must be non-decreasing")


@dc.dataclass
class PedalPositionProfile:
    times_s: typing.List[float] = dc.field(default_factory=lambda: [0.0])
    positions_m: typing.List[float] = dc.field(default_factory=lambda: [0.0])
    leg_stiffness_N_per_m: float = 2.0e5   # assumed: a test-rig actuator,
                                           # stiff against the feel (~1e3 N/m)
    leg_damping_N_s_per_m: float = 2.5e3   # assumed: ~0.7 critical with the 17 kg front mechanism
    release_time_s: float = math.inf       # force released from then on (inf: never)
    release_ramp_s: float = 0.005          # assumed: how fast the force drops at release

    def check(self, path):
        _check_knots(path, self.times_s, self.positions_m, "positions_m")
        require_positive(self, path, "leg_stiffness_N_per_m", "release_ramp_s")
        require_positive(self, path, "leg_damping_N_s_per_m", allow_zero=True)


@dc.dataclass
class PedalForceProfile:
    times_s: typing.List[float] = dc.field(default_factory=lambda: [0.0])
    forces_N: typing.List[float] = dc.field(default_factory=lambda: [0.0])

    def check(self, path):
        _check_knots(path, self.times_s, self.forces_N, "forces_N")


PilotProfile = typing.Union[PedalPositionProfile, PedalForceProfile]


class PilotInput(Block):
    def __init__(self, profile: PilotProfile, pedal_arm_m: float):
        feedthrough = isinstance(profile, PedalPositionProfile)
        super().__init__(inputs={"pedal": 2}, outputs={"pedal_force": (1, feedthrough),
                                                       "pedal_torque": (1, feedthrough)})
        self.profile = profile
        self.arm = float(pedal_arm_m)

    def reference(self, t):
        p = self.profile
        if isinstance(p, PedalPositionProfile):
            return m.piecewise_linear(t, p.times_s, p.positions_m)
        return m.piecewise_linear(t, p.times_s, p.forces_N)

    def force(self, t, u):
        p = self.profile
        if isinstance(p, PedalForceProfile):
            return self.reference(t)[0]
        xr, vr = self.reference(t)
        xp, vp = self.arm * u["pedal"][0], self.arm * u["pedal"][1]
        f = p.leg_stiffness_N_per_m * (xr - xp) + p.leg_damping_N_s_per_m * (vr - vp)
        if math.isfinite(p.release_time_s):
            f = f * m.step(t, p.release_time_s, 1.0, p.release_time_s + p.release_ramp_s, 0.0)
        return f

    def output(self, name, t, x, u):
        f = self.force(t, u)
        return m.vector(f if name == "pedal_force" else f * self.arm)
