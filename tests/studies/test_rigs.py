"""Thesis rigs: stick-slip cycles, pre-sliding hysteresis, LuGre stick-slip, backlash dead angle,
Table 5.2 trends; readable and fused forms agree."""
import math

import numpy as np
import pytest

from yaw_drake.studies import rigs
from yaw_drake.systems.clearance import RigidConnection, RodEndClearance


@pytest.fixture(scope="module")
def simple():
    return rigs.stick_slip_simple(duration=30.0)


def test_stick_slip_matches_coulomb_closed_form(simple):
    """Sec. 4.4.2 rig against the closed-form Coulomb stick-slip: period within 1 % (any period
    from 2.86 to 3.33 s gives the same 7 cycles, so the count alone proves little), breakaway
    at the static force within 0.5 %, peak slip velocity within 2 %."""
    t0, period, n = rigs.coulomb_stick_slip(1.0, 0.9, rigs.WEIGHT_1N_KG, 1.0, 0.1, 30.0)
    assert period == pytest.approx(3.2006, abs=1e-4)
    assert rigs.stick_slip_period(simple) == pytest.approx(period, rel=0.01)
    assert simple["cycles"] == n                       # 7 slips in 30 s
    assert simple["steps"] > 0 and simple["derivative_evaluations"] >= simple["steps"]
    b = rigs.breakaway(simple)
    assert b["force_N"] == pytest.approx(1.0, rel=5e-3)
    assert b["t_s"] == pytest.approx(t0, rel=5e-3)
    assert b["creep_m"] <= simple["params"].max_stiction_deformation * 1.001
    # closed form: slip starts at V with (Fs - Fd) w / k of velocity amplitude on top of the pull
    w = math.sqrt(1.0 / rigs.WEIGHT_1N_KG)
    v_peak = 0.1 + math.hypot(0.1, 0.1 * w)
    assert simple["v"].max() == pytest.approx(v_peak, rel=0.02)


def test_readable_form_gives_same_stick_slip():
    a = rigs.stick_slip_simple(duration=12.0, fused=True)
    b = rigs.stick_slip_simple(duration=12.0, fused=False)
    assert a["cycles"] == b["cycles"] == 1
    # same equations; rounding differs (C++ vs Python), breakaway amplifies it a little
    assert a["x"][-1] == pytest.approx(b["x"][-1], rel=5e-3)


def test_presliding_hysteresis():
    r = rigs.presliding_hysteresis()
    p = r["params"]
    assert np.max(np.abs(r["v"] if "v" in r else r["motion"][:, 1])) < p.transition_velocity
    assert 0 < r["residual_displacement"] < r["max_displacement"] < 3 * p.max_stiction_deformation
    assert r["loop_area"] > 0.1 * 1.4 * r["residual_displacement"]
    assert -r["friction"].min() < p.static_force


def test_lugre_stick_slip():
    r = rigs.lugre_stick_slip(duration=30.0)
    _, _, n = rigs.coulomb_stick_slip(1.5, 1.0, 1.0, 2.0, 0.1, 30.0)
    # viscous sigma2 shortens each slip, so the LuGre rig slips at least as often as Coulomb
    assert n <= r["cycles"] <= n + 1
    assert r["v"].min() > -0.05 and r["v"].max() > 0.2


def test_three_rod_clearance_dead_angle():
    r = rigs.three_rod_clearance()
    assert r["geometric_dead_angle_deg"] == pytest.approx(1.6, rel=1e-3)
    assert r["contact_angle_deg"] == pytest.approx(0.8, abs=0.05)
    assert r["dead_angle_deg"] == pytest.approx(r["geometric_dead_angle_deg"], rel=0.02)
    first = r["t"] < 0.05
    assert np.all(np.abs(r["theta_out"][first & (r["theta_in"] < 0.75)]) < 1e-3)


def test_zero_clearance_rig_is_rigid():
    kw = dict(cycles=0.5, amplitude_deg=2.0)
    a = rigs.three_rod_clearance(RodEndClearance(clearance_m=0.0, exponent=1.0,
                                                 stiffness_N_per_m=2e7, penetration_m=1e-8), **kw)
    b = rigs.three_rod_clearance(RigidConnection(), **kw)
    assert abs(a["dead_angle_deg"]) < 0.01 or math.isnan(a["dead_angle_deg"])
    assert np.interp(0.5, a["t"], a["theta_out"]) == pytest.approx(
        np.interp(0.5, b["t"], b["theta_out"]), abs=1e-3)


def test_table_5_2_trends():
    r = rigs.table_5_2_factorial()
    e = r["effects"]
    assert len(r["rows"]) == 8
    assert e["static_ratio"] > e["transition_m_per_s"] > 0          # static friction first
    assert abs(e["presliding_m"]) < 0.1 * e["static_ratio"]          # pre-sliding minor
    th = r["thesis_effects"]
    assert th["static_ratio"] > 0 and th["transition_m_per_s"] > 0


def test_plots_written(simple, tmp_path):
    from yaw_drake.plots import friction as plots_friction
    path = plots_friction.plot_stick_slip(simple, str(tmp_path))
    assert path.endswith(".png") and (tmp_path / "stick_slip.png").stat().st_size > 1000
