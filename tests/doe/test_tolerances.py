"""The fleet's tolerance model (yaw_drake.doe.tolerances): distributions, the renewal of parts
at their limit, the quantile function the fleet study samples through."""
import numpy as np
import pytest
from scipy import stats

from yaw_drake.doe import tolerances as tl
from yaw_drake.errors import InputError

CLEARANCE = {"new": {"type": "uniform", "low": 5.08e-6, "high": 6.604e-5},
             "wear": {"type": "lognormal", "median": 1.016e-5, "p95": 3.048e-5},
             "joints": 1, "limit": {"side": "upper", "from": 1.27e-4, "floor": 2.54e-5}}


def test_plain_part_tolerance_is_its_new_distribution():
    tol = tl.parse({"new": {"type": "normal", "mean": 10.0, "sd": 2.0}}, "plain", "f")
    u = np.array([0.05, 0.25, 0.5, 0.75, 0.95])
    # quantile error of an empirical quantile: ~ sqrt(u(1-u)/n) / pdf
    tolerance = 4 * np.sqrt(u * (1 - u) / tl.POPULATION) / stats.norm(10, 2).pdf(
        stats.norm(10, 2).ppf(u))
    assert np.all(np.abs(tol.ppf(u) - stats.norm(10, 2).ppf(u)) < tolerance)
    assert np.allclose(tol.cdf(tol.ppf(u)), u, atol=2e-3)


def test_acceptance_limit_truncates_new_parts():
    spec = {"new": {"type": "uniform", "low": 4.4, "high": 6.0},
            "limit": {"side": "upper", "from": 6.0, "floor": 4.6}}
    tol = tl.parse(spec, "valve", "f")
    pop = tol.population(5.0)
    assert pop.max() <= 5.0 and pop.min() >= 4.4
    # uniform on [4.4, 5.0]: a KS test that would fail for an untruncated or shifted law
    assert stats.kstest(pop[::10], stats.uniform(4.4, 0.6).cdf).pvalue > 1e-3
    assert abs(np.median(tol.population()) - 5.2) < 0.02


def test_worn_parts_are_replaced_at_the_limit():
    tol = tl.parse(CLEARANCE, "clearance", "f")
    loose, tight = tol.population(1.27e-4), tol.population(5.0e-5)
    # the tighter limit shifts every quantile down
    q = np.linspace(0.05, 0.95, 10)
    assert np.all(np.quantile(tight, q) < np.quantile(loose, q))
    # a part in service passed its last inspection, then drifted for part of one interval:
    # above the limit only by less than its own rate, and only a minority of parts
    over = tight > 5.0e-5
    assert 0.0 < over.mean() < 0.3
    assert np.quantile(tight, 0.999) < 5.0e-5 + tol.wear.ppf(0.9999)
    # in force, worn parts lie well beyond the new-part range
    assert np.median(loose) > 6.604e-5


def test_lumped_joints_sum_and_lower_side_drifts_down():
    one = tl.parse(CLEARANCE, "one_joint", "f")
    four = tl.parse({**CLEARANCE, "joints": 4}, "four_joints", "f")
    assert np.median(four.population()) == pytest.approx(4 * np.mean(one.population()), rel=0.05)
    cable = tl.parse({"new": {"type": "normal", "mean": 444.8, "sd": 11.1},
                      "wear": {"type": "lognormal", "median": 4.45, "p95": 13.3},
                      "limit": {"side": "lower", "from": 400.3, "floor": 431.5}}, "cable", "f")
    pop = cable.population()
    assert np.median(pop) < 444.8                     # tension is lost in service
    assert np.mean(pop < 400.3) < 0.3 and pop.min() > 400.3 - cable.wear.ppf(0.99999)
    assert np.median(cable.population(431.5)) > np.median(pop)


def test_the_population_is_a_fixed_function_of_the_spec():
    a = tl.parse(CLEARANCE, "same", "f").ppf([0.1, 0.9])
    b = tl.parse(dict(CLEARANCE), "same", "f").ppf([0.1, 0.9])
    assert np.array_equal(a, b)


@pytest.mark.parametrize("spec, where", [
    ({"new": {"type": "uniform", "low": 1, "high": 2}, "wear": {"type": "uniform", "low": 0,
                                                               "high": 1}}, "f.wear"),
    ({**CLEARANCE, "limit": {"side": "upper", "from": 1e-4, "floor": 2e-4}}, "f.limit.floor"),
    ({**CLEARANCE, "limit": {"side": "upper", "from": 1e-4, "floor": 1e-6}}, "f.limit.floor"),
    ({"new": {"type": "gamma", "a": 1}}, "f.new.type"),
    ({"new": {"type": "uniform", "low": 1, "hi": 2}}, "f.new.hi"),
    ({**CLEARANCE, "joints": 0}, "f.joints"),
    ({**CLEARANCE, "lmit": {}}, "f.lmit"),
])
def test_bad_specs_name_the_field(spec, where):
    with pytest.raises(InputError) as e:
        tl.parse(spec, "bad", "f")
    assert e.value.where == where
