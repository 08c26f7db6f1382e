"""Candidates: one effect at one location on top of the effects already named, its size fitted
to every record at once.

* ``Case``: one record (its drive and residual problem); a model is the baseline of each
  case plus a tuple of ``(effect, location, size)``, put in through the library's switch;
* screening (``predict``): from a candidate's signature at its reference size (one run per
  record), the size that a linear scaling of the signature would fit and the weighted share
  of the residual it would explain;
* ``fit_candidate`` (a Dask task: every run inside the worker): a bounded search over
  u = log(size) for the minimum of -2 log L_eff summed over the records, starting from the
  screening's size: a coarse bracket, then safeguarded parabolic steps through the best three
  points (the cost of a clearance or a breakaway is not smooth, so the steps never leave the
  bracket of evaluated points without a new evaluation); returns every evaluation, the best
  outputs and a neighbour's (a finite-difference sensitivity);
* ``fit_joint`` (a Dask task): the sizes of several named effects searched together (a bounded
  search in their log sizes): effects fitted one at a time share what each
  explains of the other (a friction fitted first takes up part of a clearance's lost motion),
  and where their sizes are correlated the minimum lies along a diagonal that one-at-a-time
  steps approach slowly or, on this rough cost, not at all: a space-filling (Sobol) design
  around the start, then a simplex (Nelder-Mead) from its best point;
* ``interval``: the 95 % interval of the size from the profile of -2 log L_eff in u, a parabola
  through the evaluations near the optimum (its curvature is the Hessian), chi^2_1 = 3.84.
"""
from __future__ import annotations

import dataclasses as dc
import functools
import math

import numpy as np

from ..model.config import load_scenario
from . import effects as E
from .evaluate import Job, run_job


@dc.dataclass
class Case:
    drive: object                 # driving.Drive
    problem: object               # residuals.Problem
    channels: tuple               # channels asked of every run (outputs, then the rest)
    extra: tuple = ()
    ref: object = None            # the Drive whose baseline the sizes of a model refer to
                                  # (the first record's; None: this one)

    def job(self, model: tuple, tag: str = "", extra: bool = False) -> Job:
        return Job.make(self.drive.scenario_name, overrides_for(self.drive, model, self.ref),
                        self.drive.duration_s, self.problem.t, self.channels,
                        self.extra if extra else (), tag)


@functools.lru_cache(maxsize=16)
def _baseline(name, overrides):
    return load_scenario(name, overrides=list(overrides))


def baseline_scenario(drive):
    return _baseline(drive.scenario_name, tuple(drive.overrides))


def overrides_for(drive, model: tuple, ref=None) -> list:
    """The drive's --set strings and those of each (effect, location, size) of ``model``.

    Sizes are departures from the baseline of ``ref`` (the first record's drive; default this
    one). Records of one unit share the effect's absolute parameter: another maneuver's
    scenario may hold another nominal value there (the static sweep has no friction), so the
    size is converted through the absolute value; where that baseline already holds as much,
    the effect adds nothing."""
    sc = baseline_scenario(drive)
    rsc = baseline_scenario(ref) if ref is not None and ref is not drive else sc
    out = list(drive.overrides)
    for effect, location, size in model:
        if rsc is not sc:
            e = E.EFFECTS[effect]
            absolute = e.values_at(size, e.base(rsc, location))
            size = e.size_of(absolute, e.base(sc, location))
            if size <= 0:
                continue
        out += E.at_size(sc, effect, location, size).overrides(sc)
    return out


def available(drive, effect) -> bool:
    return not E.EFFECTS[effect].unavailable(baseline_scenario(drive))


def score(cases, outs) -> tuple:
    """(sum of -2 log L_eff, [excess per case], [residuals per case]) of run outputs, or
    (inf, ...) when a run failed."""
    if any(o is None or "error" in o for o in outs):
        return math.inf, [math.inf] * len(cases), None
    total, exc, res = 0.0, [], []
    for c, o in zip(cases, outs):
        r = c.problem.residuals(o["y"])
        total += c.problem.m2ll(r)
        exc.append(c.problem.excess(r))
        res.append(r)
    return total, exc, res


# ---------------------------------------------------------------------------
# screening
def predict(case, base_y: dict, sig_y: dict) -> dict:
    """Linear-scaling prediction for one record: alpha (size / reference size), explained
    share of the weighted residual, the signature's excess at the reference size, and the
    excess of the run at the reference size itself (``excess_ref``)."""
    p = case.problem
    num = den = tot = sig_exc = 0.0
    for c in p.channels:
        k = p.masks[c]
        a, b, r0 = p.calibrate(c, base_y[c])
        s = (np.asarray(sig_y[c]) - np.asarray(base_y[c]))[k]
        w = 1.0 / max(np.mean(r0 ** 2), p.sigma[c] ** 2)
        num += w * float(r0 @ s)
        den += w * float(s @ s)
        tot += w * float(r0 @ r0)
        sig_exc += np.mean(s ** 2) / p.spans[c] ** 2
    alpha = num / den if den > 0 else 0.0
    explained = (num * num / den / tot) if (den > 0 and tot > 0 and alpha > 0) else 0.0
    return {"alpha": alpha, "explained": explained, "num": num, "den": den, "tot": tot,
            "signature_excess": sig_exc / len(p.channels),
            "excess_ref": p.excess(p.residuals(sig_y))}


SIGNATURE_MULTIPLE = 2.0    # signatures at >= this x the detection threshold (signature_size)


def signature_size(effect: str, key: str, detection: list) -> float:
    """The size a candidate's signature (screening, isolability) is run at: its reference
    size, or ``SIGNATURE_MULTIPLE`` x its calibrated detection threshold on the most sensitive
    record (``detection``: per record, key -> threshold size) where that is larger: a PCU
    support compliance 5x nominal leaves no trace on a pedal release, whose threshold is
    ~150x, and a signature below the threshold screens as noise."""
    e = E.EFFECTS[effect]
    det = [d[key] for d in detection if key in d]
    size = max(e.reference_size, SIGNATURE_MULTIPLE * min(det)) if det else e.reference_size
    return min(size, e.size_bounds[1])


def calibrated_part(s, m):
    """The part of a signature s that a sensor's scale and bias on the model values m cannot
    take up (its residual after least squares on [m, 1])."""
    A = np.column_stack([m, np.ones_like(m)])
    coef, *_ = np.linalg.lstsq(A, s, rcond=None)
    return s - A @ coef


def combine(preds: list, current_excess: list, thresholds: list) -> dict:
    """One screening score over several records: the linear prediction (sums of the weighted
    inner products) and the share of the current excess (in threshold units) that the run at
    the reference size removed; ``explained`` is the larger of the two."""
    num = sum(q["num"] for q in preds)
    den = sum(q["den"] for q in preds)
    tot = sum(q["tot"] for q in preds)
    alpha = num / den if den > 0 else 0.0
    linear = (num * num / den / tot) if (den > 0 and tot > 0 and alpha > 0) else 0.0
    cur = sum(e / t for e, t in zip(current_excess, thresholds))
    ref = sum(q["excess_ref"] / t for q, t in zip(preds, thresholds))
    at_ref = max(0.0, 1.0 - ref / cur) if cur > 0 else 0.0
    return {"alpha": alpha, "explained_linear": linear, "explained_at_reference": at_ref,
            "explained": max(linear, at_ref),
            "signature_excess": float(np.mean([q["signature_excess"] for q in preds]))}


# ---------------------------------------------------------------------------
# the fit (a Dask task)
@dc.dataclass
class FitTask:
    cases: list
    fixed: tuple                  # ((effect, location, size), ...) already in the model
    effect: str
    location: str
    start_size: float
    known: list = dc.field(default_factory=list)   # [(size, outputs per case)] already run
    budget: int = 8
    refit_fixed: bool = False     # not used by the search itself (the workflow refits)
    step: float = math.log(2.0)   # first bracketing step in log(size)


def fit_candidate(task: FitTask) -> dict:
    """Bounded search of the candidate's size (module doc). Returns {'points': [(size, J,
    excess per case)], 'size', 'J', 'outputs' (best, per case), 'neighbour': (size, outputs)}."""
    e = E.EFFECTS[task.effect]
    lo, hi = (math.log(b) for b in e.size_bounds)
    pts = {}          # u -> (J, excess, outputs)
    evals = [0]

    def f(u):
        u = min(max(u, lo), hi)
        for v in pts:
            if abs(v - u) < 1e-3:
                return pts[v][0]
        model = tuple(task.fixed) + ((task.effect, task.location, math.exp(u)),)
        outs = [run_job(c.job(model)) for c in task.cases]
        evals[0] += sum(o.get("evals", 0) for o in outs)
        J, exc, _ = score(task.cases, outs)
        pts[u] = (J, exc, outs)
        return J

    for size, outs in task.known:
        J, exc, _ = score(task.cases, outs)
        pts[math.log(size)] = (J, exc, outs)
    u0 = min(max(math.log(max(task.start_size, 1e-300)), lo), hi)
    n0 = len(pts)
    f(u0)
    # coarse bracket: step outwards (a factor of 2 by default) until the cost rises on both sides
    step = task.step
    for direction in (-1.0, 1.0):
        u = u0
        while len(pts) - n0 < task.budget:
            un = min(max(u + direction * step, lo), hi)
            if abs(un - u) < 1e-6:
                break
            if f(un) > f(u):
                break
            u = un
    # parabolic refinement through the best three points
    while len(pts) - n0 < task.budget:
        us = sorted(pts)
        js = [pts[v][0] for v in us]
        i = int(np.argmin(js))
        if i == 0 or i == len(us) - 1:
            if us[i] in (lo, hi) or abs(us[i] - lo) < 1e-6 or abs(us[i] - hi) < 1e-6:
                break
            f(us[i] + (-step if i == 0 else step))
            continue
        (a, fa), (b, fb), (c, fc) = (us[i - 1], js[i - 1]), (us[i], js[i]), (us[i + 1], js[i + 1])
        den = (b - a) * (fb - fc) - (b - c) * (fb - fa)
        num = (b - a) ** 2 * (fb - fc) - (b - c) ** 2 * (fb - fa)
        un = b - 0.5 * num / den if den != 0 else 0.5 * (a + b)
        if not (a < un < c) or not math.isfinite(un):
            un = 0.5 * (a + b) if (b - a) > (c - b) else 0.5 * (b + c)
        if min(abs(un - v) for v in us) < 0.03:      # 3 % in size: well inside any interval
            break
        f(un)
    us = sorted(pts)
    best = min(us, key=lambda v: pts[v][0])
    others = [v for v in us if v != best and math.isfinite(pts[v][0])]
    nb = min(others, key=lambda v: abs(v - best)) if others else None
    return {"effect": task.effect, "location": task.location,
            "points": [(math.exp(v), pts[v][0], pts[v][1]) for v in us],
            "size": math.exp(best), "J": pts[best][0], "excess": pts[best][1],
            "outputs": pts[best][2],
            "neighbour": (math.exp(nb), pts[nb][2]) if nb is not None else None,
            "runs": len(pts) - n0, "evals": evals[0],
            "n_eff_fit": float(sum(c.problem.total_n_eff() for c in task.cases))}


JOINT_SPAN = math.log(1.6)        # fit_joint's design half-width around the start, log(size)


@dc.dataclass
class JointTask:
    cases: list
    model: tuple                  # ((effect, location, size), ...): every size searched
    budget: int = 16              # model runs (each one run per case)
    span: float = JOINT_SPAN      # the design's half-width around the start, in log(size)
    step: float = math.log(1.15)  # the simplex's first edge in log(size)
    seed: int = 0


def fit_joint(task: JointTask) -> dict:
    """The sizes of ``task.model`` searched together (module doc). Returns {'sizes', 'J',
    'excess', 'outputs', 'runs', 'evals'} of the best evaluation (the start's when no step
    improved on it)."""
    from scipy.optimize import minimize
    from scipy.stats import qmc
    bounds = [tuple(math.log(b) for b in E.EFFECTS[e].size_bounds) for e, _, _ in task.model]
    clip = lambda u: [min(max(x, lo), hi) for x, (lo, hi) in zip(u, bounds)]  # noqa: E731
    pts, evals = {}, [0]

    def f(u):
        u = clip(u)
        key = tuple(round(x, 4) for x in u)
        if key not in pts:
            model = tuple((e, loc, math.exp(x)) for (e, loc, _), x in zip(task.model, u))
            outs = [run_job(c.job(model)) for c in task.cases]
            evals[0] += sum(o.get("evals", 0) for o in outs)
            J, exc, _ = score(task.cases, outs)
            pts[key] = (J, exc, outs, u)
        J = pts[key][0]
        return J if math.isfinite(J) else 1e300

    u0 = clip([math.log(s) for _, _, s in task.model])
    f(u0)
    # the cost of a friction or a clearance is rough at the scale of a few per cent (each size
    # moves the instants of stick and of contact): a space-filling design around the start
    # first (scrambled Sobol, seeded), then a simplex from the best point
    n = len(u0)
    m = max(2, 2 ** int(math.log2(max(task.budget // 2, 2))))   # a power of 2 (Sobol)
    for z in qmc.Sobol(n, scramble=True, seed=task.seed).random(m):
        f([x + task.span * (2.0 * zi - 1.0) for x, zi in zip(u0, z)])
    ub = min(pts.values(), key=lambda p: p[0])[3]
    left = task.budget - len(pts)
    if left > n:
        simplex = [ub] + [clip([x + (task.step if i == j else 0.0) for j, x in enumerate(ub)])
                          for i in range(n)]
        minimize(f, ub, method="Nelder-Mead", bounds=bounds,
                 options={"initial_simplex": np.array(simplex), "maxfev": left,
                          "xatol": 0.02, "fatol": 1e-9})
    J, exc, outs, u = min(pts.values(), key=lambda p: p[0])
    return {"sizes": [math.exp(x) for x in u], "J": J, "excess": exc, "outputs": outs,
            "runs": len(pts), "evals": evals[0]}


def interval(points, best_size, J_scale: float = 1.0, bounds=None) -> dict:
    """95 % interval of the size from a parabola in u = log(size) through the evaluations
    within reach of the optimum (module doc). ``J_scale`` rescales -2 log L_eff to the
    effective sample sizes of the final residual."""
    pts = sorted((math.log(s), J * J_scale) for s, J, _ in points if math.isfinite(J))
    ub = math.log(best_size)
    near = sorted(pts, key=lambda p: abs(p[0] - ub))[:5]
    out = {"method": "profile of -2 log L_eff in log(size), parabola through the evaluations "
                     "near the optimum (Hessian); chi2_1 95 % = 3.84",
           "flat": False, "at_bound": False}
    lo_b, hi_b = (math.log(b) for b in bounds) if bounds else (-math.inf, math.inf)
    out["at_bound"] = bool(abs(ub - lo_b) < 1e-3 or abs(ub - hi_b) < 1e-3)
    if len(near) < 3:
        out.update({"low": None, "high": None, "sd_log": None, "flat": True})
        return out
    u = np.array([p[0] for p in near])
    j = np.array([p[1] for p in near])
    A = np.column_stack([(u - ub) ** 2, u - ub, np.ones_like(u)])
    (c2, c1, c0), *_ = np.linalg.lstsq(A, j, rcond=None)
    if c2 <= 0:
        out.update({"low": math.exp(lo_b) if math.isfinite(lo_b) else 0.0,
                    "high": math.exp(hi_b) if math.isfinite(hi_b) else None,
                    "sd_log": None, "flat": True})
        return out
    sd = math.sqrt(1.0 / c2)          # J = (u - u*)^2 / sd^2 + const (J is -2 log L)
    half = 1.96 * sd
    lo, hi = max(ub - half, lo_b, -700.0), min(ub + half, hi_b, 700.0)   # exp() stays finite
    out.update({"low": math.exp(lo), "high": math.exp(hi), "sd_log": sd,
                "flat": bool(half > math.log(10.0))})
    return out
