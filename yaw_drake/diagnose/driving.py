"""A record -> the baseline scenario, driven by the record's inputs under its test conditions.

The maneuver (metadata ``maneuver``) names the scenario; ``flight_case``, ``yaw_damper`` and
``turbulence`` switch it as the record says. ``ground`` and ``flight`` (``GENERIC``) are rigs
with no schedule of their own: the measured pilot input alone drives them. The pilot input
comes from the record:

* the input channel is the one the maneuver's scenario drives (``pedal_pos_m`` for a
  position-driven rig, ``pedal_force_N`` for a pilot force), else the other one: for ``ground``
  (a rig's leg) the pedal position where it is measured, else the force; for ``flight`` (a
  pilot's foot) the force, else the position;
* the timing comes from the record (``timing``): release instants, holds and reversals are
  detected in the measured signals. A position-driven rig is released at the detected release;
  the named maneuver's schedule is the default only where the record shows no release, or one
  within the detection's resolution of the schedule's (``RELEASE_AGREES_S``);
* the measured input is checked against the maneuver's commanded profile (with the release
  found above): a least-squares scale and bias (a sensor's calibration) and the remaining RMS.
  Where it agrees within its noise (``commanded``), the commanded profile is the input: the
  measured input denoised. Where it does not (another test, a shifted timing, a lagging
  sensor), or the maneuver has no schedule, the measured input itself, smoothed
  (Savitzky-Golay, on its own valid samples) and simplified to a piecewise-linear profile
  within its noise (Ramer-Douglas-Peucker), drives the model (``measured``). For a
  position-driven rig the reference is the measured pedal position plus the rig leg's
  deflection, reconstructed from the measured force (c e' + k e = F), so that the model's pedal
  follows the measured one; a measured ``aileron_deg`` drives the aircraft's aileron
  (``AileronProfile``) where the scenario flies;
* only valid samples are compared (the reader's ``valid``: dropouts, spikes and a slower
  channel's unsampled times are out). A gap in a driving input longer than the input's
  smoothing window is bridged by the profile's straight line for driving only, and every
  output is left out over the gap and for ``SETTLE_S`` after it (the model ran on an input the
  record does not have); samples within ``DRIVE_TRANSIENT_S`` of a corner of a position
  reference (the leg's own damping transient, ~10 ms) are left out of every residual; the
  driving channel is compared only where it is free (after a release).
"""
from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from ..model import measured
from ..model.config import load_scenario
from ..model.simulate import run
from ..errors import InputError
from ..systems.pilot import PedalForceProfile, PedalPositionProfile
from ..systems.turbulence import VonKarmanLateral
from ..systems.yaw_damper import NoYawDamper, YawDamper
from . import timing as T
from .evaluate import Job, run_job
from .decide import PROXY
from .timing import noise_sigma, simplify, span   # noqa: F401 (this module's API since before)

DRIVE_TRANSIENT_S = 0.03     # s around a corner of a position reference (leg time constant ~10 ms)
CONSISTENT_SCALE = 0.10      # |scale - 1| a commanded input may differ by (sensor calibration)
GENERIC = ("ground", "flight")   # maneuvers with no schedule: the measured pilot input drives
# s, outputs left out after a bridged input gap: on the ground rig, the slowest free motion, the
# pedal's return after a release, settles in ~0.3 s (pedal_release_one_third: 1.5 -> 1.8 s); in
# flight the Dutch roll (2.2 rad/s in the yaw_kick case: a 2.9 s period) carries an input error
# on for about a period
SETTLE_S = {"ground": 0.3, "flight": 3.0}
BRIDGED_S = T.SMOOTH_S       # s, an input gap no longer than the smoothing window is bridged
                             # without leaving outputs out (the smoothing averages over as much)
# s, a detected release this close to the schedule's keeps the schedule's instant: the
# detection's resolution on a 200 Hz record with a sample on the fall (0.1 ms on synth records),
# or its own interval where no sample is on the fall, whichever is larger
RELEASE_AGREES_S = 1e-3


@dc.dataclass
class Drive:
    """How the baseline runs a record."""
    scenario_name: str
    overrides: list              # --set strings: conditions and input profile
    input_channel: str
    mode: str                    # "commanded" | "measured"
    note: str
    duration_s: float
    outputs: list                # compared channels
    masks: dict                  # channel -> bool array over the record's samples
    knots: int = 0               # knots of the input profile
    timing: dict = dc.field(default_factory=dict)   # the record's timing (``timing_of``):
    # release_s (None: never released), release_source, schedule_release_s, releases, holds,
    # reversals, input_gaps, settle_s; times in s from the record's first sample

    def scenario(self, extra=()):
        return load_scenario(self.scenario_name, overrides=list(self.overrides) + list(extra))


def conditions(sc, meta: dict, where: str) -> list:
    """--set strings that put the record's test conditions onto scenario ``sc``."""
    out = []
    case = meta.get("flight_case")
    flight = sc.flight_case
    if case and case != sc.flight_case:
        out.append(f"flight_case={case}")
        flight = case
        if case == "ground":
            out += ["yaw_damper=!NoYawDamper {}", "turbulence=!NoTurbulence {}",
                    "accelerations=!NoGravity {}"]
    yd = meta.get("yaw_damper")
    if yd and flight != "ground":
        on = isinstance(sc.yaw_damper, YawDamper) and sc.yaw_damper.enabled
        if yd == "off" and on:
            out.append("yaw_damper.enabled=false")
        elif yd == "on" and not on:
            out.append("yaw_damper=!YawDamper {}" if isinstance(sc.yaw_damper, NoYawDamper)
                       else "yaw_damper.enabled=true")
    tb = meta.get("turbulence")
    if tb and flight != "ground":
        on = isinstance(sc.turbulence, VonKarmanLateral) and sc.turbulence.sigma_m_per_s > 0
        if tb == "off" and on:
            out.append("turbulence=!NoTurbulence {}")
        elif tb == "on" and not on:
            out.append("turbulence=!VonKarmanLateral {}")
    return out


def _leg_deflection(t, force, p: PedalPositionProfile, x=None):
    """e(t) with c e' + k e = F (the rig leg's deflection that carries the measured force).

    Its initial value: with the measured pedal position ``x``, the one for which the reference
    x + e is a straight line over the first 5 leg time constants (the homogeneous solution
    exp(-t / tau) fitted with the line: a record starting at rest has none, one starting on a
    held force has F/k); else F/k (a force held at the start)."""
    k = p.leg_stiffness_N_per_m
    tau = p.leg_damping_N_s_per_m / k
    e = np.zeros_like(force)
    for i in range(1, len(t)):
        a = math.exp(-(t[i] - t[i - 1]) / tau) if tau > 0 else 0.0
        e[i] = a * e[i - 1] + (1.0 - a) * force[i] / k
    g = np.exp(-(t - t[0]) / tau) if tau > 0 else (t == t[0]).astype(float)
    e0 = force[0] / k
    if x is not None and tau > 0:
        w = (t - t[0] <= 5.0 * tau) & np.isfinite(x)
        if w.sum() >= 4:
            A = np.column_stack([np.ones(w.sum()), t[w] - t[0], -g[w]])
            e0 = float(np.linalg.lstsq(A, x[w] + e[w], rcond=None)[0][2])
    return e + e0 * g


def _fit_scale_bias(y, c):
    A = np.column_stack([c, np.ones_like(c)])
    (a, b), *_ = np.linalg.lstsq(A, y, rcond=None)
    return float(a), float(b), float(np.sqrt(np.mean((y - a * c - b) ** 2)))


def drive(rec: measured.MeasuredData, mode: str = "auto") -> Drive:
    """The baseline of ``rec`` (module doc). ``mode``: auto, commanded or measured."""
    where = rec.path
    maneuver = rec.metadata.get("maneuver")
    if not maneuver:
        raise InputError(f"{where}: row 1", "no '# maneuver:' metadata line: the workflow needs "
                                            "the maneuver (it names the test and its scenario)")
    name = measured.maneuver_scenario(maneuver)
    base = load_scenario(name)
    sets = conditions(base, rec.metadata, where)
    generic = maneuver in GENERIC
    prof = base.pilot
    leg = _leg(prof)
    t = np.asarray(rec.t, float)
    if abs(float(t[0])) > 1e-9:       # the schedule's times (a release instant) start at 0
        raise InputError(f"{where}: column t_s", f"the record's time starts at {t[0]:.9g} s, "
                                                 f"not 0 (measured.read gives t - t0)")
    duration = float(t[-1])
    valid = {c: T.valid_mask(rec, c) for c in rec.channels}
    usable = [c for c in rec.inputs if valid[c].sum() >= 5]
    if not usable:
        raise InputError(f"{where}: column {rec.inputs[0]}", "fewer than 5 valid samples of the "
                                                             "input: nothing to drive the model")
    if generic:
        if mode == "commanded":
            raise InputError(f"{where}: row 1", f"--input commanded needs a maneuver's schedule: "
                                                f"'{maneuver}' has none (measured or auto)")
        # the rig's own kind of input first: the ground rig's leg takes the pedal position
        # (until a release), the flight rig's pilot a force (a pedal moved by a foot's force
        # is no piecewise-linear path: through the stiff leg, a 0.05 mm misfit is 10 N; a
        # clean flight record's baseline measured 4.1 thresholds driven by its position, 1.6
        # by its force)
        order = (("pedal_force_N", "pedal_pos_m") if isinstance(prof, PedalForceProfile)
                 else ("pedal_pos_m", "pedal_force_N"))
        want = order[0] if order[0] in usable else order[1]
    else:
        want = "pedal_pos_m" if isinstance(prof, PedalPositionProfile) else "pedal_force_N"
    channel = want if want in usable else usable[0]
    flying = (rec.metadata.get("flight_case") or base.flight_case) != "ground"
    settle = SETTLE_S["flight" if flying else "ground"]
    tim = timing_of(rec, valid, channel, prof, generic)
    release = tim["release_s"] if tim["release_s"] is not None else math.inf
    y = np.asarray(rec[channel], float)
    vy = valid[channel]
    sig = noise_sigma(y, vy, t)
    force = _force_on_grid(rec, valid)
    if channel == want and not generic:
        cmd = _commanded(t, prof)
        free = vy & (t < release - 1e-9)
        if free.sum() < 2:
            raise InputError(f"{where}: column t_s", f"fewer than 2 samples before the "
                                                     f"maneuver's release at {release:g} s: its "
                                                     f"command cannot be checked")
        meas = y
        if channel == "pedal_pos_m" and force is not None:
            meas = y + _leg_deflection(t, force, prof, y)
        a, b, rms = _fit_scale_bias(meas[free], cmd[free])
        sp = span(cmd[free]) or 1.0
        tol = 4.0 * sig + 0.003 * sp
        agrees = abs(a - 1.0) <= CONSISTENT_SCALE and abs(b) <= 0.05 * sp and rms <= tol
        note = (f"measured {channel} against the maneuver's command: scale {a:.4f}, bias "
                f"{b:.3g}, remaining RMS {rms:.3g} (tolerance {tol:.3g})")
    elif generic:
        agrees = False
        note = (f"'{maneuver}' has no schedule: driven by the measured {channel}; thresholds "
                f"calibrated on {PROXY[maneuver]} records relabelled '{maneuver}'")
    else:
        agrees = False
        note = f"the maneuver drives {want}, which the record lacks: driven by {channel}"
    use_cmd = (mode == "commanded") or (mode == "auto" and agrees)
    if mode == "commanded" and channel != want:
        raise InputError(f"{where}: column {want}", "--input commanded needs the maneuver's own "
                                                     "input channel")
    knots = 0
    rel = release if math.isfinite(release) else None
    if use_cmd:
        mode_used = "commanded"
        knots = len(prof.times_s)
        if channel == "pedal_pos_m" and rel is not None and rel != prof.release_time_s:
            sets.append(f"pilot.release_time_s={rel!r}")
    else:
        mode_used = "measured"
        ys = T.smooth(t, y, vy)
        holds = [(h["t0_s"], h["t1_s"]) for h in tim["holds"] if h["channel"] == channel]
        if channel == "pedal_pos_m":
            es, er = ((_leg_deflection(t, _force_on_grid(rec, valid, smoothed=True), leg, y),
                       _leg_deflection(t, force, leg, y)) if force is not None else (0.0, 0.0))
            ref, raw = ys + es, y + er
            keep = vy & (t < release - 1e-9)
            fit = ~_leg_transients(rec, valid, force, er, leg)[keep] if force is not None \
                else None
            tt, yy = profile(t[keep], raw[keep], ref[keep],
                             3.0 * sig + 1e-4 * (span(ref, vy) or 1.0), holds, sig, fit)
            knots = len(tt)
            sets.append("pilot=!PedalPositionProfile " + _flow(tt, yy, "positions_m", rel, leg))
        else:
            tt, yy = profile(t[vy], y[vy], ys[vy], 3.0 * sig + 1e-4 * (span(ys, vy) or 1.0),
                             holds, sig)
            knots = len(tt)
            sets.append("pilot=!PedalForceProfile " + _flow(tt, yy, "forces_N"))
    found = tim["releases"]
    if (rel is not None and tim["release_source"] == "detected"
            and found[0]["resolution_s"] > RELEASE_AGREES_S):
        new = _release_by_model(name, sets, duration, rec, valid, rel, found[0]["resolution_s"])
        if new is not None and new != rel:
            release = rel = new
            tim["release_s"] = rel
            tim["release_source"] = (f"detected within +-{found[0]['resolution_s'] * 1e3:.1f} ms "
                                     f"by the force, placed by the pedal's fall")
            sets[-1] = (f"pilot.release_time_s={rel!r}" if use_cmd else
                        "pilot=!PedalPositionProfile " + _flow(tt, yy, "positions_m", rel, leg))
    drivers = [(channel, release if channel == "pedal_pos_m" else duration)]
    if channel == "pedal_pos_m" and "pedal_force_N" in rec.channels:
        drivers.append(("pedal_force_N", release))     # the leg's deflection, before the release
    aileron_note = ""
    if "aileron_deg" in rec.channels:
        ok = valid["aileron_deg"].sum() >= 5
        if ok and flying and hasattr(base, "aileron"):
            ya = np.asarray(rec["aileron_deg"], float)
            va = valid["aileron_deg"]
            sa = T.smooth(t, ya, va)
            ah = [(h["t0_s"], h["t1_s"]) for h in tim["holds"] if h["channel"] == "aileron_deg"]
            sga = noise_sigma(ya, va, t)
            ta, aa = profile(t[va], ya[va], sa[va], 3.0 * sga + 1e-4 * (span(sa, va) or 1.0), ah,
                             sga)
            sets.append("aileron=!AileronProfile " + _flow(ta, np.radians(aa), "angles_rad"))
            drivers.append(("aileron_deg", duration))
            aileron_note = f"; aileron_deg drives the aileron ({len(ta)} knots)"
        else:
            aileron_note = ("; aileron_deg measured, not driven: "
                            + ("the rig does not fly" if not flying else
                               "too few valid samples" if not ok else
                               "the model has no aileron input"))
    # residual masks: valid samples; the driving channel where it is forced; a position
    # reference's corners; outputs over a bridged input gap and its settling time
    masks = {c: valid[c].copy() for c in rec.channels}
    if "aileron_deg" in masks:
        masks["aileron_deg"][:] = False          # an input, never an output of the model
    if channel == "pedal_pos_m":
        masks[channel] &= t >= release
        if "pedal_force_N" in masks and math.isfinite(release):
            masks["pedal_force_N"] &= t < release
        if use_cmd:
            ts, ys_ = prof.times_s, prof.positions_m
        else:
            ts, ys_ = tt, yy
        fspan = span(rec["pedal_force_N"], valid["pedal_force_N"]) \
            if "pedal_force_N" in rec.channels else 100.0
        corners = _corners(ts, ys_, release, leg, fspan)
        for tc in corners:
            near = np.abs(t - tc) < DRIVE_TRANSIENT_S
            for c in masks:
                masks[c] &= ~near
    else:
        masks[channel][:] = False
    input_gaps = []
    for c, t_end in drivers:
        for g0, g1 in T.gaps(t, valid[c], float(t[0]), min(t_end, duration)):
            if g1 - g0 <= BRIDGED_S + 1e-12:
                continue
            out = (t > g0) & (t < g1 + settle)
            for m in masks.values():
                m &= ~out
            input_gaps.append({"channel": c, "t0_s": g0, "t1_s": g1,
                               "masked_until_s": min(g1 + settle, duration)})
    tim["input_gaps"] = input_gaps
    tim["settle_s"] = settle
    outputs = [c for c in rec.channels if masks[c].sum() >= 10]
    if not outputs:
        raise InputError(f"{where}: row 1", f"no output channel to compare: the record has only "
                                            f"its input {channel}")
    note += "; " + _timing_note(tim) + aileron_note
    return Drive(name, sets, channel, mode_used, note, duration, outputs, masks, knots, tim)


def profile(tv, raw, smoothed, tol: float, holds=(), sigma: float = None, fit=None) -> tuple:
    """(knot times, values) of the piecewise-linear profile of a measured input on its valid
    samples ``tv``: the fit of ``timing.fit_knots`` (knots of the ``smoothed`` input's
    simplification within ``tol``, dropped where the ``raw`` samples do not need them and
    moved to where they fit best; noise ``sigma``, default ``tol`` / 3) against the raw
    samples where ``fit`` (default all), with knots at each hold's ends and none inside it: a
    corner's shape sets the state a friction is left in (a pedal_release ramp ended over 20 ms
    instead of at once leaves 6 N more at the hold). Values fitted to the raw samples by least
    squares (a continuous piecewise-linear regression: each value averages the noise of every
    sample its segments cover), each hold one level (a held input is flat: a reference
    drifting by its noise would move a pedal held in friction)."""
    tv, raw = np.asarray(tv, float), np.asarray(raw, float)
    if len(tv) < 2:
        return tv, raw
    sigma = tol / 3.0 if sigma is None else sigma
    holds = [(max(h0, tv[0]), min(h1, tv[-1])) for h0, h1 in holds if h1 > tv[0] and h0 < tv[-1]]
    fit = np.ones(len(tv), bool) if fit is None else np.asarray(fit, bool)
    if fit.sum() < 2:
        fit = np.ones(len(tv), bool)
    ends = sorted({round(float(x), 9) for h in holds for x in h})
    kt, keep = T.fit_knots(tv, raw, smoothed, tol, sigma, ends, holds, fit)
    if len(kt) < 2:
        return tv[[0, -1]], raw[[0, -1]]
    held = list(np.flatnonzero(keep))     # the hold ends' knots, in the order of ``ends``
    ties, tied = [], set()
    for h0, h1 in holds:                  # a hold sharing an end with the one before: not tied
        i0, i1 = ends.index(round(float(h0), 9)), ends.index(round(float(h1), 9))
        if i0 not in tied and len(held) == len(ends):
            ties.append((held[i0], held[i1]))
            tied |= {i0, i1}
    return kt, T.knot_values(tv[fit], raw[fit], kt, ties)


def timing_of(rec, valid: dict, channel: str, prof, generic: bool) -> dict:
    """The record's timing (``timing``) and the release the baseline uses: the first detected
    release where the pedal position drives (the schedule's where none is detected, or where
    the detected one is within max(``RELEASE_AGREES_S``, the detection's own interval) of it);
    holds and reversals of the driving channel (until the release) and of the aileron."""
    t = np.asarray(rec.t, float)
    leg = _leg(prof)
    sched = (getattr(prof, "release_time_s", math.inf)
             if isinstance(prof, PedalPositionProfile) and not generic else math.inf)
    found = []
    if "pedal_force_N" in rec.channels:
        pos = rec.channels.get("pedal_pos_m")
        found = T.releases(t, rec["pedal_force_N"], valid["pedal_force_N"], pos,
                           valid.get("pedal_pos_m"), leg.release_ramp_s)
    release, source = math.inf, "none"
    if channel != "pedal_pos_m":
        source = "not used: a force drives the pedal" if found else "none"
    elif found:
        first = found[0]
        if math.isfinite(sched) and abs(first["t_s"] - sched) <= max(RELEASE_AGREES_S,
                                                                      first["resolution_s"]):
            release, source = sched, "schedule (the record agrees)"
        else:
            release, source = round(first["t_s"], 6), "detected"
    elif math.isfinite(sched):
        release, source = sched, "schedule (no release in the record)"
    until = release if channel == "pedal_pos_m" else math.inf
    holds, revs = T.shape(t, rec[channel], valid[channel], until, channel)
    if "aileron_deg" in rec.channels:
        h, r = T.shape(t, rec["aileron_deg"], valid["aileron_deg"], math.inf, "aileron_deg")
        holds, revs = holds + h, revs + r
    return {"release_s": release if math.isfinite(release) else None, "release_source": source,
            "schedule_release_s": sched if math.isfinite(sched) else None,
            "releases": found, "holds": holds, "reversals": revs}


def _timing_note(tim: dict) -> str:
    rel, src, found = tim["release_s"], tim["release_source"], tim["releases"]
    sched = tim["schedule_release_s"]
    if rel is None:
        text = "no release" + (f" ({src}: detected at {found[0]['t_s']:.4f} s)" if found else "")
    else:
        text = f"release at {rel:.4f} s: {src}"
        if found and src.startswith("schedule"):
            text += f", detected at {found[0]['t_s']:.4f} s"
        elif sched is not None and not src.startswith("schedule"):
            text += f"; the schedule's {sched:g} s not used"
    if len(found) > 1:
        later = ", ".join(f"{r['t_s']:.3f}" for r in found[1:])
        text += f"; later releases at {later} s not modelled (the rig stays released)"
    text += f"; {len(tim['holds'])} holds, {len(tim['reversals'])} reversals"
    if tim.get("input_gaps"):
        text += (f"; {len(tim['input_gaps'])} input gaps bridged for driving, outputs left out "
                 f"over them and {tim['settle_s']:g} s after")
    return text


def _release_by_model(name, sets, duration, rec, valid, release, res):
    """The release instant within ``release`` +- ``res`` (where the force's samples leave that
    much) at which the model's pedal falls as the measured one does: the baseline run once,
    its pedal position shifted in time (a release later by d falls d later, from the same
    held state) against the measured one over 0.15 s after the release, a sensor's scale and
    bias fitted; the shift with the smallest sum of squares, refined by a parabola. None if
    the run fails or the position is not measured there."""
    t = np.asarray(rec.t, float)
    v = valid.get("pedal_pos_m")
    if v is None:
        return None
    w = v & (t >= release - res) & (t <= release + res + 0.15)
    if w.sum() < 8:
        return None
    out = run_job(Job.make(name, sets, duration, t, ("pedal_pos_m",)))
    if "error" in out:
        return None
    xm, x = np.asarray(out["y"]["pedal_pos_m"], float), np.asarray(rec["pedal_pos_m"], float)
    shifts = np.linspace(-res, res, 41)
    sse = []
    for d in shifts:
        A = np.column_stack([np.interp(t[w] - d, t, xm), np.ones(w.sum())])
        r = x[w] - A @ np.linalg.lstsq(A, x[w], rcond=None)[0]
        sse.append(float(r @ r))
    return round(float(release + T.grid_minimum(shifts, sse)), 6)


def _leg_transients(rec, valid, force, e, leg) -> np.ndarray:
    """Where the rig leg is in a transient: its damping force c e' = F - k e above max(5 sigma,
    2 % of the force's span), and within two leg time constants of it. There the reconstructed
    reference (x + e, e from a force sampled more slowly than it changes) is not trusted: the
    profile's corners are fitted from the lines on either side."""
    t = np.asarray(rec.t, float)
    vf = valid["pedal_force_N"]
    f = np.asarray(rec["pedal_force_N"], float)
    thr = max(5.0 * noise_sigma(f, vf, t), 0.02 * span(f, vf))
    hit = np.flatnonzero(np.abs(force - leg.leg_stiffness_N_per_m * e) > thr)
    w = 2.0 * leg.leg_damping_N_s_per_m / leg.leg_stiffness_N_per_m
    out = np.zeros(len(t) + 1, int)
    np.add.at(out, np.searchsorted(t, t[hit] - w), 1)
    np.add.at(out, np.searchsorted(t, t[hit] + w, side="right"), -1)
    return np.cumsum(out)[:-1] > 0


def _force_on_grid(rec, valid, smoothed=False):
    """The measured pedal force at every sample of the record (its valid samples, smoothed on
    them if asked, interpolated across its gaps: for driving only), or None."""
    if "pedal_force_N" not in rec.channels or valid["pedal_force_N"].sum() < 2:
        return None
    t = np.asarray(rec.t, float)
    f = np.asarray(rec["pedal_force_N"], float)
    v = valid["pedal_force_N"]
    if smoothed:
        f = T.smooth(t, f, v)
    if v.all():
        return f
    return np.interp(t, t[v], f[v])


def _leg(prof):
    return prof if isinstance(prof, PedalPositionProfile) else PedalPositionProfile()


def _flow(tt, yy, key, release=None, prof=None) -> str:
    parts = [f"times_s: [{', '.join(repr(round(float(v), 6)) for v in tt)}]",
             f"{key}: [{', '.join(repr(float(v)) for v in yy)}]"]
    if release is not None:
        parts.append(f"release_time_s: {release!r}")
    if prof is not None and isinstance(prof, PedalPositionProfile):
        parts += [f"leg_stiffness_N_per_m: {prof.leg_stiffness_N_per_m!r}",
                  f"leg_damping_N_s_per_m: {prof.leg_damping_N_s_per_m!r}"]
    return "{" + ", ".join(parts) + "}"


def _commanded(t, prof):
    if isinstance(prof, PedalPositionProfile):
        return np.interp(t, prof.times_s, prof.positions_m)
    return np.interp(t, prof.times_s, prof.forces_N)


def _corners(ts, ys, release, leg: PedalPositionProfile, force_span: float):
    """Times before the release where a position reference's slope jumps enough for the rig
    leg's damping to spike the force (c * slope jump above 2 % of the force span)."""
    ts, ys = np.asarray(ts, float), np.asarray(ys, float)
    if len(ts) < 2:
        return []
    slopes = np.concatenate([[0.0], np.diff(ys) / np.maximum(np.diff(ts), 1e-12), [0.0]])
    jump = np.abs(np.diff(slopes)) * leg.leg_damping_N_s_per_m
    return [float(tk) for tk, j in zip(ts, jump)
            if tk < release and j > 0.02 * max(force_span, 1.0)]


def baseline_run(rec, sets=(), mode: str = "auto", progress: bool = False) -> dict:
    """The model driven by the record's inputs, exactly the baseline ``diagnose`` builds
    (``drive``; ``sets``: --set strings before the drive's, as the workflow's baseline_sets),
    run and read on the record's time base: {'drive', 'scenario', 'result' (the run),
    'columns' (every signal of the run as ``measured.result_columns`` names it, interpolated
    at ``rec.t``), 'compared' (per compared channel: RMS of record minus model and that over
    its span, on the samples diagnose compares, before any sensor calibration)}."""
    drv = drive(rec, mode)
    drv.overrides = list(sets) + list(drv.overrides)
    sc = drv.scenario()
    res = run(sc, duration_s=drv.duration_s, progress=progress)
    t = np.asarray(rec.t, float)
    rt = np.asarray(res.t, float)
    cols = {c: np.interp(t, rt, np.asarray(v, float))
            for c, v in measured.result_columns(res).items()}
    compared = {}
    for c in drv.outputs:
        if c not in cols:
            continue
        k = drv.masks[c] & np.isfinite(np.asarray(rec[c], float))
        d = np.asarray(rec[c], float)[k] - cols[c][k]
        rms = float(np.sqrt(np.mean(d ** 2))) if len(d) else float("nan")
        sp = span(np.asarray(rec[c], float)[k])
        compared[c] = {"rms": rms, "rms_of_span": rms / sp if sp > 0 else float("nan"),
                       "samples": int(k.sum())}
    return {"drive": drv, "scenario": sc, "result": res, "columns": cols, "compared": compared}
