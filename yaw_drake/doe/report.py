"""A study's report: ``summary.json`` (the docs/interfaces.md keys and everything behind them),
``report.md`` (tables an engineer reads: runs beside the thesis' table, effects ranked ours and
the thesis' way, sensitivity, tolerance band, failures) and the plots, in the study's
directory. The thesis' figures are targets read from the study file, set beside ours, never
copied into our columns.
"""
import json
import math

import numpy as np

from ..jsonable import jsonable
from ..plots import doe as pd
from ..runtime import outputs
from ..units import INCH, LBF_IN
from . import analysis as an
from .study import TWO_LEVEL
from .task import history_task

# the thesis' printed units -> SI (the study file says which it printed)
THESIS_UNITS = {"": 1.0, "deg": 1.0, "J": 1.0, "s": 1.0, "g": 1.0, "lbf_in": LBF_IN, "in": INCH}
KICK = "kick_objective_deg"


def _column(rows_by_id, plan, col):
    return np.array([_f(rows_by_id.get(r.run_id, {}).get(col))
                     if rows_by_id.get(r.run_id, {}).get("status") == "done" else np.nan
                     for r in plan.runs], dtype=float)


def _f(v):
    return float(v) if isinstance(v, (int, float)) and v is not None else np.nan


def _after_s(plan, column):
    for r in plan.responses:
        if column in r.columns:
            return r.params.get("after_s") or r.params.get("at_s")
    return None


def _unit_of(column):
    for suffix, unit in (("_deg", "deg"), ("_J", "J"), ("_s", "s"), ("_degps", "deg/s"),
                         ("_g", "g"), ("_m", "m")):
        if column.endswith(suffix):
            return unit
    return ""


def write_report(plan, store, rows, runner) -> dict:
    """The analysis, plots and summary of a study; ``runner`` (``runtime.parallel.Runner``)
    runs the worst run again for its energy history if the store lacks it."""
    study = plan.study
    out = store.dir
    by_id = {r["run_id"]: r for r in rows}
    names = [f.name for f in study.factors]
    obj = study.objective
    unit = _unit_of(obj)
    y = _column(by_id, plan, obj)
    kick_col = KICK if any(KICK in r.columns for r in plan.responses) else (
        obj if obj.endswith("_deg") else None)
    kick = _column(by_id, plan, kick_col) if kick_col else None
    ok = np.isfinite(y)
    s = {"objective": obj, "objective_unit": unit,
         "objective_max": float(np.nanmax(y)) if ok.any() else None,
         "objective_min": float(np.nanmin(y)) if ok.any() else None,
         "objective_mean": float(np.nanmean(y)) if ok.any() else None,
         "kick_column": kick_col,
         "kick_deg_max": float(np.nanmax(kick)) if kick is not None and np.isfinite(kick).any()
         else None,
         "kick_deg_min": float(np.nanmin(kick)) if kick is not None and np.isfinite(kick).any()
         else None,
         "failures": [{"run_id": r["run_id"], "status": r["status"], "message": r["message"]}
                      for r in rows if r["status"] != "done"]}
    plots = []
    th = study.thesis
    thesis_y = None
    if th.runs:
        scale = THESIS_UNITS.get(th.unit, 1.0)
        thesis_y = np.array(th.runs, dtype=float) * scale
        if len(thesis_y) != len(plan.runs):
            s["thesis_note"] = f"the thesis tabulates {len(thesis_y)} runs, the design has " \
                               f"{len(plan.runs)}: not compared run by run"
            thesis_y = None
    coded = plan.design.coded
    if study.design.type in TWO_LEVEL:
        s.update(_factorial(plan, y, kick, kick_col, coded, names, thesis_y, unit, out, plots))
        s["effects_by_response"] = _effects_by_response(plan, by_id, coded, names)
    else:
        s.update(_sampled(plan, y, coded, names, unit, out, plots))
    s["runs"] = _runs_table(plan, by_id, obj, kick_col, thesis_y)
    s["thesis"] = {"source": th.source, "findings": th.findings,
                   "printed_main_effects": {k: v * THESIS_UNITS.get(th.unit, 1.0)
                                            for k, v in th.main_effects.items()},
                   "printed_interactions": {k: v * THESIS_UNITS.get(th.unit, 1.0)
                                            for k, v in th.interactions.items()}}
    worst = _worst_history(plan, store, y, runner)
    if worst is not None:
        s["worst_run"] = {"run_id": worst["run_id"], obj: worst["value"],
                          "energy_peaks_J": {k: float(np.max(v))
                                             for k, v in worst["energy"].items()}}
        plots += pd.history(worst, out / "worst_run_history.png", out / "worst_run_energy.png",
                            f"{study.name}: worst run {worst['run_id']} ({obj} "
                            f"{worst['value']:.4g} {unit})", _after_s(plan, obj))
    s["plots"] = [str(p) for p in plots if p]
    outputs.write_text(out, "summary.json", json.dumps(jsonable(s), indent=1))
    outputs.write_text(out, "report.md", markdown(plan, s))
    return s


def _factorial(plan, y, kick, kick_col, coded, names, thesis_y, unit, out, plots) -> dict:
    study = plan.study
    res = {}
    fit = an.factorial_effects(coded, y, names)
    res["effects"] = fit
    kfit = fit if kick is None or kick_col == study.objective else an.factorial_effects(
        coded, kick, names)
    res["main_effects"] = {t["term"]: t["effect"] for t in kfit["terms"] if ":" not in t["term"]}
    res["objective_main_effects"] = {t["term"]: t["effect"] for t in fit["terms"]
                                     if ":" not in t["term"]}
    tfit = None
    if thesis_y is not None:
        tfit = an.factorial_effects(coded, thesis_y, names)
        res["thesis_effects"] = tfit
        res["ranking"] = an.compare_rankings(fit, tfit)
        res["spearman_runs_vs_thesis"] = an.spearman(y, thesis_y)
        res["mean_ratio_ours_over_thesis"] = (float(np.nanmean(y) / np.mean(thesis_y))
                                              if np.isfinite(y).any() else None)
    else:
        res["ranking"] = [{"term": t["term"], "effect": t["effect"], "se": t["se"],
                           "rank": t["rank"], "thesis_effect": None, "thesis_rank": None}
                          for t in an.ranked(fit["terms"])]
    ylabel = f"{study.objective} ({unit})" if unit else study.objective
    if np.isfinite(y).sum() >= 2:
        plots.append(pd.pareto(res["ranking"], out / "pareto.png",
                               f"{study.name}: effects on {study.objective}", unit,
                               fit["t_critical"]))
        labels = {f.name: _level_labels(f) for f in study.factors}
        plots.append(pd.main_effects(fit["level_means"], tfit["level_means"] if tfit else None,
                                     labels, out / "main_effects.png", ylabel))
        plots.append(pd.interactions(fit["cell_means"], out / "interactions.png", ylabel,
                                     tfit["cell_means"] if tfit else None))
    plots.append(pd.runs_bars([r.run_id for r in plan.runs], [("ours", list(y))],
                              out / "runs.png", ylabel, f"{study.name}: {study.objective} per run"
                              + (" beside the thesis" if thesis_y is not None else ""),
                              list(thesis_y) if thesis_y is not None else None))
    return res


def _effects_by_response(plan, by_id, coded, names) -> dict:
    """Every response column's effects (mains and two-factor interactions): a study has several
    responses, and the objective's effects alone can hide what moves (an offset and a kick of
    opposite sign, say)."""
    out = {}
    for col in [c for r in plan.responses for c in r.columns]:
        yc = _column(by_id, plan, col)
        if np.isfinite(yc).sum() >= 2:
            fit = an.factorial_effects(coded, yc, names)
            out[col] = {t["term"]: t["effect"] for t in fit["terms"]}
    return out


def _level_labels(f):
    def fmt(v):
        return f"{v:.3g}" if isinstance(v, (int, float)) else str(v)[:10]
    return tuple(fmt(v) for v in f.levels)


def _sampled(plan, y, coded, names, unit, out, plots) -> dict:
    study = plan.study
    res = {"distribution": an.distribution(y, study.threshold or None)}
    sens = an.sensitivity(study.design.type, coded, y, names, study.design.second_order)
    res["sensitivity"] = sens
    ranking_key = next((k for k in ("ST", "S1", "delta") if k in sens), None)
    if ranking_key:
        res["sensitivity_ranking"] = sorted(
            ({"factor": n, ranking_key: v} for n, v in zip(names, sens[ranking_key])),
            key=lambda r: -r[ranking_key])
    values = np.array([[r.values[n] for n in names] for r in plan.runs], dtype=float)
    inside = None
    if study.threshold:
        band = an.tolerance_band(values, y, names, [f.range for f in study.factors],
                                 study.threshold)
        inside = np.asarray(band.pop("inside"), dtype=bool)
        res["tolerance_band"] = band
    xlabel = f"{study.objective} ({unit})" if unit else study.objective
    finite = np.isfinite(y)
    if finite.any():
        plots.append(pd.distribution(y[finite], study.threshold, inside, out / "distribution.png",
                                     xlabel, f"{study.name}: {int(finite.sum())} configurations"))
    plots.append(pd.sensitivity(sens, out / "sensitivity.png", study.name))
    return res


def _runs_table(plan, by_id, obj, kick_col, thesis_y):
    table = []
    for i, r in enumerate(plan.runs):
        row = by_id.get(r.run_id, {})
        entry = {"run_id": r.run_id, "status": row.get("status", "missing"),
                 "values": r.values, obj: row.get(obj)}
        if kick_col and kick_col != obj:
            entry[kick_col] = row.get(kick_col)
        if thesis_y is not None:
            entry["thesis"] = float(thesis_y[i])
            v = row.get(obj)
            entry["difference"] = None if v is None else float(v - thesis_y[i])
        table.append(entry)
    return table


def _worst_history(plan, store, y, runner):
    """The worst run again, with its energy breakdown (cached in the store by its hash)."""
    if not np.isfinite(y).any():
        return None
    i = int(np.nanargmax(y))
    run = plan.runs[i]
    hist = store.load_history("worst_run", run.hash)
    if hist is None:
        ref = None
        if plan.reference is not None and not plan.reference.per_run:
            ref = store.load_reference(plan.reference.hash)
        task = {**plan.task(run), "hash": run.hash}
        hist = runner.submit(history_task, task, ref).result()
        store.save_history("worst_run", hist)
    hist["run_id"] = run.run_id
    hist["value"] = float(y[i])
    return hist


def _fmt(v, d=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.{d}g}"
    return str(v)


def markdown(plan, s) -> str:
    study = plan.study
    obj, unit = s["objective"], s["objective_unit"]
    lines = [f"# Study `{study.name}`", "", study.description.strip(), "",
             f"Scenario `{study.scenario}`" + (f" with {', '.join(f'`{x}`' for x in study.set)}"
                                              if study.set else "") + ".", ""]
    info = plan.design.info
    lines.append(f"Design: {info['type']}, {info['runs']} runs" +
                 (f", resolution {info['resolution_roman']}" if "resolution_roman" in info
                  else "") + ".")
    if info.get("defining_relation"):
        lines.append(f"Defining relation: {info['defining_relation'][0]}; letters "
                     + ", ".join(f"{k} = {v}" for k, v in info["letters"].items()) + ".")
    if info.get("aliases"):
        lines.append("Aliases: " + "; ".join(info["aliases"]) + ".")
    if "max_main_vs_2fi_correlation" in info:
        lines.append(f"Plackett-Burman: main effects partially aliased with two-factor "
                     f"interactions (largest |correlation| "
                     f"{info['max_main_vs_2fi_correlation']:.2f}).")
    lines += ["", "| factor | paths | levels / range |", "| --- | --- | --- |"]
    for f in study.factors:
        lv = f.levels if f.levels is not None else f"{f.range} ({f.scale})"
        lines.append(f"| {f.name}{' (' + f.thesis_name + ')' if f.thesis_name else ''} | "
                     f"{', '.join(f.paths)} | {lv} {f.unit} |")
    lines += ["", f"Objective `{obj}` ({unit}): max {_fmt(s['objective_max'])}, min "
              f"{_fmt(s['objective_min'])}, mean {_fmt(s['objective_mean'])}.", ""]
    th = s.get("thesis", {})
    if "ranking" in s:
        has_t = any(r.get("thesis_effect") is not None for r in s["ranking"])
        lines += [f"## Effects on `{obj}` ({unit}), ranked ours" + (" and the thesis' way" if has_t
                                                                    else ""), "",
                  f"Standard errors: {s['effects']['se_method']}."
                  + (f" Interactions aliased and left out: "
                     f"{', '.join(s['effects']['aliased_left_out'])}."
                     if s['effects']['aliased_left_out'] else ""), "",
                  "| term | effect | SE | rank | thesis effect | thesis rank |",
                  "| --- | --- | --- | --- | --- | --- |"]
        for r in s["ranking"]:
            lines.append(f"| {r['term']} | {_fmt(r['effect'])} | {_fmt(r['se'], 2)} | "
                         f"{r['rank']} | {_fmt(r.get('thesis_effect'))} | "
                         f"{_fmt(r.get('thesis_rank'))} |")
        if has_t:
            by_thesis = sorted(s["ranking"], key=lambda r: r["thesis_rank"] or 99)
            lines += ["", "The thesis' ranking: " + " > ".join(r["term"] for r in by_thesis[:6])
                      + "; ours: " + " > ".join(r["term"] for r in s["ranking"][:6]) + "."]
            if s.get("spearman_runs_vs_thesis") is not None:
                lines.append(f"Rank correlation of the runs, ours vs the thesis: "
                             f"{s['spearman_runs_vs_thesis']:.2f}; mean ours / thesis "
                             f"{_fmt(s['mean_ratio_ours_over_thesis'], 3)}.")
        if th.get("printed_main_effects"):
            lines.append("Printed in the thesis: " + ", ".join(
                f"{k} {v:+.4g}" for k, v in th["printed_main_effects"].items()) + ".")
        lines.append("")
    ebr = s.get("effects_by_response") or {}
    if len(ebr) > 1:
        cols = list(ebr)
        factors = [f.name for f in study.factors]
        lines += ["## Main effects on every response", "",
                  "| factor | " + " | ".join(cols) + " |", "| --- |" + " --- |" * len(cols)]
        for n in factors:
            lines.append(f"| {n} | " + " | ".join(_fmt(ebr[c].get(n), 3) for c in cols) + " |")
        lines.append("")
    if "sensitivity" in s:
        sens = s["sensitivity"]
        keys = [k for k in ("S1", "ST", "delta", "src") if k in sens]
        lines += [f"## Sensitivity of `{obj}`", "", sens.get("method", ""), "",
                  "| factor | " + " | ".join(keys) + " |", "| --- |" + " --- |" * len(keys)]
        for i, n in enumerate(sens["factors"]):
            lines.append(f"| {n} | " + " | ".join(_fmt(sens[k][i], 3) for k in keys) + " |")
        d = s["distribution"]
        lines += ["", f"Distribution over {d.get('n', 0)} configurations: "
                  f"mean {_fmt(d.get('mean'))}, "
                  f"5/50/95/99 % {_fmt(d.get('p05'))} / {_fmt(d.get('p50'))} / {_fmt(d.get('p95'))}"
                  f" / {_fmt(d.get('p99'))}, max {_fmt(d.get('max'))} {unit}."]
        band = s.get("tolerance_band")
        if band:
            lines += ["", f"Tolerance band keeping `{obj}` below {band['threshold']:g} {unit} "
                      f"({band['method']}): {band['share_above_overall']:.1%} of all sampled "
                      f"configurations exceed it; inside the band {band['share_above_inside']:.1%}"
                      f", and the band holds {band['coverage']:.1%} of them.", "",
                      "| factor | sampled | band |", "| --- | --- | --- |"]
            for n, b in band["tightened"].items():
                lines.append(f"| {n} | {b['sampled'][0]:.4g} .. {b['sampled'][1]:.4g} | "
                             f"{b['low']:.4g} .. {b['high']:.4g} |")
        lines.append("")
    lines += ["## Runs", ""]
    has_t = any("thesis" in r for r in s["runs"])
    names = [f.name for f in study.factors]
    lines += ["| run | " + " | ".join(names) + f" | {obj} |"
              + (" thesis | difference |" if has_t else "") + " status |",
              "| --- |" + " --- |" * (len(names) + 2 + 2 * has_t)]
    for r in s["runs"]:
        lines.append(f"| {r['run_id']} | " + " | ".join(_fmt(r["values"][n]) for n in names)
                     + f" | {_fmt(r[obj])} |"
                     + (f" {_fmt(r.get('thesis'))} | {_fmt(r.get('difference'))} |"
                        if has_t else "") + f" {r['status']} |")
    if th.get("findings"):
        lines += ["", f"## What the thesis says ({th.get('source', '')})", ""]
        lines += [f"- {x}" for x in th["findings"]]
    if s["failures"]:
        lines += ["", "## Runs not done", ""]
        lines += [f"- run {f['run_id']} ({f['status']}): {f['message']}" for f in s["failures"]]
    if s.get("worst_run"):
        w = s["worst_run"]
        lines += ["", f"Worst run: {w['run_id']} "
                      f"(`worst_run_history.png`, `worst_run_energy.png`)."]
    lines += ["", "Plots: " + ", ".join(f"`{p.split('/')[-1]}`" for p in s["plots"]), ""]
    return "\n".join(lines)
