"""The fleet study (``doe --study fleet``): the probability of a kick over the fleet's
tolerances, the inspection limits that bring it under a target, verified by a fresh Monte Carlo,
and Sobol indices with intervals (docs/doe.md, "The fleet answer").

A study whose factors carry ``fleet:`` blocks (``doe.tolerances``: new part, wear, the limit in
force and the tightest allowed) and whose ``fleet:`` block says what to answer:

```yaml
fleet:
  response: kick_2s_step_deg        # the kick proper (a response column)
  two_sided: true                   # |response| > threshold
  threshold: {lateral_g: 0.01, rise_s: 2.0}   # or {value: 0.14} in the response's unit
  target_p: 0.01
  refine: {samples: 300, rounds: 1} # sequential design: runs at the first allocation, refit
  verify: {samples: 1000, rounds: 2, pass_probability: 0.9}
  metamodel: pce                    # doe.metamodel: pce | kriging
  sobol: {bootstrap: 100}
```

Stages, each a resumable store under ``--out`` (a stage already run computes nothing):

1. ``survey``: the study's design (a Latin hypercube in the fleet's probability coordinates)
   at the limits in force: P(exceed) with its exact binomial interval and its convergence,
   Sobol indices with bootstrap intervals (``doe.sobol``), and the study's usual sampled
   analysis beside them (distribution, RBD-FAST and delta indices, the worst run).
2. a metamodel of the response over the survey's probability coordinates (``doe.metamodel``),
   its cross-validated error counted as scatter; the allocation (``doe.allocation``) tightens
   the limits as little as possible (relative tightening) until the metamodel's P is under
   the level a verification of ``verify.samples`` runs passes with ``pass_probability``
   (``reliability.design_p``).
3. ``refine_<i>``: runs drawn at that allocation, added to the metamodel's data, allocation
   again (the tail the survey saw only sparsely is then seen where it matters).
4. ``verify_<i>``: a fresh Monte Carlo at the allocated limits (its own seed); it passes when
   its exact two-sided 95 % upper bound is under the target. Where no limits within the
   floors meet the aim, the floors are verified all the same (what the tightest limits
   allowed buy, measured), ``feasible`` false. A failed verification's runs join
   the metamodel's data and the allocation is made again (``verify.rounds``).

A run that failed (integrator) is neither an exceedance nor a pass: it is reported and left
out of the counts (the summary says how many).
"""
import dataclasses as dc
import gc
import json
import logging
import math
import time
from pathlib import Path

import numpy as np
from scipy.stats import qmc

from ..errors import InputError
from ..jsonable import jsonable
from ..model.config import load_scenario
from ..model.kick import kick_lateral_acceleration
from ..plots import fleet as fleet_plots
from ..runtime import outputs
from ..units import si_factor
from . import allocation, fleet_report, metamodel, reliability, sobol
from .execute import execute
from .plan import make_plan
from .report import _column, write_report
from .store import Store

log = logging.getLogger(__name__)
CRN_SAMPLES = 20000       # common random numbers of the allocation's P (metamodel evaluations)
CRN_SEED = 4242


@dc.dataclass
class FleetSpec:
    response: str = "kick_2s_step_deg"
    two_sided: bool = True
    threshold: dict = dc.field(default_factory=lambda: {"lateral_g": 0.01, "rise_s": 2.0})
    target_p: float = 0.01
    refine: dict = dc.field(default_factory=lambda: {"samples": 300, "rounds": 1})
    verify: dict = dc.field(default_factory=lambda: {"samples": 1000, "rounds": 2,
                                                     "pass_probability": 0.9})
    metamodel: str = "pce"
    sobol: dict = dc.field(default_factory=lambda: {"bootstrap": 100})


def fleet_spec(study) -> FleetSpec:
    """The study's ``fleet:`` block, checked (InputError naming the key)."""
    w = f"{study.where}: fleet"
    raw = study.fleet
    if not isinstance(raw, dict):
        raise InputError(w, f"expected a mapping, got {raw!r}")
    fields = {f.name for f in dc.fields(FleetSpec)}
    for k in raw:
        if k not in fields:
            raise InputError(f"{w}.{k}", f"unknown key (known: {', '.join(sorted(fields))})")
    spec = FleetSpec(**raw)
    columns = [c for r in study.responses for c in r.columns]
    if spec.response not in columns:
        raise InputError(f"{w}.response", f"{spec.response!r} is not a response column "
                         f"(responses give: {', '.join(columns)})")
    if not (isinstance(spec.target_p, float) and 0.0 < spec.target_p < 0.5):
        raise InputError(f"{w}.target_p", f"expected a probability in (0, 0.5), got "
                         f"{spec.target_p!r}")
    th = spec.threshold
    if not isinstance(th, dict) or not ({"lateral_g"} <= set(th) <= {"lateral_g", "rise_s"}
                                        or set(th) == {"value"}):
        raise InputError(f"{w}.threshold", f"expected {{lateral_g, rise_s}} or {{value}}, "
                         f"got {th!r}")
    for k, v in th.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
            raise InputError(f"{w}.threshold.{k}", f"expected a number > 0, got {v!r}")
    for key, need in (("refine", ("samples", "rounds")), ("verify", ("samples", "rounds"))):
        block = getattr(spec, key)
        if not isinstance(block, dict):
            raise InputError(f"{w}.{key}", f"expected a mapping, got {block!r}")
        for k, v in block.items():
            if k not in need + ("seed", "pass_probability"):
                raise InputError(f"{w}.{key}.{k}", "unknown key")
        for k in need:
            v = block.get(k, 0)
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                raise InputError(f"{w}.{key}.{k}", f"expected a whole number >= 0, got {v!r}")
    if spec.verify.get("rounds", 0) < 1:
        raise InputError(f"{w}.verify.rounds", "at least one verification round")
    shown = reliability.runs_to_show(spec.target_p, 0.0)
    if spec.verify["samples"] < shown:
        raise InputError(f"{w}.verify.samples", f"{spec.verify['samples']} runs cannot show "
                         f"P < {spec.target_p:g} even with no exceedance (needs >= {shown})")
    if spec.metamodel not in ("pce", "kriging"):
        raise InputError(f"{w}.metamodel", f"expected pce or kriging, got {spec.metamodel!r}")
    limited = [f for f in study.factors if f.tolerance is not None and f.tolerance.limited]
    if not limited:
        raise InputError(f"{w}", "no factor has a fleet limit to allocate (factors[].fleet.limit)")
    missing = [f.name for f in study.factors if f.tolerance is None]
    if missing:
        raise InputError(f"{study.where}: factors", f"a fleet study draws every factor from the "
                         f"fleet; {missing} have no fleet: block")
    return spec


def threshold_of(study, spec: FleetSpec, overrides=()) -> dict:
    """The response's threshold (deg). From ``lateral_g``: the rudder change rising linearly over
    ``rise_s`` (the kick's own shape, "a 0.14 deg kick on a two-second period") whose peak
    lateral acceleration at the c.g. of the study's flight case (aircraft alone, yaw damper
    off, from rest) is ``lateral_g``; the aircraft is linear, so one ramp gives the ratio."""
    th = spec.threshold
    if "value" in th:
        return {"value": float(th["value"]), "how": "given in the study"}
    sc = load_scenario(study.scenario, overrides=list(study.set) + list(overrides))
    if sc.flight_case == "ground":
        raise InputError(f"{study.where}: fleet.threshold", "lateral_g needs a flight case; "
                         f"the scenario {study.scenario!r} is on the ground")
    rise = float(th.get("rise_s", 2.0))
    t = np.arange(0.0, rise + 20.0, 0.01)
    e = np.clip(t / rise, 0.0, 1.0)                    # 1 deg over rise_s
    peak = kick_lateral_acceleration(sc.flight_case, t, e)["peak_ay_cg_g"]
    value = float(th["lateral_g"]) / peak
    return {"value": value, "lateral_g": float(th["lateral_g"]), "rise_s": rise,
            "flight_case": sc.flight_case, "peak_ay_g_per_deg": peak,
            "how": f"the rudder ramp over {rise:g} s whose peak lateral acceleration at the c.g. "
                   f"of flight case {sc.flight_case!r} (aircraft alone, yaw damper off) is "
                   f"{th['lateral_g']:g} g: {peak:.4g} g per deg, so {value:.4g} deg"}


# --- stages -------------------------------------------------------------------------------
def _stage(study, name, out, runner, overrides, limits=None, design=None, retry_failed=False):
    """Run (or resume) one stage's Monte Carlo into ``out/name``; (plan, store, rows, stats).
    Its plan is checked before anything is written or a cluster started (``runner`` starts on
    its first task)."""
    s = study if design is None else dc.replace(study, design=design)
    plan = make_plan(s, overrides, limits)
    gc.collect()     # the checked scenarios' pydrake objects freed here (as run_study does)
    store = Store(Path(out) / name)
    store.clean_partial()
    store.save_plan(plan)
    log.info("fleet stage %s: %d runs", name, len(plan.runs))
    stats = execute(plan, store, runner, retry_failed=retry_failed)
    rows = store.consolidate(plan)
    return plan, store, rows, stats


def _arrays(plan, rows, study, column):
    """(U in the fleet's probability coordinates at the limits in force, y) of a stage's runs;
    y is NaN where a run did not finish (``report._column``)."""
    names = [f.name for f in study.factors]
    x = np.array([[r.values[n] for n in names] for r in plan.runs])
    y = _column({r["run_id"]: r for r in rows}, plan, column)
    u = np.column_stack([f.tolerance.cdf(x[:, j]) for j, f in enumerate(study.factors)])
    return u, y


def _estimate(y, thr, two_sided):
    ok = np.isfinite(y)
    ex = reliability.exceeds(y[ok], thr, two_sided)
    est = reliability.estimate(ex)
    est["runs_failed"] = int((~ok).sum())
    return est, ex


class Allocator:
    """P(exceed) of limits by the metamodel on common random numbers (one fixed Latin
    hypercube of the probability coordinates): a limit changes the values drawn at those
    coordinates (``tolerances.ppf``), which the metamodel reads in the survey's coordinates
    (``tolerances.cdf`` at the limits in force). A PCE is evaluated term by term from each
    column's univariate values (``metamodel.Terms``), computed once per factor and limit."""

    def __init__(self, study, meta, thr, two_sided, seed=CRN_SEED, n=CRN_SAMPLES):
        self.study, self.meta, self.thr, self.two_sided = study, meta, thr, two_sided
        self.u = qmc.LatinHypercube(d=len(study.factors), seed=seed).random(n)
        self._cols = {}
        self.terms = None
        if meta.kind == "pce":
            self.terms = (metamodel.Terms(meta.result),
                          None if meta.scatter is None else metamodel.Terms(meta.scatter))

    def _column(self, j, f, limit):
        key = (j, None if limit is None else float(limit))
        if key not in self._cols:
            x = f.tolerance.ppf(self.u[:, j], limit)
            u = f.tolerance.cdf(x)
            vals = None
            if self.terms is not None:
                vals = [t.univariate(u) if t is not None else None for t in self.terms]
            self._cols[key] = (u, vals)
        return self._cols[key]

    def coordinates(self, limits):
        return np.column_stack([self._column(j, f, limits.get(f.name))[0]
                                for j, f in enumerate(self.study.factors)])

    def p(self, limits) -> float:
        if self.terms is None:
            return float(metamodel.p_exceed(self.meta, self.coordinates(limits), self.thr,
                                            self.two_sided))
        cols = [self._column(j, f, limits.get(f.name))[1]
                for j, f in enumerate(self.study.factors)]
        mean, scatter = self.terms
        mu = mean.evaluate([c[0] for c in cols])
        if scatter is None:
            sd = np.full(len(mu), float(self.meta.residual_sd))
        else:
            sd = np.sqrt(np.maximum(scatter.evaluate([c[1] for c in cols]),
                                    self.meta.scatter_floor))
        return float(np.mean(metamodel.exceed_probability(mu, sd, self.thr, self.two_sided)))


def factor_of(study, name):
    return next(f for f in study.factors if f.name == name)


def manual_unit(f):
    """(unit, SI per unit) of a factor's limit as the manual writes it: the limit's ``unit``
    where the study names one (and the factor's SI unit), else the factor's own unit, 1."""
    lim = f.tolerance.limit
    if lim is None or not (lim.unit and f.unit):
        return f.unit or "", 1.0
    return lim.unit, si_factor(lim.unit, f.unit, f"factors.{f.name}.fleet.limit.unit")[0]


def manual_round(f, value, digits=3):
    """A limit as a maintenance manual writes it: ``digits`` significant figures in the
    limit's unit, rounded toward the tighter side (never looser than the allocation found),
    kept within [floor, from]."""
    lim = f.tolerance.limit
    _, k = manual_unit(f)
    v = value / k
    e = 10.0 ** (math.floor(math.log10(abs(v))) - digits + 1) if v else 1.0
    v = (math.floor(v / e) if lim.side == "upper" else math.ceil(v / e)) * e
    v = float(f"{v:.{digits}g}") * k
    lo, hi = sorted((lim.floor, lim.from_))
    return min(max(v, lo), hi)


def _allocate(study, spec, u, y, thr, aim, seed, meta=None):
    ok = np.isfinite(y)
    if meta is None:
        w0 = time.perf_counter()
        meta = metamodel.fit(u[ok], y[ok], kind=spec.metamodel, seed=seed)
        log.info("fleet: %s metamodel on %d runs, q2 %.3f, %.0f s", meta.kind, meta.n, meta.q2,
                 time.perf_counter() - w0)
    alloc = Allocator(study, meta, thr, spec.two_sided)
    bounds = {f.name: (f.tolerance.limit.from_, f.tolerance.limit.floor)
              for f in study.factors if f.tolerance.limited}
    res = allocation.allocate(alloc.p, bounds, aim)
    res["limits"] = {name: manual_round(factor_of(study, name), v)
                     for name, v in res["limits"].items()}
    res["p"] = alloc.p(res["limits"])
    res["p_at_limits_in_force"] = alloc.p({})
    res["metamodel"] = {"kind": meta.kind, "n": int(meta.n), "q2": float(meta.q2),
                        "residual_sd": float(meta.residual_sd)}
    return res


def run_fleet(study, out_dir, runner, overrides=(), retry_failed=False) -> dict:
    """All stages of the fleet study (module docstring) on ``runner``; the summary
    (docs/interfaces.md: reliability, allocation, sobol)."""
    spec = fleet_spec(study)
    out = Path(out_dir)
    t0 = time.perf_counter()
    thr = threshold_of(study, spec, overrides)
    study = dc.replace(study, objective=spec.response, threshold=thr["value"])
    timing = []

    def stage(name, **kw):
        w0 = time.perf_counter()
        res = _stage(study, name, out, runner, overrides, retry_failed=retry_failed, **kw)
        timing.append({"stage": name, "runs": len(res[0].runs),
                       "runs_computed_now": res[3]["runs_computed_now"],
                       "runs_succeeded": sum(r["status"] == "done" for r in res[2]),
                       "runs_failed": sum(r["status"] == "failed" for r in res[2]),
                       "wall_s": time.perf_counter() - w0,
                       "wall_runs_s": res[3].get("wall_runs_s", 0.0)})
        return res

    # 1. survey at the limits in force
    plan, store, rows, _ = stage("survey")
    u, y = _arrays(plan, rows, study, spec.response)
    survey, ex = _estimate(y, thr["value"], spec.two_sided)
    survey.update(response=spec.response, threshold=thr["value"],
                  threshold_unit="deg" if spec.response.endswith("_deg") else "",
                  threshold_how=thr["how"], two_sided=spec.two_sided)
    conv = reliability.convergence(ex)
    sampled = write_report(plan, store, rows, runner)
    ok = np.isfinite(y)
    w0 = time.perf_counter()
    meta = metamodel.fit(u[ok], y[ok], kind="pce", seed=study.design.seed)
    log.info("fleet: PCE on the survey's %d runs, degree %d, q2 %.3f, %.0f s", meta.n,
             meta.settings["degree"], meta.q2, time.perf_counter() - w0)
    sob = sobol.sobol_indices(u[ok], y[ok], [f.name for f in study.factors],
                              bootstrap=int(spec.sobol.get("bootstrap", 100)),
                              seed=study.design.seed, meta=meta)

    # 2-4. allocate, refine, verify
    n_verify = int(spec.verify["samples"])
    pass_p = float(spec.verify.get("pass_probability", 0.9))
    aim = reliability.design_p(spec.target_p, n_verify, pass_p)
    U, Y = [u], [y]
    seed = study.design.seed
    rounds = []
    alloc = _allocate(study, spec, u, y, thr["value"], aim, seed,
                      meta if spec.metamodel == "pce" else None)
    for i in range(int(spec.refine.get("rounds", 0))):
        n = int(spec.refine.get("samples", 0))
        if not n:
            break           # infeasible or not, the allocation's limits are where to look
        design = dc.replace(study.design, samples=n, seed=seed + 101 + i)
        p2, _, r2, _ = stage(f"refine_{i + 1}", limits=alloc["limits"], design=design)
        u2, y2 = _arrays(p2, r2, study, spec.response)
        est2, _ = _estimate(y2, thr["value"], spec.two_sided)
        rounds.append({"stage": f"refine_{i + 1}", "limits": alloc["limits"],
                       "predicted_p": alloc["p"], **est2})
        U.append(u2)
        Y.append(y2)
        alloc = _allocate(study, spec, np.vstack(U), np.concatenate(Y), thr["value"], aim, seed)
    verified = None
    for i in range(int(spec.verify["rounds"])):
        design = dc.replace(study.design, type="latin_hypercube", samples=n_verify,
                            seed=int(spec.verify.get("seed", seed + 1000)) + i)
        pv, _, rv, _ = stage(f"verify_{i + 1}", limits=alloc["limits"], design=design)
        uv, yv = _arrays(pv, rv, study, spec.response)
        est, exv = _estimate(yv, thr["value"], spec.two_sided)
        verified = {**est, "stage": f"verify_{i + 1}", "limits": dict(alloc["limits"]),
                    "predicted_p": alloc["p"], "passed": bool(est["ci95"][1] < spec.target_p),
                    "convergence": reliability.convergence(exv)}
        rounds.append(verified)
        if verified["passed"] or not alloc["feasible"]:
            break           # met; or these were the floors: nothing tighter to try
        U.append(uv)
        Y.append(yv)
        aim_now = aim * 0.5 ** (i + 1)            # the metamodel was optimistic: aim lower
        alloc = _allocate(study, spec, np.vstack(U), np.concatenate(Y), thr["value"],
                          aim_now, seed)

    summary = _summary(study, spec, thr, survey, conv, alloc, verified, rounds, sob, sampled,
                       aim, n_verify, timing, runner, time.perf_counter() - t0)
    summary["plots"] = _plots(out, study, spec, summary, conv, verified, sob, alloc)
    outputs.write_text(out, "fleet_summary.json", json.dumps(jsonable(summary), indent=1))
    fleet_report.write(summary, out)
    return summary


def _summary(study, spec, thr, survey, conv, alloc, verified, rounds, sob, sampled, aim,
             n_verify, timing, runner, wall):
    factors = {f.name: f for f in study.factors}
    tol = {}
    for name, to in alloc["limits"].items():
        lim = factors[name].tolerance.limit
        tol[name] = {"from": lim.from_, "to": to, "floor": lim.floor, "side": lim.side,
                     "unit": factors[name].unit, "manual_unit": lim.unit,
                     "relative_tightening": lim.relative(to),
                     "buys": alloc.get("buys", {}).get(name)}
    runs = sum(t["runs"] for t in timing)
    computed = sum(t["runs_computed_now"] for t in timing)
    wall_runs = sum(t["wall_runs_s"] for t in timing)
    workers = getattr(runner, "workers", None) or 0
    per_worker = (computed / (wall_runs / 60.0) / workers
                  if computed and wall_runs > 0 and workers else None)
    return {
        "reliability": {"response": spec.response, "threshold": thr["value"],
                        "p_exceed": survey["p_exceed"], "ci95": survey["ci95"],
                        "runs": survey["runs"], "method": survey["method"],
                        "exceedances": survey["exceedances"],
                        "runs_failed": survey["runs_failed"], "two_sided": spec.two_sided,
                        "threshold_how": thr["how"], "threshold_detail": thr},
        "allocation": {"target_p": spec.target_p, "tolerances": tol,
                       "feasible": alloc["feasible"], "predicted_p": alloc["p"],
                       "aimed_p": aim, "cost": alloc["cost"],
                       "p_at_limits_in_force_metamodel": alloc.get("p_at_limits_in_force"),
                       "metamodel": alloc.get("metamodel"),
                       "verified": None if verified is None else {
                           "p_exceed": verified["p_exceed"], "ci95": verified["ci95"],
                           "runs": verified["runs"], "exceedances": verified["exceedances"],
                           "passed": verified["passed"], "stage": verified["stage"],
                           "runs_failed": verified["runs_failed"]},
                       "verify_runs_planned": n_verify,
                       "rounds": [{k: v for k, v in r.items() if k != "convergence"}
                                  for r in rounds]},
        "sobol": sob["indices"],
        "sobol_detail": {k: v for k, v in sob.items() if k != "indices"},
        "kick_deg_max": sampled.get("kick_deg_max"), "kick_deg_min": sampled.get("kick_deg_min"),
        "survey": {"distribution": sampled.get("distribution"),
                   "sensitivity": sampled.get("sensitivity"),
                   "plots": sampled.get("plots", [])},
        "fleet_model": {f.name: {"unit": f.unit, "source": f.tolerance.source,
                                 "spec": f.tolerance.spec} for f in study.factors},
        "cost": {"stages": timing, "runs": runs, "runs_computed_now": computed,
                 "workers": workers, "runs_per_minute_per_worker": per_worker,
                 "wall_s": wall},
    }


def _plots(out, study, spec, s, conv, verified, sob, alloc):
    labels = {}
    for f in study.factors:
        unit, k = manual_unit(f)
        labels[f.name] = (f.name, unit, 1.0 / k)
    event = f"|{spec.response}| > {s['reliability']['threshold']:.3g} deg"
    paths = [fleet_plots.convergence_plot(conv, spec.target_p, f"survey: {event}",
                                          out / "fleet_convergence_survey.png")]
    if verified is not None:
        paths.append(fleet_plots.convergence_plot(
            verified["convergence"], spec.target_p, f"verification: {event}",
            out / "fleet_convergence_verify.png"))
    paths.append(fleet_plots.sobol_plot(sob["indices"], out / "fleet_sobol.png"))
    paths.append(fleet_plots.allocation_plot(alloc, labels, out / "fleet_allocation.png"))
    return [str(p) for p in paths if p]
