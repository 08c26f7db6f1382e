"""Shared subexpressions of traced expressions: the DAG the compiled code is written from.

``Dag`` hash-conses a list of Expressions/Formulas (structural hashing of ``Unapply()``) into
a DAG whose node ids are in topological order, so that ``yaw_drake.engine.compiled`` and
``yaw_drake.engine.jacobian`` write every shared subexpression (a joint angle's sine, a friction
force that is both a generalized force and a bristle rate, ...) once. ``tree_nodes`` counts
what a tree walk would evaluate instead (``yaw_drake.bench.perf``).
"""
from __future__ import annotations

import sys
from contextlib import contextmanager
from dataclasses import dataclass

import pydrake.symbolic as sym

_EK = sym.ExpressionKind
_LEAF = (_EK.Var, _EK.Constant)
_VAR, _CONST = _EK.Var, _EK.Constant
_EXPR, _FORMULA = sym.Expression, sym.Formula


@contextmanager
def _deep_recursion():
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 100000))
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


@dataclass
class _Node:
    is_expr: bool
    kind: object
    func: object
    args: list            # node ids (int) or literal objects (wrapped in _Lit)
    size: int             # tree nodes of the original subtree (as evaluated)


@dataclass(frozen=True)
class _Lit:
    value: object


class Dag:
    """Hash-consed DAG of a list of Expressions/Formulas (node ids in topological order)."""

    def __init__(self, roots, bindings: dict = None):
        """``bindings``: Variable id -> Expression, read in place of that Variable wherever it
        occurs (a substitution done while hash-consing: shared once, like any subexpression)."""
        self.nodes: list[_Node] = []
        self._ids: dict = {}
        self._leaf_expr: dict = {}
        self._bindings = bindings or {}
        with _deep_recursion():
            self.roots = [self._intern(r) for r in roots]

    def _intern(self, e) -> int:
        # ~7.8k calls for the ~1k nodes of the closed loop (pydrake gives a shared subtree no
        # identity, so each occurrence is walked): kept lean, type checks by identity
        kind = e.get_kind()
        is_expr = type(e) is _EXPR
        ids = self._ids
        if is_expr and kind == _CONST:
            key = ("c", float(e.Evaluate()).hex())
        elif is_expr and kind == _VAR:
            vid = e.Unapply()[1][0].get_id()
            key = ("v", vid)
            if vid in self._bindings and key not in ids:
                ids[key] = self._intern(self._bindings[vid])
        else:
            func, raw = e.Unapply()
            nodes = self.nodes
            args, ckey, size = [], [], 1
            for a in raw:
                t = type(a)
                if t is _EXPR or t is _FORMULA:
                    i = self._intern(a)
                    args.append(i)
                    ckey.append(i)
                    size += nodes[i].size
                else:
                    args.append(_Lit(a))
                    ckey.append(("lit", repr(a)))
            key = (is_expr, kind, tuple(ckey))
            i = ids.get(key)
            if i is None:
                i = ids[key] = len(nodes)
                nodes.append(_Node(is_expr, kind, func, args, size))
            return i
        i = ids.get(key)
        if i is None:
            i = ids[key] = len(self.nodes)
            self._leaf_expr[i] = e
            self.nodes.append(_Node(True, kind, None, [], 1))
        return i

    def is_leaf(self, i):
        n = self.nodes[i]
        return n.is_expr and n.kind in _LEAF


def tree_nodes(e) -> int:
    """Tree size of an Expression/Formula as evaluated (shared subtrees counted each time)."""
    with _deep_recursion():
        return _tree_nodes(e)


def _tree_nodes(e) -> int:
    if isinstance(e, sym.Expression) and e.get_kind() in _LEAF:
        return 1
    _, args = e.Unapply()
    return 1 + sum(_tree_nodes(a) for a in args if isinstance(a, (sym.Expression, sym.Formula)))
