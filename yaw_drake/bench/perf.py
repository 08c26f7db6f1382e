"""Profiling helpers: what one derivative evaluation costs, and which modes limit the step.

* ``eval_costs(model)``: microseconds per derivative evaluation of the whole diagram, of the
  MultibodyPlant alone (None on the simplified plant, which has none) and of each fused
  (compiled) part, with the caches
  invalidated between calls as they are inside an integrator;
* ``expression_nodes(wiring)``: the size of the traced expression trees (what a tree walk
  evaluates: it does not share common subtrees); ``fused_nodes(diagram)``: the same count over
  the expressions of the built fused systems (their compiled code computes each shared
  subexpression once, ``yaw_drake.engine.cse.Dag``);
* ``jacobian(model, context)`` / ``stiff_modes(...)``: the linearized diagram by central
  finite differences, its fastest eigenvalues and the states each mode lives in;
* ``step_profile(...)``: integrator steps and evaluations per window of simulated time.
"""
from __future__ import annotations

import sys
import time

import numpy as np
import pydrake.symbolic as sym
from pydrake.systems.framework import Diagram

from ..engine.blocks import set_fused_default_state
from ..engine.compiled import CompiledVectorSystem
from ..engine.cse import tree_nodes
from ..engine.linearize import jacobian as diagram_jacobian


def _per_call_us(fn, n):
    t0 = time.perf_counter()
    for i in range(n):
        fn(i)
    return (time.perf_counter() - t0) / n * 1e6


def fused_systems(diagram):
    """The fused systems (CompiledVectorSystem) in ``diagram``."""
    found = []
    for s in diagram.GetSystems():
        if isinstance(s, CompiledVectorSystem):
            found.append(s)
        elif isinstance(s, Diagram):
            found += fused_systems(s)
    return found


def eval_costs(model, context=None, n=2000) -> dict:
    """us per call: diagram derivatives, plant alone (None without a MultibodyPlant: the
    simplified plant), each fused system's derivatives/outputs.

    The state is nudged before every call so that no cached value is reused (as in a step).
    """
    d = model.diagram
    ctx = context.Clone() if context is not None else d.CreateDefaultContext()
    if context is None:
        set_fused_default_state(d, ctx)
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    der = d.AllocateTimeDerivatives()

    def diagram_eval(i):
        x = x0.copy()
        x[0] += 1e-12 * (i % 7)
        ctx.SetContinuousState(x)
        d.CalcTimeDerivatives(ctx, der)

    out = {"diagram_us": _per_call_us(diagram_eval, n)}
    plant = model.plant
    out["plant_us"] = _plant_us(model, ctx, n) if plant is not None else None
    out["fused"] = _fused_costs(d, ctx, n)
    out["fused_total_us"] = sum(f["derivatives_us"] + f["output_us"] for f in out["fused"])
    return out


def _plant_us(model, ctx, n) -> float:
    """us per MultibodyPlant derivative evaluation at the diagram context's linkage state (the
    simplified plant has no MultibodyPlant: its two masses are a Block of the fused system)."""
    plant = model.plant
    pctx = plant.CreateDefaultContext()
    plant.get_applied_generalized_force_input_port().FixValue(
        pctx, np.zeros(plant.num_velocities()))
    pder = plant.AllocateTimeDerivatives()
    xp = model.linkage_state(ctx)

    def plant_eval(i):
        x = xp.copy()
        x[0] += 1e-12 * (i % 7)
        pctx.SetContinuousState(x)
        plant.CalcTimeDerivatives(pctx, pder)

    return _per_call_us(plant_eval, n)


def _fused_costs(d, ctx, n) -> list:
    """us per derivative and output evaluation of each fused system, its inputs fixed at their
    values in ``ctx``."""
    fused = []
    for s in fused_systems(d):
        sub = s.GetMyContextFromRoot(ctx)
        sctx = s.CreateDefaultContext()
        sctx.SetTimeStateAndParametersFrom(sub)
        for k in range(s.num_input_ports()):
            port = s.get_input_port(k)
            port.FixValue(sctx, port.Eval(sub))
        xs = sctx.get_continuous_state_vector().CopyToVector()
        sder = s.AllocateTimeDerivatives()

        def nudge(i, xs=xs, sctx=sctx):
            x = xs.copy()
            if len(x):
                x[0] += 1e-12 * (i % 7)
                sctx.SetContinuousState(x)
            else:
                sctx.SetTime(1e-12 * (i % 7))

        def s_der(i, s=s, sctx=sctx, sder=sder):
            nudge(i)
            s.CalcTimeDerivatives(sctx, sder)

        def s_out(i, s=s, sctx=sctx):
            nudge(i)
            s.get_output_port().Eval(sctx)
        fused.append({"name": s.get_name(), "states": s.num_continuous_states(),
                      "derivatives_us": (_per_call_us(s_der, n) if s.num_continuous_states()
                                         else 0.0),
                      "output_us": _per_call_us(s_out, n)})
    return fused


def _count(e, memo_depth=0):
    """Tree size of an Expression/Formula (shared subtrees counted each time, as evaluated)."""
    if isinstance(e, sym.Expression) and e.get_kind() in (sym.ExpressionKind.Var,
                                                          sym.ExpressionKind.Constant):
        return 1
    try:
        _, args = e.Unapply()
    except (RuntimeError, TypeError, ValueError):
        return 1
    n = 1
    for a in args:
        if isinstance(a, (sym.Expression, sym.Formula)):
            n += _count(a)
    return n


def expression_nodes(wiring) -> dict:
    """Tree nodes per traced derivative and output (name -> count) and their total."""
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 100000))
    try:
        _, states, _, xdot, outs, _ = wiring.trace()
        res = {f"d/dt {s.get_name()}": _count(e) for s, e in zip(states, xdot)}
        for name, exprs in outs.items():
            for i, e in enumerate(exprs):
                res[f"{name}[{i}]"] = _count(e)
    finally:
        sys.setrecursionlimit(old)
    res["total"] = sum(res.values())
    return res


def fused_nodes(diagram) -> dict:
    """Tree nodes of each fused system's expressions, as a tree walk would evaluate them."""
    res = {s.get_name(): sum(tree_nodes(e) for e in s._yaw_exprs)
           for s in fused_systems(diagram) if hasattr(s, "_yaw_exprs")}
    res["total"] = sum(res.values())
    return res


def state_names(model) -> list:
    """Names of the diagram's continuous states, in the order of its state vector."""
    names = []

    def visit(system):
        if isinstance(system, Diagram):
            for s in system.GetSystems():
                visit(s)
            return
        n = system.num_continuous_states()
        if not n:
            return
        if system is model.plant and model.plant_in_diagram:
            names.extend(model.plant.GetStateNames(False))
        elif hasattr(system, "_yaw_state_names"):      # the fused Blocks' state holder
            names.extend(system._yaw_state_names)
        else:
            names.extend(f"{system.get_name()}[{i}]" for i in range(n))
    visit(model.diagram)
    return names


def jacobian(model, context, rel_step=1e-7) -> np.ndarray:
    """d xdot / d x of the whole diagram at ``context`` (central finite differences)."""
    return diagram_jacobian(model.diagram, context, rel_step)


def stiff_modes(model, context, count=6, names=None) -> list:
    """The ``count`` fastest eigenvalues of the linearized diagram, each with the states that
    carry most of its eigenvector: [{"eig": complex, "states": [(name, share), ...]}]."""
    names = names or state_names(model)
    w, v = np.linalg.eig(jacobian(model, context))
    order = np.argsort(-np.abs(w))
    modes = []
    seen = set()
    for k in order:
        key = (round(w[k].real, 3), round(abs(w[k].imag), 3))
        if key in seen:          # the conjugate of a mode already listed
            continue
        seen.add(key)
        share = np.abs(v[:, k]) / np.abs(v[:, k]).sum()
        top = np.argsort(-share)[:3]
        modes.append({"eig": complex(w[k]), "states": [(names[i], round(float(share[i]), 3))
                                                      for i in top]})
        if len(modes) == count:
            break
    return modes


def step_profile(simulator, times) -> list:
    """Advance ``simulator`` through ``times``; steps, evaluations and wall time per window."""
    ig = simulator.get_integrator()
    rows, t_prev = [], simulator.get_context().get_time()
    s0, e0 = ig.get_num_steps_taken(), ig.get_num_derivative_evaluations()
    for t in times:
        w0 = time.perf_counter()
        simulator.AdvanceTo(t)
        s, e = ig.get_num_steps_taken(), ig.get_num_derivative_evaluations()
        rows.append({"t0_s": t_prev, "t1_s": t, "steps": s - s0, "derivative_evals": e - e0,
                     "wall_s": time.perf_counter() - w0})
        t_prev, s0, e0 = t, s, e
    return rows
