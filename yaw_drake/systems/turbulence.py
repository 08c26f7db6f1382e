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
Two realizations of that same process (``realization``):
* ``smooth`` (default): the exact samples x_{k+1} = Phi x_k + Gamma w_k of the held-noise
  filter (Phi = e^{A h}, Gamma = int_0^h e^{A s} ds B; numpy's generator, ``seed``) are
  computed before the run and joined by a C2 cubic spline in a TrajectorySource. The gust is
  then a smooth function of time with no events: the integrator's steps are its own (no
  step ends at the samples, no input discontinuity in the filter). Measured on kick_and_rest
  (60 s, Radau3 1e-3, max step 10 ms, so that the steps end near the samples anyway): the
  same cost, 208k evaluations smooth and 212k held (docs/performance.md).
* ``held_noise``: Drake's RandomSource (a discrete event every ``sample_period_s``) into the
  filter in the diagram. Seeding: RandomSource's seed lives in its context; call
  ``seed_turbulence(diagram, context)`` after creating the root context.
Between the samples the two differ only above the hold's band (~0.3/h rad/s); at the samples
the smooth form equals the held-noise filter driven by the same w_k
(tests/systems/test_turbulence.py).
"""

import dataclasses as dc
import typing

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.trajectories import PiecewisePolynomial
from pydrake.systems.primitives import (ConstantVectorSource, LinearSystem, RandomSource,
                                        TrajectorySource)
from scipy.linalg import expm

from ..errors import require, require_positive
from ..units import FOOT

# order-5 fit of R(x), x = omega L / V (see module docstring): corner frequencies in x
_FIT5_ZEROS = (0.3865209, 6.29823263, 45.04023376, 334.78205773)
_FIT5_POLES = (0.48317759, 1.21477639, 8.73562667, 62.58141108, 480.56426761)
_MIL_NUM = (1.0, 2.7478, 0.3398)            # ascending powers of x
_MIL_DEN = (1.0, 2.9958, 1.9754, 0.1539)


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
    realization: str = "smooth"       # smooth: precomputed samples, C2 spline, no events;
                                      # held_noise: RandomSource events into the filter (module doc)

    def check(self, path):
        require_positive(self, path, "sigma_m_per_s", allow_zero=True)
        require_positive(self, path, "scale_m", "sample_period_s")
        require(self.filter_order in (3, 5), f"{path}.filter_order",
                f"must be 3 or 5, got {self.filter_order}")
        require(self.realization in REALIZATIONS, f"{path}.realization",
                f"must be one of {', '.join(REALIZATIONS)}, got {self.realization!r}")


REALIZATIONS = ("smooth", "held_noise")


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


def add_turbulence(builder, params: Turbulence, airspeed_m_per_s: float, name: str = "turbulence",
                   duration_s: float = None):
    """Add the gust source; returns its OutputPort (1: lateral gust velocity, m/s). The smooth
    realization is computed over [0, ``duration_s``] and holds its last value after it."""
    params.check("turbulence")
    if isinstance(params, NoTurbulence):
        return builder.AddNamedSystem(f"{name}_zero", ConstantVectorSource([0.0])).get_output_port()
    require(airspeed_m_per_s > 0, "turbulence.airspeed_m_per_s",
            f"must be > 0, got {airspeed_m_per_s}")
    if params.realization == "smooth":
        require(duration_s is not None and duration_s > 0, "turbulence.realization",
                "smooth needs the run's duration (add_turbulence(..., duration_s=...))")
        pp, _, _ = smooth_gust(params, airspeed_m_per_s, duration_s)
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
