"""The effect library: each effect of the vocabulary (docs/interfaces.md) at every location the
model has for it, inserted by configuration, through the same ``--set key=value`` a user writes.

``EFFECTS`` is the one table: effect name -> where it lives in a scenario and how its
parameters map onto that switch. ``synth --hide``, the candidates of ``diagnose``, the
augmented scenario and the suite all go through it.

Every effect has a *size* >= 0, its departure from the baseline in the direction of the effect
(0: the model as it is), so that a candidate is nested in the baseline and a fit runs over one
positive number on a log scale. Each effect, its scenario switch and its size:

- ``joint_friction``: ``friction.<location>`` (``!AdamsFriction``; Fig. 4.11 locations,
  referred to the pedal); size: static friction added, N.
- ``rod_end_backlash``: ``rods.<location>`` (``!RodEndClearance``; Fig. 4.24 rod ends);
  size: diametric clearance added, m.
- ``cable_stretch``: ``cables.stiffness_factor``; size: compliance added,
  nominal / factor - 1.
- ``valve_deadband``: ``actuator.hydraulics.overlap_m``; size: spool overlap added (each
  side), m.
- ``valve_friction``: ``actuator.friction`` (``!ValveStiction``: a stick state, breakaway at
  ``static_N``); size: static friction added on the control valve, N.
- ``pcu_support_compliance``: ``rods.pcu_attachment.stiffness_N_per_m``; size: compliance
  added, nominal / stiffness - 1.

Parameters are reported with the interface keys (``static_N``, ``clearance_m``...): absolute
values of the augmented model, not the departures. ``reference_size`` is a typical size
(signatures of the isolability table, first screening point); ``size_bounds`` the admissible
range of a fit; ``detection_floor`` the smallest detection threshold (``valve_friction``: its
stick state alone is visible, see the class).
"""
from __future__ import annotations

import dataclasses as dc
import math

from ..errors import InputError
from ..model.config import field_override, get_field, load_scenario
from ..systems.clearance import RodEndClearance
from ..systems.friction import AdamsFriction, NullFriction
from ..systems.pcu import HydraulicPcu, ThreeHydraulicPcus
from ..systems.pcu_valve import NoValveFriction, ValveStiction
from ..systems.pcu_valve import ValveFriction as PcuValveFriction

FRICTION_LOCATIONS = ("forward_cable", "aft_cable", "pedal", "summing", "input_link")
BACKLASH_LOCATIONS = ("front", "summing", "input")


@dc.dataclass(frozen=True)
class Param:
    key: str
    unit: str
    doc: str


class Effect:
    """One effect of the library. Subclasses say where it lives and how its size maps onto
    its parameters (see the module table)."""
    name = ""
    doc = ""
    locations = ("",)
    params: tuple = ()
    defaults: dict = {}
    size_doc = ""
    size_unit = ""
    size_bounds = (0.0, 1.0)
    reference_size = 1.0
    detection_floor = 0.0    # smallest size called a detection threshold (``calibrate``)

    def path(self, location: str) -> str:
        """The dotted scenario field of the effect at ``location`` (``model.config.get_field``)."""
        raise NotImplementedError

    def current(self, sc, location):
        """The value the scenario ``sc`` has in the effect's field at ``location``."""
        return get_field(sc, self.path(location))

    def unavailable(self, sc) -> str:
        """Why the effect has no place in scenario ``sc`` ('' when it has)."""
        return ""

    def base(self, sc, location) -> dict:
        """The parameter values the model ``sc`` has at ``location``."""
        raise NotImplementedError

    def values_at(self, size: float, base: dict) -> dict:
        raise NotImplementedError

    def size_of(self, values: dict, base: dict) -> float:
        raise NotImplementedError

    def overrides(self, sc, location, values: dict) -> list:
        """``--set`` strings that put the effect with ``values`` into ``sc``."""
        raise NotImplementedError

    def primary(self) -> str:
        return self.params[0].key

    def check_location(self, location, where):
        if location not in self.locations:
            raise InputError(where, f"unknown location {location!r} for {self.name} "
                                    f"(known: {', '.join(self.locations)})")


class _Friction(Effect):
    """Friction (ADAMS form with its stick state) at one place; the size is the static friction
    added. A location without friction takes the Fig. 4.11 law of ``nominal_friction``
    (transition velocity, pre-sliding, critical stiction damping) at the new force."""
    ratio_default = 1.2     # static/dynamic, ch. 5's 1.1-1.5; the nominal friction's ratio

    def template(self, sc, location) -> AdamsFriction:
        raise NotImplementedError

    def base(self, sc, location):
        f = self.current(sc, location)
        if isinstance(f, AdamsFriction):
            out = {"static_N": f.static_force, "ratio": f.mu_static / f.mu_dynamic}
        else:
            out = {"static_N": 0.0, "ratio": self.ratio_default}
        return {p.key: out[p.key] for p in self.params}

    def values_at(self, size, base):
        out = dict(base)
        out["static_N"] = base["static_N"] + size
        return out

    def size_of(self, values, base):
        return values["static_N"] - base["static_N"]

    def overrides(self, sc, location, values):
        cur = self.current(sc, location)
        tpl = cur if isinstance(cur, AdamsFriction) else self.template(sc, location)
        static = float(values["static_N"])
        ratio = float(values.get("ratio", tpl.mu_static / tpl.mu_dynamic))
        if static <= 0:
            return [field_override(sc, self.path(location), NullFriction())]
        # critical stiction damping scales as sqrt(k_b) = sqrt(static / d_max)
        damping = tpl.stiction_damping
        if getattr(tpl, "stiction_damping_ratio", 0.0) <= 0:   # else resolved from the ratio
            damping = tpl.stiction_damping * math.sqrt(static / tpl.static_force)
        return [field_override(sc, self.path(location),
                               dc.replace(tpl, mu_static=ratio, mu_dynamic=1.0,
                                          preload=static / ratio, stiction_damping=damping))]


class JointFriction(_Friction):
    name = "joint_friction"
    doc = "friction in a connection of the linkage, at a Fig. 4.11 location, referred to the pedal"
    locations = FRICTION_LOCATIONS
    params = (Param("static_N", "N", "static friction referred to the pedal"),
              Param("ratio", "-", "static / dynamic friction"))
    defaults = {"static_N": 15.0, "ratio": 1.2, "location": "pedal"}
    size_doc = "static friction added at the location (N at the pedal)"
    size_unit = "N"
    size_bounds = (0.05, 80.0)
    reference_size = 5.0

    def path(self, location):
        return f"friction.{location}"

    def template(self, sc, location):
        return self.current(load_scenario("nominal_friction"), location)


class ValveFriction(Effect):
    """Static friction on the control valve: THE valve-friction switch ``actuator.friction``
    set to ``!ValveStiction`` (its stick state, breakaway at ``static_N``), keeping the
    scenario's dynamic (Coulomb) and viscous terms and where they act (``location``, the spool
    by default). The baseline's ``!ValveFriction`` (Coulomb, no stick state) has its static
    peak ``static_N`` (= its Coulomb force, sec. 4.2.5.6); ``!NoValveFriction`` has 0."""
    name = "valve_friction"
    doc = "static friction of the PCU control valve with a stick state (actuator.friction)"
    params = (Param("static_N", "N", "static friction on the control valve"),)
    defaults = {"static_N": 20.0}
    size_doc = "static friction added on the control valve (N, per valve)"
    size_unit = "N"
    size_bounds = (0.05, 200.0)
    reference_size = 10.0
    # the stick state alone (static = Coulomb) is already visible, so the measured detection
    # size sits at the lower bound; the threshold is floored at a static/dynamic ratio of 1.1
    # (ch. 5's 1.1-1.5 range, Table 5.4: 1.05 and 1.4) on the 0.9 lbf Coulomb force: 0.4 N
    detection_floor = 0.4

    def path(self, location):
        return "actuator.friction"

    def unavailable(self, sc):
        return _hydraulic(sc)

    def base(self, sc, location):
        f = self.current(sc, location)
        return {"static_N": 0.0 if isinstance(f, NoValveFriction) else float(f.static_N)}

    def values_at(self, size, base):
        return {"static_N": base["static_N"] + size}

    def size_of(self, values, base):
        return values["static_N"] - base["static_N"]

    def overrides(self, sc, location, values):
        cur = self.current(sc, location)
        static = float(values["static_N"])
        if static <= 0:
            return [field_override(sc, self.path(location), NoValveFriction())]
        if isinstance(cur, ValveStiction):
            tpl = cur
        elif isinstance(cur, PcuValveFriction):
            tpl = ValveStiction(location=cur.location, coulomb_N=cur.coulomb_N,
                                static_N=cur.coulomb_N, viscous_N_s_per_m=cur.viscous_N_s_per_m)
        else:
            tpl = ValveStiction()
        coulomb = min(tpl.coulomb_N, static)
        return [field_override(sc, self.path(location),
                               dc.replace(tpl, static_N=static, coulomb_N=coulomb))]


class RodEndBacklash(Effect):
    name = "rod_end_backlash"
    doc = "diametric clearance in a rod end, at a Fig. 4.24 location"
    locations = BACKLASH_LOCATIONS
    params = (Param("clearance_m", "m", "diametric clearance"),)
    defaults = {"clearance_m": 8.0e-4, "location": "front"}
    size_doc = "diametric clearance added (m)"
    size_unit = "m"
    size_bounds = (2.0e-6, 4.0e-3)
    reference_size = 3.0e-4

    def path(self, location):
        return f"rods.{location}"

    def base(self, sc, location):
        c = self.current(sc, location)
        return {"clearance_m": c.clearance_m if isinstance(c, RodEndClearance) else 0.0}

    def values_at(self, size, base):
        return {"clearance_m": base["clearance_m"] + size}

    def size_of(self, values, base):
        return values["clearance_m"] - base["clearance_m"]

    def overrides(self, sc, location, values):
        cur = self.current(sc, location)
        c = float(values["clearance_m"])
        tpl = cur if isinstance(cur, RodEndClearance) else RodEndClearance()
        return [field_override(sc, self.path(location), dc.replace(tpl, clearance_m=c))]


class _Compliance(Effect):
    """A stiffness divided by (1 + size): size is the compliance added, as a fraction."""
    key = ""

    def base(self, sc, location):
        return {self.key: self.current(sc, location)}

    def values_at(self, size, base):
        return {self.key: base[self.key] / (1.0 + size)}

    def size_of(self, values, base):
        return base[self.key] / values[self.key] - 1.0

    def overrides(self, sc, location, values):
        return [field_override(sc, self.path(location), float(values[self.key]))]


class CableStretch(_Compliance):
    name = "cable_stretch"
    doc = "cable runs softer than nominal (stiffness factor below 1)"
    key = "stiffness_factor"
    params = (Param("stiffness_factor", "-", "times nominal cable stiffness; below 1 is softer"),)
    defaults = {"stiffness_factor": 0.6}
    size_doc = "cable compliance added: nominal stiffness / stiffness - 1"
    size_unit = "-"
    size_bounds = (0.01, 20.0)
    reference_size = 0.5

    def path(self, location):
        return "cables.stiffness_factor"


class PcuSupportCompliance(_Compliance):
    name = "pcu_support_compliance"
    doc = "PCU attachment (piston rod to rudder horn through the support) softer than nominal"
    key = "stiffness_N_per_m"
    params = (Param("stiffness_N_per_m", "N/m", "stiffness of the PCU attachment"),)
    defaults = {"stiffness_N_per_m": 5.0e6}
    size_doc = "attachment compliance added: nominal stiffness / stiffness - 1"
    size_unit = "-"
    size_bounds = (0.05, 2000.0)
    reference_size = 5.0

    def path(self, location):
        return "rods.pcu_attachment.stiffness_N_per_m"


class ValveDeadband(Effect):
    name = "valve_deadband"
    doc = "control-valve spool overlap (dead band) larger than nominal"
    params = (Param("overlap_m", "m", "spool overlap on each side"),)
    defaults = {"overlap_m": 5.0e-5}
    size_doc = "spool overlap added on each side (m)"
    size_unit = "m"
    size_bounds = (1.0e-7, 3.0e-4)
    reference_size = 4.0e-5

    def path(self, location):
        return "actuator.hydraulics.overlap_m"

    def unavailable(self, sc):
        return _hydraulic(sc)

    def base(self, sc, location):
        return {"overlap_m": self.current(sc, location)}

    def values_at(self, size, base):
        return {"overlap_m": base["overlap_m"] + size}

    def size_of(self, values, base):
        return values["overlap_m"] - base["overlap_m"]

    def overrides(self, sc, location, values):
        return [field_override(sc, self.path(location), float(values["overlap_m"]))]


def _hydraulic(sc) -> str:
    actuator = get_field(sc, "actuator")
    if isinstance(actuator, (HydraulicPcu, ThreeHydraulicPcus)):
        return ""
    return f"the model has no control valve (actuator !{type(actuator).__name__})"


# THE table: effect name -> effect (scenario switch, parameters, size; see the module doc)
EFFECTS = {e.name: e for e in (JointFriction(), RodEndBacklash(), CableStretch(), ValveDeadband(),
                                ValveFriction(), PcuSupportCompliance())}
VOCABULARY = tuple(EFFECTS)


@dc.dataclass(frozen=True)
class Placed:
    """One effect at one location with given parameter values (what a candidate or a hidden
    effect is)."""
    effect: str
    location: str
    values: tuple          # ((key, value), ...) absolute parameter values

    @property
    def spec(self) -> Effect:
        return EFFECTS[self.effect]

    @property
    def key(self) -> str:
        """``effect@location`` (``effect`` when it has one place)."""
        return f"{self.effect}@{self.location}" if self.location else self.effect

    def value(self, k):
        return dict(self.values)[k]

    def parameters(self) -> dict:
        """Interface parameters: the values, and the location where the effect has several."""
        out = dict(self.values)
        if self.location:
            out["location"] = self.location
        return out

    def overrides(self, sc) -> list:
        return self.spec.overrides(sc, self.location, dict(self.values))

    def size(self, sc) -> float:
        return self.spec.size_of(dict(self.values), self.spec.base(sc, self.location))


def candidate_keys(sc) -> list:
    """Every (effect, location) the scenario ``sc`` has a place for, in table order."""
    out = []
    for e in EFFECTS.values():
        if e.unavailable(sc):
            continue
        out += [(e.name, loc) for loc in e.locations]
    return out


def at_size(sc, effect: str, location: str, size: float) -> Placed:
    """The effect at ``location`` with the given size over the baseline ``sc``."""
    e = EFFECTS[effect]
    vals = e.values_at(size, e.base(sc, location))
    return Placed(effect, location, tuple(vals.items()))


def key_of(effect: str, location: str) -> str:
    return f"{effect}@{location}" if location else effect


def split_key(key: str):
    effect, _, location = key.partition("@")
    return effect, location


def parse_hide(text: str, sc, where: str = "--hide") -> Placed:
    """``EFFECT[:k=v,...]`` (docs/interfaces.md) -> Placed, defaults filled, checked on ``sc``."""
    name, _, rest = text.partition(":")
    name = name.strip()
    where = f"{where} {text}"
    if name not in EFFECTS:
        raise InputError(where, f"unknown effect {name!r} (known: {', '.join(VOCABULARY)})")
    e = EFFECTS[name]
    why = e.unavailable(sc)
    if why:
        raise InputError(where, f"{name} has no place in this maneuver: {why}")
    given = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        k, sep, v = item.partition("=")
        k = k.strip()
        keys = [p.key for p in e.params] + (["location"] if e.locations != ("",) else [])
        if not sep or k not in keys:
            raise InputError(where, f"expected key=value with a key of {', '.join(keys)}, "
                                    f"got {item!r}")
        if k == "location":
            given[k] = v.strip()
            continue
        try:
            given[k] = float(v)
        except ValueError:
            raise InputError(where, f"{k}: {v.strip()!r} is not a number") from None
        if not math.isfinite(given[k]) or given[k] < 0:
            raise InputError(where, f"{k} must be a finite number >= 0, got {v.strip()}")
    location = given.pop("location", e.defaults.get("location", ""))
    e.check_location(location, where)
    base = e.base(sc, location)
    vals = dict(base)
    for p in e.params:
        vals[p.key] = given.get(p.key, e.defaults.get(p.key, base.get(p.key)))
    placed = Placed(name, location, tuple(vals.items()))
    size = placed.size(sc)
    if size < 0:
        raise InputError(where, f"{e.primary()} = {vals[e.primary()]:g} is on the wrong side of "
                                f"the model's own {base[e.primary()]:g} "
                                f"({e.size_doc}: must be >= 0)")
    if name == "joint_friction" and vals["ratio"] < 1.0:
        raise InputError(where, f"ratio must be >= 1 (static >= dynamic), got {vals['ratio']:g}")
    return placed
