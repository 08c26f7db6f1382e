"""Damping of a simulated oscillation: a damped-sinusoid fit of the transient, a sinusoid fit
of what is left at the end of the record.

* ``fit_transient(t, y, t_start)``: y = e^(-sigma tau) (a cos(wd tau) + b sin(wd tau))
  + c0 + c1 tau, tau = t - t0, over ``n_cycles`` damped periods from t0, the first peak (the
  largest excursion in the first half period) after ``t_start``. The offset and slope take a
  slow drift (spiral mode, washout). The first guess comes from a grid over (wd, zeta), each
  point solved for (a, b, c0, c1) by linear least squares, so it needs neither extrema nor a
  smooth signal; ``scipy.optimize.least_squares`` then refines (sigma, wd), the linear
  coefficients solved at each step. The window is the first ``n_cycles`` cycles because later
  ones are dominated by any sustained oscillation, which is not the transient's damping; where
  such an oscillation is found at the record's end, the fit also holds a sinusoid at its
  frequency.
* ``fit_sustained(t, y, tail_s)``: a sinusoid plus a line over the last ``tail_s`` seconds
  (the residual limit cycle); its amplitude is a least-squares amplitude, so measurement noise
  does not inflate it as a peak-to-peak reading would.

Times in s, frequencies in rad/s, amplitudes in the unit of y.
"""
from __future__ import annotations

import dataclasses as dc

import numpy as np
from scipy.optimize import least_squares

WD_RANGE_RADPS = (0.3, 10.0)   # rad/s, searched damped frequencies (assumed: the Dutch roll
#                                is 1-3 rad/s, the PCU and linkage modes lie far above 10)
ZETA_GRID = np.linspace(0.0, 0.9, 19)   # first-guess damping ratios
N_WD_GRID = 30                          # first-guess frequencies, log-spaced over WD_RANGE
SUSTAINED_OVER_TRANSIENT = 3.0   # a tail this many times the transient's extrapolated envelope
#                                  is a sustained oscillation, not the transient's last cycles
SUSTAINED_MIN_FRACTION = 0.01    # of the transient's amplitude: a smaller tail is left out of the
#   fit (measured on synthetic records: a 2 % one at the transient's frequency moves zeta up to
#   11 % if left out, under 1 % if fitted; below 1 % the extra term only fits the drift's bend)


@dc.dataclass(frozen=True)
class TransientFit:
    """A damped sinusoid fitted over ``window_s``; ``amplitude`` at the window's start."""
    zeta: float
    wn_radps: float
    amplitude: float
    window_s: tuple
    n_cycles: float
    r_squared: float
    sigma_per_s: float
    wd_radps: float
    coefficients: tuple          # the linear ones, in the order of ``_columns``
    sustained_radps: float = None   # frequency of the sustained term fitted with it, if any

    def envelope(self, t):
        """The transient's amplitude at times t (s), extrapolated past the window."""
        tau = np.asarray(t, float) - self.window_s[0]
        return self.amplitude * np.exp(-self.sigma_per_s * tau)

    def curve(self, t):
        """The fitted model (transient, drift and any sustained term) at times t (s)."""
        tau = np.asarray(t, float) - self.window_s[0]
        X = _columns(tau, self.sigma_per_s, self.wd_radps, self.sustained_radps)
        return X @ np.asarray(self.coefficients)


@dc.dataclass(frozen=True)
class SustainedFit:
    """A sinusoid plus a line fitted over ``window_s``."""
    amplitude: float
    frequency_radps: float
    window_s: tuple
    r_squared: float


def _columns(tau, sigma, wd, extra_wd):
    """The model's columns for fixed sigma, wd: the decaying pair, offset and slope, and a
    sustained pair at ``extra_wd`` (rad/s) when it is given."""
    e = np.exp(-sigma * tau)
    cols = [e * np.cos(wd * tau), e * np.sin(wd * tau), np.ones_like(tau), tau]
    if extra_wd is not None:
        cols += [np.cos(extra_wd * tau), np.sin(extra_wd * tau)]
    return np.column_stack(cols)


def _solve(tau, y, sigma, wd, extra_wd=None):
    """The linear coefficients and the residual vector for fixed sigma and wd."""
    X = _columns(tau, sigma, wd, extra_wd)
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    return coef, y - X @ coef


def _fit(tau, y, wd_range, zetas, extra_wd=None):
    """(sigma, wd, linear coefficients, residual sum of squares): the best point of a grid over
    (wd, zeta), refined by least squares over (sigma, wd) with the linear coefficients solved
    at every step (variable projection). ``zetas == [0]`` holds sigma at 0."""
    best = None
    for wd in np.geomspace(*wd_range, N_WD_GRID):
        for z in zetas:
            sigma = z / np.sqrt(1.0 - z * z) * wd
            ss = float(np.sum(_solve(tau, y, sigma, wd, extra_wd)[1] ** 2))
            if best is None or ss < best[0]:
                best = (ss, sigma, wd)
    _, sigma, wd = best
    if len(zetas) == 1 and zetas[0] == 0.0:
        res = least_squares(lambda q: _solve(tau, y, 0.0, q[0], extra_wd)[1], [wd],
                            bounds=([wd_range[0]], [wd_range[1]]))
        sigma, wd = 0.0, float(res.x[0])
    else:
        res = least_squares(lambda q: _solve(tau, y, q[0], q[1], extra_wd)[1], [sigma, wd],
                            bounds=([-np.inf, wd_range[0]], [np.inf, wd_range[1]]))
        sigma, wd = (float(v) for v in res.x)
    coef, r = _solve(tau, y, sigma, wd, extra_wd)
    return sigma, wd, coef, float(np.sum(r ** 2))


def _r_squared(y, ss):
    tot = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - ss / tot if tot > 0 else 0.0


def fit_sustained(t, y, tail_s: float, wd_range=WD_RANGE_RADPS) -> SustainedFit:
    """A sinusoid plus a line over the last ``tail_s`` seconds of the record."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    keep = t >= t[-1] - tail_s
    t, y = t[keep], y[keep]
    if len(t) < 20:
        raise ValueError(f"only {len(t)} samples in the last {tail_s} s")
    _, wd, coef, ss = _fit(t - t[0], y, wd_range, [0.0])
    return SustainedFit(amplitude=float(np.hypot(coef[0], coef[1])), frequency_radps=wd,
                        window_s=(float(t[0]), float(t[-1])), r_squared=_r_squared(y, ss))


def fit_transient(t, y, t_start: float, n_cycles: float = 2.0, sustained: SustainedFit = None,
                  wd_range=WD_RANGE_RADPS) -> TransientFit:
    """The damped sinusoid over the first ``n_cycles`` cycles after ``t_start``. A first fit over
    the whole record after ``t_start`` gives the damped period and the drift; the window starts
    at the largest excursion from that drift in the first half period, and lasts ``n_cycles``
    damped periods.

    With ``sustained`` (a ``fit_sustained`` of the same record) whose amplitude is more than
    ``SUSTAINED_OVER_TRANSIENT`` times the transient's envelope extrapolated to its window and
    more than ``SUSTAINED_MIN_FRACTION`` of the transient's amplitude, the model also holds a
    sinusoid at the sustained frequency (amplitude and phase free), so the limit cycle under
    the transient's last cycle does not pass for slower decay."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    keep = t >= t_start
    t, y = t[keep], y[keep]
    if len(t) < 20:
        raise ValueError(f"only {len(t)} samples after t = {t_start} s")
    tau = t - t[0]
    _, wd, coef, _ = _fit(tau, y, wd_range, ZETA_GRID)
    first = tau <= np.pi / wd
    i0 = int(np.argmax(np.abs(y - coef[2] - coef[3] * tau)[first]))
    tau, y = t[i0:] - t[i0], y[i0:]
    inside = tau <= n_cycles * 2.0 * np.pi / wd
    if inside.sum() < 20:
        raise ValueError(f"only {inside.sum()} samples in {n_cycles} cycles from t = {t[i0]} s")
    tau, y = tau[inside], y[inside]
    sigma, wd, coef, ss = _fit(tau, y, wd_range, ZETA_GRID)
    amp = float(np.hypot(coef[0], coef[1]))
    extra = None
    if sustained is not None:
        env = amp * np.exp(-sigma * (sustained.window_s[0] - t[i0]))
        if sustained.amplitude > max(SUSTAINED_OVER_TRANSIENT * env, SUSTAINED_MIN_FRACTION * amp):
            extra = sustained.frequency_radps
            sigma, wd, coef, ss = _fit(tau, y, wd_range, ZETA_GRID, extra)
            amp = float(np.hypot(coef[0], coef[1]))
    wn = float(np.hypot(sigma, wd))
    return TransientFit(zeta=sigma / wn, wn_radps=wn, amplitude=amp,
                        window_s=(float(t[i0]), float(t[i0] + tau[-1])), n_cycles=n_cycles,
                        r_squared=_r_squared(y, ss), sigma_per_s=sigma, wd_radps=wd,
                        coefficients=tuple(float(c) for c in coef), sustained_radps=extra)
