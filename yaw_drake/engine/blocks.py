"""The one pattern every custom yaw_drake system follows, and how they are wired.

``Block`` is a Drake ``LeafSystem`` whose equations live in two plain methods,
``derivatives(t, x, u)`` and ``output(name, t, x, u)``, written with
``yaw_drake.engine.mathfn`` so they accept floats *and* symbolic expressions.

``Wiring`` holds a set of Blocks and their connections once, and can add them
to a ``DiagramBuilder`` in two equivalent forms:

* ``build_readable``: every Block as its own Python LeafSystem (easy to
  inspect, one port per signal, the form the unit tests check);
* ``build_fused``: the same equations traced once into ``pydrake.symbolic``
  and compiled by numba into one system (``yaw_drake.engine.compiled``), which
  the CVODE backend flattens into one compiled ODE (``yaw_drake.engine.ode``).

Both forms expose the same exported input and output ports (by name), so the
rest of the diagram does not know which one it got; ``tests/engine/test_blocks.py``
checks that they compute the same derivatives and outputs.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pydrake.symbolic as sym
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import Demultiplexer, PassThrough

from .compiled import add_compiled_system, add_state_function
from .lifetime import SystemMeta, weak_callback


class Inputs:
    """Lazy access to a Block's input values: a port is evaluated only when read.

    Lazy evaluation matters: an output that depends only on state must not
    touch the inputs, or the closed loop would see a false algebraic loop.
    """

    def __init__(self, getter):
        self._getter = getter
        self._cache = {}

    def __getitem__(self, name):
        if name not in self._cache:
            self._cache[name] = self._getter(name)
        return self._cache[name]


class Block(LeafSystem, metaclass=SystemMeta):
    """A LeafSystem defined by its port sizes, its state size and two math methods.

    Subclasses call ``super().__init__(inputs=..., outputs=..., num_states=...)``
    where ``inputs`` maps port name -> size and ``outputs`` maps port name ->
    (size, depends_on_inputs). Outputs with ``depends_on_inputs=False`` are
    computed from time and state only (no direct feedthrough).
    """

    def __init__(self, inputs: dict, outputs: dict, num_states: int = 0,
                 initial_state=None, state_names=None):
        super().__init__()
        self.input_sizes = dict(inputs)
        self.output_specs = {k: (int(v[0]), bool(v[1])) for k, v in outputs.items()}
        self.num_states = int(num_states)
        self.state_names = list(state_names) if state_names else [
            f"x{i}" for i in range(self.num_states)]
        self._in_ports = {}
        for name, size in self.input_sizes.items():
            self._in_ports[name] = self.DeclareVectorInputPort(name, int(size))
        if self.num_states:
            x0 = np.zeros(self.num_states) if initial_state is None else np.asarray(
                initial_state, dtype=float)
            self.DeclareContinuousState(BasicVector(x0))
        for name, (size, feedthrough) in self.output_specs.items():
            kwargs = {}
            if not feedthrough:
                kwargs["prerequisites_of_calc"] = {self.time_ticket(), self.xc_ticket()}
            self.DeclareVectorOutputPort(
                name, size, self._make_output_calc(name), **kwargs)

    # ---- math to override -------------------------------------------------
    def derivatives(self, t, x, u: Inputs):
        """State derivatives as a vector (float or symbolic). Default: stateless."""
        return np.zeros(0)

    def output(self, name: str, t, x, u: Inputs):
        raise NotImplementedError(f"{type(self).__name__} has no output {name!r}")

    def default_state(self) -> np.ndarray:
        if not self.num_states:
            return np.zeros(0)
        return self.AllocateContext().get_continuous_state_vector().CopyToVector()

    # ---- Drake plumbing ---------------------------------------------------
    def _inputs(self, context):
        return Inputs(lambda name: self._in_ports[name].Eval(context))

    def _state(self, context):
        if not self.num_states:
            return np.zeros(0)
        return context.get_continuous_state_vector().CopyToVector()

    def _make_output_calc(self, name):
        # Drake keeps the callback in C++: it must not hold the Block (engine.lifetime)
        size, feedthrough = self.output_specs[name]
        return weak_callback(self, type(self)._calc_output, name, size, feedthrough)

    def _calc_output(self, name, size, feedthrough, context, output):
        if feedthrough:
            u = self._inputs(context)
        else:
            u = Inputs(lambda port: _no_input(self, name, port))
        y = self.output(name, context.get_time(), self._state(context), u)
        output.SetFromVector(np.asarray(y, dtype=float).reshape(size))

    def DoCalcTimeDerivatives(self, context, derivatives):
        if not self.num_states:
            return
        xdot = self.derivatives(context.get_time(), self._state(context),
                                self._inputs(context))
        derivatives.get_mutable_vector().SetFromVector(np.asarray(xdot, dtype=float))

    def input(self, name):
        return self._in_ports[name]


def _no_input(block, output_name, port):
    raise RuntimeError(
        f"{type(block).__name__}.{output_name} is declared state-only but read input {port!r}")


@dataclass
class Wiring:
    """A set of Blocks, their internal connections, and the exported ports."""

    blocks: dict = field(default_factory=dict)
    connections: list = field(default_factory=list)        # (src_blk, src_port, dst_blk, dst_port)
    exported_inputs: dict = field(default_factory=dict)    # name -> (size, [(blk, port), ...])
    exported_outputs: dict = field(default_factory=dict)   # name -> (blk, port)

    def add(self, name: str, block: Block) -> Block:
        if name in self.blocks:
            raise ValueError(f"block {name!r} added twice")
        block.set_name(name)
        self.blocks[name] = block
        return block

    @staticmethod
    def _split(ref):
        blk, _, port = ref.partition(".")
        return blk, port

    def connect(self, src: str, dst: str):
        sb, sp = self._split(src)
        db, dp = self._split(dst)
        self._check(sb, sp, output=True)
        self._check(db, dp, output=False)
        self.connections.append((sb, sp, db, dp))

    def export_input(self, name: str, size: int, *dsts: str):
        targets = []
        for d in dsts:
            db, dp = self._split(d)
            self._check(db, dp, output=False)
            if self.blocks[db].input_sizes[dp] != size:
                raise ValueError(f"exported input {name} (size {size}) to {d} of size "
                                 f"{self.blocks[db].input_sizes[dp]}")
            targets.append((db, dp))
        if name in self.exported_inputs:
            old_size, old = self.exported_inputs[name]
            targets = old + targets
        self.exported_inputs[name] = (int(size), targets)

    def export_output(self, name: str, src: str):
        sb, sp = self._split(src)
        self._check(sb, sp, output=True)
        self.exported_outputs[name] = (sb, sp)

    def _check(self, blk, port, output):
        if blk not in self.blocks:
            raise ValueError(f"no block {blk!r} in the wiring")
        b = self.blocks[blk]
        names = b.output_specs if output else b.input_sizes
        if port not in names:
            kind = "output" if output else "input"
            raise ValueError(f"block {blk!r} has no {kind} {port!r} (has {sorted(names)})")

    # ------------------------------------------------------------------
    def _sources(self):
        src = {}
        for sb, sp, db, dp in self.connections:
            if (db, dp) in src:
                raise ValueError(f"input {db}.{dp} connected twice")
            src[(db, dp)] = ("block", sb, sp)
        for name, (size, targets) in self.exported_inputs.items():
            for db, dp in targets:
                if (db, dp) in src:
                    raise ValueError(f"input {db}.{dp} connected twice")
                src[(db, dp)] = ("export", name, None)
        for bname, b in self.blocks.items():
            for p in b.input_sizes:
                if (bname, p) not in src:
                    raise ValueError(f"input {bname}.{p} is not connected")
        return src

    def build_readable(self, builder):
        """Add each Block as its own LeafSystem. Returns (inputs, outputs) port dicts."""
        self._sources()          # checks every input is connected exactly once
        for b in self.blocks.values():
            builder.AddSystem(b)
        for sb, sp, db, dp in self.connections:
            builder.Connect(self.blocks[sb].GetOutputPort(sp), self.blocks[db].input(dp))
        inputs = {}
        for name, (size, targets) in self.exported_inputs.items():
            pt = builder.AddNamedSystem(f"in:{name}", PassThrough(size))
            for db, dp in targets:
                builder.Connect(pt.get_output_port(), self.blocks[db].input(dp))
            inputs[name] = pt.get_input_port()
        outputs = {name: self.blocks[b].GetOutputPort(p)
                   for name, (b, p) in self.exported_outputs.items()}
        return inputs, outputs

    def trace(self):
        """Trace every Block symbolically.

        Returns (t, state_vars, input_vars, xdot_exprs, output_exprs, x0) where
        input_vars and output_exprs are dicts keyed by exported name.
        """
        src = self._sources()
        t = sym.Variable("t")
        in_vars = {name: np.array([sym.Variable(f"{name}[{i}]") for i in range(size)])
                   for name, (size, _) in self.exported_inputs.items()}
        x_vars = {bn: np.array([sym.Variable(f"{bn}.{s}") for s in b.state_names])
                  for bn, b in self.blocks.items()}
        memo = {}
        active = set()

        def out_expr(bn, port):
            key = (bn, port)
            if key in memo:
                return memo[key]
            if key in active:
                raise ValueError(f"algebraic loop through {bn}.{port}")
            active.add(key)
            b = self.blocks[bn]
            size, feedthrough = b.output_specs[port]
            if feedthrough:
                u = Inputs(lambda p: in_expr(bn, p))
            else:
                u = Inputs(lambda p: _no_input(b, port, p))
            y = np.asarray(b.output(port, t, _as_expr(x_vars[bn]), u), dtype=object).reshape(size)
            active.discard(key)
            memo[key] = _as_expr(y)
            return memo[key]

        def in_expr(bn, port):
            kind, a, p = src[(bn, port)]
            return in_vars[a] if kind == "export" else out_expr(a, p)

        xdot, states, x0 = [], [], []
        for bn, b in self.blocks.items():
            if not b.num_states:
                continue
            d = b.derivatives(t, _as_expr(x_vars[bn]), Inputs(lambda p, bn=bn: in_expr(bn, p)))
            d = np.asarray(d, dtype=object).reshape(b.num_states)
            xdot.extend(_as_expr(d))
            states.extend(x_vars[bn])
            x0.extend(b.default_state())
        outs = {name: out_expr(b, p) for name, (b, p) in self.exported_outputs.items()}
        return t, states, in_vars, xdot, outs, np.array(x0, dtype=float)

    def build_fused(self, builder, name="fused_linkage_forces", alone=("linkage_state",)):
        """Add all Blocks fused: traced once and compiled by numba (``yaw_drake.engine.compiled``,
        every shared subexpression computed once). Returns (inputs, outputs, system).

        The states are in one ``Integrator`` (the returned system, carrying
        ``_yaw_default_state`` / ``_yaw_state_names``), the derivatives and the outputs that
        read an exported input in one stateless ``CompiledVectorSystem`` fed by the states and
        the exported inputs. Outputs that read no exported input come from their own system
        fed by the states alone, so that they carry no direct feedthrough; an output named in
        ``alone`` gets its own, so that the loop reading it does not compute the others (the
        logged outputs share one system, evaluated at publish only)."""
        t, states, in_vars, xdot, outs, x0 = self.trace()
        if not states:   # an Integrator of no state cannot be integrated: a constant one
            states, xdot = [sym.Variable(f"{name}.unused")], [sym.Expression(0.0)]
            x0 = np.zeros(1)
        u_all = [v for n in in_vars for v in in_vars[n]]
        free = [n for n in outs if not (u_all and _reads_any(list(outs[n]), u_all))]
        fed = [n for n in outs if n not in free]
        inputs, outputs, system = add_compiled_system(
            builder, name, t, states, in_vars, {n: len(outs[n]) for n in fed},
            list(xdot) + [e for n in fed for e in outs[n]])
        groups = [[n] for n in free if n in alone] + [[n for n in free if n not in alone]]
        for k, group in enumerate(g for g in groups if g):
            sname = f"{name}_state_outputs{k}"
            port = add_state_function(builder, sname, t, states,
                                      [e for n in group for e in outs[n]],
                                      system.get_output_port())
            demux = builder.AddNamedSystem(f"{sname}_split", Demultiplexer(
                [len(outs[n]) for n in group]))
            builder.Connect(port, demux.get_input_port())
            outputs.update({n: demux.get_output_port(i) for i, n in enumerate(group)})
        system._yaw_default_state = x0
        system._yaw_state_names = [v.get_name() for v in states]
        return inputs, outputs, system


def _reads_any(exprs, variables) -> bool:
    ids = {v.get_id() for v in variables}
    return any(v.get_id() in ids for e in exprs for v in e.GetVariables())


def _as_expr(arr):
    return np.array([e if isinstance(e, sym.Expression) else sym.Expression(e)
                     for e in np.asarray(arr, dtype=object).flat], dtype=object)


def set_fused_default_state(diagram, diagram_context):
    """Write each fused system's traced initial state into a diagram context."""
    for sys in diagram.GetSystems():
        x0 = getattr(sys, "_yaw_default_state", None)
        if x0 is not None and len(x0):
            sys.GetMyMutableContextFromRoot(diagram_context).SetContinuousState(x0)
