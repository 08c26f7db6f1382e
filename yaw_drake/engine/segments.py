"""The segment-and-grid core both CVODE drivers share (``engine.cvode``'s scikit-sundae driver
and ``engine.cvode_native``).

The exogenous inputs that jump (held-noise samples, ``CompiledOde.event_times``) split a run
into segments; each segment restarts CVODE with the held inputs of that segment (a jump in the
input is a discontinuity a multistep method must not step across). ``integrate_segments`` cuts
the run, holds each segment's inputs, chooses the segment's output times and keeps the samples
a run returns; the driver's ``solve`` integrates one segment and appends what it reaches to a
``Samples``:

* output period 0: every step end (the steps counted);
* output period p > 0: CVODE's interpolant at the grid t0 + k p inside the segment and the
  state at the segment's end; of those the run keeps the grid and the run's end only (a
  segment end between grid points, an input jump, is no sample of the grid).
"""
from __future__ import annotations

import logging

import numpy as np

log = logging.getLogger(__name__)


class Samples:
    """(t, x) rows as a run reaches them, in arrays grown by doubling."""

    def __init__(self, t0: float, x0, capacity: int = 4096):
        x0 = np.asarray(x0, dtype=float)
        self.t = np.empty(capacity)
        self.x = np.empty((capacity, x0.shape[0]))
        self.t[0], self.x[0] = t0, x0
        self.k = 1

    def _room(self, rows: int):
        if self.k + rows > self.t.shape[0]:
            cap = max(2 * self.t.shape[0], self.k + rows)
            t, x = np.empty(cap), np.empty((cap, self.x.shape[1]))
            t[:self.k], x[:self.k] = self.t[:self.k], self.x[:self.k]
            self.t, self.x = t, x

    def append(self, t: float, x):
        if self.k == self.t.shape[0]:
            self._room(1)
        self.t[self.k] = t
        self.x[self.k] = x
        self.k += 1

    def extend(self, t, x):
        n = len(t)
        self._room(n)
        self.t[self.k:self.k + n] = t
        self.x[self.k:self.k + n] = x
        self.k += n

    def last(self) -> np.ndarray:
        return self.x[self.k - 1].copy()


class Progress:
    """The simulated time logged (INFO) about 20 times over [t0, t1] (at most every 0.5 s);
    ``at(t)`` where the driver has reached t. Off: ``at`` never logs."""

    def __init__(self, t0: float, t1: float, on: bool = True):
        self.every = max((t1 - t0) / 20.0, 0.5)
        self.next = t0 + self.every if on else np.inf
        self.t1 = t1

    def at(self, t: float):
        if t >= self.next:
            log.info("  simulated %6.1f / %.1f s", min(t, self.t1), self.t1)
            while self.next <= t:
                self.next += self.every


def segment_cuts(ode, t0: float, t1: float) -> list:
    """[t0, the input jumps inside (t0, t1), t1]."""
    return [t0] + [float(e) for e in ode.event_times(t0, t1)] + [t1]


def output_times(t0: float, ta: float, tb: float, period: float) -> np.ndarray:
    """The grid points t0 + k * period strictly inside (ta, tb), then tb."""
    k0 = np.floor((ta - t0) / period + 1e-9) + 1
    grid = t0 + period * np.arange(k0, np.floor((tb - t0) / period + 1e-9) + 1)
    return np.concatenate([grid[(grid > ta) & (grid < tb)], [tb]])


def on_grid(t: np.ndarray, t0: float, t1: float, period: float) -> np.ndarray:
    """Which of the times ``t`` are grid points t0 + k * period (to 1e-6 of a period) or t1."""
    phase = ((t - t0) / period) % 1.0
    return np.isclose(phase, 0.0, atol=1e-6) | np.isclose(phase, 1.0, atol=1e-6) | (t == t1)


def integrate_segments(ode, t0: float, t1: float, x0, output_period: float, solve):
    """Integrate from (t0, x0) to t1 segment by segment: ``solve(ta, tb, x, outs, samples)``
    restarts the integrator at (ta, x) with the inputs held (``ode.hold(ta)`` done here) and
    appends to ``samples`` every step end up to tb (``outs`` None) or the state at each time of
    ``outs`` (the last is tb). Returns (t, x, steps, segments): strictly increasing times, the
    states there, the steps taken (counted on step output; 0 on a grid), the segments."""
    cuts = segment_cuts(ode, t0, t1)
    samples = Samples(t0, x0)
    x = np.array(x0, dtype=float)
    steps = 0
    for ta, tb in zip(cuts[:-1], cuts[1:]):
        if tb <= ta:
            continue
        ode.hold(ta)
        outs = output_times(t0, ta, tb, output_period) if output_period > 0 else None
        k = samples.k
        solve(ta, tb, x, outs, samples)
        if outs is None:
            steps += samples.k - k
        x = samples.last()
    t, X = samples.t[:samples.k], samples.x[:samples.k]
    if output_period > 0:
        on = on_grid(t, t0, t1, output_period)
        t, X = t[on], X[on]
    keep = np.concatenate([[True], np.diff(t) > 0])
    return t[keep], X[keep], steps, len(cuts) - 1
