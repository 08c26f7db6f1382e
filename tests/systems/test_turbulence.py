"""Von Karman lateral turbulence: shaping filter vs exact PSD, seeded run variance and spectrum,
for both realizations (held noise in the diagram; smooth precomputed spline)."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput
from scipy.integrate import quad
from scipy.linalg import expm, solve_discrete_lyapunov
from scipy.signal import sosfreqz, welch

from yaw_drake.errors import InputError
from pydrake.systems.primitives import LinearSystem, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from yaw_drake.systems.turbulence import (NoTurbulence, VonKarmanLateral, add_turbulence,
                                          band_filter, band_knot_period, band_limit,
                                          band_limited_gust, filter_psd, held_noise_samples,
                                          seed_turbulence, shaping_filter, smooth_gust,
                                          von_karman_lateral_psd)

V = 175.6     # m/s, yaw-kick case TAS


def test_exact_psd_integrates_to_sigma_squared():
    p = VonKarmanLateral(sigma_m_per_s=1.3)
    var = quad(lambda w: von_karman_lateral_psd(w, 1.3, p.scale_m, V), 0, np.inf, limit=400)[0]
    assert var == pytest.approx(1.3 ** 2, rel=1e-4)


@pytest.mark.parametrize("order,psd_tol,var_tol", [(5, 0.03, 0.005), (3, 0.20, 0.045)])
def test_filter_psd_matches_von_karman(order, psd_tol, var_tol):
    """Stated tolerance: fit order 5 within 3 % over omega L/V in [1e-2, 1e3];
    MIL-HDBK order 3 within 20 %."""
    p = VonKarmanLateral(filter_order=order)
    t = p.scale_m / V
    w = np.logspace(-2, 3 if order == 5 else 1.5, 300) / t
    ratio = filter_psd(p, V, w) / von_karman_lateral_psd(w, 1.0, p.scale_m, V)
    assert np.max(np.abs(ratio - 1)) < psd_tol
    wg = np.concatenate([[0], np.logspace(-4, 4, 4000) / t])
    var = np.trapezoid(filter_psd(p, V, wg), wg)
    assert var == pytest.approx(1.0, abs=var_tol)


def _seeded_run(p, t_final):
    b = DiagramBuilder()
    port = add_turbulence(b, p, V, duration_s=t_final)
    lg = LogVectorOutput(port, b, p.sample_period_s)
    d = b.Build()
    ctx = d.CreateDefaultContext()
    seed_turbulence(d, ctx)
    Simulator(d, ctx).AdvanceTo(t_final)
    return lg.FindLog(ctx).data()[0]


@pytest.mark.parametrize("realization", ["held_noise", "smooth"])
def test_seeded_run_variance_and_spectrum(realization):
    p = VonKarmanLateral(sigma_m_per_s=1.0, seed=7, sample_period_s=0.02, realization=realization)
    y = _seeded_run(p, 1500.0)[2500:]                   # drop the first 50 s (start from rest)
    # exact expected variance of the zero-order-hold driven filter at the sample instants
    A, B, C, _ = shaping_filter(p, V, 1.0 / np.sqrt(p.sample_period_s))
    n, h = A.shape[0], p.sample_period_s
    M = expm(np.block([[A, B], [np.zeros((1, n + 1))]]) * h)
    Phi, Gam = M[:n, :n], M[:n, n:]
    P = solve_discrete_lyapunov(Phi, Gam @ Gam.T)
    var_exp = (C @ P @ C.T).item()
    assert var_exp == pytest.approx(1.0, abs=0.03)      # the hold loses ~1 % at h = 0.02 s
    # statistical standard error of the sample variance (autocorrelation of the discrete process)
    rho, Pk = [], P.copy()
    for _ in range(3000):
        rho.append((C @ Pk @ C.T).item() / var_exp)
        Pk = Phi @ Pk
    rel_se = np.sqrt(2 * (2 * np.sum(np.square(rho)) - 1) / len(y))
    assert rel_se < 0.1
    assert y.var() == pytest.approx(var_exp, rel=4 * rel_se)
    f, psd = welch(y, fs=1 / h, nperseg=4096)
    w, psd_w = 2 * np.pi * f, psd / (2 * np.pi)          # one-sided per rad/s
    exact = von_karman_lateral_psd(w, 1.0, p.scale_m, V)
    for lo, hi in [(0.2, 1.0), (1.0, 3.0), (3.0, 10.0)]:
        band = (w > lo) & (w < hi)
        ratio = np.mean(psd_w[band]) / np.mean(exact[band])
        print(f"band {lo}-{hi} rad/s: measured/exact PSD {ratio:.3f}")
        assert ratio == pytest.approx(1.0, abs=0.2)
    print(f"variance {y.var():.4f}, expected {var_exp:.4f}, rel se {rel_se:.4f}")


@pytest.mark.parametrize("realization", ["held_noise", "smooth", "band_limited"])
def test_seed_reproducible_and_distinct(realization):
    p = VonKarmanLateral(seed=3, sample_period_s=0.02, realization=realization)
    a, b = _seeded_run(p, 5.0), _seeded_run(p, 5.0)
    c = _seeded_run(VonKarmanLateral(seed=4, sample_period_s=0.02, realization=realization), 5.0)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 1e-3


def test_null_variant_and_bad_input():
    b = DiagramBuilder()
    port = add_turbulence(b, NoTurbulence(), V)
    d = b.Build()
    assert port.size() == 1 and port.Eval(
        port.get_system().GetMyContextFromRoot(d.CreateDefaultContext()))[0] == 0
    with pytest.raises(InputError, match="sample_period_s"):
        add_turbulence(DiagramBuilder(), VonKarmanLateral(sample_period_s=0.0), V)
    with pytest.raises(InputError, match="filter_order"):
        add_turbulence(DiagramBuilder(), VonKarmanLateral(filter_order=4), V)
    with pytest.raises(InputError, match="realization"):
        add_turbulence(DiagramBuilder(), VonKarmanLateral(realization="spline"), V, duration_s=1.0)
    with pytest.raises(InputError, match="duration"):
        add_turbulence(DiagramBuilder(), VonKarmanLateral(), V)


def test_smooth_equals_the_held_noise_filter_at_the_samples():
    """Same noise sequence, held over each period into the filter in Drake (RK3 at 1e-10):
    the smooth realization's samples are that run's values at the sample times."""
    p = VonKarmanLateral(sample_period_s=0.02)
    h, n = p.sample_period_s, 100
    w = np.random.default_rng(5).standard_normal(n)
    y = held_noise_samples(p, V, w)
    b = DiagramBuilder()
    tk = h * np.arange(n + 1)
    src = b.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(
        tk, np.append(w, 0.0).reshape(1, -1))))
    filt = b.AddSystem(LinearSystem(*shaping_filter(p, V, 1.0 / np.sqrt(h))))
    b.Connect(src.get_output_port(), filt.get_input_port())
    d = b.Build()
    sim = Simulator(d)
    sim.get_mutable_integrator().set_target_accuracy(1e-10)
    got = []
    for t in tk:
        sim.AdvanceTo(t)
        got.append(filt.get_output_port().Eval(filt.GetMyContextFromRoot(sim.get_context()))[0])
    assert np.max(np.abs(np.array(got) - y)) < 1e-6 * np.max(np.abs(y))


def test_smooth_gust_is_c2_with_no_events():
    """A C2 cubic through the samples (so the integrator is free to step over sample times),
    and the diagram holds no discrete state (the held noise's sample, updated by an event
    every period)."""
    p = VonKarmanLateral(sample_period_s=0.02)
    pp, t, y = smooth_gust(p, V, 2.0)
    assert t[-1] >= 2.0 and np.allclose([pp.value(tk)[0, 0] for tk in t], y, atol=1e-12)
    d2 = pp.derivative(2)
    jumps = [abs(d2.value(tk + 1e-9)[0, 0] - d2.value(tk - 1e-9)[0, 0]) for tk in t[1:-1]]
    assert max(jumps) < 1e-4 * np.max(np.abs([d2.value(tk)[0, 0] for tk in t]))
    for realization, events in (("smooth", 0), ("band_limited", 0), ("held_noise", 1)):
        b = DiagramBuilder()
        add_turbulence(b, VonKarmanLateral(realization=realization), V, duration_s=2.0)
        assert b.Build().CreateDefaultContext().num_discrete_state_groups() == events


# Welch with a Hann window and half-overlapping segments (scipy's default): one bin of one
# estimate has relative variance (1 + 2 c^2) / K over K segments, c = 0.167 the overlap
# correlation (Welch 1967); the mean over B adjacent bins divides it by B / (1 + 2 (2/3)^2 +
# 2 (1/6)^2), the Hann window's correlation of adjacent and next-adjacent bins' periodograms.
_WELCH_BIN_VAR = 1 + 2 * 0.167 ** 2
_HANN_BAND_VAR = 1 + 2 * (2 / 3) ** 2 + 2 * (1 / 6) ** 2


def _band_limited_expected(p):
    """(omega rad/s, one-sided PSD per rad/s) of the band_limited samples' process: the exact
    held-noise discretization's transfer function times the zero-phase low-pass's |H|^4."""
    A, B, C, _ = shaping_filter(p, V, 1.0 / np.sqrt(p.sample_period_s))
    n, h = A.shape[0], p.sample_period_s
    M = expm(np.block([[A, B], [np.zeros((1, n + 1))]]) * h)
    Phi, Gam = M[:n, :n], M[:n, n]
    theta, hlp = sosfreqz(band_filter(p), worN=2 ** 15)
    hd = np.array([C[0] @ np.linalg.solve(np.exp(1j * th) * np.eye(n) - Phi, Gam)
                   for th in theta])
    return theta / h, h / np.pi * np.abs(hd) ** 2 * np.abs(hlp) ** 4


def test_band_limited_spectrum_and_variance():
    """The default realization over 4 seeds x 1,200 s: its Welch PSD in the kept band against
    the Von Karman target, within 4 standard deviations of the estimator plus the shaping
    filter's own (computed) departure from the target there; its variance against the band-
    limited process's, within 4 standard errors of the sample variance."""
    seeds, t_run, t_drop, dt = (1, 2, 3, 4), 1200.0, 60.0, 0.02
    p0 = VonKarmanLateral(sigma_m_per_s=1.0)
    band = p0.band()
    assert band == pytest.approx(20.0) and band_knot_period(p0) >= 0.03
    ys = []
    for seed in seeds:
        pp, t, _ = band_limited_gust(VonKarmanLateral(seed=seed), V, t_run)
        ts = np.arange(t_drop, t_run, dt)
        ys.append(np.asarray(pp.vector_values(ts))[0])
    nperseg = 4096
    k_seg = (len(ys[0]) - nperseg) // (nperseg // 2) + 1
    w = 2 * np.pi * welch(ys[0], fs=1 / dt, nperseg=nperseg)[0]
    psd = np.mean([welch(y, fs=1 / dt, nperseg=nperseg)[1] for y in ys], 0) / (2 * np.pi)
    target = von_karman_lateral_psd(w, 1.0, p0.scale_m, V)
    we, se = _band_limited_expected(p0)
    model = np.interp(w, we, se) / target            # the realized process's own PSD / target
    for lo, hi in [(0.3, 1.0), (1.0, 3.0), (3.0, 8.0), (8.0, band)]:
        sel = (w >= lo) & (w <= hi)
        sd = np.sqrt(_WELCH_BIN_VAR * _HANN_BAND_VAR / (k_seg * sel.sum() * len(seeds)))
        bias = np.max(np.abs(model[sel] - 1))
        ratio = np.mean(psd[sel] / target[sel])
        print(f"{lo}-{hi} rad/s: PSD / Von Karman {ratio:.4f}, estimator sd {sd:.4f}, "
              f"filter's departure {bias:.4f}")
        assert bias < 0.04                           # the order-5 fit (3 %) and the low-pass
        assert abs(ratio - 1) < bias + 4 * sd
    # above the band the spectrum falls away (what was cut)
    assert np.mean(psd[w > 2 * band] / target[w > 2 * band]) < 0.05
    # variance: the band-limited process's, (2 pi / T) int S^2 d omega the sample variance's
    var_exp = np.trapezoid(se, we)
    var_se = np.sqrt(2 * np.pi / (len(seeds) * (t_run - t_drop)) * np.trapezoid(se ** 2, we))
    tail = quad(lambda x: von_karman_lateral_psd(x, 1.0, p0.scale_m, V), band, np.inf,
                limit=400)[0]
    print(f"variance {np.var(np.concatenate(ys)):.4f}, expected {var_exp:.4f} +- {var_se:.4f}"
          f" (Von Karman above the band {tail:.4f})")
    assert 1 - 2 * tail < var_exp < 1 - 0.5 * tail
    assert np.var(np.concatenate(ys)) == pytest.approx(var_exp, abs=4 * var_se)


def test_band_limited_defaults_and_limits():
    """The band defaults to 20 rad/s where the samples allow it, else to their limit; a band
    above that limit is refused; the realization starts near rest and is reproducible."""
    assert VonKarmanLateral(sample_period_s=0.05).band() == pytest.approx(band_limit(0.05))
    assert band_limit(0.05) < 20.0
    with pytest.raises(InputError, match="band_rad_per_s"):
        add_turbulence(DiagramBuilder(), VonKarmanLateral(sample_period_s=0.05,
                                                          band_rad_per_s=20.0), V,
                       duration_s=1.0)
    pp, t, y = band_limited_gust(VonKarmanLateral(), V, 5.0)
    assert np.allclose([pp.value(tk)[0, 0] for tk in t], y, atol=1e-12)
    assert abs(y[0]) < 0.05 * np.max(np.abs(y))
