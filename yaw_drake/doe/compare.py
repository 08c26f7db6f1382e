"""Two studies of the same design side by side: the closed-loop answer (thesis T:3294-3315).

``combined_open_loop`` (the thesis' two-step replay: nothing feeds back from the rudder to the
aircraft) and ``combined`` (rudder, aircraft and yaw damper in one loop) run the same 2^4
design. Run by run: the kick of each, their ratio, and where the kick responses give them, its
onset and rise; then the effects in each loop and how their ranking moves. Written to
``compare.json``, ``compare.md`` and the plots in the output directory.
"""
import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from ..errors import InputError
from ..jsonable import jsonable
from ..plots import doe as pd
from ..runtime import outputs
from . import analysis as an

# the other responses set side by side when both studies have them: the objective max |d(t)|
# mixes the offset the clearances leave after the pedal motion with the kick proper
TIMING = ("kick_amplitude_deg", "kick_2s_step_deg", "offset_deg", "kick_onset_s", "kick_rise_s",
          "rest_angle_change_deg", "peak_rudder_rate_degps", "peak_ay_cg_g", "feel_energy_J")


def _load(d: Path):
    s, r = d / "summary.json", d / "results.parquet"
    if not (s.is_file() and r.is_file()):
        raise InputError(str(d), "no finished study here (summary.json and results.parquet)")
    rows = sorted(pq.read_table(r).to_pylist(), key=lambda x: x["run_id"])
    return json.loads(s.read_text()), rows


def compare(dir_a, dir_b, out_dir, labels=None) -> dict:
    dir_a, dir_b, out = Path(dir_a), Path(dir_b), Path(out_dir)
    sa, ra = _load(dir_a)
    sb, rb = _load(dir_b)
    labels = labels or (dir_a.name, dir_b.name)
    col = sa.get("kick_column") or sa["objective"]
    if col != (sb.get("kick_column") or sb["objective"]):
        raise InputError(str(dir_b), f"compares {col!r} with {sb.get('kick_column')!r}")
    coded_cols = sorted(k for k in ra[0] if k.startswith("coded_"))
    if coded_cols != sorted(k for k in rb[0] if k.startswith("coded_")) or len(ra) != len(rb):
        raise InputError(str(dir_b), "not the same design as " + str(dir_a))
    for x, y in zip(ra, rb):
        if any(x[c] != y[c] for c in coded_cols):
            raise InputError(str(dir_b), f"run {x['run_id']}: other levels than in {dir_a}")
    names = [c[len("coded_"):] for c in coded_cols]

    def vals(rows, c):
        return np.array([r.get(c) if r["status"] == "done" and r.get(c) is not None else np.nan
                         for r in rows], dtype=float)

    ya, yb = vals(ra, col), vals(rb, col)
    coded = np.array([[r[c] for c in coded_cols] for r in ra], dtype=float)
    fa, fb = an.factorial_effects(coded, ya, names), an.factorial_effects(coded, yb, names)
    ranks_a = {t["term"]: t for t in an.ranked(fa["terms"])}
    ranks_b = {t["term"]: t for t in an.ranked(fb["terms"])}
    effects = [{"term": k, labels[0]: ranks_a[k]["effect"], f"{labels[0]}_rank": ranks_a[k]["rank"],
                labels[1]: ranks_b[k]["effect"], f"{labels[1]}_rank": ranks_b[k]["rank"],
                "se": max(ranks_a[k]["se"], ranks_b[k]["se"])} for k in ranks_a]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = yb / ya
    runs = []
    for i, (x, y) in enumerate(zip(ra, rb)):
        entry = {"run_id": x["run_id"], labels[0]: ya[i], labels[1]: yb[i], "ratio": ratio[i]}
        for c in TIMING:
            if c in x and c in y:
                entry[f"{c}:{labels[0]}"], entry[f"{c}:{labels[1]}"] = x.get(c), y.get(c)
        runs.append(entry)
    timing = {}
    for c in TIMING:
        a, b = vals(ra, c), vals(rb, c)
        if np.isfinite(a).any() and np.isfinite(b).any():
            timing[c] = {labels[0]: float(np.nanmean(a)), labels[1]: float(np.nanmean(b)),
                         "mean_change": float(np.nanmean(b - a))}
    thesis = sa.get("runs") and [r.get("thesis") for r in sa["runs"]]
    thesis = thesis if thesis and all(v is not None for v in thesis) else None
    ok = np.isfinite(ratio)
    res = {"labels": list(labels), "column": col, "runs": runs, "effects": effects,
           "amplitude": {labels[0]: {"mean": float(np.nanmean(ya)), "max": float(np.nanmax(ya)),
                                     "min": float(np.nanmin(ya))},
                         labels[1]: {"mean": float(np.nanmean(yb)), "max": float(np.nanmax(yb)),
                                     "min": float(np.nanmin(yb))},
                         "ratio_mean": float(np.mean(ratio[ok])) if ok.any() else None,
                         "ratio_range": [float(np.min(ratio[ok])), float(np.max(ratio[ok]))]
                         if ok.any() else None},
           "timing": timing,
           "ranking": {labels[0]: [t for t in ranks_a][:6], labels[1]: [t for t in ranks_b][:6]},
           "rank_correlation_of_runs": an.spearman(ya, yb)}
    unit = "deg" if col.endswith("_deg") else ""
    plots = [pd.runs_bars([r["run_id"] for r in ra], [(labels[0], list(ya)), (labels[1], list(yb))],
                          out / "loops.png", f"{col} ({unit})",
                          f"{labels[0]} vs {labels[1]}: {col} per run", thesis),
             pd.effects_side_by_side([e["term"] for e in effects], [e[labels[0]] for e in effects],
                                     [e[labels[1]] for e in effects], labels,
                                     out / "effects.png", f"effect ({unit})",
                                     f"effects on {col}: {labels[0]} vs {labels[1]}")]
    if "kick_amplitude_deg" in timing:
        plots.append(pd.runs_bars([r["run_id"] for r in ra],
                                  [(labels[0], list(vals(ra, "kick_amplitude_deg"))),
                                   (labels[1], list(vals(rb, "kick_amplitude_deg")))],
                                  out / "kick_amplitude.png", "kick amplitude (deg)",
                                  f"{labels[0]} vs {labels[1]}: the kick proper (change after "
                                  f"the pedal motion) per run"))
    res["plots"] = [str(p) for p in plots]
    outputs.write_text(out, "compare.json", json.dumps(jsonable(res), indent=1))
    outputs.write_text(out, "compare.md", markdown(res))
    return res


def markdown(res) -> str:
    a, b = res["labels"]
    col = res["column"]
    amp = res["amplitude"]
    lines = [f"# `{a}` vs `{b}`: {col}", "",
             f"Mean {amp[a]['mean']:.4g} vs {amp[b]['mean']:.4g} (ratio {b}/{a} per run: mean "
             f"{amp['ratio_mean']:.3g}, {amp['ratio_range'][0]:.3g} .. "
             f"{amp['ratio_range'][1]:.3g}); range {amp[a]['min']:.4g}-{amp[a]['max']:.4g} vs "
             f"{amp[b]['min']:.4g}-{amp[b]['max']:.4g}.", ""]
    if res.get("rank_correlation_of_runs") is not None:
        lines.append(f"Rank correlation of the runs between the two: "
                     f"{res['rank_correlation_of_runs']:.2f}.")
    for c, t in res["timing"].items():
        lines.append(f"- {c}: {t[a]:.4g} vs {t[b]:.4g} (mean change {t['mean_change']:+.4g})")
    lines += ["", f"| term | {a} | rank | {b} | rank |", "| --- | --- | --- | --- | --- |"]
    for e in res["effects"]:
        lines.append(f"| {e['term']} | {e[a]:+.4g} | {e[f'{a}_rank']} | {e[b]:+.4g} | "
                     f"{e[f'{b}_rank']} |")
    extra = [c for c in ("kick_amplitude_deg", "kick_onset_s", "kick_rise_s") if c in res["timing"]]
    lines += ["", "| run | " + a + " | " + b + " | ratio |" + "".join(f" {c} {a} | {c} {b} |"
                                                              for c in extra),
              "| --- | --- | --- | --- |" + " --- | --- |" * len(extra)]

    def f(v):
        return "-" if v is None or v != v else f"{v:.4g}"
    for r in res["runs"]:
        lines.append(f"| {r['run_id']} | {f(r[a])} | {f(r[b])} | {f(r['ratio'])} |" + "".join(
            f" {f(r.get(f'{c}:{a}'))} | {f(r.get(f'{c}:{b}'))} |" for c in extra))
    return "\n".join(lines) + "\n"
