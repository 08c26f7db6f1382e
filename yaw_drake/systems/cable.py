"""The two cable runs between the forward and aft quadrants (thesis sec. 4.3.1, App. E.2).

Each run is wrapped on the forward quadrant groove (radius R1) and the aft quadrant groove
(R4). Turning the forward quadrant by +theta1 stretches run 1 by R1 theta1 and slackens run 2
by the same; the aft quadrant does the opposite. Tension follows Eqn. (23):

    T = (1 / I_f) * K(eps),   eps = delta / L + eps_installed

with the slightly nonlinear 1/8 in 7x19 stainless curve of Fig. 4.14 (minimum-stiffness curve,
about 400 lbf at 0.004 in/in) written K(eps) = E1 eps + E2 eps^2, and eps_installed chosen so
that T equals the 100 lbf rigging pretension at rest. A run goes slack (T = 0) when its strain
would go negative.
"""

import dataclasses as dc
import math

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require, require_positive
from ..units import LBF


@dc.dataclass
class CableParams:
    pretension_N: float = 100 * LBF        # rigging pretension (sec. 4.2.5.6)
    length_m: float = 12.0                 # assumed: run length cockpit to aft fuselage
                                           # (not in the thesis)
    strain_at_400lbf: float = 0.004        # Fig. 4.14 minimum-stiffness curve:
                                           # 400 lbf at 0.004 in/in
    initial_slope_fraction: float = 0.8    # assumed: dT/deps at eps=0 as a fraction of the 400 lbf
                                           # secant (the curve is "slightly nonlinear", stiffening
                                           # with load)
    installation_factor: float = 1.0       # I_f of Eqn. (23),
                                           # tolerance on cable stiffness (1 = nominal)
    stiffness_factor: float = 1.0          # multiplies K(eps):
                                           # the `cable_stretch` effect (< 1 is softer)
    damping_N_s_per_m: float = 50.0        # assumed: small structural damping per run;
                                           # the thesis models none (4.2.2), a little keeps the
                                           # cable mode from ringing forever

    def check(self, path):
        require_positive(self, path, "pretension_N", "length_m", "strain_at_400lbf",
                         "initial_slope_fraction", "installation_factor", "stiffness_factor")
        require_positive(self, path, "damping_N_s_per_m", allow_zero=True)
        require(self.initial_slope_fraction <= 1.0, f"{path}.initial_slope_fraction",
                f"must be <= 1 (the curve stiffens), got {self.initial_slope_fraction}")

    @property
    def e1(self):  # N per unit strain
        return self.initial_slope_fraction * 400 * LBF / self.strain_at_400lbf

    @property
    def e2(self):  # N per unit strain^2
        return (400 * LBF - self.e1 * self.strain_at_400lbf) / self.strain_at_400lbf ** 2

    def curve(self, eps):
        """Tension (N) at strain eps >= 0 of the Fig. 4.14 curve with the factors applied."""
        return (self.stiffness_factor / self.installation_factor
                * (self.e1 * eps + self.e2 * eps * eps))

    @property
    def installed_strain(self) -> float:
        """eps_installed such that curve(eps) equals the pretension."""
        a = self.stiffness_factor / self.installation_factor * self.e2
        b = self.stiffness_factor / self.installation_factor * self.e1
        return (-b + math.sqrt(b * b + 4 * a * self.pretension_N)) / (2 * a)

    def tension(self, delta, delta_dot):
        """Tension of one run at extra elongation delta (m) and its rate."""
        eps = m.max(delta / self.length_m + self.installed_strain, 0.0)
        damping = m.where(eps > 0.0, self.damping_N_s_per_m * delta_dot, 0.0)
        return m.max(self.curve(eps) + damping, 0.0)

    def stiffness_N_per_m(self) -> float:
        """Small-motion stiffness of one run about the pretension (N/m)."""
        e = self.installed_strain
        return self.stiffness_factor / self.installation_factor * (
            self.e1 + 2 * self.e2 * e) / self.length_m


class CableRuns(Block):
    """Two cable runs between the quadrants.

    Inputs ``forward_quadrant``, ``aft_quadrant`` (2: [angle rad, rate rad/s]).
    Outputs ``forward_quadrant_torque``, ``aft_quadrant_torque`` (1: N*m) and
    ``tensions`` (2: N, runs 1 and 2).
    """

    def __init__(self, params: CableParams, forward_groove_radius_m: float,
                 aft_groove_radius_m: float):
        super().__init__(inputs={"forward_quadrant": 2, "aft_quadrant": 2},
                         outputs={"forward_quadrant_torque": (1, True),
                                  "aft_quadrant_torque": (1, True), "tensions": (2, True)})
        self.params = params
        self.r1 = float(forward_groove_radius_m)
        self.r4 = float(aft_groove_radius_m)

    def _tensions(self, u):
        th1, w1 = u["forward_quadrant"]
        th2, w2 = u["aft_quadrant"]
        d = self.r1 * th1 - self.r4 * th2
        dd = self.r1 * w1 - self.r4 * w2
        return self.params.tension(d, dd), self.params.tension(-d, -dd)

    def output(self, name, t, x, u):
        t1, t2 = self._tensions(u)
        if name == "forward_quadrant_torque":
            return m.vector(-self.r1 * (t1 - t2))
        if name == "aft_quadrant_torque":
            return m.vector(self.r4 * (t1 - t2))
        return m.vector(t1, t2)
