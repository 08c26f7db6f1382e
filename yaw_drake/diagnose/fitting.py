"""Candidates: one effect at one location on top of the effects already named, its size fitted
to every record at once.

* ``Case``: one record (its drive and residual problem); a model is the baseline of each
  case plus a tuple of ``(effect, location, size)``, put in through the library's switch;
* screening (``predict``): from a candidate's signature at its reference size (one run per
  record), the size that a linear scaling of the signature would fit and the weighted share
  of the residual it would explain; the fit starts where the cost is least along the secant
  of the calibrated residual between size 0 and the reference size (``combine``);
* ``fit_candidate`` (a Dask task: every run inside the worker): a bounded search over
  u = log(size) for the minimum of -2 log L_eff summed over the records, from the screening's
  start: each step a Gauss-Newton step on the residual vectors of the best evaluations
  (``model_step``: the residual interpolated in the size, linear through two, quadratic
  through three), inside the bracket of evaluated points and a factor 4 of the best; where
  that model puts the optimum at an evaluation the search brackets it, then takes
  golden-section steps into the larger side of the bracket whose end costs more than
  ``LEVEL_DJ`` above the best (a clearance's residual bends sharply above its optimum, where
  the model misses); it stops early when no side needs it (the cost is smooth in
  the size: the 25-27 % errors of front clearances came from a start 5-9x too small and a
  factor-2 walk that spent the budget before any refinement); returns every evaluation, the
  best outputs and a neighbour's (a finite-difference sensitivity);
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
    """Linear-scaling prediction for one record: the explained share of the weighted residual
    (``num``, ``den``, ``tot``: the signature against the residual), the signature's excess at
    the reference size, the excess of the run at the reference size itself (``excess_ref``),
    and the size ratio the fit starts from (``fit_num`` / ``fit_den``, see ``combine``)."""
    p = case.problem
    num = den = tot = sig_exc = fit_num = fit_den = 0.0
    r_ref = p.residuals(sig_y)
    for c in p.channels:
        k = p.masks[c]
        a, b, r0 = p.calibrate(c, base_y[c])
        s = (np.asarray(sig_y[c]) - np.asarray(base_y[c]))[k]
        w = 1.0 / max(np.mean(r0 ** 2), p.sigma[c] ** 2)
        num += w * float(r0 @ s)
        den += w * float(s @ s)
        tot += w * float(r0 @ r0)
        sig_exc += np.mean(s ** 2) / p.spans[c] ** 2
        # the secant of the calibrated residual between size 0 and the reference size, in the
        # fit's own metric (mean squares over the spans, as -2 log L_eff)
        d = r_ref[c] - r0
        wf = 1.0 / (len(d) * len(p.channels) * p.spans[c] ** 2)
        fit_num -= wf * float(r0 @ d)
        fit_den += wf * float(d @ d)
    alpha = num / den if den > 0 else 0.0
    explained = (num * num / den / tot) if (den > 0 and tot > 0 and alpha > 0) else 0.0
    # records weighted as in -2 log L_eff: N_eff / mean square of the residual
    s0 = p.raw_gap(p.residuals(base_y)) ** 2
    scale = (p.total_n_eff() if p.n_eff else 1.0) / max(s0, 1e-300)
    return {"alpha": alpha, "explained": explained, "num": num, "den": den, "tot": tot,
            "fit_num": scale * fit_num, "fit_den": scale * fit_den,
            "signature_excess": sig_exc / len(p.channels),
            "excess_ref": p.excess(r_ref)}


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
    the reference size removed; ``explained`` is the larger of the two.

    ``alpha`` (the fit's start, as a multiple of the reference size) is the minimum of the fit's
    cost along the secant of the *calibrated* residual between size 0 and the reference size
    (``alpha_linear``: the signature's own scaling onto the residual, which a sensor's scale
    and bias take up: what calibration leaves of a front rod-end clearance's signature on the
    position channels is ~27 % of it (norm), and that scaling started its fits 5-9x too
    small on pedal releases)."""
    num = sum(q["num"] for q in preds)
    den = sum(q["den"] for q in preds)
    tot = sum(q["tot"] for q in preds)
    alpha_lin = num / den if den > 0 else 0.0
    linear = (num * num / den / tot) if (den > 0 and tot > 0 and alpha_lin > 0) else 0.0
    f_num = sum(q.get("fit_num", 0.0) for q in preds)
    f_den = sum(q.get("fit_den", 0.0) for q in preds)
    alpha = f_num / f_den if f_den > 0 else alpha_lin
    cur = sum(e / t for e, t in zip(current_excess, thresholds))
    ref = sum(q["excess_ref"] / t for q, t in zip(preds, thresholds))
    at_ref = max(0.0, 1.0 - ref / cur) if cur > 0 else 0.0
    return {"alpha": alpha, "alpha_linear": alpha_lin, "explained_linear": linear,
            "explained_at_reference": at_ref,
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


TRUST = math.log(4.0)      # the search's largest step from its best evaluation, in log(size)
RESOLUTION = 0.03          # a step nearer than this to an evaluation (3 % in size) is not run
PROBE = math.log(1.25)     # the bracketing step beside an optimum the model converged on
LEVEL_DJ = 2.0             # a bracket end less than this above the best (-2 log L units;
                           # chi2_1 95 % is 3.84) needs no refinement on its side


def weighted_residual(cases, res, weights) -> np.ndarray:
    """The calibrated residuals of every case as one vector: each channel over its span and
    sqrt(samples x channels), each case times sqrt(its weight), so that its squared norm is
    sum_i w_i s_i, s_i the mean square whose log -2 log L_eff takes (``Problem.m2ll``)."""
    parts = []
    for c, r, w in zip(cases, res, weights):
        p = c.problem
        n = len(p.channels)
        for ch in p.channels:
            x = np.asarray(r[ch], float)
            parts.append(x * math.sqrt(w / (max(len(x), 1) * n)) / p.spans[ch])
    return np.concatenate(parts)


def model_step(sizes, vectors, lo, hi):
    """The log(size) in [lo, hi] where |V(size)|^2 is least, V the residual vector interpolated
    in the size itself through the evaluations (``sizes[0]``, ``vectors[0]``: the best one;
    linear through two, quadratic through three); None when the interpolant is flat.

    The residual of a clearance is nearly linear in the clearance (the lost motion), so this
    is a Gauss-Newton step on the residual, not a parabola through the cost: it lands near the
    optimum from two evaluations on one side of it, where J's own parabola in log(size) (J is
    steep above a clearance's optimum and shallow below) needs a bracket first."""
    c0, v0 = sizes[0], vectors[0]
    xs = [s - c0 for s in sizes[1:]]
    dv = [v - v0 for v in vectors[1:]]
    b = np.zeros_like(v0)
    if len(xs) >= 2 and abs(xs[0] - xs[1]) > 1e-6 * max(abs(xs[0]), abs(xs[1])):
        m = np.array([[xs[0], xs[0] ** 2], [xs[1], xs[1] ** 2]])
        a, b = np.linalg.solve(m, np.array([dv[0], dv[1]]))
    else:
        a = dv[0] / xs[0]
    q = [float(b @ b), 2.0 * float(a @ b), float(a @ a) + 2.0 * float(v0 @ b),
         2.0 * float(v0 @ a), float(v0 @ v0)]               # |V0 + a x + b x^2|^2, x^4 first
    if q[0] <= 0.0 and q[2] <= 0.0:
        return None
    u = np.linspace(lo, hi, 401)
    return float(u[int(np.argmin(np.polyval(q, np.exp(u) - c0)))])


def _next_size(pts, cases, lo, hi, step):
    """The next log(size) of the search (``fit_candidate``), or None when it has converged."""
    ok = [v for v in pts if math.isfinite(pts[v][0])]
    if not ok:
        return None
    b = min(ok, key=lambda v: pts[v][0])
    below = [v for v in pts if v < b - 1e-9]           # failed runs bound the search too
    above = [v for v in pts if v > b + 1e-9]
    low_end, high_end = (max(below) if below else None), (min(above) if above else None)
    lo_t = max(lo, b - TRUST, low_end if low_end is not None else -math.inf)
    hi_t = min(hi, b + TRUST, high_end if high_end is not None else math.inf)
    # the model's step: through the best and its neighbours on each side, else the nearest
    usable = lambda v: v in ok and pts[v][3] is not None and abs(v - b) <= TRUST  # noqa: E731
    nb = [v for v in (low_end, high_end) if v is not None and usable(v)]
    others = sorted((v for v in ok if v != b and v not in nb and usable(v)),
                    key=lambda v: abs(v - b))
    nb = (nb + others)[:2]
    step_m = None
    if nb and pts[b][3] is not None:
        w = [c.problem.total_n_eff() / max(c.problem.raw_gap(r) ** 2, 1e-300)
             for c, r in zip(cases, pts[b][3])]
        vec = [weighted_residual(cases, pts[v][3], w) for v in [b] + nb]
        step_m = model_step([math.exp(v) for v in [b] + nb], vec, lo_t, hi_t)
    if step_m is not None and min(abs(step_m - v) for v in pts) >= RESOLUTION:
        return step_m
    # no model, or it puts the optimum at an evaluation: bracket the best first
    d = step if not nb else min(step, PROBE)
    if low_end is None and b > lo + 1e-6:
        return max(b - d, lo)
    if high_end is None and b < hi - 1e-6:
        return min(b + d, hi)
    # golden section into the larger side of the bracket where the optimum's place matters:
    # its end costs more than LEVEL_DJ above the best (else the profile is level there and
    # the interval reaches past it) and lies farther than 2 RESOLUTION (the model missed: a
    # clearance's residual bends sharply above its optimum; 1.5 mm hidden, the quadratic
    # through 1.28, 1.68 and 1.86 mm put it at 1.68)
    sides = [(b - v, sgn) for v, sgn in ((low_end, -1.0), (high_end, 1.0))
             if v is not None and abs(b - v) >= 2.0 * RESOLUTION
             and not pts[v][0] - pts[b][0] <= LEVEL_DJ]
    if not sides:
        return None
    g, sgn = max(sides, key=lambda x: abs(x[0]))
    return b + sgn * 0.381966 * abs(g)


def fit_candidate(task: FitTask) -> dict:
    """Bounded search of the candidate's size (module doc). Returns {'points': [(size, J,
    excess per case)], 'size', 'J', 'outputs' (best, per case), 'neighbour': (size, outputs)}."""
    e = E.EFFECTS[task.effect]
    lo, hi = (math.log(b) for b in e.size_bounds)
    pts = {}          # u -> (J, excess, outputs, residuals)
    evals = [0]

    def f(u):
        u = min(max(u, lo), hi)
        for v in pts:
            if abs(v - u) < 1e-3:
                return pts[v][0]
        model = tuple(task.fixed) + ((task.effect, task.location, math.exp(u)),)
        outs = [run_job(c.job(model)) for c in task.cases]
        evals[0] += sum(o.get("evals", 0) for o in outs)
        J, exc, res = score(task.cases, outs)
        pts[u] = (J, exc, outs, res)
        return J

    for size, outs in task.known:
        J, exc, res = score(task.cases, outs)
        pts[math.log(size)] = (J, exc, outs, res)
    u0 = min(max(math.log(max(task.start_size, 1e-300)), lo), hi)
    n0 = len(pts)
    f(u0)
    while len(pts) - n0 < task.budget:
        u = _next_size(pts, task.cases, lo, hi, task.step)
        if u is None or any(abs(u - v) < 1e-3 for v in pts):
            break
        f(u)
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


def rescaled(points, n_from, n_to) -> list:
    """A fit's evaluations (size, J, excess) with J put on other effective sample sizes: J is
    N_eff x log(mean square), and the workflow resets N_eff from the best candidate's residual
    after a round, so a later search around the same optimum (the polish) scores on another
    scale (exact for one record, the totals' ratio for several)."""
    if not n_from or not n_to:
        return list(points)
    k = n_to / n_from
    return [(s, J * k, e) for s, J, e in points]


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
        if key not in pts and len(pts) >= task.budget:
            return 1e300        # the budget is spent: the simplex's last steps are not run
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
