"""Von Karman lateral turbulence: shaping filter vs exact PSD, seeded run variance and spectrum."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput
from scipy.integrate import quad
from scipy.linalg import expm, solve_discrete_lyapunov
from scipy.signal import welch

from yaw_drake.errors import InputError
from yaw_drake.systems.turbulence import (NoTurbulence, VonKarmanLateral, add_turbulence, filter_psd,
                                          seed_turbulence, shaping_filter, von_karman_lateral_psd)

V = 175.6     # m/s, yaw-kick case TAS


def test_exact_psd_integrates_to_sigma_squared():
    p = VonKarmanLateral(sigma_m_per_s=1.3)
    var = quad(lambda w: von_karman_lateral_psd(w, 1.3, p.scale_m, V), 0, np.inf, limit=400)[0]
    assert var == pytest.approx(1.3 ** 2, rel=1e-4)


@pytest.mark.parametrize("order,psd_tol,var_tol", [(5, 0.03, 0.005), (3, 0.20, 0.045)])
def test_filter_psd_matches_von_karman(order, psd_tol, var_tol):
    """Stated tolerance: fit order 5 within 3 % over omega L/V in [1e-2, 1e3]; MIL-HDBK order 3 within 20 %."""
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
    port = add_turbulence(b, p, V)
    lg = LogVectorOutput(port, b, p.sample_period_s)
    d = b.Build()
    ctx = d.CreateDefaultContext()
    seed_turbulence(d, ctx)
    Simulator(d, ctx).AdvanceTo(t_final)
    return lg.FindLog(ctx).data()[0]


def test_seeded_run_variance_and_spectrum():
    p = VonKarmanLateral(sigma_m_per_s=1.0, seed=7, sample_period_s=0.02)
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


def test_seed_reproducible_and_distinct():
    p = VonKarmanLateral(seed=3, sample_period_s=0.02)
    a, b = _seeded_run(p, 5.0), _seeded_run(p, 5.0)
    c = _seeded_run(VonKarmanLateral(seed=4, sample_period_s=0.02), 5.0)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 1e-3


def test_null_variant_and_bad_input():
    b = DiagramBuilder()
    port = add_turbulence(b, NoTurbulence(), V)
    d = b.Build()
    assert port.size() == 1 and port.Eval(port.get_system().GetMyContextFromRoot(d.CreateDefaultContext()))[0] == 0
    with pytest.raises(InputError, match="sample_period_s"):
        add_turbulence(DiagramBuilder(), VonKarmanLateral(sample_period_s=0.0), V)
    with pytest.raises(InputError, match="filter_order"):
        add_turbulence(DiagramBuilder(), VonKarmanLateral(filter_order=4), V)
