"""The diagnosis: records in, a report out (``diagnose`` of docs/interfaces.md).

1. Read the records strictly (``measured.read``), drive each baseline with its inputs and
   conditions (``driving``), run them.
2. Localize: residual per channel after each sensor's calibration, the windows where it stands
   above noise and nuisance, their regime and the residual's features (``residuals``).
3. Run every candidate of the library (``effects``) at its signature size (its reference size,
   or twice its detection threshold where that is larger) on each record's inputs: the
   isolability table (``isolability``), before any fit.
4. Rounds: screen the candidates from those runs (``fitting.predict``), fit the best of
   distinct ambiguity groups in parallel (``fitting.fit_candidate`` on Dask), rank them by
   Delta BIC_eff, name the best if it is supported (``decide``), look for another on top; then
   one backward pass (drop each named effect and re-test; refit each with the others fixed;
   when two leave more than right ones would, their sizes searched together).
5. Run the augmented model: the gap before and after per record, channel and window, the
   whiteness of what remains, 95 % intervals, identifiability, ambiguity sets, the verdict.

``run_diagnosis(files, out, options)`` returns what was found (``result.DiagnosisResult``, with
its report, ``report.build``'s keys; ``diagnose`` returns that report); with ``out`` the
directory is written whole or not at all (``report.write``).
"""
from __future__ import annotations

import dataclasses as dc
import logging
import math
import time

import numpy as np

from ..jsonable import jsonable
from ..model import measured
from ..errors import RunError
from ..model.config import load_scenario
from ..runtime.parallel import Runner
from . import decide, driving, effects as E, isolability, posterior
from .evaluate import REGIME_SIGNALS, run_job, Job
from .fitting import (JOINT_SPAN, Case, FitTask, JointTask, available, combine, fit_candidate,
                      fit_joint, interval, predict, signature_size, baseline_scenario,
                      overrides_for, rescaled, score)
from . import uncertainty as U
from .nuisance import perturbation
from .report import build, check_out, write
from .residuals import Problem, regimes, windows
from .result import DiagnosisResult

log = logging.getLogger(__name__)

ROUND_TWO_HOLD = 8    # model runs the first round leaves for a second (its fits: two at 3 runs
                      # and a polish)
BACKWARD_HOLD = 5     # ... and for the backward pass of two effects (each dropped; the first
                      # refitted beside the second)
ROUND_TWO_ROOM = 12   # model runs a second round's fits need beside its own signatures' runs:
                      # with less left, its candidates are screened by superposition
DRAWS_LEAST = 6       # the fewest nuisance draws of the intervals (``_uncertainty``): what the
                      # budget keeps for them; more where the searches leave runs (up to 10)
POLISH_SHARE = 0.5    # of the runs left, what a polish may take
POLISH_LEAST = 2      # ... and the fewest runs it is worth
JOINT_LEAST = 6       # the fewest runs a joint search of two sizes is worth (a start, a
                      # Sobol pair, a simplex of three)

VOCAB_COLUMNS = tuple(f"{k}_{u}" for k, u in measured.CHANNELS.items())


@dc.dataclass
class Options:
    nuisance: float = None        # assumed nuisance F (None: the calibration's)
    thresholds: object = None     # a calibration file diagnosis-calibrate wrote, or its loaded
                                  # dict (None: the packaged defaults, decide.PACKAGED)
    input_mode: str = "auto"      # auto | commanded | measured (driving)
    max_effects: int = 2
    finalists: int = 6            # candidates fitted fully per round (distinct groups)
    finalist_ratio: float = 0.2   # ... while their screened score is at least this x the best's
    fit_budget: int = 5           # model runs per fit beyond the known ones
    polish_budget: int = 6        # more runs for a named effect that leaves more than a right
                                  # one would (``_polish``)
    joint_budget: int = 16        # runs of the joint search of two named effects (``_joint``)
    run_budget: int = 50          # simulations of each record per diagnosis, next test aside
                                  # (``Budget``; None: no cap)
    workers: int = 2              # LocalCluster workers (0: in this process)
    scheduler: str = None         # address of an existing Dask scheduler
    nuisance_draws: int = U.DRAWS  # perturbed runs of the augmented model for the intervals
    baseline_sets: tuple = ()     # --set strings on the baseline model (the engineer's model)
    progress: bool = True         # a progress bar, and the steps logged at INFO (else DEBUG)
    client: object = None         # an existing dask.distributed.Client
    channel_map: object = None    # --map: a channel map file (or a loaded channel_map.ChannelMap)
    dialect: dict = None          # --delimiter/--decimal: {"delimiter", "decimal"} of CSV records
    next_test: bool = True        # report the test that would tell an ambiguity set apart
                                  # (``next_test``; its runs on top of the diagnosis')


def unresolved(fit) -> bool:
    """A fit whose evaluations near its optimum do not bracket it: the profile of -2 log L in
    log(size) through them is flat or opens downward (``fitting.interval``), so its interval
    would be the search's bounds. A rough cost (a clearance's contact instants move with its
    size) can stop the round's few runs on a shoulder of the optimum; the polish's finer steps
    around it give the profile its curvature, or move the size to a better optimum."""
    pts = fit.get("points") or []
    return bool(pts) and interval(pts, fit["size"])["flat"]


class Budget:
    """The simulations of each record a diagnosis may spend (``Options.run_budget``), counted
    in model runs (one run per record each), and what it left out to stay inside them.

    What every diagnosis needs is paid first: the baseline, the candidates' signatures, and
    at the end the augmented model with its uncertainty runs (``reserve``: ``DRAWS_LEAST``
    nuisance draws, up to 10 where the searches leave runs, and one sensitivity run per effect,
    for as many effects as may be named, plus the final run). The searches share the rest in
    the order of what they are worth: the first round's fits, its polish, the second round, the
    ambiguity group's and the other locations' fits, the backward pass, the joint search. A
    stage is given at most ``share`` of what is left when it starts, so that a stage late in
    that order still has something; while a second effect may be looked for, the first round
    leaves ``ROUND_TWO_HOLD`` runs for it (``hold``); a stage that cannot have its minimum is
    left out, and said (``trimmed``)."""

    def __init__(self, total, reserve: int):
        self.total = None if total is None else int(total)
        self.reserve = int(reserve)
        self.spent = 0
        self.hold = 0                 # runs kept back for a later stage (the second round)
        self.trimmed = []

    def left(self) -> float:
        """Model runs the searches may still spend (inf without a cap)."""
        if self.total is None:
            return math.inf
        return max(self.total - self.spent - self.reserve - self.hold, 0)

    def room(self, share: float = 1.0):
        """Model runs a stage given ``share`` of what is left may spend."""
        return self.left() if share >= 1.0 else math.floor(share * self.left())

    def afford(self, tasks: list, per_task: int, label: str, share: float = 1.0,
               least: int = 2) -> tuple:
        """(tasks kept, runs each) inside ``share`` of what is left: every task at
        ``per_task`` runs when that fits, else fewer runs each down to ``least``, then fewer
        tasks (the first ones kept: callers order them best first)."""
        if not tasks:
            return [], per_task
        room = self.room(share)
        if room >= len(tasks) * per_task:
            return list(tasks), per_task
        per = max(least, min(per_task, int(room // len(tasks)))) if room >= least else 0
        keep = int(min(len(tasks), room // per)) if per else 0
        if keep < len(tasks):
            self.trimmed.append(f"{label}: {keep} of {len(tasks)}"
                                + (f" at {per} runs" if keep else ""))
        elif per < per_task:
            self.trimmed.append(f"{label}: {per} of {per_task} runs each")
        return list(tasks[:keep]), per

    def as_dict(self) -> dict:
        return {"run_budget": self.total, "spent": self.spent, "reserve": self.reserve,
                "trimmed": list(self.trimmed)}


class Diagnosis:
    """The state of one diagnosis (module doc); ``run()`` returns what it found
    (``result.DiagnosisResult``)."""

    def __init__(self, files, opts: Options):
        self.opts = opts
        self.level = logging.INFO if opts.progress else logging.DEBUG   # of the log lines
        self.wall0 = time.perf_counter()
        self.recs = [measured.read(f, channel_map=opts.channel_map, dialect=opts.dialect,
                                   warn=opts.progress) for f in files]
        self.drives = [driving.drive(r, opts.input_mode) for r in self.recs]
        for drv in self.drives:
            drv.overrides = list(opts.baseline_sets) + list(drv.overrides)
            drv.scenario()              # a bad --set is bad input, before any run
        th = opts.thresholds
        self.calibration = th if isinstance(th, dict) else decide.load_calibration(th)
        self.calibration_file = None if th is None or isinstance(th, dict) else str(th)
        self.thr = [decide.thresholds(r.metadata["maneuver"], float(r.t[-1] - r.t[0]),
                                      opts.nuisance, self.calibration) for r in self.recs]
        f = self.thr[0].nuisance
        self.problems = [Problem.make(r, d, f) for r, d in zip(self.recs, self.drives)]
        self.cases = [Case(d, p, tuple(p.channels) + tuple(c for c in VOCAB_COLUMNS
                                                             if c not in p.channels),
                           REGIME_SIGNALS, ref=self.drives[0])
                      for d, p in zip(self.drives, self.problems)]
        self.tau = [t.excess for t in self.thr]
        self.detection = [decide.detection_sizes(r.metadata["maneuver"], float(r.t[-1] - r.t[0]),
                                                 self.calibration) for r in self.recs]
        self.runs = 0
        self.model_evals = 0
        self.budget = Budget(opts.run_budget, min(opts.nuisance_draws, DRAWS_LEAST)
                             + opts.max_effects + 1)
        self._seen = {}               # a model (its effects in order) -> its outputs per case

    # ------------------------------------------------------------------
    def _map(self, fn, items, label):
        out = self.runner.map(fn, items, label)
        self.model_evals += sum(o.get("evals", 0) for o in out if isinstance(o, dict))
        return out

    def _run_models(self, models: list, label: str, extra=False) -> list:
        """Per model: the outputs of every case."""
        jobs = [c.job(m, extra=extra) for m in models for c in self.cases]
        outs = self._map(run_job, jobs, label)
        self._count(len(models))
        n = len(self.cases)
        per = [outs[i * n:(i + 1) * n] for i in range(len(models))]
        if not extra:
            for m, o in zip(models, per):
                self._keep(m, o)
        return per

    def _hold(self, rnd, rnd_info):
        """The runs the rest of round ``rnd`` leaves: for another round and the backward pass
        where the best fit leaves a residual above the clean threshold and above the noise
        floor on some record (a second effect is looked for and could be supported: ``_rank``
        counts only such records), for the backward pass in a later round."""
        best = rnd_info["best"]
        more = (rnd < self.opts.max_effects - 1 and best is not None and any(
            e > t and p.above_floor(e)          # what a second effect may explain
            for e, t, p in zip(rnd_info["results"][best]["excess"], self.tau, self.problems)))
        self.budget.hold = (ROUND_TWO_HOLD + BACKWARD_HOLD if more
                            else BACKWARD_HOLD if rnd > 0 else 0)

    def _count(self, model_runs: int):
        """``model_runs`` runs of the model, one per record each, spent."""
        self.runs += int(model_runs) * len(self.cases)
        self.budget.spent += int(model_runs)

    def _keep(self, model, outs):
        """Remember the outputs of ``model`` (a run already paid for is not made again)."""
        if outs is not None and all("error" not in o for o in outs):
            self._seen[tuple(sorted(model))] = outs

    def _keep_fit(self, fixed, r):
        """Remember a fit's best outputs: those of ``fixed`` with its effect at its size."""
        self._keep(tuple(fixed) + ((r["effect"], r["location"], r["size"]),), r["outputs"])

    def _outputs(self, model, label):
        """The outputs of ``model`` on every record: those of a run made before, else run."""
        hit = self._seen.get(tuple(sorted(model)))
        return hit if hit is not None else self._run_models([model], label)[0]

    def _residuals(self, outs):
        return [p.residuals(o["y"]) for p, o in zip(self.problems, outs)]

    def _excess(self, outs):
        return [p.excess(r) for p, r in zip(self.problems, self._residuals(outs))]

    def _m2ll(self, outs):
        return sum(p.m2ll(r) for p, r in zip(self.problems, self._residuals(outs)))

    # ------------------------------------------------------------------
    def run(self) -> DiagnosisResult:
        opts = self.opts
        with Runner(opts.scheduler, opts.workers, opts.progress, opts.client) as self.runner:
            return self._run()

    def _run(self):
        opts = self.opts
        names = ", ".join(r.path for r in self.recs)
        log.log(self.level, "diagnose %s: baseline (%s)", names,
                ", ".join(d.mode + " input" for d in self.drives))
        base = self._run_models([()], "baseline", extra=True)[0]
        for o, r in zip(base, self.recs):
            if "error" in o:
                raise RunError(f"{r.path}: baseline run failed: {o['error']}")
        self.base = base
        res0 = self._residuals(base)
        for p, r in zip(self.problems, res0):
            p.set_n_eff(r)
        self.E0 = [p.excess(r) for p, r in zip(self.problems, res0)]
        self.windows = [self._windows(ci) for ci in range(len(self.cases))]
        keys = [k for k in E.candidate_keys(self._scenario(0))
                if all(available(d, k[0]) for d in self.drives)]
        self.keys = keys
        log.log(self.level, "  gap %s; excess %s thresholds; %d windows; %d candidates",
                self._gaps(base), self._units(self.E0), sum(len(w) for w in self.windows),
                len(keys))
        sig = self._signatures((), keys, "candidates at signature size")
        self.iso = isolability.table(self.cases, [o["y"] for o in base],
                                     {E.key_of(*k): [o["y"] if "error" not in o else None
                                                     for o in sig[k]] for k in keys},
                                     float(np.mean(self.tau)))
        self.signatures0 = sig
        model, cur = (), base
        cur_E = list(self.E0)
        self.rounds, self.fits, named_fits = [], {}, {}
        # a gap below the noise floor on every record names nothing, whatever the thresholds
        # say (an understated nuisance lowers them): the traces show no difference to explain
        self.below_noise = not any(p.above_floor(e) for p, e in zip(self.problems, self.E0))
        detected = (any(e > t for e, t in zip(self.E0, self.tau)) and not self.below_noise)
        self.scales = posterior.scales(self.calibration, self.recs, self.thr, self.E0, self.tau)
        self.kinds = {}
        for e, loc in keys:
            self.kinds.setdefault(e, []).append(loc)
        for rnd in range(opts.max_effects if detected else 0):
            # a round's own fits first; the stages after them leave the next round and the
            # backward pass their minimum (``_hold``)
            self.budget.hold = BACKWARD_HOLD if rnd > 0 else 0
            if rnd > 0:
                # a candidate the channels cannot tell from a named effect is that effect's
                # size again, split over two places (a summing-lever clearance fitted at the
                # input rod end, then the rest at the summing lever): not a second effect
                taken = {g for m in model for g in isolability.group_of(self.iso,
                                                                        E.key_of(*m[:2]))}
                remaining = [k for k in keys if E.key_of(*k) not in taken]
                if self.budget.left() >= len(remaining) + ROUND_TWO_ROOM:
                    sig = self._signatures(model, remaining, f"round {rnd + 1}: candidates")
                else:
                    sig = self._superposed(cur, remaining)
            ranked = self._screen(cur, sig, cur_E)
            fin = self._finalists(ranked)
            log.log(self.level, "  round %d: screened %d, fitting %s", rnd + 1, len(ranked),
                    ", ".join(E.key_of(*k) for k in fin))
            # the last round's fits may take all that the backward pass leaves
            results = self._fit(model, fin, ranked, sig, f"round {rnd + 1}: fits",
                                share=0.6 if rnd < opts.max_effects - 1 else 1.0, least=3)
            rnd_info = self._rank(cur, cur_E, results, ranked, model)
            self._hold(rnd, rnd_info)
            best = rnd_info["best"]
            if best is not None and rnd_info["candidates"][best]["supported"]:
                # the members of its ambiguity group, fitted too: their parameters differ
                group = isolability.group_of(self.iso, best)
                more = [k for k in ranked if E.key_of(*k) in group and k not in fin]
                if more:
                    # started where the best's fit says: an inseparable alternative carries
                    # the same signature, at the size that scales with its detection
                    # threshold (a nonlinear effect's screening scale is far off at large
                    # sizes: a 2 mm clearance at the summing lever screened at 1.45 mm)
                    starts = self._starts_from(ranked, rnd_info, best, more)
                    results += self._fit(model, more, starts, sig,
                                         f"round {rnd + 1}: its ambiguity group",
                                         share=0.5 if self.budget.hold else 0.8)
                    rnd_info = self._rank(cur, cur_E, results, ranked, model)
            best = rnd_info["best"]
            if (best is not None and rnd_info["candidates"][best]["supported"]
                    and not self._explained(rnd_info["results"][best]["excess"])):
                # it leaves more than a right effect would: the same kind at the locations not
                # fitted yet. A group's representative is its best screened member, and on
                # several records the screening can order a kind's locations otherwise than
                # the fits do (a summing-lever friction on a static sweep and a pedal release:
                # the input link screened first, the pedal fitted best, the summing lever never
                # fitted)
                eff = E.split_key(best)[0]
                same = [k for k in ranked if k[0] == eff
                        and E.key_of(*k) not in rnd_info["candidates"]]
                if same:
                    starts = self._starts_from(ranked, rnd_info, best, same)
                    results += self._fit(model, same, starts, sig,
                                         f"round {rnd + 1}: {eff} at its other locations",
                                         share=0.5)
                    rnd_info = self._rank(cur, cur_E, results, ranked, model)
            rnd_info["on_top"] = [E.key_of(*m[:2]) for m in model]     # for the posterior
            rnd_info["current_excess"] = list(cur_E)
            self.rounds.append(rnd_info)
            best = rnd_info["best"]
            if best is None or not rnd_info["candidates"][best]["supported"]:
                break
            r = rnd_info["results"][best]
            if (not self._explained(r["excess"])
                    or unresolved(r)):
                r = self._polish(model, r, f"round {rnd + 1}: polish")
            k = (r["effect"], r["location"])
            model = model + ((r["effect"], r["location"], r["size"]),)
            named_fits[k] = r
            cur, cur_E = r["outputs"], list(r["excess"])
            log.log(self.level, "  named %s (size %.4g); excess now %s thresholds",
                    E.key_of(*k), r["size"], self._units(cur_E))
            # look for another while a residual above the clean threshold remains (the misfit
            # allowance of the verdict would hide a second, smaller effect behind a large one)
            if all(e <= t for e, t in zip(cur_E, self.tau)):
                break
        self.budget.hold = 0
        if len(model) >= 2:
            model, cur, cur_E, named_fits = self._backward(model, named_fits)
        self.model = model
        self.named_fits = named_fits
        final = self._outputs(model, "augmented model") if model else base
        self.final = final
        self.uncertainty = self._uncertainty(model, final) if model else None
        return self._result(final)

    def _uncertainty(self, model, final):
        """The nuisance spread of the named sizes (``uncertainty``): sensitivity runs and
        ``nuisance_draws`` perturbed runs of the augmented model, in one batch; under a budget
        as many draws as it leaves, at least ``DRAWS_LEAST`` (its reserve: fewer draws give
        fewer degrees of freedom, so a wider Student's t, not a narrower interval)."""
        f = self.thr[0].nuisance
        sens = [tuple((e, loc, s * math.exp(U.DU)) if i == j else (e, loc, s)
                      for j, (e, loc, s) in enumerate(model)) for i in range(len(model))]
        jobs = [c.job(m) for m in sens for c in self.cases]
        draws = self.opts.nuisance_draws
        b = self.budget
        if b.total is not None:
            room = b.total - b.spent - len(sens)
            draws = min(draws, max(min(draws, DRAWS_LEAST), room))
            if draws < self.opts.nuisance_draws:
                b.trimmed.append(f"uncertainty: {draws} of {self.opts.nuisance_draws} "
                                 f"nuisance draws")
        for j in range(draws):
            for c in self.cases:
                ovs = overrides_for(c.drive, model, c.ref)
                sc = load_scenario(c.drive.scenario_name, overrides=ovs)
                pert, _ = perturbation(sc, f, U.SEED0 + j)
                jobs.append(Job.make(c.drive.scenario_name, ovs + pert, c.drive.duration_s,
                                     c.problem.t, c.channels))
        outs = self._map(run_job, jobs, "uncertainty (nuisance draws)")
        n = len(self.cases)
        self._count(len(jobs) // n)
        groups = [outs[i * n:(i + 1) * n] for i in range(len(jobs) // n)]
        ok = lambda g: all("error" not in o for o in g)  # noqa: E731
        sens_o, draws = groups[:len(model)], groups[len(model):]
        if not all(ok(g) for g in sens_o):
            return None
        res = self._residuals(final)
        out = U.spread(self.problems, final, sens_o, [g if ok(g) else None for g in draws], res)
        out["keys"] = [E.key_of(e, loc) for e, loc, _ in model]
        out["nuisance"] = f
        return out

    # ------------------------------------------------------------------
    def _scenario(self, ci):
        return baseline_scenario(self.drives[ci])

    def _signatures(self, model, keys, label):
        models = [model + ((k[0], k[1], self._signature_size(k)),) for k in keys]
        outs = self._run_models(models, label)
        return dict(zip(keys, outs))

    def _signature_size(self, key) -> float:
        return signature_size(key[0], E.key_of(*key), self.detection)

    def _explained(self, excess) -> bool:
        """``decide.explained`` of ``excess`` per record, with the records' noise floors."""
        return decide.explained(list(excess), self.E0, self.tau, self.thr[0].nuisance,
                                [p.noise_floor() ** 2 for p in self.problems])

    def _starts_from(self, ranked, rnd_info, best, keys) -> dict:
        """The screening's starts, those of ``keys`` at the size the best's fit says, scaled
        by their detection thresholds' ratio to the best's where both are calibrated."""
        size = rnd_info["candidates"][best]["size"]
        starts = dict(ranked)
        for k in keys:
            r = self._threshold_ratio(k, E.split_key(best))
            if r is not None:
                lo, hi = E.EFFECTS[k[0]].size_bounds
                starts[k] = dict(ranked[k], start=min(max(size * r, lo), hi))
        return starts

    def _threshold_ratio(self, key, other):
        """Detection threshold of ``key`` over that of ``other`` on the first record where both
        are calibrated (None if none), for effects of one kind."""
        if key[0] != other[0]:
            return None
        for d in self.detection:
            a, b = d.get(E.key_of(*key)), d.get(E.key_of(*other))
            if a and b:
                return a / b
        return None

    def _screen(self, cur, sig, cur_E) -> dict:
        out = {}
        for k, outs in sig.items():
            if any("error" in o for o in outs):
                continue
            preds = [predict(c, co["y"], o["y"]) for c, co, o in zip(self.cases, cur, outs)]
            q = combine(preds, cur_E, self.tau)
            e = E.EFFECTS[k[0]]
            ref = self._signature_size(k)
            lo, hi = e.size_bounds
            alpha = min(max(q["alpha"], 0.1), 10.0) if q["alpha"] > 0 else 1.0
            start = min(max(ref * alpha, lo), hi)
            q.update({"ref": ref, "start": start,
                      "superposed": any(o.get("superposed") for o in outs)})
            out[k] = q
        return dict(sorted(out.items(), key=lambda kv: -kv[1]["explained"]))

    def _fit(self, model, keys, ranked, sig, label, budget=None, share=1.0, least=2):
        """The fits of ``keys`` on top of ``model`` in parallel, inside ``share`` of the runs
        left (``Budget.afford``: the first keys kept); a signature run on top of ``model``
        is a known point of its fit, a superposed one (``_superposed``) is not."""
        keys, per = self.budget.afford(list(keys), budget or self.opts.fit_budget, label,
                                       share, least)
        if not keys:
            return []
        results = self._map(fit_candidate, [FitTask(self.cases, model, k[0], k[1],
                                                    ranked[k]["start"],
                                                    known=([] if ranked[k].get("superposed")
                                                           else [(ranked[k]["ref"], sig[k])]),
                                                    budget=per)
                                            for k in keys], label)
        self._count(sum(r["runs"] for r in results))
        for r in results:
            self._keep_fit(model, r)
        log.log(self.level, "  %s: %d runs", label, sum(r["runs"] for r in results))
        return results

    def _superposed(self, cur, keys) -> dict:
        """Each candidate's first-round signature added to the current outputs, as if the
        effects added up: the second round screened without running its signatures (the
        budget's; the fits then run the candidates on top of the named effects)."""
        out = {}
        for k in keys:
            sig0 = self.signatures0.get(k)
            if sig0 is None or any("error" in o for o in sig0):
                continue
            outs = []
            for co, so, bo in zip(cur, sig0, self.base):
                y = {ch: (np.asarray(v) + np.asarray(so["y"][ch]) - np.asarray(bo["y"][ch])
                          if ch in so["y"] and ch in bo["y"]
                          and np.shape(v) == np.shape(so["y"][ch]) else v)
                     for ch, v in co["y"].items()}
                outs.append({"y": y, "superposed": True})
            out[k] = outs
        return out

    def _polish(self, model, r, label, reuse=True):
        """The named candidate's size searched again around its optimum with finer steps (a
        factor 1.25): the cost of a clearance or a breakaway is not smooth, and the round's
        budget can stop short of the optimum, which leaves a residual a right effect would not.
        The better of the two fits is kept, with every evaluation for its interval."""
        known = ([(r["size"], r["outputs"])] + ([r["neighbour"]] if r.get("neighbour") else [])
                 if reuse else [])          # reuse only runs made with the same fixed effects
        kept, per = self.budget.afford([r], self.opts.polish_budget, label, POLISH_SHARE,
                                       POLISH_LEAST)
        if not kept:
            return r
        task = FitTask(self.cases, model, r["effect"], r["location"], r["size"], known=known,
                       budget=per, step=math.log(1.25))
        new = self._map(fit_candidate, [task], label)[0]
        self._count(new["runs"])
        self._keep_fit(model, new)
        log.log(self.level, "  %s: %d runs, size %.4g -> %.4g", label, new["runs"], r["size"],
                new["size"])
        # r's J rescored where its runs had these fixed effects: the round reset N_eff from its
        # best residual since r was scored
        old_J = score(self.cases, r["outputs"])[0] if reuse and r.get("outputs") else r["J"]
        if not new["J"] < old_J:
            return r
        old = rescaled(r["points"], r.get("n_eff_fit"), new["n_eff_fit"]) if reuse else []
        pts = {round(math.log(s), 9): (s, J, e) for s, J, e in old + list(new["points"])}
        out = dict(new)
        out["points"] = [pts[u] for u in sorted(pts)]
        out["runs"] = r.get("runs", 0) + new["runs"]
        return out

    def _finalists(self, ranked) -> list:
        """The best-screened candidates of distinct ambiguity groups, while their score is at
        least ``finalist_ratio`` of the best's (at most ``finalists``)."""
        fin, groups = [], []
        top = max((q["explained"] for q in ranked.values()), default=0.0)
        for k in ranked:
            if fin and ranked[k]["explained"] < self.opts.finalist_ratio * top:
                break
            g = isolability.group_of(self.iso, E.key_of(*k))
            if any(E.key_of(*f) in g for f in fin) and len(g) > 1:
                continue
            fin.append(k)
            groups.append(g)
            if len(fin) >= self.opts.finalists:
                break
        return fin

    def _rank(self, cur, cur_E, results, ranked, model=()) -> dict:
        """Delta BIC_eff of each fitted candidate over the current model, with the effective
        sample sizes of the best candidate's residual; ``model``: the effects already named,
        on top of which a candidate is a second effect."""
        ok = [r for r in results if math.isfinite(r["J"])]
        info = {"candidates": {}, "results": {}, "best": None, "screened": {}}
        for k, q in ranked.items():
            info["screened"][E.key_of(*k)] = {"explained_predicted": q["explained"],
                                              "size_predicted": q["start"]}
        if not ok:
            return info
        best_r = min(ok, key=lambda r: r["J"])
        for p, r in zip(self.problems, self._residuals(best_r["outputs"])):
            p.set_n_eff(r)
        n_eff = sum(p.total_n_eff() for p in self.problems)
        m_cur = self._m2ll(cur)
        for r in ok:
            key = E.key_of(r["effect"], r["location"])
            dbic = m_cur - self._m2ll(r["outputs"]) - math.log(max(n_eff, 2.0))
            sup, drop, worst = decide.supported(cur_E, r["excess"], self.tau, dbic)
            on_top = [E.key_of(*m[:2]) for m in model]
            if sup and on_top and self._explained(cur_E):
                # a second effect where the first already explains what the verdict asks: it
                # must raise the posterior too (a right effect on a unit 3 % off nominal
                # leaves a misfit that another takes up); where the first leaves more than a
                # right one would, the support rules above decide, as they did (a 2.5x dead
                # band beside a 4.2x friction would be lost in the first's misfit scale)
                # (at the likelihood's own scale, T = 1: the calibrated temperatures are for
                # the reported probabilities, this rule was measured without them)
                # Only records whose residual still stands above their noise floor count: a
                # gap the noise hides is nothing left to explain (a spurious 0.09 mm summing
                # clearance took up the sweep's 0.0058 under its 0.0103 floor)
                vis = [i for i, (e, p) in enumerate(zip(cur_E, self.problems))
                       if p.above_floor(e)]
                sup = bool(vis) and posterior.adds(
                    [self.scales[i] for i in vis], on_top + [key], [cur_E[i] for i in vis],
                    [r["excess"][i] for i in vis], self.kinds)
            info["candidates"][key] = {"delta_bic": dbic, "supported": sup,
                                       "excess_drop_thresholds": drop,
                                       "worst_increase_thresholds": worst,
                                       "size": r["size"], "excess_after": r["excess"],
                                       "J": r["J"], "n_eff_total": n_eff}
            info["results"][key] = r
        sup = {k: v for k, v in info["candidates"].items() if v["supported"]}
        pool = sup or info["candidates"]
        info["best"] = max(pool, key=lambda k: pool[k]["delta_bic"])
        return info

    def _backward(self, model, named_fits):
        """Drop each named effect and re-test; refit each with the others fixed."""
        opts = self.opts
        log.log(self.level, "  backward pass over %s", ", ".join(E.key_of(*m[:2]) for m in model))
        if self.budget.left() < len(model):
            self.budget.trimmed.append("backward pass: left out")
            outs = self._outputs(model, "named model")
            return model, outs, self._excess(outs), named_fits
        full = self._outputs(model, "backward: full model")
        full_E = self._excess(full)
        without = self._run_models([tuple(x for x in model if x is not m) for m in model],
                                   "backward: each dropped")
        keep = []
        for m, outs in zip(model, without):
            e = self._excess(outs)
            sup, drop, _ = decide.supported(e, full_E, self.tau, math.inf)
            if sup:
                keep.append(m)
            else:
                log.log(self.level, "  dropped %s: removing it costs %.2f thresholds",
                        E.key_of(*m[:2]), drop)
        model = tuple(keep)
        if not model:
            return (), self.base, list(self.E0), {}
        if len(model) == 1:
            results = [named_fits[model[0][:2]]]
        else:
            # each refitted beside the others, or its size kept when the budget leaves no
            # refit; under a budget only the effects named before the last (which was
            # fitted beside them already)
            redo = list(model) if self.budget.total is None else list(model[:-1])
            kept, per = self.budget.afford(redo, max(4, opts.fit_budget - 2),
                                           "backward: refit each", 1.0, least=3)
            kept = kept if len(kept) == len(redo) else []
            tasks = [FitTask(self.cases, tuple(x for x in model if x is not m), m[0], m[1],
                             m[2], budget=per) for m in kept]
            results = self._map(fit_candidate, tasks, "backward: refit each") if tasks else []
            self._count(sum(r.get("runs", 0) for r in results))
            for task, r in zip(tasks, results):
                self._keep_fit(task.fixed, r)
            redone = {m[:2]: r for m, r in zip(kept, results)}
            results = [redone.get(m[:2], dict(named_fits[m[:2]], size=m[2])) for m in model]
        new, fits = [], {}
        for m, r in zip(model, results):
            new.append((m[0], m[1], r["size"]))
            fits[m[:2]] = r
        model = tuple(new)
        outs = self._outputs(model, "backward: refitted model")
        exc = self._excess(outs)
        if len(model) > 1 and not self._explained(exc):
            model, outs, exc, fits = self._joint(model, outs, exc, fits)
        return model, outs, exc, fits

    def _joint(self, model, outs, exc, fits):
        """The named effects were fitted one at a time: their sizes searched together
        (``fitting.fit_joint``); when that still leaves more than right effects would, the
        same search with each named effect moved to each other location of its kind (a
        friction fitted at the pedal in place of the summing lever takes up a clearance's
        lost motion differently). Then each searched again with finer steps and the others at
        the joint sizes (``_polish``: the evaluations its interval is read from). Kept when
        the excess left is smaller."""
        fallback = model
        J0 = self._m2ll(outs)
        best = self._joint_search([model], "backward: joint fit")
        if not self._explained(best["excess"]):
            named = [m[:2] for m in model]
            seen = {k: r["size"] for rd in self.rounds for k, r in rd["results"].items()}
            moved = [model[:i] + ((e, loc, seen.get(E.key_of(e, loc), m[2])),) + model[i + 1:]
                     for i, m in enumerate(model) for e, loc in self.keys
                     if e == m[0] and loc != m[1] and (e, loc) not in named]
            if moved:       # a size referred elsewhere may differ more: a wider design
                other = self._joint_search(moved, "backward: joint fit, other locations",
                                           span=math.log(2.5))
                if other["J"] < best["J"]:
                    best = other
        if not best["J"] < J0:
            if best["model"] is not None:       # (None: the budget left no joint search)
                log.log(self.level, "  backward: joint fit found no better sizes (-2 log L "
                        "%.6g)", J0)
            return fallback, outs, exc, fits
        log.log(self.level, "  backward: joint fit -> %s", ", ".join(
            f"{E.key_of(*m[:2])} {m[2]:.4g}" for m in best["model"]))
        model = best["model"]
        new = {}
        for i, m in enumerate(model):
            others = tuple(x for k, x in enumerate(model) if k != i)
            r = dict(fits.get(m[:2], {"effect": m[0], "location": m[1], "points": []}),
                     size=m[2], J=math.inf, runs=0)
            if self.budget.room(POLISH_SHARE) < POLISH_LEAST:   # no polish affordable:
                # the joint sizes as found
                self.budget.trimmed.append(f"backward: polish {E.key_of(*m[:2])}: left out")
                new[m[:2]] = dict(r, J=best["J"])
                continue
            r = self._polish(others, r, f"backward: polish {E.key_of(*m[:2])}", reuse=False)
            if math.isfinite(r["J"]):
                model = others[:i] + ((m[0], m[1], r["size"]),) + others[i:]
                new[m[:2]] = r
        if len(new) < len(model):
            return fallback, outs, exc, fits
        outs2 = self._outputs(model, "backward: jointly fitted model")
        exc2 = self._excess(outs2)
        if sum(exc2) < sum(exc):
            return model, outs2, exc2, new
        return fallback, outs, exc, fits

    def _joint_search(self, starts, label, span=JOINT_SPAN) -> dict:
        """``fit_joint`` from each start model in parallel; the best, with its model."""
        starts, per = self.budget.afford(list(starts), self.opts.joint_budget, label,
                                         least=JOINT_LEAST)
        if not starts:
            return {"J": math.inf, "excess": [math.inf] * len(self.cases), "model": None}
        res = self._map(fit_joint, [JointTask(self.cases, m, budget=per, span=span)
                                    for m in starts], label)
        self._count(sum(r["runs"] for r in res))
        for m, r in zip(starts, res):
            self._keep(tuple((e, loc, s) for (e, loc, _), s in zip(m, r["sizes"])),
                       r["outputs"])
        i = min(range(len(res)), key=lambda k: res[k]["J"])
        r = dict(res[i])
        r["model"] = tuple((m[0], m[1], s) for m, s in zip(starts[i], r["sizes"]))
        return r

    # ------------------------------------------------------------------
    def _windows(self, ci):
        p, o = self.problems[ci], self.base[ci]["y"]
        wins = windows(p, o, math.sqrt(self.tau[ci]))
        for w in wins:
            w.update(regimes(p, w, o))
        return wins

    def _gaps(self, outs):
        return ", ".join(f"{p.gap(r):.4f}" for p, r in zip(self.problems, self._residuals(outs)))

    def _units(self, exc):
        return ", ".join(f"{e / t:.2f}" for e, t in zip(exc, self.tau))

    def _result(self, final) -> DiagnosisResult:
        """What the diagnosis found, for the report and the suite (``result``): the residuals
        before and after, the effective sample sizes of the final residual, the verdict."""
        res0, res1 = self._residuals(self.base), self._residuals(final)
        for p, r in zip(self.problems, res1):
            p.set_n_eff(r)
        E1 = [p.excess(r) for p, r in zip(self.problems, res1)]
        if self.model:
            verdict = ("named" if self._explained(E1)
                       else "unexplained")
        else:
            verdict = ("unexplained" if any(e > t for e, t in zip(self.E0, self.tau))
                       and not self.below_noise else "none")
        return DiagnosisResult(
            records=self.recs, drives=self.drives, problems=self.problems, thresholds=self.thr,
            excess_threshold=self.tau, calibration=self.calibration,
            calibration_file=self.calibration_file, base_outputs=self.base, final_outputs=final,
            residuals_before=res0, residuals_after=res1, excess_before=self.E0, excess_after=E1,
            windows=self.windows, isolability=self.iso, rounds=self.rounds, model=self.model,
            named_fits=self.named_fits, uncertainty=self.uncertainty, verdict=verdict,
            model_runs=self.runs, derivative_evals=self.model_evals,
            wall_s=time.perf_counter() - self.wall0, nuisance_stated=self.opts.nuisance is not None,
            budget=self.budget.as_dict())


def run_diagnosis(files, out=None, options: Options = None) -> DiagnosisResult:
    """Diagnose ``files`` (records of one unit): the ``DiagnosisResult``, with its ``report``
    built (``report.build``); ``out`` written when given (``report.write``)."""
    opts = options or Options()
    if out is not None:                   # a user's file in the way: exit 2 before the work
        check_out(out, files)
    result = Diagnosis(list(files), opts).run()
    result.report = build(result, next_test=opts.next_test)
    _data_quality(result)
    for f, drv in zip(result.report.get("files", []), result.drives):
        f["input"]["timing"] = jsonable(drv.timing)    # release, holds, reversals (driving)
    if out is not None:
        write(result, out)
    return result


def _data_quality(result):
    """``data_quality`` of each record into its ``files[]`` entry, and over all records at the
    top: every gap (with its file), the masked share per channel (the largest over the
    records), the rates (the slowest), the notes (with their file)."""
    rep, recs = result.report, result.records
    top = {"gaps": [], "masked_share": {}, "rates_hz": {}, "notes": []}
    for i, rec in enumerate(recs):
        dq = rec.data_quality
        if i < len(rep.get("files", [])):
            rep["files"][i]["data_quality"] = dq
        top["gaps"] += [dict(g, file=rec.path) for g in dq.get("gaps", [])]
        for c, v in dq.get("masked_share", {}).items():
            top["masked_share"][c] = max(v, top["masked_share"].get(c, 0.0))
        for c, v in dq.get("rates_hz", {}).items():
            top["rates_hz"][c] = min(v, top["rates_hz"].get(c, v))
        top["notes"] += [f"{rec.path}: {n}" for n in dq.get("notes", [])]
    rep["data_quality"] = top


def diagnose(files, out=None, options: Options = None) -> dict:
    """The report of ``run_diagnosis`` (``report.build``'s keys), for scripts."""
    return run_diagnosis(files, out, options).report
