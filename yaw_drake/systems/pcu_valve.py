"""One PCU's control valve and actuator hydraulics: parameters and pure math.

The equations of thesis sec. 4.3.2 and App. C, written with ``mathfn`` so that
they work on floats and on symbolic expressions (``pcu.py`` wraps them in
Blocks). Notation (all SI):

* spool travel ``x_v = soft_clamp(feedback_gain * (x_in - x_a), +-valve_travel_m)``:
  the input link turns the error between the input point and the piston into
  spool travel (mechanical feedback, Fig. 3.11); the rate stops limit it
  (sec. 3.3.2), smoothly;
* four metering orifices (the Wheatstone bridge of Fig. 4.18 / C.1): P->A and
  B->R open for x_v > 0, P->B and A->R open for x_v < 0, each of area
  ``port_width_m * ramp(|x_v| - overlap_m) + null_leak_area_m2``; the spool/sleeve
  overlap is the dead band (sec. 4.3.2.1);
* turbulent orifice flow ``Q = Cd A sqrt(2 dp / rho)`` (Eqn. 24 / C.1), with
  ``m.signed_sqrt`` so its slope stays finite at dp = 0;
* chamber pressures from compressibility ``dp/dt = beta / V (sum Q - dV/dt)``
  (Eqn. 25 / C.4), V including the piston position;
* anti-cavitation check valves from return (sec. 3.3.2), relief valves to
  return, supply check valve, internal (laminar) leakage across the piston;
* piston force ``A (p_A - p_B)`` along +x_a (chamber A grows with x_a).

States are the chamber pressures divided by the supply pressure, so that an
error-controlled integrator weighs them like the metre-sized mechanical states.
"""

import dataclasses as dc
import typing

from ..engine import mathfn as m
from ..errors import require, require_positive
from ..units import IN3, INCH, LBF, LBF_S_PER_IN, PSI
from .friction import AdamsFriction, adams_bristle_rate, adams_friction


@dc.dataclass
class PcuHydraulics:
    """Control valve and actuator of ONE rudder PCU (thesis sec. 3.3, 4.3.2, App. C).

    The thesis quotes only supply and return pressures and the valve friction;
    the rest is assumed for a business-jet rudder PCU (each value says why).
    """
    supply_pressure_Pa: float = 3000.0 * PSI      # sec. 3.3.1: constant-pressure system, 3000 psi
    return_pressure_Pa: float = 100.0 * PSI       # sec. 3.3.2: return 75-160 psi; assumed 100 psi
    bulk_modulus_Pa: float = 1.0e9                # assumed effective:
                                                  # MIL-PRF-5606 ~1.5e9, less with hoses/air
    density_kg_per_m3: float = 850.0              # assumed: MIL-PRF-5606 hydraulic fluid
    discharge_coefficient: float = 0.61           # assumed: sharp-edged orifice,
                                                  # turbulent (sec. 4.3.2.1)
    piston_area_m2: float = 1.0 * INCH ** 2       # assumed, balanced piston: stall 2900 lbf per
                                                  # PCU, three PCUs ~4 kN*m at the 0.104 m horn
    stroke_m: float = 4.4 * INCH                  # assumed: +-30 deg rudder at 13.94 deg/in
                                                  # (App. E ratio3)
    dead_volume_m3: float = 0.5 * IN3             # assumed: per chamber, ports and passages
    feedback_gain: float = 0.14                   # assumed: spool m per m of error
                                                  # (input-link lever ratio), gives a ~0.04 s
                                                  # small-signal time constant
    valve_travel_m: float = 0.02 * INCH           # assumed: rate-stop spool travel (sec. 3.3.2)
    port_width_m: float = 1.2e-3                  # assumed: area gradient dA/dx_v, gives ~0.09 m/s
                                                  # (~50 deg/s rudder) no-load rate
    overlap_m: float = 0.0005 * INCH              # assumed: spool/sleeve overlap each side
                                                  # (dead band)
    null_leak_area_m2: float = 7.0e-9             # assumed: radial-clearance leak area per orifice,
                                                  # ~0.01 gpm null leakage
    piston_leakage_m3_per_s_Pa: float = 1.3e-14   # assumed: ~1 in^3/min across the piston at
                                                  # 3000 psi
    anti_cavitation_area_m2: float = 1.0e-5       # assumed: check valve from return to each chamber
    relief_pressure_Pa: float = 3650.0 * PSI      # assumed: thermal/overload relief at ~1.2 x
                                                  # supply
    relief_area_m2: float = 1.0e-5                # assumed
    bypass_area_m2: float = 2.0e-5                # assumed: bypass valve (sec. 3.3.2),
                                                  # open when the system is lost
    piston_damping_N_s_per_m: float = 1.0e4       # assumed: seal friction + support/structure
                                                  # damping. Needed: near null the bridge gives
                                                  # almost no damping (K_c ~ 1e-13 m^3/s/Pa),
                                                  # and the position loop (~25 1/s) around the
                                                  # ~400 rad/s oil-column mode is unstable without
                                                  # zeta_h >~ 0.03 (measured: 20 Hz +-0.4 deg limit
                                                  # cycle); this gives zeta_h ~ 0.1
    rate_stop_stiffness_N_per_m: float = 5.0e5    # assumed: input-link rate stop
                                                  # (BISTOP, sec. 4.3.2.2), at the spool
    flow_linear_dp_Pa: float = 1.0e4              # numerical: signed_sqrt linear below ~1.5 psi
    opening_width_m: float = 1.0e-6               # numerical: smoothing of the orifice opening
                                                  # ramps
    valve_relax_time_s: float = 0.01              # numerical: pressure relaxation of a lost unit

    def check(self, path):
        require_positive(self, path, "supply_pressure_Pa", "bulk_modulus_Pa", "density_kg_per_m3",
                         "discharge_coefficient", "piston_area_m2", "stroke_m", "dead_volume_m3",
                         "feedback_gain", "valve_travel_m", "port_width_m",
                         "anti_cavitation_area_m2", "relief_area_m2", "bypass_area_m2",
                         "flow_linear_dp_Pa", "opening_width_m", "valve_relax_time_s")
        require_positive(self, path, "return_pressure_Pa", "overlap_m", "null_leak_area_m2",
                         "piston_leakage_m3_per_s_Pa", "rate_stop_stiffness_N_per_m",
                         "piston_damping_N_s_per_m",
                         allow_zero=True)
        require(self.return_pressure_Pa < self.supply_pressure_Pa, f"{path}.return_pressure_Pa",
                f"must be below supply_pressure_Pa ({self.supply_pressure_Pa:g}), "
                f"got {self.return_pressure_Pa:g}")
        require(self.relief_pressure_Pa > self.supply_pressure_Pa, f"{path}.relief_pressure_Pa",
                f"must be above supply_pressure_Pa ({self.supply_pressure_Pa:g}), "
                f"got {self.relief_pressure_Pa:g}")
        require(self.overlap_m < self.valve_travel_m, f"{path}.overlap_m",
                f"must be below valve_travel_m ({self.valve_travel_m:g}), got {self.overlap_m:g}")

    # derived figures (floats, for reports and tests)
    def stall_force_N(self) -> float:
        """Force of one PCU with the valve wide open and the piston held (no flow)."""
        return self.piston_area_m2 * (self.supply_pressure_Pa - self.return_pressure_Pa)

    def no_load_rate_m_per_s(self, extra_damping_N_s_per_m: float = 0.0) -> float:
        """Piston speed at full valve opening and no external load (two orifices in series).

        Without damping v0 = Cd a sqrt((ps - pr) / rho) / A; the piston damping c takes
        the load pressure c v / A, so v^2 = v0^2 (1 - c v / F_stall): the positive root.
        ``extra_damping_N_s_per_m``: more damping on the piston (valve friction at the input).
        """
        a = self.port_width_m * (self.valve_travel_m - self.overlap_m) + self.null_leak_area_m2
        v0 = self.discharge_coefficient * a * (
            (self.supply_pressure_Pa - self.return_pressure_Pa) / self.density_kg_per_m3) ** 0.5 \
            / self.piston_area_m2
        b = (v0 * v0 * (self.piston_damping_N_s_per_m + extra_damping_N_s_per_m)
             / self.stall_force_N())
        return 0.5 * (-b + (b * b + 4.0 * v0 * v0) ** 0.5)


@dc.dataclass
class NoValveFriction:
    """No friction on the control valve (the null variant of ``actuator.friction``)."""

    def check(self, path):
        pass

    def without_stiction(self, keep_coulomb: bool):
        return self


@dc.dataclass
class ValveFriction:
    """Control-valve friction of one PCU (sec. 4.2.5.6: the PCU code's Coulomb and viscous terms),
    without a stick state: a tanh-regularized Coulomb force, an optional static peak decaying
    over the Stribeck velocity, and the viscous term. ``ValveStiction`` is the same friction
    with a stick state; ``NoValveFriction`` none. The three are the variants of ONE switch,
    ``actuator.friction`` (there is no other valve-friction path).

    The thesis does not say where the PCU code applies it. ``location`` "spool"
    (default) applies it to the spool travel rate, between spool and sleeve,
    reflected through the feedback gain (so ~feedback_gain^2 = 0.02 of it at the
    command point: "very low", sec. 4.2.5.6). "input" applies it to the valve-input
    error rate (x_cmd_dot - v_a, piston units), the reading of the linkage's
    ``friction.pcu_valve`` (use one of the two, not both). Measured in the linkage
    pedal release (3 s, RK3 1e-4): "spool" 10.3k steps, overshoot 1.0 deg; "input"
    25.4k steps, overshoot 9.1 deg (the rudder inertia drags the light input link
    through 3 x 4.4 kN*s/m); no valve friction 9.8k steps.
    """
    location: str = "spool"                       # "spool" or "input" (see above)
    coulomb_N: float = 0.9 * LBF                  # sec. 4.2.5.6: 0.9 lbf
    static_N: float = 0.9 * LBF                   # sec. 4.2.5.6 gives no breakaway peak: = coulomb
    viscous_N_s_per_m: float = 25.2 * LBF_S_PER_IN   # sec. 4.2.5.6: 25.2 lbf*s/in
    stribeck_velocity_m_per_s: float = 1.0e-3     # assumed: decay of the static peak, if any
    transition_velocity_m_per_s: float = 1.0e-4   # assumed: tanh regularization of sign(v)

    def check(self, path):
        require_positive(self, path, "coulomb_N", "static_N", "viscous_N_s_per_m", allow_zero=True)
        require_positive(self, path, "stribeck_velocity_m_per_s", "transition_velocity_m_per_s")
        _check_location(self, path)
        require(self.static_N >= self.coulomb_N, f"{path}.static_N",
                f"must be >= coulomb_N ({self.coulomb_N:g}), got {self.static_N:g}")

    def without_stiction(self, keep_coulomb: bool):
        """The static peak removed (Coulomb and viscous kept), or no friction."""
        return dc.replace(self, static_N=self.coulomb_N) if keep_coulomb else NoValveFriction()


def _check_location(f, path):
    require(f.location in ("input", "spool"), f"{path}.location",
            f"must be 'input' or 'spool', got {f.location!r}")


@dc.dataclass
class ValveStiction:
    """Control-valve friction with a stick state: thesis ch. 5's valve stiction (Table 5.4 factor
    F2, the static/dynamic ratio on the valve), in the ADAMS friction form of
    ``friction.AdamsFriction`` (stiction below the transition velocity, creep bounded by the
    maximum stiction deformation, breakaway at the static force, STEP to the dynamic force).

    ``static_N`` IS THE STATIC FRICTION ON THE CONTROL VALVE (N, per valve, at ``location``):
    the field ``valve_friction.static_N`` of the effect vocabulary. ``coulomb_N`` is the dynamic
    (Coulomb) friction, 0.9 lbf, and ``viscous_N_s_per_m`` 25.2 lbf*s/in: the PCU code's values
    (sec. 4.2.5.6). Assumed: they act between spool and sleeve (``location`` "spool", the
    spool's travel rate; the thesis does not say on which part: docs/thesis-notes.md,
    sec. 4.2.5.6), reflected through the feedback lever onto the input and the piston like
    ``ValveFriction``.
    Table 5.4's levels: static_N = 1.05 and 1.4 x coulomb_N (4.203 and 5.605 N).
    """
    location: str = "spool"                        # "spool" or "input" (as ValveFriction)
    static_N: float = 1.05 * 0.9 * LBF             # N; Table 5.4 low level: 1.05 x the dynamic
    coulomb_N: float = 0.9 * LBF                   # N; sec. 4.2.5.6: 0.9 lbf (dynamic friction)
    viscous_N_s_per_m: float = 25.2 * LBF_S_PER_IN   # sec. 4.2.5.6: 25.2 lbf*s/in
    transition_velocity_m_per_s: float = 0.4 * INCH  # sec. 5.3.2.1: 0.4 in/s, local (at the spool)
    max_stiction_deformation_m: float = 0.0002 * INCH  # sec. 5.3.2.1: 0.0002 in, local
    stiction_damping_N_s_per_m: float = 0.0        # assumed 0: the viscous term damps the
                                                   # bristle (~0.2 of critical for the input link
                                                   # seen there)
    effect: str = "all"                            # "all" or "sliding" (stiction off: Coulomb only)

    def check(self, path):
        _check_location(self, path)
        require_positive(self, path, "coulomb_N", "transition_velocity_m_per_s",
                         "max_stiction_deformation_m")
        require_positive(self, path, "viscous_N_s_per_m", "stiction_damping_N_s_per_m",
                         allow_zero=True)
        require(self.static_N >= self.coulomb_N, f"{path}.static_N",
                f"must be >= coulomb_N ({self.coulomb_N:g}), got {self.static_N:g}")
        self.as_adams().check(path)

    def as_adams(self):
        """The same friction as a ``friction.AdamsFriction`` (preload = coulomb_N)."""
        return AdamsFriction(mu_static=self.static_N / self.coulomb_N, mu_dynamic=1.0,
                             preload=self.coulomb_N,
                             transition_velocity=self.transition_velocity_m_per_s,
                             max_stiction_deformation=self.max_stiction_deformation_m,
                             stiction_damping=self.stiction_damping_N_s_per_m,
                             viscous=self.viscous_N_s_per_m, effect=self.effect)

    @property
    def has_state(self) -> bool:
        return self.effect != "sliding"

    def without_stiction(self, keep_coulomb: bool):
        """Stiction off: the sliding (Coulomb + viscous) part only, or no friction."""
        return dc.replace(self, effect="sliding") if keep_coulomb else NoValveFriction()


ValveFrictionModel = typing.Union[ValveFriction, ValveStiction, NoValveFriction]


def valve_friction_terms(f: ValveFrictionModel, v, w=0.0):
    """(force on the spool N, dw/dt or None) of a valve friction at velocity v (module doc of
    ``friction`` for w)."""
    if isinstance(f, ValveStiction) and f.has_state:
        return spool_friction(f, v, w), adams_bristle_rate(f.as_adams(), w, v)
    return spool_friction(f, v), None


# ---------------------------------------------------------------------------
def ramp(x, width):
    """Smooth max(x, 0) = width * log(1 + exp(x / width)) (``mathfn.soft_plus``)."""
    return m.soft_plus(x, width)


def soft_clamp(x, limit, width):
    """x limited to +-limit with smooth (soft_plus) corners of the given width."""
    return x - ramp(x - limit, width) + ramp(-x - limit, width)


def valve_opening(h: PcuHydraulics, x_in, x_a):
    """Spool travel x_v (m) from the input point and the piston, limited by the rate stops."""
    raw = h.feedback_gain * (x_in - x_a)
    return soft_clamp(raw, h.valve_travel_m, 0.02 * h.valve_travel_m)


def rate_stop_force(h: PcuHydraulics, x_in, x_a):
    """Force (N) of the rate stops on the spool side of the input link, opposing travel beyond."""
    raw = h.feedback_gain * (x_in - x_a)
    w = 0.02 * h.valve_travel_m
    beyond = ramp(raw - h.valve_travel_m, w) - ramp(-raw - h.valve_travel_m, w)
    return -h.rate_stop_stiffness_N_per_m * beyond


def orifice_areas(h: PcuHydraulics, x_v):
    """Areas (m^2) of the four metering orifices (a_PA, a_AR, a_PB, a_BR) at spool travel x_v."""
    w, eps, a0 = h.port_width_m, h.opening_width_m, h.null_leak_area_m2
    pos = w * ramp(x_v - h.overlap_m, eps) + a0
    neg = w * ramp(-x_v - h.overlap_m, eps) + a0
    return pos, neg, neg, pos


def orifice_flow(h: PcuHydraulics, area, dp):
    """Turbulent flow (m^3/s) through an orifice of ``area`` under
    dp = p_upstream - p_downstream."""
    # Q = Cd A sqrt(2 dp / rho) = Cd A sqrt(2 / rho) * signed_sqrt(dp)
    k = h.discharge_coefficient * area * (2.0 / h.density_kg_per_m3) ** 0.5
    return k * m.signed_sqrt(dp, h.flow_linear_dp_Pa)


def check_valve_flow(h: PcuHydraulics, area, dp):
    """Flow through a check valve that opens for dp > 0 (smooth; ~0 for dp < -few psi)."""
    dp_open = ramp(dp, h.flow_linear_dp_Pa)
    return orifice_flow(h, area, dp_open)


def chamber_volumes(h: PcuHydraulics, x_a):
    """Volumes (m^3) of chambers A (grows with x_a) and B, never below the dead volume / 2."""
    half = 0.5 * h.stroke_m * h.piston_area_m2
    v_min = 0.5 * h.dead_volume_m3
    va = m.max(h.dead_volume_m3 + half + h.piston_area_m2 * x_a, v_min)
    vb = m.max(h.dead_volume_m3 + half - h.piston_area_m2 * x_a, v_min)
    return va, vb


def chamber_flows(h: PcuHydraulics, x_v, p_a, p_b, supply_open=1.0):
    """Net flows (m^3/s) into chambers A and B through the bridge, valves and leakage.

    ``supply_open`` scales the supply side (1 healthy; the supply check valve
    blocks reverse flow into the supply line).
    """
    ps, pr = h.supply_pressure_Pa, h.return_pressure_Pa
    a_pa, a_ar, a_pb, a_br = orifice_areas(h, x_v)
    # supply orifices: bidirectional orifice in series with the supply check valve (forward only)
    chk_a = 0.5 * (1.0 + m.tanh((ps - p_a) / h.flow_linear_dp_Pa))
    chk_b = 0.5 * (1.0 + m.tanh((ps - p_b) / h.flow_linear_dp_Pa))
    q_pa = supply_open * chk_a * orifice_flow(h, a_pa, ps - p_a)
    q_pb = supply_open * chk_b * orifice_flow(h, a_pb, ps - p_b)
    q_ar = orifice_flow(h, a_ar, p_a - pr)
    q_br = orifice_flow(h, a_br, p_b - pr)
    q_leak = h.piston_leakage_m3_per_s_Pa * (p_a - p_b)
    ac_a = check_valve_flow(h, h.anti_cavitation_area_m2, pr - p_a)
    ac_b = check_valve_flow(h, h.anti_cavitation_area_m2, pr - p_b)
    rl_a = check_valve_flow(h, h.relief_area_m2, p_a - h.relief_pressure_Pa)
    rl_b = check_valve_flow(h, h.relief_area_m2, p_b - h.relief_pressure_Pa)
    qa = q_pa - q_ar - q_leak + ac_a - rl_a
    qb = q_pb - q_br + q_leak + ac_b - rl_b
    return qa, qb


def pressure_rates(h: PcuHydraulics, x_v, p_a, p_b, x_a, v_a):
    """dp_A/dt, dp_B/dt (Pa/s) from compressibility: beta / V * (Q_in - dV/dt)."""
    qa, qb = chamber_flows(h, x_v, p_a, p_b)
    va, vb = chamber_volumes(h, x_a)
    area = h.piston_area_m2
    return (h.bulk_modulus_Pa / va * (qa - area * v_a),
            h.bulk_modulus_Pa / vb * (qb + area * v_a))


def bypass_force(h: PcuHydraulics, v_a):
    """Damping force (N) of a lost unit: chamber flow A*v through the open bypass orifice."""
    k = h.discharge_coefficient * h.bypass_area_m2
    q = h.piston_area_m2 * v_a
    dp = 0.5 * h.density_kg_per_m3 * q * m.abs(q) / (k * k)
    return -h.piston_area_m2 * dp


def spool_friction(f: ValveFrictionModel, v_spool, w=0.0):
    """Friction force (N) on the spool, opposing its velocity relative to the sleeve (``w``: the
    bristle state of ``ValveStiction``, scaled as in ``friction.AdamsFriction``)."""
    if isinstance(f, NoValveFriction):
        return 0.0 * v_spool
    if isinstance(f, ValveStiction):
        return -adams_friction(f.as_adams(), w, v_spool)
    peak = f.coulomb_N + (f.static_N - f.coulomb_N) * m.exp(
        -(v_spool / f.stribeck_velocity_m_per_s) ** 2)
    return -(peak * m.smooth_sign(v_spool, f.transition_velocity_m_per_s)
             + f.viscous_N_s_per_m * v_spool)
