"""The analysis against known answers: the thesis' own printed effects from its Tables 5.3 and
5.4, Lenth's pseudo standard error, sensitivity ranking and the PRIM tolerance band on
functions whose answer is known."""
import numpy as np
import pytest

from yaw_drake.doe import analysis, designs

TABLE_5_4 = [0.10311, 0.13154, 0.11613, 0.14068, 0.095711, 0.12419, 0.11804, 0.14111,
             0.10622, 0.12987, 0.11587, 0.14121, 0.10634, 0.1276, 0.12349, 0.14079]
TABLE_5_3 = [0.0155, 0.0162, 0.0168, 0.0169, 0.0159, 0.0158, 0.0169, 0.0171]


def effects(fit):
    return {t["term"]: t["effect"] for t in fit["terms"]}


def test_table_5_4_effects_are_the_printed_ones():
    fit = analysis.factorial_effects(designs.full_factorial(4), TABLE_5_4, ["F1", "F2", "F3", "F4"])
    e = effects(fit)
    # thesis sec. 5.3.3: F4 +0.0240, F3 +0.0141, F1 +0.0026, F2 -0.0009, F2 x F3 +0.0033
    for term, printed in (("F4", 0.0240), ("F3", 0.0141), ("F1", 0.0026), ("F2", -0.0009),
                          ("F2:F3", 0.0033)):
        assert e[term] == pytest.approx(printed, abs=6e-5), term
    assert fit["df_resid"] == 5 and fit["mean"] == pytest.approx(0.1226, abs=1e-4)
    assert [t["term"] for t in analysis.ranked(fit["terms"])][:2] == ["F4", "F3"]
    assert fit["level_means"]["F4"]["high"] - fit["level_means"]["F4"]["low"] == \
        pytest.approx(e["F4"])


def test_table_5_3_effects_are_the_printed_ones():
    fit = analysis.factorial_effects(designs.full_factorial(3), TABLE_5_3,
                                     ["added", "cable", "valve"])
    e = effects(fit)
    assert e["cable"] == pytest.approx(0.00107, abs=1e-5)
    assert e["valve"] == pytest.approx(0.00023, abs=1e-5)
    assert e["added"] == pytest.approx(0.00008, abs=1e-5)
    assert all(abs(v) < 0.0002 for k, v in e.items() if ":" in k)


def test_saturated_fit_takes_lenths_pse():
    rng = np.random.default_rng(0)
    c = designs.full_factorial(3)
    y = 3.0 * c[:, 0] + 0.01 * rng.standard_normal(8)     # only A: effect 6
    fit = analysis.factorial_effects(c, y, list("ABC"))
    # 8 runs, mean + 3 mains + 3 interactions: 1 residual df (the ABC interaction)
    assert fit["df_resid"] == 1
    fit2 = analysis.factorial_effects(np.column_stack([c, c[:, 0] * c[:, 1] * c[:, 2]]), y,
                                      list("ABCD"), interactions=True)
    assert fit2["df_resid"] == 0 and "Lenth" in fit2["se_method"]
    assert effects(fit2)["A"] == pytest.approx(6.0, abs=0.05)
    assert any("A:B" in a or "C:D" in a for a in fit2["aliased_left_out"])
    sig = {t["term"]: t["significant"] for t in fit2["terms"]}
    assert sig["A"] and not sig["B"]


def test_compare_rankings_both_ways():
    c = designs.full_factorial(2)
    ours = analysis.factorial_effects(c, [0, 1, 2, 3.1], ["a", "b"])
    th = analysis.factorial_effects(c, [0, 2, 1, 3.1], ["a", "b"])
    rows = {r["term"]: r for r in analysis.compare_rankings(ours, th)}
    assert rows["a"]["rank"] == 1 and rows["a"]["thesis_rank"] == 2
    assert rows["b"]["rank"] == 2 and rows["b"]["thesis_rank"] == 1


def test_sensitivity_on_an_lhs_ranks_the_factors():
    u = designs.unit_sample("latin_hypercube", 3, 400, seed=2)
    y = 4.0 * u[:, 0] + 1.0 * u[:, 1] ** 2 + 0.0 * u[:, 2]
    s = analysis.sensitivity("latin_hypercube", u, y, ["a", "b", "c"])
    assert np.argmax(s["S1"]) == 0 and s["S1"][0] > s["S1"][1] > s["S1"][2] - 0.05
    assert np.argmax(s["delta"]) == 0
    assert s["src"][0] > s["src"][1] and abs(s["src"][2]) < 0.1


def test_sobol_indices_of_a_saltelli_sample():
    u = designs.unit_sample("saltelli", 3, 256, seed=0)
    y = 4.0 * u[:, 0] + u[:, 1] + u[:, 0] * u[:, 2] * 0.0
    s = analysis.sensitivity("saltelli", u, y, ["a", "b", "c"])
    # additive and linear: S1 = ST = a_i^2 / sum a_j^2 -> 16/17, 1/17, 0
    assert s["S1"][0] == pytest.approx(16 / 17, abs=0.05)
    assert s["ST"][1] == pytest.approx(1 / 17, abs=0.03)
    assert abs(s["ST"][2]) < 0.02


def test_tolerance_band_finds_the_factor_that_matters():
    u = designs.unit_sample("latin_hypercube", 3, 500, seed=3)
    values = np.column_stack([u[:, 0] * 10.0, u[:, 1], u[:, 2]])   # first factor 0..10
    y = values[:, 0] / 10.0 + 0.05 * u[:, 1]                          # above 0.5 needs x0 > ~4.7
    band = analysis.tolerance_band(values, y, ["x0", "x1", "x2"],
                                   [[0, 10], [0, 1], [0, 1]], threshold=0.5)
    assert band["share_above_inside"] == 0.0
    assert "x0" in band["tightened"] and band["box"]["x0"][1] <= 5.0
    assert 0.3 < band["coverage"] < 0.55
    assert band["share_above_overall"] == pytest.approx(np.mean(y > 0.5))


def test_distribution_quantiles():
    d = analysis.distribution(np.arange(101.0), threshold=90)
    assert (d["p50"] == 50 and d["max"] == 100
            and d["share_above_threshold"] == pytest.approx(10 / 101))
