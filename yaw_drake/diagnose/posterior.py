"""Posterior probabilities of the candidate explanations, with model discrepancy in the
likelihood (docs/diagnosis.md, "Probabilities").

A candidate model M is none, one effect at one location, a pair of effects, or
*unexplained* (the truth lies outside the library). What M leaves of a record's excess (the
gap metric squared, noise removed) is not sensor noise: a right model fitted to a unit whose
other parameters differ from nominal by +-F leaves the nuisance's residual, whose size the
calibration measured on clean records (``clean_excess``), plus the misfit a nuisance causes in
the effect's own signature, which grows with it (``decide`` module doc: (k F)^2 of the
baseline's excess, k = 2-4 measured). So each record's excess left by a right model is taken
as exponential (a chi-square of 2 degrees of freedom: the calibration's clean excesses have
a 99 % quantile 4-7 times their median, as a chi-square of 2-3) with the mean

    s_r = m_clean,r (F / F_cal)^2 + (K_TYP F)^2 E0_r,

and the likelihood of M is  log L_M = -sum_r [log s_r + E_M,r / s_r] / T, averaged over the
nuisance level (s_r scales as F^2; F log-uniform between half and twice the assumed one, so
that a statement off by 1.5x either way lies inside), where T (the *temperature*)
is the constant the suite calibrates (``DEFAULTS``; a calibration file may carry its own
under ``probability``). Every sample counting as independent, as Delta BIC did, gave
confidences of 1.00 on differences the nuisance alone makes.

*Unexplained* is the model that fits as well as the best fitted one and, besides, takes up what
that one leaves beyond what right effects may leave at 1.5x the assumed nuisance,
A_r = max(threshold, explained_fraction x E0) (``decide.explained``), counted in the
likelihood's scale there, at an Occam factor exp(-LAMBDA_U) for its unlimited freedom (also
calibrated).

Priors (assumed, a unit in service more often has nothing wrong): none 0.5, one effect 0.35
split equally over the kinds and then over the locations of each kind, two effects 0.10 split
over the pairs of kinds and their locations, unexplained 0.05. A candidate the channels cannot
tell from another (the isolability table's group) carries its group-mate's excess when it was
not fitted itself: the data cannot prefer either, and their probabilities are equal.

Candidates only screened (never fitted) carry the screening's predicted excess,
E0 (1 - explained_predicted): an optimistic estimate of poor candidates.
"""
from __future__ import annotations

import math
from itertools import combinations

from . import decide, effects as E
from .fitting import interval

K_TYP = 3.0            # typical misfit: k of (k F)^2 (decide: k = 2-4 on right diagnoses)
PRIOR = {"none": 0.50, "single": 0.35, "pair": 0.10, "unexplained": 0.05}   # assumed
DEFAULTS = {"temperature": 1.0, "unexplained_penalty": math.log(20.0),
            "source": "uncalibrated defaults"}
NUISANCE_GRID = tuple(math.exp(u) for u in
                      [math.log(0.5) + i * math.log(4.0) / 8 for i in range(9)])   # x assumed F
BELOW_DETECTION = 0.5  # assumed: of the units with an effect, the share too small to detect
                       # (sizes log-uniform over a decade either side of the threshold)
CLAIM = 0.9            # a location is claimed at location_confidence >= CLAIM
SET_MASS = 0.95        # a location set holds this share of its kind's probability


def _loglik_at(k, excess, s, T):
    """log L of the excess per record at a nuisance k times the assumed: each record's
    excess exponential of mean k^2 s_r (both parts of s grow as F^2), tempered by T."""
    return -sum(math.log(k * k * si) + max(e, 0.0) / (k * k * si)
                for e, si in zip(excess, s)) / T


def _log_mean(vals):
    top = max(vals)
    return top + math.log(sum(math.exp(v - top) for v in vals) / len(vals))


def log_marginal(excess, s, T=1.0) -> float:
    """log L of a model's excess per record, averaged over the nuisance level: log-uniform
    between half and twice the assumed one (``NUISANCE_GRID``), so that a statement off by
    1.5x either way still lies well inside."""
    return _log_mean([_loglik_at(k, excess, s, T) for k in NUISANCE_GRID])


def settings(calibration: dict) -> dict:
    """The calibrated constants (``calibration['probability']``) or ``DEFAULTS``."""
    out = dict(DEFAULTS)
    out.update((calibration or {}).get("probability") or {})
    return out


def _clean_mean(calibration, maneuver, duration_s):
    found = decide._entry(maneuver, duration_s, calibration)
    if not found:
        return None
    vals = found[1].get("clean_excess", {}).get("values")
    if vals:
        return float(sum(vals) / len(vals))
    med = found[1].get("clean_excess", {}).get("median")
    return float(med) if med is not None else None


def scales(calibration, records, thresholds, excess_before, excess_threshold) -> list:
    """Per record the likelihood's scale ``s`` (module doc), what a right model may leave
    (``allow``), the baseline's excess and the threshold."""
    out = []
    for rec, thr, e0, tau in zip(records, thresholds, excess_before, excess_threshold):
        F = thr.nuisance
        m = _clean_mean(calibration, rec.metadata.get("maneuver"), float(rec.t[-1] - rec.t[0]))
        m = (m if m and m > 0 else tau / 4.6) * (F / thr.calibrated_at) ** 2
        out.append({"s": m + (K_TYP * F) ** 2 * e0,
                    "allow": max(tau, decide.explained_fraction(F) * e0), "E0": e0,
                    "threshold": tau})
    return out


def adds(recs: list, keys: list, without: list, with_: list, kinds: dict,
         constants: dict = None) -> bool:
    """Does one more effect (the last of ``keys``) raise the posterior over the model of the
    others (``without``: its excess per record; ``with_``: the excess with it)? ``kinds``:
    kind -> the locations the library offers. The second effect of a pair must explain more
    than the nuisance's misfit of the first: on a unit 3 % off nominal, a right friction
    leaves a residual that a clearance of 0.05 mm takes up, and Delta BIC called it strong."""
    c = dict(DEFAULTS, **(constants or {}))
    T = float(c["temperature"])
    s = [max(r["s"], 1e-300) for r in recs]
    gain = log_marginal(with_, s, T) - log_marginal(without, s, T)
    models = [{"keys": list(keys[:-1])}, {"keys": list(keys)}]
    models += [{"keys": [E.key_of(k, loc)]} for k, locs in kinds.items() for loc in locs]
    pri = _priors(models)
    return gain + math.log(max(pri[1], 1e-300)) - math.log(max(pri[0], 1e-300)) > 0


def inputs(d) -> dict:
    """What the posterior needs of a diagnosis ``d`` (``result.DiagnosisResult``), as plain
    JSON: per record the scales, per candidate model its keys and excess per record. Stored in
    the report (``posterior.raw``) so that a suite can recompute the probabilities with other
    constants without running anything again."""
    recs = scales(d.calibration, d.records, d.thresholds, d.excess_before, d.excess_threshold)
    for r, p, r0 in zip(recs, d.problems, d.residuals_before):
        r.update({"gap": p.gap(r0), "noise_floor": p.noise_floor()})
    models = {(): list(d.excess_before)}

    def put(keys, exc):
        keys = tuple(sorted(keys))
        if keys not in models or sum(exc) < sum(models[keys]):
            models[keys] = [float(x) for x in exc]

    groups = d.isolability.get("groups", [])

    def mates(key):
        return next((g for g in groups if key in g), [key])

    fitted = {(tuple(info.get("on_top") or ()), k) for info in d.rounds
              for k in info["candidates"]}

    for rnd, info in enumerate(d.rounds[:2]):
        fixed = tuple(info.get("on_top") or ()) if rnd else ()
        cur = list(info.get("current_excess") or d.excess_before)
        for key, q in info["screened"].items():
            if key not in info["candidates"] and key not in fixed:
                put(fixed + (key,), [e * max(0.0, 1.0 - q["explained_predicted"]) for e in cur])
        for key, v in info["candidates"].items():
            put(fixed + (key,), v["excess_after"])
        for key, v in info["candidates"].items():      # unfitted group-mates: the same
            for g in mates(key):
                if g not in info["candidates"] and g not in fixed:
                    put(fixed + (g,), v["excess_after"])
    if d.model:
        final = tuple(E.key_of(m[0], m[1]) for m in d.model)
        put(final, d.excess_after)
        for i, key in enumerate(final):          # the final model's unfitted group-mates
            for g in mates(key):
                if g not in final and (final[:i], g) not in fitted:
                    put(final[:i] + (g,) + final[i + 1:], d.excess_after)
    return {"records": recs,
            "models": [{"keys": list(k), "excess": v} for k, v in models.items()],
            "classes": classes(d.calibration, d.records)}


def classes(calibration, records) -> dict:
    """key -> its class: the keys of its kind the calibrated isolability table of *every*
    record's maneuver puts in one group with it (a pair one record separates is not
    pooled)."""
    tables = []
    for rec in records:
        found = decide._entry(rec.metadata.get("maneuver"), float(rec.t[-1] - rec.t[0]),
                              calibration or {})
        tables.append((found[1].get("isolability") or {}).get("groups", []) if found else [])
    keys = {k for groups in tables for g in groups for k in g}
    # within a kind only: locations are what the fits cannot be trusted to tell apart; two
    # kinds a table groups (a doublet's frictions and cable stretch) keep their own fits
    return {k: E.split_key(k)[0] + ":" + "|".join(
        str(next((i for i, g in enumerate(groups) if k in g), k)) for groups in tables)
        for k in sorted(keys)}


def pooled(raw: dict) -> list:
    """``raw``'s models with the keys of one class (``classes``) pooled: each member carries
    the best (least summed excess) fit of any member, every member present. The channels
    cannot tell them apart on any record; what their fits differ by is the search's and the
    nuisance's, and a location would otherwise be claimed on it."""
    cls = raw.get("classes") or {}
    if not cls:
        return raw["models"]

    def canon(keys):
        return tuple(sorted(cls.get(k, k) for k in keys))

    best = {}
    for m in raw["models"]:
        c = canon(m["keys"])
        if c not in best or sum(m["excess"]) < sum(best[c]):
            best[c] = m["excess"]
    members = {}
    for k, c in cls.items():
        members.setdefault(c, []).append(k)
    out = {}
    for m in raw["models"]:
        opts = [[k] + [x for x in members.get(cls.get(k), []) if x != k] for k in m["keys"]]
        combos = [[]]
        for o in opts:
            combos = [c + [x] for c in combos for x in o]
        for keys in combos:
            if len(set(keys)) < len(keys):
                continue
            t = tuple(sorted(keys))
            out.setdefault(t, best[canon(m["keys"])])
    return [{"keys": list(k), "excess": list(v)} for k, v in out.items()]


def _priors(models) -> list:
    kinds = {}
    for m in models:
        for k in m["keys"]:
            eff, loc = E.split_key(k)
            kinds.setdefault(eff, set()).add(loc)
    n_k = max(len(kinds), 1)
    n_pairs = max(len(list(combinations(kinds, 2))), 1)
    out = []
    for m in models:
        ks = m["keys"]
        if not ks:
            out.append(PRIOR["none"])
        elif len(ks) == 1:
            eff = E.split_key(ks[0])[0]
            out.append(PRIOR["single"] / n_k / len(kinds[eff]))
        else:
            effs = [E.split_key(k)[0] for k in ks]
            if len(set(effs)) < len(effs):
                out.append(0.0)                 # two of one kind: one effect split in two
                continue
            p = PRIOR["pair"] / n_pairs
            for e in effs:
                p /= len(kinds[e])
            out.append(p)
    return out


def _weights(raw, priors, T, lam) -> tuple:
    """(probability per model, probability of unexplained) at temperature T."""
    recs = raw["records"]
    fl = [floor(r) for r in recs]
    # what the noise hides is told apart by nothing: an excess below the record's floor
    # counts as the floor
    models = [dict(m, excess=[max(e, f) for e, f in zip(m["excess"], fl)])
              for m in raw["models"]]
    s = [max(r["s"], 1e-300) for r in recs]
    logs = [math.log(p) + log_marginal(m["excess"], s, T) if p > 0 else -math.inf
            for p, m in zip(priors, models)]
    fitted = [m for m in models if m["keys"]]
    best = min(fitted, key=lambda m: sum(e / si for e, si in zip(m["excess"], s))) \
        if fitted else models[0]
    # unexplained: the best fitted model, plus what it leaves beyond what a right effect may
    # leave at 1.5x the assumed nuisance (the verdict's allowance, ``decide.NUISANCE_SLACK``),
    # in units of the likelihood's scale there; with nothing fitted (nothing detected) the
    # data say nothing for or against an effect outside the library: it leaves what none does
    e0 = [max(r["E0"], 0.0) for r in recs]
    k2 = decide.NUISANCE_SLACK ** 2
    if fitted:
        gain = sum(max(max(b, 0.0) - max(k2 * r["allow"], f), 0.0) / (k2 * si)
                   for b, r, si, f in zip(best["excess"], recs, s, fl)) / T
        log_u = math.log(PRIOR["unexplained"]) - lam + log_marginal(best["excess"], s, T) + gain
    else:
        log_u = math.log(PRIOR["unexplained"]) - lam + log_marginal(e0, s, T)
    top = max(logs + [log_u])
    w = [math.exp(v - top) if math.isfinite(v) else 0.0 for v in logs]
    wu = math.exp(log_u - top)
    tot = sum(w) + wu
    return [x / tot for x in w], wu / tot


def floor(rec: dict) -> float:
    """The excess below which a record tells nothing (``decide.explained``): its noise floor
    squared, where the gap is cut by ``decide.FLOOR_CUT`` from the baseline's."""
    nf = rec.get("noise_floor")
    if nf is None:
        return 0.0
    return min(nf * nf, (1.0 - decide.FLOOR_CUT) ** 2 * max(rec["E0"], 0.0))


def _sums(models, probs) -> tuple:
    kind, key = {}, {}
    for m, p in zip(models, probs):
        for k in m["keys"]:
            key[k] = key.get(k, 0.0) + p
        for eff in {E.split_key(k)[0] for k in m["keys"]}:
            kind[eff] = kind.get(eff, 0.0) + p
    return kind, key


def compute(raw: dict, constants: dict = None) -> dict:
    """The probabilities of ``raw``'s models (``inputs``) under ``constants``
    (``settings``): models, the kinds' and keys' probabilities. Which location of a kind is
    weighed at its own temperature (``location_temperature``): the fits of one kind at two
    places differ by the search's resolution as well as by the data, which the comparison
    with none or another kind does not feel; the suite calibrates both."""
    c = dict(DEFAULTS, **(constants or {}))
    T, lam = float(c["temperature"]), float(c["unexplained_penalty"])
    T_loc = float(c.get("location_temperature") or T)
    raw = dict(raw, models=pooled(raw))
    models = raw["models"]
    priors = _priors(models)
    probs, pu = _weights(raw, priors, T, lam)
    kind, key = _sums(models, probs)
    kind_l, key_l = _sums(models, _weights(raw, priors, T_loc, lam)[0]) if T_loc != T \
        else (kind, key)
    out_models = [{"label": " + ".join(m["keys"]) or "none", "keys": m["keys"],
                   "probability": p} for m, p in zip(models, probs)]
    out_models.append({"label": "unexplained", "keys": [], "probability": pu})
    p_none = probs[0] if not models[0]["keys"] else 0.0
    if len(models) == 1:
        # nothing detected, nothing fitted: an effect too small to tell leaves what none
        # leaves, and keeps its prior share (``BELOW_DETECTION``)
        p_sub = (PRIOR["single"] + PRIOR["pair"]) * BELOW_DETECTION
        below = p_none * p_sub / (PRIOR["none"] + p_sub)
        p_none -= below
        out_models[0]["probability"] = p_none
        out_models.append({"label": "an effect too small to tell", "keys": [],
                           "probability": below})
    out_models.sort(key=lambda m: -m["probability"])
    share = {k: p / kind_l[E.split_key(k)[0]] if kind_l.get(E.split_key(k)[0], 0) > 0 else 0.0
             for k, p in key_l.items()}
    return {"models": out_models, "p_none": p_none,
            "p_unexplained": pu, "kind": kind, "key": key, "location_share": share,
            "constants": {"temperature": T, "location_temperature": T_loc,
                          "unexplained_penalty": lam, "source": c.get("source", "")}}


def location(post: dict, key: str, others=()) -> dict:
    """``probability``, ``location_confidence``, ``location_claimed`` and ``location_set`` of
    the named ``key`` under ``post`` (``compute``); ``others``: the other named effects' keys.
    Beside another effect a location is claimed only where every other location of its kind
    was fitted beside it too: one fitted alone, where the other's signature dominated, says
    nothing of it there (a rudder doublet's summing-lever clearance, fitted alone beside a
    friction, lost to the input rod end's, fitted with it)."""
    eff = E.split_key(key)[0]
    pk = post["kind"].get(eff, 0.0)
    share = post.get("location_share") or {
        k: p / pk if pk > 0 else 0.0 for k, p in post["key"].items()}
    same = sorted(((k, p) for k, p in share.items() if E.split_key(k)[0] == eff),
                  key=lambda kp: -kp[1])
    conf = share.get(key, 0.0)
    held, loc_set = 0.0, []
    for k, p in same:
        loc_set.append(k)
        held += p
        if held >= SET_MASS:
            break
    if key not in loc_set:
        loc_set.insert(0, key)
    claimed = bool(conf >= CLAIM)
    if claimed and others:
        tried = {tuple(sorted(m["keys"])) for m in post["models"]}
        claimed = all(tuple(sorted([k, *others])) in tried for k, _ in same if k != key)
    return {"probability": pk, "location_confidence": conf,
            "location_claimed": claimed, "location_set": loc_set}


def posterior(d) -> dict:
    """The report's ``posterior`` of a diagnosis ``d``: the models with their probabilities,
    p_none, p_unexplained, how they were computed and the inputs (``raw``)."""
    raw = inputs(d)
    post = compute(raw, settings(d.calibration))
    post["raw"] = raw
    post["method"] = " ".join(__doc__.split("\n\n")[1].split())
    return post


def nuisance_check(d, post: dict) -> dict:
    """What the record says of the nuisance level: the excess the final model leaves, over what
    a right model leaves at the assumed F (``s_r``, which grows as F^2), gives an estimate
    F_est = F sqrt(rho), rho = sum E1 / sum s, with the 95 % interval of rho as chi-square of
    2 per record over its degrees of freedom. When something is left unexplained it is an upper
    bound. ``consistent``: the assumed F inside the interval."""
    from scipy.stats import chi2
    recs = post["raw"]["records"]
    F = d.nuisance
    s = sum(r["s"] for r in recs)
    rho = max(sum(max(e, 0.0) for e in d.excess_after) / s, 1e-12) if s > 0 else None
    if rho is None:
        return {}
    dof = 2 * len(recs)
    lo, hi = (rho * dof / chi2.ppf(q, dof) for q in (0.975, 0.025))
    est = {"estimate": F * math.sqrt(rho),
           "interval_95": [F * math.sqrt(lo), F * math.sqrt(hi)],
           "estimate_method": " ".join(nuisance_check.__doc__.split())}
    est["consistent"] = bool(est["interval_95"][0] <= F <= est["interval_95"][1])
    if d.verdict == "unexplained":
        est["upper_bound"] = True
    return est


def discrepancy_sd(fit: dict, size: float, post: dict):
    """The sd in log(size) of a named effect's profile when the likelihood's scale is the
    nuisance's discrepancy (module doc: -2 log L = 2 sum_r E_r / (s_r T)) rather than the
    sensor noise: a parabola through the fit's evaluations (``fitting.interval``). None when
    the evaluations do not bracket the optimum."""
    recs = post["raw"]["records"]
    T = float(post["constants"]["temperature"])
    pts = [(sz, 2.0 * sum(max(e, 0.0) / max(r["s"], 1e-300) for e, r in zip(exc, recs)) / T,
            None) for sz, J, exc in fit.get("points") or []
           if math.isfinite(J) and exc is not None and len(exc) == len(recs)]
    iv = interval(pts, size)
    return iv.get("sd_log")


def rescore_row(row: dict, constants: dict, calibration: dict) -> tuple:
    """A suite's results row with its probabilities recomputed from its stored inputs
    (``posterior.raw``) under ``constants``: (row, posterior). Rows made before the classes
    were stored (or kept within a kind) take them from ``calibration``'s table of their
    maneuver."""
    raw = dict(row["posterior"]["raw"])
    if "classes" not in raw or not all(":" in v for v in raw["classes"].values()):
        # made before the classes were stored, or before they were kept within a kind
        from types import SimpleNamespace
        s = row["spec"]
        dur = s.get("duration_s") or next(
            (e["duration_s"] for e in calibration["maneuvers"].values()
             if e.get("maneuver") == s["maneuver"]), 1.0)
        raw["classes"] = classes(calibration, [SimpleNamespace(
            metadata={"maneuver": s["maneuver"]}, t=[0.0, float(dur)])])
    post = compute(raw, constants)
    out = dict(row, posterior=dict(row["posterior"], p_none=post["p_none"],
                                   p_unexplained=post["p_unexplained"], raw=raw))
    keys = [e["key"] for e in row.get("named") or []]
    out["named"] = [dict(e, **location(post, e["key"], [k for k in keys if k != e["key"]]))
                    for e in row.get("named") or []]
    return out, post
