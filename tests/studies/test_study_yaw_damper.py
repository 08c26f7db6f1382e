"""Yaw damper on/off in the linearized closed loop (whole diagram) against the thesis."""
import pytest

from yaw_drake.studies.yaw_damper import linearized_dutch_roll


@pytest.mark.parametrize("case", ["cruise", "yaw_kick"])
def test_yaw_damper_damps_the_dutch_roll(case):
    off = linearized_dutch_roll(case, "off")
    on = linearized_dutch_roll(case, "on")
    assert on["zeta"] >= 0.3
    assert on["zeta"] > 2 * off["zeta"]


def test_closed_loop_without_damper_keeps_published_dutch_roll():
    """Cruise, damper off: the linkage and hinge moment barely change the published mode
    (zeta 0.033, wn 1.76 rad/s; within 5 %: the rudder floats a little on its hinge moment)."""
    off = linearized_dutch_roll("cruise", "off")
    assert off["wn_radps"] == pytest.approx(1.76, rel=0.05)
    assert off["zeta"] == pytest.approx(0.033, rel=0.15)


# --- the damping read from the simulated doublet (damping_fit, free_response_damping) ---------

import numpy as np  # noqa: E402

from yaw_drake.studies.damping_fit import fit_sustained, fit_transient  # noqa: E402
from yaw_drake.studies.yaw_damper import (AGREE, doublet_damping, release_time,  # noqa: E402
                                          transient_notes)

WN = 1.8                 # rad/s, a Dutch roll like the cruise case's
LIMIT_CYCLE = 0.0012     # rad/s, 2 % of the transient: the cruise doublet's residual, measured


def synthetic(zeta, phase, t_release=2.1, seed=1):
    """A yaw rate: a damped sinusoid of 0.06 rad/s from the release, a sustained oscillation
    near its frequency (all along), 0.5 mrad/s of white noise and a slow drift."""
    t = np.arange(0.0, 20.0, 0.01)
    tau = t - t_release
    wd = WN * np.sqrt(1.0 - zeta ** 2)
    transient = np.where(tau >= 0, 0.06 * np.exp(-zeta * WN * tau) * np.sin(wd * tau), 0.0)
    noise = 0.0005 * np.random.default_rng(seed).standard_normal(t.size)
    return t, transient + LIMIT_CYCLE * np.sin(0.93 * WN * t + phase) + noise + 6e-4 * t


@pytest.mark.parametrize("zeta", [0.035, 0.15, 0.3, 0.45])
@pytest.mark.parametrize("phase", [0.0, np.pi / 2, np.pi, 1.5 * np.pi])
def test_fit_recovers_a_known_zeta_under_a_limit_cycle_and_noise(zeta, phase):
    t, y = synthetic(zeta, phase)
    fit = fit_transient(t, y, 2.1, sustained=fit_sustained(t, y, 6.0))
    assert fit.zeta == pytest.approx(zeta, rel=0.10)
    assert fit.wn_radps == pytest.approx(WN, rel=0.05)
    assert fit.r_squared > 0.98
    assert 2.1 <= fit.window_s[0] < 2.1 + np.pi / WN      # starts within the first half cycle


@pytest.mark.parametrize("zeta, sustained", [(0.035, False), (0.3, True)])
def test_the_record_end_reads_the_limit_cycle_where_the_transient_has_gone(zeta, sustained):
    """Damped: the tail is the limit cycle (its amplitude and frequency); lightly damped: the
    tail is still the transient, and no sustained term enters the fit."""
    t, y = synthetic(zeta, 0.0)
    tail = fit_sustained(t, y, 6.0)
    fit = fit_transient(t, y, 2.1, sustained=tail)
    assert (fit.sustained_radps is not None) == sustained
    if sustained:
        assert tail.amplitude == pytest.approx(LIMIT_CYCLE, rel=0.10)
        assert tail.frequency_radps == pytest.approx(0.93 * WN, rel=0.02)
    else:
        assert tail.amplitude == pytest.approx(float(fit.envelope(17.0)), rel=0.25)


def test_release_time_is_when_the_pedal_force_stays_off():
    t = np.arange(0.0, 5.0, 0.01)
    force = np.interp(t, [0.0, 0.1, 1.0, 1.2, 2.0, 2.1], [0.0, 45.0, 45.0, -45.0, -45.0, 0.0])
    assert release_time(t, force) == pytest.approx(2.1, abs=0.011)


def _notes(est, lin, free, over=0.01, sustained=True, r2=0.999):
    return transient_notes({"zeta": est, "r_squared": r2},
                           {"over_transient": over, "sustained": sustained},
                           {"zeta": lin}, {"zeta": free})


def test_notes_say_why_only_beyond_the_agreement_and_from_the_numbers():
    assert _notes(0.33, 0.305, 0.44)["why"] is None
    stuck = _notes(0.40, 0.305, 0.44)
    assert not stuck["agrees"] and "stiction" in stuck["why"] and "between" in stuck["why"]
    residual = _notes(0.40, 0.305, 0.31, over=0.10)
    assert "10 % of the transient" in residual["why"] and "stiction" not in residual["why"]
    assert "not explained" in _notes(0.40, 0.305, 0.31)["why"]
    assert "R^2 0.950" in _notes(0.20, 0.305, 0.31, r2=0.95)["why"]


@pytest.fixture(scope="module")
def cruise_doublets():
    return {yd: doublet_damping("cruise", yd) for yd in ("off", "on")}


def test_cruise_doublet_damper_off_matches_the_linearization(cruise_doublets):
    d = cruise_doublets["off"]
    logdec = d["log_decrement"]
    assert logdec["zeta"] == pytest.approx(d["linearized"]["zeta"], rel=AGREE)
    assert logdec["agrees"] and logdec["why"] is None
    assert logdec["r_squared"] > 0.99
    assert not d["limit_cycle"]["sustained"]     # 20 s: the light damping has not decayed


def test_cruise_doublet_damper_on_is_the_transient_the_plot_shows(cruise_doublets):
    """The oscillation is gone within one cycle in the plot: the fitted transient keeps under
    15 % of its amplitude per cycle, is damped many times more than with the damper off, and
    agrees with the linearization within 20 % or the summary says why. What is left (the
    residual limit cycle) is reported apart: small, and the valve overlap's."""
    d, off = cruise_doublets["on"], cruise_doublets["off"]["log_decrement"]
    logdec, limit = d["log_decrement"], d["limit_cycle"]
    z = logdec["zeta"]
    assert np.exp(-2 * np.pi * z / np.sqrt(1 - z * z)) < 0.15
    assert z > 5 * off["zeta"]
    assert logdec["agrees"] or logdec["why"]
    assert abs(logdec["over_linearized"] - 1) <= AGREE or "stiction" in logdec["why"]
    assert logdec["r_squared"] > 0.98 and logdec["window_s"][0] >= logdec["release_s"]
    assert limit["sustained"] and 0 < limit["over_transient"] < 0.05
    assert limit["without_valve_overlap_radps"] < 0.2 * limit["amplitude_radps"]
