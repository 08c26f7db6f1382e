"""Scenarios: every parameter and every switchable effect of a run, loaded from YAML.

A scenario file maps scenario names to partial ``Scenario`` mappings; what a scenario does not
say keeps the defaults below. Effects are YAML-tagged variants with a null variant
(``front: !RodEndClearance {clearance_m: 8e-4}``). Files are checked key by key before Drake's
``yaml_load_typed`` loads them, so a typo names the file, the path of the key and the closest
valid name; then each parameters dataclass checks its values (``check(path)``).
"""

import dataclasses as dc
import functools
import difflib
import logging
import typing
import warnings
from importlib import resources
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import SimulatorConfig

from ..errors import InputError, require, require_positive
from ..systems.aircraft import flight_case, known_cases, with_derivative_factors
from .linkage import JOINTS, LinkageGeometry, joint_inertias
from ..systems.cable import CableParams
from ..systems.clearance import Connection, RigidConnection
from ..systems.feel import FeelParams
from ..systems.accelerations import Accelerations, AircraftAccelerations, NoGravity
from ..systems.friction import Friction, LuGreFriction, NullFriction, critical_stiction_damping
from ..systems.linkage_dynamics import StateScales
from ..engine.stepping import JacobianRefresh
from ..engine.cvode import BACKENDS, CvodeConfig
from ..systems.hinge_moment import HingeMoment, NullHingeMoment
from ..systems.turbulence import NoTurbulence, Turbulence, VonKarmanLateral
from ..systems.yaw_damper import NoYawDamper, YawDamper, YawDamperParams
from ..systems.pilot import PedalPositionProfile, PilotProfile
from ..systems.aileron import Aileron, AileronProfile, NoAileron
from ..systems.pcu import Actuator
from ..systems.servo import IdealServo
from ..systems.stops import StopParams
from ..systems.two_mass import FullLinkage, Plant

log = logging.getLogger(__name__)

DATA_DIR = Path(resources.files("yaw_drake") / "data")   # package data (pyproject.toml)
SCENARIOS_FILE = DATA_DIR / "scenarios.yaml"


@dc.dataclass
class RodsConfig:
    """The push-pull connections, at the clearance locations of thesis Fig. 4.24."""
    front: Connection = dc.field(default_factory=RigidConnection)    # pedal / forward quadrant rod
    summing: Connection = dc.field(default_factory=RigidConnection)  # aft quadrant / summing
                                                                     # (lumped)
    input: Connection = dc.field(default_factory=RigidConnection)    # torque tube / PCU input link
    pcu_attachment: Connection = dc.field(default_factory=lambda: RigidConnection(
        stiffness_N_per_m=5.0e7, damping_N_s_per_m=2.0e4))
    # assumed: piston rod to rudder horn through the PCU support structure, three PCUs in parallel;
    # `pcu_support_compliance` softens it

    def check(self, path):
        for f in dc.fields(self):
            getattr(self, f.name).check(f"{path}.{f.name}")


FRICTION_JOINTS = {"forward_cable": "forward_quadrant_pivot", "aft_cable": "aft_quadrant_pivot",
                   "pedal": "pedal_pivot", "summing": "torque_tube_pivot",
                   "input_link": "pcu_input_link_pivot"}   # friction location -> its joint


def stiction_damping_from_ratio(p: Friction, referred_inertia, path: str) -> Friction:
    """``p`` with, when its ``stiction_damping_ratio`` > 0, its stiction damping that fraction of
    critical for the body it acts on (``referred_inertia()``: kg, that body's inertia referred
    to the friction's motion; called only then), after ``p.check(path)``; else ``p`` itself.
    The one step both plants take (``FrictionConfig.resolved`` for the simplified plant, the
    full linkage's wiring in ``build``). Each refers the inertia its own way, I g g and I g**2:
    equal but for rounding, which is kept (one form for both moved the simplified plant's
    ch5_kick by up to 8.6e-5 deg of rudder, 16,578 -> 16,451 steps)."""
    if getattr(p, "stiction_damping_ratio", 0.0) <= 0:
        return p
    p.check(path)
    return dc.replace(p, stiction_damping=p.stiction_damping_ratio *
                      critical_stiction_damping(p, referred_inertia()))


@dc.dataclass
class FrictionConfig:
    """Friction at the locations of thesis Fig. 4.11, each referred to the pedal: forces in N at
    the pedal, displacements in m of pedal travel, velocities in m/s of pedal travel (the
    block sees the joint's motion divided by its gearing, and its torque is F / gearing).

    ``referred_to: joint`` (the thesis' ch. 5 setting, sec. 5.3.2.1: stiction transition velocity
    and maximum stiction deformation "local to each joint", ADAMS measuring them at the friction
    surface): the velocity and deformation fields of each location (AdamsFriction
    ``transition_velocity``, ``max_stiction_deformation``; LuGre ``vs``) are then local to the
    joint's friction surface, at ``surface_radius_m`` from its axis, and are referred to the
    pedal by ``joint_to_pedal``: x_pedal = x_surface / (r_surface * g_joint), g_joint the joint's
    rad per m of pedal (``LinkageGeometry.gains_per_pedal_m``). Forces and damping stay referred
    to the pedal (the Fig. 4.11 friction "as seen at the pedals")."""
    forward_cable: Friction = dc.field(default_factory=NullFriction)  # cable/pulley friction as a
    # constant preload at the forward quadrant (sec. 4.2.5.6: not tension dependent)
    aft_cable: Friction = dc.field(default_factory=NullFriction)      # the same at the aft quadrant
    pedal: Friction = dc.field(default_factory=NullFriction)          # pedal pivot and front rods
    summing: Friction = dc.field(default_factory=NullFriction)        # summing mechanism /
                                                                      # torque tube
    input_link: Friction = dc.field(default_factory=NullFriction)     # PCU input mechanism
    # (the control valve's friction is the actuator's: actuator.friction, one switch)
    referred_to: str = "pedal"    # "pedal" or "joint" (velocity and deformation fields local
                                  # to each joint's friction surface; class docstring)
    surface_radius_m: typing.Dict[str, float] = dc.field(default_factory=dict)
    # location -> radius (m) of its friction surface for ``referred_to: joint``; a location not
    # named takes ``LinkageGeometry.friction_surface_radius_m`` (the joint's rod or cable arm)

    def joint_to_pedal(self, location: str, geometry: LinkageGeometry) -> float:
        """m of pedal travel per m of travel at the location's friction surface: 1 / (r g)."""
        joint = FRICTION_JOINTS[location]
        r = self.surface_radius_m.get(location, geometry.friction_surface_radius_m(joint))
        return 1.0 / (r * geometry.gains_per_pedal_m()[joint])

    def pedal_referred(self, location: str, geometry: LinkageGeometry) -> Friction:
        """The location's friction with every field referred to the pedal (``referred_to``)."""
        p = getattr(self, location)
        if self.referred_to == "pedal" or isinstance(p, NullFriction):
            return p
        k = self.joint_to_pedal(location, geometry)
        if isinstance(p, LuGreFriction):
            return dc.replace(p, vs=p.vs * k)
        return dc.replace(p, transition_velocity=p.transition_velocity * k,
                          max_stiction_deformation=p.max_stiction_deformation * k)

    def resolved(self, location: str, geometry: LinkageGeometry, inertias: dict = None) -> Friction:
        """The location's friction as the linkage uses it: referred to the pedal
        (``pedal_referred``), its stiction damping set from its ratio for the joint's body
        referred to the pedal (``stiction_damping_from_ratio``; ``inertias``: joint -> kg m^2,
        default ``linkage.joint_inertias(geometry)``)."""
        p = self.pedal_referred(location, geometry)
        joint = FRICTION_JOINTS[location]
        g = geometry.gains_per_pedal_m()[joint]
        return stiction_damping_from_ratio(
            p, lambda: (inertias or joint_inertias(geometry))[joint] * g * g,
            f"friction.{location}")

    def check(self, path):
        for name in FRICTION_JOINTS:
            getattr(self, name).check(f"{path}.{name}")
        require(self.referred_to in ("pedal", "joint"), f"{path}.referred_to",
                f"must be 'pedal' or 'joint', got {self.referred_to!r}")
        for loc, r in self.surface_radius_m.items():
            require(loc in FRICTION_JOINTS, f"{path}.surface_radius_m.{loc}",
                    f"unknown location; known: {', '.join(FRICTION_JOINTS)}")
            require(isinstance(r, (int, float)) and r > 0, f"{path}.surface_radius_m.{loc}",
                    f"must be a positive number (m), got {r!r}")


@dc.dataclass
class PcuCentering:
    """PCU centering spring on the input link (sec. 3.2.2.7), at the command point."""
    stiffness_N_per_m: float = 500.0   # assumed: a light spring that recentres a disconnected input
    damping_N_s_per_m: float = 20.0    # assumed: light damping of the input link
    rudder_hinge_damping_N_m_s_per_rad: float = 0.0  # viscous damping at the rudder hinge
    # (bearings, seals lumped on the rudder side of the attachment); 0: none

    def check(self, path):
        require_positive(self, path, "stiffness_N_per_m", "damping_N_s_per_m",
                         "rudder_hinge_damping_N_m_s_per_rad", allow_zero=True)


@dc.dataclass
class Simulation:
    duration_s: float = 10.0
    integrator: SimulatorConfig = dc.field(default_factory=lambda: SimulatorConfig(
        integration_scheme="radau3", accuracy=1e-3, max_step_size=0.1, use_error_control=True))
    # Radau3 (L-stable, error-controlled): measured on the 60 s static sweep with friction, 884
    # steps / 14.7k evaluations / 0.6 s against RK3 at 1e-4's 176k / 539k / 32 s, with the same
    # figures to 4 digits; on the 10 s pedal release 419 steps against RK3's 35.5k
    # (docs/performance.md, Drake's Simulator path)
    fused: bool = True          # run the force Blocks and the plant's own equations
                                # (LinkageDynamics) traced into one fused system (same math);
                                # False: the readable form, the MultibodyPlant in the diagram
    compiled: bool = True       # the fused form is compiled by numba (yaw_drake.engine.compiled);
                                # False: Drake's own evaluation of the Blocks, i.e. the
                                # readable form (as fused=false; once Drake's SymbolicVectorSystem)
    state_scales: StateScales = dc.field(default_factory=StateScales)   # linkage state units the
                                # integrator's error is measured in (fused only; default 1)
    log_period_s: float = 0.0   # 0: log every integrator step (no step-size constraint)
    jacobian_refresh: JacobianRefresh = dc.field(default_factory=JacobianRefresh)
                                # implicit schemes: refresh the Jacobian where steps crowd
                                # (yaw_drake.engine.stepping)
    backend: str = "cvode"      # cvode: the diagram flattened and compiled, integrated by
                                # SUNDIALS CVODE with its exact Jacobian (yaw_drake.engine.cvode;
                                # measured faster at the same accuracy, docs/performance.md);
                                # drake: Drake's Simulator with ``integrator``. A diagram that
                                # cannot be flattened (readable form) runs on Drake's
    cvode: CvodeConfig = dc.field(default_factory=CvodeConfig)

    def check(self, path):
        require_positive(self, path, "duration_s")
        require_positive(self, path, "log_period_s", allow_zero=True)
        self.state_scales.check(f"{path}.state_scales", JOINTS)
        self.jacobian_refresh.check(f"{path}.jacobian_refresh")
        self.cvode.check(f"{path}.cvode")
        require(self.backend in BACKENDS, f"{path}.backend",
                f"must be one of {', '.join(BACKENDS)}, got {self.backend!r}")
        require(self.integrator.accuracy > 0, f"{path}.integrator.accuracy",
                f"must be > 0, got {self.integrator.accuracy}")


@dc.dataclass
class KickConfig:
    """The thesis' ch. 5 kick responses of a scenario (``yaw_drake.model.kick``): how its
    "without" twin is made and how the pair is run.

    The twin has the nonlinearities of T:3070 off: every rod-end clearance made rigid
    (``RigidConnection``, the null variant) and every stiction off: ADAMS friction keeps only
    its sliding (Coulomb) part (``effect: sliding``) when ``keep_coulomb``, or no friction at
    all; the same for the control-valve friction. The thesis does not say whether Coulomb
    friction stayed in its reference (docs/thesis-notes.md, sec. 5.2): both are offered."""
    loop: str = "two_step"     # "two_step": the thesis' replay (sec. 5.2.2): step 1 flies the
                               # aircraft with the twin's linkage, step 2 drives each linkage with
                               # the recorded pedal, yaw-damper motion and accelerations;
                               # "closed": both runs in the closed loop (rudder -> aircraft)
    after_s: float = 4.0       # s; the objective is taken over t >= after_s ("after the initial
                               # pedal motion", T:2866); assumed: the end of the pedal motion
    keep_coulomb: bool = True  # the twin keeps the sliding friction (True) or has none (False)
    prescribe_yaw_damper: bool = True   # two_step: step 2 gets the recorded yaw-damper actuator
                               # motion; False: none (the aircraft data still from step 1 as
                               # recorded: thesis sec. 5.3.3.2's likelier reading of "yaw damper
                               # off")
    end_s: float = 0.0         # s; > 0: the responses ignore t > end_s (0: the whole run)

    def check(self, path):
        require(self.loop in KICK_LOOPS, f"{path}.loop",
                f"must be one of {', '.join(KICK_LOOPS)}, got {self.loop!r}")
        require_positive(self, path, "after_s", "end_s", allow_zero=True)


KICK_LOOPS = ("two_step", "closed")


@dc.dataclass
class Scenario:
    description: str = ""
    linkage: LinkageGeometry = dc.field(default_factory=LinkageGeometry)
    cables: CableParams = dc.field(default_factory=CableParams)
    feel: FeelParams = dc.field(default_factory=FeelParams)
    stops: StopParams = dc.field(default_factory=StopParams)
    rods: RodsConfig = dc.field(default_factory=RodsConfig)
    friction: FrictionConfig = dc.field(default_factory=FrictionConfig)
    pcu_centering: PcuCentering = dc.field(default_factory=PcuCentering)
    actuator: Actuator = dc.field(default_factory=lambda: IdealServo(servo_damping_N_s_per_m=2.0e4))
    # assumed: 2e4 N*s/m keeps the servo pole -c/m_piston near -4.4e3 1/s; static stiffness
    # c/tau 5e5 N/m
    pilot: PilotProfile = dc.field(default_factory=PedalPositionProfile)
    aileron: Aileron = dc.field(default_factory=NoAileron)   # the aircraft's aileron input u[0]
    # (systems/aileron.py): !NoAileron {} neutral, or !AileronProfile {times_s, angles_rad}
    flight_case: str = "ground"   # "ground" (no aircraft loop), a built-in flight case (cruise,
    # yaw_kick) or the path of a flight-case YAML file (docs/flight-cases.md)
    aircraft_derivative_factors: typing.Dict[str, float] = dc.field(default_factory=dict)
    # stability derivative name -> factor on the flight case's value (tolerances, a model error)
    hinge_moment: HingeMoment = dc.field(default_factory=NullHingeMoment)
    yaw_damper: YawDamperParams = dc.field(default_factory=NoYawDamper)
    turbulence: Turbulence = dc.field(default_factory=NoTurbulence)
    accelerations: Accelerations = dc.field(default_factory=NoGravity)
    simulation: Simulation = dc.field(default_factory=Simulation)
    plant: Plant = dc.field(default_factory=FullLinkage)   # !FullLinkage (the MultibodyPlant) or
    # !TwoMassLinkage (thesis App. E's simplified model, the fast screening plant:
    # systems/two_mass.py)
    kick: typing.Optional[KickConfig] = None   # the ch. 5 kick responses and how the "without"
                                               # twin is made (None: the scenario defines none)

    def check(self, path="scenario"):
        if self.flight_case != "ground":
            with_derivative_factors(flight_case(self.flight_case, f"{path}.flight_case"),
                                    self.aircraft_derivative_factors,
                                    f"{path}.aircraft_derivative_factors")
        else:
            for name in ("yaw_damper", "turbulence", "accelerations", "aileron"):
                v = getattr(self, name)
                require(not isinstance(v, (YawDamper, VonKarmanLateral, AircraftAccelerations,
                                           AileronProfile)),
                        f"{path}.{name}",
                        f"needs a flight case (flight_case is 'ground'; known: "
                        f"{', '.join(known_cases())})")
        for f in dc.fields(self):
            v = getattr(self, f.name)
            if hasattr(v, "check"):
                v.check(f"{path}.{f.name}")
        if self.kick is not None and self.kick.loop == "two_step":
            require(self.flight_case != "ground", f"{path}.kick.loop",
                    "two_step replays a flight: needs a flight case (flight_case is 'ground')")


# ---------------------------------------------------------------------------
# YAML with tags, checked key by key
class _Tagged(dict):
    def __init__(self, tag, data):
        super().__init__(data or {})
        self.tag = tag


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """PyYAML's safe loader, on libyaml where PyYAML has it (the same nodes, ~10x faster than
    the pure-Python parser: a study loads a scenario per run)."""


def _construct_tagged(loader, suffix, node):
    return _Tagged(suffix, loader.construct_mapping(node, deep=True)
                   if isinstance(node, yaml.MappingNode) else {})


_Loader.add_multi_constructor("!", _construct_tagged)


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Tagged, lambda d, data: d.represent_mapping("!" + data.tag, dict(data)))


def _represent_value(dumper, obj):
    """A parameters dataclass as a mapping of its fields, tagged ``!ClassName`` where it is one
    variant of a choice (``variant_classes``); Drake's serializable structs (SimulatorConfig) as
    the mapping of their ``__fields__``."""
    if dc.is_dataclass(obj) and not isinstance(obj, type):
        fields = {f.name: getattr(obj, f.name) for f in dc.fields(obj)}
        tag = "!" + type(obj).__name__ if type(obj) in variant_classes() else \
            "tag:yaml.org,2002:map"
        return dumper.represent_mapping(tag, fields)
    if hasattr(type(obj), "__fields__"):
        return dumper.represent_dict({f.name: getattr(obj, f.name) for f in type(obj).__fields__})
    return dumper.represent_undefined(obj)


_Dumper.add_multi_representer(object, _represent_value)


class _FastDumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):
    """The same with libyaml where PyYAML has it (a study dumps a scenario per run)."""


_FastDumper.add_representer(_Tagged, _Dumper.yaml_representers[_Tagged])


def _variants(tp):
    if typing.get_origin(tp) is typing.Union:
        return [a for a in typing.get_args(tp) if a is not type(None)]
    return None


def _hints(cls):
    return typing.get_type_hints(cls)


def check_keys(schema, data, where: str, path: str):
    """Raise InputError for unknown keys or tags anywhere in ``data`` against ``schema``."""
    variants = _variants(schema)
    if variants is not None:
        if isinstance(data, _Tagged):
            names = {v.__name__: v for v in variants}
            if data.tag not in names:
                raise InputError(f"{where}: {path}", f"unknown variant !{data.tag}; "
                                 f"choose one of {', '.join('!' + n for n in names)}")
            return check_keys(names[data.tag], dict(data), where, path)
        if isinstance(data, dict):
            return check_keys(variants[0], data, where, path)
        return None
    if dc.is_dataclass(schema):
        if data is None:
            return None
        if not isinstance(data, dict):
            raise InputError(f"{where}: {path}", f"expected a mapping, got {data!r}")
        if isinstance(data, _Tagged) and data.tag != schema.__name__:
            raise InputError(f"{where}: {path}",
                             f"tag !{data.tag} where !{schema.__name__} belongs")
        hints = _hints(schema)
        fields = {f.name for f in dc.fields(schema)}
        for key, value in data.items():
            if key not in fields:
                close = difflib.get_close_matches(str(key), sorted(fields), n=1)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                raise InputError(f"{where}: {path}.{key}",
                                 f"unknown key for {schema.__name__}{hint}")
            check_keys(hints[key], value, where, f"{path}.{key}")
    return None


def parse_yaml(text: str, where: str):
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f" line {mark.line + 1}" if mark else ""
        raise InputError(f"{where}{line}", f"malformed YAML: {getattr(e, 'problem', e)}") from None


# Keys a scenario may still hold that no longer do anything: dotted path -> why. Accepted with a
# deprecation warning, and dropped before the keys are checked
RETIRED_KEYS = {
    "simulation.fuse_plant": "the fused form always fuses the plant's own equations; "
                             "simulation.fused=false keeps the MultibodyPlant in the diagram",
}


def drop_retired_keys(data: dict, where: str, path: str = "scenario") -> dict:
    """``data`` without the ``RETIRED_KEYS`` it holds (a copy where one is dropped), each named
    in a DeprecationWarning and a logged warning."""
    for key, why in RETIRED_KEYS.items():
        parts = key.split(".")
        node = data
        for part in parts[:-1]:
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict) and parts[-1] in node:
            msg = f"{where}: {path}.{key} is retired and ignored ({why})"
            warnings.warn(msg, DeprecationWarning, stacklevel=3)
            log.warning("%s", msg)
            data = _without(data, parts)
    return data


def _without(data: dict, parts: list) -> dict:
    """A copy of ``data`` without the dotted key ``parts`` (tags kept on the way)."""
    out = _Tagged(data.tag, data) if isinstance(data, _Tagged) else dict(data)
    if len(parts) == 1:
        del out[parts[0]]
    else:
        out[parts[0]] = _without(out[parts[0]], parts[1:])
    return out


def scenario_from_mapping(data: dict, where: str, path: str = "scenario") -> Scenario:
    """A Scenario from a (tagged) mapping: keys checked, loaded by yaml_load_typed, values
    checked."""
    data = drop_retired_keys(data or {}, where, path)
    check_keys(Scenario, data or {}, where, path)
    text = yaml.dump(data or {}, Dumper=_Dumper)
    try:
        sc = yaml_load_typed(schema=Scenario, data=text, defaults=Scenario())
    except (RuntimeError, ValueError, TypeError) as e:
        raise InputError(f"{where}: {path}", str(e).splitlines()[0]) from None
    try:
        sc.check(path)
    except InputError as e:
        raise InputError(f"{where}: {e.where}", e.what) from None
    return sc


def scenario_names(file: Path = SCENARIOS_FILE):
    return list(_scenario_file(file))


def _scenario_file(file: Path):
    file = Path(file)
    if not file.is_file():
        raise InputError(str(file), "scenario file not found")
    data = parse_yaml(file.read_text(), str(file))
    if not isinstance(data, dict):
        raise InputError(str(file), "expected a mapping of scenario names")
    return data


def load_scenario(name: str, file: typing.Optional[Path] = None,
                  overrides: typing.Sequence[str] = ()) -> Scenario:
    """Scenario ``name`` from ``file`` (default: the package's scenarios.yaml).

    ``name`` may also be a scenario YAML file of the user's (``scenario_file_ref``): ``FILE.yaml``
    holding one scenario mapping (or a mapping of scenario names with one scenario in it), or
    ``FILE.yaml:NAME``, scenario NAME of a file of named scenarios. ``base:`` in a user's file
    names scenarios of the same file first, then the package's.
    ``overrides``: strings ``key.path=value`` (YAML value, tags allowed) applied on top.
    """
    data, where = scenario_mapping(name, file, overrides)
    return scenario_from_mapping(data, where)


YAML_SUFFIXES = (".yaml", ".yml")


def scenario_file_ref(ref: str) -> typing.Optional[typing.Tuple[Path, typing.Optional[str]]]:
    """(file, scenario name or None) when ``ref`` names a scenario YAML file: ``FILE.yaml``
    (None: the file's one scenario) or ``FILE.yaml:NAME``; None for a package scenario name."""
    ref = str(ref)
    if Path(ref).suffix.lower() in YAML_SUFFIXES:
        return Path(ref), None
    head, sep, tail = ref.rpartition(":")
    if sep and tail and Path(head).suffix.lower() in YAML_SUFFIXES:
        return Path(head), tail
    return None


def is_package_scenario(ref: str) -> bool:
    """Whether ``ref`` is the name of a scenario of the package's scenarios.yaml."""
    return scenario_file_ref(ref) is None and ref in _scenario_file(SCENARIOS_FILE)


def record_maneuver(ref: str, sc: Scenario) -> str:
    """The ``# maneuver:`` a record of scenario ``ref`` (run as ``sc``) carries: the package
    scenario's name, else the generic rig it is: ``flight`` when it flies
    (``flight_case`` not ``ground``), else ``ground``."""
    if is_package_scenario(ref):
        return ref
    return "ground" if sc.flight_case == "ground" else "flight"


def scenario_mapping(name: str, file: typing.Optional[Path] = None,
                     overrides: typing.Sequence[str] = ()) -> typing.Tuple[dict, str]:
    """The (tagged) mapping of scenario ``name`` with its bases merged and ``overrides`` applied,
    not yet loaded, and where it came from (for messages): what ``load_scenario`` loads."""
    ref = scenario_file_ref(name) if file is None else None
    if ref is not None:
        data, where = _user_scenario(*ref)
    else:
        file = Path(file) if file else SCENARIOS_FILE
        scenarios = _scenario_file(file)
        if name not in scenarios:
            close = difflib.get_close_matches(name, list(scenarios), n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise InputError(str(file),
                             f"no scenario '{name}'{hint} (known: {', '.join(scenarios)})")
        package = None if file == SCENARIOS_FILE else _scenario_file(SCENARIOS_FILE)
        data = _resolve_base(scenarios, name, str(file), fallback=package)
        where = f"{file} [{name}]"
    for ov in overrides:
        data = apply_override(data, ov, where)
    return data, where


def _one_scenario(data: dict) -> bool:
    """Whether a user file's top-level mapping is one scenario's keys (else: scenario names ->
    scenarios): a key of ``Scenario`` or ``base`` among them, or a value that is no untagged
    mapping (a tagged or a scalar value belongs to a scenario key, a typo's included)."""
    fields = {f.name for f in dc.fields(Scenario)} | {"base"}
    return any(k in fields for k in data) or not all(
        v is None or (isinstance(v, dict) and not isinstance(v, _Tagged)) for v in data.values())


def _user_scenario(path: Path, name: typing.Optional[str]) -> typing.Tuple[dict, str]:
    """(mapping with its bases merged, where) of a scenario in a user's YAML file
    (``scenario_file_ref``); bases resolve in the file first, then in the package."""
    if not path.is_file():
        raise InputError(str(path), "scenario file not found")
    data = parse_yaml(path.read_text(), str(path))
    data = {} if data is None else data
    if not isinstance(data, dict):
        raise InputError(str(path), "expected a mapping: one scenario's keys, or scenario names "
                                    "-> scenarios")
    package = _scenario_file(SCENARIOS_FILE)
    if not data or _one_scenario(data):       # an empty file: the defaults
        if name is not None:
            raise InputError(f"{path}:{name}", "the file holds one scenario mapping, not named "
                                               "scenarios: give the file alone")
        return (_resolve_base({_ONE: data}, _ONE, str(path), fallback=package,
                              key=f"{path}: scenario.base"), str(path))
    if name is None:
        if len(data) != 1:
            raise InputError(str(path), f"holds {len(data)} scenarios ({', '.join(map(str, data))})"
                                        f": name one as {path}:NAME")
        name = next(iter(data))
    if name not in data:
        close = difflib.get_close_matches(name, [str(k) for k in data], n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise InputError(str(path), f"no scenario '{name}'{hint} (known: "
                                    f"{', '.join(map(str, data))})")
    return _resolve_base(data, name, str(path), fallback=package), f"{path} [{name}]"


_ONE = object()     # the scenario of a one-scenario file, as a name no scenario has


def scenario_from_yaml(text: str, where: str) -> Scenario:
    """A Scenario from the YAML text of one (tagged) mapping, e.g. ``dump_mapping``'s."""
    return scenario_from_mapping(parse_yaml(text, where) or {}, where)


def dump_mapping(data: dict) -> str:
    """YAML text of a (tagged) scenario mapping; ``scenario_from_yaml`` reads it back."""
    return yaml.dump(data or {}, Dumper=_FastDumper, sort_keys=True)


def scenario_text(name: str, overrides: typing.Sequence[str] = (), description: str = None) -> str:
    """Scenario ``name`` with its ``base:`` resolved and ``overrides`` applied, as the YAML text
    of one scenario mapping (a file ``load_scenario`` and ``simulate`` read back), written by
    PyYAML's dumper; checked to load back to the same scenario (``same_scenario``)."""
    scenarios = _scenario_file(SCENARIOS_FILE)
    if name not in scenarios:
        raise InputError(str(SCENARIOS_FILE), f"no scenario '{name}'")
    data = _resolve_base(scenarios, name, str(SCENARIOS_FILE))
    for ov in overrides:
        data = apply_override(data, ov)
    if description is not None:
        data["description"] = description
    where = f"{SCENARIOS_FILE} [{name}]"
    sc = scenario_from_mapping(data, where)      # checked before it is written
    text = yaml.dump(data, Dumper=_Dumper, sort_keys=False, width=100)
    if not same_scenario(scenario_from_yaml(text, where), sc):
        raise RuntimeError(f"{where}: the scenario's YAML does not load back to it")
    return text


def same_scenario(a: Scenario, b: Scenario) -> bool:
    """Whether two scenarios hold the same values everywhere (``Scenario ==`` is not enough:
    Drake's SimulatorConfig compares by identity): their ``yaml_value`` texts are equal."""
    return yaml_value(a) == yaml_value(b)


def _resolve_base(scenarios: dict, name, where: str, seen=(), fallback: dict = None,
                  key: str = None) -> dict:
    """A scenario's mapping with its ``base:`` scenarios (a name or a list, merged in order)
    underneath it. A base not in ``scenarios`` is looked up in ``fallback`` (the package's
    scenarios, for a user's file), resolved there. ``key``: where the ``base`` key is, for
    messages (default ``WHERE [NAME].base``)."""
    data = dict(scenarios[name] or {})
    bases = data.pop("base", None)
    if bases is None:
        return data
    key = key or f"{where} [{name}].base"
    names = [bases] if isinstance(bases, str) else bases
    if not isinstance(names, list) or not all(isinstance(b, str) for b in names):
        raise InputError(key, f"must be a scenario name or a list of names, got {bases!r}")
    merged = {}
    for base in names:
        if base in seen or base == name:
            raise InputError(key, f"inheritance loop through '{base}'")
        if base in scenarios:
            below = _resolve_base(scenarios, base, where, seen + (name,), fallback)
        elif fallback is not None and base in fallback:
            below = _resolve_base(fallback, base, str(SCENARIOS_FILE))
        else:
            known = [str(k) for k in scenarios if k is not _ONE] + list(fallback or ())
            close = difflib.get_close_matches(base, known, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise InputError(key, f"no scenario '{base}' to inherit from{hint}")
        merged = deep_merge(merged, below)
    return deep_merge(merged, data)


def deep_merge(base: dict, top: dict) -> dict:
    """``top`` over ``base``: mappings merge key by key; a tagged mapping with another tag, and
    anything else, replaces."""
    out = _Tagged(base.tag, base) if isinstance(base, _Tagged) else dict(base)
    for k, v in top.items():
        b = out.get(k)
        same_kind = (isinstance(b, dict) and isinstance(v, dict) and
                     getattr(b, "tag", None) == getattr(v, "tag", None))
        out[k] = deep_merge(b, v) if same_kind else v
    return out


def apply_override(data: dict, override: str, where: str = "--set") -> dict:
    key, sep, value = override.partition("=")
    if not sep or not key:
        raise InputError("--set", f"expected key.path=value, got {override!r}")
    return set_path(data, key, parse_yaml(value, f"--set {key}"))


def set_path(data: dict, key: str, value) -> dict:
    """A copy of ``data`` with the dotted ``key`` set to ``value`` (a parsed YAML value; tagged
    mappings on the way keep their tags)."""
    data = dict(data or {})
    node = data
    parts = key.split(".")
    for p in parts[:-1]:
        child = node.get(p)
        if not isinstance(child, dict):
            child = {} if child is None else child
        child = _Tagged(child.tag, child) if isinstance(child, _Tagged) else dict(child)
        node[p] = child
        node = child
    node[parts[-1]] = value
    return data


# ---------------------------------------------------------------------------
# One scenario field by its dotted path, typed: how the effect library (diagnose.effects) reads
# a scenario and writes the ``--set`` string that changes it
@functools.lru_cache(maxsize=1)
def variant_classes() -> frozenset:
    """Every class that is one variant of a choice (a Union of two or more classes) anywhere in
    ``Scenario``: the classes a ``!Tag`` names."""
    out, seen = set(), set()

    def walk(tp):
        variants = _variants(tp)
        if variants is not None:
            if len(variants) > 1:
                out.update(v for v in variants if dc.is_dataclass(v))
            for v in variants:
                walk(v)
        elif typing.get_origin(tp) is not None:
            for a in typing.get_args(tp):
                walk(a)
        elif dc.is_dataclass(tp) and tp not in seen:
            seen.add(tp)
            hints = _hints(tp)
            for f in dc.fields(tp):
                walk(hints[f.name])
    walk(Scenario)
    return frozenset(out)


def _field_of(sc, path: str):
    """(the object holding the last field of dotted ``path``, that field's name): each part a
    field of the dataclass it is read from; InputError naming the path otherwise."""
    obj, parts = sc, path.split(".")
    for i, part in enumerate(parts):
        names = [f.name for f in dc.fields(obj)] if dc.is_dataclass(obj) else []
        if part not in names:
            close = difflib.get_close_matches(part, names, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise InputError(f"scenario.{path}", f"{type(obj).__name__} has no field "
                                                 f"{part!r}{hint}")
        if i == len(parts) - 1:
            return obj, part
        obj = getattr(obj, part)


def get_field(sc, path: str):
    """The value of ``sc`` at dotted ``path`` (``rods.front``, ``actuator.hydraulics.overlap_m``):
    every part a dataclass field (InputError naming the path otherwise)."""
    obj, name = _field_of(sc, path)
    return getattr(obj, name)


def field_type(sc, path: str):
    """The type the dataclass holding the field at ``path`` of ``sc`` declares for it."""
    obj, name = _field_of(sc, path)
    return _hints(type(obj))[name]


def conforms(value, tp) -> bool:
    """Whether ``value`` is of the declared field type ``tp`` (a Union: of one of its variants;
    float: any real number but a bool; Dict/List: their items too)."""
    if tp is typing.Any:
        return True
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is typing.Union:
        return any(conforms(value, a) for a in args)
    if origin in (dict, typing.Dict):
        return isinstance(value, dict) and all(conforms(k, args[0]) and conforms(v, args[1])
                                               for k, v in value.items())
    if origin in (list, typing.List):
        return isinstance(value, list) and all(conforms(v, args[0]) for v in value)
    if tp is type(None):
        return value is None
    if tp is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if tp is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, tp)


def yaml_value(value) -> str:
    """``value`` (a number, a string, a parameters dataclass, ...) as one line of YAML written by
    PyYAML's dumper: a variant as its tagged flow mapping (``!RodEndClearance {clearance_m:
    0.0008, ...}``), floats exactly (``repr``), so the parsed value is the value."""
    text = yaml.dump(value, Dumper=_Dumper, default_flow_style=True, sort_keys=False,
                     width=1 << 30)
    text = text[:-len("...\n")] if text.endswith("\n...\n") else text
    return text.strip()


def field_override(sc, path: str, value) -> str:
    """The ``--set`` string that puts ``value`` at dotted ``path`` of ``sc``, the value checked
    against the type the field declares (InputError naming the path) and written by
    ``yaml_value``."""
    tp = field_type(sc, path)
    if not conforms(value, tp):
        raise InputError(f"scenario.{path}", f"expected {_type_name(tp)}, got "
                                             f"{type(value).__name__} {value!r}")
    return f"{path}={yaml_value(value)}"


def _type_name(tp) -> str:
    variants = _variants(tp)
    if variants is not None:
        return " or ".join(getattr(v, "__name__", str(v)) for v in variants)
    return getattr(tp, "__name__", str(tp))
