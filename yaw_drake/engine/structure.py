"""The compiled ODE's code by model structure: written once, its parameters read per model.

The runs of a tolerance study differ in parameter values only, so their three functions
(``engine.ode``: derivatives, Jacobian, logged signals) are one code with another parameter
array. Writing that code (``compiled._Writer``, ``jacobian._JacobianWriter``) walks the whole
DAG; here it is done once per *structure* and remembered with, for every parameter, where in
the DAG its value sits (a constant node, or a literal argument of a node: ``_Writer.origins``).
A later DAG of the same structure gives its parameters by reading those places.

The structure (``signature``) is the DAG node by node with every constant masked except the
values the writers treat apart (``compiled._LITERALS``: 0, 1, 2, ...), each variable by the
source it is read from (``t``, ``x[3]``, ``w[0]``), and the roots. The writers' output is a
function of exactly that (their ordering of commutative operands is by shape hashes that mask
the same constants; a literal value shapes the code; the hash-consing that makes equal
constants one node is in the node count and the operand ids): equal signatures, equal code,
and each parameter from the same place. A DAG whose values coincide differently (two equal
constants merged where they were distinct) has another signature and is written anew.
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
    origins: tuple                 # (rhs, jac, log): per parameter (node id, literal position)


def _mask(c: float):
    return repr(c) if c in _LITERALS else "C"


def signature(dag: Dag, names: dict) -> tuple:
    """The DAG's structure with its constants masked (module doc)."""
    out = []
    for i, n in enumerate(dag.nodes):
        if n.is_expr and n.kind == _EK.Var:
            out.append(("v", names.get(dag._leaf_expr[i].Unapply()[1][0].get_id(), "?")))
        elif n.is_expr and n.kind == _EK.Constant:
            out.append(("c", _mask(float(dag._leaf_expr[i].Evaluate()))))
        else:
            out.append((n.is_expr, n.kind, tuple(("L", _mask(float(a.value)))
                                                 if isinstance(a, _Lit) else a for a in n.args)))
    return tuple(out), tuple(dag.roots)


def params(dag: Dag, origins) -> np.ndarray:
    """The parameter array read from the places ``origins`` names in ``dag``."""
    leaf, nodes = dag._leaf_expr, dag.nodes
    return np.array([float(leaf[i].Evaluate()) if pos < 0 else float(nodes[i].args[pos].value)
                     for i, pos in origins], dtype=float)


def _recording(holder, cls):
    def writer(dag, names):
        holder.append(cls(dag, names))
        return holder[-1]
    return writer


def code_plan(dag: Dag, names: dict, xdot_ids, log_ids, state_vars, tag: str):
    """(CodePlan, (p_rhs, p_jac, p_log)) of the DAG: the plan of its structure if one was
    written in this process, else written now (and kept)."""
    key = (tag, signature(dag, names))
    plan = _PLANS.get(key)
    if plan is not None:
        return plan, tuple(params(dag, o) for o in plan.origins)
    rec, jac = [], []
    rhs_src, p_rhs = generate_function(f"ode_rhs_{tag}", _ARGS, names, xdot_ids, dag=dag,
                                       writer=_recording(rec, _Writer))
    jac_src, p_jac, rows, cols = generate_jacobian(f"ode_jac_{tag}", _ARGS, names, xdot_ids,
                                                   state_vars, dag=dag, writers=jac)
    log_src, p_log = generate_function(f"ode_logged_{tag}", _ARGS, names, log_ids, dag=dag,
                                       writer=_recording(rec, _Writer))
    plan = CodePlan(rhs_src, jac_src, log_src, rows, cols,
                    (tuple(rec[0].origins), tuple(jac[0].origins), tuple(rec[1].origins)))
    for o, p in zip(plan.origins, (p_rhs, p_jac, p_log)):
        if not np.array_equal(params(dag, o), p):      # the places read back their values
            raise AssertionError("engine.structure: a parameter's place is not its value")
    if len(_PLANS) >= _MAX_PLANS:
        _PLANS.pop(next(iter(_PLANS)))
    _PLANS[key] = plan
    return plan, (p_rhs, p_jac, p_log)


_ARGS = "t, x, w, p, out"
