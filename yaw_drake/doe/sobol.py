"""Sobol indices with intervals from the Monte Carlo runs themselves, through a polynomial
chaos metamodel (OpenTURNS ``FunctionalChaosSobolIndices``; Sudret 2008).

* The runs' unit-cube coordinates are the inputs: each is a factor's CDF value under the
  fleet's distribution, independent Uniform(0, 1), so the indices are with respect to the
  fleet's distributions. Correlated tolerances are not handled: the inputs are assumed
  independent, and the result says so under ``assumption``.
* The PCE is ``metamodel.fit(kind="pce")``: sparse (LARS), its total degree chosen by K-fold
  cross-validation; its ``q2`` is reported, since the indices are those of the metamodel and
  mean little for the model where it predicts poorly. The indices are sums of squared
  coefficients over the variance, so they are non-negative and at most 1 by construction (no
  clipping), and S1 <= ST for every factor.
* Intervals: bootstrap over the runs (``bootstrap`` resamples with replacement, two-sided
  percentile intervals at ``level``). Each resample refits the expansion: ``refit="select"``
  chooses the terms again by LARS at the degree chosen on all runs (the selection's own
  variability counted; 11-20 s a fit at 1,000 runs and 14 inputs, degree 5-8); ``"basis"``
  (what ``"auto"`` takes beyond ``metamodel.MANY_DIMS`` inputs) keeps the terms chosen on all
  runs and refits their coefficients by least squares (milliseconds a resample), so the
  selection is held fixed and the interval is the coefficients' sampling scatter.
  Either way the intervals measure the runs' sampling scatter, not the truncation of the
  basis: a basis that cannot hold an interaction biases every resample alike (Ishigami with
  q 0.5: ST(x1) 0.545 in [0.528, 0.554] against the exact 0.558), hence the full basis in
  few dimensions (``metamodel.default_q``) and the ``q2`` beside the indices.
* Convergence: the indices on the first n/8, n/4, n/2 and all n runs in the order given (the
  expansion refitted at the same degree, its terms selected again). ``converged`` is True
  when the last doubling (n/2 to n) moved
  no index (S1 or ST of any factor) by more than the half-width of its bootstrap interval at n.
"""
import logging

import numpy as np
import openturns as ot

from ..errors import require
from . import metamodel

log = logging.getLogger(__name__)

ASSUMPTION = ("inputs independent (the factors' probability coordinates are sampled "
              "independently; correlated tolerances are not modelled)")
METHOD = ("Sobol first-order and total indices of a sparse polynomial chaos expansion "
          "(OpenTURNS FunctionalChaosSobolIndices), fitted on the Monte Carlo runs; "
          "intervals: percentile bootstrap over the runs, PCE refitted per resample")
METHOD_BASIS = METHOD.replace("PCE refitted per resample",
                              "the selected terms' coefficients refitted per resample")


def _indices(result, k):
    s = ot.FunctionalChaosSobolIndices(result)
    return (np.array([s.getSobolIndex(i) for i in range(k)]),
            np.array([s.getSobolTotalIndex(i) for i in range(k)]))


def _basis(result, U):
    """(Psi, multi-indices) of a FunctionalChaosResult's selected terms at ``U``."""
    Z = ot.Sample(np.asarray(result.getTransformation()(ot.Sample(U))))
    basis = result.getReducedBasis()
    psi = np.column_stack([np.asarray(basis[j](Z)).ravel() for j in range(basis.getSize())])
    enum = result.getOrthogonalBasis().getEnumerateFunction()
    return psi, np.array([list(enum(int(i))) for i in result.getIndices()])


def indices_of(coef, multi):
    """S1 and ST of an orthonormal expansion from its coefficients and multi-indices."""
    c2 = np.asarray(coef, float) ** 2
    order = multi.sum(axis=1)
    var = c2[order > 0].sum()
    k = multi.shape[1]
    if var <= 0:
        return np.zeros(k), np.zeros(k)
    s1 = np.array([c2[(multi[:, i] > 0) & (order == multi[:, i])].sum() for i in range(k)])
    st = np.array([c2[multi[:, i] > 0].sum() for i in range(k)])
    return s1 / var, st / var


def sobol_indices(U, y, names, bootstrap=100, seed=0, level=0.95, meta=None,
                  refit="auto") -> dict:
    """First-order and total Sobol indices of ``y`` over the unit-cube runs ``U`` (n, k),
    with bootstrap intervals and a convergence check (module docstring); NaN rows dropped.
    ``meta``: the PCE ``metamodel.fit`` already made on these runs (else fitted here)."""
    where = "sobol.sobol_indices"
    U = np.atleast_2d(np.asarray(U, dtype=float))
    names = list(names)
    require(U.shape[1] == len(names), where,
            f"{len(names)} names for {U.shape[1]} columns of U")
    require(0.0 < level < 1.0, where, f"level must be in (0, 1), got {level!r}")
    require(int(bootstrap) >= 10, where, f"bootstrap must be >= 10, got {bootstrap!r}")
    y = np.asarray(y, dtype=float).ravel()
    ok = np.isfinite(y) & np.all(np.isfinite(U), axis=1)
    U, y = U[ok], y[ok]
    n, k = U.shape
    if meta is None or meta.kind != "pce" or meta.n != n:
        meta = metamodel.fit(U, y, kind="pce", seed=seed)
    degree, q = meta.settings["degree"], meta.settings["q_norm"]
    s1, st = _indices(meta.result, k)
    if refit == "auto":
        refit = "basis" if k > metamodel.MANY_DIMS else "select"
    require(refit in ("select", "basis"), where, f"refit must be select or basis, got {refit!r}")
    rng = np.random.default_rng(seed)
    boot_1, boot_t = np.empty((int(bootstrap), k)), np.empty((int(bootstrap), k))
    psi, multi = _basis(meta.result, U) if refit == "basis" else (None, None)
    for b in range(int(bootstrap)):
        pick = rng.integers(0, n, n)
        if refit == "basis":
            coef = np.linalg.lstsq(psi[pick], y[pick], rcond=None)[0]
            boot_1[b], boot_t[b] = indices_of(coef, multi)
        else:
            boot_1[b], boot_t[b] = _indices(metamodel.fit_pce(U[pick], y[pick], degree, q), k)
    a = (1.0 - level) / 2
    ci_1 = np.quantile(boot_1, [a, 1 - a], axis=0)
    ci_t = np.quantile(boot_t, [a, 1 - a], axis=0)
    sizes = [m for m in (n // 8, n // 4, n // 2) if m >= 2 * metamodel.FOLDS] + [n]
    conv = {"n": sizes, **{nm: {"S1": [], "ST": []} for nm in names}}
    for m in sizes:
        c1, ct = (s1, st) if m == n else _indices(metamodel.fit_pce(U[:m], y[:m], degree, q), k)
        for j, nm in enumerate(names):
            conv[nm]["S1"].append(float(c1[j]))
            conv[nm]["ST"].append(float(ct[j]))
    converged = False
    if len(sizes) >= 2 and sizes[-2] == n // 2:
        half_1, half_t = (ci_1[1] - ci_1[0]) / 2, (ci_t[1] - ci_t[0]) / 2
        move_1 = np.abs([conv[nm]["S1"][-1] - conv[nm]["S1"][-2] for nm in names])
        move_t = np.abs([conv[nm]["ST"][-1] - conv[nm]["ST"][-2] for nm in names])
        converged = bool(np.all(move_1 <= half_1) and np.all(move_t <= half_t))
    indices = {nm: {"S1": float(s1[j]), "S1_ci95": [float(ci_1[0, j]), float(ci_1[1, j])],
                    "ST": float(st[j]), "ST_ci95": [float(ci_t[0, j]), float(ci_t[1, j])]}
               for j, nm in enumerate(names)}
    log.info("sobol: %d runs, PCE degree %d, q2 %.3f, converged %s", n, degree, meta.q2,
             converged)
    return {"indices": indices, "method": METHOD if refit == "select" else METHOD_BASIS,
            "level": level, "bootstrap": int(bootstrap),
            "runs": int(n), "degree": int(degree), "q_norm": float(q), "q2": float(meta.q2),
            "refit": refit,
            "convergence": conv, "converged": converged,
            "converged_rule": ("the last doubling of the runs moved no S1 or ST by more than "
                               "its bootstrap interval's half-width"),
            "assumption": ASSUMPTION}
