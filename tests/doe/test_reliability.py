"""P(exceed) from Monte Carlo runs: the exact interval against scipy's binomtest and against its
own coverage, the run counts against a brute-force scan over every outcome."""
import math

import numpy as np
import pytest
from scipy import stats

from yaw_drake.doe import reliability as rel
from yaw_drake.errors import InputError


@pytest.mark.parametrize("k,n", [(0, 10), (1, 10), (3, 50), (7, 1000), (50, 50), (12, 13)])
def test_binomial_ci_is_clopper_pearson(k, n):
    lo, hi = rel.binomial_ci(k, n)
    ref = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    assert lo == pytest.approx(ref.low, abs=1e-12)
    assert hi == pytest.approx(ref.high, abs=1e-12)
    assert lo <= k / n <= hi


def test_binomial_ci_ends():
    lo, hi = rel.binomial_ci(0, 300)
    assert lo == 0.0
    assert hi == pytest.approx(1 - 0.025 ** (1 / 300))
    assert hi == pytest.approx(0.0122, abs=5e-5)          # the 1.22 %
    assert rel.binomial_ci(20, 20)[1] == 1.0


@pytest.mark.parametrize("p,n", [(0.05, 40), (0.01, 400), (0.3, 25)])
def test_binomial_ci_covers_at_least_the_level(p, n):
    """Exact coverage (a sum over every outcome, no sampling) is at least 95 %."""
    cover = sum(stats.binom.pmf(k, n, p) for k in range(n + 1)
                if rel.binomial_ci(k, n)[0] <= p <= rel.binomial_ci(k, n)[1])
    assert cover >= 0.95


def test_min_runs_at_one_percent():
    n = rel.min_runs(0.01)
    assert 1 - 0.025 ** (1 / n) < 0.01 <= 1 - 0.025 ** (1 / (n - 1))
    assert n == math.ceil(math.log(0.025) / math.log(0.99))
    assert rel.runs_to_show(0.01, 0.0) == n               # p 0: zero exceedances for sure


def _pass_probability(n, target, p):
    """Brute force: the probability that the Clopper-Pearson upper bound is below target."""
    return sum(stats.binom.pmf(k, n, p) for k in range(n + 1)
               if rel.binomial_ci(k, n)[1] < target)


def test_runs_to_show_is_the_first_n_that_passes():
    target, p = 0.05, 0.01
    n = rel.runs_to_show(target, p, pass_probability=0.9)
    assert _pass_probability(n, target, p) >= 0.9
    for m in range(rel.min_runs(target), n):
        assert _pass_probability(m, target, p) < 0.9


def test_runs_to_show_grows_as_the_fleet_nears_the_target():
    ns = [rel.runs_to_show(0.01, p) for p in (0.0, 0.001, 0.003, 0.006)]
    assert ns == sorted(ns) and ns[0] < ns[-1]


def test_design_p_inverts_runs_to_show():
    target, n = 0.05, 400
    p = rel.design_p(target, n, pass_probability=0.9)
    assert 0 < p < target
    assert _pass_probability(n, target, p) == pytest.approx(0.9, abs=1e-6)
    assert _pass_probability(n, target, 1.05 * p) < 0.9
    assert rel.runs_to_show(target, 0.999 * p) <= n
    assert rel.design_p(0.01, 300) == 0.0                 # 300 runs cannot show 1 %


def test_exceeds_and_nan():
    y = np.array([-0.3, -0.1, 0.05, 0.2, np.nan])
    assert rel.exceeds(y, 0.15).tolist() == [True, False, False, True, False]
    assert rel.exceeds(y, 0.15, two_sided=False).tolist() == [False, False, False, True, False]


def test_estimate_and_convergence_agree():
    rng = np.random.default_rng(3)
    m = rng.random(2000) < 0.02
    est = rel.estimate(m)
    assert est["runs"] == 2000 and est["exceedances"] == int(m.sum())
    assert est["ci95"][0] <= est["p_exceed"] <= est["ci95"][1]
    conv = rel.convergence(m)
    assert 30 <= len(conv["n"]) <= 50 and conv["n"][-1] == 2000
    assert np.all(np.diff(conv["n"]) > 0)
    assert conv["p"][-1] == est["p_exceed"]
    assert [conv["lo"][-1], conv["hi"][-1]] == est["ci95"]
    assert np.all(np.array(conv["lo"]) <= np.array(conv["p"]))
    assert np.all(np.array(conv["p"]) <= np.array(conv["hi"]))


@pytest.mark.parametrize("call", [lambda: rel.binomial_ci(5, 3), lambda: rel.binomial_ci(1, 0),
                                  lambda: rel.runs_to_show(0.01, 0.02),
                                  lambda: rel.estimate(np.array([])),
                                  lambda: rel.design_p(1.5, 100)])
def test_bad_input(call):
    with pytest.raises(InputError):
        call()
