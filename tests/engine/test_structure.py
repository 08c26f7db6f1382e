"""Code plans by structure (yaw_drake.engine.structure): DAGs that differ in constant values
only share one code, and their parameters read from the plan are the writers' own; values
that change the code (a literal, two constants merged) make another structure."""
import numpy as np
import pydrake.symbolic as sym

from yaw_drake.engine import structure
from yaw_drake.engine.cse import Dag

x, y = sym.Variable("x"), sym.Variable("y")
NAMES = {x.get_id(): "x[0]", y.get_id(): "x[1]"}


def _exprs(a, b, c):
    """b and c are constant nodes of the DAG (operands of max and min), a a coefficient."""
    return [sym.sin(a * x + 1.5) * y + sym.max(x, b), sym.min(y, c) + sym.tanh(a * y)]


def _plan(exprs):
    dag = Dag(exprs)
    return structure.code_plan(dag, NAMES, dag.roots, [], [x, y], "t")


def test_values_share_the_code_and_read_the_writers_parameters():
    structure._PLANS.clear()
    plan_a, _ = _plan(_exprs(2.5, 0.3, 7.0))
    plan_b, p_b = _plan(_exprs(1.7, 0.9, 4.0))
    assert plan_b is plan_a
    structure._PLANS.clear()
    plan_fresh, p_fresh = _plan(_exprs(1.7, 0.9, 4.0))
    assert plan_fresh is not plan_a and plan_fresh.rhs_src == plan_a.rhs_src
    for got, want in zip(p_b[:2], p_fresh[:2]):      # derivatives, Jacobian (nothing logged)
        assert np.array_equal(got, want) and len(want) > 0
    assert not np.array_equal(p_b[0], _plan(_exprs(2.5, 0.3, 7.0))[1][0])


def test_values_that_shape_the_code_are_another_structure():
    structure._PLANS.clear()
    base, _ = _plan(_exprs(2.5, 0.3, 7.0))
    for other in (_exprs(2.0, 0.3, 7.0),       # a literal the writer keeps in the code
                  _exprs(2.5, 0.3, 0.3)):      # two constants now one DAG node
        plan, _ = _plan(other)
        assert plan is not base
    assert len(structure._PLANS) == 3
