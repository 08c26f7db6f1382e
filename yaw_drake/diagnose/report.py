"""The diagnosis report: ``report.json`` (the keys of docs/interfaces.md and more), the augmented
scenario, the plots and the human summary, made of a ``result.DiagnosisResult`` alone; the
output directory written whole or not at all (a temporary sibling directory renamed into
place)."""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..jsonable import jsonable
from ..model.config import scenario_from_yaml, scenario_text
from ..plots import diagnosis as plot
from ..runtime import outputs
from . import decide, effects as E, html_report, isolability, posterior
from . import next_test as NT
from .result import DiagnosisResult
from .fitting import baseline_scenario, calibrated_part, interval, overrides_for
from .residuals import full_residual, whiteness, window_gaps

GAP_METRIC = ("excess RMS residual: each compared channel's residual (after that sensor's scale "
              "and bias are fitted within their tolerance) as a fraction of the channel's measured "
              "span (1st-99th percentile range), mean-square over the samples and the channels, "
              "minus the same of the noise (second-difference estimate), square root; "
              "root-mean-square over the records. raw_gap_* include the noise; noise_floor is it")


def _rms_gap(gaps):
    return float(math.sqrt(np.mean(np.square(gaps))))


def _placed(d, m, ci=0):
    sc = baseline_scenario(d.drives[ci])
    return E.at_size(sc, m[0], m[1], m[2]), sc


def _named_entry(d, m, rnd_infos, nuisance_scale=1.0):
    key = E.key_of(m[0], m[1])
    placed, sc = _placed(d, m)
    e = E.EFFECTS[m[0]]
    base = e.base(sc, m[1])
    fit = d.named_fits.get(m[:2])
    n_final = sum(p.total_n_eff() for p in d.problems)
    iv = interval(fit["points"], m[2], n_final / max(fit.get("n_eff_fit", n_final), 1e-9),
                  e.size_bounds) if fit else {"low": None, "high": None, "flat": True}
    prim = e.primary()

    def param_at(size):
        return None if size is None else float(e.values_at(size, base)[prim])

    iv = _with_grid(fit, m[2], iv, e.size_bounds) if fit else iv
    iv = _with_nuisance(d, key, m[2], iv, e.size_bounds, nuisance_scale)
    lo, hi = param_at(iv.get("low")), param_at(iv.get("high"))
    if lo is not None and hi is not None and lo > hi:
        lo, hi = hi, lo
    entry = {"name": m[0], "parameters": placed.parameters(), "key": key,
             "size": m[2], "size_meaning": e.size_doc,
             "interval_95": {prim: [lo, hi], "size": [iv.get("low"), iv.get("high")],
                             "method": iv.get("method", ""),
                             "components": {k: iv.get(k) for k in (
                                 "sd_log", "sd_log_profile", "sd_log_grid", "sd_log_statistical",
                                 "sd_log_nuisance", "multiplier", "dof")}},
             "baseline_parameters": base}
    # the ambiguity set and the alternatives' BIC weights from the round that named it, the a
    # priori group sharing its score (probability and location_confidence: ``build``, from
    # the posterior)
    info = next((r for r in rnd_infos if key in r["candidates"] and r["best"] == key), None)
    group = isolability.group_of(d.isolability, key)
    if info is not None:
        dbic = {k: v["delta_bic"] for k, v in info["candidates"].items()}
        for g in group:
            dbic.setdefault(g, dbic[key])
        w = decide.confidence(dbic)
        best = dbic[key]
        amb = sorted({k for k, v in dbic.items() if v >= best - decide.STRONG_SUPPORT} | set(group))
        entry["delta_bic"] = best
        entry["ambiguity_set"] = amb
        alts = []
        for k in amb:
            if k == key or k not in info["results"]:
                continue
            r = info["results"][k]
            pl, _ = _placed(d, (r["effect"], r["location"], r["size"]))
            alts.append({"key": k, "parameters": pl.parameters(), "size": r["size"],
                         "delta_bic": info["candidates"][k]["delta_bic"],
                         "weight": w.get(k, 0.0)})
        entry["alternatives"] = sorted(alts, key=lambda a: -a["delta_bic"])
    else:
        entry["ambiguity_set"] = sorted(group)
    entry["identifiability"] = _identifiability(d, m, fit, iv, entry["ambiguity_set"])
    return entry


def _with_grid(fit, size, iv, bounds):
    """The statistical interval widened by the search's resolution: the estimate is the best
    *evaluated* size, so the optimum lies anywhere between it and its evaluated neighbours'
    midpoints; that uniform spread (sd = half the distance to the nearer neighbour over
    sqrt(3), in log size) is added in quadrature."""
    if iv.get("sd_log") is None:
        return iv
    ub = math.log(size)
    us = sorted(math.log(p[0]) for p in fit.get("points", []) if math.isfinite(p[1]))
    gaps = [abs(u - ub) for u in us if abs(u - ub) > 1e-9]
    if not gaps:
        return iv
    sd_grid = 0.5 * min(gaps) / math.sqrt(3.0)
    sd = math.sqrt(iv["sd_log"] ** 2 + sd_grid ** 2)
    lo_b, hi_b = (math.log(b) for b in bounds)
    out = dict(iv)
    out.update({"low": math.exp(max(ub - 1.96 * sd, lo_b)), "high": math.exp(min(ub + 1.96 * sd,
                                                                                hi_b)),
                "sd_log": sd, "sd_log_profile": iv["sd_log"], "sd_log_grid": sd_grid,
                "method": iv.get("method", "") + "; the search's resolution (half the distance "
                          "to the nearest evaluation, uniform) in quadrature"})
    return out


def _with_nuisance(d, key, size, iv, bounds, scale=1.0):
    """The statistical interval widened by the nuisance spread (quadrature in log size)."""
    u = d.uncertainty
    if not u or key not in u["keys"] or iv.get("sd_log") is None:
        return iv
    i = u["keys"].index(key)
    var_n = float(u["cov_log"][i, i]) * scale ** 2
    if not math.isfinite(var_n):
        return iv
    sd = math.sqrt(iv["sd_log"] ** 2 + var_n)       # sd_log: profile and search resolution
    # the nuisance variance is estimated from u['draws'] draws: Student's t at the
    # Welch-Satterthwaite degrees of freedom of the sum (the statistical part's are many)
    from scipy.stats import t as student_t
    dof = sd ** 4 / (var_n ** 2 / max(u["draws"], 1)) if var_n > 0 else math.inf
    mult = float(student_t.ppf(0.975, dof)) if math.isfinite(dof) else 1.96
    ub = math.log(size)
    lo_b, hi_b = (math.log(b) for b in bounds)
    out = dict(iv)
    out.update({"low": math.exp(max(ub - mult * sd, lo_b)),
                "high": math.exp(min(ub + mult * sd, hi_b)),
                "sd_log": sd, "sd_log_statistical": iv["sd_log"],
                "sd_log_nuisance": math.sqrt(var_n),
                "multiplier": mult, "dof": dof,
                "flat": bool(mult * sd > math.log(10.0)),
                "method": (f"95 % in log(size): statistical part from the profile of -2 log L_eff "
                           f"(parabola through the fit's evaluations: Hessian) and the search's "
                           f"resolution, nuisance part from "
                           f"{u['draws']} runs with the nuisances drawn at +-{u['nuisance']:g} "
                           f"(first-order shift of the estimate)"
                           + (f", times {scale:.2f} (the nuisance the record shows over the "
                              f"assumed)" if scale > 1.0 else "")
                           + f", in quadrature; Student's t "
                           f"{mult:.2f} at {dof:.1f} degrees of freedom")})
    return out


def _identifiability(d, m, fit, iv, amb):
    out = {"at_bound": bool(iv.get("at_bound")), "flat": bool(iv.get("flat")),
           "interval_method": iv.get("method", "")}
    if fit and fit.get("neighbour"):
        s_nb, outs_nb = fit["neighbour"]
        du = math.log(s_nb) - math.log(fit["size"])
        absorbed = {}
        for ci, (p, o_b, o_n) in enumerate(zip(d.problems, fit["outputs"], outs_nb)):
            if o_n is None or "error" in o_n:
                continue
            for c in p.channels:
                k = p.masks[c]
                s = (np.asarray(o_n["y"][c]) - np.asarray(o_b["y"][c]))[k] / du
                ss = float(s @ s)
                if ss <= 0:
                    continue
                rest = calibrated_part(s, np.asarray(o_b["y"][c])[k])
                absorbed[c] = 1.0 - float(rest @ rest) / ss
        out["sensor_calibration_correlation"] = {c: math.sqrt(max(v, 0.0))
                                                 for c, v in absorbed.items()}
        out["correlated_with_sensor_calibration"] = sorted(c for c, v in absorbed.items()
                                                           if v > 0.95 ** 2)
    u = d.uncertainty
    if u and len(u["keys"]) > 1:
        i = u["keys"].index(E.key_of(*m[:2]))
        corr = {k: float(u["corr"][i, j]) for j, k in enumerate(u["keys"]) if j != i}
        out["correlation_with_named"] = corr
        out["correlated_named"] = sorted(k for k, v in corr.items() if abs(v) > 0.95)
    others = [k for k in amb if k != E.key_of(*m[:2])]
    if others:
        sep = {}
        for k in others:
            a, b = sorted([k, E.key_of(*m[:2])])
            sep[k] = d.isolability["separating_channels"].get(f"{a} | {b}", [])
        out["separated_by_channels"] = sep
        out["separated_by_maneuvers"] = _maneuvers_separating(E.key_of(*m[:2]), others,
                                                              d.calibration)
    return out


def _maneuvers_separating(key, others, cal) -> dict:
    out = {}
    for k in others:
        ok = []
        for man, entry in cal.get("maneuvers", {}).items():
            pairs = entry.get("isolability", {}).get("inseparable_pairs", [])
            cands = entry.get("isolability", {}).get("candidates", [])
            if key in cands and k in cands and not any({key, k} == {a, b} for a, b, _ in pairs):
                ok.append(man)
        out[k] = ok
    return out


def build(d: DiagnosisResult, next_test: bool = True) -> dict:
    """report.json's dict (the keys of docs/interfaces.md and more) of the diagnosis ``d``;
    ``next_test``: the test that would tell an ambiguity set apart (``next_test.build``; its
    runs are on top of the diagnosis'), else null."""
    res0, res1 = d.residuals_before, d.residuals_after
    E1 = d.excess_after
    gaps0 = [p.gap(r) for p, r in zip(d.problems, res0)]
    gaps1 = [p.gap(r) for p, r in zip(d.problems, res1)]
    post = posterior.posterior(d)
    nuis = posterior.nuisance_check(d, post)
    # the draws were made at the assumed nuisance; where the record shows a larger one the
    # nuisance part of the intervals grows with it (at most twice: the posterior's range)
    k_nuis = min(max(nuis.get("estimate", d.nuisance) / d.nuisance, 1.0), 2.0)
    named = [_named_entry(d, m, d.rounds, k_nuis) for m in d.model]
    for n in named:         # probabilities with model discrepancy (``posterior``)
        n.update(posterior.location(post, n["key"], [x["key"] for x in named if x is not n]))
        n["confidence"] = n["probability"]       # deprecated: the same as probability
        n["ambiguity_set"] = sorted(set(n["ambiguity_set"]) | set(n["location_set"]))
        for a in n.get("alternatives") or []:
            a["probability"] = post["key"].get(a["key"], 0.0)
        fit = d.named_fits.get(tuple(E.split_key(n["key"])))
        n["interval_95"]["components"]["sd_log_discrepancy"] = \
            posterior.discrepancy_sd(fit, n["size"], post) if fit else None
    verdict = d.verdict
    files, windows = [], []
    for ci, (rec, drv, p) in enumerate(zip(d.records, d.drives, d.problems)):
        full0 = {c: full_residual(p, c, d.base_outputs[ci]["y"][c]) for c in p.channels}
        full1 = {c: full_residual(p, c, d.final_outputs[ci]["y"][c]) for c in p.channels}
        wg0 = window_gaps(p, d.windows[ci], full0)
        wg1 = window_gaps(p, d.windows[ci], full1)
        for w, a, b in zip(d.windows[ci], wg0, wg1):
            windows.append({"t0_s": w["t0_s"], "t1_s": w["t1_s"], "channel": w["channel"],
                            "file": rec.path, "regime": w["regime"], "features": w["features"],
                            "gap_before": a, "gap_after": b, "peak": w["peak"]})
        files.append({
            "file": rec.path, "maneuver": rec.metadata.get("maneuver"),
            "time_origin_s": rec.time_origin_s,      # the file's first time; t here from 0
            "conditions": {k: v for k, v in rec.metadata.items() if k != "source"},
            "input": {"channel": drv.input_channel, "mode": drv.mode, "note": drv.note,
                      "knots": drv.knots},
            "channels": p.channels, "samples": len(p.t),
            "gap_before": gaps0[ci], "gap_after": gaps1[ci], "noise_floor": p.noise_floor(),
            "raw_gap_before": p.raw_gap(res0[ci]), "raw_gap_after": p.raw_gap(res1[ci]),
            "excess_before": d.excess_before[ci], "excess_after": E1[ci],
            "excess_threshold": d.excess_threshold[ci],
            "channel_gap_before": p.channel_gaps(res0[ci]),
            "channel_gap_after": p.channel_gaps(res1[ci]),
            "effective_samples_after": dict(p.n_eff),
            "whiteness_after": {c: whiteness(res1[ci][c]) for c in p.channels},
            "thresholds": d.thresholds[ci].to_json()})
    cands = _candidates(d)
    for c in cands:
        c["probability"] = next((m["probability"] for m in post["models"]
                                 if m["keys"] == [c["key"]]), None) if c["round"] == 1 else \
            next((m["probability"] for m in post["models"] if c["key"] in m["keys"]
                  and len(m["keys"]) == 2), None)
    rep = {
        "verdict": verdict,
        "missing_effects": named if verdict == "named" else [],
        "partial_effects": named if verdict == "unexplained" else [],
        "gap_before": _rms_gap(gaps0), "gap_after": _rms_gap(gaps1), "gap_metric": GAP_METRIC,
        "gap_reduction": (1.0 - _rms_gap(gaps1) / _rms_gap(gaps0)) if _rms_gap(gaps0) > 0 else 0.0,
        "noise_floor": _rms_gap([p.noise_floor() for p in d.problems]),
        "raw_gap_before": _rms_gap([p.raw_gap(r) for p, r in zip(d.problems, res0)]),
        "raw_gap_after": _rms_gap([p.raw_gap(r) for p, r in zip(d.problems, res1)]),
        "windows": windows,
        "candidates": cands,
        "posterior": post,
        "nuisance": {"assumed": d.nuisance,
                     "source": "stated" if d.nuisance_stated else "calibration",
                     "interval_scale": k_nuis, **nuis},
        "ambiguity_sets": [n["ambiguity_set"] for n in named if len(n["ambiguity_set"]) > 1],
        "isolability": {k: d.isolability[k] for k in ("magnitude_over_threshold", "candidates",
                                              "detectable", "inseparable_pairs", "groups",
                                              "separating_channels")},
        "thresholds": {"excess": d.excess_threshold,
                       "strong_support_delta_bic": decide.STRONG_SUPPORT,
                       "explained_fraction_left": decide.explained_fraction(
                           decide.NUISANCE_SLACK * d.nuisance),
                       "calibration": d.thresholds[0].to_json(),
                       "calibration_file": d.calibration_file or "packaged defaults",
                       "rules": decide.__doc__.split("Decision rules")[1].strip()},
        "unexplained_where": ([w for w in windows
                               if w["gap_after"] > math.sqrt(d.excess_threshold[0])]
                              if verdict == "unexplained" else []),
        "files": files,
        "rounds": [{"screened": r["screened"], "fitted": r["candidates"], "best": r["best"]}
                   for r in d.rounds],
        "cost": {"model_runs": d.model_runs, "derivative_evals": d.derivative_evals,
                 "wall_s": d.wall_s, "budget": d.budget,
                 "note": "derivative evaluations of runs made now (memoized runs count 0); "
                         "budget: simulations of each record allowed (next test aside), "
                         "spent, and the searches it cut short or left out"},
    }
    rep["next_test"] = NT.build(d, rep) if next_test else None
    return jsonable(rep)


def _candidates(d) -> list:
    rows, seen = [], set()
    for rnd, r in enumerate(d.rounds):
        for k, v in sorted(r["candidates"].items(), key=lambda kv: -kv[1]["delta_bic"]):
            if (k, rnd) in seen:
                continue
            seen.add((k, rnd))
            res = r["results"][k]
            gaps = [p.gap(x) for p, x in zip(d.problems, d.residuals_of(res["outputs"]))]
            eff, loc = E.split_key(k)
            rows.append({"name": eff, "location": loc, "key": k, "round": rnd + 1,
                         "fitted": True, "score": v["delta_bic"], "gap_after": _rms_gap(gaps),
                         "size": v["size"], "supported": v["supported"],
                         "excess_drop_thresholds": v["excess_drop_thresholds"]})
        for k, v in r["screened"].items():
            if k in r["candidates"]:
                continue
            eff, loc = E.split_key(k)
            rows.append({"name": eff, "location": loc, "key": k, "round": rnd + 1,
                         "fitted": False, "score": None, "gap_after": None,
                         "explained_predicted": v["explained_predicted"]})
    return rows


# ---------------------------------------------------------------------------
def summary(rep) -> str:
    lines = [f"verdict: {rep['verdict']}  (gap {rep['gap_before']:.4f} -> {rep['gap_after']:.4f}, "
             f"noise floor {rep['noise_floor']:.4f})"]
    for e in rep["missing_effects"] + rep["partial_effects"]:
        prim = [k for k in e["interval_95"] if k not in ("size", "method")][0]
        lo, hi = e["interval_95"][prim]
        iv = f" [{lo:.3g}, {hi:.3g}]" if lo is not None and hi is not None else ""
        conf = (f", probability {_p(e['probability'])}, at this location "
                f"{_p(e['location_confidence'])}" if e.get("probability") is not None else "")
        others = [k for k in e.get("location_set") or e["ambiguity_set"] if k != e["key"]]
        amb = (f"; {'location not claimed: ' if not e.get('location_claimed', True) else ''}"
               f"cannot be told from {', '.join(others)}" if others else "")
        lines.append(f"  {e['key']}: {prim} = {e['parameters'][prim]:.4g}{iv} (95 %){conf}{amb}")
    if rep["verdict"] == "unexplained":
        where = rep["unexplained_where"][:3]
        lines.append("  a residual remains that no candidate explains" +
                     (": " + "; ".join(f"{w['channel']} {w['t0_s']:.2f}-{w['t1_s']:.2f} s "
                                       f"({', '.join(w['regime'])})" for w in where)
                      if where else ""))
    if rep["verdict"] == "none":
        lines.append("  the gap is within noise and nuisance: nothing named")
    nt = rep.get("next_test")
    if nt and nt.get("maneuver"):
        lines.append(f"  next test: {nt['maneuver']} ({nt.get('why') or nt.get('reason', '')})")
    return "\n".join(lines)


def _p(p) -> str:
    """A probability as the data support it: never 1.00 or 0.00."""
    return ">0.99" if p > 0.99 else "<0.01" if p < 0.01 else f"{p:.2f}"


def file_names(files) -> list:
    """The names ``write`` gives its files in ``out``, for the records ``files``."""
    stems = [Path(f).stem for f in files]
    return (["report.json", html_report.NAME, "augmented_scenario.yaml", "candidates.png",
             NT.SCENARIO_NAME, NT.PLOT_NAME]
            + [f"augmented_{s}.yaml" for s in stems[1:]]
            + [f"{kind}_{s}.png" for s in stems for kind in ("traces", "residuals")])


def check_out(out, files):
    """Exit 2 before any work when a file ``write`` would replace in ``out`` is not ours (a
    user's, or ours changed since): ``runtime.outputs``."""
    for name in file_names(files):
        outputs.check(Path(out) / name)


def write(d: DiagnosisResult, out) -> Path:
    """Write the plots, the augmented scenario(s), the one-page ``report.html`` and, last, the
    report (``d.report``, which gains ``outputs``) into ``out``: each file atomic, none over a
    file diagnose did not write, nothing else in ``out`` touched (the record itself may sit
    there): ``runtime.outputs``. Each augmented scenario opens with a comment saying what was
    added and how its keys map to the reported parameters (``html_report.scenario_comment``)."""
    rep = d.report
    out = Path(out)
    check_out(out, [r.path for r in d.records])
    plots = _plots(d, rep, out)
    added = ", ".join(e["key"] for e in rep["missing_effects"] + rep["partial_effects"])
    where = "missing_effects" if rep["missing_effects"] else "partial_effects"
    entries = rep["missing_effects"] + rep["partial_effects"]
    for ci, drv in enumerate(d.drives):
        text = scenario_text(drv.scenario_name, overrides_for(drv, d.model, d.drives[0]),
                             f"augmented by yaw-drake diagnose of {d.records[ci].path}: "
                             f"{added or 'nothing added'} (verdict {rep['verdict']})")
        name = "augmented_scenario.yaml" if ci == 0 else \
            f"augmented_{Path(d.records[ci].path).stem}.yaml"
        per = [(f"{where}[{i}]", e, overrides_for(drv, (m,), d.drives[0])[len(drv.overrides):])
               for i, (e, m) in enumerate(zip(entries, d.model))]
        sc = scenario_from_yaml(text, str(out / name))
        outputs.write_text(out, name, html_report.scenario_comment(rep, sc, drv, per,
                                                                   d.records[ci].path) + text)
    rep["outputs"] = {"report": str(out / "report.json"),
                      "report_html": str(out / html_report.NAME),
                      "augmented_scenario": str(out / "augmented_scenario.yaml"),
                      "plots": [str(out / Path(p).name) for p in plots]}
    rep["outputs"]["next_test"] = [str(p) for p in NT.write(d, rep, out)]
    html_report.write(rep, out)
    outputs.write_text(out, "report.json", json.dumps(jsonable(rep), indent=2))
    return out


def _plots(d: DiagnosisResult, rep, out: Path) -> list:
    files = []
    base, final = d.base_outputs, d.final_outputs
    for ci, (rec, p) in enumerate(zip(d.records, d.problems)):
        stem = Path(rec.path).stem
        ch, rs = {}, {}
        for c in p.channels:
            a0, b0, _ = p.calibrate(c, base[ci]["y"][c])
            a1, b1, _ = p.calibrate(c, final[ci]["y"][c])
            y0 = (1 + a0) * np.asarray(base[ci]["y"][c]) + b0
            aug = (1 + a1) * np.asarray(final[ci]["y"][c]) + b1 if d.model else None
            ch[c] = (p.y[c], y0, aug, p.masks[c])
            rs[c] = (full_residual(p, c, base[ci]["y"][c]),
                     full_residual(p, c, final[ci]["y"][c]) if d.model else None, p.spans[c])
        title = (f"{Path(rec.path).name}: {rep['verdict']}; gap "
                 f"{html_report.pct(rep['files'][ci]['gap_before'])} -> "
                 f"{html_report.pct(rep['files'][ci]['gap_after'])} of span")
        files.append(plot.traces(p.t, ch, d.windows[ci], out / f"traces_{stem}.png", title))
        files.append(plot.residuals(p.t, rs, d.windows[ci], out / f"residuals_{stem}.png", title))
    rows = []
    named = {e["key"] for e in rep["missing_effects"] + rep["partial_effects"]}
    g0 = rep["gap_before"]
    for c in rep["candidates"]:
        if c["round"] != 1 and not c["fitted"]:
            continue
        expl = c.get("explained_predicted")
        if expl is None:
            r = d.rounds[c["round"] - 1]["screened"].get(c["key"], {})
            expl = r.get("explained_predicted", 0.0)
        # shares of the gap (RMS): removed by the fit, or predicted by the screening (a share
        # of the excess, the gap squared)
        removed = 1.0 - c["gap_after"] / g0 if c.get("gap_after") is not None and g0 > 0 \
            else None
        predicted = 1.0 - math.sqrt(max(0.0, 1.0 - expl)) if expl is not None else None
        rows.append((f"{c['key']} (round {c['round']})", c.get("probability"), removed,
                     predicted, c["key"] in named and c.get("supported", False)))
    rows.sort(key=lambda r: (r[1] is None, -(r[1] or 0.0), r[2] is None, -(r[2] or 0.0),
                             -(r[3] or 0.0)))
    if rows:
        files.append(plot.candidates(rows, out / "candidates.png",
                                     f"candidates: {rep['verdict']}"))
    return files


def print_summary(rep, stream=None):
    """The summary to ``stream`` (default: sys.stderr as it is now, not as it was when this
    module was imported: a test's captured stream is closed after it)."""
    print(summary(rep), file=stream or sys.stderr, flush=True)
