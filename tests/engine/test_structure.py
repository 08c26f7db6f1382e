"""Code plans by structure (yaw_drake.engine.structure): DAGs that differ in constant values
only share one code, and their parameters read from the plan are the writers' own; values
that change the code (a literal, two products merged) make another structure."""
import numpy as np
import pydrake.symbolic as sym

from yaw_drake.engine import structure
from yaw_drake.engine.cse import Dag

x, y = sym.Variable("x"), sym.Variable("y")
NAMES = {x.get_id(): "x[0]", y.get_id(): "x[1]"}


def _exprs(a, b, c, d=0.7, e=0.2):
    """b and c are constant nodes of the DAG (operands of max and min), a, d, e
    coefficients."""
    return [sym.sin(a * x + 1.5) * y + sym.max(x, b) + sym.cos(d * x),
            sym.min(y, c) + sym.tanh(a * y) + sym.exp(e * x)]


def _plan(exprs):
    dag = Dag(exprs)
    return structure.code_plan(dag, NAMES, dag.roots, [], [x, y], "t")


def _fresh(exprs):
    structure._PLANS.clear()
    return _plan(exprs)


def test_values_share_the_code_and_read_the_writers_parameters():
    """Other values, and two equal constants (one DAG node): the same code, the parameters
    read from the first plan equal those the writers give the DAG written anew."""
    for other in (_exprs(1.7, 0.9, 4.0), _exprs(2.5, 0.3, 0.3)):
        plan_a, _ = _fresh(_exprs(2.5, 0.3, 7.0))
        plan_b, p_b = _plan(other)
        assert plan_b is plan_a
        plan_fresh, p_fresh = _fresh(other)
        assert plan_fresh is not plan_a and plan_fresh.rhs_src == plan_a.rhs_src
        for got, want in zip(p_b[:2], p_fresh[:2]):   # derivatives, Jacobian (nothing logged)
            assert np.array_equal(got, want) and len(want) > 0
    assert not np.array_equal(_plan(_exprs(1.7, 0.9, 4.0))[1][0],
                              _plan(_exprs(2.5, 0.3, 7.0))[1][0])


def test_values_that_shape_the_code_are_another_structure():
    base, _ = _fresh(_exprs(2.5, 0.3, 7.0))
    for other in (_exprs(2.0, 0.3, 7.0),             # a literal the writer keeps in the code
                  _exprs(2.5, 0.3, 7.0, 0.2, 0.2)):  # d x and e x one product, computed once
        plan, _ = _plan(other)
        assert plan is not base and plan.rhs_src != base.rhs_src
    assert len(structure._PLANS) == 3
