"""Threshold calibration: measured on clean perturbed records, written to a thresholds file
(``--out FILE``; default ``user_thresholds_file()``, in the user data directory), never into the
installed package: its ``data/diagnosis_thresholds.json`` is the read-only default that
``decide`` reads unless a diagnosis is given a file (``diagnose --thresholds FILE``).

The generic rigs ``ground`` and ``flight`` (no schedule) are calibrated on records of a named
maneuver relabelled as the rig (``SOURCES``; the entry's ``records_from`` says which), so that
their baseline is driven by the measured input as a user's record's is.

For each maneuver (and record length):

* ``records`` clean records (``synth``, nothing hidden, ``--perturb F --noise N``, seeds
  ``SEED0..``) are run through the baseline: their excess gap (``residuals``) has a normal fit;
  the threshold is its (1 - ``false_alarm``) quantile (default 1 %), never below 1.25 times the
  largest clean value seen. A clean record above it is a false alarm;
* each candidate's *detection threshold*: the size at which the effect, hidden in the nominal
  model without noise or nuisance, makes an excess equal to the threshold (bisection in log
  size), never below the effect's ``detection_floor``; the suite draws its magnitudes from
  0.5x to 5x of these;
* the isolability table of the maneuver at its nominal inputs (``isolability``), each signature
  at the size the diagnosis runs it at (``fitting.signature_size``), so that a diagnosis can
  say which maneuver would separate an ambiguity set;
* each out-of-library decoy's visibility (``decoys``): its noise-free excess against the
  threshold; the suite draws only visible ones.

``python -m yaw_drake.diagnose.calibrate --records 20`` (or ``yaw-drake diagnosis-calibrate``)
writes the file (through ``runtime.outputs``: it replaces only a file it wrote); it resumes
from a partial file (maneuvers already done are kept unless ``--redo``). To refresh the \
packaged defaults in a checkout, calibrate into a file and copy it
over ``yaw_drake/data/diagnosis_thresholds.json``.
"""
from __future__ import annotations

import argparse
import logging
import math
import tempfile
from pathlib import Path

import numpy as np
import platformdirs

from ..model import measured
from ..errors import InputError
from ..model.config import load_scenario
from ..runtime import outputs
from ..runtime.parallel import Runner
from . import decide, driving, effects as E, isolability
from .decoys import DECOYS, applicable
from .evaluate import run_job
from .fitting import Case, baseline_scenario, signature_size
from .residuals import Problem
from .synth import synth

log = logging.getLogger(__name__)

SEED0 = 5000
SIGNATURES_AT = "signature_size"   # entries whose isolability used reference sizes are redone
# maneuver -> record length (s) of the calibrated entries; None: the maneuver's own duration
MANEUVERS = {"pedal_release": [None], "static_sweep": [None], "rudder_doublet": [None, 8.0],
             "kick_and_rest": [None, 10.0], "ground": [None], "flight": [None, 10.0]}
# the generic rigs (``driving.GENERIC``) have no schedule to synthesize: their records are a
# representative named maneuver's, relabelled (``# maneuver: ground`` / ``flight``), so that
# the baseline is driven by the measured input as a diagnosis drives such a record (the
# sensors' noise and calibration errors then reach the model's input). maneuver -> (source,
# --set): the flight records without turbulence (the rig's own, '# turbulence: off'): a record
# saying 'on' is run against the default Von Karman gust, another realization than the
# truth's (a clean relabelled kick_and_rest measured 660 thresholds so, 2.5 without)
SOURCES = {"ground": ("pedal_release", ()),
           "flight": ("kick_and_rest", ("turbulence=!NoTurbulence {}",))}


def records_from(maneuver) -> str:
    src, sets = SOURCES[maneuver]
    return (f"synth {src}" + "".join(f" --set '{x}'" for x in sets) +
            f", relabelled '# maneuver: {maneuver}' (driven by the measured input)")


def record(maneuver, tmp, name, sets=(), **kw):
    """The synth record of ``maneuver`` (for a generic rig: of its ``SOURCES`` maneuver,
    relabelled as the rig), read back."""
    src, more = SOURCES.get(maneuver, (maneuver, ()))
    path, _ = synth(src, Path(tmp) / name, sets=list(more) + list(sets), **kw)
    rec = measured.read(path, warn=False)
    if maneuver in SOURCES:
        rec.metadata["maneuver"] = maneuver        # what the file's '# maneuver:' line would say
    return rec


def user_thresholds_file() -> Path:
    """Where a calibration goes when no ``--out`` is given: the user data directory."""
    return Path(platformdirs.user_data_dir("yaw-drake")) / "diagnosis_thresholds.json"


def thresholds_out(path=None) -> Path:
    """The file a calibration writes: ``path``, or ``user_thresholds_file()``; never the
    packaged defaults, nor a file a calibration did not write (InputError, before any work)."""
    path = Path(path) if path else user_thresholds_file()
    if path.resolve() == decide.PACKAGED.resolve():
        raise InputError(str(path), "the packaged thresholds are read-only defaults; calibrate "
                         "into another file (--out FILE) and pass it to diagnose --thresholds")
    if path.is_dir():
        raise InputError(str(path), "--out names a directory; give the thresholds file")
    return outputs.check(path)


def entry_name(maneuver, duration):
    return maneuver if duration is None else f"{maneuver}@{duration:g}s"


def clean_stat(args) -> dict:
    """Excess of one clean record (a Dask task)."""
    maneuver, duration, seed, perturb, noise = args
    with tempfile.TemporaryDirectory() as tmp:
        rec = record(maneuver, tmp, "clean.csv", noise=noise, perturb=perturb, seed=seed,
                     duration_s=duration)
    d = driving.drive(rec)
    p = Problem.make(rec, d, perturb)
    out = run_job(Case(d, p, tuple(p.channels)).job(()))
    if "error" in out:
        return {"seed": seed, "error": out["error"]}
    r = p.residuals(out["y"])
    return {"seed": seed, "excess": p.excess(r), "gap": p.gap(r), "mode": d.mode}


def _nominal_case(maneuver, duration):
    with tempfile.TemporaryDirectory() as tmp:
        rec = record(maneuver, tmp, "nominal.csv", noise=0.0, perturb=0.0, seed=0,
                     duration_s=duration, bits=0)
    d = driving.drive(rec)
    p = Problem.make(rec, d, 0.02)
    return rec, d, p


def noise_free_excess(p, truth_y: dict, base_y: dict) -> float:
    """The excess of the baseline's outputs ``base_y`` against a noise-free truth ``truth_y``
    on the channels and masks of problem ``p`` (no noise floor, each channel's own span)."""
    chans = tuple(p.channels)
    q = Problem(p.t, p.channels, truth_y, p.masks, {c: 1e-12 for c in chans},
                {c: max(driving.span(truth_y[c][p.masks[c]]), 1e-12) for c in chans},
                p.scale_tol, p.bias_tol)
    return q.excess(q.residuals(base_y))


def detection_size(args) -> dict:
    """Size of one candidate whose noise-free excess over the nominal baseline is the
    threshold (a Dask task; bisection in log size)."""
    maneuver, duration, effect, location, threshold = args
    rec, d, p = _nominal_case(maneuver, duration)
    chans = tuple(p.channels)
    base = run_job(Case(d, p, chans).job(()))
    e = E.EFFECTS[effect]
    lo, hi = (math.log(b) for b in e.size_bounds)

    def excess(u):
        o = run_job(Case(d, p, chans).job(((effect, location, math.exp(u)),)))
        if "error" in o:
            return math.inf
        return noise_free_excess(p, {c: o["y"][c] for c in chans}, base["y"])

    u = math.log(e.reference_size)
    x = excess(u)
    evals = 1
    # excess ~ size^2 to first order: jump there, then bisect between bracketing sizes
    for _ in range(2):
        if x > 0 and math.isfinite(x):
            u = min(max(u + 0.5 * math.log(threshold / x), lo), hi)
            x = excess(u)
            evals += 1
    a, b = (lo, u) if x >= threshold else (u, hi)
    for _ in range(4):
        mid = 0.5 * (a + b)
        xm = excess(mid)
        evals += 1
        if xm >= threshold:
            b = mid
        else:
            a = mid
        if abs(b - a) < 0.05:
            break
    size = max(math.exp(b), e.detection_floor)
    return {"key": E.key_of(effect, location), "size": size,
            "floored": math.exp(b) < e.detection_floor,
            "parameters": E.at_size(baseline_scenario(d), effect, location, size).parameters(),
            "detectable": b < hi - 1e-6, "runs": evals + 1}


def decoy_visibility(args) -> dict:
    """Noise-free excess of one decoy over the nominal baseline of a maneuver, and whether it
    reaches the threshold (a Dask task). The decoy's record is written by ``synth`` as in the
    suite (its ``--set`` may hold what only synth applies, a sensor lag), without noise or
    nuisance."""
    maneuver, duration, name, threshold = args
    rec, d, p = _nominal_case(maneuver, duration)
    chans = tuple(p.channels)
    base = run_job(Case(d, p, chans).job(()))
    sets = DECOYS[name][1](load_scenario(d.scenario_name, overrides=list(d.overrides)))
    try:
        with tempfile.TemporaryDirectory() as tmp:
            drec = record(maneuver, tmp, "decoy.csv", noise=0.0, perturb=0.0, seed=0,
                          duration_s=duration, bits=0, sets=list(sets))
    except Exception as e:          # noqa: BLE001 - a decoy the maneuver cannot carry
        return {"name": name, "visible": False, "error": f"{type(e).__name__}: {e}"}
    if "error" in base:
        return {"name": name, "visible": False, "error": base["error"]}
    y = {c: np.interp(p.t, drec.t, drec.channels[c]) for c in chans}
    exc = float(noise_free_excess(p, y, base["y"]))
    return {"name": name, "sets": list(sets), "excess": exc, "threshold": float(threshold),
            "visible": bool(exc >= threshold)}


def nominal_isolability(args) -> dict:
    """The isolability table at the maneuver's nominal inputs, each signature at the size the
    diagnosis runs it at (``fitting.signature_size`` with this maneuver's detection sizes)."""
    maneuver, duration, threshold, detection = args
    rec, d, p = _nominal_case(maneuver, duration)
    case = Case(d, p, tuple(p.channels) + tuple(c for c in
                                                (f"{k}_{u}" for k, u in measured.CHANNELS.items())
                                                if c not in p.channels))
    base = run_job(case.job(()))
    sigs = {}
    for eff, loc in E.candidate_keys(baseline_scenario(d)):
        key = E.key_of(eff, loc)
        o = run_job(case.job(((eff, loc, signature_size(eff, key, [detection])),)))
        sigs[key] = [o["y"] if "error" not in o else None]
    tab = isolability.table([case], [base["y"]], sigs, threshold)
    out = {k: tab[k] for k in ("candidates", "detectable", "inseparable_pairs", "groups",
                               "separating_channels")}
    out["signatures_at"] = SIGNATURES_AT
    return out


def _isolability(runner, man, dur, thr, detection_thresholds, name) -> dict:
    sizes = decide.detectable_sizes(detection_thresholds)
    return runner.map(nominal_isolability, [(man, dur, thr, sizes)], f"{name}: isolability")[0]


def _decoys(runner, man, dur, thr, name) -> dict:
    _, d, _ = _nominal_case(man, dur)
    names = applicable(baseline_scenario(d))
    out = runner.map(decoy_visibility, [(man, dur, k, thr) for k in names], f"{name}: decoys")
    return {x["name"]: x for x in out}


def clean_quantile(values, q) -> float:
    """Quantile q of the clean excesses, the larger of two fits: a normal (a difference of two
    variance estimates, about normal where the nuisance dominates) and a zero-inflated gamma
    (the excess is clipped at zero and skewed: a sum of squared residuals; the gamma is fitted
    to the non-zero values, the zeros' share taken out of the tail probability). With a dozen
    records the normal fit alone put the 1 % quantile where 2 of 19 clean suite records of the
    pedal release lay above it."""
    from scipy.stats import gamma, norm
    v = np.asarray(values, float)
    if len(v) < 2:
        return float(3.0 * v.max()) if len(v) else 0.0
    out = float(v.mean() + norm.ppf(q) * v.std(ddof=1))
    pos = v[v > 0]
    if len(pos) >= 4 and np.ptp(pos) > 0:
        share = len(pos) / len(v)                 # P(excess > 0)
        tail = (1.0 - q) / share                  # P(excess > x | excess > 0)
        if tail < 1.0:
            a, _, scale = gamma.fit(pos, floc=0.0)
            out = max(out, float(gamma.ppf(1.0 - tail, a, loc=0.0, scale=scale)))
    return out


def calibrate(maneuvers=None, records=40, perturb=0.02, noise=0.002, false_alarm=0.01,
              path: Path = None, runner: Runner = None, redo=False, progress=True) -> dict:
    """Calibrate ``maneuvers`` into ``path`` (``thresholds_out``), resuming from it."""
    maneuvers = maneuvers or MANEUVERS
    path = thresholds_out(path)
    data = decide.load_calibration(path) if path.is_file() and not redo else {}
    if data and (data.get("nuisance") != perturb or data.get("noise") != noise):
        data = {}
    data.update({"nuisance": perturb, "noise": noise, "false_alarm_target": false_alarm,
                 "method": __doc__.split("For each maneuver (and record length):")[1].strip()})
    data.setdefault("maneuvers", {})
    own = runner is None
    runner = runner or Runner(progress=progress)
    try:
        for man, durations in maneuvers.items():
            for dur in durations:
                name = entry_name(man, dur)
                if name in data["maneuvers"] and not redo:
                    entry = data["maneuvers"][name]
                    if "decoys" not in entry:        # measured since: added to old entries
                        entry["decoys"] = _decoys(runner, man, dur, entry["excess_threshold"],
                                                  name)
                        _write(path, data)
                    if entry.get("isolability", {}).get("signatures_at") != SIGNATURES_AT:
                        entry["isolability"] = _isolability(runner, man, dur,
                                                            entry["excess_threshold"],
                                                            entry["detection_thresholds"], name)
                        _write(path, data)
                    continue
                stats = runner.map(clean_stat, [(man, dur, SEED0 + i, perturb, noise)
                                                for i in range(records)], f"{name}: clean")
                exc = [s["excess"] for s in stats if "excess" in s]
                thr = max(clean_quantile(exc, 1.0 - false_alarm), 1.25 * max(exc))
                _, d, _ = _nominal_case(man, dur)
                keys = E.candidate_keys(baseline_scenario(d))
                det = runner.map(detection_size, [(man, dur, e, loc, thr) for e, loc in keys],
                                 f"{name}: detection")
                det = {x["key"]: x for x in det}
                data["maneuvers"][name] = {
                    "maneuver": man, "duration_s": dur if dur is not None else float(d.duration_s),
                    **({"records_from": records_from(man)} if man in SOURCES else {}),
                    "records": len(exc), "excess_threshold": thr,
                    "clean_excess": {"median": float(np.median(exc)), "max": float(max(exc)),
                                     "values": exc},
                    "detection_thresholds": det,
                    "decoys": _decoys(runner, man, dur, thr, name),
                    "isolability": _isolability(runner, man, dur, thr, det, name)}
                _write(path, data)
                log.info("%s: threshold %.3g (clean median %.3g, max %.3g, %d records)", name,
                         thr, np.median(exc), max(exc), len(exc))
    finally:
        if own:
            runner.close()
    return data


def _write(path, data):
    path = Path(path)
    outputs.write_json(path.parent, path.name, data)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=40)
    ap.add_argument("--perturb", type=float, default=0.02)
    ap.add_argument("--noise", type=float, default=0.002)
    ap.add_argument("--false-alarm", type=float, default=0.01)
    ap.add_argument("--maneuver", action="append", default=None,
                    help="maneuver[@duration] to calibrate (default: all of MANEUVERS)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--redo", action="store_true")
    ap.add_argument("--out", default=None, help="the thresholds file to write (default: "
                    "diagnosis_thresholds.json in the user data directory)")
    a = ap.parse_args(argv)
    mans = None
    if a.maneuver:
        mans = {}
        for m in a.maneuver:
            name, _, dur = m.partition("@")
            mans.setdefault(name, []).append(float(dur.rstrip("s")) if dur else None)
    with Runner(a.scheduler, a.workers) as r:
        calibrate(mans, a.records, a.perturb, a.noise, a.false_alarm, a.out, r, a.redo)


if __name__ == "__main__":
    main()
