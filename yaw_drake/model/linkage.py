"""The rudder linkage as a continuous-time MultibodyPlant loaded from ``sdf/linkage.sdf``.

Generalized coordinates (one joint per body, thesis sec. 3.2 path):

| joint                  | coordinate                     | unit |
| ---------------------- | ------------------------------ | ---- |
| pedal_pivot            | pedal arm angle                | rad  |
| forward_quadrant_pivot | forward quadrant angle theta1  | rad  |
| aft_quadrant_pivot     | aft quadrant angle theta2      | rad  |
| torque_tube_pivot      | summing mechanism/torque tube  | rad  |
| pcu_input_link_pivot   | PCU input link angle           | rad  |
| pcu_piston_slide       | PCU piston displacement x_a    | m    |
| rudder_hinge           | rudder angle delta_r           | rad  |

``LinkageGeometry`` holds the lever arms that the force elements need (the
kinematics of the push-pull rods, cable grooves and rudder horn).
"""

import dataclasses as dc
import typing
import os
from importlib import resources
from pathlib import Path

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

from ..errors import InputError, require_positive
from ..units import DEG, INCH

JOINTS = ("pedal_pivot", "forward_quadrant_pivot", "aft_quadrant_pivot", "torque_tube_pivot",
          "pcu_input_link_pivot", "pcu_piston_slide", "rudder_hinge")
BODIES = ("pedal", "forward_quadrant", "aft_quadrant", "torque_tube", "pcu_input_link",
          "pcu_piston", "rudder")
# the repository's top-level sdf/, shipped as the subpackage yaw_drake.sdf (pyproject.toml);
# $YAW_DRAKE_SDF_DIR replaces it (a test points it at an empty folder)
SDF_DIR = Path(os.environ.get("YAW_DRAKE_SDF_DIR") or resources.files("yaw_drake.sdf"))


@dc.dataclass
class LinkageGeometry:
    """Lever arms of the linkage (SI). Sources: thesis App. E Table E.1 unless noted."""
    pedal_arm_m: float = 16 * INCH              # pedal displacement measured at 16 in (Table 4.4)
    ratio1_rad_per_m: float = 4.122047          # forward quadrant angle per pedal displacement
                                                # (Table E.1)
    forward_groove_radius_m: float = 0.1524     # R1, forward quadrant cable groove (Table E.1)
    forward_rod_radius_m: float = 0.1397        # R2, forward quadrant rod attachment (Table E.1)
    aft_groove_radius_m: float = 0.161544       # R4, aft quadrant cable groove (Table E.1)
    aft_rod_radius_m: float = 0.1016            # R3, aft quadrant rod attachment (Table E.1)
    summing_lever_m: float = 0.069792           # assumed: summing-mechanism lever to the
                                                # aft-quadrant rod. Not in the thesis;
                                                # App. E's ratios alone give 4.33 deg/in, so this
                                                # lever is set to the 6.3 deg/in of the kinematic
                                                # test (sec. 4.4.4)
    ratio2_m_per_rad: float = 0.079813          # PCU command per torque-tube rotation (Table E.1)
    ratio4: float = 0.532855                    # PCU command per yaw-damper actuator displacement,
                                                # m/m (Table E.1)
    input_link_arm_m: float = 0.05              # assumed: PCU input-link arm at the command rod
    horn_radius_m: float = 1.0 / (13.94451 * DEG / INCH)  # from ratio3 = 13.94451 deg of rudder per
                                                          # in of piston
    inertia_overrides_kg_m2: typing.Dict[str, float] = dc.field(default_factory=dict)
    # body name -> rotational inertia about its joint (kg m^2; the piston: mass in kg),
    # replacing the SDF value

    def check(self, path):
        require_positive(self, path, *[f.name for f in dc.fields(self)
                                       if f.type in ("float", float)])
        for body, value in self.inertia_overrides_kg_m2.items():
            if body not in BODIES:
                raise InputError(f"{path}.inertia_overrides_kg_m2.{body}",
                                 f"unknown body; known: {', '.join(BODIES)}")
            if not (isinstance(value, (int, float)) and value > 0):
                raise InputError(f"{path}.inertia_overrides_kg_m2.{body}",
                                 f"must be a positive number, got {value!r}")

    # --- derived kinematics (rigid-linkage values) ---------------------
    @property
    def pedal_rod_arm_m(self) -> float:
        """Pedal-arm radius of the pedal/forward-quadrant rod so that theta1 = ratio1 * x_pedal."""
        return self.forward_rod_radius_m * self.ratio1_rad_per_m * self.pedal_arm_m

    def gains_per_pedal_m(self) -> dict:
        """Each coordinate per metre of pedal displacement for a rigid linkage."""
        th1 = self.ratio1_rad_per_m
        th2 = th1 * self.forward_groove_radius_m / self.aft_groove_radius_m
        tt = th2 * self.aft_rod_radius_m / self.summing_lever_m
        xc = tt * self.ratio2_m_per_rad
        return {"pedal_pivot": 1.0 / self.pedal_arm_m, "forward_quadrant_pivot": th1,
                "aft_quadrant_pivot": th2, "torque_tube_pivot": tt,
                "pcu_input_link_pivot": xc / self.input_link_arm_m, "pcu_piston_slide": xc,
                "rudder_hinge": xc / self.horn_radius_m}

    def friction_surface_radius_m(self, joint: str) -> float:
        """Radius (m) of a joint's friction surface for joint-local friction (``FrictionConfig``
        ``referred_to: joint``). Assumed: the arm at which the joint meets its neighbour, the
        pedal at its 16 in arm, a quadrant at its cable groove (cable speed), the summing
        mechanism at its rod lever, the PCU input link at its command-rod arm. (ADAMS measures
        a revolute joint's slip at its pin radius; pins of ~5 mm would put the surfaces 10-50x
        closer to the axes and every joint of the rest in stiction.)"""
        return {"pedal_pivot": self.pedal_arm_m,
                "forward_quadrant_pivot": self.forward_groove_radius_m,
                "aft_quadrant_pivot": self.aft_groove_radius_m,
                "torque_tube_pivot": self.summing_lever_m,
                "pcu_input_link_pivot": self.input_link_arm_m}[joint]

    def rudder_per_pedal_deg_per_in(self) -> float:
        return self.gains_per_pedal_m()["rudder_hinge"] / DEG * INCH


def sdf_file() -> Path:
    path = SDF_DIR / "linkage.sdf"
    if not path.is_file():
        raise InputError(str(path), "SDF file of the linkage not found")
    return path


def add_linkage_plant(builder, geometry: LinkageGeometry, gravity_m_s2=(0.0, 0.0, 0.0)):
    """Add the continuous-time linkage plant (+ SceneGraph for visualization).

    Returns (plant, scene_graph, model_instance).
    """
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    model = _load_linkage(plant, gravity_m_s2)
    return plant, scene_graph, model


def make_linkage_plant(gravity_m_s2=(0.0, 0.0, 0.0)) -> MultibodyPlant:
    """The same continuous-time plant on its own (not in a diagram), finalized."""
    plant = MultibodyPlant(time_step=0.0)
    _load_linkage(plant, gravity_m_s2)
    return plant


_SHARED_PLANTS: dict = {}


def shared_linkage_plant(gravity_m_s2=(0.0, 0.0, 0.0)) -> MultibodyPlant:
    """``make_linkage_plant`` parsed once per process and gravity: for callers that only read
    the finalized plant through their own contexts (the fused form's equations; a study's runs
    would otherwise parse the SDF again for every run). Never modify it."""
    key = tuple(float(g) for g in gravity_m_s2)
    if key not in _SHARED_PLANTS:
        _SHARED_PLANTS[key] = make_linkage_plant(key)
    return _SHARED_PLANTS[key]


def _load_linkage(plant, gravity_m_s2):
    parser = Parser(plant)
    pkg = SDF_DIR / "package.xml"
    if not pkg.is_file():
        raise InputError(str(pkg), "package.xml for package://yaw_drake not found")
    parser.package_map().Add("yaw_drake", str(SDF_DIR))
    path = sdf_file()
    try:
        (model,) = parser.AddModels(str(path))
    except RuntimeError as e:  # malformed SDF
        raise InputError(str(path), str(e).splitlines()[0]) from None
    plant.mutable_gravity_field().set_gravity_vector(np.asarray(gravity_m_s2, dtype=float))
    plant.Finalize()
    return model


def apply_inertia_overrides(plant: MultibodyPlant, plant_context, geometry: LinkageGeometry):
    """Replace SDF inertias by ``geometry.inertia_overrides_kg_m2`` in a plant context.

    The SDF bodies have isotropic central inertias; an override keeps mass and
    c.g. and sets the inertia about the joint axis (the piston: its mass).
    """
    for name, value in geometry.inertia_overrides_kg_m2.items():
        body = plant.GetBodyByName(name)
        old = body.default_spatial_inertia() if hasattr(body, "default_spatial_inertia") \
            else body.CalcSpatialInertiaInBodyFrame(plant.CreateDefaultContext())
        mass, com = old.get_mass(), old.get_com()
        if name == "pcu_piston":
            mass, i_c = float(value), 0.01   # a sliding body: only its mass matters
        else:
            joint = plant.GetJointByName(JOINTS[BODIES.index(name)])
            axis = np.asarray(joint.revolute_axis())
            d2 = com @ com - (axis @ com) ** 2
            i_c = float(value) - mass * d2
            if i_c <= 0:
                raise InputError(f"linkage.inertia_overrides_kg_m2.{name}",
                                 f"{value} kg m^2 is below the c.g. offset term {mass * d2:.3g}")
        new = SpatialInertia.MakeFromCentralInertia(mass, com, RotationalInertia(i_c, i_c, i_c))
        body.SetSpatialInertiaInBodyFrame(plant_context, new)


def joint_inertias(geometry: LinkageGeometry) -> dict:
    """Each joint's inertia about its own axis (kg m^2; the piston slide: kg), SDF values with
    ``geometry.inertia_overrides_kg_m2``: the diagonal of the plant's mass matrix (every body
    sits on its own joint to the world, so the matrix is diagonal)."""
    plant = shared_linkage_plant()
    ctx = plant.CreateDefaultContext()
    apply_inertia_overrides(plant, ctx, geometry)
    M = plant.CalcMassMatrix(ctx)
    return {j: float(M[i, i]) for j, i in
            ((j, plant.GetJointByName(j).velocity_start()) for j in JOINTS)}


class JointIndex:
    """Where each joint's position and velocity sit in the plant state vector."""

    def __init__(self, plant: MultibodyPlant):
        self.nq = plant.num_positions()
        self.nv = plant.num_velocities()
        self.q = {}
        self.v = {}
        for name in JOINTS:
            j = plant.GetJointByName(name)
            self.q[name] = j.position_start()
            self.v[name] = j.velocity_start()
        ctx = plant.CreateDefaultContext()
        masses, coms = {}, {}
        for b in BODIES:
            M = plant.GetBodyByName(b).CalcSpatialInertiaInBodyFrame(ctx)
            masses[b], coms[b] = M.get_mass(), M.get_com()
        self.mass_properties = (masses, coms)   # SDF masses (kg) and c.g. offsets (m, body frame)

    def selector(self, joint: str) -> np.ndarray:
        """2 x (nq+nv) matrix picking [q, v] of a joint from the plant state."""
        s = np.zeros((2, self.nq + self.nv))
        s[0, self.q[joint]] = 1.0
        s[1, self.nq + self.v[joint]] = 1.0
        return s

    def joint_state(self, x, joint):
        return np.array([x[self.q[joint]], x[self.nq + self.v[joint]]])
