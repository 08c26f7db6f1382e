"""The probability that a response exceeds a threshold, from plain Monte Carlo runs, and how
many runs it takes to show that it lies under a target.

* An estimate from n runs with k exceedances is k/n with the exact two-sided Clopper-Pearson
  interval (Clopper and Pearson 1934): the bounds are Beta quantiles,
  ``lo = Beta(alpha/2; k, n-k+1)`` and ``hi = Beta(1-alpha/2; k+1, n-k)``, with lo 0 at k 0 and
  hi 1 at k n. Its coverage is at least the level for every true p (it is conservative).
* A verification *shows* the target when the interval's upper bound lies below it. With zero
  exceedances the upper bound is ``1 - (alpha/2)**(1/n)``, so no verification shorter than
  the smallest n that brings that under the target can succeed (368 runs at 1 % and 95 %).
  ``runs_to_show`` goes further: if the true p is ``p_assumed`` (what the allocation aims
  at), the number of exceedances is Binomial(n, p_assumed), and the run count is the smallest
  n at which the upper bound falls under the target with at least ``pass_probability``.
  ``design_p`` is the inverse: the largest true p at which n runs pass with that probability.

Both rest on the duality of the Clopper-Pearson bound with the binomial tail: the upper bound
for k of n is below ``target`` exactly when ``P(Binomial(n, target) <= k) < alpha/2``, so the
largest k that still shows the target is ``binom.ppf(alpha/2, n, target) - 1``.
"""
import logging

import numpy as np
from scipy import stats

from ..errors import InputError, require

log = logging.getLogger(__name__)

METHOD = "monte_carlo (exact binomial, Clopper-Pearson)"


def _check_level(level, where):
    require(0.0 < level < 1.0, where, f"level must be in (0, 1), got {level!r}")


def binomial_ci(k: int, n: int, level=0.95) -> tuple:
    """Exact two-sided Clopper-Pearson interval (lo, hi) for k exceedances in n runs."""
    _check_level(level, "reliability.binomial_ci")
    require(n >= 1 and 0 <= k <= n, "reliability.binomial_ci",
            f"need 0 <= k <= n and n >= 1, got k={k!r}, n={n!r}")
    a = 1.0 - level
    lo = 0.0 if k == 0 else float(stats.beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(stats.beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def exceeds(y, threshold, two_sided=True) -> np.ndarray:
    """Boolean mask of the runs whose response exceeds ``threshold``: ``|y| > threshold``
    (two-sided, a kick either way) or ``y > threshold``. A failed run's NaN compares False,
    so the mask counts it as *not* exceeding: drop failed runs before estimating
    (``y = y[np.isfinite(y)]``); a warning is logged when NaN are present."""
    y = np.asarray(y, dtype=float)
    bad = int(np.count_nonzero(~np.isfinite(y)))
    if bad:
        log.warning("exceeds: %d non-finite responses (failed runs) counted as not exceeding; "
                    "drop them before estimating", bad)
    with np.errstate(invalid="ignore"):
        return (np.abs(y) > threshold) if two_sided else (y > threshold)


def _mask(exceed_mask, where):
    m = np.asarray(exceed_mask)
    require(m.ndim == 1 and len(m) >= 1, where, "need a non-empty 1-d mask of runs")
    require(m.dtype == bool or np.isin(m, (0, 1)).all(), where, "the mask must be boolean")
    return m.astype(bool)


def estimate(exceed_mask) -> dict:
    """P(exceed) from the runs' mask, with its exact 95 % interval."""
    m = _mask(exceed_mask, "reliability.estimate")
    n, k = len(m), int(m.sum())
    lo, hi = binomial_ci(k, n, 0.95)
    return {"p_exceed": k / n, "ci95": [lo, hi], "runs": n, "exceedances": k,
            "method": METHOD}


def convergence(exceed_mask, level=0.95, points=50) -> dict:
    """The running estimate over the runs in the order given, with its exact interval, at
    about ``points`` log-spaced run counts from 1 to n (always including n)."""
    _check_level(level, "reliability.convergence")
    m = _mask(exceed_mask, "reliability.convergence")
    n = len(m)
    ns = np.unique(np.round(np.geomspace(1, n, points)).astype(int))
    ks = np.cumsum(m)[ns - 1]
    bounds = [binomial_ci(int(k), int(i), level) for k, i in zip(ks, ns)]
    return {"n": ns.tolist(), "p": (ks / ns).tolist(), "lo": [b[0] for b in bounds],
            "hi": [b[1] for b in bounds], "level": level}


def _k_max(n, target, level):
    """Largest exceedance count whose upper bound at ``level`` is below ``target`` (-1: none)."""
    a = 1.0 - level
    return stats.binom.ppf(a / 2, n, target).astype(int) - 1


def min_runs(target, level=0.95) -> int:
    """Fewest runs at which zero exceedances show the target: 1 - (alpha/2)**(1/n) < target."""
    n = int(np.ceil(np.log((1.0 - level) / 2) / np.log1p(-target)))
    while 1.0 - ((1.0 - level) / 2) ** (1.0 / n) >= target:     # ceil on an exact ratio
        n += 1
    return n


def _check_p(target, where):
    require(0.0 < target < 1.0, where, f"target must be in (0, 1), got {target!r}")


def runs_to_show(target, p_assumed, pass_probability=0.9, level=0.95, max_runs=10**7) -> int:
    """Smallest n (at least ``min_runs(target)``) at which a verification of n runs, if the
    true probability is ``p_assumed``, gives an upper bound below ``target`` with at least
    ``pass_probability``. The pass probability is not monotone in n (it jumps when one more
    exceedance becomes allowed), so this is the first n that reaches it, found by scanning."""
    where = "reliability.runs_to_show"
    _check_p(target, where)
    _check_level(level, where)
    require(0.0 <= p_assumed < target, where,
            f"p_assumed must be in [0, target={target}), got {p_assumed!r}: a fleet at or "
            "above the target cannot be shown under it")
    require(0.0 < pass_probability < 1.0, where,
            f"pass_probability must be in (0, 1), got {pass_probability!r}")
    start = min_runs(target, level)
    chunk = 20000
    while start <= max_runs:
        n = np.arange(start, min(start + chunk, max_runs + 1))
        km = _k_max(n, target, level)
        ok = np.where(km >= 0, stats.binom.cdf(km, n, p_assumed), 0.0) >= pass_probability
        if ok.any():
            return int(n[np.argmax(ok)])
        start += chunk
        chunk *= 2
    raise InputError(where, f"no n up to {max_runs} shows {target} at p {p_assumed} with "
                     f"probability {pass_probability}: aim the allocation lower")


def design_p(target, n, pass_probability=0.9, level=0.95) -> float:
    """Largest true probability at which n runs show ``target`` (upper bound below it) with
    at least ``pass_probability``: with k* the largest count that passes, the p at which
    ``P(Binomial(n, p) <= k*) = pass_probability``, i.e. ``Beta(1 - pass; k*+1, n-k*)``.
    0 when n is below ``min_runs(target)`` (no outcome passes)."""
    where = "reliability.design_p"
    _check_p(target, where)
    _check_level(level, where)
    require(int(n) >= 1, where, f"n must be >= 1, got {n!r}")
    require(0.0 < pass_probability < 1.0, where,
            f"pass_probability must be in (0, 1), got {pass_probability!r}")
    k = int(_k_max(np.array([int(n)]), target, level)[0])
    if k < 0:
        return 0.0
    return float(stats.beta.ppf(1.0 - pass_probability, k + 1, int(n) - k))
