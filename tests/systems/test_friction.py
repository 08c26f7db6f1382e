"""Friction family: structure, closed forms, stick, LuGre steady state, fused form, bad input."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from yaw_drake.engine.blocks import Wiring
from yaw_drake.errors import InputError
from yaw_drake.studies.rigs import WEIGHT_1N_KG, SpringMass, simulate
from yaw_drake.systems.friction import (AdamsFriction, LuGreFriction, NullFriction, adams_mu,
                                        adams_steady_force, critical_stiction_damping,
                                        lugre_g, lugre_steady_force, make_friction_block,
                                        plastic_creep, saturate)

VARIANTS = [NullFriction(), AdamsFriction(), LuGreFriction(), AdamsFriction(effect="sliding")]


def eval_block(block, x, q, v):
    """(force, derivatives) of a friction Block at state x and motion [q, v]."""
    ctx = block.CreateDefaultContext()
    if block.num_states:
        ctx.SetContinuousState(np.atleast_1d(x))
    block.input("motion").FixValue(ctx, [q, v])
    f = block.GetOutputPort("force").Eval(ctx)[0]
    d = block.EvalTimeDerivatives(ctx).CopyToVector() if block.num_states else np.zeros(0)
    return f, d


@pytest.mark.parametrize("params,states", list(zip(VARIANTS, [0, 1, 1, 0])))
def test_ports_and_states(params, states):
    b = make_friction_block(params)
    assert b.num_input_ports() == 1 and b.get_input_port(0).get_name() == "motion"
    assert b.get_input_port(0).size() == 2
    assert b.num_output_ports() == 1 and b.GetOutputPort("force").size() == 1
    assert b.num_continuous_states() == states


def test_null_outputs_zero():
    b = make_friction_block(NullFriction())
    assert eval_block(b, None, 0.3, 2.0)[0] == 0.0


@pytest.mark.parametrize("v", [2e-4, 1e-3, 0.05, 0.4, -0.002, -1.0])
def test_adams_slip_force_is_closed_form(v):
    """In slip (|v| > 1.5 v_s) the force is -mu_d N sgn(v) - b v, whatever the bristle state."""
    p = AdamsFriction(mu_static=1.3, mu_dynamic=0.8, preload=2.0, viscous=0.5)
    b = make_friction_block(p)
    for w in (-0.7, 0.0, 0.9):
        f, _ = eval_block(b, w, 0.0, v)
        assert f == pytest.approx(-(0.8 * 2.0 * np.sign(v) + 0.5 * v), rel=1e-12)
    assert adams_steady_force(p, v) == pytest.approx(-f)


def test_adams_coefficient_step():
    p = AdamsFriction(mu_static=1.5, mu_dynamic=1.0, transition_velocity=1e-3)
    assert adams_mu(p, 0.0) == p.mu_static and adams_mu(p, -0.9e-3) == p.mu_static
    assert adams_mu(p, 1.5e-3) == p.mu_dynamic and adams_mu(p, -5e-3) == p.mu_dynamic
    a = 0.5   # mid-transition: STEP gives h0 + (h1 - h0) * a^2 (3 - 2a)
    assert adams_mu(p, 1.25e-3) == pytest.approx(1.5 - 0.5 * a * a * (3 - 2 * a))


def test_adams_stick_is_elastic_below_breakaway():
    """In stick the bristle is elastic below the elastic fraction: dz/dt = v exactly (no creep),
    force F_s sat(z / z_sat), never above the static force."""
    p = AdamsFriction()
    b = make_friction_block(p)
    z_sat = p.saturation_deformation
    for w in (-0.45, 0.1, 0.45):            # below the elastic fraction
        f, d = eval_block(b, w, 0.0, 0.0)
        assert f == pytest.approx(
            -p.static_force * w * p.stiction_stiffness * z_sat / p.static_force)
        f, d = eval_block(b, w, 0.0, 3e-5)     # moving slowly: dz/dt = v exactly
        assert d[0] * z_sat == pytest.approx(3e-5)
    for w in (0.999, 1.1, 1.25):            # at and beyond z_sat: the static force, no more
        f, _ = eval_block(b, w, 0.0, 5e-5)
        assert -f == pytest.approx(p.static_force)
    # small-deflection stiffness and the creep budget: z_sat (1 + P) = d_max
    assert p.stiction_stiffness == pytest.approx(2.0 / 1.5 * p.static_force / z_sat)
    assert z_sat * (1.0 + plastic_creep(p.elastic_fraction)) == pytest.approx(
        p.max_stiction_deformation)


def test_adams_sliding_effect_is_stateless_coulomb():
    """effect: sliding (stiction excluded) is the Coulomb friction mu_d N sat(v / v_s) + b v."""
    p = AdamsFriction(mu_static=1.4, mu_dynamic=1.0, preload=2.0, viscous=0.3, effect="sliding")
    b = make_friction_block(p)
    assert b.num_continuous_states() == 0
    for v in (-1.0, -1e-4, 0.0, 3e-5, 2e-4, 0.2):
        f, _ = eval_block(b, None, 0.0, v)
        assert -f == pytest.approx(2.0 * saturate(v / p.transition_velocity) + 0.3 * v)
    assert -eval_block(b, None, 0.0, 0.5)[0] == pytest.approx(2.0 + 0.15)


@pytest.mark.parametrize("pull_speed", [0.02, 0.1, 0.3])
def test_adams_breaks_away_at_the_static_force(pull_speed):
    """Sec. 4.4.2 rig pulled at 0.02/0.1/0.3 m/s: the spring force when the mass first slips
    (|v| > v_s) is the static force within 0.5 %, and the mass has crept at most d_max."""
    from yaw_drake.studies.rigs import stick_slip_simple, breakaway
    t0 = 1.0 / pull_speed
    r = stick_slip_simple(pull_speed=pull_speed, duration=t0 + 0.5)
    b = breakaway(r)
    assert b["force_N"] == pytest.approx(1.0, rel=5e-3)
    assert b["creep_m"] <= r["params"].max_stiction_deformation * 1.001


def test_adams_holds_below_breakaway_and_slips_above():
    """A mass pushed by a constant force below F_s stays put (pre-sliding only);
    above, it slides."""
    p = AdamsFriction()
    p.stiction_damping = critical_stiction_damping(p, WEIGHT_1N_KG)
    for force, held in ((0.95, True), (1.2, False)):
        w = Wiring()
        w.add("body", SpringMass(WEIGHT_1N_KG, 0.0, force_peak=force, ramp_time=2.0))
        w.add("f", make_friction_block(p))
        w.connect("body.motion", "f.motion")
        w.connect("f.force", "body.friction")
        w.export_output("motion", "body.motion")
        res = simulate(w, 2.0, accuracy=1e-4, max_step=0.1)     # force ramped to its peak
        x_end = res["motion"][-1, 0]
        if held:
            assert abs(x_end) < p.max_stiction_deformation     # creep bounded by d_max
            assert np.max(np.abs(res["motion"][:, 1])) < p.transition_velocity
        else:
            assert x_end > 1e-3


@pytest.mark.parametrize("v", [-0.1, -2e-3, -1e-4, 1e-4, 1e-3, 3e-3, 0.05])
def test_lugre_steady_state_matches_g(v):
    """At the steady bristle deflection z = g(v) sgn(v) / sigma0 the rate is 0
    and F = g sgn + s2 v."""
    p = LuGreFriction()
    b = make_friction_block(p)
    z_ss = lugre_g(p, v) * np.sign(v) / p.sigma0
    f, d = eval_block(b, z_ss / b.z_ref, 0.0, v)      # the state is scaled: w = z / z_ref
    assert d[0] == pytest.approx(0.0, abs=1e-9 * abs(v))
    assert -f == pytest.approx(lugre_steady_force(p, v), rel=1e-12)
    assert lugre_g(p, 0.0) == pytest.approx(p.a0 + p.a1)
    assert lugre_g(p, 10.0) == pytest.approx(p.a0)


def test_lugre_converges_to_stribeck_curve_in_simulation():
    """Driven at constant velocity from rest, the bristle settles to g(v): F -> Stribeck curve."""
    p = LuGreFriction()
    b = make_friction_block(p)
    builder = DiagramBuilder()
    builder.AddSystem(b)
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = b.GetMyMutableContextFromRoot(sim.get_mutable_context())
    for v in (5e-4, 2e-3):
        ctx.SetContinuousState([0.0])
        b.input("motion").FixValue(ctx, [0.0, v])
        sim.get_mutable_context().SetTime(0.0)
        sim.Initialize()
        sim.AdvanceTo(0.5)
        assert -b.GetOutputPort("force").Eval(ctx)[0] == pytest.approx(
            lugre_steady_force(p, v), rel=1e-4)


@pytest.mark.parametrize("params", VARIANTS)
def test_fused_form_matches_readable(params):
    w = Wiring()
    w.add("f", make_friction_block(params))
    w.export_input("motion", 2, "f.motion")
    w.export_output("force", "f.force")
    t, states, ins, xdot, outs, x0 = w.trace()
    rng = np.random.default_rng(3)
    for _ in range(6):
        x = rng.uniform(-1.2, 1.2, len(states))
        q, v = rng.uniform(-1, 1), rng.choice([1e-5, 1.2e-4, 3e-3, -0.2])
        env = {ins["motion"][0]: q, ins["motion"][1]: v}
        env.update(dict(zip(states, x)))
        f, d = eval_block(w.blocks["f"], x, q, v)
        assert outs["force"][0].Evaluate(env) == pytest.approx(f, rel=1e-12, abs=1e-15)
        for e, di in zip(xdot, d):
            assert e.Evaluate(env) == pytest.approx(di, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("params,field,match", [
    (AdamsFriction(mu_static=-1.0), "mu_static", "must be > 0"),
    (AdamsFriction(mu_static=0.8, mu_dynamic=0.9), "mu_static", "below dynamic"),
    (AdamsFriction(transition_velocity=0.0), "transition_velocity", "must be > 0"),
    (AdamsFriction(max_stiction_deformation=-1e-6), "max_stiction_deformation", "> 0"),
    (AdamsFriction(stiction_damping=-1.0), "stiction_damping", ">= 0"),
    (AdamsFriction(effect="stiction"), "effect", "must be one of"),
    (LuGreFriction(sigma0=-1.0), "sigma0", "> 0"),
    (LuGreFriction(vs=0.0), "vs", "> 0"),
    (LuGreFriction(a1=-0.1), "a1", ">= 0"),
])
def test_bad_input_is_input_error(params, field, match):
    with pytest.raises(InputError, match=match) as e:
        make_friction_block(params, path="joints.pedal.friction")
    assert e.value.where == f"joints.pedal.friction.{field}"


def test_unknown_variant_is_input_error():
    with pytest.raises(InputError, match="unknown friction variant"):
        make_friction_block(object())
