"""What the named effects' sizes are worth: the nuisance part of their uncertainty, and their
correlations.

The profile of -2 log L_eff gives the statistical part of an interval (``fitting.interval``),
which knows the noise but not the nuisance: a unit whose masses, stiffnesses, feel springs or
gains differ from nominal by up to +-F moves the estimate too. So the augmented model is run
with ``draws`` nuisance draws at the assumed F (``nuisance.perturbation``, the same draw as
``synth --perturb``), and each draw's change of the outputs is projected, to first order, onto
the named effects' sensitivities (one run each, log size + ``DU``), after the part a sensor's
calibration takes up is removed (``fitting.calibrated_part``), weighting each channel by its
remaining residual variance. The spread of those shifts is the nuisance covariance; it is
added to the statistical variance (quadrature) for the 95 % interval. The same normal matrix
gives the correlations between named effects (|r| > 0.95 flagged).
"""
from __future__ import annotations

import math

import numpy as np

from .fitting import calibrated_part

DU = 0.15           # step in log(size) of the sensitivity runs
DRAWS = 10         # nuisance draws; the interval's multiplier is Student's t at their
                   # effective degrees of freedom (report._with_nuisance)
SEED0 = 1000


def _stack(problems, base_outs, outs, weights):
    parts = []
    for p, ob, o, w in zip(problems, base_outs, outs, weights):
        for c in p.channels:
            k = p.masks[c]
            m = np.asarray(ob["y"][c])[k]
            d = np.asarray(o["y"][c])[k] - m
            parts.append(calibrated_part(d, m) * math.sqrt(w[c]))
    return np.concatenate(parts)


def spread(problems, final_outs, sens_outs: list, draw_outs: list, residuals) -> dict:
    """{'cov_log': nuisance covariance of log sizes, 'corr': correlations of the named
    effects' estimates, 'shifts': per draw}; ``sens_outs``: per named effect the outputs at
    log size + DU; ``draw_outs``: per draw the outputs of the perturbed augmented model."""
    weights = [{c: 1.0 / max(np.mean(r[c] ** 2), p.sigma[c] ** 2) for c in p.channels}
               for p, r in zip(problems, residuals)]
    cols = [_stack(problems, final_outs, s, weights) / DU for s in sens_outs]
    D = np.column_stack(cols)
    shifts = []
    for o in draw_outs:
        if o is None:
            continue
        dy = _stack(problems, final_outs, o, weights)
        x, *_ = np.linalg.lstsq(D, dy, rcond=None)
        shifts.append(x)
    n = D.shape[1]
    S = np.array(shifts) if shifts else np.zeros((0, n))
    cov = S.T @ S / len(S) if len(S) else np.full((n, n), np.nan)
    N = D.T @ D
    try:
        inv = np.linalg.inv(N)
        sd = np.sqrt(np.maximum(np.diag(inv), 1e-300))
        corr = inv / np.outer(sd, sd)
    except np.linalg.LinAlgError:
        corr = np.full((n, n), np.nan)
    return {"cov_log": cov, "corr": corr, "shifts": S, "draws": len(S)}
