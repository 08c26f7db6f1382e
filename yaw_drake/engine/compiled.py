"""The fused Blocks' traced expressions compiled to machine code by numba: the same math, faster.

``Wiring.build_fused`` traces every Block into ``pydrake.symbolic`` expressions. Drake's
``SymbolicVectorSystem`` would evaluate those by walking their trees (~13 ns per node, ~2,600
nodes per evaluation of the full closed loop: ~35 us); here the same expressions, hash-consed into
one DAG (``yaw_drake.engine.cse.Dag``, every shared subexpression computed once), are written out as
straight-line Python and compiled by ``numba.njit``. The system evaluating them is a stateless
Python ``LeafSystem`` with one vector input and one vector output, so each evaluation costs one
Python callback (~4 us) plus the compiled code (~1 us).

Numeric constants are not baked into the code: they are read from a parameter array, so models
that differ only in parameter values (a tolerance study) share one compiled function, which
numba caches on disk (``cache_dir()``, keyed by the code's hash): the first build of a model
structure compiles (a few seconds), later builds and processes load it.

Semantics kept from Drake's evaluation: ``if_then_else`` returns the branch its condition
picks (both are computed; numba's ``error_model="numpy"`` makes an untaken branch's sqrt of a
negative number or division by zero a NaN that is discarded, never an exception); ``min``,
``max``, ``abs``, ``pow`` and the elementary functions are C's. ``tests/engine/test_compiled.py``
checks the compiled and symbolic forms agree at random states, and the compiled and readable
forms in a closed-loop run.
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
import pydrake.symbolic as sym
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import Demultiplexer, Integrator, MatrixGain, Multiplexer

from .cse import Dag, _Lit, _deep_recursion
from .lifetime import SystemMeta, weak_callback

_EK, _FK = sym.ExpressionKind, sym.FormulaKind
_UNARY = {_EK.Log: "math.log", _EK.Abs: "abs", _EK.Exp: "math.exp", _EK.Sqrt: "math.sqrt",
          _EK.Sin: "math.sin", _EK.Cos: "math.cos", _EK.Tan: "math.tan", _EK.Asin: "math.asin",
          _EK.Acos: "math.acos", _EK.Atan: "math.atan", _EK.Sinh: "math.sinh",
          _EK.Cosh: "math.cosh", _EK.Tanh: "math.tanh", _EK.Ceil: "math.ceil",
          _EK.Floor: "math.floor"}
_BINARY = {_EK.Atan2: "math.atan2", _EK.Min: "min", _EK.Max: "max"}
_COMPARE = {_FK.Gt: ">", _FK.Geq: ">=", _FK.Lt: "<", _FK.Leq: "<=", _FK.Eq: "==", _FK.Neq: "!="}
# constants kept in the code (they shape it: x*x for pow(x, 2), comparisons with 0)
_LITERALS = {0.0, 1.0, -1.0, 2.0, 3.0, 0.5}


def cache_dir() -> Path:
    """Where compiled code lives: $YAW_DRAKE_CACHE, else ~/.cache/yaw_drake/compiled (a
    temporary directory when that cannot be written)."""
    d = os.environ.get("YAW_DRAKE_CACHE")
    d = Path(d) if d else Path.home() / ".cache" / "yaw_drake" / "compiled"
    try:
        d.mkdir(parents=True, exist_ok=True)
        if os.access(d, os.W_OK):
            return d
    except OSError:
        pass
    import tempfile
    d = Path(tempfile.gettempdir()) / f"yaw_drake_compiled_{os.getuid()}"
    d.mkdir(parents=True, exist_ok=True)
    return d


class _Writer:
    """Straight-line source for a DAG: one local per node, constants from ``p``.

    The code is made independent of the constants' values: Drake orders the terms of a sum or
    product by comparing expressions, constants included, so the writer re-orders the operands
    of commutative operations by a *shape* hash that masks constants, and names locals and
    parameters in the order it writes them. Models whose parameters differ only in value then
    get the same code (one compiled function), except where values are special (0, 1, ...:
    Drake simplifies) or coincide inside an expression Drake merges (c*x twice with one c);
    a constant gets one parameter per use, so equal values alone do not change the code."""

    _COMMUTATIVE = {(True, _EK.Add), (True, _EK.Mul), (True, _EK.Min), (True, _EK.Max),
                    (False, _FK.And), (False, _FK.Or), (False, _FK.Eq), (False, _FK.Neq)}

    def __init__(self, dag: Dag, names: dict):
        self.dag, self.names = dag, names          # variable id -> source (x[3], t)
        self.lines, self.params, self._local = [], [], {}
        self.origins = []        # per parameter where it was read: (the node whose operand it
                                 # is, the operand's position in _ordered), (-1, root index)
        # shapes depend on the DAG and the names alone: kept on the DAG for the next writer
        # of the same model (the derivatives, their Jacobian, the logged signals)
        memo = dag.__dict__.setdefault("_writer_shapes", {})
        self._shape = memo.setdefault(frozenset(names.items()), {})

    def shape(self, i) -> str:
        """Hash of node i's expression with every non-literal constant masked."""
        if i in self._shape:
            return self._shape[i]
        n = self.dag.nodes[i]
        if n.is_expr and n.kind == _EK.Var:
            key = "v" + self.names.get(self.dag._leaf_expr[i].Unapply()[1][0].get_id(), "?")
        elif n.is_expr and n.kind == _EK.Constant:
            c = float(self.dag._leaf_expr[i].Evaluate())
            key = repr(c) if c in _LITERALS else "C"
        else:
            kids = [("L" + repr(float(a.value)) if float(a.value) in _LITERALS else "C")
                    if isinstance(a, _Lit) else self.shape(a) for a in self._ordered(n)]
            key = hashlib.sha1(f"{n.is_expr}{n.kind}{kids}".encode()).hexdigest()
        self._shape[i] = key
        return key

    def ref(self, i, at=None) -> str:
        """The source of node i; ``at`` (parent node, operand position) where it is read, the
        origin of a constant's parameter."""
        if i in self._local:
            return self._local[i]
        n = self.dag.nodes[i]
        if n.is_expr and n.kind == _EK.Var:
            v = self.dag._leaf_expr[i].Unapply()[1][0]
            src = self.names.get(v.get_id())
            if src is None:
                raise ValueError(f"compiled: expression reads {v.get_name()}, which is neither "
                                 f"the time, a state nor an input")
            return src
        if n.is_expr and n.kind == _EK.Constant:
            # one parameter per use, not per distinct value: the hash-consed DAG makes two
            # equal constants one node, and values coincide by chance (a v/(r g) with r g one
            # to the last bit equals v for some v and not for others), which renumbered the
            # parameters and made a new function to compile for a run of a tolerance study
            return self.const(float(self.dag._leaf_expr[i].Evaluate()), at)
        src = self.node(n, i)
        name = f"n{len(self.lines)}"
        self.lines.append(f"    {name} = {src}")
        self._local[i] = name
        return name

    def outputs(self, roots) -> list:
        """The sources of ``roots`` (the writer's lines computing them appended)."""
        return [self.ref(r, (-1, k)) for k, r in enumerate(roots)]

    def const(self, c: float, origin=None) -> str:
        if c in _LITERALS:
            return repr(c)
        self.params.append(c)
        self.origins.append(origin)
        return f"p[{len(self.params) - 1}]"

    def lit(self, i, k, x) -> str:
        """``const`` of the literal ``x``, operand k of node i (in ``_ordered``)."""
        return self.const(float(x.value), (i, k))

    def _ordered(self, n):
        """The node's operands, commutative ones by shape (leading constant term kept first)."""
        args = list(n.args)
        if (n.is_expr, n.kind) not in self._COMMUTATIVE:
            return args
        head = args[:1] if n.is_expr and n.kind in (_EK.Add, _EK.Mul) else []
        rest = args[len(head):]
        rest.sort(key=lambda a: self.shape(a) if not isinstance(a, _Lit) else "")
        return head + rest

    def node(self, n, i) -> str:
        a = [self.lit(i, k, x) if isinstance(x, _Lit) else self.ref(x, (i, k))
             for k, x in enumerate(self._ordered(n))]
        k = n.kind
        if n.is_expr:
            if k == _EK.Add:
                return " + ".join(a)
            if k == _EK.Mul:
                return " * ".join(a)
            if k == _EK.Div:
                return f"{a[0]} / {a[1]}"
            if k == _EK.Pow:
                if a[1] == "2.0":
                    return f"{a[0]} * {a[0]}"
                if a[1] == "3.0":
                    return f"{a[0]} * {a[0]} * {a[0]}"
                if a[1] == "0.5":
                    return f"math.sqrt({a[0]})"
                return f"{a[0]} ** {a[1]}"
            if k in _UNARY:
                return f"{_UNARY[k]}({a[0]})"
            if k in _BINARY:
                return f"{_BINARY[k]}({a[0]}, {a[1]})"
            if k == _EK.IfThenElse:
                return f"_sel({a[0]}, {a[1]}, {a[2]})"
        else:
            if k in _COMPARE:
                return f"{a[0]} {_COMPARE[k]} {a[1]}"
            if k == _FK.And:
                return "(" + ") & (".join(a) + ")"
            if k == _FK.Or:
                return "(" + ") | (".join(a) + ")"
            if k == _FK.Not:
                return f"not ({a[0]})"
            if k == _FK.True_:
                return "True"
            if k == _FK.False_:
                return "False"
        raise ValueError(f"compiled: no code for {k} (simulation.fused=false runs the Blocks "
                         f"readable)")


def generate(name: str, t, inputs, roots) -> tuple[str, np.ndarray]:
    """Source of ``def name(t, u, p, out)`` writing ``roots`` (Expressions of the Variable ``t``
    and the Variables ``inputs``, read from u) into out; and its parameter array p."""
    names = {t.get_id(): "t"}
    names.update({v.get_id(): f"u[{i}]" for i, v in enumerate(inputs)})
    return generate_function(name, "t, u, p, out", names, roots)


def generate_function(name: str, args: str, names: dict, roots, bindings: dict = None,
                      writer=None, dag: Dag = None) -> tuple[str, np.ndarray]:
    """Source of ``def name(<args>)`` writing ``roots`` into ``out``: ``names`` maps each
    Variable id read to its source (``"t"``, ``"x[3]"``), ``bindings`` Variable ids to the
    Expressions they stand for (``cse.Dag``); and its parameter array ``p``. ``writer(dag,
    names)`` replaces the plain ``_Writer`` (``yaw_drake.engine.jacobian``). ``dag``: a DAG
    already holding the expressions (several functions of one model hash-consed once; the
    code does not depend on what else the DAG holds): ``roots`` are then its node ids."""
    with _deep_recursion():
        if dag is None:
            dag = Dag(list(roots), bindings)
            roots = dag.roots
        w = (writer or _Writer)(dag, names)
        outs = w.outputs(list(roots))
    body = w.lines + [f"    out[{i}] = {o}" for i, o in enumerate(outs)]
    src = f"def {name}({args}):\n" + ("\n".join(body) if body else "    pass") + "\n"
    return src, np.array(w.params, dtype=float)


def compile_functions(sources: dict) -> dict:
    """numba-compile ``{name: source}`` (one module, cached on disk by content hash)."""
    header = ("import math\nimport numba\n\n"
              "_jit = numba.njit(cache=True, error_model='numpy', nogil=True)\n\n\n"
              "@_jit\ndef _sel(c, a, b):\n    return a if c else b\n\n")
    text = header + "\n\n".join(f"@_jit\n{s}" for s in sources.values())
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    mod_name = f"yaw_drake_compiled_{digest}"
    if mod_name in sys.modules:
        mod = sys.modules[mod_name]
    else:
        path = cache_dir() / f"{mod_name}.py"
        if not path.exists():
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text)
            os.replace(tmp, path)          # atomic: parallel workers never read half a file
        spec = importlib.util.spec_from_file_location(mod_name, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        sys.modules[mod_name] = mod
    return {n: getattr(mod, n) for n in sources}


class CompiledVectorSystem(LeafSystem, metaclass=SystemMeta):
    """Stateless: input ``u`` (values of the Variables ``inputs``, in order), output ``y`` =
    ``roots`` (Expressions of ``t`` and ``inputs``) by the compiled code; y feeds through
    from u. The expressions are kept for tests and profiling (``_yaw_exprs``)."""

    def __init__(self, t, inputs, roots, tag: str = "f"):
        super().__init__()
        inputs, roots = list(inputs), list(roots)
        self._fname = f"{tag}_{len(roots)}"
        self._code = None          # (function, parameters), written at the first evaluation:
                                   # a run on the flattened ODE (yaw_drake.engine.ode) never
                                   # evaluates this system, only reads its expressions
        self._yaw_exprs = roots
        self._yaw_t, self._yaw_inputs = t, inputs         # for yaw_drake.engine.flatten
        self._nu, self._ny = len(inputs), len(roots)
        self._u = self.DeclareVectorInputPort("u", self._nu) if inputs else None
        # Drake keeps the callback in C++: it must not hold the system (engine.lifetime)
        self.DeclareVectorOutputPort("y", self._ny,
                                     weak_callback(self, type(self)._calc))

    def code(self):
        """(compiled function, parameter array) of the expressions, written on first use."""
        if self._code is None:
            src, p = generate(self._fname, self._yaw_t, self._yaw_inputs, self._yaw_exprs)
            self._code = (compile_functions({self._fname: src})[self._fname], p)
        return self._code

    def warm_up(self):
        """Compile (or load from the cache) now; numba otherwise does it at the first call,
        which a run on another backend may never make."""
        f, p = self.code()
        f(0.0, np.zeros(self._nu), p, np.zeros(self._ny))

    def _calc(self, context, output):
        u = self._u.Eval(context) if self._u is not None else _EMPTY
        f, p = self._code or self.code()
        f(context.get_time(), u, p, output.get_mutable_value())


_EMPTY = np.zeros(0)


def add_compiled_system(builder, name, t, states, in_vars: dict, out_sizes: dict, roots):
    """The states in one ``Integrator`` (named ``name``), their derivatives and the exported
    outputs ``roots`` = [xdot..., outputs...] in one ``CompiledVectorSystem`` fed by
    [x, exported inputs]. Returns (inputs, outputs, integrator)."""
    nx = len(states)
    integ = builder.AddNamedSystem(name, Integrator(nx))
    in_names = list(in_vars)
    u_all = [v for n in in_names for v in in_vars[n]]
    f = builder.AddNamedSystem(f"{name}_compiled", CompiledVectorSystem(
        t, list(states) + u_all, roots, tag="dynamics"))
    inputs = {}
    if in_names:
        mux = builder.AddNamedSystem(f"{name}_inputs", Multiplexer(
            [nx] + [len(in_vars[n]) for n in in_names]))
        builder.Connect(integ.get_output_port(), mux.get_input_port(0))
        builder.Connect(mux.get_output_port(), f.get_input_port())
        inputs = {n: mux.get_input_port(i + 1) for i, n in enumerate(in_names)}
    else:
        builder.Connect(integ.get_output_port(), f.get_input_port())
    out_names = list(out_sizes)
    demux = builder.AddNamedSystem(f"{name}_outputs", Demultiplexer(
        [nx] + [out_sizes[n] for n in out_names]))
    builder.Connect(f.get_output_port(), demux.get_input_port())
    builder.Connect(demux.get_output_port(0), integ.get_input_port())
    return inputs, {n: demux.get_output_port(i + 1) for i, n in enumerate(out_names)}, integ


def add_state_function(builder, name, t, states, exprs, state_port):
    """Outputs of the states alone: a ``MatrixGain`` (C++) when they are linear in the states,
    else a ``CompiledVectorSystem``. Returns the output port."""
    exprs = [e if isinstance(e, sym.Expression) else sym.Expression(e) for e in exprs]
    reads_t = any(v.get_id() == t.get_id() for e in exprs for v in e.GetVariables())
    if not reads_t:
        try:
            M, off = sym.DecomposeAffineExpressions(exprs, list(states))
        except RuntimeError:
            M, off = None, None
        if M is not None and not np.any(off):
            g = builder.AddNamedSystem(name, MatrixGain(M))
            builder.Connect(state_port, g.get_input_port())
            return g.get_output_port()
    f = builder.AddNamedSystem(name, CompiledVectorSystem(t, states, exprs, tag="outputs"))
    builder.Connect(state_port, f.get_input_port())
    return f.get_output_port()
