"""Meta-tests of the effect options: every physical effect of a scenario (each tagged variant
family) has a null variant with the ports of the others, every variant round-trips through the
YAML that ``model.config``'s dumper writes, and every effect of the diagnosis library
(``diagnose.effects``) maps onto scenario fields that exist (``config.get_field``)."""
import dataclasses as dc
import math
import typing

import pytest

from yaw_drake.diagnose import effects as E
from yaw_drake.errors import InputError
from yaw_drake.model import config as C
from yaw_drake.model.config import (field_override, get_field, load_scenario, same_scenario,
                                    scenario_from_yaml, scenario_names, scenario_text, yaml_value)
from yaw_drake.systems.aileron import NoAileron
from yaw_drake.systems.clearance import RigidConnection, RodEndClearance
from yaw_drake.systems.friction import AdamsFriction, NullFriction, make_friction_block
from yaw_drake.systems.hinge_moment import NullHingeMoment
from yaw_drake.systems.pcu import HydraulicPcu, make_actuator_block
from yaw_drake.systems.pcu_valve import NoValveFriction
from yaw_drake.systems.rod import PushPullRod
from yaw_drake.systems.turbulence import NoTurbulence
from yaw_drake.systems.accelerations import NoGravity
from yaw_drake.systems.two_mass import NoBacklash
from yaw_drake.systems.yaw_damper import NoYawDamper

# every physical-effect option -> its null variant (the model without that effect)
NULL = {**{f"rods.{k}": RigidConnection for k in ("front", "summing", "input", "pcu_attachment")},
        **{f"friction.{k}": NullFriction for k in C.FRICTION_JOINTS},
        "actuator.friction": NoValveFriction, "hinge_moment": NullHingeMoment,
        "yaw_damper": NoYawDamper, "turbulence": NoTurbulence, "accelerations": NoGravity,
        "plant.backlash": NoBacklash, "aileron": NoAileron}
# the tagged choices that are not effects: which actuator, pilot input and plant model
CHOICES = {"actuator", "pilot", "plant"}

FLIGHT = "rudder_doublet"                     # a scenario with a flight case
HYDRAULIC = "pedal_release_one_third"         # one with the PCUs' hydraulics (control valve)
# the --set strings that give a family a place: its parent variant, a flight case
PLACE = {"actuator.friction": (HYDRAULIC, ()),
         "plant.backlash": ("default", ("plant=!TwoMassLinkage {}",)),
         "yaw_damper": (FLIGHT, ()), "turbulence": (FLIGHT, ()), "accelerations": (FLIGHT, ()),
         "aileron": (FLIGHT, ())}


def families(tp=C.Scenario, path="") -> dict:
    """Dotted path -> variant classes of every tagged choice in the schema (a Union of two or
    more), into the variants' own fields (``actuator.friction`` of the hydraulic PCUs)."""
    out = {}
    hints = typing.get_type_hints(tp)
    for f in dc.fields(tp):
        p = f"{path}{f.name}"
        variants = C._variants(hints[f.name])
        if variants is not None and len(variants) > 1:
            out.setdefault(p, set()).update(variants)
            for v in variants:
                if dc.is_dataclass(v):
                    for k, vs in families(v, p + ".").items():
                        out.setdefault(k, set()).update(vs)
        elif dc.is_dataclass(hints[f.name]):
            out.update(families(hints[f.name], p + "."))
    return out


def test_every_effect_option_has_a_null_variant_and_every_choice_is_known():
    fam = families()
    assert set(fam) == set(NULL) | CHOICES, "a new tagged option: give it a null variant in NULL"
    for path, null in NULL.items():
        assert null in fam[path], path
        null().check(path)                 # constructible with its defaults, and valid
        assert not [f for f in dc.fields(null) if f.default is dc.MISSING
                    and f.default_factory is dc.MISSING], path


def _ports(block):
    return sorted(block.input_sizes), sorted(block.output_specs)


@pytest.mark.parametrize("path,make", [
    ("friction.pedal", lambda v: make_friction_block(v)),
    ("rods.front", lambda v: PushPullRod(0.1, 0.1, v)),
    ("actuator.friction", lambda v: make_actuator_block(HydraulicPcu(friction=v))),
])
def test_the_null_variant_has_the_ports_of_the_others(path, make):
    """The rest of the model wires a null variant as it wires the effect (PyBaMM's rule)."""
    null = make(NULL[path]())
    others = [v for v in families()[path] if v is not NULL[path]]
    assert others
    for v in others:
        assert _ports(make(v())) == _ports(null), v.__name__


def _perturbed(value):
    """The variant with every positive float field 1.25 times its default (a value the
    dumper must write exactly), unless that leaves it invalid."""
    changes = {f.name: getattr(value, f.name) * 1.25 for f in dc.fields(value)
               if type(getattr(value, f.name)) is float and getattr(value, f.name) > 0}
    out = dc.replace(value, **changes)
    try:
        out.check("x")
    except (InputError, AttributeError):
        return value
    return out


def _variant_cases():
    for path, classes in sorted(families().items()):
        for cls in sorted(classes, key=lambda c: c.__name__):
            yield pytest.param(path, cls, id=f"{path}!{cls.__name__}")


@pytest.mark.parametrize("path,cls", list(_variant_cases()))
def test_every_variant_round_trips_through_the_yaml_dumper(path, cls):
    """A variant written by the dumper (``field_override``) and loaded back is the variant, and
    the scenario's YAML (``scenario_text``, as diagnose writes augmented_scenario.yaml) loads
    back to the same scenario."""
    name, place = PLACE.get(path, ("nominal_friction", ()))
    base = load_scenario(name, overrides=list(place))
    for value in {id(v): v for v in (cls(), _perturbed(cls()))}.values():
        ov = field_override(base, path, value)
        assert "\n" not in ov
        sc = load_scenario(name, overrides=list(place) + [ov])
        back = get_field(sc, path)
        assert type(back) is cls and back == value, ov
        text = scenario_text(name, list(place) + [ov])
        assert same_scenario(scenario_from_yaml(text, "augmented"), sc)


@pytest.mark.parametrize("name", scenario_names())
def test_every_named_scenario_round_trips_whole(name):
    """Every field of every named scenario, written by the dumper and read back."""
    sc = load_scenario(name)
    back = scenario_from_yaml(yaml_value(sc), name)
    assert same_scenario(back, sc)
    assert back.simulation.integrator.accuracy == sc.simulation.integrator.accuracy


def test_same_scenario_tells_a_difference():
    a = load_scenario("nominal_friction")
    one_ulp = math.nextafter(a.friction.pedal.preload, 3.0)
    b = load_scenario("nominal_friction", overrides=[f"friction.pedal.preload={one_ulp!r}"])
    assert b.friction.pedal.preload == one_ulp
    assert same_scenario(a, load_scenario("nominal_friction")) and not same_scenario(a, b)


def _effect_cases():
    for name, e in E.EFFECTS.items():
        for loc in e.locations:
            yield pytest.param(name, loc, id=E.key_of(name, loc))


@pytest.mark.parametrize("effect,location", list(_effect_cases()))
def test_every_library_effect_maps_to_a_scenario_field_that_exists(effect, location):
    """Each effect's field exists in a scenario where it has a place, of the type its overrides
    write; size 0 is the model as it is (its null); a size loads back to that size."""
    e = E.EFFECTS[effect]
    sc = load_scenario(HYDRAULIC)
    assert not e.unavailable(sc)
    path = e.path(location)
    get_field(sc, path)                                  # InputError if the field is missing
    base = e.base(sc, location)
    assert e.values_at(0.0, base) == base and e.size_of(base, base) == 0.0
    size = e.reference_size
    placed = E.at_size(sc, effect, location, size)
    ovs = placed.overrides(sc)
    assert [o.partition("=")[0] for o in ovs] == [path]
    aug = load_scenario(HYDRAULIC, overrides=ovs)
    assert C.conforms(get_field(aug, path), C.field_type(sc, path))
    assert e.size_of(e.base(aug, location), base) == pytest.approx(size, rel=1e-12)


@pytest.mark.parametrize("path,value,match", [
    ("rods.frnt", RodEndClearance(), r"scenario\.rods\.frnt: RodsConfig has no field 'frnt'; "
                                     r"did you mean 'front'"),
    ("rods.front.clearance_m", 1e-4, r"scenario\.rods\.front\.clearance_m: RigidConnection "
                                    r"has no field 'clearance_m'"),
    ("cables.stiffness_factor.x", 1.0, r"cables\.stiffness_factor\.x: float has no field 'x'"),
    ("rods.front", AdamsFriction(), r"scenario\.rods\.front: expected RigidConnection or "
                                    r"RodEndClearance, got AdamsFriction"),
    ("cables.stiffness_factor", "soft", r"expected float, got str"),
    ("cables.stiffness_factor", True, r"expected float, got bool"),
])
def test_the_field_accessor_refuses_a_path_or_type_naming_the_path(path, value, match):
    sc = load_scenario(HYDRAULIC)
    with pytest.raises(InputError, match=match):
        field_override(sc, path, value)


def test_the_dumper_writes_floats_exactly_and_tags_only_variants():
    assert yaml_value(5e-05) == "5.0e-05" and float(C.parse_yaml(yaml_value(0.1 + 0.2), "x")) \
        == 0.1 + 0.2
    sc = load_scenario(HYDRAULIC)
    text = yaml_value(sc.friction)
    assert text.startswith("{forward_cable: !AdamsFriction {") and "!FrictionConfig" not in text
