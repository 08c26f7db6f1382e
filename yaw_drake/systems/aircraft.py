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

Derivation of the cruise coefficients (documented in ``CRUISE_DERIVATIVES``): the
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
import math

import numpy as np
from pydrake.systems.primitives import LinearSystem

from ..errors import InputError, require, require_positive
from ..units import FOOT, G0, KNOT

STATE_NAMES = ["beta", "phi", "p", "psi", "r"]
INPUT_NAMES = ["aileron", "rudder", "side_gust"]
OUTPUT_NAMES = STATE_NAMES + ["ay_cg", "ay_sensor"]
_R_AIR = 287.05287  # J/(kg K), ISA
_GAMMA = 1.4


def isa(altitude_m: float):
    """ISA temperature (K), pressure (Pa), density (kg/m^3) up to 20 km."""
    require(-500.0 <= altitude_m <= 20000.0, "altitude_m", f"outside ISA 0-20 km: {altitude_m}")
    if altitude_m <= 11000.0:
        t = 288.15 - 0.0065 * altitude_m
        p = 101325.0 * (t / 288.15) ** (G0 / (0.0065 * _R_AIR))
    else:
        t = 216.65
        p = 22632.06 * math.exp(-G0 * (altitude_m - 11000.0) / (_R_AIR * t))
    return t, p, p / (_R_AIR * t)


def tas_from_cas(cas_m_per_s: float, altitude_m: float) -> float:
    """True airspeed (m/s) from calibrated airspeed, ISA, subsonic compressible flow."""
    a0 = math.sqrt(_GAMMA * _R_AIR * 288.15)
    t, p, _ = isa(altitude_m)
    qc = 101325.0 * ((1.0 + 0.2 * (cas_m_per_s / a0) ** 2) ** 3.5 - 1.0)
    mach = math.sqrt(5.0 * ((qc / p + 1.0) ** (2.0 / 7.0) - 1.0))
    return mach * math.sqrt(_GAMMA * _R_AIR * t)


@dc.dataclass
class StabilityDerivatives:
    """Non-dimensional lateral derivatives, per rad; p and r made non-dimensional by b/(2 U0).

    Defaults: the cruise set back-computed from the thesis' A and B (see the module
    docstring); ``source`` of each value is in the comment.
    """
    C_y_beta: float = -1.169   # from A[beta,beta] = -0.14 (legible)
    C_y_p: float = 0.0         # from A[beta,p] = 0 (legible)
    C_y_r: float = 1.857       # from A[beta,r] = -0.99 (legible) = C_y_r term - 1;
                               # large, see docstring
    C_y_da: float = 0.03649    # from B[beta,aileron] = 0.00437 (legible)
    C_y_dr: float = 0.2714     # from B[beta,rudder] = 0.0325 (legible)
    C_l_beta: float = -0.1435  # solved: L_beta = -12.51 1/s^2 (illegible in the OCR)
    C_l_p: float = -0.6097     # from A[p,p] = -2.39 (legible)
    C_l_r: float = 0.6760      # solved: L_r = 2.65 1/s (illegible); large, see docstring
    C_l_da: float = 0.1094     # from B[p,aileron] ~ 9.538 (partly legible)
    C_l_dr: float = 0.04427    # from B[p,rudder] ~ 3.86 (doubtful reading)
    C_n_beta: float = 0.07079  # solved: N_beta = 1.852 1/s^2 (illegible)
    C_n_p: float = -0.2109     # solved: N_p = -0.248 1/s (illegible)
    C_n_r: float = -0.1871     # from A[r,r] = -0.22 (legible)
    C_n_da: float = 0.002531   # from B[r,aileron] ~ 0.0662 (doubtful reading, sign as printed)
    C_n_dr: float = -0.1032    # from B[r,rudder] = -2.7 (legible)

    def check(self, path):
        """Flag nonsense (sign conventions of the module docstring)."""
        rules = [("C_y_beta", self.C_y_beta < 0, "must be < 0 (side force opposes sideslip)"),
                 ("C_l_p", self.C_l_p < 0, "must be < 0 (roll damping)"),
                 ("C_n_r", self.C_n_r < 0, "must be < 0 (yaw damping)"),
                 ("C_n_beta", self.C_n_beta > 0, "must be > 0 (weathercock stability)"),
                 ("C_l_beta", self.C_l_beta <= 0, "must be <= 0 (stable dihedral effect)"),
                 ("C_n_dr", self.C_n_dr < 0,
                  "must be < 0 (rudder trailing edge left yaws nose left)"),
                 ("C_y_dr", self.C_y_dr >= 0,
                  "must be >= 0 (rudder trailing edge left pushes the fin right)")]
        for name, ok, what in rules:
            require(ok, f"{path}.{name}", f"{what}, got {getattr(self, name)!r}")


@dc.dataclass
class FlightCondition:
    """Mass, inertia, geometry and flight state. Geometry and inertias are assumed (documented)."""
    altitude_m: float = 11278.0             # App. E.2 (36,000 ft)
    true_airspeed_m_per_s: float = 218.1    # App. E.2; g/U0 = 0.045 in A confirms it
                                            # (ISA Mach 0.74; thesis says 0.8)
    density_kg_per_m3: float = 0.0          # 0: ISA at altitude_m (0.3483 kg/m^3 at 11,278 m)
    mass_kg: float = 15321.9                # App. E.2 Table E.2, medium weight
    Ixx_kg_m2: float = 9.0e4                # assumed: radius of gyration 0.25 b/2, business jet
                                            # (Roskam Part V range)
    Izz_kg_m2: float = 3.0e5                # assumed: radius of gyration ~0.44 (b+l)/4
    Ixz_kg_m2: float = 0.0                  # assumed: principal stability axes
                                            # (the thesis' A has no coupling)
    wing_area_m2: float = 48.31             # assumed: Challenger-600-class business jet
    span_m: float = 19.61                   # assumed: same class
    theta0_rad: float = 0.0                 # assumed: level flight, stability axes
    sensor_station_m: list = dc.field(default_factory=lambda: [8.0, 0.0, -0.5])
    # ^ assumed pilot seat relative to c.g., body axes (x fwd, y right, z down), m

    def check(self, path):
        require_positive(self, path, "true_airspeed_m_per_s", "mass_kg", "Ixx_kg_m2", "Izz_kg_m2",
                         "wing_area_m2", "span_m")
        require_positive(self, path, "density_kg_per_m3", allow_zero=True)
        require(self.Ixz_kg_m2 ** 2 < self.Ixx_kg_m2 * self.Izz_kg_m2, f"{path}.Ixz_kg_m2",
                "Ixz^2 must be < Ixx*Izz")
        require(len(self.sensor_station_m) == 3, f"{path}.sensor_station_m", "needs [x, y, z] in m")

    def density(self) -> float:
        return self.density_kg_per_m3 if self.density_kg_per_m3 > 0 else isa(self.altitude_m)[2]

    def dynamic_pressure(self) -> float:
        return 0.5 * self.density() * self.true_airspeed_m_per_s ** 2


@dc.dataclass
class FlightCase:
    """A named flight case: condition + derivatives."""
    name: str = "cruise"
    description: str = ""
    condition: FlightCondition = dc.field(default_factory=FlightCondition)
    derivatives: StabilityDerivatives = dc.field(default_factory=StabilityDerivatives)

    def check(self, path):
        self.condition.check(f"{path}.condition")
        self.derivatives.check(f"{path}.derivatives")


_YAW_KICK_ALT = 15000.0 * FOOT
_CASES = {
    "cruise": FlightCase(
        "cruise",
        "36,000 ft, Mach 0.8 (App. E.2: 11,278 m, 218.1 m/s), medium weight; thesis A, B"),
    "yaw_kick": FlightCase(
        "yaw_kick", "275 KCAS at 15,000 ft ISA (sec. 5.2.2) = 175.6 m/s TAS (341 KTAS, M 0.545); "
        "same mass, geometry and non-dimensional derivatives as cruise (Mach effects neglected)",
        FlightCondition(altitude_m=_YAW_KICK_ALT,
                        true_airspeed_m_per_s=tas_from_cas(275.0 * KNOT, _YAW_KICK_ALT))),
}


def known_cases():
    return sorted(_CASES)


def flight_case(case_name: str) -> FlightCase:
    """The named flight case (a fresh copy).
    Unknown names raise InputError listing the known ones."""
    if case_name not in _CASES:
        raise InputError("flight_case", f"unknown flight case {case_name!r}; "
                                        f"known: {', '.join(known_cases())}")
    return dc.replace(_CASES[case_name])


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
