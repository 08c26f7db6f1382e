"""The simplified plant assembled (build_simplified): Eqns. E.1-E.2 on a grid of states, the
lumped rudder from the SDF, the null variants, YAML switches, a closed-loop run, and the
full model beside it on a sweep."""
import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from yaw_drake.model.build import build
from yaw_drake.model.build_simplified import lumped_rudder_inertia, two_mass_index, two_mass_wiring
from yaw_drake.model.config import load_scenario
from yaw_drake.errors import InputError
from yaw_drake.model.simulate import run
from yaw_drake.systems.two_mass import FullLinkage, TwoMassLinkage

FP = 40.0
PLANT = "plant=!TwoMassLinkage {}"


def _readable(sc):
    idx = two_mass_index(sc)
    w = two_mass_wiring(sc, idx, sc.hinge_moment, {})
    b = DiagramBuilder()
    w.build_readable(b)
    d = b.Build()
    return idx, w, d, d.CreateDefaultContext()


def _dead(x, w):
    return max(x - w / 2, 0.0) + min(x + w / 2, 0.0)


def _eqns_e1_e2(sc, k, x):
    """M1 x1'' = F_p - F_C1 - F_f1 - F_s1 and M2 x2'' = -F_f2 - F_s2 + F_C2 (no friction here),
    the cable of Eqns. E.3-E.4 between the front gap's output and M2, its force by virtual
    work; M2 also takes the PCU centering spring through the aft gap and G2."""
    x1, x2, _, v1, v2, _ = x
    g2 = k.aft_per_pedal
    e = x1 - x2 / g2                                  # front gap: relative to the cable's far end
    inside = abs(e) <= k.front_play_m / 2
    y1, y1d = x2 / g2 + _dead(e, k.front_play_m), (v2 / g2 if inside else v1)
    r1, r4, r3 = k.forward_groove_radius_m, k.aft_groove_radius_m, k.aft_rod_radius_m
    d = r1 * k.ratio1_rad_per_m * y1 - r4 * x2 / r3
    dd = r1 * k.ratio1_rad_per_m * y1d - r4 * v2 / r3
    net = sc.cables.tension(d, dd) - sc.cables.tension(-d, -dd)
    f_c1, f_c2 = k.ratio1_rad_per_m * r1 * net, r4 / r3 * net
    f, share = sc.feel, sc.feel.primary_share
    f_s1 = f.force(x1, share, v1)
    f_s2 = f.force(x2 / g2, 1 - share, v2 / g2) / g2
    s = 0.0 if abs(x2) <= k.aft_play_m / 2 else 1.0
    cmd, cmd_d = k.command_per_aft_m * _dead(x2, k.aft_play_m), k.command_per_aft_m * s * v2
    c = sc.pcu_centering
    f_cmd = s * k.command_per_aft_m * (-c.stiffness_N_per_m * cmd - c.damping_N_s_per_m * cmd_d)
    return ((FP - f_c1 - f_s1) / sc.plant.front_mass_kg,
            (-f_s2 + f_c2 + f_cmd) / sc.plant.aft_mass_kg)


GRID = [(x1, x2, v1, v2) for x1 in (-0.03, -2e-4, 0.0, 3e-4, 0.05)
        for x2 in (-0.011, -1e-4, 5e-5, 0.02) for v1, v2 in ((0.0, 0.0), (0.05, -0.03))]


@pytest.mark.parametrize("backlash", ["!DeadBands {}", "!NoBacklash {}"])
def test_two_mass_dynamics_are_eqns_e1_e2_on_a_grid(backlash):
    sc = load_scenario("default", overrides=[
        f"plant=!TwoMassLinkage {{backlash: {backlash}}}",
        f"pilot=!PedalForceProfile {{times_s: [0.0], forces_N: [{FP}]}}"])
    idx, w, d, ctx = _readable(sc)
    dyn = w.blocks["two_mass_dynamics"]
    dctx = dyn.GetMyMutableContextFromRoot(ctx)
    for x1, x2, v1, v2 in GRID:
        x = [x1, x2, 0.0, v1, v2, 0.0]
        dctx.SetContinuousState(x)
        xdot = dyn.EvalTimeDerivatives(dctx).CopyToVector()
        a1, a2 = _eqns_e1_e2(sc, idx.kin, x)
        assert xdot[3] == pytest.approx(a1, rel=1e-9, abs=1e-9), (x1, x2, v1, v2)
        assert xdot[4] == pytest.approx(a2, rel=1e-9, abs=1e-9), (x1, x2, v1, v2)


def test_lumped_rudder_is_the_full_models():
    """I_r + m_p r_h^2 from sdf/linkage.sdf: 4.0 kg m^2 about the hinge and 4.5 kg of pistons."""
    sc = load_scenario("default", overrides=[PLANT])
    r_h = sc.linkage.horn_radius_m
    assert lumped_rudder_inertia(sc) == pytest.approx(4.0 + 4.5 * r_h ** 2, rel=1e-9)
    sc = load_scenario("default",
                       overrides=[PLANT, "linkage.inertia_overrides_kg_m2={rudder: 6.0}"])
    assert lumped_rudder_inertia(sc) == pytest.approx(6.0 + 4.5 * r_h ** 2, rel=1e-9)


def test_yaml_switch_and_errors():
    assert isinstance(load_scenario("default").plant, FullLinkage)       # the default plant
    sc = load_scenario("kick_and_rest", overrides=[
        "plant=!TwoMassLinkage {gearing: table_e1, backlash: !DeadBands {aft_m: 1.0e-4}}"])
    assert isinstance(sc.plant, TwoMassLinkage) and sc.plant.backlash.aft_m == 1e-4
    assert sc.plant.backlash.front_m == 0.000866667
    with pytest.raises(InputError, match="plant.backlash: unknown variant !Backlash"):
        load_scenario("default", overrides=["plant=!TwoMassLinkage {backlash: !Backlash {}}"])
    with pytest.raises(InputError, match="plant.gearing"):
        load_scenario("default", overrides=["plant=!TwoMassLinkage {gearing: x}"])
    with pytest.raises(InputError, match="plant.front_mas"):
        load_scenario("default", overrides=["plant=!TwoMassLinkage {front_mas: 3}"])


def _sweep(*ov):
    return run(load_scenario("rate_sweep", overrides=list(ov) + ["simulation.duration_s=3.0"]))


def test_null_variants():
    """NoBacklash = zero-width dead bands; ClearanceLaw on rigid rods = NoBacklash."""
    a = _sweep("plant=!TwoMassLinkage {backlash: !NoBacklash {}}")
    b = _sweep("plant=!TwoMassLinkage {backlash: !DeadBands {front_m: 0.0, aft_m: 0.0}}")
    c = _sweep("plant=!TwoMassLinkage {backlash: !ClearanceLaw {}}")
    for r in (b, c):
        np.testing.assert_array_equal(r.t, a.t)
        np.testing.assert_allclose(r["rudder_deg"], a["rudder_deg"], rtol=0, atol=1e-12)
    d = _sweep(PLANT)                                # App. E's dead bands lose rudder
    assert d["rudder_deg"][-1] < a["rudder_deg"][-1] - 0.1


def test_sweep_beside_the_full_model():
    """The same scenario on both plants (rigid rods, ideal servo): rudder within 1.5 % of the
    full model's at the end of a 2 in sweep, pedal force within 1 %."""
    full = _sweep()
    simp = _sweep("plant=!TwoMassLinkage {backlash: !ClearanceLaw {}}")
    assert simp["rudder_deg"][-1] == pytest.approx(full["rudder_deg"][-1], rel=0.015)
    assert simp["pedal_force_N"][-1] == pytest.approx(full["pedal_force_N"][-1], rel=0.01)
    assert set(simp.signals) >= {"pedal_pos_m", "rudder_deg", "pcu_xa_m", "pcu_command_m",
                                 "pedal_force_N", "cable_tensions_N", "piston_force_N",
                                 "pcu_pressures_Pa", "q:front_mass", "q:aft_mass"}
    assert "q:torque_tube_pivot" not in simp.signals


def test_closed_loop_runs_with_every_effect():
    """kick_and_rest (hydraulic PCU, friction, clearances, hinge moment, yaw damper, turbulence)
    on the simplified plant for 3 s: aircraft signals logged, rudder near the full model's."""
    ov = ["plant=!TwoMassLinkage {backlash: !ClearanceLaw {}}", "simulation.duration_s=3.0",
          "accelerations=!AircraftAccelerations {}"]
    r = run(load_scenario("kick_and_rest", overrides=ov))
    assert {"yaw_rate_radps", "beta_rad", "psi_rad", "phi_rad", "yd_cmd_m"} <= set(r.signals)
    assert 0.5 < np.abs(r["rudder_deg"]).max() < 3.0
    m = build(load_scenario("kick_and_rest", overrides=ov))
    assert m.plant is None and not m.plant_in_diagram


def test_gravity_on_the_pedal_as_the_full_model():
    """accelerations: !OneGDown: the full model's plant gravity and the simplified plant's
    station field add the same force to the held pedal (the pedal's pendulum, 4 kg at 0.3 m:
    m g r sin(q) / arm = 2.2 N at 1.2 in)."""
    def held(*ov):
        r = run(load_scenario("pedal_release_one_third", overrides=list(ov) + [
            "simulation.duration_s=1.4"]))
        return r["pedal_force_N"][-1]
    g, like = "accelerations=!OneGDown {}", "plant=!TwoMassLinkage {backlash: !ClearanceLaw {}}"
    full, simp = held(g) - held(), held(g, like) - held(like)
    assert full == pytest.approx(2.2, rel=0.1)
    assert simp == pytest.approx(full, rel=0.05)


@pytest.mark.parametrize("name", ["static_sweep", "rate_sweep", "pedal_release_two_thirds",
                                  "pedal_kick", "static_sweep_friction", "rudder_doublet",
                                  "sustained_pedal", "rudder_sweep_takeoff"])
def test_every_scenario_runs_on_the_simplified_plant(name):
    r = run(load_scenario(name, overrides=[PLANT, "simulation.duration_s=0.3"]))
    assert r.t[-1] == pytest.approx(0.3) and np.all(np.isfinite(r["rudder_deg"]))
