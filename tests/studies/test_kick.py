"""Chapter 5 kick responses (yaw_drake/model/kick.py): the twin, the two-step replay, the
objective and its definitions; every ch. 5 scenario on a short horizon."""
import dataclasses as dc

import numpy as np
import pytest

from yaw_drake.model.config import load_scenario
from yaw_drake.errors import InputError
from yaw_drake.model.simulate import Result, recording, run
from yaw_drake.model import kick
from yaw_drake.systems.clearance import RodEndClearance
from yaw_drake.systems.friction import AdamsFriction, NullFriction

SHORT = ["simulation.duration_s=3.0", "kick.after_s=2.0"]


@pytest.fixture(scope="module")
def short_kick():
    return kick.run_kick(load_scenario("ch5_kick", overrides=SHORT))


def test_twin_has_no_clearance_and_no_stiction():
    sc = load_scenario("ch5_kick")
    tw = kick.without_twin(sc)
    for f in dc.fields(tw.rods):
        assert not isinstance(getattr(tw.rods, f.name), RodEndClearance), f.name
    for loc in ("forward_cable", "aft_cable", "pedal", "summing", "input_link"):
        p = getattr(tw.friction, loc)
        assert isinstance(p, AdamsFriction) and p.effect == "sliding"
        assert p.dynamic_force == getattr(sc.friction, loc).dynamic_force   # Coulomb kept
    bare = kick.without_twin(sc, keep_coulomb=False)
    assert all(isinstance(getattr(bare.friction, loc), NullFriction)
               for loc in ("forward_cable", "aft_cable", "pedal", "summing", "input_link"))
    assert tw.kick == sc.kick and tw.pilot == sc.pilot


def test_objective_of_two_identical_runs_is_zero(short_kick):
    r = short_kick["with_run"]
    resp = kick.kick_responses(r, r, 2.0)
    assert resp["kick_objective_deg"] == 0.0 and resp["rest_angle_change_deg"] == 0.0
    assert np.isnan(resp["kick_onset_s"]) and np.isnan(resp["kick_rise_s"])
    assert resp["peak_ay_cg_g"] == 0.0


def test_definitions_on_a_known_step():
    """A rudder difference that ramps 0 -> 0.1 deg between 5 and 7 s: onset at the 10 % point,
    rise 10-90 %, rest change 0.1 deg, objective 0.1 deg + the offset."""
    t = np.linspace(0.0, 12.0, 1201)
    e = 0.1 * np.clip((t - 5.0) / 2.0, 0.0, 1.0)
    sc = load_scenario("ch5_kick")

    def res(r):
        sig = {"rudder_deg": r, "rudder_rate_degps": np.gradient(r, t),
               "q:forward_quadrant_pivot": np.zeros_like(t),
               "q:torque_tube_pivot": np.zeros_like(t)}
        return Result(t, sig, 0, 0, 0.0, sc)
    out = kick.kick_responses(res(0.02 + e), res(np.zeros_like(t)), 3.0, scenario=sc)
    assert out["offset_deg"] == pytest.approx(0.02)
    assert out["kick_objective_deg"] == pytest.approx(0.12)
    assert out["kick_amplitude_deg"] == pytest.approx(0.1)
    assert out["kick_onset_s"] == pytest.approx(5.2, abs=0.011)
    assert out["kick_rise_s"] == pytest.approx(1.6, abs=0.021)
    assert out["rest_angle_change_deg"] == pytest.approx(0.1)
    assert out["kick_2s_step_deg"] == pytest.approx(0.1) and out["kick_2s_step_end_s"] >= 7.0
    assert out["peak_ay_cg_g"] > 0 and out["peak_ay_cockpit_g"] > 0


def test_replay_reproduces_the_closed_loop():
    """Step 2 driven by step 1's recording, with step 1's own linkage: the recorded inputs come
    back exactly at the samples and the rudder is step 1's."""
    sc = kick.without_twin(load_scenario("ch5_kick", overrides=SHORT))
    step1 = run(sc)
    rec = recording(step1)
    for values in (rec.aircraft_output, rec.aircraft_input):
        traj = rec.trajectory(values)
        got = np.stack([traj.value(t).ravel() for t in rec.t[::50]])
        np.testing.assert_allclose(got, values[::50], rtol=0, atol=1e-12)
    step2 = run(sc, replay=rec)
    for name in ("beta_rad", "yaw_rate_radps", "ay_mps2"):      # the replayed aircraft signals
        # (logged at step 2's own steps: the same curve, up to linear interpolation here)
        peak = np.abs(step1[name]).max()
        np.testing.assert_allclose(np.interp(step1.t, step2.t, step2[name]), step1[name],
                                   atol=0.02 * peak)
    assert np.abs(step1["yd_cmd_m"]).max() > 1e-5                  # the damper moved
    r2 = np.interp(step1.t, step2.t, step2["rudder_deg"])
    assert np.max(np.abs(r2 - step1["rudder_deg"])) < 2e-3         # deg
    assert np.abs(step1["rudder_deg"]).max() > 1.0


def test_ch5_kick_runs_and_reports(short_kick):
    r = short_kick["responses"]
    for key in kick.RESPONSE_KEYS:
        assert key in r
    assert np.isfinite(r["kick_objective_deg"]) and r["kick_objective_deg"] > 0
    assert short_kick["step1_run"] is not None
    s = kick.summary(short_kick)
    assert s["thesis"]["kick_objective_deg"] == 0.14 and s["runs"]["with"]["steps"] > 0


def test_shared_reference_gives_the_same_responses(short_kick):
    sc = load_scenario("ch5_kick", overrides=SHORT)
    again = kick.run_kick(sc, reference=short_kick["reference"])
    assert again["responses"]["kick_objective_deg"] == pytest.approx(
        short_kick["responses"]["kick_objective_deg"], rel=1e-9)
    other = load_scenario("ch5_kick", overrides=SHORT + ["feel.breakout_N=30"])
    with pytest.raises(InputError, match="another twin"):
        kick.run_kick(other, reference=short_kick["reference"])


@pytest.mark.parametrize("name,extra", [
    ("ch5_kick_closed_loop", []), ("ch5_kick_yd_off", []), ("ch5_kick_gravity", []),
    ("ch5_kick_input_at_pcu", []),
    ("ch5_kick", ["plant=!TwoMassLinkage {backlash: !ClearanceLaw {}}"]),   # screening plant
])
def test_ch5_variants_run(name, extra):
    out = kick.run_kick(load_scenario(name, overrides=["simulation.duration_s=2.5",
                                                       "kick.after_s=2.0", *extra]))
    r = out["responses"]
    assert np.isfinite(r["kick_objective_deg"]) and np.isfinite(r["feel_energy_J"])


def test_kick_plot_written(tmp_path):
    from yaw_drake.plots.kick import plot_kick
    t = np.linspace(0, 10, 201)
    z = np.zeros_like(t)
    resp = {"kick_objective_deg": 0.1, "kick_onset_s": 5.0, "kick_rise_s": 1.0, "after_s": 4.0}
    path = plot_kick(t, np.sin(t), z, np.sin(t), z + 1e-4, z + 1e-5, resp, tmp_path / "k.png",
                     secondary_feel_energy=z + 2e-5)
    assert path.stat().st_size > 1000
