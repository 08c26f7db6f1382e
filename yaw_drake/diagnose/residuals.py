"""Residuals of a model against a record: the sensor calibration fit, the gap metric, the
likelihood with an effective sample size, the windows where the gap stands above noise and
nuisance, their regimes and features, and the whiteness of what remains.

Definitions (reported with every diagnosis):

* residual r_c = y_c - ((1 + a_c) m_c + b_c) on the compared samples of channel c, where the
  sensor scale a_c and bias b_c are fitted by bounded least squares within the sensors'
  tolerance (|a| <= ``scale_tol``, |b| <= ``bias_tol`` x span): a sensor's calibration is a
  nuisance, not an effect;
* ``raw_gap`` = sqrt(mean over channels of mean(r_c^2) / span_c^2): the RMS residual as a
  fraction of each channel's measured span (1st-99th percentile range), averaged over the
  channels in the mean-square sense; ``noise_floor`` the same with the noise standard
  deviations (second-difference estimate); ``excess`` = raw_gap^2 - noise_floor^2 and
  ``gap`` = sqrt(excess): the RMS disagreement that noise does not explain (the interface's
  gap_before / gap_after);
* likelihood: -2 log L = N_eff log(raw_gap^2), Gaussian in the span-normalized residuals with
  one variance profiled out (the fit minimizes the gap), where N_eff is the mean over the
  channels of n_eff,c = n_c (1 - rho_c) / (1 + rho_c), rho_c the lag-1 autocorrelation of a
  reference residual (AR(1) effective sample size), times the effective number of channels
  (participation ratio of their residual correlation): an information criterion on
  autocorrelated residuals, or on channels that repeat each other (rudder and piston), would
  otherwise overstate the evidence.
"""
from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from scipy.optimize import lsq_linear

from .timing import GAP_FACTOR, noise_sigma, span, valid_mask


@dc.dataclass
class Problem:
    """A record's residual problem: measured channels on their masks, noise, spans, tolerances."""
    t: np.ndarray
    channels: list
    y: dict
    masks: dict
    sigma: dict
    spans: dict
    scale_tol: float = 0.04
    bias_tol: float = 0.01
    n_eff: dict = dc.field(default_factory=dict)     # channel -> effective sample size
    file: str = ""

    @staticmethod
    def make(rec, drive, nuisance: float = 0.02):
        t = np.asarray(rec.t, float)
        y = {c: np.asarray(rec[c], float) for c in drive.outputs}   # NaN where not valid
        masks = {c: drive.masks[c] & np.isfinite(y[c]) for c in drive.outputs}
        spans = {c: max(span(y[c][masks[c]]), 1e-12) for c in drive.outputs}
        # the noise on each channel's own valid samples, within its runs (timing.noise_sigma)
        sigma = {c: max(noise_sigma(y[c], valid_mask(rec, c), t), 1e-5 * spans[c])
                 for c in drive.outputs}
        return Problem(t, list(drive.outputs), y, masks, sigma, spans,
                       scale_tol=2.0 * nuisance, bias_tol=0.5 * nuisance, file=rec.path)

    def n(self, c):
        return int(self.masks[c].sum())

    # ------------------------------------------------------------------
    def calibrate(self, c, m):
        """(a, b, residual) of channel c against model values m (full-length arrays)."""
        k = self.masks[c]
        y, mm = self.y[c][k], np.asarray(m, float)[k]
        bt = self.bias_tol * self.spans[c]
        cols, lo, hi = [], [], []
        for col, tol in ((mm, self.scale_tol), (np.ones_like(mm), bt)):
            if tol > 0:
                cols.append(col)
                lo.append(-tol)
                hi.append(tol)
        x = lsq_linear(np.column_stack(cols), y - mm, bounds=(lo, hi)).x if cols else []
        x = list(x)
        a = x.pop(0) if self.scale_tol > 0 else 0.0
        b = x.pop(0) if bt > 0 else 0.0
        return float(a), float(b), y - (1.0 + a) * mm - b

    def residuals(self, model_y: dict) -> dict:
        return {c: self.calibrate(c, model_y[c])[2] for c in self.channels}

    def raw_gap(self, res: dict) -> float:
        return math.sqrt(np.mean([np.mean(res[c] ** 2) / self.spans[c] ** 2
                                  for c in self.channels]))

    def gap(self, res: dict) -> float:
        return math.sqrt(self.excess(res))

    def noise_floor(self) -> float:
        return math.sqrt(np.mean([(self.sigma[c] / self.spans[c]) ** 2 for c in self.channels]))

    def excess(self, res: dict) -> float:
        return max(self.raw_gap(res) ** 2 - self.noise_floor() ** 2, 0.0)

    def above_floor(self, excess: float) -> bool:
        """Whether the gap an ``excess`` stands for (``gap``: its square root) is above the
        noise floor: a difference the noise does not hide."""
        return math.sqrt(max(excess, 0.0)) > self.noise_floor()

    def channel_gaps(self, res: dict) -> dict:
        return {c: float(math.sqrt(np.mean(res[c] ** 2)) / self.spans[c]) for c in self.channels}

    def set_n_eff(self, res: dict):
        """Effective sample sizes of a reference residual: per channel (AR(1)), and in all,
        their mean times the effective number of channels (participation ratio of the
        channels' residual correlation: duplicated channels count once)."""
        self.n_eff = {c: effective_sample_size(res[c]) for c in self.channels}
        self.channels_eff = effective_channels(self, res)

    def total_n_eff(self) -> float:
        return float(np.mean(list(self.n_eff.values())) * getattr(self, "channels_eff",
                                                                  len(self.channels)))

    def m2ll(self, res: dict) -> float:
        """-2 log L (module doc): N_eff log(mean-square residual / span^2)."""
        if not self.n_eff:
            self.set_n_eff(res)
        s = self.raw_gap(res) ** 2
        return float(self.total_n_eff() * math.log(max(s, 0.25 * self.noise_floor() ** 2,
                                                         1e-300)))


def effective_channels(p: Problem, res: dict) -> float:
    common = np.ones(len(p.t), bool)
    for c in p.channels:
        common &= p.masks[c]
    if len(p.channels) < 2 or common.sum() < 10:
        return float(len(p.channels))
    cols = []
    for c in p.channels:
        full = np.full(len(p.t), np.nan)
        full[p.masks[c]] = res[c]
        cols.append(full[common])
    x = np.array(cols)
    x = x - x.mean(axis=1, keepdims=True)
    sd = x.std(axis=1)
    if np.any(sd <= 0):
        return float(len(p.channels))
    r = np.corrcoef(x)
    lam = np.clip(np.linalg.eigvalsh(r), 0.0, None)
    return float(lam.sum() ** 2 / (lam ** 2).sum())


def effective_sample_size(r) -> float:
    """n (1 - rho) / (1 + rho), rho the lag-1 autocorrelation clipped to [0, 0.999]; >= 1."""
    r = np.asarray(r, float)
    n = len(r)
    if n < 3:
        return float(n)
    x = r - r.mean()
    den = float(x @ x)
    rho = float(x[1:] @ x[:-1]) / den if den > 0 else 0.0
    rho = min(max(rho, 0.0), 0.999)
    return max(1.0, n * (1.0 - rho) / (1.0 + rho))


def whiteness(r, lags=(10, 20)) -> dict:
    """Ljung-Box test of a residual (statsmodels): p-values at ``lags`` and the lag-1
    autocorrelation; white at 5 % when every p-value exceeds 0.05."""
    from statsmodels.stats.diagnostic import acorr_ljungbox
    r = np.asarray(r, float)
    lags = [k for k in lags if k < len(r) // 2]
    out = {"lag1_autocorrelation": _rho1(r)}
    if not lags or np.ptp(r) == 0:
        out.update({"ljung_box_p": {}, "white_at_5pct": None})
        return out
    lb = acorr_ljungbox(r - r.mean(), lags=lags)
    p = {int(k): float(v) for k, v in zip(lags, lb["lb_pvalue"])}
    out.update({"ljung_box_p": p, "white_at_5pct": bool(min(p.values()) > 0.05)})
    return out


def _rho1(r):
    x = r - r.mean()
    den = float(x @ x)
    return float(x[1:] @ x[:-1]) / den if den > 0 else 0.0


# ---------------------------------------------------------------------------
# localization
def full_residual(p: Problem, c, m) -> np.ndarray:
    """The residual of channel c at every sample (NaN off its mask)."""
    a, b, r = p.calibrate(c, m)
    out = np.full(len(p.t), np.nan)
    out[p.masks[c]] = r
    return out


def windows(p: Problem, model_y: dict, floor: float, min_len_s: float = 0.05,
            merge_s: float = 0.15, max_windows: int = 8) -> list:
    """Intervals where a channel's moving RMS residual (over 0.1 s) stands above
    max(3 sigma_c, floor * span_c): [{'t0_s', 't1_s', 'channel', 'rms', 'peak', 'energy'}],
    largest energy first. A channel sampled more slowly than the record's time base (its
    compared samples' median spacing over 1.5 of the record's) is read on its own samples,
    its energy per unit time as the others'."""
    dt = float(np.median(np.diff(p.t)))
    out = []
    for c in p.channels:
        r = full_residual(p, c, model_y[c])
        tc, step = p.t, dt
        own = np.flatnonzero(p.masks[c])
        if len(own) > 2 and float(np.median(np.diff(p.t[own]))) > GAP_FACTOR * dt:
            tc, r = p.t[own], r[own]
            step = float(np.median(np.diff(tc)))
        w = max(5, int(round(0.1 / step)))
        r0 = np.where(np.isnan(r), 0.0, r)
        ms = np.convolve(r0 ** 2, np.ones(w) / w, mode="same")
        level = max(3.0 * p.sigma[c], floor * p.spans[c])
        above = (np.sqrt(ms) > level) & ~np.isnan(r)
        for i0, i1 in _runs(above, int(round(merge_s / step))):
            if tc[i1] - tc[i0] < min_len_s:
                continue
            seg = r0[i0:i1 + 1]
            out.append({"t0_s": float(tc[i0]), "t1_s": float(tc[i1]), "channel": c,
                        "rms": float(math.sqrt(np.mean(seg ** 2))),
                        "rms_of_span": float(math.sqrt(np.mean(seg ** 2)) / p.spans[c]),
                        "peak": float(seg[np.argmax(np.abs(seg))]),
                        "energy": float(np.sum(seg ** 2) / p.spans[c] ** 2 * step / dt)})
    out.sort(key=lambda w_: -w_["energy"])
    return out[:max_windows]


def _runs(mask, merge):
    """(start, end) index pairs of the True runs of ``mask``, joining runs closer than ``merge``."""
    idx = np.flatnonzero(mask)
    if not len(idx):
        return []
    runs, s, e = [], idx[0], idx[0]
    for i in idx[1:]:
        if i - e <= merge + 1:
            e = i
        else:
            runs.append((s, e))
            s = e = i
    runs.append((s, e))
    return runs


def regimes(p: Problem, window: dict, base: dict) -> dict:
    """The regime of a window from the baseline's signals, and the residual's features there."""
    t = p.t
    k = (t >= window["t0_s"]) & (t <= window["t1_s"])
    tags, feats = [], {}
    vel = base.get("v:pedal_pivot")
    rud_v = base.get("v:rudder_hinge")
    load = base.get("piston_force_N")
    if vel is not None and rud_v is not None:
        vmax = max(np.max(np.abs(rud_v)), 1e-12)
        vw = np.abs(rud_v[k])
        if np.median(vw) < 0.05 * vmax:
            tags.append("near zero velocity")
        if np.max(vw) > 0.5 * vmax:
            tags.append("high rate")
        s = np.sign(_smooth(rud_v)[k])
        s2 = np.sign(_smooth(vel)[k]) if vel is not None else s
        if np.any(np.abs(np.diff(s[s != 0])) > 1) or np.any(np.abs(np.diff(s2[s2 != 0])) > 1):
            tags.append("at reversals")
    if load is not None and np.max(np.abs(load)) > 0:
        if np.max(np.abs(load[k])) > 0.5 * np.max(np.abs(load)):
            tags.append("high load")
    c = window["channel"]
    r = full_residual(p, c, base[c])[k]
    tr = t[k][~np.isnan(r)]
    r = r[~np.isnan(r)]
    if len(r) >= 16:
        dt = float(np.median(np.diff(tr)))      # the channel's own spacing (a slower one's)
        spec = np.abs(np.fft.rfft(r - r.mean()))
        f = np.fft.rfftfreq(len(r), dt)
        j = int(np.argmax(spec[1:])) + 1
        feats["dominant_frequency_Hz"] = float(f[j])
        offset = np.mean(r) ** 2 > np.var(r)         # mostly an offset over the window
        feats["band"] = ("quasi-static" if offset or f[j] < 0.5 else
                         "0.5-3 Hz" if f[j] < 3 else "3-10 Hz" if f[j] < 10 else "above 10 Hz")
    if len(r):
        feats["mean_of_span"] = float(np.mean(r) / p.spans[c])
        feats["rms_of_span"] = float(math.sqrt(np.mean(r ** 2)) / p.spans[c])
        if rud_v is not None and len(r) == int(k.sum()):
            sv = np.sign(rud_v[k])
            if np.std(sv) > 0 and np.std(r) > 0:
                feats["correlation_with_velocity_sign"] = float(np.corrcoef(r, sv)[0, 1])
        pos = base.get(c)
        if pos is not None and len(r) == int(k.sum()) and np.std(pos[k]) > 0 and np.std(r) > 0:
            feats["correlation_with_signal"] = float(np.corrcoef(r, pos[k])[0, 1])
    return {"regime": tags or ["steady"], "features": feats}


def _smooth(v, n=5):
    v = np.asarray(v, float)
    return np.convolve(v, np.ones(n) / n, mode="same") if len(v) > n else v


def window_gaps(p: Problem, wins: list, res_full: dict) -> list:
    """RMS residual / span of each window's channel, for a model's full residuals."""
    out = []
    for w in wins:
        c = w["channel"]
        k = (p.t >= w["t0_s"]) & (p.t <= w["t1_s"])
        r = res_full[c][k]
        r = r[~np.isnan(r)]
        out.append(float(math.sqrt(np.mean(r ** 2)) / p.spans[c]) if len(r) else float("nan"))
    return out
