"""Aircraft body accelerations felt by the linkage bodies (thesis sec. 4.2.5.8, Eqn. 22).

Each linkage body sits at a station r (m, aircraft body axes x forward, y right,
z down, relative to the c.g.). The linkage frame is the aircraft, an accelerating and
rotating frame, so a body of mass m_b feels the field  g_app = g - a_station  (m/s^2):
the d'Alembert load per unit mass, equal to minus the specific force f_s at the station.
    f_s = f_cg + omega_dot x r + omega x (omega x r)           (Eqn. 22 generalized)
With the lateral model (yaw_drake.systems.aircraft): omega = [p, 0, r] (q = 0),
omega_dot = [p_dot, 0, r_dot], f_cg = [0, ay_cg, -g] (level 1 g flight; the lift
carries the weight, the lateral specific force comes from the aircraft's side force).
Variants (same ports):
* ``NoGravity``: g_app = 0 everywhere (thesis option 1);
* ``OneGDown``: g_app = [0, 0, +g] (thesis option 2, the same for every body);
* ``AircraftAccelerations``: the field above, from the aircraft's motion (option 3).
The thesis' Eqn. 22 also has 2 Q W - 2 R V transport terms; they are part of a_cg here
(ay_cg = U0 (beta_dot + r) already includes U0 r).

Block ``StationAcceleration``: inputs ``aircraft_output`` (7: the aircraft LinearSystem's
output [beta, phi, p, psi, r, ay_cg, ay_sensor]) and ``aircraft_input`` (3: [aileron,
rudder, side_gust]); it recomputes p_dot, r_dot = rows of A x + B u of the flight case.
Output ``station_acceleration`` (3 per station, stacked): g_app at each station, body axes.
"""

import dataclasses as dc
import typing


from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require
from ..units import G0
from .aircraft import dimensional_matrices, flight_case


@dc.dataclass
class NoGravity:
    """No gravity, no aircraft motion on the linkage (thesis gravity option 1)."""
    stations_m: typing.List[typing.List[float]] = dc.field(default_factory=list)

    def check(self, path):
        _check_stations(self, path)


@dc.dataclass
class OneGDown:
    """1 g down on every body (thesis gravity option 2)."""
    stations_m: typing.List[typing.List[float]] = dc.field(default_factory=list)

    def check(self, path):
        _check_stations(self, path)


@dc.dataclass
class AircraftAccelerations:
    """Station accelerations from the aircraft's motion (thesis gravity option 3, 'test data')."""
    flight_case: str = "yaw_kick"   # the flight case whose A, B give p_dot, r_dot
    stations_m: typing.List[typing.List[float]] = dc.field(default_factory=list)
    # ^ body-axes stations (m) of each linkage body relative to the c.g.;
    # the integrator supplies them

    def check(self, path):
        _check_stations(self, path)
        flight_case(self.flight_case)


Accelerations = typing.Union[NoGravity, OneGDown, AircraftAccelerations]


def _check_stations(p, path):
    for i, s in enumerate(p.stations_m):
        require(len(s) == 3, f"{path}.stations_m[{i}]", f"needs [x, y, z] in m, got {s!r}")


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def station_specific_force(f_cg, omega, omega_dot, r):
    """f_cg + omega_dot x r + omega x (omega x r) (m/s^2), each a 3-sequence (float or symbolic)."""
    t1 = _cross(omega_dot, r)
    t2 = _cross(omega, _cross(omega, r))
    return tuple(f_cg[i] + t1[i] + t2[i] for i in range(3))


def apparent_gravity(f_cg, omega, omega_dot, r):
    """The field a body at r feels in the aircraft frame: -(specific force at r)."""
    return tuple(-v for v in station_specific_force(f_cg, omega, omega_dot, r))


class StationAcceleration(Block):
    """Apparent gravity at each station; see module docstring for ports."""

    def __init__(self, params: Accelerations):
        params.check("accelerations")
        self.params = params
        self.stations = [tuple(float(v) for v in s) for s in params.stations_m]
        require(len(self.stations) >= 1, "accelerations.stations_m", "needs at least one station")
        if isinstance(params, AircraftAccelerations):
            self.A, self.B, _, _ = dimensional_matrices(flight_case(params.flight_case))
        super().__init__(inputs={"aircraft_output": 7, "aircraft_input": 3},
                         outputs={"station_acceleration": (3 * len(self.stations), True)})

    def output(self, name, t, x, u):
        n = len(self.stations)
        if isinstance(self.params, NoGravity):
            return m.vector(*([0.0] * (3 * n)))
        if isinstance(self.params, OneGDown):
            return m.vector(*([0.0, 0.0, G0] * n))
        y, uu = u["aircraft_output"], u["aircraft_input"]
        xs = [y[i] for i in range(5)]
        def row_dot(k):
            acc = 0.0
            for j in range(5):
                if self.A[k, j] != 0.0:
                    acc = acc + self.A[k, j] * xs[j]
            for j in range(3):
                if self.B[k, j] != 0.0:
                    acc = acc + self.B[k, j] * uu[j]
            return acc
        p, r = xs[2], xs[4]
        omega, omega_dot = (p, 0.0, r), (row_dot(2), 0.0, row_dot(4))
        f_cg = (0.0, y[5], -G0)
        out = []
        for s in self.stations:
            out.extend(apparent_gravity(f_cg, omega, omega_dot, s))
        return m.vector(*out)
