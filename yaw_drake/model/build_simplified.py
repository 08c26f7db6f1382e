"""The simplified plant (thesis App. E, ``plant: !TwoMassLinkage {}``) as Blocks in a diagram.

``build.build`` calls ``add_two_mass_plant`` in place of the MultibodyPlant; the rest of the
closed loop (aircraft, turbulence, loggers) is the same. The Blocks are the full model's force
laws (pilot, cable runs, feel units, stops, friction, PCU actuator, centering spring, hinge
moment, yaw damper and mixer, inertial loads) on the coordinates of ``systems.two_mass``:

    pilot, primary feel, pedal stops, forward_cable + pedal friction          -> M1 (x1)
    M1 -> front dead band (relative to M2) -> ratio1 -> cable runs <- 1/R3 <- M2 (x2)
    secondary feel, torque-tube stops, aft_cable + summing + input_link friction -> M2
    M2 -> aft dead band -> G2 -> (+ ratio4 x_yd) [-> input dead band] -> PCU command
    PCU command point: centering spring, actuator input reaction, valve friction -> back to M2
    actuator piston force (x r_h), hinge moment, hinge damping, inertial loads -> rudder (delta)

A force crosses a dead band only when its gap is closed (``deadband.DeadZoneForce``); the
front one is on the displacement of M1 relative to the cable's far end (``RelativeDeadZone``).

``ClearanceLaw`` places the scenario's rod-end clearances where the two-mass model has its gaps:
``rods.front`` at M1's output (referred to the pedal through the front rod's arm, R2 ratio1 per
m of pedal), ``rods.summing`` at M2's output (its rod end moves with x2 = R3 theta2) and
``rods.input`` at the command after the mixer (as in the full model, where the yaw-damper
offset enters the input rod). The contact law (App. B IMPACT, 1.4e8 N/m^1.1) is taken in its
rigid limit: under the ~100 N a front rod carries, the contact deflects (100 / 1.4e8)^(1/1.1)
= 2.6 um, 4 % of a 66 um clearance, against the cable's ~59 kN/m (1.7 mm).
"""
import dataclasses as dc
import functools

from ..engine.blocks import Wiring
from .config import Scenario
from .linkage import JointIndex, LinkageGeometry, apply_inertia_overrides, make_linkage_plant
from .logged import add_yaw_damper, export_logged
from ..systems.accelerations import AircraftAccelerations, OneGDown, StationAcceleration
from ..systems.cable import CableRuns
from ..systems.clearance import RodEndClearance
from ..systems.deadband import DeadZone, DeadZoneForce, RelativeDeadZone
from ..systems.feel import FeelUnit
from ..systems.friction import NullFriction, make_friction_block
from ..systems.hinge_moment import HingeMomentBlock, NullHingeMoment
from ..systems.inertial_loads import LinkageInertialLoads
from ..systems.pcu import make_actuator_block
from ..systems.pilot import PilotInput
from ..systems.plant_io import GeneralizedForces, JointStates
from ..systems.rod import JointSpring, Lever, Scale
from ..systems.stops import EndStop
from ..systems.two_mass import (CommandPoint, OneGStations, TwoMassDynamics, TwoMassIndex,
                               TwoMassLinkage, make_kinematics)
from ..systems.yaw_damper import NoYawDamper

# the two-mass plant with the scenario's own clearances at its gaps (``ClearanceLaw``): the
# like-for-like simplified counterpart of a full-model scenario, as a ``--set`` override
LIKE_FOR_LIKE = "plant=!TwoMassLinkage {backlash: !ClearanceLaw {}}"


@functools.lru_cache(maxsize=8)
def _sdf_bodies(overrides: tuple):
    """(piston mass kg, rudder inertia about its hinge kg m^2, SDF mass properties) of the full
    model's linkage (``sdf/linkage.sdf``, inertia overrides applied)."""
    plant = make_linkage_plant()
    ctx = plant.CreateDefaultContext()
    apply_inertia_overrides(plant, ctx, LinkageGeometry(inertia_overrides_kg_m2=dict(overrides)))
    piston = plant.GetBodyByName("pcu_piston").CalcSpatialInertiaInBodyFrame(ctx).get_mass()
    rudder = plant.GetBodyByName("rudder").CalcSpatialInertiaInBodyFrame(ctx)
    i_hinge = rudder.CalcRotationalInertia().CopyToFullMatrix3()[2, 2]   # about the +z hinge
    return float(piston), float(i_hinge), JointIndex(plant).mass_properties


def lumped_rudder_inertia(sc: Scenario):
    """I_r + m_p r_h^2 (kg m^2): the full model's rudder and pistons on the rudder angle."""
    piston, rudder, _ = _sdf_bodies(tuple(sorted(sc.linkage.inertia_overrides_kg_m2.items())))
    return rudder + piston * sc.linkage.horn_radius_m ** 2


def _clearance(conn) -> float:
    return conn.clearance_m if isinstance(conn, RodEndClearance) else 0.0


def two_mass_index(sc: Scenario) -> TwoMassIndex:
    r = sc.rods
    return TwoMassIndex(make_kinematics(sc.plant, sc.linkage, (
        _clearance(r.front), _clearance(r.summing), _clearance(r.input))))


class _TwoMassWiring:
    """Adds the simplified plant's Blocks to a Wiring, part by part, and collects the forces on
    each coordinate ("block.port" -> coordinate) that ``two_mass_wiring`` sums."""

    def __init__(self, sc: Scenario, idx: TwoMassIndex, w: Wiring, hinge, stations,
                 prescribed_mixer: bool = False):
        self.sc, self.idx, self.w, self.k = sc, idx, w, idx.kin
        self.hinge, self.stations = hinge, stations
        self.prescribed_mixer = prescribed_mixer   # the mixer offset comes from outside (replay)
        self.forces = {}

    @staticmethod
    def coord(name):
        return f"coordinates.{name}"

    def on(self, blockport, coord):
        self.forces[blockport] = coord

    def gap(self, name, width, motion):
        """A dead band ``name`` of ``width`` (m) on ``motion``: returns its output motion."""
        if width == 0.0:
            return motion
        self.w.add(name, DeadZone(width))
        self.w.connect(motion, f"{name}.motion")
        return f"{name}.output"

    def back_through_gap(self, name, width, motion, load):
        """The force ``load`` (on the output side of the dead band ``name`` on ``motion``) on
        its input side."""
        if width == 0.0:
            return load
        self.w.add(f"{name}_force", DeadZoneForce(width))
        self.w.connect(motion, f"{name}_force.motion")
        self.w.connect(load, f"{name}_force.load")
        return f"{name}_force.force"

    def scaled(self, name, gain, src):
        self.w.add(name, Scale(gain))
        self.w.connect(src, f"{name}.motion")
        return f"{name}.scaled"

    def lever(self, name, arm, src):
        self.w.add(name, Lever(arm))
        self.w.connect(src, f"{name}.force")
        return f"{name}.torque"

    def pilot(self):
        w, arm = self.w, self.sc.linkage.pedal_arm_m
        self.pedal = self.scaled("pedal_angle", 1.0 / arm, self.coord("front_mass"))
        w.add("pilot", PilotInput(self.sc.pilot, arm))
        w.connect(self.pedal, "pilot.pedal")
        self.on("pilot.pedal_force", "front_mass")

    def cables(self):
        w, k = self.w, self.k
        w.add("cables", CableRuns(self.sc.cables, k.forward_groove_radius_m, k.aft_groove_radius_m))
        x1 = self.coord("front_mass")
        y1 = x1
        if k.front_play_m > 0:      # the gap between M1 and the cable, relative to the cable's
            w.add("front_play", RelativeDeadZone(k.front_play_m))     # far end (M2, in pedal m)
            w.connect(x1, "front_play.motion")
            w.connect(self.scaled("aft_mass_at_pedal", 1.0 / k.aft_per_pedal,
                                  self.coord("aft_mass")), "front_play.reference")
            y1 = "front_play.output"
        w.connect(self.scaled("forward_quadrant", k.ratio1_rad_per_m, y1),
                  "cables.forward_quadrant")
        # virtual work, dtheta1/dx1 = ratio1 (beyond the gap; inside it the cable carries nothing)
        self.on(self.lever("front_cable_force", k.ratio1_rad_per_m,
                           "cables.forward_quadrant_torque"), "front_mass")
        w.connect(self.scaled("aft_quadrant", 1.0 / k.aft_rod_radius_m, self.coord("aft_mass")),
                  "cables.aft_quadrant")
        self.on(self.lever("aft_cable_force", 1.0 / k.aft_rod_radius_m,
                           "cables.aft_quadrant_torque"), "aft_mass")

    def feel_stops(self):
        sc, w, g2 = self.sc, self.w, self.k.aft_per_pedal
        feel = sc.feel
        for name, coord, share, gain in (
                ("primary_feel", "front_mass", feel.primary_share, 1.0),
                ("secondary_feel", "aft_mass", 1.0 - feel.primary_share, g2)):
            w.add(name, FeelUnit(feel, share, gain))
            w.connect(self.coord(coord), f"{name}.motion")
            self.on(f"{name}.force", coord)
        for name, coord, travel, gain in (
                ("pedal_stops", "front_mass", sc.stops.pedal_travel_m, 1.0),
                ("torque_tube_stops", "aft_mass", sc.stops.torque_tube_travel_m, g2)):
            w.add(name, EndStop(sc.stops, travel, gain))
            w.connect(self.coord(coord), f"{name}.motion")
            self.on(f"{name}.force", coord)

    def friction(self):
        g2 = self.k.aft_per_pedal
        for loc, coord in (("forward_cable", "front_mass"), ("pedal", "front_mass"),
                           ("aft_cable", "aft_mass"), ("summing", "aft_mass")):
            if coord == "front_mass":             # x1 is the pedal travel the friction refers to
                force = self.friction_at(loc, self.coord(coord), 1.0)
            else:
                force = self.friction_at(loc, self.coord(coord), g2)
            if force:
                self.on(force, coord)

    def friction_at(self, loc, motion, per_pedal):
        """The friction of ``friction.<loc>`` (referred to the pedal) on ``motion``, which moves
        ``per_pedal`` m per m of pedal: its force on ``motion``, or None for NullFriction."""
        params = self.sc.friction.resolved(loc, self.sc.linkage)   # referred to the pedal
        if isinstance(params, NullFriction):
            return None
        name = f"friction_{loc}"
        self.w.add(name, make_friction_block(params, f"friction.{loc}"))
        if per_pedal == 1.0:
            self.w.connect(motion, f"{name}.motion")
            return f"{name}.force"
        self.w.connect(self.scaled(f"{name}_motion", 1.0 / per_pedal, motion), f"{name}.motion")
        return self.lever(f"{name}_force", 1.0 / per_pedal, f"{name}.force")

    def command(self):
        """M2 -> aft gap -> G2 (+ mixer) -> input gap -> PCU command (``pcu`` brings the
        command-point forces back the same way)."""
        sc, w, k = self.sc, self.w, self.k
        yd = not isinstance(sc.yaw_damper, NoYawDamper)
        w.add("command_point", CommandPoint(k.command_per_aft_m, yd or self.prescribed_mixer))
        w.connect(self.gap("aft_play", k.aft_play_m, self.coord("aft_mass")),
                  "command_point.motion")
        if self.prescribed_mixer:          # the two-step replay prescribes the mixer offset
            w.export_input("mixer_offset", 2, "command_point.offset")
        elif yd:
            add_yaw_damper(w, sc.yaw_damper, k.ratio4, "command_point.offset")
        self.command_port = self.gap("input_play", k.input_play_m, "command_point.command")

    def pcu(self):
        w, c, r_h = self.w, self.sc.pcu_centering, self.k.horn_radius_m
        cmd = self.command_port
        self.point_forces = {}
        self.piston = self.scaled("piston", r_h, self.coord("rudder_hinge"))
        w.add("pcu_centering", JointSpring(c.stiffness_N_per_m, c.damping_N_s_per_m))
        w.connect(cmd, "pcu_centering.motion")
        self.point_forces["pcu_centering.force"] = "point"
        w.add("actuator", make_actuator_block(self.sc.actuator, "actuator"))
        w.connect(cmd, "actuator.command")
        w.connect(self.piston, "actuator.piston")
        self.point_forces["actuator.input_reaction"] = "point"
        # the input mechanism's friction: at the command point, downstream of the yaw-damper
        # mixer as in the full model (App. E lumps it into M2's F_f2; there the yaw damper would
        # not push against it: linearized cruise Dutch roll, damper on, zeta 0.45 against the
        # full model's 0.33, which itself gives 0.44 without this friction)
        force = self.friction_at("input_link", cmd, self.k.aft_per_pedal * self.k.command_per_aft_m)
        if force:
            self.point_forces[force] = "point"
        self.on(self.lever("piston_on_rudder", r_h, "actuator.piston_force"), "rudder_hinge")
        if c.rudder_hinge_damping_N_m_s_per_rad > 0:
            w.add("rudder_hinge_damping", JointSpring(0.0, c.rudder_hinge_damping_N_m_s_per_rad))
            w.connect(self.coord("rudder_hinge"), "rudder_hinge_damping.motion")
            self.on("rudder_hinge_damping.force", "rudder_hinge")
        # (the control valve's friction is the actuator's own: actuator.friction)
        _sum_into(w, "command_reaction", _PointIndex(), self.point_forces)
        k = self.k
        f = self.back_through_gap("input_play", k.input_play_m, "command_point.command",
                                  "command_reaction.generalized_force")
        f = self.lever("aft_gear", k.command_per_aft_m, f)                # virtual work: G2
        self.on(self.back_through_gap("aft_play", k.aft_play_m, self.coord("aft_mass"), f),
                "aft_mass")

    def rudder_loads(self):
        if isinstance(self.sc.hinge_moment, NullHingeMoment):
            return
        self.w.add("hinge_moment", HingeMomentBlock(self.hinge))
        self.w.connect(self.coord("rudder_hinge"), "hinge_moment.rudder")
        self.w.export_input("sideslip", 1, "hinge_moment.sideslip")
        self.on("hinge_moment.hinge_moment", "rudder_hinge")

    def inertial_loads(self):
        acc = self.sc.accelerations
        if not isinstance(acc, (AircraftAccelerations, OneGDown)):
            return
        w, k = self.w, self.k
        if not acc.stations_m:
            acc = dc.replace(acc, stations_m=[list(v) for v in self.stations.values()])
        if isinstance(acc, OneGDown):        # the full model has it as the plant's gravity
            w.add("station_acceleration", OneGStations(len(acc.stations_m)))
        else:
            w.add("station_acceleration", StationAcceleration(acc))
            w.export_input("aircraft_output", 7, "station_acceleration.aircraft_output")
            w.export_input("aircraft_input", 3, "station_acceleration.aircraft_input")
        _, _, props = _sdf_bodies(tuple(sorted(self.sc.linkage.inertia_overrides_kg_m2.items())))
        w.add("inertial_loads", LinkageInertialLoads(*props))
        w.connect("station_acceleration.station_acceleration",
                  "inertial_loads.station_acceleration")
        w.connect(self.pedal, "inertial_loads.pedal")
        w.connect(self.coord("rudder_hinge"), "inertial_loads.rudder")
        self.on(self.lever("inertial_pedal", 1.0 / k.pedal_arm_m, "inertial_loads.pedal_torque"),
                "front_mass")
        self.on(self.lever("inertial_piston", k.horn_radius_m, "inertial_loads.piston_force"),
                "rudder_hinge")
        self.on("inertial_loads.rudder_torque", "rudder_hinge")


class _PointIndex:
    """The PCU command point as the one coordinate of a force sum (``GeneralizedForces``)."""
    nv = 1
    v = {"point": 0}


def _sum_into(w: Wiring, name: str, index, forces: dict):
    """A ``GeneralizedForces`` Block ``name`` summing ``forces`` ("block.port" -> coordinate)."""
    ports = {f"f{i}_{bp.replace('.', '_')}": c for i, (bp, c) in enumerate(forces.items())}
    w.add(name, GeneralizedForces(index, ports))
    for bp, port in zip(forces, ports):
        w.connect(bp, f"{name}.{port}")


def two_mass_wiring(sc: Scenario, idx: TwoMassIndex, hinge, stations,
                    prescribed_mixer: bool = False) -> Wiring:
    """The simplified plant of ``sc`` as one Wiring: its dynamics inside, ``linkage_state``
    ([x1, x2, delta, rates]) and the logged signals out. ``hinge``: the hinge-moment parameters
    for the flight case; ``stations``: body name -> station (m) for the inertial loads."""
    p: TwoMassLinkage = sc.plant
    w = Wiring()
    w.add("two_mass_dynamics", TwoMassDynamics(p.front_mass_kg, p.aft_mass_kg,
                                               lumped_rudder_inertia(sc)))
    w.add("coordinates", JointStates(idx))
    w.connect("two_mass_dynamics.linkage_state", "coordinates.linkage_state")
    w.export_output("linkage_state", "two_mass_dynamics.linkage_state")
    tw = _TwoMassWiring(sc, idx, w, hinge, stations, prescribed_mixer)
    for part in (tw.pilot, tw.cables, tw.feel_stops, tw.friction, tw.command, tw.pcu,
                 tw.rudder_loads, tw.inertial_loads):
        part()
    _sum_into(w, "forces", idx, tw.forces)
    w.connect("forces.generalized_force", "two_mass_dynamics.generalized_force")
    export_logged(w)
    return w


def add_two_mass_plant(builder, sc: Scenario, fused: bool, hinge, stations,
                       prescribed_mixer: bool = False):
    """The simplified plant in ``builder``: returns (index, wiring, inputs, outputs, the port of
    its state [x1, x2, delta, x1', x2', delta']). ``prescribed_mixer``: the yaw-damper mixer
    offset is an exported input (the two-step replay), no yaw-damper Block."""
    idx = two_mass_index(sc)
    w = two_mass_wiring(sc, idx, hinge, stations, prescribed_mixer)
    if fused:
        ins, outs, _ = w.build_fused(builder, name="fused_two_mass")
    else:
        ins, outs = w.build_readable(builder)
    return idx, w, ins, outs, outs["linkage_state"]
