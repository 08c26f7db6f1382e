"""Ideal rudder servo: the null variant of the PCU actuator family (see ``pcu.py``).

The piston follows the command with a first-order lag, enforced by a stiff
velocity servo on the piston:

    F = c_servo * ((x_cmd - x_a) / tau - v_a)

With ``c_servo`` large against the piston + rudder inertia referred to the
piston (~375 kg, ``pcu_bench.py``), v_a ~ (x_cmd - x_a) / tau: a first-order lag
of time constant ``tau``. The ports are those of every actuator variant:

* inputs ``command`` [x_cmd (m), x_cmd_dot (m/s)] (PCU input displacement in
  piston units) and ``piston`` [x_a (m), v_a (m/s)];
* outputs ``piston_force`` [N along +x_a], ``input_reaction`` [N on the command
  point: 0 here] and ``pressures`` [p_A, p_B (Pa): zeros here, so logs have the
  same columns as ``HydraulicPcu``].
"""

import dataclasses as dc

from ..engine import mathfn as m
from ..engine.blocks import Block
from ..errors import require_positive

PRESSURE_LOG_SIZE = 2   # chamber pressures logged by the lumped hydraulic PCU (p_A, p_B)


@dc.dataclass
class IdealServo:
    """Velocity servo with a first-order lag (null variant of the PCU hydraulics)."""
    time_constant_s: float = 0.04         # assumed: typical rudder PCU bandwidth ~25 rad/s
                                          # (0.03-0.05 s)
    servo_damping_N_s_per_m: float = 2.0e5  # assumed: large against ~375 kg at the piston
                                            # (fast pole ~530 1/s, static stiffness c/tau = 5e6 N/m
                                            # vs hinge ~3e5 N/m)

    def check(self, path):
        require_positive(self, path, "time_constant_s", "servo_damping_N_s_per_m")


class IdealServoBlock(Block):
    """Ideal servo force on the piston; stateless, feedthrough from ``command`` and ``piston``."""

    def __init__(self, params: IdealServo):
        super().__init__(inputs={"command": 2, "piston": 2},
                         outputs={"piston_force": (1, True), "input_reaction": (1, False),
                                  "pressures": (PRESSURE_LOG_SIZE, False)})
        self.params = params

    def output(self, name, t, x, u):
        if name == "piston_force":
            x_cmd, _ = u["command"]
            x_a, v_a = u["piston"]
            p = self.params
            return m.vector(p.servo_damping_N_s_per_m * ((x_cmd - x_a) / p.time_constant_s - v_a))
        if name == "input_reaction":
            return m.vector(0.0)
        return m.vector(*([0.0] * PRESSURE_LOG_SIZE))
