"""Design generators against known designs: the standard 2^k order, the alias structure of
textbook fractions, Plackett-Burman orthogonality, Latin-hypercube stratification, Sobol balance."""
import dataclasses as dc

import numpy as np
import pytest

from yaw_drake.doe import designs
from yaw_drake.doe.study import Design, Factor
from yaw_drake.errors import InputError


def test_full_factorial_is_the_thesis_standard_order():
    # Table 5.3/5.4: trial 1 all low, the first factor slowest, the last fastest
    d = designs.full_factorial(3)
    expected = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
    np.testing.assert_array_equal(d, expected)
    d4 = designs.full_factorial(4)
    assert d4.shape == (16, 4)
    np.testing.assert_array_equal(d4.T @ d4, 16 * np.eye(4))


def test_half_fraction_resolution_iv_and_its_aliases():
    d = designs.fractional_factorial(4, "a b c abc")
    info = designs.alias_structure(d, ["A", "B", "C", "D"])
    assert info["defining_relation"] == ["I = abcd"]
    assert info["resolution"] == 4 and info["resolution_roman"] == "IV"
    assert "ab = cd" in info["aliases"] and "d = abc" in info["aliases"]


def test_quarter_fraction_resolution_iii():
    # D = AB, E = AC: I = ABD = ACE = BCDE (Montgomery, Design and Analysis of Experiments)
    d = designs.fractional_factorial(5, "a b c ab ac")
    info = designs.alias_structure(d, list("ABCDE"))
    assert info["defining_relation"] == ["I = abd = ace = bcde"]
    assert info["resolution"] == 3
    assert any(a.startswith("a = bd = ce") for a in info["aliases"])


def test_fraction_by_resolution_and_a_negative_word():
    d = designs.fractional_factorial(6, resolution=4)
    assert d.shape == (16, 6)
    assert designs.resolution_of(designs.defining_relation(d)) == 4
    neg = designs.fractional_factorial(3, "a b -ab")
    assert designs.defining_relation(neg) == ["-abc"]


def test_impossible_fraction_is_a_clear_error():
    with pytest.raises(InputError, match="give generators"):
        designs.fractional_factorial(4, resolution=4)
    with pytest.raises(InputError, match="one per factor"):
        designs.fractional_factorial(4, "a b c")


def test_plackett_burman_12_runs_orthogonal_and_partially_aliased():
    d = designs.plackett_burman(11)
    assert d.shape == (12, 11)
    np.testing.assert_array_equal(d.T @ d, 12 * np.eye(11))
    np.testing.assert_array_equal(d.sum(0), np.zeros(11))
    c = designs.pb_correlations(d, [str(i) for i in range(11)])
    assert c["max_main_vs_2fi_correlation"] == pytest.approx(1 / 3)


@pytest.mark.parametrize("n,k", [(10, 3), (37, 5)])
def test_latin_hypercube_one_point_per_stratum(n, k):
    u = designs.unit_sample("latin_hypercube", k, n, seed=4)
    assert u.shape == (n, k)
    for j in range(k):
        strata = np.floor(u[:, j] * n).astype(int)
        np.testing.assert_array_equal(np.sort(strata), np.arange(n))


def test_sobol_sequence_balanced_on_dyadic_intervals():
    u = designs.unit_sample("sobol_sequence", 3, 64, seed=1)
    for j in range(3):
        for level in (2, 4, 8, 64):
            counts = np.bincount(np.floor(u[:, j] * level).astype(int), minlength=level)
            assert np.all(counts == 64 // level)


def test_saltelli_size():
    assert designs.unit_sample("saltelli", 4, 8, seed=0).shape == (8 * (4 + 2), 4)
    assert designs.unit_sample("saltelli", 4, 8, seed=0, second_order=True).shape == (8 * 10, 4)


def test_generate_maps_levels_and_ranges():
    f2 = [Factor(name="a", paths=["x"], levels=[1.0, 2.0]), Factor(name="b", paths=["y"],
                                                                     levels=["!A {}", "!B {}"])]
    m = designs.generate(Design(type="full_factorial"), f2)
    assert [v["a"] for v in m.values] == [1.0, 1.0, 2.0, 2.0]
    assert [v["b"] for v in m.values] == ["!A {}", "!B {}"] * 2
    fr = [Factor(name="v", paths=["x"], range=[1e-5, 1e-2], scale="log"),
          Factor(name="w", paths=["y"], range=[2.0, 4.0])]
    m = designs.generate(Design(type="latin_hypercube", samples=50, seed=0), fr)
    v = np.array([[r["v"], r["w"]] for r in m.values])
    assert v[:, 0].min() >= 1e-5 and v[:, 0].max() <= 1e-2
    # uniform in log10: about half the points below the geometric mean
    assert abs(np.mean(v[:, 0] < np.sqrt(1e-5 * 1e-2)) - 0.5) < 0.05
    np.testing.assert_allclose(v[:, 1], 2.0 + 2.0 * m.coded[:, 1])
    assert m.info["runs"] == 50 and dc.is_dataclass(m)
