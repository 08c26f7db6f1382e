"""A record -> the baseline scenario, driven by the record's inputs under its test conditions.

The maneuver (metadata ``maneuver``) names the scenario; ``flight_case``, ``yaw_damper`` and
``turbulence`` switch it as the record says. The pilot input comes from the record:

* the input channel is the one the maneuver's scenario drives (``pedal_pos_m`` for a
  position-driven rig, ``pedal_force_N`` for a pilot force), else the other one;
* the measured input is checked against the maneuver's commanded profile: a least-squares
  scale and bias (a sensor's calibration) and the remaining RMS. Where it agrees within its
  noise (``commanded``), the commanded profile is the input: the measured input denoised. Where
  it does not (another test, a shifted timing, a lagging sensor), the measured input itself,
  smoothed (Savitzky-Golay) and simplified to a piecewise-linear profile within its noise
  (Ramer-Douglas-Peucker), drives the model (``measured``). For a position-driven rig the
  reference is the measured pedal position plus the rig leg's deflection, reconstructed from
  the measured force (c e' + k e = F), so that the model's pedal follows the measured one;
* samples within ``DRIVE_TRANSIENT_S`` of a corner of a position reference (the leg's own
  damping transient, ~10 ms) are left out of every residual; the driving channel is compared
  only where it is free (after a release).
"""
from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from scipy.signal import savgol_filter

from ..model import measured
from ..model.config import load_scenario
from ..errors import InputError
from ..systems.pilot import PedalPositionProfile
from ..systems.turbulence import VonKarmanLateral
from ..systems.yaw_damper import NoYawDamper, YawDamper

DRIVE_TRANSIENT_S = 0.03     # s around a corner of a position reference (leg time constant ~10 ms)
CONSISTENT_SCALE = 0.10      # |scale - 1| a commanded input may differ by (sensor calibration)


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

    def scenario(self, extra=()):
        return load_scenario(self.scenario_name, overrides=list(self.overrides) + list(extra))


def noise_sigma(y) -> float:
    """Robust white-noise standard deviation from the second difference (MAD / 0.6745 / sqrt 6)."""
    y = np.asarray(y, float)
    if len(y) < 5:
        return 0.0
    d2 = y[2:] - 2.0 * y[1:-1] + y[:-2]
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


def span(y) -> float:
    """1st-99th percentile range (a span robust to a spike)."""
    lo, hi = np.percentile(np.asarray(y, float), [1.0, 99.0])
    return float(hi - lo)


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


def simplify(t, y, tol: float):
    """Indices of a piecewise-linear simplification of (t, y) within ``tol`` (Ramer-Douglas-Peucker,
    iterative)."""
    keep = np.zeros(len(t), bool)
    keep[[0, -1]] = True
    stack = [(0, len(t) - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        tt, yy = t[i + 1:j], y[i + 1:j]
        line = y[i] + (y[j] - y[i]) * (tt - t[i]) / (t[j] - t[i])
        k = int(np.argmax(np.abs(yy - line)))
        if abs(yy[k] - line[k]) > tol:
            m = i + 1 + k
            keep[m] = True
            stack += [(i, m), (m, j)]
    return np.nonzero(keep)[0]


def _leg_deflection(t, force, p: PedalPositionProfile):
    """e(t) with c e' + k e = F (the rig leg's deflection that carries the measured force)."""
    tau = p.leg_damping_N_s_per_m / p.leg_stiffness_N_per_m
    e = np.zeros_like(force)
    e[0] = force[0] / p.leg_stiffness_N_per_m
    for i in range(1, len(t)):
        a = math.exp(-(t[i] - t[i - 1]) / tau) if tau > 0 else 0.0
        e[i] = a * e[i - 1] + (1.0 - a) * force[i] / p.leg_stiffness_N_per_m
    return e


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
    prof = base.pilot
    t = rec.t
    if abs(float(t[0])) > 1e-9:       # the schedule's times (a release instant) start at 0
        raise InputError(f"{where}: column t_s", f"the record's time starts at {t[0]:.9g} s, "
                                                 f"not 0 (measured.read gives t - t0)")
    duration = float(t[-1])
    want = "pedal_pos_m" if isinstance(prof, PedalPositionProfile) else "pedal_force_N"
    channel = want if want in rec.channels else rec.inputs[0]
    masks = {c: np.ones(len(t), bool) for c in rec.channels}
    release = getattr(prof, "release_time_s", math.inf) if channel == "pedal_pos_m" else math.inf
    y = rec[channel]
    sig = noise_sigma(y)
    note = ""
    if channel == want:
        cmd = _commanded(t, prof)
        meas = y
        free = t < release - 1e-9
        if free.sum() < 2:
            raise InputError(f"{where}: column t_s", f"fewer than 2 samples before the "
                                                     f"maneuver's release at {release:g} s: its "
                                                     f"command cannot be checked")
        if channel == "pedal_pos_m" and "pedal_force_N" in rec.channels:
            meas = y + _leg_deflection(t, rec["pedal_force_N"], prof)
        a, b, rms = _fit_scale_bias(meas[free], cmd[free])
        sp = span(cmd[free]) or 1.0
        tol = 4.0 * sig + 0.003 * sp
        agrees = abs(a - 1.0) <= CONSISTENT_SCALE and abs(b) <= 0.05 * sp and rms <= tol
        note = (f"measured {channel} against the maneuver's command: scale {a:.4f}, bias "
                f"{b:.3g}, remaining RMS {rms:.3g} (tolerance {tol:.3g})")
    else:
        agrees = False
        note = f"the maneuver drives {want}, which the record lacks: driven by {channel}"
    use_cmd = (mode == "commanded") or (mode == "auto" and agrees)
    if mode == "commanded" and channel != want:
        raise InputError(f"{where}: column {want}", "--input commanded needs the maneuver's own "
                                                     "input channel")
    knots = 0
    if use_cmd:
        mode_used = "commanded"
        p = prof
        knots = len(p.times_s)
    else:
        mode_used = "measured"
        ys = _smooth(t, y)
        if channel == "pedal_pos_m":
            ref = ys + (_leg_deflection(t, _smooth(t, rec["pedal_force_N"]), _leg(prof))
                        if "pedal_force_N" in rec.channels else 0.0)
            keep = t < release - 1e-9
            idx = simplify(t[keep], ref[keep], 3.0 * sig + 1e-4 * (span(ref) or 1.0))
            tt, yy = t[keep][idx], ref[keep][idx]
            knots = len(tt)
            rel = release if math.isfinite(release) else None
            sets.append("pilot=!PedalPositionProfile " + _flow(tt, yy, "positions_m", rel,
                                                               _leg(prof)))
        else:
            idx = simplify(t, ys, 3.0 * sig + 1e-4 * (span(ys) or 1.0))
            knots = len(idx)
            sets.append("pilot=!PedalForceProfile " + _flow(t[idx], ys[idx], "forces_N"))
    # residual masks: the driving channel where it is forced; a position reference's corners
    if channel == "pedal_pos_m":
        masks[channel] &= t >= release
        if "pedal_force_N" in masks and math.isfinite(release):
            masks["pedal_force_N"] &= t < release
        if use_cmd:
            ts, ys_ = prof.times_s, prof.positions_m
        else:
            ts, ys_ = tt, yy
        fspan = span(rec["pedal_force_N"]) if "pedal_force_N" in rec.channels else 100.0
        corners = _corners(ts, ys_, release, _leg(prof), fspan)
        for tc in corners:
            near = np.abs(t - tc) < DRIVE_TRANSIENT_S
            for c in masks:
                masks[c] &= ~near
    else:
        masks[channel][:] = False
    outputs = [c for c in rec.channels if masks[c].sum() >= 10]
    if not outputs:
        raise InputError(f"{where}: row 1", f"no output channel to compare: the record has only "
                                            f"its input {channel}")
    return Drive(name, sets, channel, mode_used, note, duration, outputs, masks, knots)


def _leg(prof):
    return prof if isinstance(prof, PedalPositionProfile) else PedalPositionProfile()


def _smooth(t, y):
    dt = float(np.median(np.diff(t)))
    n = int(round(0.025 / dt)) | 1
    if n < 5 or len(y) <= n:
        return np.asarray(y, float)
    return savgol_filter(y, n, 2)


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
