"""Aerodynamic hinge moment on the rudder (thesis sec. 4.2.5.7, App. E.5).

    H = q S_r c_r (C_h(delta) + C_h_beta beta + C_h_rate delta_dot c_r / (2 V))      (N*m)
with C_h(delta) = C_h_delta delta, or a spline table in delta like the thesis' hinge
moment curves (natural cubic spline through the table, linear beyond its ends).
H is positive along the rudder's positive rotation (trailing edge left), so a
restoring moment has C_h_delta < 0. Positive sideslip (wind from the right) loads the
rudder trailing edge to the left: C_h_beta > 0 (= -C_h_alpha of the fin).
Dynamic pressure: from a named flight case (``flight_case``) or the ``dynamic_pressure_Pa``
value (ground tests: 0; a take-off case ~3.2 kPa, 140 kt at sea level).
"""

import dataclasses as dc
import typing

import numpy as np

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require, require_positive
from .aircraft import flight_case


@dc.dataclass
class NullHingeMoment:
    """No aerodynamic load (ground test, thesis' default rig)."""

    def check(self, path):
        pass


@dc.dataclass
class LinearHingeMoment:
    """Linear (or tabulated) rudder hinge moment. Coefficients assumed: typical plain rudder with
    a set-back hinge (Roskam Part VI ranges); the thesis' curves
    (from Flight Sciences) are illegible."""
    C_h_delta_per_rad: float = -0.50    # assumed
    C_h_beta_per_rad: float = 0.25      # assumed (= -C_h_alpha, fin angle of attack -beta)
    C_h_rate: float = 0.0               # per (delta_dot c_r / 2V); assumed 0
                                        # (aerodynamic damping neglected)
    rudder_area_m2: float = 2.6         # assumed: ~30 % of a 8.6 m^2 fin (Challenger-class)
    rudder_chord_m: float = 0.75        # assumed: mean rudder chord aft of the hinge line
    flight_case: str = ""               # '' : use dynamic_pressure_Pa;
                                        # else q and V of this flight case
    dynamic_pressure_Pa: float = 0.0    # used when flight_case is ''; 0 on the ground
    airspeed_m_per_s: float = 100.0     # for the rate term when flight_case is ''
    # optional spline: its abscissae, and C_h(delta) at those angles
    rudder_table_rad: typing.List[float] = dc.field(default_factory=list)
    C_h_table: typing.List[float] = dc.field(default_factory=list)

    def check(self, path):
        require_positive(self, path, "rudder_area_m2", "rudder_chord_m", "airspeed_m_per_s")
        require_positive(self, path, "dynamic_pressure_Pa", allow_zero=True)
        require(self.C_h_delta_per_rad <= 0, f"{path}.C_h_delta_per_rad",
                f"must be <= 0 (a positive value drives the rudder hard over), "
                f"got {self.C_h_delta_per_rad}")
        require(len(self.rudder_table_rad) == len(self.C_h_table), f"{path}.C_h_table",
                "needs as many values as rudder_table_rad")
        if self.flight_case:
            flight_case(self.flight_case)      # unknown names raise, listing the known ones
        if self.rudder_table_rad:
            require(len(self.rudder_table_rad) >= 3, f"{path}.rudder_table_rad",
                    "needs >= 3 points")
            require(bool(np.all(np.diff(self.rudder_table_rad) > 0)), f"{path}.rudder_table_rad",
                    "must be strictly increasing")

    def q_and_v(self):
        if not self.flight_case:
            return self.dynamic_pressure_Pa, self.airspeed_m_per_s
        fc = flight_case(self.flight_case).condition
        return fc.dynamic_pressure(), fc.true_airspeed_m_per_s


HingeMoment = typing.Union[NullHingeMoment, LinearHingeMoment]


def natural_spline(xs, ys):
    """Second derivatives M_i of the natural cubic spline through (xs, ys)."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    n = len(xs)
    h = np.diff(xs)
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    A[0, 0] = A[-1, -1] = 1.0
    for i in range(1, n - 1):
        A[i, i - 1:i + 2] = [h[i - 1], 2 * (h[i - 1] + h[i]), h[i]]
        rhs[i] = 6 * ((ys[i + 1] - ys[i]) / h[i] - (ys[i] - ys[i - 1]) / h[i - 1])
    return np.linalg.solve(A, rhs)


def spline_eval(xs, ys, M, x):
    """Natural cubic spline value at x (float or symbolic), linear extrapolation beyond the ends."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    n = len(xs)
    h = np.diff(xs)
    s0 = (ys[1] - ys[0]) / h[0] - h[0] * (2 * M[0] + M[1]) / 6
    sn = (ys[-1] - ys[-2]) / h[-1] + h[-1] * (M[-2] + 2 * M[-1]) / 6
    val = ys[-1] + sn * (x - xs[-1])                 # right extrapolation
    for i in range(n - 2, -1, -1):                   # segments, evaluated from the right
        a, b = xs[i + 1] - x, x - xs[i]
        seg = ((M[i] * a ** 3 + M[i + 1] * b ** 3) / (6 * h[i])
               + (ys[i] / h[i] - M[i] * h[i] / 6) * a
               + (ys[i + 1] / h[i] - M[i + 1] * h[i] / 6) * b)
        val = m.where(x < xs[i + 1], seg, val)
    return m.where(x < xs[0], ys[0] + s0 * (x - xs[0]), val)


def hinge_moment(p: HingeMoment, delta, delta_dot, beta):
    """Hinge moment (N*m, + along positive rudder rotation)."""
    if isinstance(p, NullHingeMoment):
        return 0.0 * delta
    q, v = p.q_and_v()
    if p.rudder_table_rad:
        M = getattr(p, "_M", None)
        if M is None:
            M = natural_spline(p.rudder_table_rad, p.C_h_table)
        ch = spline_eval(p.rudder_table_rad, p.C_h_table, M, delta)
    else:
        ch = p.C_h_delta_per_rad * delta
    ch = ch + p.C_h_beta_per_rad * beta + p.C_h_rate * delta_dot * p.rudder_chord_m / (2.0 * v)
    return q * p.rudder_area_m2 * p.rudder_chord_m * ch


class HingeMomentBlock(Block):
    """Inputs ``rudder``: [delta_r (rad), rate (rad/s)]; ``sideslip``: [beta (rad)].
    Output ``hinge_moment``: [N*m on the rudder joint, + along positive rudder rotation]."""

    def __init__(self, params: HingeMoment):
        params.check("hinge_moment")
        if isinstance(params, LinearHingeMoment) and params.rudder_table_rad:
            params._M = natural_spline(params.rudder_table_rad, params.C_h_table)
        self.params = params
        super().__init__(inputs={"rudder": 2, "sideslip": 1}, outputs={"hinge_moment": (1, True)})

    def output(self, name, t, x, u):
        d, dd = u["rudder"]
        return m.vector(hinge_moment(self.params, d, dd, u["sideslip"][0]))
