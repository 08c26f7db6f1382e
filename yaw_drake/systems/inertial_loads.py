"""Inertial loads of the aircraft's motion on the linkage bodies (thesis sec. 4.2.5.8).

Each body of mass m with its c.g. at r from its joint feels the force m * g_app, with g_app
the apparent gravity at its station (``accelerations.StationAcceleration``, body axes x fwd,
y right, z down). In the linkage frame (x aft, y right, z up) that force is
F = m * (-g_x, g_y, -g_z); the generalized force is (r x F) . axis for a revolute joint and
F . axis for a slide. Only bodies whose c.g. is off their axis (or that slide) feel anything:
the pedal (c.g. below its pivot), the PCU piston (slides fore and aft) and the rudder (c.g. aft
of its hinge line). The c.g. offsets rotate with the joint angle.
"""
import numpy as np

from ..engine import mathfn as m
from ..engine.blocks import Block

# body, joint, joint axis in the linkage frame, index of its station in the stacked input
LOADED = (("pedal", "pedal_pivot", "y"), ("pcu_piston", "pcu_piston_slide", "x"),
          ("rudder", "rudder_hinge", "z"))


class LinkageInertialLoads(Block):
    """Inputs ``station_acceleration`` (9: g_app at the pedal, piston and rudder stations, body
    axes, m/s^2), ``pedal``, ``rudder`` (2: joint [q, qdot]). Outputs ``pedal_torque``,
    ``piston_force``, ``rudder_torque`` (1 each: generalized forces)."""

    def __init__(self, masses_kg: dict, com_offsets_m: dict):
        super().__init__(inputs={"station_acceleration": 9, "pedal": 2, "rudder": 2},
                         outputs={"pedal_torque": (1, True), "piston_force": (1, True),
                                  "rudder_torque": (1, True)})
        self.mass = {k: float(v) for k, v in masses_kg.items()}
        self.com = {k: np.asarray(v, dtype=float) for k, v in com_offsets_m.items()}

    def _force(self, u, i, body):
        g = u["station_acceleration"]
        mb = self.mass[body]
        return mb * -g[3 * i], mb * g[3 * i + 1], mb * -g[3 * i + 2]

    def output(self, name, t, x, u):
        if name == "piston_force":
            return m.vector(self._force(u, 1, "pcu_piston")[0])
        if name == "pedal_torque":
            fx, fy, fz = self._force(u, 0, "pedal")
            q = u["pedal"][0]
            r0 = self.com["pedal"]          # rotation about +y
            rx = r0[0] * m.cos(q) + r0[2] * m.sin(q)
            rz = -r0[0] * m.sin(q) + r0[2] * m.cos(q)
            return m.vector(rz * fx - rx * fz)
        fx, fy, fz = self._force(u, 2, "rudder")
        q = u["rudder"][0]
        r0 = self.com["rudder"]             # rotation about +z
        rx = r0[0] * m.cos(q) - r0[1] * m.sin(q)
        ry = r0[0] * m.sin(q) + r0[1] * m.cos(q)
        return m.vector(rx * fy - ry * fx)
