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
record has its own nuisance draw (``--perturb``) and noise.

Each record is one Dask task (synth, then a diagnosis inside the worker); results are appended
to ``results.jsonl`` as they land, so a crashed or stopped suite resumes where it was
(``--out`` the same directory). ``summary.json`` / ``summary.md``: the confusion matrix, the
isolation rate of the effect type (hidden effects at >= 1x threshold) and of the location
(where the isolability table calls it separable; otherwise the ambiguity set must hold it),
detection by magnitude, false alarms on clean records, decoys flagged unexplained, parameter
errors, the coverage of the 95 % intervals and the time per record.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import time
from pathlib import Path

import numpy as np

from ..model import measured
from ..model.config import load_scenario
from ..runtime import outputs
from ..runtime.parallel import Runner
from . import decide, effects as E
from .calibrate import calibrate, entry_name
from .decoys import DECOYS, visible_decoys
from .synth import synth
from .workflow import Options, run_diagnosis

log = logging.getLogger(__name__)

P_EFFECTS = {0: 0.22, 1: 0.5, 2: 0.18}    # the rest (0.1): a decoy
P_DECOY = 0.10
MANEUVERS = ("pedal_release", "static_sweep", "rudder_doublet@8")
MAGNITUDE = (0.5, 5.0)


def split_maneuver(text):
    name, _, dur = text.partition("@")
    return name, (float(dur.rstrip("s")) if dur else None)


def calibration_entry(cal, maneuver, duration):
    return cal.get("maneuvers", {}).get(entry_name(maneuver, duration))


def draw(seed: int, index: int, maneuvers, cal) -> dict:
    """The spec of record ``index`` of a suite of ``seed`` (deterministic)."""
    rng = np.random.default_rng([int(seed), int(index), 17])
    mtext = maneuvers[int(rng.integers(len(maneuvers)))]
    man, dur = split_maneuver(mtext)
    entry = calibration_entry(cal, man, dur)
    base = load_scenario(measured.maneuver_scenario(man))
    u = rng.uniform()
    spec = {"id": index, "seed": int(rng.integers(1 << 30)), "maneuver": man, "duration_s": dur,
            "hidden": [], "decoy": None, "sets": []}
    if u < P_DECOY:
        names = visible_decoys(entry, base)
        name = names[int(rng.integers(len(names)))]
        spec["decoy"] = name
        spec["sets"] = DECOYS[name][1](base)
        return spec
    u = (u - P_DECOY) / (1.0 - P_DECOY)
    n = 0 if u < P_EFFECTS[0] / 0.9 else (1 if u < (P_EFFECTS[0] + P_EFFECTS[1]) / 0.9 else 2)
    thr = entry["detection_thresholds"]
    keys = [k for k, v in thr.items() if v["detectable"]
            and v["size"] * MAGNITUDE[1] <= E.EFFECTS[E.split_key(k)[0]].size_bounds[1]]
    kinds = []
    for _ in range(n):
        pool = [k for k in keys if E.split_key(k)[0] not in kinds]
        k = pool[int(rng.integers(len(pool)))]
        eff, loc = E.split_key(k)
        kinds.append(eff)
        mult = float(math.exp(rng.uniform(*np.log(MAGNITUDE))))
        size = thr[k]["size"] * mult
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
                        seed=spec["seed"], sets=spec["sets"], duration_s=spec["duration_s"])
        res = run_diagnosis([path], options=Options(workers=0, progress=False, thresholds=cal))
    except outputs.Refused:         # the output folder refuses: the command's bad input
        raise
    except Exception as e:          # a failed record is a result too (and not retried forever)
        return {"spec": spec, "error": f"{type(e).__name__}: {e}",
                "wall_s": time.perf_counter() - t0}
    rep = res.report
    named = []
    for e in rep["missing_effects"] + rep["partial_effects"]:
        named.append({k: e.get(k) for k in ("name", "key", "parameters", "interval_95", "size",
                                            "confidence", "ambiguity_set", "alternatives")})
    return {"spec": spec, "verdict": res.verdict, "named": named,
            "gap_before": rep["gap_before"], "gap_after": rep["gap_after"],
            "runs": res.model_runs, "wall_s": time.perf_counter() - t0}


def run_suite(out, records=20, seed=0, maneuvers=MANEUVERS, scheduler=None, workers=2,
              progress=True, thresholds=None) -> dict:
    """``thresholds``: a calibration file (None: the packaged defaults). Maneuvers it lacks are
    calibrated into OUT/diagnosis_thresholds.json (a copy of it plus the new entries), which the
    suite then uses; a rerun resumes from that copy."""
    out = Path(out)
    outputs.makedirs(out / "records")  # here, not in a worker: a session knows it
    results = out / "results.jsonl"
    done = {}
    if results.is_file():
        outputs.check(results)   # resume from our own results only (a user's: exit 2)
        for line in results.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                done[row["spec"]["id"]] = row
    with Runner(scheduler, workers, progress) as runner:
        own_cal = out / "diagnosis_thresholds.json"
        cal = decide.load_calibration(own_cal if own_cal.is_file() else thresholds)
        missing = {}
        for m in maneuvers:
            man, dur = split_maneuver(m)
            if calibration_entry(cal, man, dur) is None:
                missing.setdefault(man, []).append(dur)
        if missing:
            if not own_cal.is_file():
                outputs.write_json(out, own_cal.name, cal)
            cal = calibrate(missing, path=own_cal, runner=runner, progress=progress)
        specs = [draw(seed, i, list(maneuvers), cal) for i in range(records)]
        todo = [s for s in specs if s["id"] not in done]
        log.info("suite: %d records, %d done, %d to run", records, len(done), len(todo))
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
    summary = score(rows, cal)
    summary.update({"seed": seed, "maneuvers": list(maneuvers), "records_requested": records})
    outputs.write_text(out, "summary.json", json.dumps(summary, indent=1))
    outputs.write_text(out, "summary.md", markdown(summary))
    return summary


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


def score(rows, cal) -> dict:
    kinds = ["none", "decoy"] + list(E.VOCABULARY)
    cols = ["none", "unexplained"] + list(E.VOCABULARY)
    conf = {k: {c: 0 for c in cols} for k in kinds}
    iso_type, iso_loc, loc_in_set, errs, cover, det_bins = [], [], [], [], [], {}
    clean, decoys, walls, runs, errors = [], [], [], [], []
    for r in rows:
        if "error" in r:
            errors.append({"id": r["spec"]["id"], "error": r["error"]})
            continue
        s = r["spec"]
        walls.append(r["wall_s"])
        runs.append(r["runs"])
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
        "time_per_record_s": {"median": float(np.median(walls)) if walls else None,
                              "mean": float(np.mean(walls)) if walls else None},
        "model_runs_per_record_median": float(np.median(runs)) if runs else None,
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
             f"| time per record (median) | {s['time_per_record_s']['median'] or 0:.0f} s | |",
             "", "Detection by magnitude (x detection threshold): " +
             ", ".join(f"{b}: {pct(v['rate'])} (n={v['n']})"
                       for b, v in s["detection_by_magnitude"].items()), "",
             "Confusion (rows: truth, columns: verdict or named kind):", ""]
    cols = list(next(iter(s["confusion"].values())))
    lines.append("| truth | " + " | ".join(cols) + " |")
    lines.append("| --- |" + " --- |" * len(cols))
    for k, row in s["confusion"].items():
        lines.append(f"| {k} | " + " | ".join(str(row[c]) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--records", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--maneuver", action="append", default=None)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", default=None)
    a = ap.parse_args(argv)
    s = run_suite(a.out, a.records, a.seed, tuple(a.maneuver or MANEUVERS), a.scheduler, a.workers)
    print(markdown(s))


if __name__ == "__main__":
    main()
