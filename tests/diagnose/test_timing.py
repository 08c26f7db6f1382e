"""Timing from measured signals (diagnose/timing.py): release instants, holds and reversals on
synthetic signals with noise, none where a force eases off or a sweep passes zero; the noise,
span and smoothing of a channel on its own valid samples (dropouts, a slower channel)."""
import math

import numpy as np
import pytest

from yaw_drake.diagnose import timing as T

DT = 0.005          # s, 200 Hz
RAMP = 0.005        # s, the model's release ramp (PedalPositionProfile.release_ramp_s)


def _step(t, t0, width):
    a = np.clip((t - t0) / width, 0.0, 1.0)
    return a * a * (3.0 - 2.0 * a)


def release_record(t_rel, dt=DT, noise_f=0.3, noise_x=6e-5, seed=0, t_end=3.0,
                   ramp=RAMP, moves=True):
    """A pedal pushed to 30 mm over 0.5 s, held at 50 N, let go at ``t_rel``: the force falls
    over ``ramp`` to 0; the pedal then returns (1 - exp) to 1 mm over ~0.1 s (or stays)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, t_end + 1e-9, dt)
    f = np.interp(t, [0.0, 0.5], [90.0, 50.0]) * (1.0 - _step(t, t_rel, ramp))
    x = np.interp(t, [0.0, 0.5], [0.0, 0.03])
    if moves:
        x = np.where(t > t_rel, 0.001 + 0.029 * np.exp(-np.maximum(t - t_rel, 0) ** 2 / 0.01), x)
    return t, f + rng.normal(0, noise_f, len(t)), x + rng.normal(0, noise_x, len(t))


@pytest.mark.parametrize("t_rel", [1.5, 1.5013, 2.3, 2.3037])
def test_release_found_within_a_fraction_of_a_sample(t_rel):
    t, f, x = release_record(t_rel)
    found = T.releases(t, f, None, x, None, RAMP)
    assert len(found) == 1
    r = found[0]
    assert abs(r["t_s"] - t_rel) <= 0.3 * DT, (r["t_s"], t_rel)
    assert r["level_N"] == pytest.approx(50.0, abs=1.0) and r["moved_m"] > 0.02
    assert r["fall_s"] <= 2 * DT + 1e-12


def test_release_on_a_slower_force_reports_its_interval():
    t, f, x = release_record(1.5013, dt=0.02)          # 50 Hz: no sample on a 5 ms fall
    r = T.releases(t, f, None, x, None, RAMP)[0]
    assert r["resolution_s"] > 0.005 and abs(r["t_s"] - 1.5013) <= r["resolution_s"] + 1e-12


def test_release_seen_through_a_masked_force_sample_elsewhere():
    t, f, x = release_record(2.0)
    valid = np.ones(len(t), bool)
    valid[100:140] = False                            # a 0.2 s dropout in the hold
    f[~valid] = np.nan
    r = T.releases(t, f, valid, x, None, RAMP)
    assert len(r) == 1 and abs(r[0]["t_s"] - 2.0) <= 0.3 * DT


def test_no_release_where_the_pedal_does_not_move_free():
    t, f, x = release_record(1.5, moves=False)
    assert T.releases(t, f, None, x, None, RAMP) == []
    assert len(T.releases(t, f, None, None, None, RAMP)) == 1     # the force alone says so


@pytest.mark.parametrize("ease_s", [0.5, 0.1])   # kick_and_rest's ease-off, the doublet's end
def test_no_release_where_a_force_eases_off(ease_s):
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 4.0, DT)
    f = np.interp(t, [0.0, 0.3, 1.5, 1.5 + ease_s], [0.0, 50.0, 50.0, 0.0])
    f = f + rng.normal(0, 0.3, len(t))
    x = np.interp(t, [0.0, 0.3, 1.5, 1.5 + ease_s + 0.3], [0.0, 0.01, 0.01, 0.0])
    assert T.releases(t, f, None, x, None, RAMP) == []


def test_no_release_on_a_sweep_through_zero_force():
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 60.0, DT)
    x = np.interp(t, [0, 15, 45, 60], [0.0, 0.084, -0.084, 0.0])
    v = np.gradient(x, t)
    f = 1200.0 * x + 17.0 * np.tanh(v / 1e-3) + rng.normal(0, 0.4, len(t))   # spring, friction
    assert T.releases(t, f, None, x + rng.normal(0, 3e-4, len(t)), None, RAMP) == []


def test_holds_and_reversals_of_a_noisy_input():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 6.0, DT)
    knots = ([0.0, 0.5, 1.5, 2.0, 3.0, 3.6, 5.0, 6.0], [0.0, 50.0, 50.0, -40.0, -40.0, 0.0, 0.0,
                                                         0.0])
    y = np.interp(t, *knots) + rng.normal(0, 0.3, len(t))
    holds, revs = T.shape(t, y, None, math.inf, "pedal_force_N")
    assert [(round(h["t0_s"], 1), round(h["t1_s"], 1)) for h in holds] == \
        [(0.5, 1.5), (2.0, 3.0), (3.6, 6.0)]
    assert [h["level"] for h in holds] == pytest.approx([50.0, -40.0, 0.0], abs=0.2)
    assert [(round(r["t_s"], 2), r["to"]) for r in revs] == [(1.5, "decreasing"),
                                                            (3.0, "increasing")]
    assert all(h["channel"] == "pedal_force_N" for h in holds + revs)


def test_a_wiggle_within_noise_is_no_reversal_and_a_short_pause_no_hold():
    rng = np.random.default_rng(4)
    t = np.arange(0.0, 4.0, DT)
    y = np.interp(t, [0, 1.0, 1.2, 1.3, 4.0], [0, 10.0, 10.0, 10.0 - 0.5, 40.0])
    holds, revs = T.shape(t, y + rng.normal(0, 0.2, len(t)))
    assert revs == [] and holds == []        # a 0.2 s pause; a dip of 0.5 in a span of 40


def test_holds_and_reversals_stop_at_t_end():
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 3.0, DT)
    y = np.interp(t, [0, 0.5, 1.5, 1.8], [0, 0.03, 0.03, 0.0]) + rng.normal(0, 6e-5, len(t))
    holds, revs = T.shape(t, y, None, 1.5)
    assert len(holds) == 1 and holds[0]["t1_s"] < 1.5 and revs == []
    assert len(T.shape(t, y)[1]) == 1                    # the fall after 1.5 s reverses it


def test_noise_and_span_on_valid_samples_within_runs():
    rng = np.random.default_rng(6)
    t = np.arange(0.0, 4.0, DT)
    y = np.where(t < 2.0, 0.0, 100.0) + rng.normal(0, 0.5, len(t))     # a step inside a gap
    valid = ~((t > 1.8) & (t < 2.3))
    y_nan = np.where(valid, y, np.nan)
    assert T.noise_sigma(y_nan, valid, t) == pytest.approx(0.5, rel=0.15)
    assert T.noise_sigma(y_nan) == pytest.approx(0.5, rel=0.15)        # NaN: not valid
    spiked = y_nan.copy()
    spiked[10] = 1e308
    ok = valid.copy()
    ok[10] = False
    assert T.span(spiked, ok) == pytest.approx(T.span(np.where(ok, y, np.nan)), rel=1e-12)
    assert T.span(spiked) < 200.0 < np.nanmax(spiked)    # robust to it even unmasked
    assert np.isfinite(T.span(y_nan)) and T.span(y_nan) > 95.0
    assert T.gaps(t, valid) == [(pytest.approx(1.8, abs=DT), pytest.approx(2.3, abs=DT))]


def test_a_slower_channel_is_smoothed_on_its_own_samples():
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 2.0, DT)
    own = np.zeros(len(t), bool)
    own[::4] = True                                            # 50 Hz on a 200 Hz base
    y = np.where(own, np.sin(2 * np.pi * t) + rng.normal(0, 0.01, len(t)), np.nan)
    s = T.smooth(t, y, own, window_s=0.1)
    assert np.isnan(s[~own]).all() and np.isfinite(s[own]).all()
    assert np.max(np.abs(s[own] - np.sin(2 * np.pi * t[own]))) < 0.02
    assert len(T.own_runs(t, own)) == 1 and T.gaps(t, own) == []
    assert T.noise_sigma(y, own, t) == pytest.approx(0.01, rel=0.25)
    jitter = t + rng.uniform(-0.2, 0.2, len(t)) * DT           # not a uniform grid
    sj = T.smooth(jitter, np.sin(2 * np.pi * jitter), None, window_s=0.05)
    assert np.max(np.abs(sj - np.sin(2 * np.pi * jitter))) < 0.01
