"""Screening on the simplified plant (thesis App. E, ``plant: !TwoMassLinkage``), measured
against the full linkage: ``yaw-drake doe --study NAME --out OUT --screen``.

The study runs twice with the same design: on the full linkage into ``OUT/full`` and on the
two-mass plant with the scenario's own clearances (``model.build_simplified.LIKE_FOR_LIKE``) into
``OUT/simplified``; ``doe.compare`` sets them side by side in ``OUT/screening`` and
``screening_error`` adds what a screening model is judged by: the objective's per-run
difference (absolute and relative to the full model's), the rank correlation of the runs
(Spearman), and whether the same factors rank top. Both stores resume like any study, so the
full-model half doubles as the confirmation of the finalists.
"""
from pathlib import Path

import numpy as np

from ..jsonable import jsonable
from ..runtime import outputs
from ..model.build_simplified import LIKE_FOR_LIKE as SIMPLIFIED_SET
from .compare import compare
from .runner import run_study


def screening_error(res: dict, top: int = 2) -> dict:
    """From a ``doe.compare`` result of (full, simplified): per-run differences of the objective,
    their max and RMS, the runs' rank correlation and the ``top`` main effects of each."""
    full, simp = res["labels"]
    a = np.array([r[full] for r in res["runs"]], dtype=float)
    b = np.array([r[simp] for r in res["runs"]], dtype=float)
    d = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(a != 0, 100.0 * d / np.abs(a), np.nan)
    ok = np.isfinite(d)
    mains = [e for e in res["effects"] if ":" not in e["term"]]
    top_full = [e["term"] for e in sorted(mains, key=lambda e: e[f"{full}_rank"])][:top]
    top_simp = [e["term"] for e in sorted(mains, key=lambda e: e[f"{simp}_rank"])][:top]
    return {"column": res["column"],
            "runs": [{"run_id": r["run_id"], "full": float(x), "simplified": float(y),
                      "difference": float(z), "difference_pct": None if p != p else float(p)}
                     for r, x, y, z, p in zip(res["runs"], a, b, d, rel)],
            "max_abs_difference": float(np.max(np.abs(d[ok]))) if ok.any() else None,
            "rms_difference": float(np.sqrt(np.mean(d[ok] ** 2))) if ok.any() else None,
            "max_abs_difference_pct": float(np.nanmax(np.abs(rel))) if np.isfinite(rel).any()
            else None,
            "rank_correlation_of_runs": res["rank_correlation_of_runs"],
            "top_main_effects": {"full": top_full, "simplified": top_simp},
            "same_top_main_effects": top_full == top_simp,
            "same_top_main_effect": top_full[:1] == top_simp[:1]}


def screen(study, out_dir, overrides=(), **common) -> dict:
    """Run ``study`` on both plants into ``out_dir/full`` and ``out_dir/simplified`` (resumable)
    and compare them into ``out_dir/screening``: {"studies", "compare", "screening_error"}."""
    import json
    out = Path(out_dir)
    sf = run_study(study, out / "full", overrides=list(overrides), **common)
    ss = run_study(study, out / "simplified", overrides=list(overrides) + [SIMPLIFIED_SET],
                   **common)
    res = compare(out / "full", out / "simplified", out / "screening",
                  labels=("full", "simplified"))
    err = screening_error(res)
    outputs.write_text(out / "screening", "screening_error.json",
                       json.dumps(jsonable(err), indent=1))
    return {"studies": [sf, ss], "compare": res, "screening_error": err}
