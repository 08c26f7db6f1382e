"""Exact sparse Jacobians of traced expressions, written as straight-line code beside them.

``generate_jacobian`` differentiates the same hash-consed DAG the compiled derivatives come
from (``yaw_drake.engine.cse.Dag``) in forward mode: every node carries its gradient with
respect to the state Variables as a sparse map (state index -> source of the partial), built
from its operands' gradients by the node's local derivative (sum, product and quotient rules,
chain rule through the elementary functions; ``min``/``max``/``if_then_else``/``abs`` take the
derivative of the branch their value takes, as the compiled values do). Only the structural
non-zeros are written; the result is the Jacobian's values in compressed-sparse-column order
with its pattern (``rows``, ``cols``), which is what a sparse or dense direct solver needs.

Cost on the closed loop of ``kick_and_rest`` (32 states, 929 DAG nodes): 113 structural
non-zeros of 1,024 entries, ~1,700 gradient entries in all: one Jacobian costs about what one
derivative evaluation does, where a finite-difference one costs an evaluation per state.
``tests/engine/test_jacobian.py`` checks it against central differences.
"""
from __future__ import annotations

import numpy as np

from .cse import _Lit
from .compiled import _EK, _Writer, generate_function

# d f(a) / d a, as a source template in the operand {a} and the node's value {v}
_UNARY_D = {_EK.Exp: "{v}", _EK.Log: "1.0 / {a}", _EK.Sqrt: "0.5 / {v}",
            _EK.Sin: "math.cos({a})", _EK.Cos: "-math.sin({a})", _EK.Tan: "1.0 + {v} * {v}",
            _EK.Asin: "1.0 / math.sqrt(1.0 - {a} * {a})",
            _EK.Acos: "-1.0 / math.sqrt(1.0 - {a} * {a})", _EK.Atan: "1.0 / (1.0 + {a} * {a})",
            _EK.Sinh: "math.cosh({a})", _EK.Cosh: "math.sinh({a})", _EK.Tanh: "1.0 - {v} * {v}",
            _EK.Abs: "_sel({a} >= 0.0, 1.0, -1.0)"}
_PIECEWISE_CONSTANT = {_EK.Ceil, _EK.Floor}


class _JacobianWriter(_Writer):
    """``_Writer`` that also writes each node's gradient (see the module doc)."""

    def __init__(self, dag, names, state_index: dict):
        super().__init__(dag, names)
        self.state_index = state_index        # Variable id -> column
        self.grad = {}                        # node id -> {column: source}
        self.rows, self.cols = [], []

    def ref(self, i, at=None) -> str:
        src = super().ref(i, at)
        if i not in self.grad:
            self.grad[i] = self._gradient(i, src)
        return src

    def outputs(self, roots) -> list:
        for k, r in enumerate(roots):
            self.ref(r, (-1, k))
        entries = sorted((j, row) for row, r in enumerate(roots) for j in self.grad[r])
        self.rows = [row for _, row in entries]
        self.cols = [j for j, _ in entries]
        return [self.grad[roots[row]][j] for j, row in entries]

    # ---- gradients -----------------------------------------------------------------
    def _emit(self, src: str) -> str:
        name = f"d{len(self.lines)}"
        self.lines.append(f"    {name} = {src}")
        return name

    def _local_or_src(self, src: str) -> str:
        """A name for ``src``: itself when it is a name, a literal or a parameter."""
        if src.replace("_", "").replace(".", "").replace("-", "").isalnum() or src.startswith("p["):
            return src
        return self._emit(src)

    def _linear(self, pairs) -> dict:
        """Gradient of sum_k partial_k * operand_k: ``pairs`` = [(partial source, gradient)]."""
        cols = sorted({j for _, g in pairs for j in g})
        out = {}
        for j in cols:
            terms = []
            for p, g in pairs:
                if j not in g:
                    continue
                gj = g[j]
                if p == "1.0":
                    terms.append(gj)
                elif gj == "1.0":
                    terms.append(p)
                else:
                    terms.append(f"{p} * {gj}")
            out[j] = terms[0] if len(terms) == 1 else self._emit(" + ".join(terms))
        return out

    def _select(self, cond: str, ga: dict, gb: dict) -> dict:
        cols = sorted(set(ga) | set(gb))
        if len(cols) > 1:
            cond = self._local_or_src(cond)
        return {j: self._emit(f"_sel({cond}, {ga.get(j, '0.0')}, {gb.get(j, '0.0')})")
                for j in cols}

    def _gradient(self, i, value: str) -> dict:
        n = self.dag.nodes[i]
        if not n.is_expr:
            return {}
        if n.kind == _EK.Var:
            vid = self.dag._leaf_expr[i].Unapply()[1][0].get_id()
            return {self.state_index[vid]: "1.0"} if vid in self.state_index else {}
        if n.kind == _EK.Constant or n.kind in _PIECEWISE_CONSTANT:
            return {}
        args = self._ordered(n)
        kids = [(k, a) for k, a in enumerate(args) if not isinstance(a, _Lit)]
        grads = [self.grad[a] for _, a in kids]
        if not any(grads):
            return {}
        src = [self.ref(a, (i, k)) for k, a in kids]
        k = n.kind
        if k == _EK.Add:
            return self._linear([("1.0", g) for g in grads])
        if k == _EK.Mul:
            coef = [self.lit(i, k, a) for k, a in enumerate(args) if isinstance(a, _Lit)]
            pairs = []
            for m, g in enumerate(grads):
                if not g:
                    continue
                others = coef + [s for q, s in enumerate(src) if q != m]
                others = [o for o in others if o != "1.0"] or ["1.0"]
                pairs.append((self._local_or_src(" * ".join(others)), g))
            return self._linear(pairs)
        if k == _EK.Div:
            a, b = src
            return self._linear([(self._local_or_src(f"1.0 / {b}"), grads[0]),
                                 (self._local_or_src(f"-{value} / {b}"), grads[1])])
        if k == _EK.Pow:
            a, b = src
            pairs = []
            if grads[0]:
                if b == "2.0":
                    pa = f"2.0 * {a}"
                elif b == "3.0":
                    pa = f"3.0 * {a} * {a}"
                elif b == "0.5":
                    pa = f"0.5 / {value}"
                elif b == "-1.0":
                    pa = f"-{value} * {value}"
                else:
                    pa = f"{b} * {a} ** ({b} - 1.0)"
                pairs.append((self._local_or_src(pa), grads[0]))
            if grads[1]:
                pairs.append((self._local_or_src(f"{value} * math.log({a})"), grads[1]))
            return self._linear(pairs)
        if k in _UNARY_D:
            p = _UNARY_D[k].format(a=src[0], v=value)
            return self._linear([(self._local_or_src(p), grads[0])])
        if k == _EK.Atan2:
            y, x = src
            den = self._emit(f"{x} * {x} + {y} * {y}")
            return self._linear([(self._local_or_src(f"{x} / {den}"), grads[0]),
                                 (self._local_or_src(f"-{y} / {den}"), grads[1])])
        if k in (_EK.Min, _EK.Max):
            a, b = src
            op = "<=" if k == _EK.Min else ">="
            return self._select(f"{a} {op} {b}", grads[0], grads[1])
        if k == _EK.IfThenElse:
            cond = src[0]
            return self._select(cond, grads[1], grads[2])
        raise ValueError(f"jacobian: no derivative for {k}")


def generate_jacobian(name: str, args: str, names: dict, roots, state_vars,
                      bindings: dict = None, dag=None, writers: list = None):
    """Source of ``def name(<args>)`` writing the structural non-zeros of d roots / d
    state_vars into ``out`` in compressed-sparse-column order; returns (source, parameters,
    rows, cols). ``names``/``bindings``/``dag`` as ``compiled.generate_function``; the writer
    is appended to ``writers`` if given (its parameters' ``origins``)."""
    index = {v.get_id(): j for j, v in enumerate(state_vars)}
    holder = writers if writers is not None else []

    def writer(dag, nm):
        holder.append(_JacobianWriter(dag, nm, index))
        return holder[-1]
    src, params = generate_function(name, args, names, roots, bindings, writer=writer,
                                    dag=dag)
    w = holder[-1]
    return src, params, np.array(w.rows, dtype=np.int64), np.array(w.cols, dtype=np.int64)
