"""Clearance family: IMPACT law on a grid, dead zone, zero clearance = rigid, BISTOP, fused form."""
import numpy as np
import pytest

from yaw_drake.engine.blocks import Wiring
from yaw_drake.errors import InputError
from yaw_drake.systems.clearance import (Bistop, ConnectionForce, NoStop, RigidConnection,
                                         RodEndClearance, StopForce, bistop_force,
                                         connection_force)

P = RodEndClearance()


def appendix_b(g, g_dot, k, e, c, d):
    """App. B Eqn. B.6 written out independently: k g^e + STEP(g, 0, 0, d, c) g', never < 0."""
    if g <= 0.0:
        return 0.0
    a = min(g / d, 1.0)
    return max(k * g ** e + c * a * a * (3 - 2 * a) * g_dot, 0.0)


def eval_force(block, port, a, b):
    ctx = block.CreateDefaultContext()
    block.get_input_port(0).FixValue(ctx, [a, b])
    return block.GetOutputPort("force").Eval(ctx)[0]


def test_ports():
    for blk, port in ((ConnectionForce(P), "stretch"), (StopForce(Bistop()), "motion")):
        assert blk.get_input_port(0).get_name() == port and blk.get_input_port(0).size() == 2
        assert blk.GetOutputPort("force").size() == 1 and blk.num_continuous_states() == 0


def test_no_force_inside_clearance():
    half = 0.5 * P.clearance_m
    for d in np.linspace(-half, half, 11):
        for dd in (-0.3, 0.0, 0.3):
            assert connection_force(P, d, dd) == 0.0


@pytest.mark.parametrize("dd", [-0.05, -1e-3, 0.0, 1e-3, 0.05])
def test_contact_law_matches_appendix_b_on_grid(dd):
    half = 0.5 * P.clearance_m
    blk = ConnectionForce(P)
    args = (P.stiffness_N_per_m, P.exponent, P.damping_N_s_per_m, P.penetration_m)
    for g in np.linspace(0.0, 5e-6, 11):
        ext = eval_force(blk, "stretch", half + g, dd)
        assert ext == pytest.approx(appendix_b(g, dd, *args), rel=1e-12, abs=1e-12)
        comp = eval_force(blk, "stretch", -half - g, dd)
        assert comp == pytest.approx(-appendix_b(g, -dd, *args), rel=1e-12, abs=1e-12)


def test_zero_clearance_equals_rigid():
    rigid = RigidConnection(stiffness_N_per_m=3e7, damping_N_s_per_m=2e3)
    rod = RodEndClearance(clearance_m=0.0, stiffness_N_per_m=3e7, exponent=1.0,
                          damping_N_s_per_m=2e3, penetration_m=1e-7)
    for d in np.linspace(-2e-5, 2e-5, 9):
        # beyond the damping ramp and while the contact is pressed (no separation clamp)
        for dd in (-1e-3, 0.0, 1e-3):
            if abs(d) < rod.penetration_m:
                continue
            assert connection_force(rod, d, dd) == pytest.approx(
                connection_force(rigid, d, dd), rel=1e-12)


def test_bistop_is_app_b_and_pushes_back():
    p = Bistop(lower=-1e-3, upper=2e-3, stiffness=1e6, exponent=1.5, damping=50.0,
               penetration=1e-5)
    args = (p.stiffness, p.exponent, p.damping, p.penetration)
    for x in np.linspace(-1e-3, 2e-3, 7):
        assert bistop_force(p, x, 0.7) == 0.0
    for g in np.linspace(1e-6, 4e-5, 6):
        for v in (-0.01, 0.0, 0.01):
            assert bistop_force(p, p.lower - g, v) == pytest.approx(appendix_b(g, -v, *args))
            assert bistop_force(p, p.upper + g, v) == pytest.approx(-appendix_b(g, v, *args))
    assert bistop_force(p, p.lower - 1e-5, 0.0) > 0 > bistop_force(p, p.upper + 1e-5, 0.0)
    assert eval_force(StopForce(NoStop()), "motion", 5.0, 1.0) == 0.0


def test_fused_matches_readable():
    w = Wiring()
    w.add("rod", ConnectionForce(P))
    w.add("stop", StopForce(Bistop()))
    w.export_input("stretch", 2, "rod.stretch")
    w.export_input("motion", 2, "stop.motion")
    w.export_output("rod_force", "rod.force")
    w.export_output("stop_force", "stop.force")
    _, _, ins, _, outs, _ = w.trace()
    for a, b in ((4e-5, 0.01), (-3.4e-5, 0.02), (0.0, 1.0), (1.003e-3, -0.3), (-1.2e-3, 0.1)):
        env = {ins["stretch"][0]: a, ins["stretch"][1]: b, ins["motion"][0]: a * 30,
               ins["motion"][1]: b}
        assert outs["rod_force"][0].Evaluate(env) == pytest.approx(
            connection_force(P, a, b), rel=1e-12, abs=1e-12)
        assert outs["stop_force"][0].Evaluate(env) == pytest.approx(
            bistop_force(Bistop(), a * 30, b), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("params,field", [
    (RodEndClearance(clearance_m=-1e-5), "clearance_m"),
    (RodEndClearance(exponent=0.5), "exponent"),
    (RodEndClearance(damping_N_s_per_m=-1.0), "damping_N_s_per_m"),
    (Bistop(lower=1.0, upper=0.0), "upper"),
    (Bistop(stiffness=0.0), "stiffness"),
])
def test_bad_input(params, field):
    with pytest.raises(InputError) as e:
        params.check("linkage.front")
    assert e.value.where == f"linkage.front.{field}"
