"""Primary and secondary feel units: cam and spring-loaded roller (thesis sec. 3.2.2.1, 4.2.6.1).

The cam makes a centering force with a breakout and a higher gradient near neutral. Written as a
force at the pedal (N) against the pedal-equivalent displacement x (m) of the unit's joint:

    F(x) = F_breakout * tanh(x / x_b) + k(x) * x,   k(x) = k_pull..k_push blended by tanh(x / x_b)

so F rises steeply (F_breakout / x_b) within +-x_b of neutral, then with the push (x > 0) or pull
(x < 0) gradient. A unit on a joint whose coordinate moves ``g`` (rad per m of pedal) gives the
generalized force -F / g on that joint (virtual work).
The thesis' absolute values are illegible (docs/thesis-notes.md, sec. 4.4.5); the defaults are
assumed so that the pedal force at 3 in lies within the 105-130 N pilot-effort band of
Table 3.1.
"""

import dataclasses as dc

import numpy as np

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require, require_positive
from ..units import INCH, LBF


@dc.dataclass
class FeelParams:
    breakout_N: float = 8.0 * LBF             # assumed: total breakout at the pedal
                                              # (typical 5-10 lbf)
    push_gradient_N_per_m: float = 1000.0     # assumed: push gradient at the pedal (5.7 lbf/in)
    pull_gradient_N_per_m: float = 900.0      # assumed: pull gradient (Table 4.10 lists both)
    breakout_width_m: float = 0.2 * INCH      # assumed: pedal travel over which the cam's steep
                                              # part acts
    damping_N_s_per_m: float = 220.0          # assumed: viscous damping of the feel units at the
                                              # pedal. The thesis gives none, but reports an
                                              # overdamped pedal release (4.4.6); with friction
                                              # alone the 1/3 release overshoots 2.3 deg.
                                              # 220 N*s/m is 0.3 of critical for the 17 kg front
                                              # mechanism on the steep breakout cam
    primary_share: float = 0.95               # assumed: fraction carried by the primary
                                              # (front) unit; the secondary (aft) unit carries the
                                              # rest. A large aft share loads the cables near
                                              # neutral and stretches them: with 0.7 the
                                              # near-neutral gradient drops 14 % below the
                                              # 6.3 deg/in test,
                                              # so the aft unit is taken as the weaker one

    def check(self, path):
        require_positive(self, path, "breakout_width_m")
        require_positive(self, path, "breakout_N", "push_gradient_N_per_m", "pull_gradient_N_per_m",
                         "damping_N_s_per_m", allow_zero=True)
        require(0.0 <= self.primary_share <= 1.0, f"{path}.primary_share",
                f"must be within 0..1, got {self.primary_share}")

    def force(self, x, share=1.0, v=0.0):
        """Centering force (N at the pedal, opposing x) of a unit carrying `share` of the total,
        at pedal-equivalent displacement x (m) and rate v (m/s)."""
        s = m.tanh(x / self.breakout_width_m)
        k_mean = 0.5 * (self.push_gradient_N_per_m + self.pull_gradient_N_per_m)
        k_half = 0.5 * (self.push_gradient_N_per_m - self.pull_gradient_N_per_m)
        return share * (self.breakout_N * s + (k_mean + k_half * s) * x
                        + self.damping_N_s_per_m * v)


    def stored_energy(self, x, share=1.0, points: int = 4001):
        """Potential energy (J) stored in a unit carrying ``share`` of the total at pedal-equivalent
        displacements x (m, array): int_0^x F(s) ds of the centering force without damping
        (numerically, on a grid over the range of x)."""
        x = np.asarray(x, dtype=float)
        top = max(float(np.max(np.abs(x))) if x.size else 0.0, self.breakout_width_m)
        grid = np.linspace(-top, top, points)
        f = np.array([float(self.force(g, share)) for g in grid])
        e = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(grid))])
        return np.interp(x, grid, e - np.interp(0.0, grid, e))


class FeelUnit(Block):
    """Input ``motion`` (2: [q, qdot] of the joint). Output ``force`` (1: generalized force)."""

    def __init__(self, params: FeelParams, share: float, joint_per_pedal_m: float):
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, True)})
        self.params, self.share, self.g = params, float(share), float(joint_per_pedal_m)

    def output(self, name, t, x, u):
        q, qd = u["motion"]
        return m.vector(-self.params.force(q / self.g, self.share, qd / self.g) / self.g)
