"""Backlash of the simplified plant (thesis App. E):
dead bands at the position outputs of its masses.

App. E: "Not included in Figure E.1 are two Simulink deadband blocks at the position output of
each mass, figuring the backlash in the system" (Table E.1: front 0.000866667 m, aft
0.000254 m). A dead band of total width w passes a position x as

    y = dz(x) = max(x - w/2, 0) + min(x + w/2, 0),   y' = s x',   s = 1 if |x| > w/2 else 0

and, by virtual work, a force F taken by the output side reaches the input side as s F: no
force crosses the open gap. Memoryless (Simulink's Dead Zone block), and exact for a massless
output side held by a spring to neutral: that is the aft gap, whose output (the PCU command
point) the centering spring holds; after a reversal it stays on the same contact side, so the
gap opens only around neutral. A backlash with memory (Simulink's Backlash block) would leave
the command point where the gap let go of it, against that spring.

The front gap's output side is the cable, whose far end is M2, not neutral. Its exact massless
form is the dead band on the relative displacement (``RelativeDeadZone``): the cable end sits
where the cable carries nothing while the gap is open, and follows M1 beyond it,

    y = r + dz(x - r),   y' = r' + s (x' - r'),

r the position of the cable's far end in the same units. A dead band on x1 alone would hold the
cable end at neutral inside the gap (a force on the cable from nowhere, that vanishes from M1
at the edge), or, as Eqn. E.1 writes the cable force on M1 without the gap, pass force across
an open gap.

Variants (YAML tags; ``Backlash`` is their union):

* ``DeadBands`` (App. E, the default): the two widths of Table E.1, at the front mass's output
  (m of pedal travel) and at the aft mass's output (m at the aft quadrant's rod attachment);
* ``ClearanceLaw``: the full model's rod-end clearances of the scenario (``rods.front``,
  ``rods.summing``, ``rods.input``; diametric, ``clearance.RodEndClearance``), each referred to
  where the two-mass model has the gap; the IMPACT contact law in its rigid limit (see
  ``build_simplified``);
* ``NoBacklash`` (null variant): no dead band.

Blocks: ``DeadZone`` (a position through the band), ``DeadZoneForce`` (a force back through
it), ``RelativeDeadZone`` (the band on the displacement relative to a reference). Width 0 is
the identity (s = 1).
"""

import dataclasses as dc
import typing

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require_positive


@dc.dataclass
class DeadBands:
    """App. E's two dead bands (total widths; Table E.1 prints "Backlash")."""
    front_m: float = 0.000866667   # Table E.1 "Backlash front", m of pedal travel at M1's output.
                                   # Taken as the total width (Simulink's deadband width); it equals
                                   # 0.0026/3 exactly (the top of sec. 4.3.3.1's diametric range, in
                                   # inches, over three joints?), but Table E.1 says m: kept in m
    aft_m: float = 0.000254        # Table E.1 "Backlash aft" (0.01 in), m at M2's output

    def check(self, path):
        require_positive(self, path, "front_m", "aft_m", allow_zero=True)


@dc.dataclass
class ClearanceLaw:
    """The scenario's rod-end clearances (``rods.front``, ``rods.summing``, ``rods.input``) as
    the two-mass model's dead bands: front at M1's output, summing at M2's output, input at
    the PCU command after the yaw-damper mixer (where the full model has them)."""

    def check(self, path):
        pass


@dc.dataclass
class NoBacklash:
    """No dead band (null variant)."""

    def check(self, path):
        pass


Backlash = typing.Union[DeadBands, ClearanceLaw, NoBacklash]


def dead_zone_slope(x, width: float):
    """s of the module doc: 1 beyond the gap, 0 inside; 1 everywhere for width 0."""
    if width == 0.0:
        return 1.0
    return m.where(m.abs(x) > 0.5 * width, 1.0, 0.0)


class DeadZone(Block):
    """A dead band of total width ``width_m`` (m) on a position: input ``motion`` [x, x'],
    output ``output`` [y, y'] (module doc)."""

    def __init__(self, width_m: float):
        super().__init__(inputs={"motion": 2}, outputs={"output": (2, True)})
        self.width = float(width_m)

    def output(self, name, t, x, u):
        q, qd = u["motion"]
        return m.vector(m.dead_zone(q, 0.5 * self.width), dead_zone_slope(q, self.width) * qd)


class DeadZoneForce(Block):
    """The force back through a dead band: inputs ``motion`` [x, x'] (its input side) and
    ``load`` [F on its output side, along +y]; output ``force`` [s F on the input side].
    A Block of its own so that ``DeadZone.output`` does not feed through ``load`` (the cable
    and the PCU command close loops through them)."""

    def __init__(self, width_m: float):
        super().__init__(inputs={"motion": 2, "load": 1}, outputs={"force": (1, True)})
        self.width = float(width_m)

    def output(self, name, t, x, u):
        return m.vector(dead_zone_slope(u["motion"][0], self.width) * u["load"][0])


class RelativeDeadZone(Block):
    """A dead band of total width ``width_m`` (m) between ``motion`` [x, x'] and the far end of
    a compliant element, ``reference`` [r, r'] (same units); output ``output`` [y, y'] with
    y = r + dz(x - r) (module doc): the element's near end, which carries no force from it
    while the gap is open."""

    def __init__(self, width_m: float):
        super().__init__(inputs={"motion": 2, "reference": 2}, outputs={"output": (2, True)})
        self.width = float(width_m)

    def output(self, name, t, x, u):
        q, qd = u["motion"]
        r, rd = u["reference"]
        e = q - r
        return m.vector(r + m.dead_zone(e, 0.5 * self.width),
                        rd + dead_zone_slope(e, self.width) * (qd - rd))
