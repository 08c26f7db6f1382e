"""The factory: one Scenario in, one Drake Diagram out.

Pedal input -> linkage plant (rods, cables, feel, stops, friction, clearance) -> PCU ->
rudder. The force Blocks are held in one ``Wiring`` and added either readable (one Python
LeafSystem each) or fused (traced once and compiled by numba); ``scenario.simulation.fused``
chooses, and ``simulation.compiled=false`` asks for the readable form too.
"""
import dataclasses as dc

import numpy as np
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (ConstantVectorSource, LogVectorOutput, MatrixGain,
                                        Multiplexer, TrajectorySource)
from pydrake.trajectories import PiecewisePolynomial

from ..engine.blocks import Wiring
from ..systems.aircraft import flight_case, make_aircraft
from .build_simplified import add_two_mass_plant
from .config import FRICTION_JOINTS, Scenario, stiction_damping_from_ratio
from .logged import LOGGED, YAW_DAMPER_LOGGED, add_yaw_damper, export_logged
from .linkage import (JointIndex, LinkageGeometry, add_linkage_plant, apply_inertia_overrides,
                      joint_inertias, shared_linkage_plant)
from ..units import DEG, G0
from ..systems.cable import CableRuns
from ..systems.feel import FeelUnit
from ..systems.accelerations import AircraftAccelerations, OneGDown, StationAcceleration
from ..systems.friction import NullFriction, make_friction_block
from ..systems.inertial_loads import LinkageInertialLoads
from ..systems.hinge_moment import HingeMomentBlock, LinearHingeMoment, NullHingeMoment
from ..systems.turbulence import add_turbulence
from ..systems.yaw_damper import NoYawDamper
from ..systems.pilot import PilotInput
from ..systems.aileron import AileronInput, NoAileron
from ..systems.linkage_dynamics import LinkageDynamics
from ..systems.plant_io import GeneralizedForces, JointStates
from ..systems.rod import JointSpring, Lever, PushPullRod, Scale
from ..systems.pcu import make_actuator_block
from ..systems.stops import EndStop
from ..systems.two_mass import TwoMassLinkage

# Body-axes stations (x fwd, y right, z down; m from the aircraft c.g.) of the bodies that feel
# the aircraft's accelerations (assumed for a ~20 m business jet: pedals in the cockpit, the PCUs
# and rudder at the top of the fin).
BODY_STATIONS_M = {"pedal": (7.5, -0.4, 0.6), "pcu_piston": (-10.0, 0.0, -3.4),
                   "rudder": (-10.6, 0.0, -3.6)}


@dc.dataclass
class Model:
    diagram: object
    plant: object
    joint_index: JointIndex
    geometry: LinkageGeometry
    loggers: dict            # signal name -> VectorLogSink
    scenario: Scenario
    wiring: Wiring
    state_port: object = None    # output port of the linkage state [q; v] (the plant's, or the
                                 # fused LinkageDynamics')
    plant_in_diagram: bool = True   # False: the plant's equations run inside the fused system

    def linkage_state(self, root_context) -> np.ndarray:
        """[q; v] of the linkage in a context of the diagram."""
        sys_ = self.state_port.get_system()
        return self.state_port.Eval(sys_.GetMyContextFromRoot(root_context)).copy()


class _LinkageWiring:
    """Adds the linkage's force elements to a Wiring, subsystem by subsystem, and collects the
    generalized-force contributions ("block.port" -> joint) for ``close``."""

    def __init__(self, sc: Scenario, ji: JointIndex, w: Wiring, prescribed_mixer: bool = False):
        self.sc, self.ji, self.w, self.g = sc, ji, w, sc.linkage
        self.gains = self.g.gains_per_pedal_m()
        self.forces = {}
        self.prescribed_mixer = prescribed_mixer   # the mixer offset comes from outside (replay)

    @staticmethod
    def joint(name):
        return f"joint_states.{name}"

    def on(self, blockport, jname):
        self.forces[blockport] = jname

    def pilot(self):
        self.w.add("pilot", PilotInput(self.sc.pilot, self.g.pedal_arm_m))
        self.w.connect(self.joint("pedal_pivot"), "pilot.pedal")
        self.on("pilot.pedal_torque", "pedal_pivot")

    def rods(self):
        g, r = self.g, self.sc.rods
        rods = [("front_rod", g.pedal_rod_arm_m, g.forward_rod_radius_m, r.front,
                 "pedal_pivot", "forward_quadrant_pivot", False),
                ("summing_rod", g.aft_rod_radius_m, g.summing_lever_m, r.summing,
                 "aft_quadrant_pivot", "torque_tube_pivot", False),
                ("input_rod", g.ratio2_m_per_rad, g.input_link_arm_m, r.input,
                 "torque_tube_pivot", "pcu_input_link_pivot", True),
                ("pcu_attachment", 1.0, g.horn_radius_m, r.pcu_attachment,
                 "pcu_piston_slide", "rudder_hinge", False)]
        for name, arm_a, arm_b, conn, ja, jb, offset in rods:
            self.w.add(name, PushPullRod(arm_a, arm_b, conn, with_offset=offset))
            self.w.connect(self.joint(ja), f"{name}.end_a")
            self.w.connect(self.joint(jb), f"{name}.end_b")
            self.on(f"{name}.force_a", ja)
            self.on(f"{name}.force_b", jb)

    def yaw_damper(self):
        w = self.w
        if isinstance(self.sc.yaw_damper, NoYawDamper) or self.prescribed_mixer:
            w.export_input("mixer_offset", 2, "input_rod.offset")
            return
        add_yaw_damper(w, self.sc.yaw_damper, self.g.ratio4, "input_rod.offset")

    def hinge_moment(self):
        if isinstance(self.sc.hinge_moment, NullHingeMoment):
            return
        self.w.add("hinge_moment", HingeMomentBlock(_hinge_for_case(self.sc)))
        self.w.connect(self.joint("rudder_hinge"), "hinge_moment.rudder")
        self.w.export_input("sideslip", 1, "hinge_moment.sideslip")
        self.on("hinge_moment.hinge_moment", "rudder_hinge")

    def cables_feel_stops(self):
        sc, g, w = self.sc, self.g, self.w
        w.add("cables", CableRuns(sc.cables, g.forward_groove_radius_m, g.aft_groove_radius_m))
        w.connect(self.joint("forward_quadrant_pivot"), "cables.forward_quadrant")
        w.connect(self.joint("aft_quadrant_pivot"), "cables.aft_quadrant")
        self.on("cables.forward_quadrant_torque", "forward_quadrant_pivot")
        self.on("cables.aft_quadrant_torque", "aft_quadrant_pivot")
        feel = sc.feel
        for name, jname, share in (("primary_feel", "forward_quadrant_pivot", feel.primary_share),
                                   ("secondary_feel", "torque_tube_pivot",
                                    1.0 - feel.primary_share)):
            w.add(name, FeelUnit(feel, share, self.gains[jname]))
            w.connect(self.joint(jname), f"{name}.motion")
            self.on(f"{name}.force", jname)
        for name, jname, travel in (("pedal_stops", "pedal_pivot", sc.stops.pedal_travel_m),
                                    ("torque_tube_stops", "torque_tube_pivot",
                                     sc.stops.torque_tube_travel_m)):
            w.add(name, EndStop(sc.stops, travel, self.gains[jname]))
            w.connect(self.joint(jname), f"{name}.motion")
            self.on(f"{name}.force", jname)

    def pcu(self):
        w, r_i, c = self.w, self.g.input_link_arm_m, self.sc.pcu_centering
        w.add("pcu_centering", JointSpring(c.stiffness_N_per_m * r_i ** 2,
                                           c.damping_N_s_per_m * r_i ** 2))
        w.connect(self.joint("pcu_input_link_pivot"), "pcu_centering.motion")
        self.on("pcu_centering.force", "pcu_input_link_pivot")
        if c.rudder_hinge_damping_N_m_s_per_rad > 0:
            w.add("rudder_hinge_damping", JointSpring(0.0, c.rudder_hinge_damping_N_m_s_per_rad))
            w.connect(self.joint("rudder_hinge"), "rudder_hinge_damping.motion")
            self.on("rudder_hinge_damping.force", "rudder_hinge")
        w.add("pcu_command", Scale(r_i))
        w.connect(self.joint("pcu_input_link_pivot"), "pcu_command.motion")
        w.add("actuator", make_actuator_block(self.sc.actuator, "actuator"))
        w.connect("pcu_command.scaled", "actuator.command")
        w.connect(self.joint("pcu_piston_slide"), "actuator.piston")
        self.on("actuator.piston_force", "pcu_piston_slide")
        w.add("input_reaction", Lever(r_i))   # reaction at the command point -> input-link torque
        w.connect("actuator.input_reaction", "input_reaction.force")
        self.on("input_reaction.torque", "pcu_input_link_pivot")

    def friction(self):
        w, fr = self.w, self.sc.friction
        for loc, jname in FRICTION_JOINTS.items():
            params = fr.pedal_referred(loc, self.g)
            if isinstance(params, NullFriction):
                continue      # the null variant adds nothing; leaving it out keeps the loop cheap
            name = f"friction_{loc}"
            gj = self.gains[jname]
            params = stiction_damping_from_ratio(                 # the joint's body at the pedal
                params, lambda: joint_inertias(self.g)[jname] * gj ** 2, f"friction.{loc}")
            w.add(f"{name}_motion", Scale(1.0 / gj))
            w.connect(self.joint(jname), f"{name}_motion.motion")
            w.add(name, make_friction_block(params, f"friction.{loc}"))
            w.connect(f"{name}_motion.scaled", f"{name}.motion")
            w.add(f"{name}_torque", Lever(1.0 / gj))
            w.connect(f"{name}.force", f"{name}_torque.force")
            self.on(f"{name}_torque.torque", jname)

    def inertial_loads(self):
        if not isinstance(self.sc.accelerations, AircraftAccelerations):
            return
        w, acc = self.w, self.sc.accelerations
        if not acc.stations_m:
            acc = dc.replace(acc, stations_m=[list(v) for v in BODY_STATIONS_M.values()])
        w.add("station_acceleration", StationAcceleration(acc))
        w.export_input("aircraft_output", 7, "station_acceleration.aircraft_output")
        w.export_input("aircraft_input", 3, "station_acceleration.aircraft_input")
        w.add("inertial_loads", LinkageInertialLoads(*self.ji.mass_properties))
        w.connect("station_acceleration.station_acceleration",
                  "inertial_loads.station_acceleration")
        w.connect(self.joint("pedal_pivot"), "inertial_loads.pedal")
        w.connect(self.joint("rudder_hinge"), "inertial_loads.rudder")
        self.on("inertial_loads.pedal_torque", "pedal_pivot")
        self.on("inertial_loads.piston_force", "pcu_piston_slide")
        self.on("inertial_loads.rudder_torque", "rudder_hinge")

    def close(self, dynamics):
        """Sum the contributions into the generalized force: out of the Wiring, or into the
        plant's own equations when ``dynamics`` is in it."""
        w = self.w
        contributions = {f"f{i}_{bp.replace('.', '_')}": jname
                         for i, (bp, jname) in enumerate(self.forces.items())}
        w.add("generalized_forces", GeneralizedForces(self.ji, contributions))
        for bp, port in zip(self.forces, contributions):
            w.connect(bp, f"generalized_forces.{port}")
        if dynamics is None:
            w.export_output("generalized_force", "generalized_forces.generalized_force")
        else:
            w.connect("generalized_forces.generalized_force", "linkage_dynamics.generalized_force")


def linkage_wiring(sc: Scenario, ji: JointIndex, dynamics: LinkageDynamics = None,
                   prescribed_mixer: bool = False) -> Wiring:
    """All force elements of the linkage as one Wiring: plant state in (exported input
    ``linkage_state``), generalized force out. With ``dynamics`` (the plant's own equations as a
    Block) the loop is closed inside: ``linkage_state`` becomes an exported output.
    ``prescribed_mixer``: no yaw-damper Block; the mixer offset is an exported input (the
    two-step replay prescribes the recorded yaw-damper actuator motion there)."""
    w = Wiring()
    w.add("joint_states", JointStates(ji))
    if dynamics is None:
        w.export_input("linkage_state", ji.nq + ji.nv, "joint_states.linkage_state")
    else:
        w.add("linkage_dynamics", dynamics)
        w.connect("linkage_dynamics.linkage_state", "joint_states.linkage_state")
        w.export_output("linkage_state", "linkage_dynamics.linkage_state")
    lw = _LinkageWiring(sc, ji, w, prescribed_mixer)
    # the order fixes the order of the fused states; keep it
    for part in (lw.pilot, lw.rods, lw.yaw_damper, lw.hinge_moment, lw.cables_feel_stops,
                 lw.pcu, lw.friction, lw.inertial_loads):
        part()
    lw.close(dynamics)
    export_logged(w)
    return w


def _hinge_for_case(sc: Scenario):
    """A linear hinge moment with no dynamic pressure of its own takes the scenario's flight
    case."""
    hm = sc.hinge_moment
    if (isinstance(hm, LinearHingeMoment) and not hm.flight_case and hm.dynamic_pressure_Pa == 0
            and sc.flight_case != "ground"):
        hm = dc.replace(hm, flight_case=sc.flight_case)
    return hm


def _selector(n, *rows):
    s = np.zeros((len(rows), n))
    for i, j in enumerate(rows):
        s[i, j] = 1.0
    return MatrixGain(s)


def add_aileron(builder, sc: Scenario, loggers: dict):
    """The aileron input (rad, ``sc.aileron``): neutral (``NoAileron``, a constant 0), or the
    profile's Block (``AileronInput``), its deflection logged in deg into ``loggers`` as
    ``aileron_deg`` (the vocabulary's channel). Returns the output port."""
    if isinstance(sc.aileron, NoAileron):
        return builder.AddNamedSystem("aileron_neutral",
                                      ConstantVectorSource(np.zeros(1))).get_output_port()
    aileron = builder.AddNamedSystem("aileron", AileronInput(sc.aileron)).get_output_port()
    deg = builder.AddNamedSystem("aileron_in_deg", MatrixGain(np.array([[1.0 / DEG]])))
    builder.Connect(aileron, deg.get_input_port())
    loggers["aileron_deg"] = LogVectorOutput(deg.get_output_port(), builder,
                                             sc.simulation.log_period_s)
    return aileron


def add_aircraft(builder, sc: Scenario, state_port, ji, ins, loggers: dict):
    """The lateral aircraft in the loop: aileron from ``sc.aileron`` (``add_aileron``, its
    logger into ``loggers``), rudder from the plant state, gust from the turbulence, sideslip
    to the hinge moment, yaw rate to the yaw damper. Returns the aircraft system and the
    multiplexer of its input [aileron, rudder, gust]."""
    case = flight_case(sc.flight_case)
    aircraft = builder.AddNamedSystem("aircraft", make_aircraft(
        sc.flight_case, derivative_factors=sc.aircraft_derivative_factors))
    nx = ji.nq + ji.nv
    rudder = builder.AddNamedSystem("rudder_to_aircraft", _selector(nx, ji.q["rudder_hinge"]))
    builder.Connect(state_port, rudder.get_input_port())
    u = builder.AddNamedSystem("aircraft_inputs", Multiplexer([1, 1, 1]))
    builder.Connect(add_aileron(builder, sc, loggers), u.get_input_port(0))
    builder.Connect(rudder.get_output_port(), u.get_input_port(1))
    gust = add_turbulence(builder, sc.turbulence, case.condition.true_airspeed_m_per_s,
                          duration_s=sc.simulation.duration_s)
    builder.Connect(gust, u.get_input_port(2))
    builder.Connect(u.get_output_port(), aircraft.get_input_port())
    if "aircraft_input" in ins:
        builder.Connect(u.get_output_port(), ins["aircraft_input"])
    if "aircraft_output" in ins:
        builder.Connect(aircraft.get_output_port(), ins["aircraft_output"])
    for name, row in (("sideslip", 0), ("yaw_rate", 4)):
        if name in ins:
            sel = builder.AddNamedSystem(f"aircraft_{name}", _selector(7, row))
            builder.Connect(aircraft.get_output_port(), sel.get_input_port())
            builder.Connect(sel.get_output_port(), ins[name])
    return aircraft, u


@dc.dataclass
class Recording:
    """What step 1 of the thesis' two-step replay (sec. 5.2.2) hands to step 2: the aircraft's
    motion and the yaw-damper actuator command, sampled at step 1's integrator steps (SI).
    Step 2 (``build(sc, replay=...)``) drives the linkage alone with them: the aircraft output
    and input feed the station accelerations (Eqn. 22) and the hinge moment's sideslip input,
    the yaw-damper actuator motion (times ratio4) is prescribed at the mixer. The pedal is the
    scenario's own (displacement) profile, the same in both steps."""
    t: np.ndarray                  # s, strictly increasing
    aircraft_output: np.ndarray    # (n, 7): [beta, phi, p, psi, r, ay_cg, ay_sensor]
    aircraft_input: np.ndarray     # (n, 3): [aileron, rudder, side gust] (rad, rad, m/s)
    yd_cmd_m: np.ndarray = None    # (n,): yaw-damper actuator displacement (m); None: no damper
    yd_cmd_rate_mps: np.ndarray = None   # (n,): its rate (m/s)

    def trajectory(self, values):
        """C1 shape-preserving cubic through the samples (no overshoot between steps)."""
        y = np.atleast_2d(np.asarray(values, dtype=float).T)
        return PiecewisePolynomial.CubicShapePreserving(self.t, y, False)


def add_replay(builder, sc: Scenario, rec: Recording, ins, prescribe_yaw_damper=True):
    """Step 2 of the replay: the recorded aircraft motion and yaw-damper command as sources into
    the linkage's exported inputs. Returns the aircraft-output source (for logging)."""
    src = {}
    for name, values in (("aircraft_output", rec.aircraft_output),
                         ("aircraft_input", rec.aircraft_input),
                         ("sideslip", rec.aircraft_output[:, :1])):
        src[name] = builder.AddNamedSystem(f"recorded_{name}",
                                           TrajectorySource(rec.trajectory(values)))
        if name in ins:
            builder.Connect(src[name].get_output_port(), ins[name])
    if "mixer_offset" in ins:
        if prescribe_yaw_damper and rec.yd_cmd_m is not None:
            r4 = sc.linkage.ratio4
            yd = PiecewisePolynomial.CubicHermite(
                rec.t, r4 * np.atleast_2d(rec.yd_cmd_m), r4 * np.atleast_2d(rec.yd_cmd_rate_mps))
            offset = builder.AddNamedSystem("recorded_yaw_damper", TrajectorySource(yd, 1))
        else:
            offset = builder.AddNamedSystem("no_yaw_damper", ConstantVectorSource(np.zeros(2)))
        builder.Connect(offset.get_output_port(), ins["mixer_offset"])
    return src["aircraft_output"], src["aircraft_input"]


def build(sc: Scenario, fused: bool = None, meshcat=None, replay: Recording = None,
          prescribe_yaw_damper: bool = True) -> Model:
    """The diagram of ``sc``. ``fused`` (default ``sc.simulation.fused``): the Blocks and the
    plant's own equations (``LinkageDynamics``) as one fused system, the MultibodyPlant the
    source of those equations rather than a system in the diagram; else (and with ``meshcat``,
    which needs the plant's poses) the readable form, the MultibodyPlant in the diagram.
    ``replay``: step 2 of the two-step replay: no aircraft, turbulence or yaw damper in the
    diagram; the linkage is driven by the recorded signals (``Recording``; the yaw-damper motion
    only with ``prescribe_yaw_damper``). ``sc.simulation.compiled=false`` (Drake's own
    evaluation of the Blocks) is the readable form whatever ``fused`` says."""
    fused = (sc.simulation.fused if fused is None else fused) and sc.simulation.compiled
    builder = DiagramBuilder()
    gravity = (0.0, 0.0, -G0) if isinstance(sc.accelerations, OneGDown) else (0.0, 0.0, 0.0)
    fuse_plant = fused and meshcat is None
    prescribed = replay is not None
    if isinstance(sc.plant, TwoMassLinkage):     # thesis App. E's simplified plant
        plant = scene_graph = None
        ji, w, ins, outs, state_port = add_two_mass_plant(builder, sc, fused, _hinge_for_case(sc),
                                                          BODY_STATIONS_M, prescribed)
    elif fuse_plant:
        plant, scene_graph = shared_linkage_plant(gravity), None
        plant_context = plant.CreateDefaultContext()
        apply_inertia_overrides(plant, plant_context, sc.linkage)
        ji = JointIndex(plant)
        w = linkage_wiring(sc, ji, LinkageDynamics(plant, plant_context, ji,
                                                   sc.simulation.state_scales), prescribed)
        ins, outs, _ = w.build_fused(builder)
        state_port = outs["linkage_state"]
    else:
        plant, scene_graph, _ = add_linkage_plant(builder, sc.linkage, gravity)
        ji = JointIndex(plant)
        w = linkage_wiring(sc, ji, prescribed_mixer=prescribed)
        ins, outs = w.build_readable(builder)
        state_port = plant.get_state_output_port()
        builder.Connect(state_port, ins["linkage_state"])
        builder.Connect(outs["generalized_force"], plant.get_applied_generalized_force_input_port())
    if "mixer_offset" in ins and not prescribed:
        zero2 = builder.AddNamedSystem("no_yaw_damper", ConstantVectorSource(np.zeros(2)))
        builder.Connect(zero2.get_output_port(), ins["mixer_offset"])
    period = sc.simulation.log_period_s
    loggers = {"linkage_state": LogVectorOutput(state_port, builder, period)}
    if prescribed:
        out_src, in_src = add_replay(builder, sc, replay, ins, prescribe_yaw_damper)
        loggers["aircraft"] = LogVectorOutput(out_src.get_output_port(), builder, period)
        loggers["aircraft_input"] = LogVectorOutput(in_src.get_output_port(), builder, period)
        if not isinstance(sc.aileron, NoAileron):     # the recorded aileron, as step 1 logs it
            deg = builder.AddNamedSystem("aileron_in_deg", MatrixGain(np.array([[1.0 / DEG,
                                                                                 0.0, 0.0]])))
            builder.Connect(in_src.get_output_port(), deg.get_input_port())
            loggers["aileron_deg"] = LogVectorOutput(deg.get_output_port(), builder, period)
    elif sc.flight_case != "ground":
        aircraft, u = add_aircraft(builder, sc, state_port, ji, ins, loggers)
        loggers["aircraft"] = LogVectorOutput(aircraft.get_output_port(), builder, period)
        loggers["aircraft_input"] = LogVectorOutput(u.get_output_port(), builder, period)
    elif "sideslip" in ins:
        zero1 = builder.AddNamedSystem("no_sideslip", ConstantVectorSource(np.zeros(1)))
        builder.Connect(zero1.get_output_port(), ins["sideslip"])
    for name in list(LOGGED) + [n for n in YAW_DAMPER_LOGGED if n in outs]:
        loggers[name] = LogVectorOutput(outs[name], builder, period)
    for name, lg in loggers.items():
        lg.set_name(f"log:{name}")
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                       MeshcatVisualizerParams(publish_period=1 / 60))
    diagram = builder.Build()
    diagram.set_name("yaw_drake")
    return Model(diagram, plant, ji, sc.linkage, loggers, sc, w, state_port,
                 plant_in_diagram=plant is not None and not fuse_plant)
