"""What a study's results say.

* Two-level designs: main effects and two-factor interactions with their standard errors from
  an OLS fit (statsmodels) on the coded factors (-1/+1; an effect is twice its coefficient,
  the change from low to high). Interactions that the design aliases with a term already in
  the model are left out and named. A saturated fit (no residual degrees of freedom) takes
  Lenth's pseudo standard error of the effects instead (Lenth 1989, the standard for
  unreplicated factorials), with its t quantile on m/3 degrees of freedom.
* Sampled designs: global sensitivity indices (SALib): Sobol first-order and total indices
  for a Saltelli sample; for a Latin hypercube or Sobol sequence, which carry no Saltelli
  structure, RBD-FAST first-order indices and Borgonovo's moment-independent delta (both valid
  for any sample), beside standardized regression coefficients (statsmodels OLS).
* The objective's distribution, and the tolerance band that keeps it below a threshold: a
  box in the factors' ranges found by PRIM peeling (Friedman and Fisher 1999, the scenario-
  discovery method): repeatedly cut off the ``alpha`` share of the remaining samples at one
  end of one factor, the cut that lowers the share above the threshold most, until no sample
  inside is above it (or too few are left). The box's limits are tolerances a production line
  could hold; its coverage is the share of the sampled aircraft that meet them.
"""
import itertools
import math
import warnings

import numpy as np


def _lenth_pse(effects):
    e = np.abs(np.asarray(effects, dtype=float))
    if not len(e):
        return float("nan")
    s0 = 1.5 * np.median(e)
    small = e[e < 2.5 * s0]
    return float(1.5 * np.median(small)) if len(small) else float(s0)


def factorial_effects(coded: np.ndarray, y: np.ndarray, names, interactions=True) -> dict:
    """Effects of a two-level design. ``coded``: runs x factors (-1/+1), ``y``: the response
    (NaN rows dropped). Returns terms (name, effect, se, t, p), the fit's degrees of freedom,
    the SE method, aliased interactions left out, and low/high means per factor."""
    import statsmodels.api as sm
    from scipy import stats
    coded = np.asarray(coded, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    coded, y = coded[ok], y[ok]
    k = len(names)
    if len(y) < 2:
        return {"mean": float(y[0]) if len(y) else None, "terms": [], "df_resid": 0,
                "se_method": f"{len(y)} run(s) done: no effects", "t_critical": float("nan"),
                "aliased_left_out": [], "not_estimable": list(names), "level_means": {},
                "cell_means": {}, "runs_used": int(len(y))}
    cols, terms = [np.ones(len(y))], ["mean"]
    aliased, missing = [], []

    def estimable(col):
        trial = np.column_stack(cols + [col])
        return trial.shape[1] <= len(y) and np.linalg.matrix_rank(trial) == trial.shape[1]

    for j in range(k):
        if estimable(coded[:, j]):
            cols.append(coded[:, j])
            terms.append(names[j])
        else:                     # e.g. every run at one of its levels failed
            missing.append(names[j])
    if interactions:
        for a, b in itertools.combinations(range(k), 2):
            if names[a] in missing or names[b] in missing:
                continue
            col = coded[:, a] * coded[:, b]
            if estimable(col):
                cols.append(col)
                terms.append(f"{names[a]}:{names[b]}")
            else:
                aliased.append(f"{names[a]}:{names[b]}")
    X = np.column_stack(cols)
    fit = sm.OLS(y, X).fit()
    effects = 2.0 * fit.params[1:]
    df = int(fit.df_resid)
    if df > 0:
        se = 2.0 * fit.bse[1:]
        tq = stats.t.ppf(0.975, df)
        method = f"OLS residual, {df} degrees of freedom (higher-order terms pooled)"
        pvals = fit.pvalues[1:]
    else:
        pse = _lenth_pse(effects)
        se = np.full(len(effects), pse)
        d = max(len(effects) / 3.0, 1.0)
        tq = stats.t.ppf(0.975, d)
        method = f"Lenth's pseudo standard error (saturated fit), t on {d:.1f} df"
        with np.errstate(divide="ignore", invalid="ignore"):
            pvals = 2 * stats.t.sf(np.abs(effects / se), d)
    out = []
    for name, e, s, p in zip(terms[1:], effects, se, pvals):
        t = e / s if s and np.isfinite(s) and s > 0 else float("nan")
        out.append({"term": name, "effect": float(e), "se": float(s), "t": float(t),
                    "p": float(p), "significant": bool(abs(t) > tq) if t == t else False})
    means = {}
    for j, n in enumerate(names):
        means[n] = {"low": float(np.mean(y[coded[:, j] < 0])) if np.any(coded[:, j] < 0) else None,
                    "high": float(np.mean(y[coded[:, j] > 0])) if np.any(coded[:, j] > 0) else None}
    cells = {}
    for a, b in itertools.combinations(range(k), 2):
        cells[f"{names[a]}:{names[b]}"] = {
            f"{sa}{sb}": (float(np.mean(y[(np.sign(coded[:, a]) == sa)
                                          & (np.sign(coded[:, b]) == sb)]))
                          if np.any((np.sign(coded[:, a]) == sa) & (np.sign(coded[:, b]) == sb))
                          else None)
            for sa in (-1, 1) for sb in (-1, 1)}
    return {"mean": float(fit.params[0]), "terms": out, "df_resid": df, "se_method": method,
            "t_critical": float(tq), "aliased_left_out": aliased, "not_estimable": missing,
            "level_means": means, "cell_means": cells, "runs_used": int(len(y))}


def ranked(terms, key="effect"):
    """Terms sorted by |effect|, largest first, with their rank."""
    s = sorted(terms, key=lambda t: -abs(t[key]) if t[key] == t[key] else 0)
    return [{**t, "rank": i + 1} for i, t in enumerate(s)]


def compare_rankings(ours: dict, thesis: dict) -> list:
    """One row per term: our effect and rank beside the thesis' (from its tabulated runs)."""
    r_ours = {t["term"]: t for t in ranked(ours["terms"])}
    r_th = {t["term"]: t for t in ranked(thesis["terms"])}
    rows = []
    for term in r_ours:
        o, t = r_ours[term], r_th.get(term)
        rows.append({"term": term, "effect": o["effect"], "se": o["se"], "rank": o["rank"],
                     "thesis_effect": t["effect"] if t else None,
                     "thesis_rank": t["rank"] if t else None,
                     "same_sign": (bool(np.sign(o["effect"]) == np.sign(t["effect"]))
                                   if t else None)})
    return rows


def spearman(a, b):
    from scipy import stats
    a, b = np.asarray(a, float), np.asarray(b, float)
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3:
        return None
    return float(stats.spearmanr(a[ok], b[ok]).statistic)


# --- sampled designs ----------------------------------------------------------------------
def sensitivity(kind: str, unit: np.ndarray, y: np.ndarray, names, second_order=False) -> dict:
    """Global sensitivity indices of y over the unit-cube sample ``unit`` (the design's own
    coordinates, in which every factor was sampled uniformly)."""
    from SALib.analyze import delta, rbd_fast, sobol
    import statsmodels.api as sm
    problem = {"num_vars": len(names), "names": list(names), "bounds": [[0.0, 1.0]] * len(names)}
    y = np.asarray(y, dtype=float)
    out = {"factors": list(names)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if kind == "saltelli":
            if not np.all(np.isfinite(y)):
                out["note"] = (f"Sobol indices need every run of the Saltelli sample; "
                               f"{int((~np.isfinite(y)).sum())} missing")
                return out
            s = sobol.analyze(problem, y, calc_second_order=second_order, seed=0)
            out["method"] = "Sobol (Saltelli sample, SALib.analyze.sobol)"
            out["S1"], out["S1_conf"] = list(map(float, s["S1"])), list(map(float, s["S1_conf"]))
            out["ST"], out["ST_conf"] = list(map(float, s["ST"])), list(map(float, s["ST_conf"]))
            return out
        ok = np.isfinite(y)
        X, yy = unit[ok], y[ok]
        out["method"] = "RBD-FAST first order and Borgonovo delta (SALib), any sample"
        try:
            r = rbd_fast.analyze(problem, X, yy, seed=0)
            out["S1"] = list(map(float, r["S1"]))
            out["S1_conf"] = list(map(float, r["S1_conf"]))
        except Exception as e:     # noqa: BLE001 - too few samples for its harmonics
            out["S1_note"] = f"RBD-FAST: {e}"
        try:
            d = delta.analyze(problem, X, yy, num_resamples=50, seed=0)
            key = "delta_balanced" if "delta_balanced" in d else "delta"   # SALib >= 1.5 names
            out["delta"] = list(map(float, d[key]))
            out["delta_conf"] = list(map(float, d[f"{key}_conf"]))
        except Exception as e:     # noqa: BLE001
            out["delta_note"] = f"delta: {e}"
    sx = (X - X.mean(0)) / X.std(0)
    sy = (yy - yy.mean()) / yy.std() if yy.std() > 0 else yy * 0
    fit = sm.OLS(sy, sm.add_constant(sx)).fit()
    out["src"] = list(map(float, fit.params[1:]))
    out["src_r2"] = float(fit.rsquared)
    return out


def distribution(y, threshold=None) -> dict:
    y = np.asarray(y, dtype=float)
    y = y[np.isfinite(y)]
    if not len(y):
        return {"n": 0}
    q = np.percentile(y, [5, 50, 95, 99])
    out = {"n": int(len(y)), "mean": float(y.mean()), "std": float(y.std(ddof=1)) if len(y) > 1
           else 0.0, "min": float(y.min()), "p05": float(q[0]), "p50": float(q[1]),
           "p95": float(q[2]), "p99": float(q[3]), "max": float(y.max())}
    if threshold:
        out["threshold"] = float(threshold)
        out["share_above_threshold"] = float(np.mean(y > threshold))
    return out


def tolerance_band(values: np.ndarray, y: np.ndarray, names, ranges, threshold: float,
                   alpha=0.05, min_support=0.05) -> dict:
    """PRIM peeling of the factor box down to where the objective stays below ``threshold``.
    ``values``: runs x factors (SI), ``ranges``: the sampled [low, high] per factor."""
    v = np.asarray(values, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    v, y = v[ok], y[ok]
    n0 = len(y)
    inside = np.ones(n0, dtype=bool)
    box = [list(map(float, r)) for r in ranges]
    steps = []
    while inside.sum() > max(min_support * n0, 1) and np.mean(y[inside] > threshold) > 0:
        best = None
        for j in range(v.shape[1]):
            x = v[inside, j]
            for side in ("low", "high"):
                cut = np.quantile(x, alpha if side == "low" else 1 - alpha)
                keep = inside & ((v[:, j] >= cut) if side == "low" else (v[:, j] <= cut))
                if keep.sum() in (0, inside.sum()):
                    continue
                share = np.mean(y[keep] > threshold)
                if (best is None or share < best[0]
                        or (share == best[0] and keep.sum() > best[3].sum())):
                    best = (share, j, side, keep, cut)
        if best is None:
            break
        share, j, side, keep, cut = best
        inside = keep
        box[j][0 if side == "low" else 1] = float(cut)
        steps.append({"factor": names[j], "side": side, "limit": float(cut),
                      "coverage": float(inside.mean()), "share_above": float(share)})
    tightened = {names[j]: {"low": box[j][0], "high": box[j][1], "sampled": list(map(float, r))}
                 for j, r in enumerate(ranges) if box[j] != list(map(float, r))}
    return {"threshold": float(threshold), "method": "PRIM peeling, alpha %.2f" % alpha,
            "box": {n: b for n, b in zip(names, box)}, "tightened": tightened,
            "coverage": float(inside.mean()) if n0 else 0.0,
            "share_above_inside": float(np.mean(y[inside] > threshold)) if inside.any() else None,
            "share_above_overall": float(np.mean(y > threshold)) if n0 else None,
            "inside": inside.tolist(), "steps": steps}


def finite(values):
    return [v for v in values if v is not None and isinstance(v, (int, float)) and math.isfinite(v)]
