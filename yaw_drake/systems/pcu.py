"""Rudder PCU actuators: the hydraulic servo actuators that move the rudder.

Variants (a YAML tag each; ``Actuator`` is their union, ``make_actuator_block``
builds the Block):

* ``IdealServo`` (null variant, ``servo.py``): first-order lag velocity servo.
* ``HydraulicPcu``: one PCU's valve and chamber pressures (``pcu_valve.py``),
  its force and input reaction multiplied by ``count`` (3): the thesis'
  "tripled force" (sec. 4.3.2, Table E.1).
* ``ThreeHydraulicPcus``: three independent PCUs on the common piston/rudder,
  each with its valve, pressures and input load limiter (sec. 3.2.2.5), with
  per-unit failures: ``system_lost`` (hydraulic system lost: the bypass valve
  lets the piston move freely, sec. 3.3.2) and ``valve_jammed_at_m`` (spool
  jammed at that travel: the unit's input link moves with its piston, so its
  load limiter deflects and the command still reaches the other two units,
  which overpower the jammed one).

Ports (every variant):

* input ``command`` [x_cmd (m), x_cmd_dot (m/s)]: PCU input displacement in
  piston units (valve centred when x_a = x_cmd);
* input ``piston`` [x_a (m), v_a (m/s)];
* output ``piston_force`` [N, on the piston along +x_a], feedthrough;
* output ``input_reaction`` [N, on the command point along +x_cmd: spool
  friction and rate stops reflected through the input link, load limiters];
* output ``pressures`` [Pa]: (p_A, p_B) for ``HydraulicPcu``, (p_A, p_B) of
  each unit for ``ThreeHydraulicPcus`` (6), zeros (2) for ``IdealServo``.

Healthy units take their input point rigidly at x_cmd: their load limiters
carry only the spool friction, far below the preload. States: chamber
pressures / supply pressure (2 per unit).
"""

import dataclasses as dc
import typing

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import InputError, require, require_positive
from ..units import LBF, LBF_PER_IN
from . import pcu_valve as pv
from .pcu_valve import (NoValveFriction, PcuHydraulics, ValveFriction, ValveFrictionModel,
                        ValveStiction)
from .servo import IdealServo, IdealServoBlock


@dc.dataclass
class LoadLimiter:
    """Preloaded bungee at each PCU input (sec. 3.2.2.5); values assumed (the thesis gives none)."""
    preload_N: float = 40.0 * LBF                     # assumed: well above spool friction
                                                      # (0.9 lbf), well below pilot effort referred
                                                      # to the PCU input
    stiffness_N_per_m: float = 20.0 * LBF_PER_IN      # assumed: bungee rate beyond breakout
    initial_stiffness_N_per_m: float = 1.0e6          # assumed: nearly rigid below the preload

    def check(self, path):
        require_positive(self, path, "preload_N", "initial_stiffness_N_per_m")
        require_positive(self, path, "stiffness_N_per_m", allow_zero=True)


def load_limiter_force(ll: LoadLimiter, d):
    """Force (N) through a load limiter deflected by d (m): stiff to the preload,
    then soft (smooth)."""
    return ll.stiffness_N_per_m * d + ll.preload_N * m.tanh(
        ll.initial_stiffness_N_per_m * d / ll.preload_N)


@dc.dataclass
class HydraulicPcu:
    """One PCU's hydraulics with its force times ``count``: the thesis' lumped "tripled force"."""
    count: int = 3                                    # sec. 3.3 / 4.3.2:
                                                      # three identical PCUs lumped
    hydraulics: PcuHydraulics = dc.field(default_factory=PcuHydraulics)
    friction: ValveFrictionModel = dc.field(default_factory=ValveFriction)
    # THE control-valve friction switch: !ValveFriction (Coulomb, no stick state), !ValveStiction
    # (stick state; its static_N is the static friction on the control valve, N), !NoValveFriction

    def check(self, path):
        require(self.count >= 1, f"{path}.count", f"must be >= 1, got {self.count}")
        self.hydraulics.check(f"{path}.hydraulics")
        self.friction.check(f"{path}.friction")


@dc.dataclass
class PcuUnit:
    """Failure state of one PCU of ``ThreeHydraulicPcus``."""
    system_lost: bool = False                         # hydraulic system lost: bypass valve open
    valve_jammed_at_m: typing.Optional[float] = None  # spool jammed at this travel (m); None: free


@dc.dataclass
class ThreeHydraulicPcus:
    """Three independent PCUs with input load limiters (sec. 3.2.2.5, 3.3)."""
    units: typing.List[PcuUnit] = dc.field(
        default_factory=lambda: [PcuUnit(), PcuUnit(), PcuUnit()])
    hydraulics: PcuHydraulics = dc.field(default_factory=PcuHydraulics)
    # as HydraulicPcu.friction
    friction: ValveFrictionModel = dc.field(default_factory=ValveFriction)
    load_limiter: LoadLimiter = dc.field(default_factory=LoadLimiter)

    def check(self, path):
        require(len(self.units) == 3, f"{path}.units", f"must list 3 PCUs, got {len(self.units)}")
        self.hydraulics.check(f"{path}.hydraulics")
        self.friction.check(f"{path}.friction")
        self.load_limiter.check(f"{path}.load_limiter")
        for i, u in enumerate(self.units):
            j = u.valve_jammed_at_m
            if j is not None and abs(j) > self.hydraulics.valve_travel_m:
                raise InputError(f"{path}.units[{i}].valve_jammed_at_m",
                                 f"must be within +-valve_travel_m "
                                 f"({self.hydraulics.valve_travel_m:g}), got {j:g}")


Actuator = typing.Union[IdealServo, HydraulicPcu, ThreeHydraulicPcus]


def unit_terms(h: PcuHydraulics, f: ValveFrictionModel, ll: LoadLimiter, unit: PcuUnit,
               command, piston, s, scale=None):
    """One PCU: (piston force N, input reaction N, [ds_A/dt, ds_B/dt (, dw/dt)], [p_A, p_B] Pa).

    ``s`` are the scaled chamber pressures p / scale (default scale: supply_pressure_Pa), then,
    with ``ValveStiction``, the valve's bristle state w (its rate is the third derivative).
    """
    x_cmd, xd_cmd = command
    x_a, v_a = piston
    ps = scale or h.supply_pressure_Pa
    p_a, p_b = s[0] * ps, s[1] * ps
    k = h.feedback_gain
    if unit.valve_jammed_at_m is None:
        x_v = pv.valve_opening(h, x_cmd, x_a)
        raw = k * (x_cmd - x_a)
        lim, w = h.valve_travel_m, 0.02 * h.valve_travel_m
        slope = 1.0 - 0.5 * (1.0 + m.tanh(0.5 * (raw - lim) / w)) \
            - 0.5 * (1.0 + m.tanh(0.5 * (-raw - lim) / w))      # d x_v / d raw of the soft clamp
        f_link = pv.rate_stop_force(h, x_cmd, x_a)              # on the link travel ``raw``
        w = s[2] if len(s) > 2 else 0.0
        if getattr(f, "location", "spool") == "spool":
            f_sp, dw = pv.valve_friction_terms(f, slope * k * (xd_cmd - v_a), w)
            f_link, f_in = f_link + slope * f_sp, 0.0
        else:                                                   # on the valve-input error rate
            f_in, dw = pv.valve_friction_terms(f, xd_cmd - v_a, w)
        reaction, force = k * f_link + f_in, -k * f_link - f_in
    else:
        x_v = unit.valve_jammed_at_m
        dw = 0.0 if len(s) > 2 else None      # a jammed spool does not slide: its bristle rests
        d = x_cmd - (x_a + x_v / k)           # load-limiter deflection:
                                              # input link moves with the piston
        f_ll = load_limiter_force(ll, d)
        reaction, force = -f_ll, f_ll
    force = force - h.piston_damping_N_s_per_m * v_a
    if unit.system_lost:
        force = force + pv.bypass_force(h, v_a)
        relax = h.return_pressure_Pa / ps
        ds = [(relax - s[0]) / h.valve_relax_time_s, (relax - s[1]) / h.valve_relax_time_s]
    else:
        force = force + h.piston_area_m2 * (p_a - p_b)
        dpa, dpb = pv.pressure_rates(h, x_v, p_a, p_b, x_a, v_a)
        ds = [dpa / ps, dpb / ps]
    if dw is not None:
        ds = ds + [dw]
    return force, reaction, ds, [p_a, p_b]


def valve_states(f: ValveFrictionModel) -> int:
    """States the valve friction adds to each PCU unit (the ValveStiction bristle: 1)."""
    return 1 if isinstance(f, ValveStiction) and f.has_state else 0


def _initial_scaled_pressures(h: PcuHydraulics, lost: bool, scale):
    """Scaled chamber pressures at rest, valve centred: (ps + pr) / 2 (or return if lost)."""
    p0 = h.return_pressure_Pa if lost else 0.5 * (h.supply_pressure_Pa + h.return_pressure_Pa)
    return [p0 / scale] * 2


_PORTS = dict(inputs={"command": 2, "piston": 2})


class HydraulicPcuBlock(Block):
    """Lumped PCU (``HydraulicPcu``): 2 states (p_A, p_B scaled), force and reaction times count.

    ``pressure_scale_Pa`` (default: the supply pressure) divides the pressure states; 1.0 gives
    states in Pa (kept only to measure what the scaling buys, see ``pcu_bench.py``).
    """

    def __init__(self, params: HydraulicPcu, pressure_scale_Pa=None):
        h = params.hydraulics
        self.scale = pressure_scale_Pa or h.supply_pressure_Pa
        nw = valve_states(params.friction)
        super().__init__(**_PORTS, outputs={"piston_force": (1, True), "input_reaction": (1, True),
                                            "pressures": (2, False)},
                         num_states=2 + nw,
                         initial_state=_initial_scaled_pressures(h, False, self.scale) + [0.0] * nw,
                         state_names=["pA_scaled", "pB_scaled", "valve_w"][:2 + nw])
        self.params = params
        self._unit = PcuUnit()

    def _terms(self, x, u):
        p = self.params
        return unit_terms(p.hydraulics, p.friction, LoadLimiter(), self._unit,
                          u["command"], u["piston"], x, self.scale)

    def derivatives(self, t, x, u):
        return m.vector(*self._terms(x, u)[2])

    def output(self, name, t, x, u):
        if name == "pressures":
            return m.vector(x[0] * self.scale, x[1] * self.scale)
        force, reaction, _, _ = self._terms(x, u)
        n = float(self.params.count)
        return m.vector(n * (force if name == "piston_force" else reaction))


class ThreeHydraulicPcusBlock(Block):
    """Three PCUs (``ThreeHydraulicPcus``): 6 states (p_A, p_B scaled of each unit)."""

    def __init__(self, params: ThreeHydraulicPcus):
        h = params.hydraulics
        self.n = 2 + valve_states(params.friction)         # states per unit
        x0, names = [], []
        for i, unit in enumerate(params.units):
            x0 += _initial_scaled_pressures(h, unit.system_lost, h.supply_pressure_Pa)
            names += [f"pcu{i + 1}_pA_scaled", f"pcu{i + 1}_pB_scaled"]
            if self.n > 2:
                x0, names = x0 + [0.0], names + [f"pcu{i + 1}_valve_w"]
        super().__init__(**_PORTS, outputs={"piston_force": (1, True), "input_reaction": (1, True),
                                            "pressures": (6, False)},
                         num_states=3 * self.n, initial_state=x0, state_names=names)
        self.params = params

    def _terms(self, x, u):
        p, n = self.params, self.n
        return [unit_terms(p.hydraulics, p.friction, p.load_limiter, unit, u["command"],
                           u["piston"], x[n * i:n * i + n]) for i, unit in enumerate(p.units)]

    def derivatives(self, t, x, u):
        return m.vector(*[d for term in self._terms(x, u) for d in term[2]])

    def output(self, name, t, x, u):
        if name == "pressures":
            ps = self.params.hydraulics.supply_pressure_Pa
            return m.vector(*[x[self.n * i + j] * ps for i in range(3) for j in (0, 1)])
        terms = self._terms(x, u)
        j = 0 if name == "piston_force" else 1
        return m.vector(terms[0][j] + terms[1][j] + terms[2][j])


def make_actuator_block(params: Actuator, path: str = "actuator") -> Block:
    """The Block of an actuator variant, after checking its parameters
    (InputError names ``path``)."""
    if isinstance(params, IdealServo):
        params.check(path)
        return IdealServoBlock(params)
    if isinstance(params, HydraulicPcu):
        params.check(path)
        return HydraulicPcuBlock(params)
    if isinstance(params, ThreeHydraulicPcus):
        params.check(path)
        return ThreeHydraulicPcusBlock(params)
    raise InputError(path, f"unknown actuator variant {type(params).__name__}")


__all__ = ["Actuator", "HydraulicPcu", "HydraulicPcuBlock", "IdealServo", "LoadLimiter",
           "NoValveFriction", "PcuHydraulics", "PcuUnit", "ThreeHydraulicPcus",
           "ThreeHydraulicPcusBlock", "ValveFriction", "ValveFrictionModel", "ValveStiction",
           "load_limiter_force", "make_actuator_block", "unit_terms", "valve_states"]
