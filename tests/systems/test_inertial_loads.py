"""LinkageInertialLoads: generalized forces of the apparent gravity on the linkage bodies."""
import numpy as np
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.model.config import load_scenario
from yaw_drake.systems.inertial_loads import LinkageInertialLoads

MASS = {"pedal": 4.0, "pcu_piston": 4.5, "rudder": 40.0}
COM = {"pedal": [0.0, 0.0, -0.3], "pcu_piston": [0.0, 0.0, 0.0], "rudder": [0.2, 0.0, 0.0]}


def blk():
    return LinkageInertialLoads(MASS, COM)


def test_one_g_down_pendulum_torque_on_the_pedal():
    g = 9.80665
    acc = [0, 0, g] * 3           # body axes, z down
    for q in (0.0, 0.1, -0.2):
        outs, _ = eval_block(blk(), {"station_acceleration": acc, "pedal": [q, 0],
                                     "rudder": [0.05, 0]})
        # pendulum hanging 0.3 m below the pivot: restoring torque -m g r sin(q)
        assert outs["pedal_torque"][0] == pytest.approx(-4.0 * g * 0.3 * np.sin(q), abs=1e-12)
        assert outs["rudder_torque"][0] == pytest.approx(0.0, abs=1e-12)   # vertical hinge
        assert outs["piston_force"][0] == pytest.approx(0.0, abs=1e-12)


def test_lateral_field_swings_the_rudder_and_fore_aft_moves_the_piston():
    acc = np.zeros(9)
    acc[7] = 2.0        # rudder station: apparent gravity to the right (+y)
    acc[3] = 1.5        # piston station: apparent gravity forward (+x body)
    outs, _ = eval_block(blk(), {"station_acceleration": acc, "pedal": [0, 0], "rudder": [0, 0]})
    assert outs["rudder_torque"][0] == pytest.approx(0.2 * 40.0 * 2.0)
    assert outs["piston_force"][0] == pytest.approx(-4.5 * 1.5)   # forward is -x in the linkage


def test_fused_equals_readable():
    fused_equals_readable(blk, {"station_acceleration": np.linspace(-2, 3, 9),
                                "pedal": [0.1, 0.0], "rudder": [-0.05, 0.2]})


def test_options_switch_in_the_scenario():
    for tag in ("!NoGravity {}", "!OneGDown {}", "!AircraftAccelerations {}"):
        sc = load_scenario("kick_and_rest", overrides=[f"accelerations={tag}"])
        assert type(sc.accelerations).__name__ == tag[1:].split()[0]
