"""Simplified plant (App. E) Blocks and kinematics: TwoMassDynamics, CommandPoint, gearings,
the gaps ClearanceLaw takes from the rods, parameter checks."""
import numpy as np
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.errors import InputError
from yaw_drake.model.linkage import LinkageGeometry
from yaw_drake.systems.deadband import ClearanceLaw, NoBacklash
from yaw_drake.systems.two_mass import (CommandPoint, TwoMassDynamics, TwoMassIndex,
                                        TwoMassLinkage, make_kinematics)

G = LinkageGeometry()


def test_dynamics_structure():
    b = TwoMassDynamics(16.9, 17.6, 371.0)
    assert b.input_sizes == {"generalized_force": 3}
    assert b.output_specs == {"linkage_state": (6, False)}     # state only: no algebraic loop
    assert b.num_states == 6 and b.state_names[0] == "front_mass_q"


@pytest.mark.parametrize("f", [[0.0, 0.0, 0.0], [40.0, -12.0, 300.0], [-5.0, 8.0, -1e3]])
def test_dynamics_newton(f):
    """x'' = F / M per coordinate (Eqns. E.1-E.2 with their force sums as the input)."""
    x = [0.01, -0.004, 0.02, 0.1, -0.2, 0.3]
    outs, xdot = eval_block(TwoMassDynamics(16.9, 17.6, 371.0), {"generalized_force": f}, x=x)
    np.testing.assert_allclose(xdot, [0.1, -0.2, 0.3, f[0] / 16.9, f[1] / 17.6, f[2] / 371.0])
    np.testing.assert_array_equal(outs["linkage_state"], x)


def test_command_point():
    outs, _ = eval_block(CommandPoint(1.1436, True), {"motion": [0.01, 0.2],
                                                       "offset": [0.002, -0.1]})
    np.testing.assert_allclose(outs["command"], [1.1436 * 0.01 + 0.002, 1.1436 * 0.2 - 0.1])
    outs, _ = eval_block(CommandPoint(2.0, False), {"motion": [0.01, 0.2]})
    np.testing.assert_allclose(outs["command"], [0.02, 0.4])
    fused_equals_readable(lambda: CommandPoint(1.3, True), {"motion": [0.01, 0.2],
                                                            "offset": [0.002, -0.1]})


def test_gearings():
    """full_model: the full model's rigid 6.3 deg/in; table_e1: App. E's ratios alone, 4.33."""
    k = make_kinematics(TwoMassLinkage(), G)
    assert k.rudder_per_pedal_deg_per_in() == pytest.approx(G.rudder_per_pedal_deg_per_in(),
                                                            rel=1e-12)
    assert k.rudder_per_pedal_deg_per_in() == pytest.approx(6.30, abs=0.01)
    e1 = make_kinematics(TwoMassLinkage(gearing="table_e1"), G)
    # ratio1 * R1 / R4 * ratio2 * ratio3 (13.94451 deg per in of piston), per inch of pedal
    expected = 4.122047 * 0.1524 / 0.161544 * 0.079813 * 13.94451
    assert e1.rudder_per_pedal_deg_per_in() == pytest.approx(expected, rel=1e-5)
    assert expected == pytest.approx(4.33, abs=0.01)


def test_table_e1_dead_bands_and_clearance_law():
    k = make_kinematics(TwoMassLinkage(), G, (1e-4, 2e-4, 3e-4))
    assert (k.front_play_m, k.aft_play_m, k.input_play_m) == (0.000866667, 0.000254, 0.0)
    c = make_kinematics(TwoMassLinkage(backlash=ClearanceLaw()), G, (1e-4, 2e-4, 3e-4))
    # front rod end moves R2 ratio1 per m of pedal: its clearance is 1 / 0.5758 larger there
    assert c.front_play_m == pytest.approx(1e-4 / (0.1397 * 4.122047))
    assert (c.aft_play_m, c.input_play_m) == (2e-4, 3e-4)
    n = make_kinematics(TwoMassLinkage(backlash=NoBacklash()), G, (1e-4, 2e-4, 3e-4))
    assert (n.front_play_m, n.aft_play_m, n.input_play_m) == (0.0, 0.0, 0.0)


def test_command_closed_form():
    k = make_kinematics(TwoMassLinkage(), G)
    h = 0.5 * k.aft_play_m
    x2 = np.array([-0.01, -h, 0.0, 0.5 * h, 0.02])
    expected = (k.command_per_aft_m * np.array([-0.01 + h, 0.0, 0.0, 0.0, 0.02 - h])
                + 0.532855 * 1e-3)
    np.testing.assert_allclose(k.command(x2, 1e-3), expected)


def test_index_and_signals():
    idx = TwoMassIndex(make_kinematics(TwoMassLinkage(), G))
    assert (idx.nq, idx.nv) == (3, 3) and list(idx.q) == ["front_mass", "aft_mass", "rudder_hinge"]
    sig = idx.signals({"q:front_mass": np.array([0.02]), "q:aft_mass": np.array([0.0079]),
                       "q:rudder_hinge": np.array([0.1]), "v:rudder_hinge": np.array([0.0])})
    assert sig["pedal_pos_m"][0] == 0.02
    assert sig["pcu_xa_m"][0] == pytest.approx(0.1 * G.horn_radius_m)
    assert sig["rudder_deg"][0] == pytest.approx(np.degrees(0.1))


def test_bad_parameters():
    with pytest.raises(InputError, match="plant.gearing"):
        TwoMassLinkage(gearing="summing").check("plant")
    with pytest.raises(InputError, match="plant.front_mass_kg"):
        TwoMassLinkage(front_mass_kg=0.0).check("plant")


def test_one_g_stations():
    from yaw_drake.systems.two_mass import OneGStations
    outs, _ = eval_block(OneGStations(2), {})
    np.testing.assert_allclose(outs["station_acceleration"], [0, 0, 9.80665] * 2)
