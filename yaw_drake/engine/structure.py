"""The compiled ODE's code by model structure: written once, its parameters read per model.

The runs of a tolerance study differ in parameter values only, so their three functions
(``engine.ode``: derivatives, Jacobian, logged signals) are one code with another parameter
array. Writing that code (``compiled._Writer``, ``jacobian._JacobianWriter``) walks the whole
DAG; here it is done once per *structure* and remembered with, for every parameter, where in
the DAG its value sits (a constant node, or a literal argument of a node: ``_Writer.origins``).
A later DAG of the same structure gives its parameters by reading those places.

The structure (``signature``) is the DAG node by node in the writers' own order (the DAG's
numbering follows Drake's, which orders a sum's or product's terms by their constants'
values, so runs of one code have differently numbered DAGs; the writers order commutative
operands by shape hashes that mask the constants), each node with every constant masked
except the values the writers treat apart (``compiled._LITERALS``: 0, 1, 2, ...), each
variable by the source it is read from (``t``, ``x[3]``, ``w[0]``), and the roots. The
writers' output is a function of exactly that (a literal value shapes the code; the
hash-consing that makes equal constants one node is in the node count and the operand ids):
equal signatures, equal code, and each parameter from the same place (the canonical node it
is an operand of and its position among the ordered operands). Constants are masked without
a number: the writers give a constant a parameter per use, so whether two equal values were
merged into one node does not change the code. A DAG whose values shape it differently (a
product c x merged with another where the two c coincide) has another signature and is
written anew.
``tests/model/test_run_reuse.py``: a run through the plan equals a fresh build to the bit.
"""
from __future__ import annotations

import dataclasses as dc

import numpy as np

from .compiled import _EK, _LITERALS, _Writer, generate_function
from .cse import Dag, _Lit
from .jacobian import generate_jacobian

_PLANS: dict = {}          # signature -> CodePlan, per process
_MAX_PLANS = 8


@dc.dataclass(frozen=True)
class CodePlan:
    rhs_src: str
    jac_src: str
    log_src: str
    rows: np.ndarray
    cols: np.ndarray
    origins: tuple                 # (rhs, jac, log): per parameter its place (canonical id of
                                   # the node it is an operand of, position; -1, root index)


def _mask(c: float):
    return repr(c) if c in _LITERALS else "C"


class _Canonical:
    """The DAG renumbered in the writers' own order (``_Writer._ordered``: commutative operands
    by shape hashes that mask the constants, so Drake's ordering of terms by their values does
    not show), and its signature in that numbering (module doc). Constants are not numbered:
    the writers give a constant one parameter per use, so two equal constants merged into one
    node or not is the same code."""

    def __init__(self, dag: Dag, names: dict):
        self.dag, self.w = dag, _Writer(dag, names)
        self.canon, self.raw, self.entries = {}, [], []
        self.roots = tuple(self._visit(r) for r in dag.roots)

    def _visit(self, i):
        c = self.canon.get(i)
        if c is not None:
            return c
        dag, n = self.dag, self.dag.nodes[i]
        if n.is_expr and n.kind == _EK.Constant:
            return ("K", _mask(float(dag._leaf_expr[i].Evaluate())))
        if n.is_expr and n.kind == _EK.Var:
            entry = ("v", self.w.names.get(dag._leaf_expr[i].Unapply()[1][0].get_id(), "?"))
        else:
            entry = (n.is_expr, n.kind, tuple(("L", _mask(float(a.value))) if isinstance(a, _Lit)
                                              else self._visit(a) for a in self.w._ordered(n)))
        self.canon[i] = len(self.raw)
        self.raw.append(i)
        self.entries.append(entry)
        return self.canon[i]

    def signature(self) -> tuple:
        return tuple(self.entries), self.roots

    def place(self, origin) -> tuple:
        """A writer's origin (node id or -1 for a root, operand position or root index) in the
        canonical numbering."""
        parent, k = origin
        return (-1 if parent < 0 else self.canon[parent]), k

    def value(self, place) -> float:
        c, k = place
        dag = self.dag
        a = dag.roots[k] if c < 0 else self.w._ordered(dag.nodes[self.raw[c]])[k]
        return float(a.value) if isinstance(a, _Lit) else float(dag._leaf_expr[a].Evaluate())


def signature(dag: Dag, names: dict) -> tuple:
    """The DAG's structure with its constants masked, in the writers' order (module doc)."""
    return _Canonical(dag, names).signature()


def params(canonical: _Canonical, places) -> np.ndarray:
    """The parameter array read from the ``places`` of a plan."""
    return np.array([canonical.value(q) for q in places], dtype=float)


def _recording(holder, cls):
    def writer(dag, names):
        holder.append(cls(dag, names))
        return holder[-1]
    return writer


def code_plan(dag: Dag, names: dict, xdot_ids, log_ids, state_vars, tag: str):
    """(CodePlan, (p_rhs, p_jac, p_log)) of the DAG: the plan of its structure if one was
    written in this process, else written now (and kept)."""
    canonical = _Canonical(dag, names)
    key = (tag, canonical.signature())
    plan = _PLANS.get(key)
    if plan is not None:
        return plan, tuple(params(canonical, q) for q in plan.origins)
    rec, jac = [], []
    rhs_src, p_rhs = generate_function(f"ode_rhs_{tag}", _ARGS, names, xdot_ids, dag=dag,
                                       writer=_recording(rec, _Writer))
    jac_src, p_jac, rows, cols = generate_jacobian(f"ode_jac_{tag}", _ARGS, names, xdot_ids,
                                                   state_vars, dag=dag, writers=jac)
    log_src, p_log = generate_function(f"ode_logged_{tag}", _ARGS, names, log_ids, dag=dag,
                                       writer=_recording(rec, _Writer))
    plan = CodePlan(rhs_src, jac_src, log_src, rows, cols, tuple(
        tuple(canonical.place(o) for o in w.origins) for w in (rec[0], jac[0], rec[1])))
    for q, p in zip(plan.origins, (p_rhs, p_jac, p_log)):
        if not np.array_equal(params(canonical, q), p):    # the places read back their values
            raise AssertionError("engine.structure: a parameter's place is not its value")
    if len(_PLANS) >= _MAX_PLANS:
        _PLANS.pop(next(iter(_PLANS)))
    _PLANS[key] = plan
    return plan, (p_rhs, p_jac, p_log)


_ARGS = "t, x, w, p, out"
