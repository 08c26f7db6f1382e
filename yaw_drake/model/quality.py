"""A record's common time base and, per channel, which samples can be compared: dropouts,
runs of NaN, single-sample spikes and non-finite values are masked (never bridged, never
filled in), slower channels are valid only at their own samples. ``assemble`` returns the
record's times, channels, ``valid`` masks and ``data_quality``.

Time. Each time base (the record's time column, or a channel's own: an MDF4 master, a
group's time vector) must strictly increase: a repeated or backward time is an
``InputError`` naming the file, the row (or sample) and the time column. A sample with no
time (an empty time field) is dropped, with a note. The common time base is the union of
the channels' time bases (times closer than 1e-6 of the shortest median interval, and than a
quarter of any base's shortest interval, are one instant), from its first time on: ``t = time
- t0``, ``t0`` the record's ``time_origin_s`` (from a CSV's decimal digits, or integer
nanoseconds, so that a time of day costs nothing).
``t`` is never filled in: a dropout leaves a longer interval, no invented samples.

Gaps. With ``dt`` the median interval of a time base, an interval longer than
``GAP_FACTOR`` (1.5) x ``dt`` is a dropout. A time base is regular when at least 80 % of its
intervals lie within ``dt`` / 1.33 .. ``dt`` x 1.33; one that is not (a variable-step
simulation's output) gets no dropout test on its times (a note says so). Per channel, with
``dt_c`` the median interval of its own present samples:

* ``time_gap``: the time base itself jumps (no sample at all in between); reported once per
  time base, as channel ``all`` when several channels share it;
* ``nan``: samples of the channel are missing (empty, NaN, null) where its time base has
  rows. A channel whose present samples are more than 1.5 x ``dt`` apart in the median (a
  slower channel written on a faster time column, empty between its samples) is a slower
  channel: rows between its own samples are not missing, they are ``unsampled``, and only an
  interval of its own longer than 1.5 x ``dt_c`` is a ``nan`` gap;
* ``spike``: a single sample masked by the spike test below, or a non-finite one (inf), or
  one beyond ``ABSURD`` (1e9 in the vocabulary unit: no measurement of these channels);
* ``unsampled``: one entry per channel, the samples of the common time base where that
  channel has none of its own (mixed rates), valid False there and its value NaN.

Each gap reads ``{"channel", "t0_s", "t1_s", "samples", "kind"}``: between ``t0_s`` and
``t1_s`` (s, on ``t``) the channel has no valid sample besides the masked ones, from the
last valid sample before to the first valid one after (the record's first or last sample
where the gap starts or ends the record); ``samples``: how many it lost, counted at its own
rate (a time gap: round(interval / dt) - 1; a spike: 1). ``masked_share`` per channel: the
samples lost (nan, spike, time gaps) over the samples the channel would have had at its own
rate; ``rates_hz``: 1 / ``dt_c``.

The spike test (``spikes``), on each channel's finite present samples x_0..x_{n-1} in time
order (n >= 11; the first and last sample are not tested): with N_i the ``SPIKE_WINDOW`` (5)
samples either side of i (i itself left out, fewer at the ends), lo_i and hi_i their least
and greatest values,

    d_i = max(x_i - hi_i, lo_i - x_i)            (how far x_i lies outside its neighbours)
    sigma = max(1.4826 * median|r - median(r)|, 1e-3 * span)

r the deviation of each sample from the median of the 7 samples centred on it (the end
samples repeated at the ends), span the 1st-to-99th percentile range of x (its whole range
where those two are equal); x_i is a spike when d_i > ``SPIKE_NOISE_K`` (10) x sigma AND
d_i > ``SPIKE_RANGE_K`` (2) x (hi_i - lo_i). The test is repeated without the samples found
(at most 3 passes). A fast step (a pedal release, a clearance knock) moves the neighbours
too, so that x_i stays inside or near their range: on 35 clean synth records of
pedal_release, static_sweep, kick_and_rest and rudder_doublet (with and without friction,
backlash, deadband; noise 0 and 0.002) d / range stayed below 0.64 wherever d > 10 sigma,
and nothing was flagged; a sample read as 0 or 1e-320 where the signal is held lies hundreds
of ranges out (set where |x| > 0.2 x span: flagged in 8910 of 9576 injections, the misses in
fast motion, no other sample flagged). Not caught: two alike bad samples within 5 samples of
each other (each in the other's neighbourhood; a large one and a small one are found in two
passes), or a bad value within its neighbours' range (harmless).
"""
from __future__ import annotations

import dataclasses as dc

import numpy as np

from ..errors import InputError

GAP_FACTOR = 1.5          # an interval over 1.5 x the median is a dropout
SPIKE_WINDOW = 5          # neighbours each side of a sample in the spike test
SPIKE_NOISE_K = 10.0      # d_i above 10 robust sigma ...
SPIKE_RANGE_K = 2.0       # ... and above twice the neighbours' range: a spike
SPIKE_FLOOR = 1e-3        # sigma floor, fraction of the channel's span (noise-free records)
SPIKE_PASSES = 3
ABSURD = 1e9              # |value| above this in the vocabulary unit: not a measurement
MERGE = 1e-6              # times closer than this x the shortest median interval: one instant
REGULAR = 1.33            # a regular time base: intervals within median / 1.33 .. x 1.33 ...
REGULAR_SHARE = 0.8       # ... for 80 % of them (else: variable steps, no dropout test on time)


@dc.dataclass
class Assembled:
    t: np.ndarray             # s, from 0
    t0: float                 # s, the file's first time
    channels: dict            # vocabulary column -> values on t (NaN where not valid)
    valid: dict               # vocabulary column -> bool on t
    data_quality: dict


def _median_dt(t):
    d = np.diff(t)
    return float(np.median(d)) if len(d) else float("nan")


class _Base:
    """One time base: its column's times (s, absolute), the rows kept, relative times."""

    def __init__(self, pick, path):
        col = pick.column
        raw = col.numbers()
        if pick.factor != 1.0:
            raw = raw * pick.factor
        if pick.offset != 0.0:
            raw = raw + pick.offset
        self.pick, self.col = pick, col
        bad = np.isinf(raw)
        if bad.any():
            i = int(np.nonzero(bad)[0][0])
            raise InputError(col.sample_where(i), f"time {raw[i]} is not a finite number")
        self.keep = ~np.isnan(raw)
        self.dropped = int((~self.keep).sum())
        kept = np.nonzero(self.keep)[0]
        self.rows = kept
        self.abs = raw[kept]
        if len(self.abs) < 2:
            where = col.sample_where(int(kept[-1])) if len(kept) else col.where
            raise InputError(where, f"too few data rows ({len(self.abs)}; a record needs at "
                                    f"least 2 samples)")
        bad = np.nonzero(np.diff(self.abs) <= 0)[0]
        if len(bad):
            k = int(bad[0]) + 1
            raise InputError(col.sample_where(int(kept[k])),
                             f"time {self.abs[k]:.9g} s does not increase (previous "
                             f"{self.abs[k - 1]:.9g} s)")
        self.t0 = float(self.abs[0])
        self.dt = _median_dt(self.abs)
        d = np.diff(self.abs)
        self.regular = bool(np.mean((d > self.dt / REGULAR) & (d < self.dt * REGULAR))
                            >= REGULAR_SHARE)

    def relative(self):
        """times - t0 (s): from the CSV's decimal digits or integer ticks where there are,
        so that the origin costs no precision."""
        if self.t0 == 0.0:
            return self.abs
        col, f = self.col, self.pick.factor
        dec = col.decimal_offsets()
        if dec is not None:
            d = [dec[i] for i in self.rows]
            return np.array([float(x - d[0]) for x in d]) * f
        ticks = col.int_ticks()
        if ticks is not None:
            tk = ticks[self.rows]
            return (tk - tk[0]).astype(float) * 1e-9 * f
        return self.abs - self.abs[0]


def assemble(path, sel) -> Assembled:
    """The record of selection ``sel`` (``channel_map.Selection``; module doc)."""
    notes = list(sel.notes)
    bases, of = {}, {}
    for target, p in sel.channels.items():
        key = id(p.time.column)
        if key not in bases:
            bases[key] = _Base(p.time, path)
        of[target] = bases[key]
    for b in bases.values():
        if b.dropped:
            notes.append(f"{b.dropped} sample(s) of {b.col.name} without a time dropped")
    if not bases:
        return Assembled(np.zeros(0), 0.0, {}, {}, _dq([], {}, {}, notes))
    blist = list(bases.values())
    if len(blist) == 1:
        b = blist[0]
        t, t0 = b.relative(), b.t0
        index = {id(b): np.arange(len(t))}
    else:
        t0 = min(b.t0 for b in blist)
        rel = {id(b): b.relative() + (b.t0 - t0) for b in blist}
        tol = min(min(MERGE * b.dt, 0.25 * float(np.min(np.diff(b.abs)))) for b in blist)
        allt = np.sort(np.concatenate(list(rel.values())))
        t = allt[np.r_[True, np.diff(allt) > tol]]
        index = {}
        for b in blist:
            r = rel[id(b)]
            k = np.clip(np.searchsorted(t, r - tol), 0, len(t) - 1)
            index[id(b)] = k
        t = t - t[0] if t[0] != 0.0 else t
    gaps, share, rates, channels, valid = [], {}, {}, {}, {}
    shared = {}
    for target in sel.channels:
        shared[id(of[target])] = shared.get(id(of[target]), 0) + 1
    for b in blist:
        tb = t[index[id(b)]]
        names = [c for c in sel.channels if of[c] is b]
        if not b.regular:
            d = np.diff(b.abs)
            notes.append(f"time base {b.col.name} is not regular (intervals {d.min():.3g} to "
                         f"{d.max():.3g} s, median {b.dt:.3g} s; variable steps?): no dropout "
                         f"test on its times")
            continue
        label = "all" if shared[id(b)] > 1 else names[0]
        for k in np.nonzero(np.diff(tb) > GAP_FACTOR * b.dt)[0]:
            gaps.append({"channel": label, "t0_s": float(tb[k]), "t1_s": float(tb[k + 1]),
                         "samples": int(round((tb[k + 1] - tb[k]) / b.dt)) - 1,
                         "kind": "time_gap"})
    for target, p in sel.channels.items():
        b = of[target]
        raw = p.column.numbers()[b.rows]
        v = raw * p.factor if p.factor != 1.0 else raw.copy()
        if p.offset != 0.0:
            v = v + p.offset
        idx = index[id(b)]
        c = _channel(target, t[idx], v, b.dt, b.regular)
        if c is None:
            notes.append(f"{target} ({p.column.name}): fewer than 2 valid samples, left out")
            continue
        grid = np.full(len(t), np.nan)
        good = np.zeros(len(t), bool)
        grid[idx[c.ok]] = c.values[c.ok]
        good[idx[c.ok]] = True
        channels[target], valid[target] = grid, good
        gaps.extend(c.gaps)
        uns = c.unsampled + len(t) - len(idx)
        if uns > 0:
            gaps.append({"channel": target, "t0_s": float(t[0]), "t1_s": float(t[-1]),
                         "samples": int(uns), "kind": "unsampled"})
        share[target] = c.lost / c.expected if c.expected else 0.0
        rates[target] = float(f"{1.0 / c.dt:.6g}")
    gaps.sort(key=lambda g: (g["t0_s"], g["channel"], g["kind"]))
    return Assembled(t, t0, channels, valid, _dq(gaps, share, rates, notes))


def _dq(gaps, share, rates, notes) -> dict:
    return {"gaps": gaps, "masked_share": share, "rates_hz": rates, "notes": notes}


@dc.dataclass
class _Screened:
    values: np.ndarray        # NaN where masked
    ok: np.ndarray            # valid samples
    gaps: list
    lost: int                 # samples lost (spikes, nan, time gaps) at its own rate
    expected: int             # samples it would have had at its own rate
    dt: float                 # s, median interval of its present samples
    unsampled: int            # rows of its time base between a slower channel's samples


def _channel(target, t, v, dt, regular=True):
    """One channel on its own time base ``t`` (s; ``dt`` its median interval; ``regular``:
    whether its intervals are), module doc; None with fewer than 2 valid samples."""
    n = len(v)
    present = ~np.isnan(v)
    with np.errstate(invalid="ignore"):
        bad = present & (np.abs(v) > ABSURD)            # inf included
    fi = np.nonzero(present & ~bad)[0]
    if len(fi) >= 2 * SPIKE_WINDOW + 1:
        bad[fi[spikes(v[fi])]] = True
    ok = present & ~bad
    if ok.sum() < 2:
        return None
    pi = np.nonzero(present)[0]
    dt_c = _median_dt(t[pi])
    slow = regular and dt_c > GAP_FACTOR * dt
    okl = np.nonzero(ok)[0]

    def span(i0, i1):
        """t0, t1 of a gap over rows i0..i1: the valid samples either side (or the ends)."""
        k = np.searchsorted(okl, i0)
        j = np.searchsorted(okl, i1, side="right")
        a = t[okl[k - 1]] if k > 0 else t[i0]
        b = t[okl[j]] if j < len(okl) else t[i1]
        return float(a), float(b)

    gaps = []
    for i0, i1 in _runs(bad):
        a, b = span(i0, i1)
        gaps.append({"channel": target, "t0_s": a, "t1_s": b, "samples": i1 - i0 + 1,
                     "kind": "spike"})
    lost, unsampled = int(bad.sum()), 0
    missing = ~present
    if not slow:
        for i0, i1 in _runs(missing):
            a, b = span(i0, i1)
            gaps.append({"channel": target, "t0_s": a, "t1_s": b, "samples": i1 - i0 + 1,
                         "kind": "nan"})
            lost += i1 - i0 + 1
        for k in np.nonzero(np.diff(t) > GAP_FACTOR * dt)[0] if regular else []:
            lost += int(round((t[k + 1] - t[k]) / dt_c)) - 1
    else:
        unsampled = int(missing.sum())
        ends = ([(None, pi[0])] if pi[0] > 0 else []) + \
            [(pi[k], pi[k + 1]) for k in range(len(pi) - 1)] + \
            ([(pi[-1], None)] if pi[-1] < n - 1 else [])
        for a_i, b_i in ends:
            ta = t[a_i] if a_i is not None else t[0]
            tb = t[b_i] if b_i is not None else t[-1]
            interval = tb - ta
            if not interval > GAP_FACTOR * dt_c:
                continue
            m = int(round(interval / dt_c)) - (1 if a_i is not None and b_i is not None else 0)
            i0 = a_i + 1 if a_i is not None else 0
            i1 = b_i - 1 if b_i is not None else n - 1
            lost += max(m, 0)
            if i1 < i0 or m < 1:          # no rows between: its base's own time gap
                continue
            a, b = span(i0, i1)
            gaps.append({"channel": target, "t0_s": a, "t1_s": b, "samples": m,
                         "kind": "nan"})
            unsampled -= i1 - i0 + 1
    out = v.copy()
    out[~ok] = np.nan
    expected = len(pi) + lost - int(bad.sum())
    return _Screened(out, ok, gaps, lost, expected, dt_c, max(unsampled, 0))


def _runs(mask):
    """(first, last) index of each run of True."""
    if not mask.any():
        return []
    d = np.diff(np.r_[0, mask.astype(np.int8), 0])
    starts = np.nonzero(d == 1)[0]
    ends = np.nonzero(d == -1)[0] - 1
    return list(zip(starts.tolist(), ends.tolist()))


def spikes(x) -> np.ndarray:
    """Indices of the single-sample spikes of ``x`` (finite, in time order; module doc)."""
    x = np.asarray(x, float)
    idx = np.arange(len(x))
    found = []
    for _ in range(SPIKE_PASSES):
        if len(x) < 2 * SPIKE_WINDOW + 1:
            break
        k = _spike_pass(x)
        if not len(k):
            break
        found.extend(idx[k].tolist())
        keep = np.ones(len(x), bool)
        keep[k] = False
        x, idx = x[keep], idx[keep]
    return np.array(sorted(found), int)


def _spike_pass(x):
    from numpy.lib.stride_tricks import sliding_window_view
    from scipy.ndimage import median_filter
    w = SPIKE_WINDOW
    n = len(x)
    pad = np.r_[np.full(w, np.nan), x, np.full(w, np.nan)]
    win = sliding_window_view(pad, 2 * w + 1).copy()
    win[:, w] = np.nan
    hi, lo = np.nanmax(win, axis=1), np.nanmin(win, axis=1)
    with np.errstate(over="ignore", invalid="ignore"):
        d = np.maximum(x - hi, lo - x)
        rng = hi - lo
        r = x - median_filter(x, size=7, mode="nearest")
        sig = 1.4826 * float(np.median(np.abs(r - np.median(r))))
        p1, p99 = np.percentile(x, [1.0, 99.0])
        span = float(p99 - p1) if p99 > p1 else float(np.ptp(x))
        sigma = max(sig, SPIKE_FLOOR * span)
        hit = (d > SPIKE_NOISE_K * sigma) & (d > SPIKE_RANGE_K * rng)
    hit[0] = hit[n - 1] = False
    if sigma == 0.0:
        hit[:] = False
    return np.nonzero(hit)[0]
