"""Common-subexpression elimination of traced expressions, for ``Wiring.build_fused``.

``SymbolicVectorSystem`` evaluates every output and derivative expression as a separate tree,
so a subexpression shared by several of them (a joint angle's sine, a friction force that is
both a generalized force and a bristle rate, ...) is walked once per use. ``eliminate`` turns
the expressions into a DAG (structural hash-consing of ``Unapply()``), makes every non-trivial
subexpression used more than once a temporary variable, and returns the temporaries by
dependency level; ``best_stages`` merges contiguous levels into a few stages (inlining a
temporary into its users when they share a stage) with the fewest nodes evaluated in total;
``add_staged_systems`` adds them to a diagram (states in an ``Integrator``, each stage a
``SymbolicVectorSystem``; see ``Wiring.build_fused``).

Costs measured on this machine (drake 1.51): ~10 ns per tree node, ~50 ns per input variable
of a SymbolicVectorSystem per evaluation (its environment is rebuilt for the outputs and again
for the derivatives), and Drake's Diagram calls every subsystem's derivatives, which a
stateless SymbolicVectorSystem refuses: each stage carries one constant placeholder state.
So sharing across a stage boundary pays only for subexpressions that save ~10 nodes, and
two stages beat more (``Wiring.build_fused`` docstring for the numbers).

Evaluation order matters in one place: ``if_then_else`` evaluates only the branch taken, and
``sqrt``/``log``/``pow``/``/``/``asin``/``acos`` throw outside their domain, so a
subexpression reached only through an untaken branch is hoisted only if it cannot throw.
"""
from __future__ import annotations

import sys
from contextlib import contextmanager
from dataclasses import dataclass, field

import pydrake.symbolic as sym

_EK, _FK = sym.ExpressionKind, sym.FormulaKind
_LEAF = (_EK.Var, _EK.Constant)
_MAY_THROW = {_EK.Div, _EK.Sqrt, _EK.Log, _EK.Pow, _EK.Asin, _EK.Acos, _EK.NaN,
              _EK.UninterpretedFunction}
_SHORT_CIRCUIT = {_FK.And, _FK.Or}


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
    safe: bool            # cannot throw (no domain-checked function in the subtree)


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
        is_expr = isinstance(e, sym.Expression)
        kind = e.get_kind()
        if is_expr and kind == _EK.Var:
            vid = e.Unapply()[1][0].get_id()
            key = ("v", vid)
            if vid in self._bindings and key not in self._ids:
                self._ids[key] = self._intern(self._bindings[vid])
        elif is_expr and kind == _EK.Constant:
            key = ("c", float(e.Evaluate()).hex())
        else:
            key = None
        if key is not None:
            if key not in self._ids:
                self._ids[key] = len(self.nodes)
                self._leaf_expr[len(self.nodes)] = e
                self.nodes.append(_Node(True, kind, None, [], 1, True))
            return self._ids[key]
        func, raw = e.Unapply()
        args, ckey, size, safe = [], [], 1, kind not in _MAY_THROW if is_expr else True
        for a in raw:
            if isinstance(a, (sym.Expression, sym.Formula)):
                i = self._intern(a)
                args.append(i)
                ckey.append(i)
                size += self.nodes[i].size
                safe = safe and self.nodes[i].safe
            else:
                args.append(_Lit(a))
                ckey.append(("lit", repr(a)))
        key = (is_expr, kind, tuple(ckey))
        if key not in self._ids:
            self._ids[key] = len(self.nodes)
            self.nodes.append(_Node(is_expr, kind, func, args, size, safe))
        return self._ids[key]

    def children(self, i):
        return [a for a in self.nodes[i].args if isinstance(a, int)]

    def is_leaf(self, i):
        n = self.nodes[i]
        return n.is_expr and n.kind in _LEAF

    def refcounts(self):
        refs = [0] * len(self.nodes)
        for r in self.roots:
            refs[r] += 1
        for i in range(len(self.nodes)):
            for c in self.children(i):
                refs[c] += 1
        return refs

    def unconditional(self):
        """Nodes evaluated on every evaluation of the roots (not only inside a branch)."""
        out = [False] * len(self.nodes)
        for r in self.roots:
            out[r] = True
        for i in reversed(range(len(self.nodes))):      # parents before children
            if not out[i]:
                continue
            n = self.nodes[i]
            kids = self.children(i)
            if n.is_expr and n.kind == _EK.IfThenElse:
                kids = kids[:1]                            # the condition only
            elif not n.is_expr and n.kind in _SHORT_CIRCUIT:
                kids = []
            for c in kids:
                out[c] = True
        return out

    def rebuild(self, i, subst: dict, memo: dict):
        """The Expression/Formula of node ``i`` with nodes in ``subst`` replaced by expressions."""
        if i in subst:
            return subst[i]
        if i in memo:
            return memo[i]
        if i in self._leaf_expr:
            memo[i] = self._leaf_expr[i]
            return memo[i]
        n = self.nodes[i]
        args = [a.value if isinstance(a, _Lit) else self.rebuild(a, subst, memo) for a in n.args]
        memo[i] = n.func(*args)
        return memo[i]


@dataclass
class Cse:
    """Temporaries by level (level k uses only inputs and temporaries of levels < k)."""

    temps: list = field(default_factory=list)     # [(Variable, Expression, level)]
    roots: list = field(default_factory=list)     # root expressions in terms of temporaries
    levels: int = 0                               # max temporary level (roots are at levels+1)
    dag: Dag = None


def eliminate(roots, min_size: int = 2, min_gain: int = 1, prefix: str = "cse") -> Cse:
    """Temporaries for every subexpression of ``roots`` used more than once.

    A subexpression becomes a temporary when it is referenced at least twice in the DAG, its
    tree (with the temporaries below it substituted) has at least ``min_size`` nodes, and
    hoisting it cannot throw where the original would not have evaluated it.
    """
    dag = Dag(roots)
    refs, uncond = dag.refcounts(), dag.unconditional()
    n_nodes = len(dag.nodes)
    sub_size, lvl, is_temp = [1] * n_nodes, [0] * n_nodes, [False] * n_nodes
    for i, n in enumerate(dag.nodes):
        kids = dag.children(i)
        sub_size[i] = 1 + sum(1 if is_temp[c] else sub_size[c] for c in kids)
        lvl[i] = max((lvl[c] for c in kids), default=0)
        if (n.is_expr and not dag.is_leaf(i) and refs[i] >= 2 and sub_size[i] >= min_size
                and (refs[i] - 1) * (sub_size[i] - 1) >= min_gain and (uncond[i] or n.safe)):
            is_temp[i] = True
            lvl[i] += 1
    subst, memo, out = {}, {}, Cse(dag=dag)
    with _deep_recursion():
        for i in range(n_nodes):
            if is_temp[i]:
                expr = dag.rebuild(i, subst, memo)
                v = sym.Variable(f"{prefix}{len(out.temps)}")
                subst[i] = sym.Expression(v)
                out.temps.append((v, expr, lvl[i]))
        out.roots = [dag.rebuild(r, subst, memo) for r in dag.roots]
    out.levels = max((lv for _, _, lv in out.temps), default=0)
    return out


def tree_nodes(e) -> int:
    """Tree size of an Expression/Formula as evaluated (shared subtrees counted each time)."""
    with _deep_recursion():
        return _tree_nodes(e)


def _tree_nodes(e) -> int:
    if isinstance(e, sym.Expression) and e.get_kind() in _LEAF:
        return 1
    _, args = e.Unapply()
    return 1 + sum(_tree_nodes(a) for a in args if isinstance(a, (sym.Expression, sym.Formula)))


@dataclass
class Stage:
    """One stateless evaluation stage: temporaries it emits (and, for the last, the roots)."""

    levels: tuple
    outputs: list          # [(Variable, Expression)] temporaries used by later stages
    roots: list = None     # last stage only: the root expressions


def stages_for(c: Cse, groups) -> list:
    """Stages for contiguous ``groups`` of levels (tuples, together 1..levels+1).

    A temporary used in its own stage is inlined there; it is emitted only if a later stage
    uses it."""
    group_of = {lv: g for g, levels in enumerate(groups) for lv in levels}
    inlined, per_group = {}, [[] for _ in groups]     # temporary id -> (expression, group)

    def inline(e, g):
        same = {u: inlined[u.get_id()][0] for u in e.GetVariables()
                if inlined.get(u.get_id(), (None, -1))[1] == g}
        return e.Substitute(same) if same else e
    for v, e, lv in c.temps:
        g = group_of[lv]
        expr = inline(e, g)
        inlined[v.get_id()] = (expr, g)
        per_group[g].append((v, expr))
    last = len(groups) - 1
    roots = [inline(r, last) for r in c.roots]
    used = set()
    for exprs in [roots] + [[e for _, e in pg] for pg in per_group]:
        for e in exprs:
            used.update(u.get_id() for u in e.GetVariables())
    stages = []
    for g, levels in enumerate(groups):
        outs = [(v, e) for v, e in per_group[g] if g < last and v.get_id() in used]
        stages.append(Stage(tuple(levels), outs, roots if g == last else None))
    return stages


def stage_nodes(stages) -> int:
    """Tree nodes evaluated per evaluation of all stages."""
    return sum(tree_nodes(e) for s in stages for e in [e for _, e in s.outputs] + (s.roots or []))


def contiguous_groups(n_levels: int, n_groups: int):
    """Every split of levels 1..n_levels into ``n_groups`` contiguous non-empty groups."""
    from itertools import combinations
    levels = list(range(1, n_levels + 1))
    for cuts in combinations(range(1, n_levels), n_groups - 1):
        bounds = (0,) + cuts + (n_levels,)
        yield [tuple(levels[a:b]) for a, b in zip(bounds, bounds[1:])]


def best_stages(c: Cse, n_stages: int) -> list:
    """The split into at most ``n_stages`` stages that evaluates the fewest nodes."""
    n_levels = c.levels + 1               # the roots are evaluated at level levels+1
    k = max(1, min(n_stages, n_levels))
    best = None
    for groups in contiguous_groups(n_levels, k):
        st = stages_for(c, groups)
        cost = stage_nodes(st)
        if best is None or cost < best[0]:
            best = (cost, st)
    return best[1]


def add_staged_systems(builder, name, t, states, in_vars: dict, out_sizes: dict, stages):
    """Add ``stages`` to ``builder``: the states in one ``Integrator`` (named ``name``, output x,
    input xdot, no feedthrough), each stage a stateless ``SymbolicVectorSystem`` fed by
    [x, exported inputs, outputs of the earlier stages]; the last stage's output is
    [xdot, exported outputs...]. Returns (inputs, outputs, integrator)."""
    from pydrake.systems.primitives import (Demultiplexer, Integrator, Multiplexer,
                                            SymbolicVectorSystem)
    nx = len(states)
    integ = builder.AddNamedSystem(name, Integrator(nx))
    in_names = list(in_vars)
    u_all = [v for n in in_names for v in in_vars[n]]
    sources = [(integ.get_output_port(), list(states))]
    inputs = {}
    if in_names:
        umux = builder.AddNamedSystem(f"{name}_inputs", Multiplexer(
            [len(in_vars[n]) for n in in_names]))
        inputs = {n: umux.get_input_port(i) for i, n in enumerate(in_names)}
        sources.append((umux.get_output_port(), u_all))
    stages = [s for s in stages if s.outputs or s.roots is not None]
    for k, st in enumerate(stages):
        exprs = [e for _, e in st.outputs] if st.roots is None else list(st.roots)
        in_list = [v for _, vs in sources for v in vs]
        # Drake's Diagram asks every subsystem for its derivatives and SymbolicVectorSystem
        # refuses without a state: each stage carries one constant state (zero dynamics)
        dummy = sym.Variable(f"{name}_stage{k}.unused")
        svs = builder.AddNamedSystem(f"{name}_stage{k}", SymbolicVectorSystem(
            time=t, state=[dummy], dynamics=[sym.Expression(0.0)], input=in_list, output=exprs))
        svs._yaw_exprs = exprs
        svs._yaw_state_names = [dummy.get_name()]
        if len(sources) == 1:
            builder.Connect(sources[0][0], svs.get_input_port())
        else:
            mux = builder.AddNamedSystem(f"{name}_stage{k}_inputs", Multiplexer(
                [len(vs) for _, vs in sources]))
            for i, (port, _) in enumerate(sources):
                builder.Connect(port, mux.get_input_port(i))
            builder.Connect(mux.get_output_port(), svs.get_input_port())
        sources.append((svs.get_output_port(), [v for v, _ in st.outputs]))
    out_names = list(out_sizes)
    demux = builder.AddNamedSystem(f"{name}_outputs", Demultiplexer(
        [nx] + [out_sizes[n] for n in out_names]))
    builder.Connect(svs.get_output_port(), demux.get_input_port())
    builder.Connect(demux.get_output_port(0), integ.get_input_port())
    outputs = {n: demux.get_output_port(i + 1) for i, n in enumerate(out_names)}
    return inputs, outputs, integ
