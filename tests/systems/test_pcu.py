"""PCU hydraulics (yaw_drake/systems/pcu.py, pcu_valve.py): math, limits, failures, integration."""
import dataclasses as dc

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import Simulator

from yaw_drake.engine import mathfn as m
from yaw_drake.engine.blocks import Block, Wiring
from yaw_drake.errors import InputError
from yaw_drake.studies.pcu_bench import RAD_PER_M, Rig, simulate
from yaw_drake.systems import pcu_valve as pv
from yaw_drake.systems.pcu import (HydraulicPcu, HydraulicPcuBlock, IdealServo, PcuUnit,
                                   ThreeHydraulicPcus, ThreeHydraulicPcusBlock, make_actuator_block)
from yaw_drake.systems.pcu_valve import NoValveFriction, PcuHydraulics, ValveStiction
from yaw_drake.systems.servo import IdealServoBlock
from yaw_drake.units import DEG, PSI

H = PcuHydraulics()
PS, PR = H.supply_pressure_Pa, H.return_pressure_Pa
TRAVEL_ERR = H.valve_travel_m / H.feedback_gain      # piston error that reaches the rate stop


def evaluate(block, x, command, piston):
    ctx = block.CreateDefaultContext()
    if block.num_states:
        ctx.SetContinuousState(np.asarray(x, dtype=float))
    block.input("command").FixValue(ctx, np.asarray(command, dtype=float))
    block.input("piston").FixValue(ctx, np.asarray(piston, dtype=float))
    outs = {n: block.GetOutputPort(n).Eval(ctx).copy() for n in block.output_specs}
    xdot = block.EvalTimeDerivatives(ctx).CopyToVector() if block.num_states else np.zeros(0)
    return outs, xdot


def run_fixed(block, command, piston, t_end, x0=None):
    """Integrate a PCU Block alone with fixed inputs; returns (times, pressures Pa)."""
    sim = Simulator(block)
    ctx = sim.get_mutable_context()
    if x0 is not None:
        ctx.SetContinuousState(np.asarray(x0, dtype=float))
    block.input("command").FixValue(ctx, np.asarray(command, dtype=float))
    block.input("piston").FixValue(ctx, np.asarray(piston, dtype=float))
    ts, ps = [], []
    for t in np.linspace(0.0, t_end, 41)[1:]:
        sim.AdvanceTo(t)
        ts.append(t)
        ps.append(block.GetOutputPort("pressures").Eval(ctx).copy())
    return np.array(ts), np.array(ps)


# ---- structure -------------------------------------------------------------------------------
def test_ports_and_states_of_every_variant():
    for params, cls, n_states, n_p in [(IdealServo(), IdealServoBlock, 0, 2),
                                       (HydraulicPcu(), HydraulicPcuBlock, 2, 2),
                                       (ThreeHydraulicPcus(), ThreeHydraulicPcusBlock, 6, 6)]:
        b = make_actuator_block(params)
        assert isinstance(b, cls)
        assert b.input_sizes == {"command": 2, "piston": 2}
        assert b.output_specs["piston_force"] == (1, True)
        assert b.output_specs["input_reaction"][0] == 1
        assert b.output_specs["pressures"] == (n_p, False)
        assert b.num_states == n_states


def test_yaml_tags_select_the_variant():
    import typing
    from yaw_drake.systems.pcu import Actuator

    @dc.dataclass
    class S:
        actuator: Actuator = dc.field(default_factory=IdealServo)
    s = yaml_load_typed(schema=S, data="actuator: !ThreeHydraulicPcus\n"
                                       "  units: [{system_lost: true},"
                                       " {valve_jammed_at_m: 0.0001}, {}]\n")
    assert isinstance(s.actuator, ThreeHydraulicPcus)
    assert s.actuator.units[0].system_lost and s.actuator.units[1].valve_jammed_at_m == 1e-4
    s = yaml_load_typed(schema=S, data="actuator: !HydraulicPcu {count: 2}\n")
    assert isinstance(s.actuator, HydraulicPcu) and s.actuator.count == 2
    assert typing.get_args(Actuator) == (IdealServo, HydraulicPcu, ThreeHydraulicPcus)


# ---- valve and orifice math ------------------------------------------------------------------
def test_orifice_flow_matches_turbulent_closed_form_with_sign():
    area = 3e-7
    for dp in np.concatenate([-np.logspace(5.5, 7.3, 7), np.logspace(5.5, 7.3, 7)]):
        q = pv.orifice_flow(H, area, dp)
        closed = (np.sign(dp) * H.discharge_coefficient * area
                  * np.sqrt(2 * abs(dp) / H.density_kg_per_m3))
        assert q == pytest.approx(closed, rel=1e-12)
    assert pv.orifice_flow(H, 0.0, 1e7) == 0.0
    assert pv.orifice_flow(H, area, 0.0) == 0.0
    # finite slope through dp = 0, continuous at the edge of the linear region
    lin = H.flow_linear_dp_Pa
    assert pv.orifice_flow(H, area, lin * (1 - 1e-9)) == pytest.approx(
        pv.orifice_flow(H, area, lin), rel=1e-6)


def test_dead_band_chokes_the_metering_orifices():
    a0 = H.null_leak_area_m2
    for xv in np.linspace(-0.5 * H.overlap_m, 0.5 * H.overlap_m, 9):
        for a in pv.orifice_areas(H, xv):
            assert a == pytest.approx(a0, rel=1e-3)
    xv = 0.6 * H.valve_travel_m
    a_pa, a_ar, a_pb, a_br = pv.orifice_areas(H, xv)
    assert a_pa == a_br == pytest.approx(H.port_width_m * (xv - H.overlap_m) + a0, rel=1e-6)
    assert a_ar == a_pb == pytest.approx(a0, rel=1e-3)
    # centred valve, chambers at mid pressure: only null leakage flows (< 2 % of the open flow)
    q_closed, _ = pv.chamber_flows(H, 0.0, 0.3 * PS, 0.7 * PS)
    q_open, _ = pv.chamber_flows(H, H.valve_travel_m, 0.3 * PS, 0.7 * PS)
    assert 0 < q_closed < 0.02 * q_open


def test_valve_opening_linear_then_rate_stop():
    for e in np.linspace(-0.3, 0.3, 7) * TRAVEL_ERR:
        assert pv.valve_opening(H, e, 0.0) == pytest.approx(H.feedback_gain * e, rel=1e-6,
                                                            abs=1e-12)
    for e in [3 * TRAVEL_ERR, 50 * TRAVEL_ERR]:
        assert pv.valve_opening(H, e, 0.0) == pytest.approx(H.valve_travel_m, rel=1e-3)
        assert pv.valve_opening(H, 0.0, e) == pytest.approx(-H.valve_travel_m, rel=1e-3)
    # opening depends on the error only (mechanical feedback)
    assert pv.valve_opening(H, 0.011, 0.010) == pytest.approx(pv.valve_opening(H, 0.001, 0.0))
    assert pv.rate_stop_force(H, 0.3 * TRAVEL_ERR, 0.0) == pytest.approx(0.0, abs=1e-6)
    assert (pv.rate_stop_force(H, 2 * TRAVEL_ERR, 0.0)
            < -0.9 * H.rate_stop_stiffness_N_per_m * H.valve_travel_m)


def test_pressure_derivative_matches_closed_form_on_a_grid():
    b = HydraulicPcuBlock(HydraulicPcu())
    cd, rho, beta, area = (H.discharge_coefficient, H.density_kg_per_m3, H.bulk_modulus_Pa,
                           H.piston_area_m2)
    for err, pa, pb, xa, va in [(0.5, 0.4, 0.6, 0.0, 0.02), (-0.8, 0.7, 0.3, 0.02, -0.05),
                                (0.9, 0.55, 0.45, -0.03, 0.08)]:
        e = err * TRAVEL_ERR
        _, xdot = evaluate(b, [pa, pb], [xa + e, 0.0], [xa, va])
        p_a, p_b = pa * PS, pb * PS
        a_pa, a_ar, a_pb, a_br = pv.orifice_areas(H, pv.valve_opening(H, xa + e, xa))
        k = cd * np.sqrt(2 / rho)
        q_a = (k * a_pa * np.sqrt(PS - p_a) - k * a_ar * np.sqrt(p_a - PR)
               - H.piston_leakage_m3_per_s_Pa * (p_a - p_b))
        q_b = (k * a_pb * np.sqrt(PS - p_b) - k * a_br * np.sqrt(p_b - PR)
               + H.piston_leakage_m3_per_s_Pa * (p_a - p_b))
        v_a = H.dead_volume_m3 + area * (0.5 * H.stroke_m + xa)
        v_b = H.dead_volume_m3 + area * (0.5 * H.stroke_m - xa)
        assert xdot[0] * PS == pytest.approx(beta / v_a * (q_a - area * va), rel=1e-6)
        assert xdot[1] * PS == pytest.approx(beta / v_b * (q_b + area * va), rel=1e-6)


@pytest.mark.parametrize("location", ["input", "spool"])
def test_piston_force_and_valve_friction_reaction_closed_form(location):
    pcu = HydraulicPcu(friction=dc.replace(HydraulicPcu().friction, location=location))
    b = HydraulicPcuBlock(pcu)
    outs, _ = evaluate(b, [0.7, 0.2], [0.01, 0.0], [0.01, 0.0])       # valve centred, at rest
    assert outs["piston_force"][0] == pytest.approx(3 * H.piston_area_m2 * 0.5 * PS, rel=1e-9)
    assert outs["input_reaction"][0] == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(outs["pressures"], [0.7 * PS, 0.2 * PS])
    v_cmd = 0.05                                      # command moving, piston still
    outs, _ = evaluate(b, [0.5, 0.5], [0.0, v_cmd], [0.0, 0.0])
    k, f = H.feedback_gain, pcu.friction
    gain = k if location == "spool" else 1.0          # spool travel per valve-input travel
    v = gain * v_cmd
    fr = f.coulomb_N * np.tanh(v / f.transition_velocity_m_per_s) + f.viscous_N_s_per_m * v
    # the friction opposes the command and drags the piston
    assert outs["input_reaction"][0] == pytest.approx(-3 * gain * fr, rel=1e-6)
    assert outs["piston_force"][0] == pytest.approx(3 * gain * fr, rel=1e-6)


# ---- chamber limits --------------------------------------------------------------------------
def test_anti_cavitation_holds_chamber_at_return_pressure():
    b = HydraulicPcuBlock(HydraulicPcu())
    v = H.no_load_rate_m_per_s()            # piston dragged at full rate with the valve centred
    _, p = run_fixed(b, [0.0, v], [0.0, v], 0.05)
    assert p[:, 0].min() > PR - 10 * PSI    # chamber A expands: held near return
    assert p[:, 0].min() < PR + 10 * PSI
    no_ac = HydraulicPcu(hydraulics=dc.replace(H, anti_cavitation_area_m2=1e-12))
    _, p2 = run_fixed(HydraulicPcuBlock(no_ac), [0.0, v], [0.0, v], 0.05)
    assert p2[:, 0].min() < 0.0             # without the check valves the chamber would cavitate


def test_relief_valve_caps_chamber_pressure():
    b = HydraulicPcuBlock(HydraulicPcu())
    _, p = run_fixed(b, [0.0, 0.02], [0.0, 0.02], 0.1)   # chamber B squeezed, valve centred
    assert p[:, 1].max() > PS                            # beyond supply (supply check valve)...
    assert p[:, 1].max() < H.relief_pressure_Pa + 100 * PSI   # ...but capped by relief


def test_leakage_only_decay_is_exponential():
    h = dc.replace(H, null_leak_area_m2=0.0, overlap_m=0.005 * 0.0254)  # valve sealed: leakage only
    b = HydraulicPcuBlock(HydraulicPcu(hydraulics=h))
    t, p = run_fixed(b, [0.0, 0.0], [0.0, 0.0], 2.0, x0=[0.7, 0.3])
    vol = h.dead_volume_m3 + 0.5 * h.stroke_m * h.piston_area_m2
    tau = vol / (2 * h.bulk_modulus_Pa * h.piston_leakage_m3_per_s_Pa)
    dp = p[:, 0] - p[:, 1]
    assert 0.5 < tau < 5.0                                      # the decay is seen within the run
    assert np.allclose(dp, 0.4 * PS * np.exp(-t / tau), rtol=2e-3, atol=1e-4 * PS)
    assert np.allclose(p[:, 0] + p[:, 1], PS, rtol=1e-6)        # leakage only moves fluid across


# ---- steady figures ----------------------------------------------------------------------------
def test_stall_load_and_no_load_rate():
    b = HydraulicPcuBlock(HydraulicPcu())
    _, p = run_fixed(b, [1.5 * TRAVEL_ERR, 0.0], [0.0, 0.0], 0.2)
    stall = 3 * H.piston_area_m2 * (p[-1, 0] - p[-1, 1])
    assert stall == pytest.approx(3 * H.stall_force_N(), rel=0.01)
    r = simulate(HydraulicPcu(), Rig(), dict(kind="step", amplitude_m=0.04), 0.4, fused=True)
    late = r["t"] > 0.25
    f = HydraulicPcu().friction                 # viscous valve friction drags the piston too
    c_valve = f.viscous_N_s_per_m * (1.0 if f.location == "input" else H.feedback_gain ** 2)
    assert np.mean(r["piston"][1][late]) == pytest.approx(H.no_load_rate_m_per_s(c_valve), rel=0.01)
    r2 = simulate(HydraulicPcu(friction=dc.replace(f, location="input")), Rig(),
                  dict(kind="step", amplitude_m=0.04), 0.4, fused=True)
    assert np.mean(r2["piston"][1][late]) == pytest.approx(
        H.no_load_rate_m_per_s(f.viscous_N_s_per_m), rel=0.01)


# ---- three PCUs and failures -------------------------------------------------------------------
def test_three_healthy_pcus_equal_the_lumped_tripled_force():
    lumped, three = HydraulicPcuBlock(HydraulicPcu()), ThreeHydraulicPcusBlock(ThreeHydraulicPcus())
    rng = np.random.default_rng(1)
    for _ in range(5):
        s = rng.uniform(0.1, 0.9, 2)
        cmd, pis = ([rng.uniform(-2, 2) * TRAVEL_ERR, rng.uniform(-0.1, 0.1)],
                    [0.0, rng.uniform(-0.1, 0.1)])
        o1, d1 = evaluate(lumped, s, cmd, pis)
        o3, d3 = evaluate(three, np.tile(s, 3), cmd, pis)
        assert o3["piston_force"][0] == pytest.approx(o1["piston_force"][0], rel=1e-12)
        assert o3["input_reaction"][0] == pytest.approx(o1["input_reaction"][0], rel=1e-12,
                                                        abs=1e-12)
        assert np.allclose(d3, np.tile(d1, 3), rtol=1e-12)


def _step_run(units, deg=5.0):
    amp = deg * DEG / RAD_PER_M
    r = simulate(ThreeHydraulicPcus(units=units), Rig(hinge_stiffness_N_m_per_rad=3000.0),
                 dict(kind="step", amplitude_m=amp), 0.8, fused=True, log_period=0.01,
                 max_step=0.05)
    return r, r["rudder_deg"][0]


def test_one_system_lost_keeps_rudder_control():
    r, rud = _step_run([PcuUnit(system_lost=True), PcuUnit(), PcuUnit()])
    assert rud[-1] == pytest.approx(5.0, abs=0.2)
    assert np.allclose(r["pressures"][:2, -1], PR, rtol=1e-3)      # lost unit: at return pressure
    assert r["pressures"][2, -1] - r["pressures"][3, -1] > 0  # the two others carry the hinge load


@pytest.mark.parametrize("jam_fraction", [0.0, 0.8])
def test_one_jammed_valve_is_overpowered_through_its_load_limiter(jam_fraction):
    jam = jam_fraction * H.valve_travel_m
    r, rud = _step_run([PcuUnit(valve_jammed_at_m=jam), PcuUnit(), PcuUnit()])
    assert rud[-1] == pytest.approx(5.0, abs=0.3)                   # rudder control maintained
    if jam_fraction:                     # jammed open: the unit pushes at stall, limiter deflected
        assert r["pressures"][0, -1] - r["pressures"][1, -1] > 0.9 * (PS - PR)
        assert abs(r["input_reaction"][0, -1]) > 0.9 * ThreeHydraulicPcus().load_limiter.preload_N
        assert r["pressures"][2, -1] < r["pressures"][3, -1]        # healthy units oppose it


# ---- fused form and integration ----------------------------------------------------------------
@pytest.mark.parametrize("params", [HydraulicPcu(), ThreeHydraulicPcus(
    units=[PcuUnit(system_lost=True), PcuUnit(valve_jammed_at_m=1e-4), PcuUnit()])])
def test_fused_form_equals_readable(params):
    block = make_actuator_block(params)
    w = Wiring()
    w.add("pcu", make_actuator_block(params))
    w.export_input("command", 2, "pcu.command")
    w.export_input("piston", 2, "pcu.piston")
    for n in block.output_specs:
        w.export_output(n, f"pcu.{n}")
    _, states, ins, xdot, outs, x0 = w.trace()
    assert np.allclose(x0, block.default_state())
    rng = np.random.default_rng(2)
    for _ in range(3):
        x = rng.uniform(0.05, 0.95, block.num_states)
        cmd, pis = ([rng.uniform(-2, 2) * TRAVEL_ERR, rng.uniform(-.1, .1)],
                    [0.01, rng.uniform(-.1, .1)])
        env = dict(zip(states, x))
        env.update(zip(ins["command"], cmd))
        env.update(zip(ins["piston"], pis))
        o, d = evaluate(block, x, cmd, pis)
        assert np.allclose([e.Evaluate(env) for e in xdot], d, rtol=1e-9, atol=1e-9)
        for n in block.output_specs:
            assert np.allclose([e.Evaluate(env) for e in outs[n]], o[n], rtol=1e-9, atol=1e-9)


def test_scaled_pressure_states_keep_error_controlled_steps_few():
    rig, prof = Rig(hinge_stiffness_N_m_per_rad=3000.0), dict(kind="step", amplitude_m=0.02)
    kw = dict(fused=True, log_period=0.01, max_step=0.05, scheme="runge_kutta3", accuracy=1e-3)
    scaled = simulate(HydraulicPcu(), rig, prof, 0.3, **kw)
    in_pa = simulate(HydraulicPcu(), rig, prof, 0.3, pressure_scale_Pa=1.0, **kw)
    assert scaled["steps"] * 10 < in_pa["steps"]
    assert np.max(np.abs(scaled["rudder_deg"] - in_pa["rudder_deg"])) < 0.05


# ---- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize("field, value", [("bulk_modulus_Pa", 0.0), ("bulk_modulus_Pa", -1e9),
                                          ("dead_volume_m3", 0.0), ("piston_area_m2", -1e-4),
                                          ("port_width_m", 0.0),
                                          ("return_pressure_Pa", 3500 * PSI)])
def test_bad_hydraulic_parameters_raise_input_error(field, value):
    bad = HydraulicPcu(hydraulics=dc.replace(H, **{field: value}))
    with pytest.raises(InputError, match=rf"actuator\.hydraulics\.{field}"):
        make_actuator_block(bad)


def test_bad_unit_list_and_jam_beyond_travel_raise_input_error():
    with pytest.raises(InputError, match=r"units"):
        make_actuator_block(ThreeHydraulicPcus(units=[PcuUnit(), PcuUnit()]))
    with pytest.raises(InputError, match=r"units\[1\]\.valve_jammed_at_m"):
        make_actuator_block(ThreeHydraulicPcus(
            units=[PcuUnit(), PcuUnit(valve_jammed_at_m=1.0), PcuUnit()]))
    with pytest.raises(InputError, match=r"friction\.location"):
        make_actuator_block(HydraulicPcu(
            friction=dc.replace(HydraulicPcu().friction, location="pedal")))
    with pytest.raises(InputError, match=r"friction\.static_N"):
        make_actuator_block(HydraulicPcu(
            friction=dc.replace(HydraulicPcu().friction, static_N=0.1)))


# ---- valve stiction (the one valve-friction switch, actuator.friction) -----------------------
class _Held(Block):
    """A piston held at 0: output ``motion`` [0, 0]."""

    def __init__(self):
        super().__init__(inputs={}, outputs={"motion": (2, False)})

    def output(self, name, t, x, u):
        return m.vector(0.0, 0.0)


def test_valve_stiction_state_and_null_variant():
    st = HydraulicPcuBlock(HydraulicPcu(friction=ValveStiction()))
    assert st.num_states == 3 and st.state_names[-1] == "valve_w"
    assert ThreeHydraulicPcusBlock(ThreeHydraulicPcus(friction=ValveStiction())).num_states == 9
    sliding = HydraulicPcuBlock(HydraulicPcu(friction=ValveStiction(effect="sliding")))
    assert sliding.num_states == 2
    none = HydraulicPcuBlock(HydraulicPcu(friction=NoValveFriction()))
    outs, _ = evaluate(none, [0.5, 0.5], [0.0, 0.05], [0.0, 0.0])
    assert outs["input_reaction"][0] == pytest.approx(0.0, abs=1e-9)   # no valve friction at all
    f = ValveStiction(static_N=5.0)
    assert f.without_stiction(True).effect == "sliding"
    assert isinstance(f.without_stiction(False), NoValveFriction)
    with pytest.raises(InputError, match=r"friction\.static_N"):
        make_actuator_block(HydraulicPcu(friction=ValveStiction(static_N=1.0)))


@pytest.mark.parametrize("location", ["input", "spool"])
def test_valve_stiction_sticks_and_breaks_away_at_its_static_force(location):
    """The command point (a 0.1 kg mass on a 100 N/m spring pulled at twice the transition
    velocity), the piston held: the valve holds the command point (creep within the max
    stiction deformation at the valve), then lets go when the spring reaches the static friction
    reflected to the input (x1 at the input, x feedback gain at the spool), and slides at the
    dynamic one. (Pulled slower than v_s the point slides steadily at the static force: the
    ADAMS form has no Stribeck drop below v_s.)"""
    from yaw_drake.studies.rigs import SpringMass, simulate as rig_simulate
    f = ValveStiction(location=location, static_N=1.4 * 0.9 * 4.4482216, viscous_N_s_per_m=0.0)
    k = 1.0 if location == "input" else H.feedback_gain     # valve travel per command travel
    pcu = HydraulicPcu(count=1, friction=f)
    w = Wiring()
    pull = 2.0 * f.transition_velocity_m_per_s / k
    w.add("body", SpringMass(0.1, 100.0, pull_speed=pull))
    w.add("pcu", HydraulicPcuBlock(pcu))
    w.add("held", _Held())
    w.connect("body.motion", "pcu.command")
    w.connect("held.motion", "pcu.piston")
    w.connect("pcu.input_reaction", "body.friction")
    w.export_output("motion", "body.motion")
    w.export_output("spring_force", "body.spring_force")
    w.export_output("reaction", "pcu.input_reaction")
    f_static = k * f.static_N                    # at the command point
    t_break = f_static / (100.0 * pull)
    r = rig_simulate(w, t_break + 0.2, accuracy=1e-5, integrator="radau3", max_step=t_break / 100)
    v = r["motion"][:, 1]
    slip = int(np.argmax(np.abs(v) > f.transition_velocity_m_per_s / k))
    assert r["t"][slip] > 0.98 * t_break                      # held until then
    held = -r["reaction"][:slip + 1, 0]
    assert held.min() >= -1e-9                                # against the pull ...
    assert held.max() == pytest.approx(f_static, rel=5e-3)    # ... up to the static force
    reached = int(np.argmax(r["spring_force"][:, 0] >= f_static))
    assert abs(r["motion"][reached, 0]) * k <= f.max_stiction_deformation_m * 1.001
    sliding = int(np.argmax(np.abs(v) > 1.6 * f.transition_velocity_m_per_s / k))
    assert -r["reaction"][sliding, 0] == pytest.approx(k * f.coulomb_N, rel=0.01)   # dynamic
