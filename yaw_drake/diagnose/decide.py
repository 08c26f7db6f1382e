"""Thresholds and the decision.

Thresholds are measured, not chosen: ``calibrate`` runs the diagnosis on clean records
(``synth`` with nothing hidden, at the nuisance level ``--perturb F_cal`` and the noise
``--noise``) of each maneuver and stores the excess gap (gap^2 - noise floor^2, in squared
fractions of span) that clean records stay below at the stated false-alarm rate. The package
ships one calibration, ``data/diagnosis_thresholds.json`` (``PACKAGED``): read-only defaults,
used unless a diagnosis is given another file explicitly (``diagnose --thresholds FILE``, the
file ``diagnosis-calibrate`` wrote). The nuisance a diagnosis assumes (``--nuisance F``, default the
calibration's) scales them by (F / F_cal)^2: nuisance residuals grow linearly with F.

Decision rules (``verdict``):

* a candidate is *supported* when its excess drop, in threshold units summed over the records,
  is at least 1 (it removes more than clean nuisance ever leaves) or it brings every record
  that stood above its threshold back inside it (it explains the detection: an effect whose
  excess is just above the threshold cannot drop it by a whole threshold), no record gets
  worse by a threshold, and its information criterion beats the model without it by
  ``STRONG_SUPPORT`` (Delta BIC_eff >= 10: "strong" in Kass & Raftery's bands);
* the best supported candidate is named, the next round looks for another on top (at most
  ``max_effects``), then one backward pass drops any named effect whose removal costs less
  than a threshold;
* ``named`` when what remains is within max(threshold, ``explained_fraction(1.5 F)`` x the
  baseline's excess) on every record (``NUISANCE_SLACK``: the level may be understated 1.5x), or
  below the record's noise floor with the gap cut by at least 70 % (``FLOOR_CUT``): a right effect
  fitted to a unit whose other parameters differ by +-F from nominal still misses part of its own
  signature, about (k F)^2 of its excess for a signature that moves k per cent per per cent of
  nuisance; ``MISFIT_K`` = 5 allows k up to 5 (measured on the suite's right diagnoses of large
  gaps: 0.002-0.006 of the baseline's excess left, k = 2-4 at F = 0.02; the out-of-library feel-
  damping decoys left 0.05-0.09, k = 11-15); ``unexplained`` when a residual above the threshold
  remains that the named effects do not explain (the supported effects are then reported as
  ``partial_effects``) or when nothing is supported but the baseline's excess is above threshold;
  ``none`` otherwise.
"""
from __future__ import annotations

import dataclasses as dc
import json
import math
from importlib import resources
from pathlib import Path

from ..errors import InputError

# the packaged calibration: read-only defaults (package data, pyproject.toml)
PACKAGED = Path(resources.files("yaw_drake") / "data" / "diagnosis_thresholds.json")
STRONG_SUPPORT = 10.0     # Delta BIC_eff
MISFIT_K = 5.0            # explained_fraction(F) = (MISFIT_K F)^2 (module doc)
NUISANCE_SLACK = 1.5     # the misfit a right effect may leave is allowed at 1.5x the assumed
                          # nuisance (``explained``): nobody knows their unit's tolerances
                          # exactly, and a level understated by 1.5x must not turn a right
                          # effect into "unexplained"; decoys leave (11-15 F)^2, right effects
                          # (2-4 F)^2, so (7.5 F)^2 still tells them apart
FLOOR_CUT = 0.7           # a residual below the noise floor is explained when the gap fell
                          # by this share (``explained``; the gap metric: sqrt of the excess)
# used when the calibration has no entry for a maneuver: the largest calibrated threshold
FALLBACK = "largest calibrated"
# maneuvers with no schedule of their own (``driving.GENERIC``) have entries of their own
# (``calibrate.SOURCES``: records of a named maneuver relabelled as the rig, so that the
# baseline is driven by the measured input as for a user's record; the packaged file holds
# them). Only a calibration that lacks them falls back to the closest calibrated maneuver:
# ``ground`` is the validated ground rig of the pedal-release tests, hence pedal_release's;
# ``flight`` the closed loop of a flight case under a pilot force, as kick_and_rest. These
# thresholds are too low for a measured-input baseline (the input sensor's calibration error
# reaches the model: a clean relabelled kick_and_rest measured 1.5-2.5 of them)
PROXY = {"ground": "pedal_release", "flight": "kick_and_rest"}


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


def load_calibration(path=None) -> dict:
    """The calibration in ``path`` (a file ``diagnosis-calibrate`` wrote), or the packaged
    defaults when None ({} if the package has none). A named file must exist and hold one."""
    if path is None:
        return json.loads(PACKAGED.read_text()) if PACKAGED.is_file() else {}
    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), "thresholds file not found")
    try:
        data = json.loads(path.read_text())
    except (ValueError, UnicodeDecodeError) as e:
        raise InputError(str(path), f"not a thresholds file: {e}") from None
    if not isinstance(data, dict) or not isinstance(data.get("maneuvers"), dict):
        raise InputError(str(path), "not a thresholds file: no 'maneuvers' mapping")
    return data


def _entry(maneuver: str, duration_s: float, cal: dict):
    """(name, entry) of the calibration's entry of ``maneuver`` (or of its ``PROXY``) nearest
    in length to ``duration_s``, or None."""
    same = {k: v for k, v in cal.get("maneuvers", {}).items()
            if v.get("maneuver", k) == maneuver}
    if not same and maneuver in PROXY:
        return _entry(PROXY[maneuver], duration_s, cal)
    if not same:
        return None
    dur = duration_s if duration_s is not None else 0.0
    name = min(same, key=lambda k: abs(math.log(max(same[k]["duration_s"], 1e-3) /
                                                max(dur, 1e-3))) if dur else 0.0)
    return name, same[name]


def thresholds(maneuver: str, duration_s: float = None, nuisance: float = None,
               calibration: dict = None) -> Thresholds:
    """The calibrated threshold of a maneuver's record of ``duration_s`` (the entry of the same
    maneuver with the nearest length), scaled to the assumed ``nuisance``."""
    cal = load_calibration() if calibration is None else calibration
    f_cal = float(cal.get("nuisance", 0.02))
    f = f_cal if nuisance is None else float(nuisance)
    entries = cal.get("maneuvers", {})
    found = _entry(maneuver, duration_s, cal)
    if found:
        name, e = found
        dur = duration_s if duration_s is not None else 0.0
        exc, records = float(e["excess_threshold"]), int(e.get("records", 0))
        src = f"calibrated ({name}, {e['duration_s']:g} s)"
        if e.get("maneuver", name.split("@")[0]) != maneuver:
            src += (f" for {maneuver}: the closest calibrated maneuver (decide.PROXY; this "
                    f"calibration has no {maneuver} entry)")
        elif e.get("records_from"):
            src += f" on records of {e['records_from']}"
        if dur and abs(e["duration_s"] - dur) > 0.1 * e["duration_s"]:
            src += f"; nearest calibrated length to this {dur:g} s record"
    elif entries:
        exc = max(float(v["excess_threshold"]) for v in entries.values())
        records, src = 0, f"{FALLBACK} (no calibration for {maneuver})"
    else:
        exc, records, src = 3.0e-5, 0, "uncalibrated default"
    return Thresholds(exc * (f / f_cal) ** 2, f, f_cal, float(cal.get("noise", 0.002)),
                      float(cal.get("false_alarm_target", 0.01)), records, src)


def detection_sizes(maneuver: str, duration_s: float = None, calibration: dict = None) -> dict:
    """Candidate key -> the size whose noise-free excess equals the threshold on this
    maneuver (the calibration's ``detection_thresholds``; {} where not calibrated)."""
    cal = load_calibration() if calibration is None else calibration
    found = _entry(maneuver, duration_s, cal)
    if not found:
        return {}
    return detectable_sizes(found[1].get("detection_thresholds", {}))


def detectable_sizes(detection_thresholds: dict) -> dict:
    """key -> size of the detectable entries of a calibration's ``detection_thresholds``."""
    return {k: float(v["size"]) for k, v in detection_thresholds.items()
            if v.get("detectable", True)}


def excess_units(excess: list, thr: list) -> list:
    return [e / t for e, t in zip(excess, thr)]


def explained_fraction(nuisance: float) -> float:
    """What may remain of the baseline's excess when the named effects are right (module doc)."""
    return min((MISFIT_K * float(nuisance)) ** 2, 1.0)


def supported(before: list, after: list, thr: list, delta_bic: float) -> tuple:
    """(supported?, drop in threshold units, worst increase in threshold units)."""
    drops = [(b - a) / t for b, a, t in zip(before, after, thr)]
    worst = -min(drops)
    above = [i for i, (b, t) in enumerate(zip(before, thr)) if b > t]
    inside = bool(above) and all(after[i] <= thr[i] for i in above)
    ok = (sum(drops) >= 1.0 or inside) and worst < 1.0 and delta_bic >= STRONG_SUPPORT
    return ok, float(sum(drops)), float(max(worst, 0.0))


def explained(final: list, base: list, thr: list, nuisance: float = 0.02,
              floor: list = None) -> bool:
    """Each record within max(threshold, explained_fraction x baseline's excess), or (``floor``:
    the noise floor squared per record) left below its noise floor with its gap cut by at
    least ``FLOOR_CUT``: a gap the traces' noise hides is nothing left to explain, whatever
    an understated nuisance makes of the thresholds."""
    frac = explained_fraction(NUISANCE_SLACK * nuisance)
    floor = floor or [0.0] * len(final)
    return all(f <= max(t, frac * b) or (f <= n2 and f <= (1.0 - FLOOR_CUT) ** 2 * b)
               for f, b, t, n2 in zip(final, base, thr, floor))


def confidence(delta_bics: dict) -> dict:
    """BIC weights (posterior model probabilities, equal priors) of candidates given their
    Delta BIC_eff over the current model (the current model itself has 0)."""
    vals = {k: v for k, v in delta_bics.items() if v is not None and math.isfinite(v)}
    vals["(none)"] = 0.0
    top = max(vals.values())
    w = {k: math.exp(0.5 * (v - top)) for k, v in vals.items()}
    s = sum(w.values())
    return {k: v / s for k, v in w.items()}
