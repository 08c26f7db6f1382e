"""Von Karman lateral turbulence (thesis sec. 2.2.3, App. A) as a shaped, seeded white noise.

Exact spectrum (Hoblit, thesis App. A; the OCR's 1.139 is 1.339), one-sided in the
spatial frequency Omega (rad/m), integrating to sigma^2:
    Phi(Omega) = sigma^2 (L / pi) (1 + 8/3 (1.339 L Omega)^2) / (1 + (1.339 L Omega)^2)^(11/6),
and in time at airspeed V (omega = V Omega, rad/s): Phi(omega) = sigma^2 (T / pi) R(omega T),
T = L / V, R(x) the bracket above. L = 2500 ft is Hoblit's scale (= 2 L_v of MIL-F-8785C).

Shaping filter: H(s) = sigma sqrt(T) G(s T) driven by unit-intensity white noise w
(E[w(t) w(t+tau)] = delta(tau)) gives the one-sided PSD |H|^2 / pi = sigma^2 T/pi |G|^2,
so |G(j x)|^2 must approximate R(x). Two approximations of G:
* order 5 (default): real poles/zeros fitted here by least squares on log R over
  x = omega T in [1e-2, 1e3]; max PSD error 2.9 %, variance 99.8 % of sigma^2;
* order 3: MIL-HDBK-1797's (1 + 2.7478 x + 0.3398 x^2)/(1 + 2.9958 x + 1.9754 x^2 + 0.1539 x^3)
  (s -> x), PSD error up to 18 % below omega T = 40, variance 96 %; it rolls off as
  omega^-2 instead of omega^-5/3.
Discrete white noise: Drake's RandomSource holds a N(0, 1) sample over each period h;
that sequence has two-sided PSD h sinc^2 (flat = h below ~1/h rad/s), i.e. intensity h.
Dividing by sqrt(h) gives unit intensity: the filter input gain is sigma sqrt(T / h).
The hold makes the gust PSD fall below the exact one above ~0.3/h rad/s (about 30 rad/s
at h = 0.01 s); the Dutch roll (2 rad/s) and the aircraft modes lie far below.
Three realizations of that same process (``realization``):
* ``band_limited`` (default): the exact samples below, low-passed without phase (Butterworth
  of order 8 forward and backward, corner 1.4 x the band: the PSD within 1 % up to the band,
  -6 dB at the corner), kept every ``band_knot_period`` (the knots' Nyquist frequency 3x
  the corner) and joined by a C2 cubic. The band (``band_rad_per_s``) defaults to 20 rad/s,
  or to pi / (4.2 h) where the sample period h does not allow it (kick_and_rest's 0.05 s:
  15 rad/s). Why 20 rad/s: what the gust drives lies below it, the Dutch roll (~2 rad/s), the
  roll mode (2.6 rad/s cruise, 4.3 yaw-kick case) and the yaw damper's loop; above it the
  Von Karman spectrum holds 4 % of sigma^2 (its -5/3 tail): measured on ch5_kick_closed_loop
  30 s, bands of 10, 20 and 40 rad/s give the same steps (21.5-23k) and
  the rudder's peaks of 20 and 40 rad/s agree to 1e-5 deg (docs/performance.md). The step
  size is no longer the gust's: the spline through the raw samples has a third derivative
  that jumps at every knot by as much as the signal's own (its content up to the samples'
  Nyquist frequency), which a variable-order BDF cannot step over at its higher orders; a
  band-limited signal's spline has jumps as small as its content near the knots' Nyquist
  frequency, which the low-pass has removed. Its variance is the
  band's, sigma^2 less the tail cut (0.967 sigma^2 at 20 rad/s and h = 10 ms).
* ``smooth``: the exact samples x_{k+1} = Phi x_k + Gamma w_k of the held-noise filter
  (Phi = e^{A h}, Gamma = int_0^h e^{A s} ds B; numpy's generator, ``seed``) are computed
  before the run and joined by a C2 cubic spline in a TrajectorySource. The gust is then a
  smooth function of time with no events (no step ends at the samples, no input
  discontinuity in the filter), but its knots set the step size (above). Measured on
  kick_and_rest (60 s, Radau3 1e-3, max step 10 ms, so that the steps end near the samples
  anyway): the same cost, 208k evaluations smooth and 212k held (docs/performance.md).
* ``held_noise``: Drake's RandomSource (a discrete event every ``sample_period_s``) into the
  filter in the diagram. Seeding: RandomSource's seed lives in its context; call
  ``seed_turbulence(diagram, context)`` after creating the root context.
``band_limited`` and ``smooth`` draw the same noise sequence for a seed. Between the samples
``smooth`` and ``held_noise`` differ only above the hold's band (~0.3/h rad/s); at the samples
the smooth form equals the held-noise filter driven by the same w_k
(tests/systems/test_turbulence.py).
"""

import dataclasses as dc
import functools
import typing

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.trajectories import PiecewisePolynomial
from pydrake.systems.primitives import (ConstantVectorSource, LinearSystem, RandomSource,
                                        TrajectorySource)
from scipy.linalg import expm
from scipy.signal import butter, sosfiltfilt

from ..errors import require, require_positive
from ..units import FOOT

# order-5 fit of R(x), x = omega L / V (see module docstring): corner frequencies in x
_FIT5_ZEROS = (0.3865209, 6.29823263, 45.04023376, 334.78205773)
_FIT5_POLES = (0.48317759, 1.21477639, 8.73562667, 62.58141108, 480.56426761)
_MIL_NUM = (1.0, 2.7478, 0.3398)            # ascending powers of x
_MIL_DEN = (1.0, 2.9958, 1.9754, 0.1539)
# band_limited realization (module doc)
BAND_RAD_PER_S = 20.0        # the band kept by default (module doc: why)
_BAND_CUTOFF = 1.4           # the low-pass's corner over the band: the PSD within 1 % below it
_BAND_ORDER = 8              # Butterworth order of each pass (zero phase: two passes)
_KNOT_NYQUIST = 3.0          # the knots' Nyquist frequency over the low-pass's corner


@dc.dataclass
class NoTurbulence:
    """Null variant: zero gust."""

    def check(self, path):
        pass


@dc.dataclass
class VonKarmanLateral:
    """Lateral Von Karman gust v_g (m/s, along body +y)."""
    sigma_m_per_s: float = 1.0        # assumed: light turbulence
                                      # (MIL-F-8785C light ~ 1-1.5 m/s at 15,000 ft)
    scale_m: float = 2500.0 * FOOT    # App. A: L = 2500 ft
    seed: int = 1                     # noise seed (numpy generator, or RandomSource via
                                      # seed_turbulence)
    sample_period_s: float = 0.01     # white-noise hold period;
                                      # thesis flight model ran at 100 Hz (sec. 2.2.4)
    filter_order: int = 5             # 5: fitted filter; 3: MIL-HDBK-1797 approximation
    realization: str = "band_limited"  # band_limited: the exact samples low-passed, a C2
                                      # spline with knots at band_knot_period(), no events;
                                      # smooth: a C2 spline through the exact samples;
                                      # held_noise: RandomSource events into the filter (module doc)
    band_rad_per_s: typing.Optional[float] = None   # rad/s, band_limited: the band kept
                                      # (PSD within 1 %); None: BAND_RAD_PER_S or the samples'
                                      # limit, the smaller (band(); module doc)

    def check(self, path):
        require_positive(self, path, "sigma_m_per_s", allow_zero=True)
        require_positive(self, path, "scale_m", "sample_period_s")
        require(self.filter_order in (3, 5), f"{path}.filter_order",
                f"must be 3 or 5, got {self.filter_order}")
        require(self.realization in REALIZATIONS, f"{path}.realization",
                f"must be one of {', '.join(REALIZATIONS)}, got {self.realization!r}")
        if self.band_rad_per_s is not None:
            require_positive(self, path, "band_rad_per_s")
            top = band_limit(self.sample_period_s)
            require(self.realization != "band_limited" or self.band_rad_per_s <= top,
                    f"{path}.band_rad_per_s",
                    f"must be at most {top:.4g} rad/s at sample_period_s "
                    f"{self.sample_period_s:g} s (pi / sample_period_s / "
                    f"{_KNOT_NYQUIST * _BAND_CUTOFF:g}), got {self.band_rad_per_s:g}")

    def band(self) -> float:
        """The band_limited realization's band (rad/s): ``band_rad_per_s``, or by default
        BAND_RAD_PER_S where the sample period allows it."""
        if self.band_rad_per_s is not None:
            return float(self.band_rad_per_s)
        return min(BAND_RAD_PER_S, band_limit(self.sample_period_s))


REALIZATIONS = ("band_limited", "smooth", "held_noise")


def band_limit(sample_period_s: float) -> float:
    """The widest band (rad/s) the band_limited realization keeps at this sample period: the
    low-pass's corner a third of the samples' Nyquist frequency (then a knot at every
    sample)."""
    return np.pi / sample_period_s / (_KNOT_NYQUIST * _BAND_CUTOFF)


Turbulence = typing.Union[NoTurbulence, VonKarmanLateral]


def von_karman_lateral_psd(omega, sigma, scale_m, airspeed):
    """Exact one-sided temporal PSD (m^2/s^2 per rad/s) at omega (rad/s)."""
    a = 1.339 * scale_m * np.asarray(omega, float) / airspeed
    return (sigma ** 2 * scale_m / (np.pi * airspeed) * (1 + 8.0 / 3.0 * a * a)
            / (1 + a * a) ** (11.0 / 6.0))


def _normalized_polys(order):
    """(num, den) in ascending powers of x = s T, with G(0) = 1."""
    if order == 3:
        return np.array(_MIL_NUM), np.array(_MIL_DEN)
    num, den = np.array([1.0]), np.array([1.0])
    for z in _FIT5_ZEROS:
        num = np.convolve(num, [1.0, 1.0 / z])
    for p in _FIT5_POLES:
        den = np.convolve(den, [1.0, 1.0 / p])
    return num, den


def shaping_filter(params: VonKarmanLateral, airspeed_m_per_s: float, white_gain: float = 1.0):
    """(A, B, C, D) of H(s) = white_gain * sigma sqrt(T) G(s T), controllable canonical form."""
    t = params.scale_m / airspeed_m_per_s
    num, den = _normalized_polys(params.filter_order)
    num = num * t ** np.arange(len(num))          # powers of s
    den = den * t ** np.arange(len(den))
    n = len(den) - 1
    a = den[:n] / den[n]                          # monic: s^n + a_{n-1} s^{n-1} + ... + a_0
    b = np.zeros(n)
    b[:len(num)] = num / den[n]
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = -a
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    C = (white_gain * params.sigma_m_per_s * np.sqrt(t) * b).reshape(1, n)
    return A, B, C, np.zeros((1, 1))


def filter_psd(params: VonKarmanLateral, airspeed_m_per_s: float, omega):
    """One-sided PSD of the filter output for unit-intensity white noise: |H(j omega)|^2 / pi."""
    A, B, C, _ = shaping_filter(params, airspeed_m_per_s)
    out = []
    for w in np.atleast_1d(omega):
        h = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B)
        out.append(abs(h[0, 0]) ** 2 / np.pi)
    return np.array(out)


def held_noise_samples(params: VonKarmanLateral, airspeed_m_per_s: float, noise):
    """Gust (m/s) at t_k = k h, k = 0..len(noise), of the filter (zero initial state) driven by
    the unit-variance sequence ``noise`` held over each period h: the exact discretization."""
    A, B, C, _ = shaping_filter(params, airspeed_m_per_s, 1.0 / np.sqrt(params.sample_period_s))
    n = A.shape[0]
    M = expm(np.block([[A, B], [np.zeros((1, n + 1))]]) * params.sample_period_s)
    phi, gam = M[:n, :n], M[:n, n]
    x = np.zeros((len(noise) + 1, n))
    for k, w in enumerate(noise):
        x[k + 1] = phi @ x[k] + gam * w
    return x @ C[0]


def smooth_gust(params: VonKarmanLateral, airspeed_m_per_s: float, duration_s: float):
    """The ``smooth`` realization over [0, duration_s]: (PiecewisePolynomial, sample times,
    samples). A few samples beyond the end keep the spline's end condition away from the run."""
    h = params.sample_period_s
    n = int(np.ceil(duration_s / h)) + 4
    noise = np.random.default_rng(params.seed).standard_normal(n)
    y = held_noise_samples(params, airspeed_m_per_s, noise)
    t = h * np.arange(n + 1)
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(t, y.reshape(1, -1), True), t, y


def band_filter(params: VonKarmanLateral):
    """The zero-phase low-pass of the ``band_limited`` realization as second-order sections at
    the samples' rate (applied forward and backward: its PSD gain is |H|^4)."""
    wc = _BAND_CUTOFF * params.band()
    return butter(_BAND_ORDER, wc / (2 * np.pi), fs=1.0 / params.sample_period_s, output="sos")


def band_knot_period(params: VonKarmanLateral) -> float:
    """The knot period of the ``band_limited`` realization: the largest multiple of the sample
    period whose Nyquist frequency is at least ``_KNOT_NYQUIST`` times the low-pass's corner."""
    h = params.sample_period_s
    m = int(np.floor(np.pi / (_KNOT_NYQUIST * _BAND_CUTOFF * params.band() * h)))
    return h * max(m, 1)


def band_limited_gust(params: VonKarmanLateral, airspeed_m_per_s: float, duration_s: float):
    """The ``band_limited`` realization over [0, duration_s]: (PiecewisePolynomial, knot times,
    knot values). The exact samples of ``smooth`` (the same seed, the same noise sequence),
    zero before t = 0 (the filter starts at rest), low-passed without phase (``band_filter``),
    then kept at every ``band_knot_period`` and joined by a C2 cubic. Samples run on beyond
    the end so that neither the backward pass's start nor the spline's end condition reaches
    the run."""
    h = params.sample_period_s
    sos = band_filter(params)
    pad = int(np.ceil(20 * 2 * np.pi / (_BAND_CUTOFF * params.band()) / h))
    n = int(np.ceil(duration_s / h)) + pad
    noise = np.random.default_rng(params.seed).standard_normal(n)
    y = held_noise_samples(params, airspeed_m_per_s, noise)            # y[k] at k h
    y = sosfiltfilt(sos, np.concatenate([np.zeros(pad), y]), padtype=None)[pad:]
    m = int(round(band_knot_period(params) / h))
    yk = y[::m]
    t = h * m * np.arange(len(yk))
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(t, yk.reshape(1, -1),
                                                                     True), t, yk


@functools.lru_cache(maxsize=8)
def _gust(fields: tuple, airspeed_m_per_s: float, duration_s: float):
    """The smooth or band_limited realization's spline, one per (parameters, airspeed,
    duration) in a process: the runs of a study that share them share one object (read only:
    a TrajectorySource keeps its own copy, the compiled ODE reads its segments)."""
    params = VonKarmanLateral(*fields)
    gust = smooth_gust if params.realization == "smooth" else band_limited_gust
    return gust(params, airspeed_m_per_s, duration_s)[0]


def add_turbulence(builder, params: Turbulence, airspeed_m_per_s: float, name: str = "turbulence",
                   duration_s: float = None):
    """Add the gust source; returns its OutputPort (1: lateral gust velocity, m/s). The smooth
    realization is computed over [0, ``duration_s``] and holds its last value after it."""
    params.check("turbulence")
    if isinstance(params, NoTurbulence):
        return builder.AddNamedSystem(f"{name}_zero", ConstantVectorSource([0.0])).get_output_port()
    require(airspeed_m_per_s > 0, "turbulence.airspeed_m_per_s",
            f"must be > 0, got {airspeed_m_per_s}")
    if params.realization in ("smooth", "band_limited"):
        require(duration_s is not None and duration_s > 0, "turbulence.realization",
                f"{params.realization} needs the run's duration "
                f"(add_turbulence(..., duration_s=...))")
        pp = _gust(dc.astuple(params), float(airspeed_m_per_s), float(duration_s))
        src = builder.AddNamedSystem(f"{name}_gust", TrajectorySource(pp, 0, True))
        src._yaw_trajectory = pp          # for integrators outside Drake (engine.flatten)
        return src.get_output_port()
    src = builder.AddNamedSystem(f"{name}_noise", RandomSource(
        RandomDistribution.kGaussian, 1, params.sample_period_s))
    src._yaw_seed = int(params.seed)
    src._yaw_sample_period_s = float(params.sample_period_s)   # its events (engine.flatten)
    A, B, C, D = shaping_filter(params, airspeed_m_per_s, 1.0 / np.sqrt(params.sample_period_s))
    filt = builder.AddNamedSystem(f"{name}_filter", LinearSystem(A, B, C, D))
    builder.Connect(src.get_output_port(), filt.get_input_port())
    return filt.get_output_port()


def seed_turbulence(diagram, root_context):
    """Give every RandomSource added by add_turbulence its parameter seed (deterministic runs)."""
    for s in diagram.GetSystems():
        seed = getattr(s, "_yaw_seed", None)
        if seed is not None:
            s.SetRandomContext(s.GetMyMutableContextFromRoot(root_context), RandomGenerator(seed))
