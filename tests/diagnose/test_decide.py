"""The decision rules and the threshold calibration (diagnose.decide, diagnose.calibrate), on
numbers: what is supported, what counts as explained, the clean quantile's tail, the interval's
multiplier for a nuisance spread estimated from a few draws."""
import math

import numpy as np
import pytest

from yaw_drake.diagnose import calibrate, decide


def test_supported_needs_a_threshold_drop_or_the_detection_explained():
    thr = [1.0, 1.0]
    # drop of 2.5 thresholds, strong evidence
    assert decide.supported([3.0, 0.5], [0.5, 0.5], thr, 50.0)[0]
    # a record just above its threshold brought inside: supported though the drop is < 1
    ok, drop, _ = decide.supported([1.3, 0.2], [0.35, 0.2], thr, 50.0)
    assert ok and drop == pytest.approx(0.95)
    # the same drop leaving the record above its threshold: not supported
    assert not decide.supported([1.9, 0.2], [1.05, 0.2], thr, 50.0)[0]
    # nothing was above its threshold: a small drop supports nothing
    assert not decide.supported([0.9, 0.2], [0.1, 0.2], thr, 50.0)[0]
    # weak evidence or another record made worse by a threshold: not supported
    assert not decide.supported([3.0, 0.5], [0.5, 0.5], thr, 5.0)[0]
    assert not decide.supported([3.0, 0.5], [0.5, 1.6], thr, 50.0)[0]


def test_explained_fraction_follows_the_nuisance():
    assert decide.explained_fraction(0.02) == pytest.approx((decide.MISFIT_K * 0.02) ** 2)
    assert decide.explained_fraction(0.04) == pytest.approx(4 * decide.explained_fraction(0.02))
    assert decide.explained_fraction(1.0) == 1.0
    base, thr = [100.0], [1.0]
    f = decide.explained_fraction(decide.NUISANCE_SLACK * 0.02)     # 1.5x understated
    assert decide.explained([0.9 * f * 100.0], base, thr, 0.02)
    assert not decide.explained([1.1 * f * 100.0], base, thr, 0.02)
    assert decide.explained([0.9], [1.5], thr, 0.02)          # within the threshold itself


def test_a_residual_below_the_noise_floor_is_explained_when_the_gap_fell_by_70_percent():
    """Static sweep + pedal release with a 12 N summing friction at 3 % nuisance (2 % assumed):
    the sweep's gap fell from 0.023 to 0.0035, below its noise floor 0.0103, yet 8.75
    thresholds remained."""
    base, thr, floor = [0.023 ** 2], [1.43e-6], [0.0103 ** 2]
    assert not decide.explained([0.0035 ** 2], base, thr, 0.02)
    assert decide.explained([0.0035 ** 2], base, thr, 0.02, floor)
    assert not decide.explained([0.0080 ** 2], base, thr, 0.02, floor)   # cut by 65 % only
    assert not decide.explained([0.0110 ** 2], [0.05 ** 2], thr, 0.02, floor)  # above floor


def test_clean_quantile_takes_the_skewed_tail():
    """Excesses drawn from a zero-inflated gamma: the quantile estimated from 40 of them lies
    near the true 99 % point, above a normal fit's (which misses the skew)."""
    from scipy.stats import gamma, norm
    rng = np.random.default_rng(3)
    normals, ests = [], []
    for rep in range(20):
        v = gamma.rvs(0.8, scale=1e-6, size=40, random_state=rng)
        v[rng.uniform(size=40) < 0.2] = 0.0
        ests.append(calibrate.clean_quantile(v, 0.99))
        normals.append(v.mean() + norm.ppf(0.99) * v.std(ddof=1))
    true = gamma.ppf(1 - 0.01 / 0.8, 0.8, scale=1e-6)
    assert np.median(ests) == pytest.approx(true, rel=0.3)
    assert np.median(ests) > np.median(normals)
    assert all(e >= n for e, n in zip(ests, normals))


def test_interval_multiplier_is_students_t_for_few_draws():
    from types import SimpleNamespace
    from yaw_drake.diagnose.report import _with_nuisance
    iv = {"low": 0.9, "high": 1.1, "sd_log": 1e-6, "method": "", "flat": False}
    d = SimpleNamespace(uncertainty={"keys": ["x"], "cov_log": np.array([[0.01]]), "draws": 6,
                                     "nuisance": 0.02})
    out = _with_nuisance(d, "x", 1.0, iv, (1e-3, 1e3))
    assert out["multiplier"] == pytest.approx(2.447, abs=2e-3)     # t(0.975, 6)
    assert math.log(out["high"]) == pytest.approx(out["multiplier"] * 0.1, rel=1e-6)
    d.uncertainty["draws"] = 1000
    assert (_with_nuisance(d, "x", 1.0, iv, (1e-3, 1e3))["multiplier"]
            == pytest.approx(1.96, abs=3e-3))


def test_interval_widened_by_the_search_resolution():
    """An estimate whose nearest evaluated neighbour is 20 % away in size: the interval holds
    at least the uniform spread of an optimum anywhere within half that distance."""
    from yaw_drake.diagnose.report import _with_grid
    iv = {"low": 0.99, "high": 1.01, "sd_log": 0.005, "method": "profile", "flat": False}
    fit = {"points": [(1.0, -10.0, None), (1.2, -8.0, None), (0.7, -5.0, None)]}
    out = _with_grid(fit, 1.0, iv, (1e-3, 1e3))
    sd_grid = 0.5 * math.log(1.2) / math.sqrt(3.0)
    assert out["sd_log_grid"] == pytest.approx(sd_grid)
    assert out["sd_log"] == pytest.approx(math.hypot(0.005, sd_grid))
    assert math.log(out["high"]) == pytest.approx(1.96 * out["sd_log"])
    assert _with_grid({"points": [(1.0, -10.0, None)]}, 1.0, iv, (1e-3, 1e3)) == iv
