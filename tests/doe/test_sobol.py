"""Sobol indices of a PCE fitted on Monte Carlo runs, against the Ishigami function's analytic
indices (a = 7, b = 0.1; Sobol' and Levitan 1999)."""
import numpy as np
import pytest

from yaw_drake.doe import metamodel, sobol
from yaw_drake.errors import InputError

A, B = 7.0, 0.1


def ishigami(U):
    X = -np.pi + 2 * np.pi * np.asarray(U)
    return np.sin(X[:, 0]) + A * np.sin(X[:, 1]) ** 2 + B * X[:, 2] ** 4 * np.sin(X[:, 0])


def analytic():
    """Variances of the Ishigami terms: V1, V2, V13 (the only interaction)."""
    v1 = 0.5 * (1 + B * np.pi ** 4 / 5) ** 2
    v2 = A ** 2 / 8
    v13 = B ** 2 * np.pi ** 8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return {"x1": (v1 / v, (v1 + v13) / v), "x2": (v2 / v, v2 / v), "x3": (0.0, v13 / v)}


@pytest.fixture(scope="module")
def result():
    U = np.random.default_rng(4).random((300, 3))
    return sobol.sobol_indices(U, ishigami(U), ["x1", "x2", "x3"], bootstrap=40, seed=1)


def test_intervals_cover_the_analytic_indices(result):
    for name, (s1, st) in analytic().items():
        got = result["indices"][name]
        lo, hi = got["S1_ci95"]
        assert lo - 1e-3 <= s1 <= hi + 1e-3, (name, "S1", s1, got)
        lo, hi = got["ST_ci95"]
        assert lo <= st <= hi, (name, "ST", st, got)
        assert got["S1"] == pytest.approx(s1, abs=0.05)
        assert got["ST"] == pytest.approx(st, abs=0.05)


def test_indices_are_ordered_and_non_negative(result):
    for got in result["indices"].values():
        assert 0.0 <= got["S1"] <= got["ST"] + 1e-12 <= 1.0 + 1e-12
        assert got["S1_ci95"][0] <= got["S1_ci95"][1]
        assert got["ST_ci95"][0] <= got["ST"] <= got["ST_ci95"][1] + 1e-12
    assert sum(g["S1"] for g in result["indices"].values()) <= 1.0 + 1e-9
    assert result["q2"] > 0.9
    assert "independent" in result["assumption"]


def test_convergence_record(result):
    conv = result["convergence"]
    assert conv["n"] == [37, 75, 150, 300]
    for name, got in result["indices"].items():
        assert conv[name]["S1"][-1] == got["S1"] and len(conv[name]["ST"]) == 4
    half = {n: (g["ST_ci95"][1] - g["ST_ci95"][0]) / 2 for n, g in result["indices"].items()}
    moved = {n: abs(conv[n]["ST"][-1] - conv[n]["ST"][-2]) for n in half}
    if result["converged"]:
        assert all(moved[n] <= half[n] for n in half)


def test_too_few_runs_is_not_converged():
    U = np.random.default_rng(5).random((40, 3))
    res = sobol.sobol_indices(U, ishigami(U), ["x1", "x2", "x3"], bootstrap=10)
    assert res["convergence"]["n"] == [10, 20, 40]
    assert res["q2"] < 0.9


def test_bad_input():
    with pytest.raises(InputError):
        sobol.sobol_indices(np.random.default_rng(0).random((50, 3)), np.zeros(50), ["a", "b"])


def test_indices_of_coefficients_equal_openturns_and_basis_refit_covers():
    U = np.random.default_rng(5).random((300, 3))
    y = ishigami(U)
    meta = metamodel.fit(U, y)
    s1, st = sobol._indices(meta.result, 3)
    psi, multi = sobol._basis(meta.result, U)
    coef = np.linalg.lstsq(psi, y, rcond=None)[0]
    a1, at = sobol.indices_of(coef, multi)
    assert np.allclose(a1, s1, atol=1e-6) and np.allclose(at, st, atol=1e-6)
    res = sobol.sobol_indices(U, y, ["x1", "x2", "x3"], bootstrap=60, seed=2, meta=meta,
                              refit="basis")
    assert res["refit"] == "basis" and "coefficients" in res["method"]
    for name, (t1, tt) in analytic().items():
        d = res["indices"][name]
        assert d["S1_ci95"][0] - 0.01 <= t1 <= d["S1_ci95"][1] + 0.01
        assert d["ST_ci95"][0] - 0.01 <= tt <= d["ST_ci95"][1] + 0.01
