"""LinkageDynamics: the MultibodyPlant's own equations as a Block
(the fused closed loop's plant)."""
import numpy as np
import pytest

from tests.helpers import eval_block, fused_equals_readable
from yaw_drake.model.build import build
from yaw_drake.model.config import load_scenario
from yaw_drake.errors import InputError
from yaw_drake.model.linkage import (JOINTS, JointIndex, LinkageGeometry, apply_inertia_overrides,
                               make_linkage_plant)
from yaw_drake.model.simulate import run
from yaw_drake.systems.linkage_dynamics import LinkageDynamics, StateScales

SCALES = StateScales(position={"rudder_hinge": 0.01, "pcu_piston_slide": 1e-3},
                     velocity={"pcu_input_link_pivot": 10.0})


def _plant(gravity=(0.0, 0.0, -9.81), overrides=None):
    plant = make_linkage_plant(gravity)
    ctx = plant.CreateDefaultContext()
    apply_inertia_overrides(plant, ctx, LinkageGeometry(inertia_overrides_kg_m2=overrides or {}))
    return plant, ctx


@pytest.mark.parametrize("overrides", [None, {"pedal": 0.5, "pcu_piston": 9.0}])
def test_derivatives_equal_the_plant(overrides):
    plant, ctx = _plant(overrides=overrides)
    ji = JointIndex(plant)
    block = LinkageDynamics(plant, ctx, ji, SCALES)
    rng = np.random.default_rng(3)
    port = plant.get_applied_generalized_force_input_port()
    for _ in range(5):
        x = rng.uniform(-0.5, 0.5, ji.nq + ji.nv)
        tau = rng.uniform(-50, 50, ji.nv)
        ctx.SetContinuousState(x)
        port.FixValue(ctx, tau)
        want = plant.EvalTimeDerivatives(ctx).CopyToVector()
        outs, xdot = eval_block(block, {"generalized_force": tau}, x=x / block.scale)
        np.testing.assert_allclose(outs["linkage_state"], x, rtol=1e-12)
        np.testing.assert_allclose(xdot * block.scale, want, rtol=1e-10, atol=1e-12)


def test_gravity_and_inertia_reach_the_equations():
    plant, ctx = _plant()
    ji = JointIndex(plant)
    heavy_plant, heavy_ctx = _plant(overrides={"pedal": 4.0})
    x = np.zeros(ji.nq + ji.nv)
    x[ji.q["pedal_pivot"]] = 0.3
    tau = np.zeros(ji.nv)
    a = eval_block(LinkageDynamics(plant, ctx, ji), {"generalized_force": tau}, x=x)[1]
    b = eval_block(LinkageDynamics(heavy_plant, heavy_ctx, ji), {"generalized_force": tau}, x=x)[1]
    i = ji.nq + ji.v["pedal_pivot"]
    assert a[i] < 0 and b[i] < 0                     # gravity pulls the tilted pedal back
    assert a[i] / b[i] == pytest.approx(4.0 / 1.982, rel=1e-6)   # SDF pedal inertia 1.982 kg m^2


def test_fused_equals_readable():
    plant, ctx = _plant()
    ji = JointIndex(plant)
    x = np.linspace(-0.4, 0.4, ji.nq + ji.nv)
    fused_equals_readable(lambda: LinkageDynamics(plant, ctx, ji, SCALES),
                          {"generalized_force": np.linspace(-3, 5, ji.nv)}, x=x)


def test_scales_are_checked():
    with pytest.raises(InputError, match="state_scales.position.rudder"):
        StateScales(position={"rudder": 1.0}).check("state_scales", JOINTS)
    with pytest.raises(InputError, match="must be > 0"):
        StateScales(velocity={"rudder_hinge": 0.0}).check("state_scales", JOINTS)
    with pytest.raises(InputError, match="simulation.state_scales.velocity.pedal"):
        load_scenario("default", overrides=["simulation.state_scales.velocity={pedal: 2.0}"])


def test_plant_leaves_the_diagram_only_when_fused():
    sc = load_scenario("kick_and_rest")
    names = lambda m: {s.get_name() for s in m.diagram.GetSystems()}   # noqa: E731
    assert "plant" not in names(build(sc))
    assert "plant" in names(build(sc, fused=False))
    with pytest.warns(DeprecationWarning, match="simulation.fuse_plant"):   # retired: ignored
        keep = load_scenario("kick_and_rest", overrides=["simulation.fuse_plant=false"])
    assert "plant" not in names(build(keep))
    assert len(JOINTS) == 7


def test_scaled_states_simulate_alike():
    # the scales change what the error control weighs, not the equations: at a tight explicit
    # accuracy both runs follow the same trajectory
    base = ["simulation.duration_s=0.3", "turbulence=!NoTurbulence {}",
            "simulation.integrator={integration_scheme: runge_kutta3, accuracy: 1.0e-6}"]
    a = run(load_scenario("kick_and_rest", overrides=base)).resample(0.01)
    b = run(load_scenario("kick_and_rest", overrides=base + [
        "simulation.state_scales={position: {rudder_hinge: 0.01}, velocity: {pedal_pivot: 3.0}}"]
    )).resample(0.01)
    assert np.abs(a["rudder_deg"]).max() > 0.1
    np.testing.assert_allclose(a["rudder_deg"], b["rudder_deg"], atol=1e-4)
