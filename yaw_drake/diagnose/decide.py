"""Thresholds and the decision.

Thresholds are measured, not chosen: ``calibrate`` runs the diagnosis on clean records
(``synth`` with nothing hidden, at the nuisance level ``--perturb F_cal`` and the noise
``--noise``) of each maneuver and stores, in ``data/diagnosis_thresholds.json``, the excess
gap (gap^2 - noise floor^2, in squared fractions of span) that clean records stay below at
the stated false-alarm rate. The nuisance a diagnosis assumes (``--nuisance F``, default the
calibration's) scales them by (F / F_cal)^2: nuisance residuals grow linearly with F.

Decision rules (``verdict``):

* a candidate is *supported* when its excess drop, in threshold units summed over the records,
  is at least 1 (it removes more than clean nuisance ever leaves), no record gets worse by a
  threshold, and its information criterion beats the model without it by ``STRONG_SUPPORT``
  (Delta BIC_eff >= 10: "strong" in Kass & Raftery's bands);
* the best supported candidate is named, the next round looks for another on top (at most
  ``max_effects``), then one backward pass drops any named effect whose removal costs less
  than a threshold;
* ``named`` when what remains is within max(threshold, ``EXPLAINED`` x the baseline's excess)
  on every record; ``unexplained`` when a residual above the threshold remains that the named
  effects do not explain (the supported effects are then reported as ``partial_effects``) or
  when nothing is supported but the baseline's excess is above threshold; ``none`` otherwise.
"""
from __future__ import annotations

import dataclasses as dc
import json
import math
from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "data" / "diagnosis_thresholds.json"
STRONG_SUPPORT = 10.0     # Delta BIC_eff
EXPLAINED = 0.1           # what may remain of the baseline's excess when effects are named
# used when the calibration has no entry for a maneuver: the largest calibrated threshold
FALLBACK = "largest calibrated"


@dc.dataclass
class Thresholds:
    excess: float                 # squared fraction of span, at the assumed nuisance
    nuisance: float               # assumed nuisance F
    calibrated_at: float          # F_cal
    noise_at: float
    false_alarm_target: float
    records: int
    source: str

    def to_json(self):
        return dc.asdict(self)


def load_calibration(path: Path = DATA) -> dict:
    if not Path(path).is_file():
        return {}
    return json.loads(Path(path).read_text())


def thresholds(maneuver: str, duration_s: float = None, nuisance: float = None,
               calibration: dict = None) -> Thresholds:
    """The calibrated threshold of a maneuver's record of ``duration_s`` (the entry of the same
    maneuver with the nearest length), scaled to the assumed ``nuisance``."""
    cal = load_calibration() if calibration is None else calibration
    f_cal = float(cal.get("nuisance", 0.02))
    f = f_cal if nuisance is None else float(nuisance)
    entries = cal.get("maneuvers", {})
    same = {k: v for k, v in entries.items() if v.get("maneuver", k) == maneuver}
    if same:
        dur = duration_s if duration_s is not None else 0.0
        name = min(same, key=lambda k: abs(math.log(max(same[k]["duration_s"], 1e-3) /
                                                    max(dur, 1e-3))) if dur else 0.0)
        e = same[name]
        exc, records = float(e["excess_threshold"]), int(e.get("records", 0))
        src = f"calibrated ({name}, {e['duration_s']:g} s)"
        if dur and abs(e["duration_s"] - dur) > 0.1 * e["duration_s"]:
            src += f"; nearest calibrated length to this {dur:g} s record"
    elif entries:
        exc = max(float(v["excess_threshold"]) for v in entries.values())
        records, src = 0, f"{FALLBACK} (no calibration for {maneuver})"
    else:
        exc, records, src = 3.0e-5, 0, "uncalibrated default"
    return Thresholds(exc * (f / f_cal) ** 2, f, f_cal, float(cal.get("noise", 0.002)),
                      float(cal.get("false_alarm_target", 0.01)), records, src)


def excess_units(excess: list, thr: list) -> list:
    return [e / t for e, t in zip(excess, thr)]


def supported(before: list, after: list, thr: list, delta_bic: float) -> tuple:
    """(supported?, drop in threshold units, worst increase in threshold units)."""
    drops = [(b - a) / t for b, a, t in zip(before, after, thr)]
    worst = -min(drops)
    ok = sum(drops) >= 1.0 and worst < 1.0 and delta_bic >= STRONG_SUPPORT
    return ok, float(sum(drops)), float(max(worst, 0.0))


def explained(final: list, base: list, thr: list) -> bool:
    return all(f <= max(t, EXPLAINED * b) for f, b, t in zip(final, base, thr))


def confidence(delta_bics: dict) -> dict:
    """BIC weights (posterior model probabilities, equal priors) of candidates given their
    Delta BIC_eff over the current model (the current model itself has 0)."""
    vals = {k: v for k, v in delta_bics.items() if v is not None and math.isfinite(v)}
    vals["(none)"] = 0.0
    top = max(vals.values())
    w = {k: math.exp(0.5 * (v - top)) for k, v in vals.items()}
    s = sum(w.values())
    return {k: v / s for k, v in w.items()}
