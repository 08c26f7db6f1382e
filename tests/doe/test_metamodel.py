"""Metamodels over the unit cube: the cross-validated Q2 and residual against a fresh test
sample, and P(exceed) with the residual counted against the share of fresh noisy runs."""
import dataclasses

import numpy as np
import pytest
from scipy import integrate, stats

from yaw_drake.doe import metamodel as mm
from yaw_drake.errors import InputError


def ishigami(U, a=7.0, b=0.1):
    X = -np.pi + 2 * np.pi * np.asarray(U)
    return np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])


def _test_q2(meta, f, dim, rng):
    Ut = rng.random((4000, dim))
    yt = f(Ut)
    err = yt - meta.predict(Ut)
    return 1 - np.mean(err ** 2) / np.var(yt), float(np.sqrt(np.mean(err ** 2)))


def test_pce_on_ishigami_cross_validation_predicts_the_test_error():
    rng = np.random.default_rng(0)
    U = rng.random((300, 3))
    meta = mm.fit(U, ishigami(U))
    q2, rmse = _test_q2(meta, ishigami, 3, rng)
    assert meta.kind == "pce" and meta.n == 300
    assert meta.q2 > 0.95 and q2 > 0.95
    assert abs(meta.q2 - q2) < 0.03
    assert meta.residual_sd == pytest.approx(rmse, rel=0.35)
    assert meta.settings["degree"] >= 5                   # sin needs a high degree
    assert [h["degree"] for h in meta.cv_history] == list(range(1, len(meta.cv_history) + 1))


def test_residual_sd_is_the_runs_own_scatter_and_nan_rows_drop():
    rng = np.random.default_rng(1)
    U = rng.random((300, 4))
    sd = 0.1
    y = 2 * U[:, 0] - U[:, 1] + sd * rng.standard_normal(300)
    y[:7] = np.nan                                        # failed runs
    meta = mm.fit(U, y)
    assert meta.n == 293
    assert meta.residual_sd == pytest.approx(sd, rel=0.2)
    signal = (4 + 1) / 12                                 # var of 2 u0 - u1
    assert meta.q2 == pytest.approx(signal / (signal + sd ** 2), abs=0.04)


def test_kriging_on_a_smooth_function():
    def f(U):
        return np.sin(3 * U[:, 0]) + U[:, 1] ** 2
    rng = np.random.default_rng(2)
    U = rng.random((60, 2))
    meta = mm.fit(U, f(U), kind="kriging")
    q2, _ = _test_q2(meta, f, 2, rng)
    assert meta.kind == "kriging"
    assert meta.q2 > 0.95 and q2 > 0.98


def test_p_exceed_counts_the_scatter():
    """y = u0 + N(0, s^2): the metamodel's P(|y| > t) over the fleet equals the analytic
    integral and the share of fresh noisy runs; the smooth surface alone would say less."""
    rng = np.random.default_rng(3)
    s, t = 0.15, 0.9
    U = rng.random((400, 2))
    meta = mm.fit(U, U[:, 0] + s * rng.standard_normal(400))
    meta = dataclasses.replace(meta, residual_sd=s)       # the analytic case exactly
    fleet = rng.random((20000, 2))
    p = mm.p_exceed(meta, fleet, t)
    exact = integrate.quad(lambda u: stats.norm.sf((t - u) / s) + stats.norm.cdf((-t - u) / s),
                           0, 1)[0]
    assert p == pytest.approx(exact, rel=0.05)
    fresh = np.abs(fleet[:, 0] + s * rng.standard_normal(len(fleet))) > t
    assert p == pytest.approx(fresh.mean(), abs=3 * np.sqrt(exact / len(fleet)))
    smooth = mm.p_exceed(dataclasses.replace(meta, residual_sd=0.0), fleet, t)
    assert smooth == pytest.approx(np.mean(meta.predict(fleet) > t))
    assert smooth < p
    one = mm.p_exceed(meta, fleet, t, two_sided=False)
    assert one <= p


@pytest.mark.parametrize("U,y,kind", [(np.full((20, 2), 1.5), np.arange(20.0), "pce"),
                                      (np.random.default_rng(0).random((20, 2)),
                                       np.arange(20.0), "spline"),
                                      (np.random.default_rng(0).random((5, 2)),
                                       np.arange(5.0), "pce")])
def test_bad_input(U, y, kind):
    with pytest.raises(InputError):
        mm.fit(U, y, kind=kind)


def test_local_scatter_follows_heteroscedastic_noise():
    """Noise whose sd grows fivefold across x0: the scatter model says so, and P(exceed)
    counts the local scatter (more where it is large) rather than one average."""
    rng = np.random.default_rng(11)
    U = rng.random((600, 3))
    sd = 0.02 + 0.08 * U[:, 0]
    y = U[:, 1] + sd * rng.standard_normal(600)
    meta = mm.fit(U, y)
    lo, hi = meta.predict_sd(np.array([[0.05, 0.5, 0.5], [0.95, 0.5, 0.5]]))
    assert 2.5 < hi / lo < 10 and abs(hi - 0.096) < 0.03
    # exceedances of 1.05 happen only where x1 ~ 1: mostly where x0 is large (more scatter)
    Ut = rng.random((4000, 3))
    yt = Ut[:, 1] + (0.02 + 0.08 * Ut[:, 0]) * rng.standard_normal(4000)
    truth = float(np.mean(yt > 1.05))
    p = mm.p_exceed(meta, Ut, 1.05, two_sided=False)
    assert abs(p - truth) < 4 * np.sqrt(truth / 4000) + 0.002


def test_terms_evaluate_the_expansion_as_openturns_does():
    rng = np.random.default_rng(3)
    U = rng.random((400, 5))
    y = np.sin(3 * U[:, 0]) + U[:, 1] ** 3 * U[:, 2] + (0.02 + 0.1 * U[:, 3]) * \
        rng.standard_normal(400)
    meta = mm.fit(U, y)
    Ut = rng.random((500, 5))
    for result, want in ((meta.result, meta.predict(Ut)),
                         (meta.scatter, np.asarray(meta.scatter.getMetaModel()(Ut)).ravel())):
        terms = mm.Terms(result)
        got = terms.evaluate([terms.univariate(Ut[:, i]) for i in range(5)])
        assert np.allclose(got, want, atol=1e-10)
    p = mm.exceed_probability(meta.predict(Ut), meta.predict_sd(Ut), 1.2)
    assert mm.p_exceed(meta, Ut, 1.2) == pytest.approx(float(np.mean(p)))
