"""The plant of a scenario: the full linkage, or the thesis' simplified two-mass model (App. E).

``plant: !FullLinkage {}`` (the default) is the MultibodyPlant of ``sdf/linkage.sdf`` with its
force elements (``build.py``). ``plant: !TwoMassLinkage {}`` is App. E's "simplified rudder
control model", wired by ``build_simplified.py`` from the same force laws:

* two translating masses (Fig. E.1): M1 = 16.9 kg at the pedal, coordinate x1 = pedal
  displacement (m, at the 16 in pedal arm), and M2 = 17.6 kg at the aft quadrant, coordinate
  x2 = R3 theta2 (m, at the aft quadrant's rod attachment, as Eqn. E.6's R4 / R3 implies).
  Eqns. E.1-E.2 (signs of Fig. E.1; forces in N):
      M1 x1'' = F_p - F_C1 - F_f1 - F_s1,        M2 x2'' = -F_f2 - F_s2 + F_C2
  F_p the pedal force, F_f friction, F_s the primary / secondary feel, F_C the cable;
* the cable (Eqns. E.3-E.4): the full model's two runs (``cable.CableRuns``) between
  theta1 = ratio1 y1 and theta2 = x2 / R3, y1 = x1 through the front dead band. Their net
  tension reaches the masses by virtual work: F_C1 = ratio1 R1 (T1 - T2), F_C2 = R4 / R3 (T1 - T2).
  Eqn. E.5 prints R1 / R2 (T1 - T2) for the front mass (1.091 (T1 - T2)); that holds for a
  coordinate at the rod attachment R2 (dtheta1/dx = 1 / R2 = 7.16 rad/m), not for Table E.1's
  ratio1 = 4.122 rad/m of pedal travel, for which energy conservation needs ratio1 R1 = 0.628:
  the E.5 form would put 1.74 times the cable force on the pedal. The virtual-work form is used;
* the PCU command x_cmd = G2 y2 (+ ratio4 x_yd, the yaw-damper mixer), y2 = x2 through the aft
  dead band, G2 = dx_cmd/dx2 (``gearing``);
* the PCU pistons and the rudder as one body on the rudder angle delta (rad): the piston is
  x_a = r_h delta (r_h = 1 / ratio3, ratio3 = 13.94451 deg of rudder per in of piston), its
  inertia I_r + m_p r_h^2 (the full model's rudder and pistons, from ``sdf/linkage.sdf``).

Coordinates (``TwoMassIndex``): ``front_mass`` x1 (m), ``aft_mass`` x2 (m), ``rudder_hinge``
delta (rad); state [x1, x2, delta, x1', x2', delta'].
"""

import dataclasses as dc
import typing

import numpy as np

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require, require_positive
from ..units import DEG, G0, INCH
from .deadband import Backlash, ClearanceLaw, DeadBands, NoBacklash

GEARINGS = ("full_model", "table_e1")
COORDINATES = ("front_mass", "aft_mass", "rudder_hinge")


@dc.dataclass
class FullLinkage:
    """The full linkage (MultibodyPlant of sdf/linkage.sdf and its force elements): the default."""

    def check(self, path):
        pass


@dc.dataclass
class TwoMassLinkage:
    """The simplified rudder control model of thesis App. E (module doc).

    What it takes from the scenario: the lever arms and ratios (``linkage``: ratio1, R1-R4,
    ratio2, ratio4, ratio3 as the horn radius), the cable law (``cables``), the feel units
    (``feel``), the stops (``stops``), the friction at the Fig. 4.11 locations (``friction``:
    forward_cable and pedal on M1, aft_cable, summing and input_link on M2; the control valve's
    friction is the actuator's, ``actuator.friction``), the PCU centering spring
    (``pcu_centering``, at the command point), the actuator, the pilot, hinge moment, yaw damper,
    turbulence, accelerations and aircraft. What it does not have: the rod compliance
    (``rods`` only give ``ClearanceLaw`` its clearances), the PCU attachment compliance
    (``rods.pcu_attachment``: piston and rudder are one body), the input link's inertia,
    ``simulation.state_scales``.
    """
    front_mass_kg: float = 16.9    # M1, Table E.1: pedal and front mechanism lumped at the pedal
    aft_mass_kg: float = 17.6      # M2, Table E.1: aft quadrant and summing mechanism at the aft
                                   # quadrant (its rod attachment R3, as Eqn. E.6)
    backlash: Backlash = dc.field(default_factory=DeadBands)   # App. E's dead bands; or the
                                   # scenario's clearances (!ClearanceLaw), or none (!NoBacklash)
    gearing: str = "full_model"    # G2 = dx_cmd/dx2. "full_model": ratio2 / summing_lever_m, the
                                   # full model's summing lever, set so the rigid gearing is the
                                   # 6.3 deg/in of the kinematic test (sec. 4.4.4); "table_e1":
                                   # ratio2 / R3 (x_cmd = ratio2 theta2, Table E.1 alone:
                                   # 4.33 deg/in)

    def check(self, path):
        require_positive(self, path, "front_mass_kg", "aft_mass_kg")
        require(self.gearing in GEARINGS, f"{path}.gearing",
                f"must be one of {', '.join(GEARINGS)}, got {self.gearing!r}")
        self.backlash.check(f"{path}.backlash")


Plant = typing.Union[FullLinkage, TwoMassLinkage]


@dc.dataclass
class TwoMassKinematics:
    """The simplified plant's rigid kinematics and gaps (SI), from its parameters and the
    scenario's ``linkage`` geometry (``make_kinematics``)."""
    pedal_arm_m: float            # pedal displacement per pedal angle
    ratio1_rad_per_m: float       # theta1 per x1
    forward_groove_radius_m: float    # R1
    aft_groove_radius_m: float    # R4
    aft_rod_radius_m: float       # R3: x2 = R3 theta2
    command_per_aft_m: float      # G2, PCU command per x2
    ratio4: float                 # PCU command per yaw-damper displacement
    horn_radius_m: float          # r_h: x_a = r_h delta
    front_play_m: float = 0.0     # dead band at M1's output (m of pedal)
    aft_play_m: float = 0.0       # dead band at M2's output (m of x2)
    input_play_m: float = 0.0     # dead band at the command, after the mixer (m of command)

    @property
    def aft_per_pedal(self) -> float:
        """x2 per x1 of the rigid linkage (m/m): R3 ratio1 R1 / R4."""
        return (self.aft_rod_radius_m * self.ratio1_rad_per_m * self.forward_groove_radius_m
                / self.aft_groove_radius_m)

    def rudder_per_pedal_deg_per_in(self) -> float:
        return self.aft_per_pedal * self.command_per_aft_m / self.horn_radius_m / DEG * INCH

    def command(self, x2, yd=0.0):
        """PCU command (m) at x2 (m) and yaw-damper displacement yd (m): numpy arrays or floats."""
        y2 = _np_dead_zone(np.asarray(x2, float), 0.5 * self.aft_play_m)
        c = self.command_per_aft_m * y2 + self.ratio4 * np.asarray(yd, float)
        return _np_dead_zone(c, 0.5 * self.input_play_m)


def _np_dead_zone(x, half):
    return np.maximum(x - half, 0.0) + np.minimum(x + half, 0.0)


def make_kinematics(p: TwoMassLinkage, g, clearances=(0.0, 0.0, 0.0)) -> TwoMassKinematics:
    """Kinematics of ``p`` on the geometry ``g`` (``linkage.LinkageGeometry``); ``clearances``:
    the scenario's diametric rod-end clearances (front, summing, input; m) for ``ClearanceLaw``."""
    g2 = g.ratio2_m_per_rad / (g.summing_lever_m if p.gearing == "full_model"
                                else g.aft_rod_radius_m)
    k = TwoMassKinematics(g.pedal_arm_m, g.ratio1_rad_per_m, g.forward_groove_radius_m,
                          g.aft_groove_radius_m, g.aft_rod_radius_m, g2, g.ratio4, g.horn_radius_m)
    b = p.backlash
    if isinstance(b, DeadBands):
        return dc.replace(k, front_play_m=b.front_m, aft_play_m=b.aft_m)
    if isinstance(b, ClearanceLaw):
        front, summing, inp = (float(c) for c in clearances)
        # front rod: end a moves R2 ratio1 per m of pedal; summing rod: end a at R3 (= x2);
        # input rod: end b is the command point
        return dc.replace(k, front_play_m=front / (g.forward_rod_radius_m * g.ratio1_rad_per_m),
                          aft_play_m=summing, input_play_m=inp)
    assert isinstance(b, NoBacklash), b
    return k


class TwoMassIndex:
    """Where each coordinate sits in the simplified plant's state (as ``linkage.JointIndex``:
    ``nq``, ``nv``, ``q``, ``v``), with its kinematics for the logged signals."""

    def __init__(self, kinematics: TwoMassKinematics):
        self.kin = kinematics
        self.nq = self.nv = len(COORDINATES)
        self.q = {c: i for i, c in enumerate(COORDINATES)}
        self.v = dict(self.q)

    def signals(self, sig: dict) -> dict:
        """The measured-data signals of a run from its ``q:``/``v:`` signals (and yd_cmd_m)."""
        k = self.kin
        delta, rate = sig["q:rudder_hinge"], sig["v:rudder_hinge"]
        return {"pedal_pos_m": sig["q:front_mass"], "rudder_deg": delta / DEG,
                "rudder_rate_degps": rate / DEG, "pcu_xa_m": k.horn_radius_m * delta,
                "pcu_command_m": k.command(sig["q:aft_mass"], sig.get("yd_cmd_m", 0.0))}


class TwoMassDynamics(Block):
    """Eqns. E.1-E.2 and the lumped piston + rudder: M x'' = F, M = diag(M1, M2, I_eq).

    Input ``generalized_force`` (3: N on M1, N on M2, N*m on the rudder, each along its
    coordinate). Output ``linkage_state`` (6: [x1, x2, delta, x1', x2', delta'], state only).
    """

    def __init__(self, front_mass_kg: float, aft_mass_kg: float, rudder_inertia_kg_m2: float):
        self.masses = (float(front_mass_kg), float(aft_mass_kg), float(rudder_inertia_kg_m2))
        names = [f"{c}_{s}" for s in ("q", "v") for c in COORDINATES]
        super().__init__(inputs={"generalized_force": 3}, outputs={"linkage_state": (6, False)},
                         num_states=6, state_names=names)

    def derivatives(self, t, x, u):
        f = u["generalized_force"]
        return m.vector(x[3], x[4], x[5], *[f[i] / self.masses[i] for i in range(3)])

    def output(self, name, t, x, u):
        return m.vector(*[x[i] for i in range(6)])


class CommandPoint(Block):
    """The PCU command point: input ``motion`` [y2, y2'] (m at the aft mass, after its dead
    band) and, ``with_offset``, ``offset`` [m, m/s] (the yaw-damper mixer's output); output
    ``command`` [G2 y2 + offset, rate] (m, m/s at the PCU input, piston units)."""

    def __init__(self, command_per_aft_m: float, with_offset: bool):
        inputs = {"motion": 2}
        if with_offset:
            inputs["offset"] = 2
        super().__init__(inputs=inputs, outputs={"command": (2, True)})
        self.gain, self.with_offset = float(command_per_aft_m), with_offset

    def output(self, name, t, x, u):
        y, yd = u["motion"]
        c, cd = self.gain * y, self.gain * yd
        if self.with_offset:
            c, cd = c + u["offset"][0], cd + u["offset"][1]
        return m.vector(c, cd)


class OneGStations(Block):
    """1 g down at ``count`` stations (``accelerations.OneGDown``'s field, body axes, m/s^2)
    without the aircraft's ports, for a plant with no gravity field of its own on the ground.
    Output ``station_acceleration`` (3 per station)."""

    def __init__(self, count: int):
        super().__init__(inputs={}, outputs={"station_acceleration": (3 * int(count), False)})
        self.count = int(count)

    def output(self, name, t, x, u):
        return m.vector(*([0.0, 0.0, G0] * self.count))
