"""The ``make run`` demonstration: one effect hidden in a pedal-release record, found, added,
the gap before and after, and the plots, in ``OUT/diagnosis_demo/``."""
from __future__ import annotations

import logging
from pathlib import Path

from .report import summary
from .synth import synth
from .workflow import Options, diagnose

log = logging.getLogger(__name__)

HIDDEN = "rod_end_backlash:clearance_m=6.0e-4,location=input"   # 0.024 in: about 5x its
# detection threshold on pedal_release (117 um, data/diagnosis_thresholds.json)


def run_demo(out, hidden: str = HIDDEN, seed: int = 11, progress: bool = True) -> dict:
    """Synth the record (nuisance 2 %, noise 0.2 % of span), diagnose it into
    ``out/diagnosis_demo``; the figures a reader wants, with the paths of the plots."""
    out = Path(out)
    rec, truth = synth("pedal_release", out / "diagnosis_demo_record.csv", hides=[hidden],
                       seed=seed)
    d = out / "diagnosis_demo"
    rep = diagnose([rec], out=d, options=Options(progress=progress))
    log.info("diagnosis demo: hidden %s\n%s", hidden, summary(rep))
    return {"record": str(rec), "hidden": truth.to_json()["hidden"], "verdict": rep["verdict"],
            "named": [{"name": e["name"], "parameters": e["parameters"],
                       "interval_95": e["interval_95"], "confidence": e["confidence"],
                       "probability": e.get("probability"),
                       "location_confidence": e.get("location_confidence"),
                       "location_set": e.get("location_set")}
                      for e in rep["missing_effects"]],
            "report_html": rep.get("outputs", {}).get("report_html"),
            "next_test": (rep.get("next_test") or {}).get("maneuver"),
            "gap_before": rep["gap_before"], "gap_after": rep["gap_after"],
            "report": str(d / "report.json"), "plots": rep.get("outputs", {}).get("plots", [])}
