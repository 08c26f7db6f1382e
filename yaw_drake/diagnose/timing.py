"""A record's timing from its measured signals: release instants, holds and reversals; and the
signal statistics the diagnosis takes on a channel's own valid samples.

A channel is read on its own samples: where it is valid (``valid_mask``: the reader's
``MeasuredData.valid``, else finite), split into *runs* where its own sampling is unbroken (a
spacing above ``GAP_FACTOR`` times its median spacing is a gap: a dropout, a masked spike, the
end of a slower channel's run). Its noise (``noise_sigma``) is the second difference within
runs, never across a gap; its smoothing (``smooth``) runs on each run, resampled uniformly at
its own spacing where that is not uniform.

Detection (thresholds in units of the channel's noise sigma and its span, 1st-99th percentile):

* a *release* (``releases``): the pedal force, held at a level L for ``RELEASE_HELD_S`` (its
  spread within max(4 sigma, 10 % of L)), falls to about zero within ``RELEASE_FALL_S`` and stays
  there for ``RELEASE_QUIET_S`` (the level within max(5 sigma, 10 % of L) of zero, its spread
  within max(4 sigma, 5 % of L)); L is substantial, at least max(20 sigma, 10 % of the span)
  (20 sigma: no noise excursion makes it; 10 %: a share of the test's force range, so that a
  wobble in a large-force test is not a release); and, where the pedal position is measured,
  the pedal then moves freely: by max(10 sigma, 5 % of its span) within ``RELEASE_MOVE_S``. A
  foot or a rig letting go falls within a few ms; a pilot easing off (kick_and_rest's 0.5 s,
  the doublet's 0.1 s) is an input, not a release; a static sweep passes zero force slowly and
  its pedal does not jump. The instant is where the model's own release (a cubic step over the
  profile's ``release_ramp_s``) passes through the samples on the fall, each inverted; with no
  sample on the fall, the middle of the interval that the last held and the first released
  sample leave for it;
* a *hold* (``shape``): a stretch of at least ``HOLD_MIN_S`` (a stick-slip pause of a pedal
  swept through friction lasts 0.2-0.5 s; a test's hold longer: pedal_release 1 s, the
  doublet 0.8 s) over which the input's piecewise-linear fit (``fit_knots``: knots where a
  simplification of the smoothed input within 3 sigma puts them, then dropped where the raw
  samples do not need them and moved to where they fit best) changes by at most
  max(3 sigma, 1 % of the span);
* a *reversal* (``shape``): the input's direction changes between two moves (the fit's runs of
  segments of one sign), each at least max(10 sigma, 5 % of the span), so that a wiggle within
  noise is none; its instant is the start of the new move (after any hold).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.signal import savgol_filter

# a spacing above 1.5 x a channel's median spacing breaks its run: the reader's dropout rule
# (a single missing sample doubles it; timing jitter stays well below)
from ..model.quality import GAP_FACTOR

SMOOTH_S = 0.025          # s, Savitzky-Golay window (2nd order) of the measured input
RELEASE_HELD_S = 0.1      # s, the force held before a release (its level: the median there)
RELEASE_FALL_S = 0.05     # s, the longest fall to ~0 that is a release (module doc)
RELEASE_QUIET_S = 0.1     # s, the force stays ~0 after it at least this long
RELEASE_MOVE_S = 0.3      # s, within which a released pedal moves (pedal_release: 3 cm in 0.3 s)
HOLD_MIN_S = 0.5          # s, the shortest hold reported (module doc)
SUBSTANTIAL_SIGMA, SUBSTANTIAL_SPAN = 20.0, 0.10     # a release's force level (module doc)
MOVE_SIGMA, MOVE_SPAN = 10.0, 0.05                  # a move: a release's pedal, a reversal's legs
HOLD_SIGMA, HOLD_SPAN = 3.0, 0.01                   # a hold's change at most


def valid_mask(rec, column) -> np.ndarray:
    """Where ``column`` of ``rec`` holds a measured sample: the reader's ``valid`` (False at a
    dropout, a spike, a slower channel's unsampled times) and finite."""
    y = np.asarray(rec[column], float)
    v = getattr(rec, "valid", None)
    ok = np.isfinite(y)
    if isinstance(v, dict) and column in v:
        ok &= np.asarray(v[column], bool)
    return ok


def own_runs(t, valid) -> list:
    """Index arrays (into the record) of a channel's runs of unbroken own sampling (module
    doc)."""
    t = np.asarray(t, float)
    idx = np.flatnonzero(np.asarray(valid, bool)) if valid is not None else np.arange(len(t))
    if len(idx) < 2:
        return [idx] if len(idx) else []
    dt = np.diff(t[idx])
    step = float(np.median(dt))
    cut = np.flatnonzero(dt > GAP_FACTOR * step) + 1
    return [r for r in np.split(idx, cut) if len(r)]


def gaps(t, valid, t0=None, t1=None) -> list:
    """(start, end) times of a channel's gaps that reach into [t0, t1] (default: the record):
    the open intervals between its runs, and before its first / after its last valid sample
    where that is more than ``GAP_FACTOR`` of its own steps from the record's ends."""
    t = np.asarray(t, float)
    t0 = float(t[0]) if t0 is None else t0
    t1 = float(t[-1]) if t1 is None else t1
    runs = own_runs(t, valid)
    if not runs:
        return [(t0, t1)]
    own = np.concatenate(runs)
    step = float(np.median(np.diff(t[own]))) if len(own) > 1 else 0.0
    edge = GAP_FACTOR * step + 1e-12      # a slower channel starts and ends within its step
    out = []
    if t[runs[0][0]] > float(t[0]) + edge:
        out.append((float(t[0]), float(t[runs[0][0]])))
    for a, b in zip(runs, runs[1:]):
        out.append((float(t[a[-1]]), float(t[b[0]])))
    if t[runs[-1][-1]] < float(t[-1]) - edge:
        out.append((float(t[runs[-1][-1]]), float(t[-1])))
    return [(a, b) for a, b in out if b > t0 and a < t1]


def noise_sigma(y, valid=None, t=None) -> float:
    """Robust white-noise standard deviation from the second difference (MAD / 0.6745 /
    sqrt 6), on the valid samples only, within runs (module doc). Without ``t`` the samples
    are taken as evenly spaced."""
    y = np.asarray(y, float)
    ok = np.isfinite(y) if valid is None else (np.asarray(valid, bool) & np.isfinite(y))
    tt = np.arange(len(y), dtype=float) if t is None else np.asarray(t, float)
    d2 = [y[r][2:] - 2.0 * y[r][1:-1] + y[r][:-2] for r in own_runs(tt, ok) if len(r) >= 3]
    d2 = np.concatenate(d2) if d2 else np.empty(0)
    if len(d2) < 3:
        return 0.0
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


def span(y, valid=None) -> float:
    """1st-99th percentile range of the valid samples (a span robust to a spike); 0 if none."""
    y = np.asarray(y, float)
    ok = np.isfinite(y) if valid is None else (np.asarray(valid, bool) & np.isfinite(y))
    if not ok.any():
        return 0.0
    lo, hi = np.percentile(y[ok], [1.0, 99.0])
    return float(hi - lo)


def smooth(t, y, valid=None, window_s: float = SMOOTH_S) -> np.ndarray:
    """The channel smoothed (Savitzky-Golay, 2nd order, ``window_s``) on each of its runs; NaN
    where it is not valid. A run whose spacing is not uniform is resampled at its median
    spacing, filtered, and read back at its own samples."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    ok = np.isfinite(y) if valid is None else (np.asarray(valid, bool) & np.isfinite(y))
    out = np.full(len(y), np.nan)
    for r in own_runs(t, ok):
        tr, yr = t[r], y[r]
        out[r] = yr
        if len(r) < 5:
            continue
        dt = float(np.median(np.diff(tr)))
        n = int(round(window_s / dt)) | 1
        if n < 5:
            continue
        uniform = np.ptp(np.diff(tr)) <= 1e-6 * dt
        if uniform:
            if len(yr) > n:
                out[r] = savgol_filter(yr, n, 2)
            continue
        tu = np.arange(tr[0], tr[-1] + 0.5 * dt, dt)
        if len(tu) <= n:
            continue
        out[r] = np.interp(tr, tu, savgol_filter(np.interp(tu, tr, yr), n, 2))
    return out


# ---------------------------------------------------------------------------
# releases
def _smoothstep_inverse(g):
    """a in [0, 1] with a^2 (3 - 2a) = g (the cubic step of ``engine.mathfn.step``)."""
    g = min(max(float(g), 0.0), 1.0)
    return 0.5 - math.sin(math.asin(1.0 - 2.0 * g) / 3.0)


def releases(t, force, force_valid=None, pos=None, pos_valid=None, ramp_s: float = 0.005,
             t_end: float = math.inf) -> list:
    """Release instants of the pedal force (module doc), before ``t_end``:
    [{'t_s', 'level_N', 'fall_s', 'resolution_s', 'moved_m' (None without a position)}], in
    time order."""
    t, f = np.asarray(t, float), np.asarray(force, float)
    ok = np.isfinite(f) if force_valid is None else (np.asarray(force_valid, bool)
                                                     & np.isfinite(f))
    idx = np.flatnonzero(ok)
    if len(idx) < 5:
        return []
    tv, fv = t[idx], f[idx]
    sig = noise_sigma(f, ok, t)
    substantial = max(SUBSTANTIAL_SIGMA * sig, SUBSTANTIAL_SPAN * span(f, ok), 1e-12)
    # prefilter: a substantial sample whose own sample RELEASE_FALL_S later is below half of it
    j = np.searchsorted(tv, tv + RELEASE_FALL_S)
    has = j < len(tv)
    jj = np.minimum(j, len(tv) - 1)
    cand = np.flatnonzero(has & (np.abs(fv) >= substantial)
                          & (np.abs(fv[jj]) <= 0.5 * np.abs(fv)) & (tv < t_end))
    passed = []
    for i in cand:
        b = (tv >= tv[i] - RELEASE_HELD_S) & (tv <= tv[i])
        a = (tv >= tv[i] + RELEASE_FALL_S) & (tv <= tv[i] + RELEASE_FALL_S + RELEASE_QUIET_S)
        if b.sum() < 3 or a.sum() < 3:
            continue
        if tv[b][0] > tv[i] - 0.9 * RELEASE_HELD_S or \
                tv[a][-1] < tv[i] + RELEASE_FALL_S + 0.9 * RELEASE_QUIET_S:
            continue                       # a window cut short by a gap or the record's end
        L, Z = float(np.median(fv[b])), float(np.median(fv[a]))
        if abs(L) < substantial:
            continue
        held = np.quantile(np.abs(fv[b] - L), 0.9) <= max(4.0 * sig, 0.10 * abs(L))
        zero = abs(Z) <= max(5.0 * sig, 0.10 * abs(L))
        quiet = np.quantile(np.abs(fv[a] - Z), 0.9) <= max(4.0 * sig, 0.05 * abs(L))
        if held and zero and quiet:
            passed.append((int(i), L, Z))
    out = []
    k = 0
    while k < len(passed):
        i0, L, _ = passed[k]
        m = k
        while m + 1 < len(passed) and tv[passed[m + 1][0]] - tv[passed[m][0]] <= RELEASE_FALL_S:
            m += 1
        i1, _, Z = passed[m]
        k = m + 1
        ev = _instant(tv, fv, i0, i1, L, Z, sig, ramp_s)
        if ev is None:
            continue
        tr, fall, res = ev
        moved = None
        if pos is not None:
            moved = _moved(t, pos, pos_valid, tr)
            if moved is None:
                continue
        if out and tr - out[-1]["t_s"] < RELEASE_QUIET_S:
            continue
        out.append({"t_s": tr, "level_N": L, "fall_s": fall, "resolution_s": res,
                    "moved_m": moved})
    return out


def _instant(tv, fv, i0, i1, L, Z, sig, ramp_s):
    """(release instant, fall duration, resolution) of the fall after samples i0..i1 (module
    doc); the resolution is the half-width of the interval the samples leave for the instant
    (0 where samples on the fall place it)."""
    seg = np.flatnonzero((tv >= tv[i0]) & (tv <= tv[i1] + RELEASE_FALL_S))
    g = (L - fv[seg]) / (L - Z)
    gh = min(max(0.02, 3.0 * sig / abs(L - Z)), 0.2)
    rel = np.flatnonzero(g >= 1.0 - gh)
    if not len(rel):
        return None
    b = int(rel[0])
    held = np.flatnonzero(g[:b] <= gh)
    if not len(held):
        return None
    a = int(held[-1])
    ta, tb = float(tv[seg[a]]), float(tv[seg[b]])
    mid = [float(tv[seg[k]]) - ramp_s * _smoothstep_inverse(g[k]) for k in range(a + 1, b)]
    if mid:
        tr, res = float(np.mean(mid)), 0.0
    else:
        hi = max(tb - ramp_s, ta)
        tr, res = 0.5 * (ta + hi), 0.5 * (hi - ta)
        res = res if res > 1e-9 else 0.0          # the ramp spans the samples' spacing
    return min(max(tr, ta - ramp_s), tb), tb - ta, res


def _moved(t, pos, pos_valid, tr):
    """How far the pedal moves within RELEASE_MOVE_S after ``tr``, if by at least
    max(10 sigma, 5 % of its span) (else None: not free); NaN-free samples only."""
    x = np.asarray(pos, float)
    ok = np.isfinite(x) if pos_valid is None else (np.asarray(pos_valid, bool) & np.isfinite(x))
    before = ok & (t >= tr - 0.05) & (t <= tr)
    after = ok & (t > tr) & (t <= tr + RELEASE_MOVE_S)
    if before.sum() < 1 or after.sum() < 3:
        return None
    x0 = float(np.median(x[before]))
    moved = float(np.max(np.abs(x[after] - x0)))
    need = max(MOVE_SIGMA * noise_sigma(x, ok, t), MOVE_SPAN * span(x, ok))
    return moved if moved >= need else None


# ---------------------------------------------------------------------------
# holds and reversals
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


# piecewise-linear fits: corners' instants from the raw samples
def fit_knots(tv, raw, smoothed, tol: float, sigma: float, keep_times=(), drop=(), fit=None):
    """(knot times, which are ``keep_times``) of a continuous piecewise-linear fit of the raw
    samples (tv, raw) where ``fit`` (default all): knots where the simplification of the
    ``smoothed`` samples within ``tol`` puts them, plus ``keep_times`` (never dropped), less
    those inside an interval of ``drop``; then twice: knots the raw samples do not need
    dropped (``prune``), the rest moved to where they fit best (``refine``). Smoothing rounds
    a corner into two knots; the raw samples put one where the corner is."""
    tv, raw = np.asarray(tv, float), np.asarray(raw, float)
    kt = list(tv[simplify(tv, np.asarray(smoothed, float), tol)])
    if fit is not None:
        tv, raw = tv[np.asarray(fit, bool)], raw[np.asarray(fit, bool)]
    for h0, h1 in drop:
        kt = [k for k in kt if not h0 < k < h1]
    kept = {round(float(k), 9) for k in keep_times}
    kt = np.unique(np.round(list(kt) + sorted(kept), 9))
    keep = np.array([k in kept for k in kt])
    if len(kt) < 2 or len(tv) < 3:
        return kt, keep
    dt = float(np.median(np.diff(tv)))
    for _ in range(2):
        kt, keep = prune(tv, raw, kt, keep, sigma, dt)
        kt = refine(tv, raw, kt, dt)      # keeps the knots' order
    return kt, keep


def prune(tv, raw, kt, keep, sigma, dt):
    """Interior knots dropped, the ones the raw samples need least first, while dropping one
    costs less than 2 ln(N) sigma^2 in the sum of squares (BIC: a knot is two parameters, N
    samples): judged on the two segments either side of it and their neighbours', those
    knots' values refitted and their times refined without it. Each sweep drops the cheapest
    knot and any other cheap one five knots or more away from those dropped. ``keep``: knots
    never dropped. Returns (knots, keep)."""
    kt, keep = np.array(kt, float), np.array(keep, bool)
    unit = 2.0 * math.log(max(len(tv), 3)) * max(float(sigma) ** 2, 1e-300)
    while len(kt) > 2:
        cands = []
        for k in range(1, len(kt) - 1):
            if keep[k]:
                continue
            lo, hi = max(k - 2, 0), min(k + 2, len(kt) - 1)
            w = (tv >= kt[lo]) & (tv <= kt[hi])
            tw, rw = tv[w], raw[w]
            if len(tw) < 3:
                cands.append((0.0, k, np.delete(kt[lo:hi + 1], k - lo)))
                continue
            local = refine(tw, rw, np.delete(kt[lo:hi + 1], k - lo), dt, passes=1)
            c = (sse(tw, rw, local) - sse(tw, rw, kt[lo:hi + 1])) / unit
            if c < 1.0:
                cands.append((c, k, local))
        if not cands:
            break
        taken = []
        for c, k, local in sorted(cands, key=lambda x: x[0]):
            if all(abs(k - j) >= 5 for j, _ in taken):
                taken.append((k, local))
        for k, local in sorted(taken, key=lambda x: -x[0]):
            lo, hi = max(k - 2, 0), min(k + 2, len(kt) - 1)
            kt = np.concatenate([kt[:lo], local, kt[hi + 1:]])
            keep = np.delete(keep, k)
    return kt, keep


def sse(tv, raw, kt) -> float:
    r = raw - np.interp(tv, kt, knot_values(tv, raw, kt))
    return float(r @ r)


REFINE_S = 2.0 * SMOOTH_S   # s, how far a knot may move from where the smoothed input put it


def knot_values(tv, raw, kt, ties=()):
    """Least-squares values at knot times ``kt`` of the continuous piecewise-linear fit of
    (tv, raw); ``ties``: pairs of knot indices sharing one value."""
    col = np.arange(len(kt))              # knot -> its parameter
    for i0, i1 in ties:
        col[i1] = col[i0]
    j = np.clip(np.searchsorted(kt, tv, side="right") - 1, 0, len(kt) - 2)
    w = (tv - kt[j]) / (kt[j + 1] - kt[j])
    A = np.zeros((len(tv), len(kt)))
    np.add.at(A, (np.arange(len(tv)), col[j]), 1.0 - w)
    np.add.at(A, (np.arange(len(tv)), col[j + 1]), w)
    used = np.unique(col)
    x, *_ = np.linalg.lstsq(A[:, used], raw, rcond=None)
    vals = np.array([dict(zip(used, x))[c] for c in col])
    has = np.zeros(len(kt), bool)             # knots no sample informs: from their neighbours
    for c in np.unique(col[np.unique(np.concatenate([j, j + 1]))]):
        has |= col == c
    if has.any() and not has.all():
        vals[~has] = np.interp(kt[~has], kt[has], vals[has])
    return vals


def refine(tv, raw, kt, dt: float, passes: int = 2):
    """Interior knot times moved (within ``REFINE_S``, between their neighbours) to where the
    profile fits the raw samples best: the sum of squares over the knot's two segments and
    their neighbours' (the values of those knots refitted) at candidate times ``dt`` apart,
    the minimum refined by a parabola through its neighbours."""
    kt = np.array(kt, float)
    for _ in range(passes):
        for k in range(1, len(kt) - 1):
            lo, hi = max(k - 2, 0), min(k + 2, len(kt) - 1)
            a, b = kt[k - 1], kt[k + 1]
            w = (tv >= kt[lo]) & (tv <= kt[hi])
            tw, rw = tv[w], raw[w]
            cands = np.arange(max(kt[k] - REFINE_S, a + 0.5 * dt),
                              min(kt[k] + REFINE_S, b - 0.5 * dt) + 1e-12, dt)
            if len(cands) < 3 or len(tw) < 3:
                continue
            local = kt[lo:hi + 1].copy()
            costs = []
            for c in cands:
                local[k - lo] = c
                costs.append(sse(tw, rw, local))
            kt[k] = min(max(grid_minimum(cands, costs), a + 1e-6), b - 1e-6)
    return kt


def grid_minimum(grid, values) -> float:
    """Where ``values`` on the evenly spaced ``grid`` are smallest: the best point, refined by
    the parabola through it and its neighbours."""
    i = int(np.argmin(values))
    x = float(grid[i])
    if 0 < i < len(grid) - 1:
        y0, y1, y2 = values[i - 1:i + 2]
        den = y0 - 2.0 * y1 + y2
        if den > 0:
            x += 0.5 * (y0 - y2) / den * float(grid[i + 1] - grid[i])
    return x


def shape(t, y, valid=None, t_end: float = math.inf, channel: str = "") -> tuple:
    """(holds, reversals) of an input channel before ``t_end`` (module doc), from the
    piecewise-linear fit of its raw samples (``fit_knots``): holds [{'channel', 't0_s',
    't1_s', 'level'}], reversals [{'channel', 't_s', 'to'}] with 'to' 'increasing' or
    'decreasing'."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    ok = np.isfinite(y) if valid is None else (np.asarray(valid, bool) & np.isfinite(y))
    ok &= t < t_end
    idx = np.flatnonzero(ok)
    if len(idx) < 5:
        return [], []
    sig = noise_sigma(y, ok, t)
    sp = span(y, ok) or 1.0
    tv, yv = t[idx], y[idx]
    kt, _ = fit_knots(tv, yv, smooth(t, y, ok)[idx], 3.0 * sig + 1e-4 * sp, sig)
    vals = knot_values(tv, yv, kt)
    hold_tol = max(HOLD_SIGMA * sig, HOLD_SPAN * sp)
    move_min = max(MOVE_SIGMA * sig, MOVE_SPAN * sp)
    flat = [abs(vals[i + 1] - vals[i]) <= hold_tol for i in range(len(kt) - 1)]
    holds = []               # [t0, t1, lowest, highest] of runs of flat segments
    for i in range(len(kt) - 1):
        if not flat[i]:
            continue
        lo, hi = min(vals[i], vals[i + 1]), max(vals[i], vals[i + 1])
        h = holds[-1] if holds else None
        if h and h[1] == kt[i] and max(hi, h[3]) - min(lo, h[2]) <= hold_tol:
            h[1], h[2], h[3] = kt[i + 1], min(lo, h[2]), max(hi, h[3])
        else:
            holds.append([kt[i], kt[i + 1], lo, hi])
    hold_out = []
    for h0, h1, *_ in holds:
        if h1 - h0 >= HOLD_MIN_S:
            k = ok & (t >= h0) & (t <= h1)
            hold_out.append({"channel": channel, "t0_s": float(h0), "t1_s": float(h1),
                             "level": float(np.median(y[k]))})
    moves = []               # [start time, sign, change] of runs of one direction; a flat
    prev_flat = True         # segment ends a run
    for i in range(len(kt) - 1):
        if flat[i]:
            prev_flat = True
            continue
        d = vals[i + 1] - vals[i]
        sgn = 1 if d > 0 else -1
        if moves and not prev_flat and moves[-1][1] == sgn:
            moves[-1][2] += d
        else:
            moves.append([kt[i], sgn, d])
        prev_flat = False
    merged = []
    for m in moves:          # wiggles within noise dropped; moves of one direction joined
        if abs(m[2]) < move_min:
            continue
        if merged and merged[-1][1] == m[1]:
            merged[-1][2] += m[2]
        else:
            merged.append(list(m))
    revs = [{"channel": channel, "t_s": float(b[0]),
             "to": "increasing" if b[1] > 0 else "decreasing"}
            for a, b in zip(merged, merged[1:]) if a[1] != b[1]]
    return hold_out, revs
