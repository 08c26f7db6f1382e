"""Ground validation against the thesis (sec. 4.4.4, 4.4.5) on the full linkage, 60 s sweep.

Tolerances: kinematic gradient within 3 % of the 6.3 deg/in test over rudder -1..+1 deg
(the thesis' own model was 7.3 % off); linear over the full travel within 1 % of the span.
"""
import numpy as np
import pytest

from yaw_drake.units import INCH, LBF
from yaw_drake.studies.validate import kinematic_figures, static_sweep_figures


def test_kinematic_gradient_near_neutral(static_sweep_result):
    k = kinematic_figures(static_sweep_result)
    assert k["gradient_deg_per_in"] == pytest.approx(6.3, rel=0.03)


def test_kinematics_linear_over_full_travel(static_sweep_result):
    k = kinematic_figures(static_sweep_result)
    assert k["full_travel_gradient_deg_per_in"] == pytest.approx(6.3, rel=0.03)
    assert k["nonlinearity_fraction_of_span"] < 0.01
    assert k["rudder_span_deg"] > 35      # the sweep really covers the travel


def test_static_sweep_has_breakout_and_two_gradients(static_sweep_result):
    f = static_sweep_figures(static_sweep_result)
    assert 20 < f["breakout_force_N"] < 60
    assert f["push_gradient_N_per_m"] > 0 and f["pull_gradient_N_per_m"] > 0
    assert f["push_gradient_N_per_m"] != pytest.approx(f["pull_gradient_N_per_m"], rel=0.02)
    # the pedal force at 3 in within the pilot-effort band of Table 3.1 (105-130 N)
    assert 105 <= f["push_force_at_3in_N"] <= 130
    assert 100 <= f["pull_force_at_3in_N"] <= 130


def test_friction_below_thesis_limit(static_sweep_result):
    f = static_sweep_figures(static_sweep_result)
    assert 0 <= f["friction_at_pedal_N"] < 5 * LBF


def test_sweep_stays_inside_the_pedal_stops(static_sweep_result):
    x = static_sweep_result["pedal_pos_m"]
    assert abs(x).max() < 3.6 * INCH


@pytest.fixture(scope="module")
def friction_sweep():
    from yaw_drake.studies.validate import run_static_sweep_friction
    return run_static_sweep_friction()


def test_friction_band_in_full_linkage(friction_sweep, static_sweep_result):
    """Fig. 4.11 friction distributed: total at the pedal below the 5 lbf of sec. 4.2.5.6, and
    clearly more than the frictionless sweep's band (feel-unit viscous damping only)."""
    f = static_sweep_figures(friction_sweep)
    f0 = static_sweep_figures(static_sweep_result)
    assert 10.0 < f["friction_at_pedal_N"] < 5 * LBF
    assert f["friction_at_pedal_N"] > 5 * f0["friction_at_pedal_N"]
    # friction raises the apparent breakout (force to start moving) above the feel breakout
    assert f["breakout_force_N"] > f0["breakout_force_N"] + 5


@pytest.fixture(scope="module")
def releases():
    from yaw_drake.studies.validate import run_pedal_release
    return run_pedal_release()


@pytest.mark.parametrize("key,test_s", [("one_third", 0.30), ("two_thirds", 0.35)])
def test_pedal_release_against_table_4_11(releases, key, test_s):
    """Within 20 % of the ground test's settle time, no overshoot above 0.05 deg (Table 4.11)."""
    f = releases[key]
    assert f["settled_within_run"]
    assert f["settle_time_s"] == pytest.approx(test_s, rel=0.20)
    assert f["overshoot_deg"] <= 0.05
    assert abs(f["held_rudder_deg"]) > 5.0        # the pedal really was deflected


def test_pcu_stall_load_and_rate():
    from yaw_drake.studies.validate import pcu_figures
    f, sweep = pcu_figures()
    assert f["stall_load_N"] == pytest.approx(f["stall_load_closed_form_N"], rel=0.02)
    assert 30 < f["no_load_rate_rudder_deg_per_s"] < 80     # typical rudder rates
    # take-off sweep: the PCUs carry the hinge moment, well below their stall load
    assert 0.1 * f["stall_load_N"] < f["takeoff_sweep_peak_force_N"] < f["stall_load_N"]


def test_rudder_step_figures_jolt_peak_and_the_0p01g_step():
    """Sec. 1.2's 0.5 deg step by the thesis' own matrices: a jolt of ~0.006 g at the c.g. in
    cruise (U0 B[beta, rudder] delta), more at the cockpit, a 0.04-0.05 g peak; the step for
    0.01 g follows by linearity; the thesis' 0.14 deg kick over 2 s gives about 0.01 g."""
    from yaw_drake.studies.validate import rudder_step_figures
    f = rudder_step_figures()
    c, k = f["cruise"], f["yaw_kick"]
    assert c["jolt_ay_g"] == pytest.approx(218.1 * 0.0325 * 0.5 * np.pi / 180 / 9.80665, rel=0.02)
    assert c["jolt_ay_cockpit_g"] > c["jolt_ay_g"]
    assert 0.035 < c["peak_ay_g"] < k["peak_ay_g"] < 0.06
    assert k["step_for_0p01g_deg"] == pytest.approx(0.5 * 0.01 / k["peak_ay_g"])
    assert 0.007 < k["kick_0p14deg_over_2s_peak_ay_g"] < 0.013
