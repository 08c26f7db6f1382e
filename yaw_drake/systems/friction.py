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
  Fig. 4.28): mu_s below the stiction transition velocity v_s, mu_d above
  1.5 v_s, an ADAMS STEP in between, times a constant preload (cable friction
  is a preload, sec. 4.2.5.6). The stiction regime ("joint creep", max
  stiction deformation) is a continuous elasto-plastic bristle state z
  (Dupont et al. 2002): purely elastic, so a true stick with no drift, while
  |z| < elastic_fraction * z_ss; creep (plastic flow) beyond, saturating at
  the steady deflection z_ss(v) = F_ss(v) / k_b, where k_b = F_s / d_max makes
  the pre-sliding displacement reach d_max at the static force. As in ADAMS
  (Fig. 4.28, mu = (1 - beta) mu_dyn + beta mu_stiction), a STEP share
  beta(|v|) (1 below v_s, 0 above 1.5 v_s) blends the bristle force with the
  dynamic force:
      dz/dt = beta [v - alpha max(v sgn z, 0) z / z_ss] + (1 - beta) (sgn(v) z_ss - z) / tau
      F     = beta (k_b z + c_b dz/dt) + (1 - beta) mu(v) N sgn(v) + b v
  alpha rises from 0 to 1 by an ADAMS STEP of |z| / z_ss. In slip the bristle
  only follows sgn(v) z_ss at the slow rate 1/tau (tau = z_ss(1.5 v_s) / 1.5 v_s),
  instead of the stiff plastic rate |v| / z_ss that makes LuGre-type models
  expensive to integrate; in steady slip F = mu_d N sgn(v) exactly. The state is
  scaled, w = z / d_max, so that error control sees it at order 1.
* ``LuGreFriction``: Canudas de Wit et al. (1995), thesis App. E.3 (Eqn.
  E.7-E.10), written with g(v) as a force: g(v) = a0 + a1 exp(-(v/vs)^2),
      dz/dt = v - sigma0 |v| z / g(v),   F = sigma0 z + sigma1 dz/dt + sigma2 v,
  steady state F = g(v) sgn(v) + sigma2 v (the Stribeck curve). The thesis
  writes g as a deflection; with g in force units the deflection is g/sigma0.
"""

import dataclasses as dc
import math
import typing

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
    preload: float = 1.0                      # N (N*m on a revolute joint: normal load times friction arm);
                                              # constant normal load, sec. 4.2.5.6 (cable friction as preload)
    transition_velocity: float = 1.0e-4       # m/s (rad/s); sec. 4.4.2: 0.1 mm/s
    max_stiction_deformation: float = 1.0e-5  # m (rad); sec. 4.4.2: 0.01 mm, the pre-sliding displacement
    stiction_damping: float = 200.0           # N*s/m (N*m*s/rad); assumed: about critical for the sec. 4.4.2
                                              # rig (0.102 kg on k_b = 1e5 N/m); for another joint use
                                              # critical_stiction_damping(params, inertia)
    elastic_fraction: float = 0.5             # -; assumed (Dupont 2002): share of z_ss that is purely elastic
    viscous: float = 0.0                      # N*s/m (N*m*s/rad); e.g. PCU valve 25.2 lbf*s/in (sec. 4.2.5.6)

    def check(self, path):
        require_positive(self, path, "mu_static", "mu_dynamic", "preload", "transition_velocity",
                         "max_stiction_deformation")
        require_positive(self, path, "stiction_damping", "viscous", allow_zero=True)
        require(self.mu_static >= self.mu_dynamic, f"{path}.mu_static",
                f"static friction {self.mu_static} is below dynamic friction {self.mu_dynamic}")
        require(0.0 <= self.elastic_fraction < 1.0, f"{path}.elastic_fraction",
                f"must be in [0, 1), got {self.elastic_fraction}")

    @property
    def static_force(self):
        return self.mu_static * self.preload

    @property
    def dynamic_force(self):
        return self.mu_dynamic * self.preload

    @property
    def stiction_stiffness(self):
        """k_b (N/m or N*m/rad): the static force reached at the max stiction deformation."""
        return self.static_force / self.max_stiction_deformation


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


class AdamsFrictionBlock(Block):
    """ADAMS-style friction with an elasto-plastic stiction state ``w`` = z / d_max (-).

    Input ``motion`` [q, qdot]; output ``force`` [-F] (opposing qdot). See module doc.
    """

    def __init__(self, params: AdamsFriction):
        super().__init__(inputs={"motion": 2}, outputs={"force": (1, True)}, num_states=1,
                         initial_state=[0.0], state_names=["w"])
        self.params = params
        # slip-regime relaxation time of w: the plastic rate at |v| = 1.5 v_s, so the bristle
        # stiffness is continuous across the regimes and never stiffer than at 1.5 v_s
        self.tau = (params.mu_dynamic / params.mu_static * params.max_stiction_deformation
                    / (1.5 * params.transition_velocity))

    def stiction_share(self, v):
        """beta: 1 in stiction (|v| < v_s), 0 in dynamic friction (|v| > 1.5 v_s), STEP between."""
        vs = self.params.transition_velocity
        return m.step(m.abs(v), vs, 1.0, 1.5 * vs, 0.0)

    def bristle_rate(self, w, v):
        p = self.params
        d = p.max_stiction_deformation
        w_ss = adams_mu(p, v) / p.mu_static            # steady deflection / d_max
        alpha = m.step(m.abs(w) / w_ss, p.elastic_fraction, 0.0, 1.0, 1.0)
        toward = m.max(v * m.where(w >= 0.0, 1.0, -1.0), 0.0)   # speed loading the bristle further
        stick = (v - alpha * toward * w / w_ss) / d
        slip = (m.where(v >= 0.0, 1.0, -1.0) * w_ss - w) / self.tau
        beta = self.stiction_share(v)
        return beta * stick + (1.0 - beta) * slip

    def friction(self, w, v):
        """F (N or N*m) along v: beta (k_b z + c_b dz/dt) + (1 - beta) mu(v) N sgn(v) + b v."""
        p = self.params
        beta = self.stiction_share(v)
        bristle = p.static_force * w + p.stiction_damping * p.max_stiction_deformation * \
            self.bristle_rate(w, v)
        return beta * bristle + (1.0 - beta) * adams_mu(p, v) * p.preload * \
            m.where(v >= 0.0, 1.0, -1.0) + p.viscous * v

    def derivatives(self, t, x, u):
        return m.vector(self.bristle_rate(x[0], u["motion"][1]))

    def output(self, name, t, x, u):
        return m.vector(-self.friction(x[0], u["motion"][1]))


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
