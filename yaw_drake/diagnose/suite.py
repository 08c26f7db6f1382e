"""The diagnosis suite: N records drawn from a seed, diagnosed on Dask, scored against what was
hidden.

Each record (``draw``): a maneuver of ``maneuvers``; 0, 1 or 2 hidden effects (probabilities
``P_EFFECTS``; two effects are of different kinds), each at a location the maneuver can detect,
its size log-uniform between 0.5x and 5x the effect's detection threshold on that maneuver
(measured by ``calibrate``: the size whose noise-free excess equals the false-alarm threshold);
about ``P_DECOY`` of the records carry instead an out-of-library difference through ``--set``
(``decoys.DECOYS``: a sensor lag, a feel-unit or inertia error, an aircraft-derivative or
hinge-moment error), each drawn only on a maneuver that can show it (its noise-free excess
above the maneuver's threshold, measured by ``calibrate`` like the effects' detection
thresholds: a 40 ms rudder-sensor lag on a 60 s static sweep leaves no gap to flag); every
record has its own nuisance draw.

The levels: records are synthesized at the nuisance ``--perturb F`` and the sensor noise
``--noise N`` (default: the calibration's, ``F_cal`` and ``N_cal``); the diagnosis is not told
them. The calibration's detection size is at F_cal and N_cal; at other levels the sizes are
drawn relative to the detection size *at the levels drawn*, the calibrated size times

    size_factor = max(1, F / F_cal, N / sqrt(tau_cal)),

tau_cal the maneuver's calibrated excess threshold: the threshold scales (F / F_cal)^2
(``decide.thresholds``), so a near-linear effect's detection size scales F / F_cal; and an
effect whose gap (sqrt of the excess, a fraction of span) lies below the noise floor (about N)
is never named (``workflow``: the traces show nothing to explain), and the calibrated size
makes a gap sqrt(tau_cal), so the size scales with N / sqrt(tau_cal). The static sweep's
threshold is so low (sqrt(tau_cal) = 0.0012) that the noise floor decides even at the
calibration's noise (0.002): its detection size is 1.67 times the excess threshold's, and the
suite draws it so; on the other maneuvers the factor is 1 at the calibration levels. Only
locations where 5x the scaled size stays within
the effect's ``size_bounds`` are drawn (fewer effects where none is left); the factor is stored
in each spec (``size_factor``), with ``perturb`` and ``noise``. A suite's ``results.jsonl``
holds one pair of levels: resuming it at others is refused (exit 2).

Each record is one Dask task (synth, then a diagnosis inside the worker); results are appended
to ``results.jsonl`` as they land, so a crashed or stopped suite resumes where it was
(``--out`` the same directory). ``summary.json`` / ``summary.md``: the confusion matrix, the
isolation rate of the effect type (hidden effects at >= 1x threshold) and of the location
(where the isolability table calls it separable; otherwise the ambiguity set must hold it),
detection by magnitude, false alarms on clean records, decoys flagged unexplained, parameter
errors, the coverage of the 95 % intervals and the time per record. Located effects (a kind
with several locations, hidden at >= 1x threshold): ``location_claimed_rate`` the share whose
kind was named with ``location_confidence`` >= 0.9 (``location_claimed``), and
``location_overconfident_rate`` the share of those claims whose key is not the hidden one
(0.0 when none is claimed; ``location_claim_n`` claims). ``probability_calibration_error``: the
expected calibration error (10 equal-width bins of probability, weighted by count) of the
claims: each reported named or partial effect at its ``probability``, right when an effect of
its kind was hidden, and each verdict ``none`` at the posterior's ``p_none``, right when
nothing was hidden and no decoy (``probability_n`` claims; ``reliability``: per bin the mean
probability, the share right and the count; ``reliability.png``). ``perturb`` and ``noise``:
the levels the records were drawn at. ``rescore(OUT)`` (``--rescore OUT``) scores a suite's
``results.jsonl`` again without running anything.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import measured
from ..model.config import load_scenario
from ..runtime import outputs
from ..runtime.parallel import Runner
from . import decide, effects as E
from .calibrate import calibrate, entry_name
from .decoys import DECOYS, visible_decoys
from .synth import DEFAULT_NOISE, DEFAULT_PERTURB, synth
from .workflow import Options, run_diagnosis
from . import posterior as P
from ..plots.reliability import reliability

log = logging.getLogger(__name__)

P_EFFECTS = {0: 0.22, 1: 0.5, 2: 0.18}    # the rest (0.1): a decoy
P_DECOY = 0.10
MANEUVERS = ("pedal_release", "static_sweep", "rudder_doublet@8")
MAGNITUDE = (0.5, 5.0)
RUN_BUDGET = Options.run_budget   # simulations of the record per diagnosis
CLAIM = P.CLAIM          # a location is claimed at location_confidence >= CLAIM (posterior)
BINS = 10                # equal-width probability bins of the calibration error


def split_maneuver(text):
    name, _, dur = text.partition("@")
    return name, (float(dur.rstrip("s")) if dur else None)


def calibration_entry(cal, maneuver, duration):
    return cal.get("maneuvers", {}).get(entry_name(maneuver, duration))


def levels(cal, perturb=None, noise=None) -> tuple:
    """(F, N): the nuisance and noise records are drawn at (None: the calibration's)."""
    f = float(cal.get("nuisance", DEFAULT_PERTURB)) if perturb is None else float(perturb)
    n = float(cal.get("noise", DEFAULT_NOISE)) if noise is None else float(noise)
    for name, v in (("--perturb", f), ("--noise", n)):
        if not (math.isfinite(v) and v >= 0):
            raise InputError(name, f"must be a finite number >= 0, got {v}")
    return f, n


def size_factor(entry, cal, perturb, noise) -> float:
    """The detection size at the levels (perturb, noise) over the calibrated one (module doc):
    max(1, F / F_cal, N / sqrt(tau_cal))."""
    f_cal = float(cal.get("nuisance", DEFAULT_PERTURB))
    tau = float(entry.get("excess_threshold", 0.0))
    nf = noise / math.sqrt(tau) if tau > 0 else 1.0
    return float(max(1.0, perturb / f_cal if f_cal > 0 else 1.0, nf))


def draw(seed: int, index: int, maneuvers, cal, perturb=None, noise=None) -> dict:
    """The spec of record ``index`` of a suite of ``seed`` (deterministic) at the levels
    ``perturb`` and ``noise`` (None: the calibration's; module doc)."""
    f, nz = levels(cal, perturb, noise)
    rng = np.random.default_rng([int(seed), int(index), 17])
    mtext = maneuvers[int(rng.integers(len(maneuvers)))]
    man, dur = split_maneuver(mtext)
    entry = calibration_entry(cal, man, dur)
    base = load_scenario(measured.maneuver_scenario(man))
    u = rng.uniform()
    factor = size_factor(entry, cal, f, nz)
    spec = {"id": index, "seed": int(rng.integers(1 << 30)), "maneuver": man, "duration_s": dur,
            "hidden": [], "decoy": None, "sets": [], "perturb": f, "noise": nz,
            "size_factor": factor}
    if u < P_DECOY:
        names = visible_decoys(entry, base)
        name = names[int(rng.integers(len(names)))]
        spec["decoy"] = name
        spec["sets"] = DECOYS[name][1](base)
        return spec
    u = (u - P_DECOY) / (1.0 - P_DECOY)
    n = 0 if u < P_EFFECTS[0] / 0.9 else (1 if u < (P_EFFECTS[0] + P_EFFECTS[1]) / 0.9 else 2)
    thr = entry["detection_thresholds"]
    keys = [k for k, v in thr.items() if v["detectable"] and v["size"] * factor * MAGNITUDE[1]
            <= E.EFFECTS[E.split_key(k)[0]].size_bounds[1]]
    kinds = []
    for _ in range(n):
        pool = [k for k in keys if E.split_key(k)[0] not in kinds]
        if not pool:             # only at levels where no size fits the bounds
            break
        k = pool[int(rng.integers(len(pool)))]
        eff, loc = E.split_key(k)
        kinds.append(eff)
        mult = float(math.exp(rng.uniform(*np.log(MAGNITUDE))))
        size = thr[k]["size"] * factor * mult
        placed = E.at_size(base, eff, loc, size)
        spec["hidden"].append({"key": k, "effect": eff, "location": loc, "size": size,
                               "multiple": mult, "parameters": placed.parameters()})
    return spec


def hide_text(h) -> str:
    return h["effect"] + ":" + ",".join(f"{k}={v}" for k, v in h["parameters"].items())


def run_record(args) -> dict:
    """Synth and diagnose one record inside a worker; the scored row. ``cal``: the loaded
    calibration the suite uses (it travels to the worker: none is read there)."""
    spec, out_dir, cal = args
    rec_path = Path(out_dir) / "records" / f"{spec['id']:04d}.csv"
    t0 = time.perf_counter()
    try:
        path, _ = synth(spec["maneuver"], rec_path, hides=[hide_text(h) for h in spec["hidden"]],
                        seed=spec["seed"], sets=spec["sets"], duration_s=spec["duration_s"],
                        perturb=spec.get("perturb", DEFAULT_PERTURB),
                        noise=spec.get("noise", DEFAULT_NOISE))
        res = run_diagnosis([path], options=Options(workers=0, progress=False, thresholds=cal,
                                                      next_test=False))
    except outputs.Refused:         # the output folder refuses: the command's bad input
        raise
    except Exception as e:          # a failed record is a result too (and not retried forever)
        return {"spec": spec, "error": f"{type(e).__name__}: {e}",
                "wall_s": time.perf_counter() - t0}
    rep = res.report
    named = []
    for part, group in ((False, "missing_effects"), (True, "partial_effects")):
        for e in rep.get(group) or []:
            row = {k: e.get(k) for k in STORED}
            row["partial"] = part
            named.append(row)
    # the posterior whole (its ``raw`` inputs too: probabilities can be recomputed offline)
    return {"spec": spec, "verdict": res.verdict, "named": named,
            "gap_before": rep["gap_before"], "gap_after": rep["gap_after"],
            "posterior": rep.get("posterior"), "nuisance": rep.get("nuisance"),
            "runs": res.model_runs, "wall_s": time.perf_counter() - t0}


# what a results.jsonl row keeps of each named or partial effect (the scoring needs these)
STORED = ("name", "key", "parameters", "interval_95", "size", "confidence", "ambiguity_set",
          "alternatives", "probability", "location_confidence", "location_claimed",
          "location_set")


def run_suite(out, records=20, seed=0, maneuvers=MANEUVERS, scheduler=None, workers=2,
              progress=True, thresholds=None, perturb=None, noise=None) -> dict:
    """``thresholds``: a calibration file (None: the packaged defaults). Maneuvers it lacks are
    calibrated into OUT/diagnosis_thresholds.json (a copy of it plus the new entries), which the
    suite then uses; a rerun resumes from that copy. ``perturb`` / ``noise``: the levels the
    records are drawn at (None: the calibration's; module doc); a resume at other levels than
    the results were made at is refused."""
    out = Path(out)
    results = out / "results.jsonl"
    own_cal = out / "diagnosis_thresholds.json"
    cal = decide.load_calibration(own_cal if own_cal.is_file() else thresholds)
    f, nz = levels(cal, perturb, noise)
    done = {}
    if results.is_file():
        outputs.check(results)   # resume from our own results only (a user's: exit 2)
        for line in results.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                done[row["spec"]["id"]] = row
        check_levels(results, done.values(), f, nz)
    outputs.makedirs(out / "records")  # here, not in a worker: a session knows it
    with Runner(scheduler, workers, progress) as runner:
        missing = {}
        for m in maneuvers:
            man, dur = split_maneuver(m)
            if calibration_entry(cal, man, dur) is None:
                missing.setdefault(man, []).append(dur)
        if missing:
            if not own_cal.is_file():
                outputs.write_json(out, own_cal.name, cal)
            cal = calibrate(missing, path=own_cal, runner=runner, progress=progress)
        specs = [draw(seed, i, list(maneuvers), cal, f, nz) for i in range(records)]
        todo = [s for s in specs if s["id"] not in done]
        log.info("suite: %d records, %d done, %d to run (perturb %g, noise %g)", records,
                 len(done), len(todo), f, nz)
        items = [(s, str(out), cal) for s in todo]
        landed = runner.as_completed(run_record, items, "suite: records")
        for k, (_, row) in enumerate(landed, 1):       # each row stored as it lands
            _append(results, row)
            if progress:
                runner.write(f"  record {row['spec']['id']}: "
                             f"{row.get('verdict', row.get('error'))}"
                             f" ({k}/{len(todo)}, {row['wall_s']:.0f} s)")
    rows = [json.loads(x) for x in results.read_text().splitlines() if x.strip()]
    rows = [r for r in rows if r["spec"]["id"] < records]
    meta = {"seed": seed, "maneuvers": list(maneuvers), "records_requested": records,
            "thresholds": None if thresholds is None else str(thresholds),
            "perturb": f, "noise": nz}
    return _finish(out, rows, cal, meta)


def row_levels(row) -> tuple:
    """(perturb, noise) a results row was drawn at (rows of suites before the levels: the
    synth defaults they were made with)."""
    s = row["spec"]
    return float(s.get("perturb", DEFAULT_PERTURB)), float(s.get("noise", DEFAULT_NOISE))


def check_levels(results, rows, perturb, noise):
    """Refuse (InputError) results drawn at levels other than (perturb, noise)."""
    made = {row_levels(r) for r in rows}
    other = sorted(lv for lv in made if not (math.isclose(lv[0], perturb, rel_tol=1e-9,
                                                          abs_tol=1e-15)
                                             and math.isclose(lv[1], noise, rel_tol=1e-9,
                                                              abs_tol=1e-15)))
    if other:
        was = ", ".join(f"--perturb {a:g} --noise {b:g}" for a, b in other)
        raise InputError(str(results), f"made at {was}; this run asks --perturb {perturb:g} "
                                       f"--noise {noise:g}: a suite's records are not mixed "
                                       f"(another --out, or the same levels)")


def rescore(out_dir) -> dict:
    """Score a suite's ``results.jsonl`` in ``out_dir`` again (summary.json, summary.md,
    reliability.png), nothing run; the seed, maneuvers, record count and thresholds file come
    from its summary.json when there is one."""
    out = Path(out_dir)
    results = out / "results.jsonl"
    if not results.is_file():
        raise InputError(str(results), "no results.jsonl to rescore")
    rows = []
    for i, line in enumerate(results.read_text().splitlines(), 1):
        if line.strip():
            try:
                rows.append(json.loads(line))
            except ValueError as e:
                raise InputError(f"{results}, line {i}", f"not a results row: {e}") from None
    prev = {}
    if (out / "summary.json").is_file():
        prev = json.loads((out / "summary.json").read_text())
    own_cal = out / "diagnosis_thresholds.json"
    cal = decide.load_calibration(own_cal if own_cal.is_file() else prev.get("thresholds"))
    records = prev.get("records_requested")
    if records is not None:
        rows = [r for r in rows if r["spec"]["id"] < records]
    made = sorted({row_levels(r) for r in rows})
    meta = {"seed": prev.get("seed"), "records_requested": records,
            "maneuvers": prev.get("maneuvers") or sorted(
                {r["spec"]["maneuver"] + (f"@{r['spec']['duration_s']:g}"
                                          if r["spec"].get("duration_s") else "")
                 for r in rows}),
            "thresholds": prev.get("thresholds"),
            "perturb": made[0][0] if len(made) == 1 else None,
            "noise": made[0][1] if len(made) == 1 else None}
    # the probabilities again from each row's stored inputs, under the calibration's constants
    # (the posterior may have been recalibrated since the rows were made)
    rows = [P.rescore_row(r, P.settings(cal), cal)[0]
            if "error" not in r and (r.get("posterior") or {}).get("raw") else r for r in rows]
    return _finish(out, rows, cal, meta)


def _finish(out, rows, cal, meta) -> dict:
    summary = score(rows, cal)
    summary.update(meta)
    summary["size_factors"] = {
        m: size_factor(calibration_entry(cal, *split_maneuver(m)) or {}, cal,
                       meta["perturb"], meta["noise"])
        for m in meta["maneuvers"] if meta["perturb"] is not None}
    outputs.write_text(out, "summary.json", json.dumps(summary, indent=1))
    outputs.write_text(out, "summary.md", markdown(summary))
    reliability(summary["reliability"], out / "reliability.png",
                f"suite seed {meta['seed']}: perturb {meta['perturb']}, noise {meta['noise']}; "
                f"calibration error {_fmt(summary['probability_calibration_error'])} "
                f"(n={summary['probability_n']})")
    return summary


def _fmt(v, spec=".3f"):
    return "-" if v is None else format(v, spec)


def _append(path, row):
    outputs.append_text(path.parent, path.name, json.dumps(row) + "\n")


# ---------------------------------------------------------------------------
def _match(h, named):
    """The named effect of the same kind as hidden h, and the estimate at h's location."""
    same = [n for n in named if n["name"] == h["effect"]]
    if not same:
        return None, None
    n = same[0]
    if n["key"] == h["key"]:
        return n, n
    for a in n.get("alternatives") or []:
        if a["key"] == h["key"]:
            return n, a
    return n, None


def _separable(cal, spec, key) -> bool:
    entry = calibration_entry(cal, spec["maneuver"], spec["duration_s"]) or {}
    groups = entry.get("isolability", {}).get("groups", [])
    return not any(key in g and len(g) > 1 for g in groups)


def _probability(e):
    """A named or partial effect's posterior probability (rows before the posterior: its
    ``confidence``), or None."""
    p = e.get("probability")
    return p if p is not None else e.get("confidence")


def _claimed(e) -> bool:
    c = e.get("location_claimed")
    if c is not None:
        return bool(c)
    lc = e.get("location_confidence")
    return lc is not None and lc >= CLAIM


def probability_claims(r) -> list:
    """(probability, right?) of a scored row's claims (module doc): each named or partial
    effect, right when an effect of its kind was hidden; a verdict none at p_none, right
    when nothing was hidden and no decoy."""
    s = r["spec"]
    kinds = {h["effect"] for h in s["hidden"]}
    out = []
    for e in r.get("named") or []:
        p = _probability(e)
        if p is not None:
            out.append((float(p), e["name"] in kinds))
    if r["verdict"] == "none":
        p = (r.get("posterior") or {}).get("p_none")
        if p is not None:
            out.append((float(p), not s["hidden"] and not s["decoy"]))
    return out


def calibration_error(claims, bins=BINS) -> tuple:
    """(expected calibration error, reliability bins) of [(probability, right?)]: ``bins``
    equal-width bins of [0, 1], each |mean probability - share right| weighted by its count."""
    table = [{"lo": i / bins, "hi": (i + 1) / bins, "p_mean": None, "right_rate": None, "n": 0}
             for i in range(bins)]
    groups = [[] for _ in range(bins)]
    for p, ok in claims:
        groups[min(max(int(p * bins), 0), bins - 1)].append((p, ok))
    ece = 0.0
    for row, g in zip(table, groups):
        if g:
            row["p_mean"] = float(np.mean([p for p, _ in g]))
            row["right_rate"] = float(np.mean([ok for _, ok in g]))
            row["n"] = len(g)
            ece += len(g) * abs(row["p_mean"] - row["right_rate"])
    return (ece / len(claims) if claims else None), table


def score(rows, cal) -> dict:
    kinds = ["none", "decoy"] + list(E.VOCABULARY)
    cols = ["none", "unexplained"] + list(E.VOCABULARY)
    conf = {k: {c: 0 for c in cols} for k in kinds}
    iso_type, iso_loc, loc_in_set, errs, cover, det_bins = [], [], [], [], [], {}
    clean, decoys, walls, runs, errors = [], [], [], [], []
    located, claims_right, prob_claims = [], [], []
    for r in rows:
        if "error" in r:
            errors.append({"id": r["spec"]["id"], "error": r["error"]})
            continue
        s = r["spec"]
        walls.append(r["wall_s"])
        runs.append(r["runs"])
        prob_claims += probability_claims(r)
        named = r["named"] if r["verdict"] == "named" else []
        if s["decoy"]:
            decoys.append(r["verdict"] == "unexplained")
            conf["decoy"][r["verdict"] if r["verdict"] != "named" else named[0]["name"]] += 1
            continue
        if not s["hidden"]:
            clean.append(r["verdict"])
            conf["none"][r["verdict"] if r["verdict"] != "named" else named[0]["name"]] += 1
            continue
        for h in s["hidden"]:
            n, est = _match(h, named)
            col = h["effect"] if n else r["verdict"] if r["verdict"] != "named" else (
                next((x["name"] for x in named if x["name"] not in
                      [g["effect"] for g in s["hidden"]]), "none"))
            conf[h["effect"]][col] += 1
            b = "0.5-1x" if h["multiple"] < 1 else ("1-2x" if h["multiple"] < 2 else "2-5x")
            det_bins.setdefault(b, []).append(n is not None)
            if h["multiple"] < 1:
                continue
            iso_type.append(n is not None)
            if "@" in h["key"]:          # a kind of several locations
                claim = n is not None and _claimed(n)
                located.append(claim)
                if claim:
                    claims_right.append(n["key"] == h["key"])
            if n is None:
                continue
            loc_in_set.append(h["key"] in (n.get("ambiguity_set") or [n["key"]]))
            if _separable(cal, s, h["key"]):
                iso_loc.append(n["key"] == h["key"])
            if est is not None:
                prim = E.EFFECTS[h["effect"]].primary()
                tv = h["parameters"][prim]
                errs.append(abs(est["parameters"][prim] - tv) / abs(tv))
                if est is n and n.get("interval_95"):
                    lo, hi = n["interval_95"].get(prim, [None, None])
                    if lo is not None and hi is not None:
                        cover.append(min(lo, hi) <= tv <= max(lo, hi))

    def rate(v):
        return float(np.mean(v)) if v else None

    ece, table = calibration_error(prob_claims)
    made = {row_levels(r) for r in rows}
    return {
        "records_scored": len(walls), "records_failed": errors,
        "isolation_rate_type": rate(iso_type), "isolation_n": len(iso_type),
        "isolation_rate_location_where_separable": rate(iso_loc), "location_n": len(iso_loc),
        "location_in_ambiguity_set": rate(loc_in_set),
        "detection_by_magnitude": {b: {"rate": rate(v), "n": len(v)}
                                   for b, v in sorted(det_bins.items())},
        "false_alarm_rate_clean": rate([v == "named" for v in clean]),
        "clean_unexplained_rate": rate([v == "unexplained" for v in clean]), "clean_n": len(clean),
        "decoys_flagged_unexplained": rate(decoys), "decoys_n": len(decoys),
        "parameter_error_median": float(np.median(errs)) if errs else None,
        "parameter_error_p90": float(np.percentile(errs, 90)) if errs else None,
        "parameter_n": len(errs),
        "interval_coverage_95": rate(cover), "interval_n": len(cover),
        "location_claimed_rate": rate(located), "location_located_n": len(located),
        "location_overconfident_rate": (1.0 - rate(claims_right)) if claims_right else 0.0,
        "location_claim_n": len(claims_right),
        "probability_calibration_error": ece, "probability_n": len(prob_claims),
        "reliability": table,
        "perturb": next(iter(made))[0] if len(made) == 1 else None,
        "noise": next(iter(made))[1] if len(made) == 1 else None,
        "time_per_record_s": {"median": float(np.median(walls)) if walls else None,
                              "mean": float(np.mean(walls)) if walls else None},
        "model_runs_per_record_median": float(np.median(runs)) if runs else None,
        "model_runs_per_record_p90": float(np.percentile(runs, 90)) if runs else None,
        "model_runs_per_record_max": float(max(runs)) if runs else None,
        "model_runs_within_50": rate([x <= RUN_BUDGET for x in runs]),
        "confusion": conf,
        "detection_thresholds": {k: {kk: vv["parameters"] for kk, vv in
                                     v.get("detection_thresholds", {}).items()}
                                 for k, v in cal.get("maneuvers", {}).items()},
        "definitions": __doc__.split("``summary.json`` / ``summary.md``:")[1].strip(),
    }


def markdown(s) -> str:
    def pct(v):
        return "-" if v is None else f"{100 * v:.0f} %"
    lines = [f"# Diagnosis suite: {s['records_scored']} records (seed {s['seed']}, "
             f"{', '.join(s['maneuvers'])})", "",
             f"Drawn at nuisance {_fmt(s.get('perturb'), 'g')} and noise "
             f"{_fmt(s.get('noise'), 'g')} (diagnose told neither).", "",
             "| figure | value | target |", "| --- | --- | --- |",
             f"| isolation of the effect type (>= 1x threshold, n={s['isolation_n']}) | "
             f"{pct(s['isolation_rate_type'])} | >= 90 % |",
             f"| isolation of the location where separable (n={s['location_n']}) | "
             f"{pct(s['isolation_rate_location_where_separable'])} | |",
             f"| location in the reported ambiguity set | "
             f"{pct(s['location_in_ambiguity_set'])} | |",
             f"| false alarms on clean records (n={s['clean_n']}) | "
             f"{pct(s['false_alarm_rate_clean'])} | <= 5 % |",
             f"| clean records called unexplained | {pct(s['clean_unexplained_rate'])} | |",
             f"| decoys flagged unexplained (n={s['decoys_n']}) | "
             f"{pct(s['decoys_flagged_unexplained'])} | >= 80 % |",
             f"| median parameter error (n={s['parameter_n']}) | "
             f"{pct(s['parameter_error_median'])} | <= 15 % |",
             f"| 95 % intervals holding the truth (n={s['interval_n']}) | "
             f"{pct(s['interval_coverage_95'])} | 85-99 % |",
             f"| located effects claimed (location_confidence >= {CLAIM}, "
             f"n={s['location_located_n']}) | {pct(s['location_claimed_rate'])} | |",
             f"| location claims wrong (n={s['location_claim_n']}) | "
             f"{pct(s['location_overconfident_rate'])} | <= 5 % |",
             f"| probability calibration error ({BINS} bins, n={s['probability_n']}) | "
             f"{_fmt(s['probability_calibration_error'])} | <= 0.10 |",
             f"| time per record (median) | {s['time_per_record_s']['median'] or 0:.0f} s | |",
             f"| simulations per diagnosis (median, p90, max) | "
             f"{s.get('model_runs_per_record_median') or 0:.0f}, "
             f"{s.get('model_runs_per_record_p90') or 0:.0f}, "
             f"{s.get('model_runs_per_record_max') or 0:.0f}; "
             f"{pct(s.get('model_runs_within_50'))} within {RUN_BUDGET} | <= {RUN_BUDGET} |",
             "", "Detection by magnitude (x detection threshold): " +
             ", ".join(f"{b}: {pct(v['rate'])} (n={v['n']})"
                       for b, v in s["detection_by_magnitude"].items()), "",
             "Reliability (probability bin: mean probability, share right, n): " +
             (", ".join(f"{b['lo']:.1f}-{b['hi']:.1f}: {b['p_mean']:.2f}, "
                        f"{b['right_rate']:.2f}, {b['n']}" for b in s["reliability"] if b["n"])
              or "-"), "",
             "Confusion (rows: truth, columns: verdict or named kind):", ""]
    cols = list(next(iter(s["confusion"].values())))
    lines.append("| truth | " + " | ".join(cols) + " |")
    lines.append("| --- |" + " --- |" * len(cols))
    for k, row in s["confusion"].items():
        lines.append(f"| {k} | " + " | ".join(str(row[c]) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None)
    ap.add_argument("--rescore", default=None, metavar="DIR", help="score DIR/results.jsonl "
                    "again, nothing run")
    ap.add_argument("--records", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--maneuver", action="append", default=None)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--thresholds", default=None)
    ap.add_argument("--perturb", type=float, default=None)
    ap.add_argument("--noise", type=float, default=None)
    a = ap.parse_args(argv)
    if not (a.rescore or a.out):
        ap.error("--out DIR (run a suite) or --rescore DIR")
    try:
        s = rescore(a.rescore) if a.rescore else run_suite(
            a.out, a.records, a.seed, tuple(a.maneuver or MANEUVERS), a.scheduler, a.workers,
            thresholds=a.thresholds, perturb=a.perturb, noise=a.noise)
    except InputError as e:         # bad input: one line, exit 2 (as the yaw-drake command)
        sys.stderr.write(f"error: {e}\n")
        return 2
    sys.stdout.write(markdown(s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
