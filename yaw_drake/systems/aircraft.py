"""Lateral-directional aircraft model (thesis sec. 2.1.3.4, App. E.4) as a Drake ``LinearSystem``.

State x = [beta, phi, p, psi, r] (rad, rad, rad/s, rad, rad/s): sideslip, bank angle,
roll rate, heading, yaw rate (stability axes, small perturbations about straight and
level flight).
Input u = [aileron (rad), rudder (rad), side_gust (m/s)]. Rudder positive = trailing
edge left (the linkage convention, thesis 4.2.4.4), which gives nose-left yaw
(C_n_dr < 0) and a side force to the right (C_y_dr > 0). The side gust v_g is the air
velocity along body +y (to the right); the aerodynamic sideslip is beta - v_g / U0
(gust gradients / rotational gusts are neglected).
Output y = [beta, phi, p, psi, r, ay_cg, ay_sensor]: the state, then the lateral
specific force (what an accelerometer reads, m/s^2, +y right) at the c.g. and at the
sensor station ``FlightCondition.sensor_station_m``:
    ay_cg = U0 * (beta_dot + r) - g cos(theta0) phi = Y / m,
    ay_sensor = ay_cg + x_s r_dot - z_s p_dot   (omega x (omega x r) is 2nd order).

The matrices are built from non-dimensional stability derivatives and a flight
condition, as the thesis' Excel worksheet did (App. E.4):
    Y_beta = q S C_y_beta / (m U0),  beta row r term = q S b C_y_r / (2 m U0^2) - 1,
    L_beta = q S b C_l_beta / Ixx,   L_p = q S b^2 C_l_p / (2 U0 Ixx), ...
with the product of inertia folded in (primed derivatives; Ixz = 0 by default).

The flight cases (condition and derivatives, every value with its source) are YAML
files, read by ``flight_cases.py``: the built-in cruise and yaw_kick in
yaw_drake/data/flight_cases, or a user's (docs/flight-cases.md).

Derivation of the cruise coefficients (yaw_drake/data/flight_cases/cruise.yaml): the
legible entries of the thesis' A (Y_beta -0.14, g/U0 0.045, -0.99, L_p -2.39,
N_r -0.22) and B were converted with the assumed geometry below. L_beta, L_r,
N_beta, N_p are illegible in the OCR; they were solved numerically so that A has
the published eigenvalues 0, +0.0118 (spiral; fixed by the trace), -2.6458,
-0.0580 +/- 1.7618i, picking from the one-parameter family of solutions the branch
with stable dihedral (L_beta < 0), N_beta > 0 and small N_p (values
L_beta = -12.51, L_r = 2.65, N_beta = 1.852, N_p = -0.248 1/s^2 or 1/s). Note: no
solution with a positive (unstable) spiral root has a small L_r: the spiral
instability the thesis reports needs L_r * N_beta > L_beta * N_r + 2.16, hence
C_l_r ~ 0.68, about twice a usual value. The thesis itself says its spiral
instability "is exaggerated ... due to some approximations in the aerodynamic
coefficients" (sec. 2.1.3.4); C_y_r = 1.86 (from the -0.99) is large for the same reason.
"""

import dataclasses as dc
import logging
import math

import numpy as np
from pydrake.systems.primitives import LinearSystem

from ..engine.linearize import zeta_wn
from ..errors import require
from ..units import FOOT, G0, KNOT
from .flight_cases import (FlightCase, FlightCondition, StabilityDerivatives,  # noqa: F401
                           cas_from_tas, isa, known_cases, read_case, speed_of_sound,
                           tas_from_cas)
# ^ FlightCondition, isa, tas_from_cas and known_cases: re-exported, the flight case's API

log = logging.getLogger(__name__)

STATE_NAMES = ["beta", "phi", "p", "psi", "r"]
INPUT_NAMES = ["aileron", "rudder", "side_gust"]
OUTPUT_NAMES = STATE_NAMES + ["ay_cg", "ay_sensor"]


def flight_case(value: str, where: str = "flight_case") -> FlightCase:
    """The flight case ``value`` (a fresh copy): a built-in name (``known_cases()``: cruise,
    yaw_kick) or the path of a flight-case YAML file (docs/flight-cases.md; relative: to the
    current folder). The first time a file is read in a process, its airspeed, altitude, mass
    and lateral modes are logged at INFO, to compare with what one knows of the aircraft.
    Unknown names, missing or bad files raise InputError (naming ``where``, or the file and
    the key)."""
    case, first = read_case(value, where)
    if first:
        for line in summary_lines(case_summary(case)):
            log.info("%s", line)
        for name, rule in case.derivatives.violations():
            log.warning("flight case %s: derivatives.%s %s, got %g: the model refuses it "
                        "unless allow_unstable", case.name, name, rule,
                        getattr(case.derivatives, name))
    return case


def case_summary(case: FlightCase) -> dict:
    """What a user checks a flight case by: its airspeeds, altitude, mass, inertias and the
    lateral modes of its A matrix (``lateral_modes``; ``modes`` None when the eigenvalues are
    not 3 real ones and a complex pair). Times in s, frequencies in rad/s and Hz."""
    fc = case.condition
    A = dimensional_matrices(case)[0]
    ev = sorted(np.linalg.eigvals(A), key=lambda e: (e.real, e.imag))
    tas, alt, rho = fc.true_airspeed_m_per_s, fc.altitude_m, fc.density()
    out = {"name": case.name, "description": case.description, "file": case.file,
           "true_airspeed_m_per_s": tas, "true_airspeed_kt": tas / KNOT,
           "calibrated_airspeed_kt": cas_from_tas(tas, alt) / KNOT,
           "equivalent_airspeed_kt": tas * math.sqrt(rho / isa(0.0)[2]) / KNOT,
           "mach": tas / speed_of_sound(alt), "dynamic_pressure_Pa": fc.dynamic_pressure(),
           "altitude_m": alt, "altitude_ft": alt / FOOT, "density_kg_per_m3": rho,
           "mass_kg": fc.mass_kg, "Ixx_kg_m2": fc.Ixx_kg_m2, "Izz_kg_m2": fc.Izz_kg_m2,
           "Ixz_kg_m2": fc.Ixz_kg_m2, "eigenvalues": [[float(e.real), float(e.imag)] for e in ev],
           "modes": None,
           "sign_rules_broken": [f"{n} {rule}" for n, rule in case.derivatives.violations()]}
    try:
        modes = lateral_modes(A)
    except ValueError:
        return out
    dr = modes["dutch_roll"]
    zeta, wn = zeta_wn(dr)
    spiral, roll = modes["spiral"], modes["roll"]
    out["modes"] = {
        "dutch_roll": {"eigenvalue": [dr.real, dr.imag], "natural_frequency_rad_per_s": wn,
                       "natural_frequency_hz": wn / (2 * math.pi), "damping_ratio": zeta,
                       "period_s": 2 * math.pi / dr.imag},
        "roll": {"eigenvalue": roll, "time_constant_s": -1.0 / roll if roll < 0 else None},
        "spiral": {"eigenvalue": spiral,
                   "time_constant_s": -1.0 / spiral if spiral < 0 else None,
                   "time_to_double_s": math.log(2.0) / spiral if spiral > 0 else None},
        "heading": modes["heading"]}
    return out


def summary_lines(s: dict) -> list:
    """``case_summary`` as the lines a person reads (what loading a case logs)."""
    lines = [f"flight case {s['name']} ({s['file']}): TAS {s['true_airspeed_m_per_s']:.1f} m/s "
             f"({s['true_airspeed_kt']:.1f} kt, CAS {s['calibrated_airspeed_kt']:.1f} kt, "
             f"EAS {s['equivalent_airspeed_kt']:.1f} kt, Mach {s['mach']:.3f}), altitude "
             f"{s['altitude_m']:.0f} m ({s['altitude_ft']:.0f} ft), mass {s['mass_kg']:.0f} kg, "
             f"q {s['dynamic_pressure_Pa']:.0f} Pa"]
    m = s["modes"]
    if m is None:
        ev = ", ".join(f"{re_:.4g}{im:+.4g}i" for re_, im in s["eigenvalues"])
        return lines + [f"  lateral modes not separable (not 3 real eigenvalues and a complex "
                        f"pair): {ev}"]
    dr, roll, sp = m["dutch_roll"], m["roll"], m["spiral"]
    lines.append(f"  Dutch roll: natural frequency {dr['natural_frequency_rad_per_s']:.3f} rad/s "
                 f"({dr['natural_frequency_hz']:.3f} Hz), damping ratio "
                 f"{dr['damping_ratio']:.3f}, period {dr['period_s']:.2f} s")
    lines.append("  roll mode: " + (f"time constant {roll['time_constant_s']:.3f} s"
                                    if roll["time_constant_s"] else
                                    f"unstable ({roll['eigenvalue']:.4g} 1/s)"))
    lines.append("  spiral mode: " + (
        f"time constant {sp['time_constant_s']:.1f} s (convergent)" if sp["time_constant_s"]
        else f"divergent, time to double {sp['time_to_double_s']:.1f} s"
        if sp["time_to_double_s"] else "neutral"))
    return lines


def dimensional_matrices(case: FlightCase):
    """(A 5x5, B 5x3, C 7x5, D 7x3) of the module docstring, from a FlightCase."""
    fc, d = case.condition, case.derivatives
    u0, m_, b, s = fc.true_airspeed_m_per_s, fc.mass_kg, fc.span_m, fc.wing_area_m2
    qs = fc.dynamic_pressure() * s
    ixx, izz, ixz = fc.Ixx_kg_m2, fc.Izz_kg_m2, fc.Ixz_kg_m2
    rate = b / (2.0 * u0)   # non-dimensionalization of p, r
    # side-force row (per unit of beta, p, r, controls), 1/s
    y = np.array([d.C_y_beta, d.C_y_p * rate, d.C_y_r * rate, d.C_y_da, d.C_y_dr]) * qs / (m_ * u0)
    l_ = np.array([d.C_l_beta, d.C_l_p * rate, d.C_l_r * rate, d.C_l_da, d.C_l_dr]) * qs * b / ixx
    n_ = np.array([d.C_n_beta, d.C_n_p * rate, d.C_n_r * rate, d.C_n_da, d.C_n_dr]) * qs * b / izz
    den = 1.0 - ixz ** 2 / (ixx * izz)
    lp = (l_ + ixz / ixx * n_) / den     # primed derivatives
    np_ = (n_ + ixz / izz * l_) / den
    g_u = G0 * math.cos(fc.theta0_rad) / u0
    A = np.zeros((5, 5))
    A[0] = [y[0], g_u, y[1], 0.0, y[2] - 1.0]
    A[1, 2] = 1.0
    A[2] = [lp[0], 0.0, lp[1], 0.0, lp[2]]
    A[3, 4] = 1.0
    A[4] = [np_[0], 0.0, np_[1], 0.0, np_[2]]
    B = np.zeros((5, 3))
    B[0, :2], B[2, :2], B[4, :2] = y[3:], lp[3:], np_[3:]
    B[:, 2] = -A[:, 0] / u0          # the beta column is all aerodynamic: sideslip beta - v_g / U0
    C = np.zeros((7, 5))
    D = np.zeros((7, 3))
    C[:5] = np.eye(5)
    # ay_cg = U0 (beta_dot + r) - g cos(theta0) phi
    C[5] = u0 * A[0] + u0 * np.eye(5)[4] - G0 * math.cos(fc.theta0_rad) * np.eye(5)[1]
    D[5] = u0 * B[0]
    xs, _, zs = (float(v) for v in fc.sensor_station_m)
    C[6] = C[5] + xs * A[4] - zs * A[2]
    D[6] = D[5] + xs * B[4] - zs * B[2]
    return A, B, C, D


def lateral_modes(A):
    """Dict heading, spiral, roll (floats) and dutch_roll (complex, imag > 0) of a 5x5 A."""
    ev = np.linalg.eigvals(np.asarray(A, dtype=float))
    cplx = [e for e in ev if e.imag > 1e-9]
    real = sorted((e.real for e in ev if abs(e.imag) <= 1e-9), key=abs)
    if len(cplx) != 1 or len(real) != 3:
        raise ValueError(f"expected 3 real and one complex pair of eigenvalues, got {ev}")
    heading, spiral, roll = real[0], real[1], real[2]
    return {"heading": heading, "spiral": spiral, "roll": roll, "dutch_roll": complex(cplx[0])}


def check_modes(A, where: str, allow_unstable: bool = False):
    """Flag an unstable Dutch roll or roll mode, or a fast spiral divergence, as InputError."""
    if allow_unstable:
        return
    modes = lateral_modes(A)
    dr = modes["dutch_roll"]
    require(dr.real < 0, where, f"Dutch roll unstable (eigenvalue {dr:.4g}); "
                                "pass allow_unstable=True to simulate anyway")
    require(modes["roll"] < 0, where, f"roll mode unstable ({modes['roll']:.4g})")
    require(modes["spiral"] < 0.05, where,
            f"spiral divergence too fast ({modes['spiral']:.4g} 1/s, doubling in < 14 s)")


def build_aircraft(case: FlightCase, allow_unstable: bool = False) -> LinearSystem:
    """A LinearSystem for a FlightCase (see module docstring for ports), with sanity checks."""
    if not allow_unstable:
        case.check(f"flight_case[{case.name}]")
    A, B, C, D = dimensional_matrices(case)
    require(np.all(np.isfinite(A)) and np.all(np.isfinite(B)), f"flight_case[{case.name}]",
            "non-finite matrices")
    check_modes(A, f"flight_case[{case.name}]", allow_unstable)
    sys_ = LinearSystem(A, B, C, D)
    sys_.set_name(f"aircraft_{case.name}")
    return sys_


def with_derivative_factors(case: FlightCase, factors: dict,
                            path: str = "aircraft_derivative_factors") -> FlightCase:
    """The case with its stability derivatives multiplied by ``factors`` (name -> factor)."""
    known = [f.name for f in dc.fields(StabilityDerivatives)]
    for name, k in (factors or {}).items():
        require(name in known, f"{path}.{name}", f"unknown derivative; known: {', '.join(known)}")
        require(isinstance(k, (int, float)) and math.isfinite(k), f"{path}.{name}",
                f"must be a finite number, got {k!r}")
    if not factors:
        return case
    d = dc.replace(case.derivatives, **{n: getattr(case.derivatives, n) * float(k)
                                        for n, k in factors.items()})
    return dc.replace(case, derivatives=d)


def make_aircraft(case_name: str, allow_unstable: bool = False, derivative_factors: dict = None) \
        -> LinearSystem:
    """The aircraft LinearSystem of a named flight case ('cruise', 'yaw_kick'), its derivatives
    multiplied by ``derivative_factors`` (name -> factor; a tolerance or a model error)."""
    return build_aircraft(with_derivative_factors(flight_case(case_name), derivative_factors),
                          allow_unstable)
