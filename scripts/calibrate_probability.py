"""Fit the posterior's two constants (diagnose/posterior.py: the temperature T and the
unexplained model's Occam penalty) on diagnosis-suite results, and write them into a
thresholds file under ``probability``.

    python scripts/calibrate_probability.py SUITE_DIR [SUITE_DIR ...] --into FILE.json
        [--check SUITE_DIR ...]

Each results.jsonl row carries its posterior's inputs (``posterior.raw``), so nothing is run:
the probabilities are recomputed on a grid of the constants, and the pair kept is the one
with the least log loss over every event a row can tell (each effect kind a candidate there:
present or not; nothing present; something out of the library). The claims' expected
calibration error (the suite's ``probability_calibration_error``) is printed for the fitted
rows and for the ``--check`` rows (suites not fitted on). The constants are added to a copy
of ``--from`` (default: the packaged thresholds) written to ``--into``, a new file (or one
this script wrote); in a checkout the packaged yaw_drake/data/diagnosis_thresholds.json is
then replaced by that copy by hand.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from pathlib import Path

import numpy as np

from yaw_drake.diagnose import decide, effects as E, posterior as P, suite
from yaw_drake.errors import InputError
from yaw_drake.runtime import outputs

log = logging.getLogger("calibrate_probability")
TEMPERATURES = np.exp(np.linspace(math.log(0.1), math.log(100.0), 37))
PENALTIES = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0)
CLAIMS_KEPT = 0.8     # of the most claims any temperature makes while right
WRONG_MAX = 0.03      # location claims wrong, at most (the target is 5 %: a margin for new data)


CAL = decide.load_calibration()


def rows_of(dirs) -> list:
    cal = CAL
    rows = []
    for d in dirs:
        f = Path(d) / "results.jsonl"
        if not f.is_file():
            raise InputError(str(f), "no results.jsonl")
        for line in f.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                if "error" not in r and (r.get("posterior") or {}).get("raw"):
                    rows.append(P.rescore_row(r, P.settings(cal), cal)[0])
    return rows


def suites_text(dirs) -> str:
    """'seed S, N records at perturb F, noise N' of each suite (its summary.json)."""
    out = []
    for d in dirs:
        f = Path(d) / "summary.json"
        s = json.loads(f.read_text()) if f.is_file() else {}
        out.append(f"seed {s.get('seed')}, {s.get('records_scored')} records at perturb "
                   f"{s.get('perturb')}, noise {s.get('noise')}")
    return "; ".join(out)


def events(r, post) -> list:
    """(probability, happened?) of every event the row can tell."""
    s = r["spec"]
    hidden = {h["effect"] for h in s["hidden"]}
    kinds = {E.split_key(k)[0] for m in r["posterior"]["raw"]["models"] for k in m["keys"]}
    out = [(post["kind"].get(k, 0.0), k in hidden) for k in sorted(kinds | hidden)]
    out.append((post["p_none"], not hidden and not s["decoy"]))
    out.append((post["p_unexplained"], bool(s["decoy"])))
    return out


def rescored(r, consts) -> tuple:
    """The row with its probabilities recomputed under ``consts``."""
    return P.rescore_row(r, consts, CAL)


def log_loss(rows, consts) -> float:
    tot, n = 0.0, 0
    for r in rows:
        _, post = rescored(r, consts)
        for p, y in events(r, post):
            p = min(max(p, 1e-4), 1 - 1e-4)
            tot -= math.log(p if y else 1 - p)
            n += 1
    return tot / max(n, 1)


def location_score(rows, consts) -> tuple:
    """(log loss of the hidden location's share, share of location claims that are wrong,
    claims) over the rows' named effects of a hidden kind with several locations."""
    tot, n, claims, wrong = 0.0, 0, 0, 0
    for r in rows:
        r2, post = rescored(r, consts)
        for e in r2["named"]:
            h = [x for x in r["spec"]["hidden"] if x["effect"] == e["name"]]
            if not h or len(E.EFFECTS[e["name"]].locations) < 2:
                continue
            share = post["location_share"].get(h[0]["key"], 0.0)
            tot -= math.log(min(max(share, 1e-4), 1.0))
            n += 1
            if e["location_claimed"]:
                claims += 1
                wrong += e["key"] != h[0]["key"]
    return tot / max(n, 1), (wrong / claims if claims else 0.0), claims


def ece(rows, consts):
    claims = [c for r in rows for c in suite.probability_claims(rescored(r, consts)[0])]
    return suite.calibration_error(claims)[0], len(claims)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("suites", nargs="+")
    ap.add_argument("--into", required=True)
    ap.add_argument("--from", dest="source", default=None, help="the thresholds file to add "
                    "the constants to (default: the packaged one)")
    ap.add_argument("--check", nargs="*", default=[])
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    try:
        rows = rows_of(a.suites)
        check = rows_of(a.check) if a.check else []
        target = Path(a.into)
        data = decide.load_calibration(a.source)
    except (InputError, ValueError) as e:
        print(f"yaw-drake: {e}", file=sys.stderr)
        return 2
    if not rows:
        print(f"yaw-drake: {a.suites[0]}: no rows with posterior inputs", file=sys.stderr)
        return 2
    best = None
    for lam in PENALTIES:
        for T in TEMPERATURES:
            c = {"temperature": float(T), "unexplained_penalty": float(lam)}
            L = log_loss(rows, c)
            if best is None or L < best[0]:
                best = (L, c)
    L, c = best
    # where to place it: its own temperature; among those whose claims (>= 0.9) are wrong at
    # most WRONG_MAX of the time, the most claims, at the softest temperature that makes them
    ok = []
    for T in TEMPERATURES:
        cl = dict(c, location_temperature=float(T))
        ll, wrong, claims = location_score(rows, cl)
        log.info("  location temperature %.3g: log loss %.4f, claims %d, wrong %.3f", T, ll,
                 claims, wrong)
        if wrong <= WRONG_MAX:
            ok.append((ll, float(T), claims, wrong))
    if ok:
        # nearly as many claims as stay right (CLAIMS_KEPT of the most), at the softest
        # temperature that still makes them: a maximum at one sharp temperature is fragile
        most = max(o[2] for o in ok)
        ll, T_loc, claims, wrong = max((o for o in ok if o[2] >= CLAIMS_KEPT * most),
                                       key=lambda o: o[1])
    else:
        T_loc, claims, wrong = float(TEMPERATURES[-1]), 0, 0.0
    c["location_temperature"] = T_loc
    log.info("location temperature %.3g: %d claims, %.3f wrong", T_loc, claims, wrong)
    e_fit, n_fit = ece(rows, c)
    e_def, _ = ece(rows, P.DEFAULTS)
    log.info("fitted on %d rows: T %.3g, penalty %.3g, log loss %.4f (defaults %.4f); claims' "
             "calibration error %.3f (n=%d; defaults %.3f)", len(rows), c["temperature"],
             c["unexplained_penalty"], L, log_loss(rows, P.DEFAULTS), e_fit, n_fit, e_def)
    if check:
        e_chk, n_chk = ece(check, c)
        _, wrong_chk, claims_chk = location_score(check, c)
        log.info("check on %d rows not fitted on: calibration error %.3f (n=%d); location "
                 "claims %d, wrong %.3f", len(check), e_chk, n_chk, claims_chk, wrong_chk)
    c["source"] = (f"fitted on {len(rows)} diagnosis-suite records ({suites_text(a.suites)}): "
                   f"least log loss over the kinds present, nothing present and out of "
                   f"library; claims' calibration error {e_fit:.3f} (n={n_fit}); location "
                   f"temperature: the most claims wrong <= {WRONG_MAX:g}, softest "
                   f"({claims} claims, {wrong:.3f} wrong)")
    data["probability"] = c
    try:
        outputs.write_text(target.parent, target.name, json.dumps(data, indent=1))
    except outputs.Refused as e:
        print(f"yaw-drake: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
