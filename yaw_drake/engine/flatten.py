"""A whole Diagram as one ODE: xdot = f(t, x, w) in expressions, for integrators outside Drake.

``flatten(diagram)`` walks the diagram's signal graph (``Diagram.connection_map``) and writes
every continuous state's derivative as a ``pydrake.symbolic`` expression of the time ``t``,
the diagram's continuous state ``x`` (in the order of its state vector) and the values ``w``
of its *exogenous* outputs (sources that depend on time alone: a ``TrajectorySource``, a
``RandomSource``'s held samples); and every logger's input the same way. Each leaf system is
traced by what it is:

* ``CompiledVectorSystem`` (the numba-compiled fused Blocks): its own traced expressions;
* a ``Block`` (the readable form): its math methods called with expressions;
* any other system Drake can convert (``ToSymbolicMaybe``: Integrator, LinearSystem,
  MatrixGain, Multiplexer, ConstantVectorSource, MultibodyPlant, SymbolicVectorSystem...):
  Drake's own symbolic evaluation of its outputs and derivatives;
* a stateless system without inputs that cannot be converted: exogenous, its output a
  ``w`` block evaluated numerically at run time (``Exogenous``).

A system none of these fits (a Python LeafSystem that is not a Block, a nested diagram, an
unconnected input) makes ``flatten`` raise ``NotFlattenable`` naming it: the caller then
integrates the diagram as Drake does.

Inputs are not substituted into the expressions: each traced input port gets Variables, bound
to the upstream expressions (``FlatOde.bindings``); ``yaw_drake.engine.cse.Dag`` resolves the
bindings while it hash-conses, so every shared signal is computed once in the compiled code.
"""
from __future__ import annotations

import dataclasses as dc

import numpy as np
import pydrake.symbolic as sym
from pydrake.systems.framework import Diagram, PortDataType
from pydrake.systems.primitives import VectorLogSink

from .blocks import Block, Inputs, _as_expr, set_fused_default_state
from .compiled import CompiledVectorSystem
from .cse import _deep_recursion


class NotFlattenable(ValueError):
    """The diagram holds a system ``flatten`` cannot write as expressions (named)."""


@dc.dataclass
class Exogenous:
    """A source whose output depends on time alone: ``w[offset:offset+size]``."""
    system: object
    port: object
    offset: int
    size: int


@dc.dataclass
class FlatOde:
    t: object                       # sym.Variable, the time
    x: list                         # sym.Variables of the diagram's continuous state, in order
    w: list                         # sym.Variables of the exogenous outputs, in order
    exogenous: list                 # [Exogenous] blocks of w
    xdot: list                      # Expressions, len(x)
    bindings: dict                  # Variable id -> Expression (input ports' upstream signals)
    logged: dict                    # logger system name -> [Expressions] of its input
    loggers: dict                   # logger system name -> the VectorLogSink
    x0: np.ndarray                  # the diagram's default continuous state (fused ones set)
    state_names: list               # a name per state (system name [index] or traced name)


def _leaf_systems(diagram):
    out = []
    for s in diagram.GetSystems():
        if isinstance(s, Diagram):
            raise NotFlattenable(f"nested diagram '{s.get_name()}' (flatten takes flat diagrams)")
        out.append(s)
    return out


def flatten(diagram) -> FlatOde:
    """The ODE of ``diagram`` (see the module doc). Raises ``NotFlattenable``, also when a
    system's symbolic evaluation fails (what failed is named)."""
    try:
        return _flatten(diagram)
    except NotFlattenable:
        raise
    except (RuntimeError, TypeError, ValueError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise NotFlattenable(f"symbolic evaluation failed: {first}") from e


def _flatten(diagram) -> FlatOde:
    systems = _leaf_systems(diagram)
    conn = {(id(s), int(i)): (src, int(k)) for (s, i), (src, k) in diagram.connection_map().items()}
    t = sym.Variable("t")
    root = diagram.CreateDefaultContext()
    set_fused_default_state(diagram, root)
    x_vars, names, state_of = [], [], {}
    for s in systems:
        n = s.num_continuous_states()
        if not n:
            continue
        own = getattr(s, "_yaw_state_names", None)
        labels = own if own is not None and len(own) == n else [
            f"{s.get_name()}[{i}]" for i in range(n)]
        vs = [sym.Variable(f"x{len(x_vars) + i}:{lab}") for i, lab in enumerate(labels)]
        state_of[id(s)] = vs
        x_vars += vs
        names += list(labels)
    _check_state_layout(diagram, root, systems)
    x0 = root.get_continuous_state_vector().CopyToVector()

    bindings, w_vars, exo = {}, [], []
    out_memo, tracers = {}, {}

    def in_expr(s, i):
        key = (id(s), int(i))
        if key not in conn:
            raise NotFlattenable(f"input {i} of '{s.get_name()}' is not connected")
        src, k = conn[key]
        return out_expr(src, k)

    def tracer(s):
        if id(s) not in tracers:
            tracers[id(s)] = _tracer_for(s, t, state_of.get(id(s), []), root, bindings,
                                         lambda i, s=s: in_expr(s, i), CompiledVectorSystem,
                                         lambda i, s=s: (id(s), int(i)) in conn)
        return tracers[id(s)]

    def out_expr(s, k):
        key = (id(s), k)
        if key in out_memo:
            return out_memo[key]
        if out_memo.get(("active",) + key):
            raise NotFlattenable(f"algebraic loop through output {k} of '{s.get_name()}'")
        out_memo[("active",) + key] = True
        tr = tracer(s)
        if tr == "exogenous":
            port = s.get_output_port(k)
            vs = [sym.Variable(f"w{len(w_vars) + j}:{s.get_name()}") for j in range(port.size())]
            exo.append(Exogenous(s, port, len(w_vars), port.size()))
            w_vars.extend(vs)
            e = _as_expr(vs)
        else:
            e = _as_expr(tr.output(k))
        out_memo[key] = list(e)
        return out_memo[key]

    xdot = []
    with _deep_recursion():
        for s in systems:
            if not s.num_continuous_states():
                continue
            tr = tracer(s)
            if tr == "exogenous":
                raise NotFlattenable(f"'{s.get_name()}' has continuous states but no math")
            d = list(_as_expr(tr.derivatives()))
            if len(d) != s.num_continuous_states():
                raise NotFlattenable(f"'{s.get_name()}': {len(d)} derivatives for "
                                     f"{s.num_continuous_states()} states")
            xdot += d
        logged, loggers = {}, {}
        for s in systems:
            if isinstance(s, VectorLogSink):
                logged[s.get_name()] = in_expr(s, 0)
                loggers[s.get_name()] = s
    return FlatOde(t, x_vars, w_vars, exo, xdot, bindings, logged, loggers, x0, names)


def _check_state_layout(diagram, root, systems):
    """The diagram's state vector is its subsystems' states in ``GetSystems`` order."""
    ctx = root.Clone()
    n = ctx.num_continuous_states()
    ctx.SetContinuousState(np.arange(n, dtype=float))
    at = 0
    for s in systems:
        k = s.num_continuous_states()
        if not k:
            continue
        got = s.GetMyContextFromRoot(ctx).get_continuous_state_vector().CopyToVector()
        if not np.array_equal(got, np.arange(at, at + k)):
            raise NotFlattenable(f"state layout of '{s.get_name()}' is not the expected one")
        at += k


class _CompiledTracer:
    def __init__(self, s, t, bindings, in_expr):
        self.s, self.t = s, t
        u = in_expr(0) if s.num_input_ports() else []
        for v, e in zip(s._yaw_inputs, u):
            bindings[v.get_id()] = e
        self._t_bound = s._yaw_t
        if s._yaw_t.get_id() != t.get_id():
            bindings[s._yaw_t.get_id()] = sym.Expression(t)

    def output(self, k):
        return self.s._yaw_exprs

    def derivatives(self):
        return []


class _BlockTracer:
    def __init__(self, b, t, x_vars, in_expr):
        self.b, self.t, self.x = b, t, _as_expr(x_vars) if len(x_vars) else np.zeros(0)
        self._in = in_expr
        self._ports = {name: i for i, name in enumerate(b.input_sizes)}

    def _inputs(self):
        return Inputs(lambda name: np.asarray(self._in(self._ports[name]), dtype=object))

    def output(self, k):
        name = self.b.get_output_port(k).get_name()
        size = self.b.output_specs[name][0]
        y = self.b.output(name, self.t, self.x, self._inputs())
        return np.asarray(y, dtype=object).reshape(size)

    def derivatives(self):
        return np.asarray(self.b.derivatives(self.t, self.x, self._inputs()),
                          dtype=object).reshape(self.b.num_states)


class _DrakeTracer:
    """Drake's own symbolic evaluation of a system converted by ``ToSymbolicMaybe``."""

    def __init__(self, s, ss, t, x_vars, root, bindings, in_expr, connected):
        self.ss = ss
        self.ctx = ss.CreateDefaultContext()
        self.ctx.SetTimeStateAndParametersFrom(s.GetMyContextFromRoot(root))
        self.ctx.SetTime(sym.Expression(t))
        if len(x_vars):
            self.ctx.SetContinuousState(_as_expr(x_vars))
        self._in, self._bindings, self._name = in_expr, bindings, s.get_name()
        self._connected = connected
        self._fixed = False

    def _fix_inputs(self):
        if self._fixed:
            return
        self._fixed = True
        for i in range(self.ss.num_input_ports()):
            port = self.ss.get_input_port(i)
            if (port.get_data_type() == PortDataType.kAbstractValued or not port.size()
                    or not self._connected(i)):
                continue        # left unfixed: Drake says so if the math needs it
            vs = [sym.Variable(f"{self._name}.u{i}[{j}]") for j in range(port.size())]
            for v, e in zip(vs, self._in(i)):
                self._bindings[v.get_id()] = e
            port.FixValue(self.ctx, _as_expr(vs))

    def output(self, k):
        port = self.ss.get_output_port(k)
        if self.ss.num_input_ports():
            self._fix_inputs()
        return np.asarray(port.Eval(self.ctx), dtype=object)

    def derivatives(self):
        self._fix_inputs()
        return self.ss.EvalTimeDerivatives(self.ctx).CopyToVector()


def _tracer_for(s, t, x_vars, root, bindings, in_expr, compiled_cls, connected):
    if isinstance(s, compiled_cls):
        return _CompiledTracer(s, t, bindings, in_expr)
    if isinstance(s, Block):
        return _BlockTracer(s, t, x_vars, in_expr)
    if isinstance(s, VectorLogSink):
        return None
    ss = None
    try:
        ss = s.ToSymbolicMaybe()
    except (RuntimeError, TypeError, AttributeError):
        ss = None
    source = not s.num_continuous_states() and not s.num_input_ports()
    if ss is not None:
        tr = _DrakeTracer(s, ss, t, x_vars, root, bindings, in_expr, connected)
        if not source:
            return tr
        try:       # a constant source is traced; one that reads the time is exogenous
            if all(not _as_expr(tr.output(k))[j].GetVariables().size()
                   for k in range(s.num_output_ports())
                   for j in range(s.get_output_port(k).size())):
                return tr
        except RuntimeError:
            pass
    if source:
        return "exogenous"
    raise NotFlattenable(f"'{s.get_name()}' ({type(s).__name__}) cannot be written as "
                         f"expressions")
