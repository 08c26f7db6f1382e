"""Friction on one joint or connection: ADAMS-style stiction, LuGre, or none.

Every variant is a Block with the same ports:

* input ``motion`` (2): [position, velocity] of the joint or connection
  (m, m/s on a slide; rad, rad/s on a revolute joint);
* output ``force`` (1): the friction force (N) or torque (N*m) acting ON the
  moving part, i.e. opposing its velocity (feedthrough: it depends on the
  velocity through the bristle rate).

The same parameter fields serve a slide or a revolute joint: the unit follows
the joint (a "force" field is N on a slide, N*m on a revolute joint; a
"velocity" field is m/s or rad/s; a "deformation" field is m or rad).

Variants (YAML tags ``!NullFriction``, ``!AdamsFriction``, ``!LuGreFriction``):

* ``NullFriction``: no friction, no state, outputs 0.
* ``AdamsFriction``: the ADAMS joint friction the thesis used (sec. 4.3.4.2,
  Fig. 4.28) in the three regimes MSC Adams documents for it (FRICTION statement,
  "Friction Regime Determination"): dynamic friction mu_d above 1.5 v_s; between v_s and
  1.5 v_s a STEP from mu_s to mu_d; below v_s static friction, "computed using the joint
  creep, joint velocity and mu_s", the creep being at most the maximum stiction deformation
  d_max ("the maximum displacement that can occur in a joint once the frictional force in
  the joint enters the stiction regime"), all times a constant preload N (cable friction is
  a preload, sec. 4.2.5.6). The creep is an elasto-plastic bristle z (Dupont et al. 2002):
      F_stick = F_s sat(z / z_sat + c_b dz/dt / k_0),
  sat linear while purely elastic (|z| <= elastic_fraction z_sat), then a parabola to 1 with
  zero slope at z_sat (``saturate``), so |F_stick| <= F_s and the static force is reached
  at z = z_sat, with a flat top: the
  force meets F_s before the mass gets near v_s, whatever the loading rate (breakaway at
  the static force; the earlier form, whose bristle force was blended out from |v| = v_s
  on, broke away at 0.992 N of 1 N on the sec. 4.4.2 rig and gave a 4.4 % short stick-slip
  period). Purely elastic below |z| = elastic_fraction z_sat; above, a share
  alpha = STEP(|z| / z_sat, elastic_fraction, 0, 1 + PLASTIC_BAND, 1) of the outward motion
  is plastic creep (the pre-sliding hysteresis of Fig. 4.32). z_sat = d_max / (1 + P) with
  P the plastic creep accumulated on the way to z_sat, so that the joint has crept exactly
  d_max (elastic z_sat plus plastic P z_sat) when it breaks away; below the static force it
  stays within d_max. The regimes are blended by the ADAMS STEP share
  beta(|v|) (1 below v_s, 0 above 1.5 v_s):
      dz/dt = beta [v - alpha max(v sgn z, 0) sgn z] + (1 - beta) (sgn(v) z_sat - z) / tau
      F     = (mu(v) / mu_s) [beta F_stick + (1 - beta) F_s sgn(v)] + b v
  with mu(v) = STEP(|v|, v_s, mu_s, 1.5 v_s, mu_d). In slip the bristle only follows
  sgn(v) z_sat at the slow rate 1/tau (tau = z_sat / 1.5 v_s), instead of the stiff plastic
  rate |v| / z_sat that makes LuGre-type models expensive to integrate; in steady slip
  F = mu_d N sgn(v) exactly. The state is scaled, w = z / z_sat, so that error control
  sees it at order 1. ``effect: sliding`` (ADAMS' EFFECT=SLIDING, stiction excluded): no
  state, F = mu_d N sat(v / v_s) + b v, the Coulomb friction alone (the null variant of
  stiction, used by the ch. 5 "without" twin).
* ``LuGreFriction``: Canudas de Wit et al. (1995), thesis App. E.3 (Eqn.
  E.7-E.10), written with g(v) as a force: g(v) = a0 + a1 exp(-(v/vs)^2),
      dz/dt = v - sigma0 |v| z / g(v),   F = sigma0 z + sigma1 dz/dt + sigma2 v,
  steady state F = g(v) sgn(v) + sigma2 v (the Stribeck curve). The thesis
  writes g as a deflection; with g in force units the deflection is g/sigma0.
"""

import dataclasses as dc
import functools
import math
import typing

import numpy as np

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import InputError, require, require_positive


@dc.dataclass
class NullFriction:
    """No friction (the null variant: same ports, force 0)."""

    def check(self, path):
        pass


@dc.dataclass
class AdamsFriction:
    """ADAMS-style friction (thesis sec. 4.3.4.2); defaults: the sec. 4.4.2 rig."""
    mu_static: float = 1.0                    # -; sec. 4.4.2: static friction 1 N on a 1 N preload
    mu_dynamic: float = 0.9                   # -; sec. 4.4.2: dynamic friction 0.9 N
    preload: float = 1.0                      # N (N*m on a revolute joint: normal load times
                                              # friction arm); constant normal load, sec. 4.2.5.6
                                              # (cable friction as preload)
    transition_velocity: float = 1.0e-4       # m/s (rad/s); sec. 4.4.2: 0.1 mm/s
    max_stiction_deformation: float = 1.0e-5  # m (rad); sec. 4.4.2: 0.01 mm,
                                              # the pre-sliding displacement
    stiction_damping: float = 200.0           # N*s/m (N*m*s/rad); assumed: about critical for the
                                              # sec. 4.4.2 rig (0.102 kg on k_b = 1e5 N/m);
                                              # for another joint use
                                              # critical_stiction_damping(params, inertia)
    elastic_fraction: float = 0.5             # -; assumed (Dupont 2002):
                                              # share of z_sat that is purely elastic
    viscous: float = 0.0                      # N*s/m (N*m*s/rad); e.g.
                                              # PCU valve 25.2 lbf*s/in (sec. 4.2.5.6)
    stiction_damping_ratio: float = 0.0       # -; > 0 (in the linkage): stiction_damping is set to
                                              # this fraction of critical for the joint's body
                                              # referred to the location (build.py),
                                              # following the bristle stiffness
    effect: str = "all"                       # ADAMS EFFECT: "all" (stiction and sliding) or
                                              # "sliding" (stiction excluded: Coulomb mu_d N
                                              # sat(v / v_s), no state)

    def check(self, path):
        require_positive(self, path, "mu_static", "mu_dynamic", "preload", "transition_velocity",
                         "max_stiction_deformation")
        require_positive(self, path, "stiction_damping", "viscous", "stiction_damping_ratio",
                         allow_zero=True)
        require(self.mu_static >= self.mu_dynamic, f"{path}.mu_static",
                f"static friction {self.mu_static} is below dynamic friction {self.mu_dynamic}")
        require(0.0 <= self.elastic_fraction < 1.0, f"{path}.elastic_fraction",
                f"must be in [0, 1), got {self.elastic_fraction}")
        require(self.effect in FRICTION_EFFECTS, f"{path}.effect",
                f"must be one of {', '.join(FRICTION_EFFECTS)}, got {self.effect!r}")

    @property
    def static_force(self):
        return self.mu_static * self.preload

    @property
    def dynamic_force(self):
        return self.mu_dynamic * self.preload

    @property
    def saturation_deformation(self):
        """z_sat (m or rad): the elastic bristle deflection at the static force; the plastic
        creep on the way there makes up the rest of max_stiction_deformation."""
        return self.max_stiction_deformation / (1.0 + plastic_creep(self.elastic_fraction))

    @property
    def stiction_stiffness(self):
        """k_0 (N/m or N*m/rad): the bristle's small-deflection stiffness, c F_s / z_sat with
        c = 2 / (1 + elastic_fraction) the initial slope of ``saturate``."""
        return (2.0 / (1.0 + self.elastic_fraction)) * self.static_force / \
            self.saturation_deformation


FRICTION_EFFECTS = ("all", "sliding")
PLASTIC_BAND = 0.25   # -; numerical: plastic creep is complete (alpha = 1) at 1.25 z_sat, beyond
                      # the force's flat top at z_sat, so the bristle reaches z_sat in finite
                      # travel at any loading rate slower than (1 - alpha(z_sat)) v_s = 0.26 v_s


def plastic_share(p_elastic_fraction, u):
    """alpha: the plastic share of outward bristle motion at |z| / z_sat = u (float or symbolic)."""
    return m.step(u, p_elastic_fraction, 0.0, 1.0 + PLASTIC_BAND, 1.0)


@functools.lru_cache(maxsize=32)
def plastic_creep(elastic_fraction: float) -> float:
    """P: plastic creep (in units of z_sat) accumulated while the bristle loads from 0 to z_sat,
    int_0^1 alpha / (1 - alpha) du (alpha < 1 on [0, 1] because PLASTIC_BAND > 0)."""
    u = np.linspace(elastic_fraction, 1.0, 20001)
    a = _step_array(u, elastic_fraction, 1.0 + PLASTIC_BAND)
    return float(np.trapezoid(a / (1.0 - a), u))


def _step_array(u, x0, x1):
    s = np.clip((u - x0) / (x1 - x0), 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def saturate(s, linear_to=0.5):
    """sat(s): odd, linear (slope c = 2 / (1 + a)) for |s| <= a = ``linear_to``, then a parabola
    to exactly 1 with zero slope at |s| = 1, and 1 beyond: C1, |sat| <= 1 (float or symbolic).
    The bristle is linear while purely elastic (a = elastic_fraction) and rounds off to the
    static force as plastic creep sets in."""
    a = float(linear_to)
    c = 2.0 / (1.0 + a)
    x = m.abs(s)
    top = 1.0 - c * (1.0 - m.min(x, 1.0)) ** 2 / (2.0 * (1.0 - a))
    return m.where(s >= 0.0, 1.0, -1.0) * m.where(x <= a, c * x, top)


@dc.dataclass
class LuGreFriction:
    """LuGre friction (App. E.3); defaults: Canudas de Wit et al. 1995 (the thesis' [E.1]),
    assumed because the thesis' OCR does not show its values."""
    sigma0: float = 1.0e5      # N/m (N*m/rad); bristle stiffness
    sigma1: float = 316.2      # N*s/m (N*m*s/rad); bristle damping, sqrt(1e5)
    sigma2: float = 0.4        # N*s/m (N*m*s/rad); viscous friction
    a0: float = 1.0            # N (N*m); Coulomb level, g(inf)
    a1: float = 0.5            # N (N*m); static minus Coulomb: g(0) = a0 + a1 = 1.5 N
    vs: float = 1.0e-3         # m/s (rad/s); Stribeck velocity

    def check(self, path):
        require_positive(self, path, "sigma0", "a0", "vs")
        require_positive(self, path, "sigma1", "sigma2", "a1", allow_zero=True)


Friction = typing.Union[NullFriction, AdamsFriction, LuGreFriction]


def adams_mu(p: AdamsFriction, v):
    """Friction coefficient at speed |v|: mu_s below v_s, mu_d above 1.5 v_s, STEP between."""
    vs = p.transition_velocity
    return m.step(m.abs(v), vs, p.mu_static, 1.5 * vs, p.mu_dynamic)


def adams_steady_force(p: AdamsFriction, v):
    """Steady-sliding friction magnitude with sign of v (N or N*m), viscous term included."""
    return adams_mu(p, v) * p.preload * m.where(v >= 0.0, 1.0, -1.0) + p.viscous * v


def lugre_g(p: LuGreFriction, v):
    """g(v) = a0 + a1 exp(-(v/vs)^2), in force units (App. E, Eqn. E.9)."""
    r = v / p.vs
    return p.a0 + p.a1 * m.exp(-r * r)


def lugre_steady_force(p: LuGreFriction, v):
    """Steady-state LuGre friction: g(v) sgn(v) + sigma2 v (the Stribeck curve)."""
    return lugre_g(p, v) * m.where(v >= 0.0, 1.0, -1.0) + p.sigma2 * v


def critical_stiction_damping(p: AdamsFriction, inertia: float) -> float:
    """Bristle damping (N*s/m or N*m*s/rad) critical for a mass (kg) or inertia (kg*m^2) on k_b."""
    return 2.0 * math.sqrt(p.stiction_stiffness * inertia)


class NullFrictionBlock(Block):
    """No friction. Input ``motion`` [q, qdot]; output ``force`` [0]."""

    def __init__(self, params: NullFriction = None):
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, False)})
        self.params = params or NullFriction()

    def output(self, name, t, x, u):
        return m.vector(0.0)


def adams_stiction_share(p: AdamsFriction, v):
    """beta: 1 in stiction (|v| < v_s), 0 in dynamic friction (|v| > 1.5 v_s), STEP between."""
    vs = p.transition_velocity
    return m.step(m.abs(v), vs, 1.0, 1.5 * vs, 0.0)


def adams_bristle_rate(p: AdamsFriction, w, v):
    """dw/dt (1/s) of the scaled bristle w = z / z_sat at slip velocity v (module doc)."""
    z_sat = p.saturation_deformation
    tau = z_sat / (1.5 * p.transition_velocity)   # slip relaxation: the plastic rate at 1.5 v_s
    sgn_w = m.where(w >= 0.0, 1.0, -1.0)
    alpha = plastic_share(p.elastic_fraction, m.abs(w))
    outward = m.max(v * sgn_w, 0.0)                 # speed loading the bristle further
    stick = (v - alpha * outward * sgn_w) / z_sat
    slip = (m.where(v >= 0.0, 1.0, -1.0) - w) / tau
    beta = adams_stiction_share(p, v)
    return beta * stick + (1.0 - beta) * slip


def adams_friction(p: AdamsFriction, w, v):
    """F (N or N*m) along v at scaled bristle w (ignored for ``effect: sliding``; module doc)."""
    if p.effect == "sliding":
        return p.dynamic_force * saturate(v / p.transition_velocity) + p.viscous * v
    damping_time = p.stiction_damping / p.stiction_stiffness   # c_b z_sat / k_0 per unit w
    beta = adams_stiction_share(p, v)
    stick = saturate(w + damping_time * adams_bristle_rate(p, w, v), p.elastic_fraction)
    sgn_v = m.where(v >= 0.0, 1.0, -1.0)
    return adams_mu(p, v) * p.preload * (beta * stick + (1.0 - beta) * sgn_v) + p.viscous * v


class AdamsFrictionBlock(Block):
    """ADAMS-style friction with an elasto-plastic stiction state ``w`` = z / z_sat (-).

    Input ``motion`` [q, qdot]; output ``force`` [-F] (opposing qdot). See module doc.
    ``effect: sliding``: no state, the Coulomb part only.
    """

    def __init__(self, params: AdamsFriction):
        self.sliding_only = params.effect == "sliding"
        n = 0 if self.sliding_only else 1
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, True)}, num_states=n,
                         initial_state=[0.0] * n, state_names=["w"][:n])
        self.params = params

    def derivatives(self, t, x, u):
        if self.sliding_only:
            return np.zeros(0)
        return m.vector(adams_bristle_rate(self.params, x[0], u["motion"][1]))

    def output(self, name, t, x, u):
        w = 0.0 if self.sliding_only else x[0]
        return m.vector(-adams_friction(self.params, w, u["motion"][1]))


class LuGreFrictionBlock(Block):
    """LuGre friction with the scaled bristle state ``w`` = sigma0 z / (a0 + a1) (-).

    Input ``motion`` [q, qdot]; output ``force`` [-F] (opposing qdot). See module doc.
    The scaling makes w of order 1 (|w| <= 1 in steady state) so that error control sees it.
    """

    def __init__(self, params: LuGreFriction):
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, True)}, num_states=1,
                         initial_state=[0.0], state_names=["w"])
        self.params = params
        self.z_ref = (params.a0 + params.a1) / params.sigma0    # m (rad) per unit w

    def bristle_rate(self, w, v):
        """dz/dt (m/s or rad/s) at scaled state w."""
        p = self.params
        return v - p.sigma0 * m.abs(v) * w * self.z_ref / lugre_g(p, v)

    def derivatives(self, t, x, u):
        return m.vector(self.bristle_rate(x[0], u["motion"][1]) / self.z_ref)

    def output(self, name, t, x, u):
        p = self.params
        v = u["motion"][1]
        f = p.sigma0 * self.z_ref * x[0] + p.sigma1 * self.bristle_rate(x[0], v) + p.sigma2 * v
        return m.vector(-f)


_BLOCKS = {NullFriction: NullFrictionBlock, AdamsFriction: AdamsFrictionBlock,
           LuGreFriction: LuGreFrictionBlock}


def make_friction_block(params: Friction, path: str = "friction") -> Block:
    """The Block for a friction variant, after checking its parameters (InputError naming path)."""
    cls = _BLOCKS.get(type(params))
    if cls is None:
        raise InputError(path, f"unknown friction variant {type(params).__name__}; "
                               f"expected one of {sorted(c.__name__ for c in _BLOCKS)}")
    params.check(path)
    return cls(params)
