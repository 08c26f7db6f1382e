"""The aileron input of the lateral aircraft (``systems/aircraft.py``, its input u[0], rad).

* ``NoAileron``: the null variant, the ailerons held neutral (0 rad), as every scenario had them
  before the aileron was an input.
* ``AileronProfile``: a piecewise-linear aileron deflection (rad) against time, held at its
  first and last values outside the knots; positive as the aircraft's u[0] (with C_l_da > 0 it
  rolls the aircraft right, p > 0). A measured ``aileron_deg`` channel becomes one of these.

Both as one Block ``AileronInput``: no inputs; output ``aileron`` (1: rad, from time alone, no
feedthrough), wired into the aircraft's input multiplexer by ``model.build.add_aircraft``.
"""

import dataclasses as dc
import math
import typing

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require


@dc.dataclass
class NoAileron:
    """Ailerons neutral (0 rad) throughout."""

    def check(self, path):
        pass


@dc.dataclass
class AileronProfile:
    times_s: typing.List[float] = dc.field(default_factory=lambda: [0.0])    # s, non-decreasing
    angles_rad: typing.List[float] = dc.field(default_factory=lambda: [0.0])  # rad, as u[0]

    def check(self, path):
        require(len(self.times_s) >= 1 and len(self.times_s) == len(self.angles_rad),
                f"{path}.times_s", f"needs as many entries as angles_rad (got "
                                   f"{len(self.times_s)} and {len(self.angles_rad)})")
        require(all(math.isfinite(v) for v in list(self.times_s) + list(self.angles_rad)),
                f"{path}.angles_rad", "times and angles must be finite numbers")
        require(all(b >= a for a, b in zip(self.times_s, self.times_s[1:])), f"{path}.times_s",
                "must be non-decreasing")
        # |angle| < 1 rad (57 deg): an aileron in degrees given as rad would be refused here
        require(all(abs(v) < 1.0 for v in self.angles_rad), f"{path}.angles_rad",
                "must be in rad, |angle| < 1 (the deflection, not degrees)")


Aileron = typing.Union[NoAileron, AileronProfile]


class AileronInput(Block):
    """The aileron deflection (rad) of a profile (``NoAileron``: 0)."""

    def __init__(self, profile: Aileron):
        super().__init__(inputs={}, outputs={"aileron": (1, False)})
        self.profile = profile

    def output(self, name, t, x, u):
        p = self.profile
        if isinstance(p, NoAileron):
            return m.vector(0.0)
        return m.vector(m.piecewise_linear(t, p.times_s, p.angles_rad)[0])
