"""The next test (``report.json`` ``next_test``): where a named or partial effect leaves a set of
locations (or effects) the records flown cannot tell apart, the test that would.

The set: the effect's ``ambiguity_set`` with its ``location_set`` (the posterior's), the
effect itself first; nothing to do when it has one member (``next_test`` is null).

1. **Named maneuvers first** (``MANEUVERS``). Their calibrated isolability tables
   (``calibration["maneuvers"][M]["isolability"]``: ``candidates``, ``detectable``,
   ``inseparable_pairs``; ``isolability``) say which pairs of members each separates at 3x the
   detection threshold. The maneuver not flown yet on which every member is detectable and the
   most pairs are separable is the choice (``choose_maneuver``); when it separates every pair,
   it is the next test.
2. **Beyond them, a designed input** on the ground rig (scenario ``ground``: the validated
   pedal-release rig, hydraulics on, no airload): a pedal POSITION profile (the rig's leg)
   with three knobs (``Profile``): the level it is pushed to, a reversal from there and back,
   the ramp rate; each level held ``HOLD_S``, then the pedal let go (released) and left free
   ``FREE_S``. Within the rig's limits (``limits``): travel, rate and leg force. The search
   starts from pedal_release's own profile (1.2 in in 0.5 s, held 1 s, let go) and moves one
   knob at a time (a coordinate search in the knobs scaled to [0, 1]; ``STEPS``, ``ORDER``),
   at most ``BUDGET`` simulations in all (each profile: one run per member at its fitted size
   and one of the rig's baseline), every evaluation logged and reported.
3. **The distance** between two members a, b on a test, in the gap metric's units: each
   member's predicted response minus the rig's baseline per compared channel, what a sensor's
   scale and bias could take removed (``fitting.calibrated_part``), over the channel's span, as
   ``isolability`` builds its signatures (``S``, with |S|^2 the member's excess). What member b
   at its best size (linear in its size) leaves of a's, the smaller of both ways:

       d2(a, b) = min over alpha |S_a - alpha S_b|^2   (and a <-> b)

   ``distance_thresholds`` = d2 / tau, tau the rig's (or the maneuver's) calibrated detection
   threshold at the assumed nuisance. A pair is *separated* when d2 exceeds what a right effect
   may leave under the nuisance: max(tau, ``decide.explained_fraction(F)`` x the larger
   member's excess) (the verdict's own allowance: at 12 N a friction's signature can reach
   ~100 tau, and 1 % of it is then more than tau). The profile kept is the one that separates
   the most pairs, then comes nearest on the others (``_score``).
4. **A test the diagnosis can drive.** A ground record is driven by its measured pedal
   position, smoothed and simplified to a piecewise-linear path (``driving``); a hold's force is
   the friction's stuck force, which depends on how the last ramp ended, so a corner the
   simplification rounds off can move it by 20 N (measured: reversal profiles whose clean
   records left 5-400 thresholds on some seeds, none on others). A profile that would become
   the best is therefore checked first (``clean_check``): records of a clean unit (seeds
   ``CHECK_SEEDS``, the nuisance and noise synth draws) are made of it, driven as diagnose
   drives them, and must stay within the rig's threshold; pedal_release's own profile (the
   start), on which the rig's threshold is calibrated, is not checked. Each check costs two
   runs per seed (the truth, the baseline).

The designed test is written as a scenario file (``next_test.yaml``, ``base: ground``) that
``yaw-drake synth --maneuver FILE.yaml`` runs and a test crew reads (comments: what to do, the
limits), with a plot (``next_test.png``) of the profile and each member's predicted pedal force
and rudder, by ``write`` into the diagnose ``--out`` directory (``runtime.outputs``).
"""
from __future__ import annotations

import dataclasses as dc
import itertools
import logging
import math
import types
from pathlib import Path

import numpy as np

from ..model.config import load_scenario
from ..model.vocabulary import CHANNEL_COLUMNS, maneuver_scenario
from ..runtime import outputs
from ..systems.pilot import PedalForceProfile, PedalPositionProfile
from ..units import INCH
from . import decide, effects as E
from .driving import DRIVE_TRANSIENT_S
from .evaluate import Job, run_job
from .fitting import calibrated_part, overrides_for
from .timing import span
from ..model import measured
from . import driving
from .residuals import Problem
from .synth import synth
from ..plots.common import plt, save

log = logging.getLogger(__name__)

MANEUVERS = ("static_sweep", "pedal_release", "rudder_doublet", "kick_and_rest")
RIG = "ground"                    # the scenario a designed input runs on
SCENARIO_NAME = "next_test.yaml"  # the designed test, in the diagnose --out directory
PLOT_NAME = "next_test.png"
BUDGET = 40                       # simulations for a design (runs of members and baseline)
RATE_HZ = 200.0                   # Hz, the predicted responses' sampling (synth's default)
CHANNELS = tuple(c for c in CHANNEL_COLUMNS if c != "aileron_deg")   # what a record may hold
HOLD_S = 1.0                      # s, each level held (pedal_release_one_third: 0.5 -> 1.5 s)
FREE_S = 1.5                      # s, the pedal free after the release (pedal_release: 1.5 ->
                                  # 3.0 s; its return settles in ~0.3 s, driving.SETTLE_S)
LEVEL_MIN = 0.15                  # the level's lower bound, a fraction of the travel limit
RATE_MIN = 0.2                    # the rate's lower bound, a fraction of the rate limit
SPAN_FLOOR = 0.1                  # a channel's span floored at this x its span over the whole
                                  # run (the pedal nearly still after a release near neutral
                                  # would weigh its noise over almost nothing)
CHECK_SEEDS = (1, 2)              # clean units a designed profile is checked on (``clean_check``)
STEPS = (0.25, 0.125)             # the coordinate search's steps in the scaled knobs
ORDER = (1, 0, 2)                 # ... and the knobs' order: the reversal first (a reversal
                                  # to near neutral unloads the leg: the pedal's own friction
                                  # and the cable's differ there), then the level, the rate


# ---------------------------------------------------------------------------
# the rig's limits and the profile
@dc.dataclass(frozen=True)
class Limits:
    travel_m: float               # m, |pedal position| at most
    rate_m_per_s: float           # m/s, |pedal rate| at most
    force_N: float                # N, |pedal force| the leg may take at most
    sources: dict                 # limit -> where it comes from

    def to_json(self):
        return dc.asdict(self)


# the rig leg's force rating (assumed): pedal_release_one_third's own start takes 152 N (the
# leg's damping, 2.5e3 N s/m, systems/pilot.py, on its 2.4 in/s ramp) and the feel 105-130 N at
# 3 in (docs/thesis-notes.md); 200 N leaves that margin and stays far below the structure's
FORCE_MAX_N = 200.0


def limits(sc=None) -> Limits:
    """The ground rig's limits, from the scenarios and systems (``Limits.sources``)."""
    sc = sc if sc is not None else load_scenario(RIG)
    sweep = load_scenario(maneuver_scenario("static_sweep")).pilot
    release = load_scenario(maneuver_scenario("pedal_release")).pilot
    reach = max(abs(x) for x in sweep.positions_m)
    travel = min(reach, sc.stops.pedal_travel_m)
    rates = [abs(b - a) / (tb - ta) for (ta, a), (tb, b) in
             zip(zip(release.times_s, release.positions_m),
                 list(zip(release.times_s, release.positions_m))[1:]) if tb > ta]
    rate = max(rates)
    return Limits(travel, rate, FORCE_MAX_N, {
        "travel_m": (f"+-{travel / INCH:.2f} in ({travel:.5f} m): the static sweep's reach "
                     f"(scenario static_sweep), inside the pedal stops at "
                     f"+-{sc.stops.pedal_travel_m / INCH:.2f} in (stops.pedal_travel_m, "
                     f"systems/stops.py, assumed)"),
        "rate_m_per_s": (f"{rate / INCH:.2f} in/s ({rate:.5f} m/s): the fastest ramp of a named "
                         f"ground test (pedal_release_one_third: 1.2 in in 0.5 s)"),
        "force_N": (f"{FORCE_MAX_N:g} N: the rig leg's rating (assumed; pedal_release's own "
                    f"start takes 152 N through the leg's damping, the feel 105-130 N at 3 in)")})


@dc.dataclass(frozen=True)
class Profile:
    """A pedal position profile: 0 -> ``level_m`` at ``rate_m_per_s``, held ``HOLD_S``; if
    ``reversal_m`` > 0, to ``level_m - reversal_m`` and back, each held ``HOLD_S``; then let go
    (``release_s``), free for ``FREE_S``."""
    level_m: float
    reversal_m: float
    rate_m_per_s: float

    def knots(self):
        """(times_s, positions_m) of the reference; the last knot is the release. Positions
        rounded to 1 um, times up to 1 us (a ramp never faster than ``rate_m_per_s``)."""
        levels = [round(self.level_m, 6)]
        if self.reversal_m > 0:
            levels += [round(self.level_m - self.reversal_m, 6), round(self.level_m, 6)]
        ts, xs = [0.0], [0.0]
        for x in levels:
            ramp = abs(x - xs[-1]) / self.rate_m_per_s
            ts.append(math.ceil((ts[-1] + ramp) * 1e6 - 1e-6) / 1e6)
            xs.append(x)
            ts.append(round(ts[-1] + HOLD_S, 6))
            xs.append(x)
        return ts, xs

    @property
    def release_s(self) -> float:
        return self.knots()[0][-1]

    @property
    def duration_s(self) -> float:
        return round(self.release_s + FREE_S, 6)

    def override(self) -> str:
        """The ``--set`` string of the profile (``pilot=!PedalPositionProfile {...}``)."""
        ts, xs = self.knots()
        return ("pilot=!PedalPositionProfile {times_s: [" + ", ".join(repr(v) for v in ts)
                + "], positions_m: [" + ", ".join(repr(v) for v in xs)
                + f"], release_time_s: {self.release_s!r}}}")

    def to_json(self):
        ts, xs = self.knots()
        return {"level_m": self.level_m, "reversal_m": self.reversal_m,
                "rate_m_per_s": self.rate_m_per_s, "times_s": ts, "positions_m": xs,
                "release_time_s": self.release_s, "duration_s": self.duration_s}


def profile_at(u, lim: Limits) -> Profile:
    """The profile of the scaled knobs ``u`` in [0, 1]^3 (level, reversal, rate)."""
    u = [min(max(float(v), 0.0), 1.0) for v in u]
    level = _floor_um(lim.travel_m * (LEVEL_MIN + (1.0 - LEVEL_MIN) * u[0]))
    reversal = _floor_um(u[1] * (level + lim.travel_m))       # down to -travel at most
    rate = lim.rate_m_per_s * (RATE_MIN + (1.0 - RATE_MIN) * u[2])
    return Profile(level, reversal, rate)


def _floor_um(x: float) -> float:
    """x (m) rounded down to 1 um (a float's last bit aside)."""
    return math.floor(x * 1e6 + 1e-6) / 1e6


def start_knobs(lim: Limits) -> list:
    """pedal_release's own profile (1.2 in in 0.5 s, held 1 s, let go) in the scaled knobs."""
    rel = load_scenario(maneuver_scenario("pedal_release")).pilot
    level = max(abs(x) for x in rel.positions_m)
    u0 = (level / lim.travel_m - LEVEL_MIN) / (1.0 - LEVEL_MIN)
    return [min(max(u0, 0.0), 1.0), 0.0, 1.0]


def check_limits(p: Profile, lim: Limits, peak_force_N: float = None) -> list:
    """What of ``p`` (and its predicted peak force) breaks the limits ([] when nothing)."""
    ts, xs = p.knots()
    bad = []
    if max(abs(x) for x in xs) > lim.travel_m * (1 + 1e-6):
        bad.append(f"travel {max(abs(x) for x in xs):.4g} m > {lim.travel_m:.4g} m")
    rates = [abs(b - a) / (tb - ta) for ta, tb, a, b in zip(ts, ts[1:], xs, xs[1:]) if tb > ta]
    if rates and max(rates) > lim.rate_m_per_s * (1 + 1e-6):
        bad.append(f"rate {max(rates):.4g} m/s > {lim.rate_m_per_s:.4g} m/s")
    if peak_force_N is not None and peak_force_N > lim.force_N:
        bad.append(f"force {peak_force_N:.4g} N > {lim.force_N:.4g} N")
    return bad


# ---------------------------------------------------------------------------
# the set and its members' sizes
def members(entry: dict) -> list:
    """The set of a named or partial effect: the effect, its ``location_set``, its
    ``ambiguity_set`` (each once, in that order)."""
    out = [entry["key"]]
    for k in list(entry.get("location_set") or []) + list(entry.get("ambiguity_set") or []):
        if k not in out:
            out.append(k)
    return out


def member_sizes(d, entry, keys) -> dict:
    """key -> the size fitted to the records (the named effect's own; the alternatives'; the
    fits of the rounds; else the named size scaled by the detection thresholds' ratio)."""
    sizes = {entry["key"]: float(entry["size"])}
    for a in entry.get("alternatives") or []:
        sizes.setdefault(a["key"], float(a["size"]))
    for info in d.rounds:
        for k, r in info.get("results", {}).items():
            if k in keys and math.isfinite(r.get("J", math.inf)):
                sizes.setdefault(k, float(r["size"]))
    det = decide.detection_sizes(d.records[0].metadata.get("maneuver"),
                                 float(d.records[0].t[-1] - d.records[0].t[0]), d.calibration)
    for k in keys:
        if k not in sizes:
            a, b = det.get(k), det.get(entry["key"])
            same = E.split_key(k)[0] == E.split_key(entry["key"])[0]
            ratio = a / b if a and b and same else 1.0
            lo, hi = E.EFFECTS[E.split_key(k)[0]].size_bounds
            sizes[k] = min(max(sizes[entry["key"]] * ratio, lo), hi)
    return {k: sizes[k] for k in keys}


def _pairs(keys):
    return [tuple(p) for p in itertools.combinations(keys, 2)]


# ---------------------------------------------------------------------------
# 1. the named maneuvers
def choose_maneuver(keys, calibration: dict, flown=()) -> dict:
    """The named maneuver (``MANEUVERS``, not in ``flown``) on which every member is a
    candidate and detectable and the most pairs of ``keys`` are separable (module doc), with
    ``separates`` and ``inseparable``; None when none has every member or separates a pair.
    Ties: the order of ``MANEUVERS``."""
    best = None
    for man in MANEUVERS:
        if man in flown:
            continue
        entry = calibration.get("maneuvers", {}).get(man)
        if entry is None:
            continue
        iso = entry.get("isolability", {})
        cands, det = set(iso.get("candidates", [])), iso.get("detectable", {})
        if not all(k in cands and det.get(k, True) for k in keys):
            continue
        insep = {frozenset((a, b)) for a, b, *_ in iso.get("inseparable_pairs", [])}
        sep = [list(p) for p in _pairs(keys) if frozenset(p) not in insep]
        row = {"maneuver": man, "separates": sep,
               "inseparable": [list(p) for p in _pairs(keys) if frozenset(p) in insep]}
        if sep and (best is None or len(sep) > len(best["separates"])):
            best = row
    return best


def maneuver_table(keys, calibration: dict) -> dict:
    """Per named maneuver: the pairs of ``keys`` its table separates, and whether every member
    is detectable on it."""
    out = {}
    for man in MANEUVERS:
        iso = calibration.get("maneuvers", {}).get(man, {}).get("isolability")
        if iso is None:
            continue
        insep = {frozenset((a, b)) for a, b, *_ in iso.get("inseparable_pairs", [])}
        cands, det = set(iso.get("candidates", [])), iso.get("detectable", {})
        out[man] = {"all_detectable": all(k in cands and det.get(k, True) for k in keys),
                    "separates": [list(p) for p in _pairs(keys) if frozenset(p) not in insep
                                  and p[0] in cands and p[1] in cands]}
    return out


# ---------------------------------------------------------------------------
# predicted responses and their distances
def compared_masks(t, prof) -> dict:
    """channel -> the samples a diagnosis compares on a record of a test driven by ``prof``
    (``driving``): a position-driven pedal only once let go and its force only before; a force
    input never; samples near a position reference's corners out."""
    t = np.asarray(t)
    every = np.ones(len(t), bool)
    masks = {c: every.copy() for c in CHANNELS}
    if isinstance(prof, PedalPositionProfile):
        rel = prof.release_time_s
        masks["pedal_pos_m"] = t >= rel
        masks["pedal_force_N"] = t < rel
        for tc in list(prof.times_s) + ([rel] if math.isfinite(rel) else []):
            near = np.abs(t - tc) < DRIVE_TRANSIENT_S
            for c in masks:
                masks[c] &= ~near
    elif isinstance(prof, PedalForceProfile):
        masks["pedal_force_N"] = ~every
    return masks


def signatures(base_y: dict, member_y: dict, masks: dict) -> tuple:
    """({key: S}, spans): each member's calibrated signature over the baseline (module doc)."""
    chans = [c for c in CHANNELS if c in base_y and masks.get(c, np.zeros(1, bool)).sum() >= 5
             and all(c in y for y in member_y.values())]
    spans = {}
    for c in chans:
        v = np.asarray(base_y[c])
        spans[c] = max(span(v[masks[c]]), SPAN_FLOOR * span(v), 1e-12)
    vec = {}
    for k, y in member_y.items():
        parts = []
        for c in chans:
            m = masks[c]
            s = calibrated_part((np.asarray(y[c]) - np.asarray(base_y[c]))[m],
                                np.asarray(base_y[c])[m])
            parts.append(s / (spans[c] * math.sqrt(m.sum()) * math.sqrt(len(chans))))
        vec[k] = np.concatenate(parts) if parts else np.zeros(0)
    return vec, spans


def left_over(a, b) -> float:
    """min over alpha |a - alpha b|^2."""
    na, nb = float(a @ a), float(b @ b)
    if nb <= 0:
        return na
    return max(0.0, na - float(a @ b) ** 2 / nb)


def distances(vec: dict, tau: float, nuisance: float) -> dict:
    """The pairwise distances of the signatures ``vec`` (module doc): {"pairs": [...],
    "separates", "inseparable", "min_distance_thresholds", "min_separation", "excess"}."""
    frac = decide.explained_fraction(nuisance)
    exc = {k: float(v @ v) for k, v in vec.items()}
    rows = []
    for a, b in _pairs(list(vec)):
        d2 = min(left_over(vec[a], vec[b]), left_over(vec[b], vec[a]))
        allow = max(tau, frac * max(exc[a], exc[b]))
        rows.append({"pair": [a, b], "distance_thresholds": d2 / tau,
                     "allowance_thresholds": allow / tau, "separation": d2 / allow,
                     "separated": bool(d2 >= allow)})
    return {"pairs": rows,
            "separates": [r["pair"] for r in rows if r["separated"]],
            "inseparable": [r["pair"] for r in rows if not r["separated"]],
            "min_distance_thresholds": min((r["distance_thresholds"] for r in rows),
                                           default=math.inf),
            "min_separation": min((r["separation"] for r in rows), default=math.inf),
            "excess_thresholds": {k: v / tau for k, v in exc.items()},
            "detectable": {k: bool(v > tau) for k, v in exc.items()}}


def _score(ev) -> tuple:
    """(pairs separated, the mean of each pair's separation capped at 1): the count first, then
    how near the others come (a pair no profile moves, two frictions on either side of one rod,
    does not steer the search as the smallest distance alone would)."""
    if ev is None or ev.get("violations"):
        return (-1, -math.inf)
    return (len(ev["separates"]),
            float(np.mean([min(r["separation"], 1.0) for r in ev["pairs"]])))


class _Sims:
    """Counts the simulations asked for (memoized ones too: ``evaluate.run_job``)."""

    def __init__(self):
        self.n = 0
        self.cached = 0

    def run(self, job):
        out = run_job(job)
        self.n += 1
        self.cached += bool(out.get("cached"))
        return out


def predict(d, scenario: str, sets: list, keys, sizes, fixed=(), sims: _Sims = None) -> dict:
    """Each member's and the baseline's predicted response on ``scenario`` with ``sets``
    (sizes referred to the first record's baseline, ``fitting.overrides_for``): {"t", "base",
    "members": {key: y}, "profile", "tau", "error"}."""
    sims = sims or _Sims()
    drive = types.SimpleNamespace(scenario_name=scenario, overrides=list(sets))
    sc = load_scenario(scenario, overrides=list(sets))
    dur = float(sc.simulation.duration_s)
    t = np.arange(0.0, dur + 1e-9, 1.0 / RATE_HZ)
    models = {"": tuple(fixed)}
    for k in keys:
        e, loc = E.split_key(k)
        models[k] = tuple(fixed) + ((e, loc, sizes[k]),)
    ys = {}
    for k, m in models.items():
        o = sims.run(Job.make(scenario, overrides_for(drive, m, d.drives[0]), dur, t, CHANNELS,
                              tag=f"next_test {k or 'baseline'}"))
        if "error" in o:
            return {"error": f"{k or 'baseline'}: {o['error']}"}
        ys[k] = o["y"]
    maneuver = sc_maneuver(scenario)
    thr = decide.thresholds(maneuver, dur, d.nuisance, d.calibration)
    return {"t": t, "base": ys.pop(""), "members": ys, "profile": sc.pilot, "tau": thr.excess,
            "threshold_source": thr.source, "duration_s": dur}


def sc_maneuver(scenario: str) -> str:
    """The maneuver a record of ``scenario`` says (a named one's, else the rig's)."""
    for man in MANEUVERS:
        if maneuver_scenario(man) == scenario:
            return man
    return scenario


def evaluate(pred: dict, nuisance: float, lim: Limits = None, prof: Profile = None) -> dict:
    """The distances of a prediction (``predict``) and, for a designed profile, its limits
    (the peak force over every member and the baseline)."""
    masks = compared_masks(pred["t"], pred["profile"])
    vec, spans = signatures(pred["base"], pred["members"], masks)
    out = distances(vec, pred["tau"], nuisance)
    out["spans"] = spans
    out["tau"] = pred["tau"]
    forces = [np.max(np.abs(y["pedal_force_N"])) for y in
              list(pred["members"].values()) + [pred["base"]] if "pedal_force_N" in y]
    out["peak_force_N"] = float(max(forces)) if forces else None
    if prof is not None and lim is not None:
        out["violations"] = check_limits(prof, lim, out["peak_force_N"])
    return out


def on_flown(d, keys, sizes) -> dict:
    """The distances of the members on the records flown, from the diagnosis' own fits (no run):
    each member's outputs at its fitted size against the baseline's."""
    outs = {}
    for info in d.rounds:
        for k, r in info.get("results", {}).items():
            if k in keys and k not in outs and r.get("outputs") is not None:
                outs[k] = r["outputs"]
    if len(outs) < len(keys):
        return None
    vec = {k: [] for k in keys}
    for ci, p in enumerate(d.problems):
        base = d.base_outputs[ci]["y"]
        for k in keys:
            parts = []
            for c in p.channels:
                m = p.masks[c]
                s = calibrated_part((np.asarray(outs[k][ci]["y"][c]) - np.asarray(base[c]))[m],
                                    np.asarray(base[c])[m])
                parts.append(s / (p.spans[c] * math.sqrt(max(m.sum(), 1))
                                  * math.sqrt(len(p.channels))))
            vec[k].append(np.concatenate(parts) / math.sqrt(len(d.problems)))
    vec = {k: np.concatenate(v) for k, v in vec.items()}
    out = distances(vec, float(np.mean(d.excess_threshold)), d.nuisance)
    out["records"] = [r.path for r in d.records]
    return out


def rig_scenario_text(prof: Profile) -> str:
    """The bare scenario file of a profile on the rig (``base: ground``)."""
    ts, xs = prof.knots()
    return (f"base: {RIG}\npilot: !PedalPositionProfile\n"
            f"  times_s: [{', '.join(repr(v) for v in ts)}]\n"
            f"  positions_m: [{', '.join(repr(v) for v in xs)}]\n"
            f"  release_time_s: {prof.release_s!r}\n"
            f"simulation: {{duration_s: {prof.duration_s!r}}}\n")


def clean_check(d, prof: Profile, seeds=CHECK_SEEDS, sims: _Sims = None) -> dict:
    """Records of a clean unit flying ``prof`` (synth at the assumed nuisance, seeds ``seeds``,
    in a temporary folder removed after), each driven by its measured input as diagnose drives
    it (``driving.drive``): the baseline's excess in the rig's thresholds, and whether every
    one stays within 1 (module doc, 4)."""
    import tempfile
    sims = sims or _Sims()
    out = []
    with tempfile.TemporaryDirectory(prefix="yaw-drake-next-test-") as tmp:
        f = outputs.write_text(tmp, "profile.yaml", rig_scenario_text(prof))
        for seed in seeds:
            path, _ = synth(str(f), Path(tmp) / f"clean_{seed}.csv", perturb=d.nuisance,
                            seed=seed)
            sims.n += 1
            rec = measured.read(path, warn=False)
            drv = driving.drive(rec)
            thr = decide.thresholds(RIG, float(rec.t[-1]), d.nuisance, d.calibration)
            p = Problem.make(rec, drv, thr.nuisance)
            o = sims.run(Job.make(drv.scenario_name, drv.overrides, drv.duration_s, p.t,
                                  tuple(p.channels), tag="next_test clean check"))
            out.append(math.inf if "error" in o else p.excess(p.residuals(o["y"])) / thr.excess)
    return {"seeds": list(seeds), "excess_thresholds": out,
            "ok": bool(all(e <= 1.0 for e in out))}


# ---------------------------------------------------------------------------
# 2. the designed input
def design(d, keys, sizes, fixed=(), budget: int = BUDGET, lim: Limits = None,
           check_seeds=CHECK_SEEDS) -> dict:
    """The ground-rig profile that best separates ``keys`` (module doc), at most ``budget``
    simulations: {"profile", "knobs", "evaluation", "evaluations" (each logged), "limits",
    "cost"}."""
    lim = lim or limits()
    sims = _Sims()
    per = len(keys) + 1                     # the members and the rig's baseline
    check_cost = 2 * len(check_seeds)       # the truth and the baseline per seed
    seen, rows = {}, []

    def trial(u, best):
        key = tuple(round(min(max(v, 0.0), 1.0), 4) for v in u)
        if key in seen:
            return seen[key]
        prof = profile_at(key, lim)
        ev = None
        if not check_limits(prof, lim):       # the knobs keep travel and rate inside
            pred = predict(d, RIG, [prof.override(), f"simulation.duration_s={prof.duration_s!r}"],
                           keys, sizes, fixed, sims)
            if "error" not in pred:
                ev = evaluate(pred, d.nuisance, lim, prof)
                ev["prediction"] = pred
        if best is not None and ev is not None and _score(ev) > _score(best):
            if sims.n + check_cost > budget:
                ev["violations"].append("no budget left for its clean check")
            else:
                chk = clean_check(d, prof, check_seeds, sims)
                ev["clean_check"] = chk
                if not chk["ok"]:
                    ev["violations"].append(
                        f"a clean unit's record of it, driven by its measured input, leaves "
                        f"{max(chk['excess_thresholds']):.3g} thresholds")
        seen[key] = ev
        row = {"knobs": list(key), "profile": prof.to_json(),
               "separated_pairs": len(ev["separates"]) if ev else None,
               "min_distance_thresholds": ev["min_distance_thresholds"] if ev else None,
               "min_separation": ev["min_separation"] if ev else None,
               "peak_force_N": ev["peak_force_N"] if ev else None,
               "clean_check": (ev or {}).get("clean_check"),
               "violations": (ev or {}).get("violations", ["outside the limits or failed"]),
               "simulations_so_far": sims.n}
        rows.append(row)
        log.info("next test design %d: level %.1f mm, reversal %.1f mm, rate %.1f mm/s: %s "
                 "pairs of %d separated, smallest distance %s thresholds%s", len(rows),
                 prof.level_m * 1e3, prof.reversal_m * 1e3, prof.rate_m_per_s * 1e3,
                 row["separated_pairs"], len(_pairs(keys)),
                 f"{row['min_distance_thresholds']:.3g}" if ev else "-",
                 f" ({'; '.join(row['violations'])})" if row["violations"] else "")
        return ev

    best_u = start_knobs(lim)
    best = start = trial(best_u, None)   # pedal_release's profile: the rig's threshold is its own
    for step in STEPS:
        improved = True
        while improved and sims.n + per <= budget:
            improved = False
            for i in ORDER:
                for sgn in (1.0, -1.0):
                    v = list(best_u)
                    v[i] = min(max(v[i] + sgn * step, 0.0), 1.0)
                    if abs(v[i] - best_u[i]) < 1e-9 or sims.n + per > budget:
                        continue
                    ev = trial(v, best)
                    if _score(ev) > _score(best):
                        best, best_u, improved = ev, v, True
                        break
                if improved:
                    break
    prof = profile_at(best_u, lim)
    return {"profile": prof, "knobs": best_u, "evaluation": best, "start": start,
            "evaluations": rows,
            "limits": lim, "cost": {"simulations": sims.n, "memoized": sims.cached,
                                    "budget": budget, "per_profile": per,
                                    "per_clean_check": check_cost}}


# ---------------------------------------------------------------------------
def build(d, rep: dict, design_mode: str = "auto", budget: int = BUDGET) -> dict:
    """``report.json`` ``next_test`` of the diagnosis ``d`` with its report ``rep`` so far
    (module doc); None when no named or partial effect leaves a set of more than one.
    ``design_mode``: auto (design when no named maneuver separates the whole set), always,
    never."""
    entries = [e for e in rep.get("missing_effects", []) + rep.get("partial_effects", [])
               if len(members(e)) > 1]
    if not entries:
        return None
    entry = entries[0]
    keys = members(entry)
    sizes = member_sizes(d, entry, keys)
    fixed = tuple(m for m in d.model if E.key_of(*m[:2]) != entry["key"])
    flown = {r.metadata.get("maneuver") for r in d.records}
    table = maneuver_table(keys, d.calibration)
    man = choose_maneuver(keys, d.calibration, flown)
    n_pairs = len(_pairs(keys))
    out = {"kind": None, "maneuver": None, "scenario_file": None, "plot": None,
           "members": keys, "sizes": sizes, "fixed": [E.key_of(*m[:2]) for m in fixed],
           "separates": [], "inseparable": [], "min_distance_thresholds": None,
           "reason": "", "cost": {"simulations": 0}, "maneuvers": table,
           "on_flown_records": None, "design": None}
    flown_ev = on_flown(d, keys, sizes)
    if flown_ev is not None:
        out["on_flown_records"] = _public(flown_ev)
    sims = 0
    man_ev = None
    if man is not None and (len(man["separates"]) == n_pairs or design_mode == "never"):
        counter = _Sims()           # the maneuver's own prediction, for its distances
        pred = predict(d, maneuver_scenario(man["maneuver"]), [], keys, sizes, fixed, counter)
        sims += counter.n
        if "error" not in pred:
            man_ev = evaluate(pred, d.nuisance)
    des = None
    if design_mode == "always" or (design_mode == "auto" and
                                   (man is None or len(man["separates"]) < n_pairs)):
        des = design(d, keys, sizes, fixed, budget)
        sims += des["cost"]["simulations"]
    des_ev = des["evaluation"] if des else None
    if man_ev is None and des is not None and man is not None and \
            man["maneuver"] == "pedal_release":
        man_ev = des["start"]       # pedal_release's own schedule on the same rig
    # the search kept its start, pedal_release's own schedule, and that was flown: nothing new
    flown_start = des is not None and des_ev is des["start"] and "pedal_release" in flown
    use_design = des_ev is not None and not des_ev.get("violations") and not flown_start and (
        man is None or len(des_ev["separates"]) > len(man["separates"]))
    if use_design:
        out.update({"kind": "designed", "separates": des_ev["separates"],
                    "inseparable": des_ev["inseparable"],
                    "min_distance_thresholds": des_ev["min_distance_thresholds"]})
        left = (f"; {_pair_text(des_ev['inseparable'])} stay within what the nuisance may "
                f"leave on every profile tried" if des_ev["inseparable"] else "")
        out["reason"] = (
            f"{_man_text(man, n_pairs)}; a pedal position profile on the ground rig separates "
            f"{len(des_ev['separates'])} of {n_pairs} at the fitted sizes (smallest distance "
            f"{des_ev['min_distance_thresholds']:.3g} detection thresholds){left}")
    elif man is not None:
        out.update({"kind": "maneuver", "maneuver": man["maneuver"],
                    "separates": man["separates"], "inseparable": man["inseparable"]})
        if man_ev is not None:
            out["min_distance_thresholds"] = man_ev["min_distance_thresholds"]
            out["predicted"] = _public(man_ev)
        out["reason"] = (f"{man['maneuver']}'s calibrated isolability separates "
                         f"{len(man['separates'])} of {n_pairs} pairs of the set"
                         + (f" (not {_pair_text(man['inseparable'])})" if man["inseparable"]
                            else "")
                         + ("" if des_ev is None else
                            f"; the designed ground test separates "
                            f"{len(des_ev['separates'])}, no more"))
    else:
        out.update({"kind": None, "reason": (
            "no named maneuver not flown yet separates a pair of the set with every member "
            "detectable, and no designed profile within the limits does better than "
            + ("pedal_release, flown already" if flown_start else "none"))})
    if des is not None:
        out["design"] = {"profile": des["profile"].to_json(), "knobs": des["knobs"],
                         "limits": des["limits"].to_json(),
                         "evaluation": _public(des_ev) if des_ev else None,
                         "evaluations": des["evaluations"], "cost": des["cost"],
                         "scenario_file": None, "plot": None}
    # the contract (docs/interfaces.md): "separates" the keys it tells apart, "why" in words;
    # the pairs under "separated_pairs" (and "inseparable")
    out["separated_pairs"] = [list(p) for p in out["separates"]]
    out["separates"] = sorted({k for p in out["separated_pairs"] for k in p})
    out["why"] = out["reason"]
    out["cost"] = {"simulations": sims,
                   "note": "runs of the members and a baseline for the next test (memoized runs "
                           "counted too), on top of the diagnosis' model_runs"}
    log.info("next test: %s %s (%d simulations)", out["kind"],
             out["maneuver"] or ("ground rig profile" if out["kind"] == "designed" else ""),
             sims)
    return out


def _public(ev: dict) -> dict:
    return {k: v for k, v in ev.items() if k not in ("prediction",)}


def _pair_text(pairs) -> str:
    return ", ".join(f"{a} | {b}" for a, b in pairs)


def _man_text(man, n_pairs) -> str:
    if man is None:
        return "no named maneuver has every member of the set detectable"
    return (f"the best named maneuver, {man['maneuver']}, separates {len(man['separates'])} of "
            f"{n_pairs} pairs of the set (calibrated isolability)")


# ---------------------------------------------------------------------------
# 3. the files
def write(d, rep: dict, out) -> list:
    """The designed test's scenario file and plot into ``out`` (``SCENARIO_NAME``,
    ``PLOT_NAME``; ``runtime.outputs``) when a design was made; their paths into
    ``rep["next_test"]``. Returns the paths written. The members' predicted responses for the
    plot are the design's runs again (memoized: ``evaluate.run_job``)."""
    nt = rep.get("next_test")
    if not nt or not (nt.get("design") or {}).get("evaluation"):
        return []
    out = Path(out)
    dj = nt["design"]
    prof = Profile(dj["profile"]["level_m"], dj["profile"]["reversal_m"],
                   dj["profile"]["rate_m_per_s"])
    lim = Limits(**dj["limits"])
    fixed = tuple(m for m in d.model if E.key_of(*m[:2]) in nt.get("fixed", []))
    pred = predict(d, RIG, [prof.override(), f"simulation.duration_s={prof.duration_s!r}"],
                   nt["members"], nt["sizes"], fixed)
    des = {"profile": prof, "limits": lim, "evaluation": dict(dj["evaluation"])}
    yaml_path = outputs.write_text(out, SCENARIO_NAME, scenario_file_text(d, nt, des))
    paths = [yaml_path]
    if "error" not in pred:
        des["evaluation"]["prediction"] = pred
        paths.append(plot(des, nt, out / PLOT_NAME))
        dj["plot"] = str(paths[-1])
    dj["scenario_file"] = str(yaml_path)
    if nt["kind"] == "designed":
        nt["scenario_file"] = dj["scenario_file"]
        nt["maneuver"] = SCENARIO_NAME      # what synth --maneuver takes (relative to --out)
        nt["plot"] = dj["plot"]
    return paths


def scenario_file_text(d, nt: dict, des: dict) -> str:
    """The designed test as a scenario file (``base: ground``) with the crew's comments."""
    p, lim, ev = des["profile"], des["limits"], des["evaluation"]
    ts, xs = p.knots()
    recs = ", ".join(Path(r.path).name for r in d.records)
    steps = []
    prev = (0.0, 0.0)
    for t, x in zip(ts[1:], xs[1:]):
        if abs(x - prev[1]) > 1e-12:
            steps.append(f"#   {prev[0]:6.3f} -> {t:6.3f} s: move the pedal from "
                         f"{prev[1] * 1e3:+.1f} to {x * 1e3:+.1f} mm ({x / INCH:+.2f} in) "
                         f"at a steady "
                         f"{abs(x - prev[1]) / (t - prev[0]) * 1e3:.1f} mm/s")
        else:
            steps.append(f"#   {prev[0]:6.3f} -> {t:6.3f} s: hold at {x * 1e3:+.1f} mm")
        prev = (t, x)
    steps.append(f"#   {p.release_s:6.3f} s: let go of the pedal (leg force off within 5 ms); "
                 f"record on to {p.duration_s:.3f} s")
    sep = ", ".join(f"{a} | {b}" for a, b in ev["separates"]) or "none"
    insep = ", ".join(f"{a} | {b}" for a, b in ev["inseparable"]) or "none"
    lines = [
        "# yaw-drake next test: a designed pedal POSITION profile on the ground rig",
        f"# (suggested by diagnose of {recs}: {nt['reason']}).",
        "#",
        "# What to do: aircraft on the ground, hydraulics on, no airload, yaw damper off. Drive",
        "# the left pedal (positive pushes it forward) with the rig's position actuator along",
        "# the straight lines between the knots below, then let go of it:",
        *steps,
        "# Record pedal force, pedal position, rudder angle and PCU piston travel at >= 200 Hz;",
        "# write the record with '# maneuver: ground' (docs/measured-data.md) and diagnose it",
        f"# together with {recs}.",
        "#",
        "# Limits (do not exceed):",
        *[f"#   {k}: {v}" for k, v in lim.sources.items()],
        f"#   predicted here: travel {max(abs(x) for x in xs) * 1e3:.1f} mm, rate "
        f"{p.rate_m_per_s * 1e3:.1f} mm/s, peak pedal force {ev['peak_force_N']:.0f} N",
        "#",
        "# Predicted (each member at its fitted size): pairs separated: " + sep,
        "#   not separated: " + insep,
        f"#   smallest distance {ev['min_distance_thresholds']:.3g} detection thresholds "
        f"(ground rig, {ev['tau']:.3g})",
        "# In the model: yaw-drake synth --maneuver next_test.yaml -o next_test.csv",
        "base: ground",
        "description: >",
        f"  Next test designed by yaw-drake diagnose of {recs}: pedal to "
        f"{p.level_m * 1e3:.1f} mm at {p.rate_m_per_s * 1e3:.1f} mm/s"
        + (f", reversed by {p.reversal_m * 1e3:.1f} mm and back" if p.reversal_m > 0 else "")
        + f", each level held {HOLD_S:g} s, let go at {p.release_s:g} s.",
        "pilot: !PedalPositionProfile",
        "  times_s: [" + ", ".join(repr(v) for v in ts) + "]",
        "  positions_m: [" + ", ".join(repr(v) for v in xs) + "]",
        f"  release_time_s: {p.release_s!r}",
        f"simulation: {{duration_s: {p.duration_s!r}}}",
        ""]
    return "\n".join(lines)


def plot(des: dict, nt: dict, path):
    """The profile and each member's predicted pedal force and rudder (engineering axes)."""
    ev = des["evaluation"]
    pred = ev["prediction"]
    p, lim = des["profile"], des["limits"]
    t = pred["t"]
    ts, xs = p.knots()
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.2), sharex=True)
    ax = axes[0]
    ax.plot(ts, np.asarray(xs) * 1e3, "k-o", ms=3, lw=1.2, label="reference (rig leg)")
    if "pedal_pos_m" in pred["base"]:
        ax.plot(t, np.asarray(pred["base"]["pedal_pos_m"]) * 1e3, "-", color="0.6", lw=0.8,
                label="pedal, baseline model")
    for v in (-lim.travel_m, lim.travel_m):
        ax.axhline(v * 1e3, color="tab:red", lw=0.6, ls=":")
    ax.axvline(p.release_s, color="k", lw=0.6, ls="--")
    ax.set_ylabel("pedal position (mm)")
    what = ("the next test" if nt.get("kind") == "designed" else
            f"an option (the next test is {nt.get('maneuver') or 'none'})")
    ax.set_title(f"designed ground-rig test, {what}: {len(ev['separates'])} of "
                 f"{len(ev['pairs'])} pairs separated; let go at {p.release_s:.2f} s", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    for ax, c, unit, label in ((axes[1], "pedal_force_N", 1.0, "pedal force (N)"),
                               (axes[2], "rudder_deg", 1.0, "rudder (deg)")):
        if c in pred["base"]:
            ax.plot(t, np.asarray(pred["base"][c]) * unit, "-", color="0.6", lw=0.8,
                    label="baseline")
        for k, y in pred["members"].items():
            if c in y:
                ax.plot(t, np.asarray(y[c]) * unit, "-", lw=0.9,
                        label=f"{k} {nt['sizes'][k]:.3g} {E.EFFECTS[E.split_key(k)[0]].size_unit}")
        ax.axvline(p.release_s, color="k", lw=0.6, ls="--")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[1].axhline(lim.force_N, color="tab:red", lw=0.6, ls=":")
    axes[1].axhline(-lim.force_N, color="tab:red", lw=0.6, ls=":")
    axes[1].legend(fontsize=6, loc="best")
    axes[0].grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)  (dashed: the pedal let go; dotted: the rig's limits)")
    return save(fig, path)
