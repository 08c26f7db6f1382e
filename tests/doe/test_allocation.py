"""Inspection-limit allocation against cases with a known optimum: a linear, additive p (the
linear programme's answer), a brute-force search of the whole grid, an infeasible target."""
import itertools

import numpy as np
import pytest

from yaw_drake.doe import allocation
from yaw_drake.errors import InputError

BOUNDS = {"gap_a": (0.010, 0.002), "gap_b": (0.020, 0.005), "stiction": (40.0, 10.0)}


def _x(limits, f):
    """Relative position of a limit: 1 at from, 0 at the floor."""
    a, b = BOUNDS[f]
    return (limits[f] - b) / (a - b)


def test_linear_additive_p_reaches_the_lp_optimum():
    w = {"gap_a": 0.5, "gap_b": 0.3, "stiction": 0.2}

    def p(limits):
        return 0.01 * sum(w[f] * _x(limits, f) for f in w)

    res = allocation.allocate(p, BOUNDS, target=0.00351, steps=20)
    # LP: cut 0.00649 of 0.01: gap_a (0.5 per unit) fully, then gap_b by 0.497, 0.5 on the grid
    assert res["feasible"]
    assert res["limits"]["gap_a"] == pytest.approx(0.002)
    assert _x(res["limits"], "gap_b") == pytest.approx(0.5)
    assert res["limits"]["stiction"] == pytest.approx(40.0)
    assert res["cost"] == pytest.approx(1.5)
    assert res["p"] <= 0.00351
    assert res["buys"]["gap_a"] == pytest.approx(0.005)
    assert res["buys"]["stiction"] == pytest.approx(0.0)
    assert res["path"][0]["p"] == pytest.approx(0.01)


def test_weights_change_the_choice():
    def p(limits):
        return 0.01 * (0.5 * _x(limits, "gap_a") + 0.5 * _x(limits, "gap_b"))

    res = allocation.allocate(p, {f: BOUNDS[f] for f in ("gap_a", "gap_b")}, target=0.005,
                              steps=10, cost={"gap_a": 3.0, "gap_b": 1.0})
    assert res["limits"]["gap_a"] == pytest.approx(0.010)      # dear: left alone
    assert res["limits"]["gap_b"] == pytest.approx(0.005)


def test_nonlinear_p_within_a_grid_step_of_the_brute_force_optimum():
    def p(limits):
        a, b, s = (_x(limits, f) for f in BOUNDS)
        return 0.02 * (0.6 * a ** 2 + 0.3 * b + 0.4 * a * b + 0.2 * np.sqrt(s))

    steps, target = 10, 0.008
    res = allocation.allocate(p, BOUNDS, target=target, steps=steps)
    best = np.inf
    for levels in itertools.product(range(steps + 1), repeat=3):
        lim = {f: BOUNDS[f][0] - (BOUNDS[f][0] - BOUNDS[f][1]) * i / steps
               for f, i in zip(BOUNDS, levels)}
        if p(lim) <= target:
            best = min(best, sum(levels) / steps)
    assert res["feasible"] and res["p"] <= target
    assert best <= res["cost"] <= best + 1.0 / steps + 1e-12


def test_loosening_pass_gives_back_what_is_not_needed():
    """A step function: only gap_a below 0.004 helps, and only fully; the greedy jump first
    moves a factor whose step does nothing, the loosening pass must undo nothing useful."""
    def p(limits):
        return 0.02 if limits["gap_a"] > 0.004 + 1e-12 else 0.005

    res = allocation.allocate(p, BOUNDS, target=0.01, steps=8)
    assert res["feasible"]
    assert res["limits"]["gap_a"] == pytest.approx(0.004)
    assert res["limits"]["gap_b"] == pytest.approx(0.020)
    assert res["limits"]["stiction"] == pytest.approx(40.0)


def test_infeasible_reports_the_floors():
    def p(limits):
        return 0.02 + 0.01 * _x(limits, "gap_a")

    res = allocation.allocate(p, BOUNDS, target=0.01)
    assert not res["feasible"]
    assert res["p"] == pytest.approx(0.02)
    assert res["limits"] == {f: pytest.approx(b[1]) for f, b in BOUNDS.items()}


def test_bad_input():
    with pytest.raises(InputError):
        allocation.allocate(lambda lim: 0.0, {"a": (1.0, 1.0)}, 0.01)
    with pytest.raises(InputError):
        allocation.allocate(lambda lim: float("nan"), {"a": (1.0, 0.0)}, 0.01)


def test_loosening_skips_a_barrier_in_a_non_monotone_p():
    """Only both limits together lower p (so the search takes both to their floors), and p is
    high for a between 0.25 and 0.8 but low again at ``from`` (a metamodel between two regions
    the runs saw): loosening takes a back to ``from`` across that barrier, not to its edge."""
    def p(lim):
        return 0.5 if (0.25 < lim["a"] < 0.8 or lim["b"] > 0.25) else 0.0

    res = allocation.allocate(p, {"a": (1.0, 0.0), "b": (1.0, 0.0)}, 0.1, steps=10)
    assert res["feasible"] and res["p"] <= 0.1
    assert res["limits"]["a"] == pytest.approx(1.0) and res["limits"]["b"] == pytest.approx(0.2)
