"""Other integrators on the same equations, for the bench: what a Python user would try.

* ``lsoda_figures(sc, rtol, atol)``: scipy's LSODA (``solve_ivp(method="LSODA")``) on the
  diagram's own ``CalcTimeDerivatives`` (the diagram ``build.build`` makes, compiled fused
  form), as issue 15 tried it: Drake evaluates every derivative, LSODA picks its steps and
  switches between Adams and BDF with its own finite-difference Jacobian.
  ``on="compiled"``: the same LSODA on the flattened compiled ODE the CVODE backend
  integrates (``yaw_drake.engine.ode``), which separates the integrator's share from the cost
  of an evaluation.
* ``ladder(run_at, tolerances, target_deg)``: a peer at the loosest of ``tolerances`` whose
  rudder is within ``target_deg`` of the tight reference (same or better accuracy than the
  project's run); every rung tried is kept.

Figures have the keys of ``bench.run_figures`` (``_trace`` the rudder, deg).
"""
from __future__ import annotations

import logging
import time

import numpy as np

from ..model.build import build
from ..model.simulate import compiled_ode, make_simulator, warm_up
from ..units import DEG

log = logging.getLogger(__name__)


def _rudder_deg(model, ctx, t, X):
    """The rudder (deg) at each (t, x) of the diagram state."""
    i = model.joint_index.q["rudder_hinge"]
    out = np.empty(len(t))
    for k in range(len(t)):
        ctx.SetTime(float(t[k]))
        ctx.SetContinuousState(X[k])
        out[k] = model.linkage_state(ctx)[i] / DEG
    return out


def lsoda_figures(sc, rtol: float, atol: float, max_step: float = None, on: str = "diagram"):
    """scipy LSODA on ``sc``'s diagram derivatives (``on="diagram"``) or its compiled ODE
    (``on="compiled"``); max step default the scenario's integrator's."""
    from scipy.integrate import solve_ivp
    model = build(sc)
    sim = make_simulator(model)
    ctx = sim.get_mutable_context()
    if ctx.num_discrete_state_groups() or ctx.num_abstract_states():
        raise ValueError("LSODA peer: the diagram has discrete events (held-noise turbulence)")
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    counter = [0]
    if on == "compiled":
        ode = compiled_ode(model, ctx)
        buf = np.zeros(len(x0))

        def f(t, x):
            counter[0] += 1
            ode.rhs(t, x, buf)
            return buf.copy()
    else:
        d = model.diagram
        der = d.AllocateTimeDerivatives()
        fctx = ctx.Clone()
        warm_up(d)

        def f(t, x):
            counter[0] += 1
            fctx.SetTime(t)
            fctx.SetContinuousState(x)
            d.CalcTimeDerivatives(fctx, der)
            return der.CopyToVector()
    t_end = sc.simulation.duration_s
    h = sc.simulation.integrator.max_step_size if max_step is None else max_step
    wall0, cpu0 = time.perf_counter(), time.process_time()
    sol = solve_ivp(f, (0.0, t_end), x0, method="LSODA", rtol=rtol, atol=atol,
                    max_step=h if h and h > 0 else np.inf)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    if not sol.success:
        raise RuntimeError(f"LSODA failed: {sol.message}")
    rudder = _rudder_deg(model, ctx, sol.t, sol.y.T)
    sim_s = float(sol.t[-1] - sol.t[0])
    return {"integrator": {"scheme": "scipy LSODA", "rtol": rtol, "atol": atol,
                           "max_step_size_s": h, "on": on},
            "rtol": rtol, "atol": atol, "simulated_s": sim_s, "wall_s": wall,
            "realtime_factor": sim_s / wall if wall > 0 else float("inf"),
            "cpu_s": cpu, "realtime_factor_cpu": sim_s / cpu if cpu > 0 else float("inf"),
            "steps": int(len(sol.t) - 1), "derivative_evals": int(counter[0]),
            "us_per_eval": wall / counter[0] * 1e6 if counter[0] else float("nan"),
            "rudder_deg_max": float(np.max(np.abs(rudder))),
            "_trace": (np.asarray(sol.t), rudder)}


def ladder(run_at, tolerances, error_of, target_deg: float, name: str = ""):
    """``run_at(tol)`` -> figures, for each tolerance from the loosest until ``error_of(figs)``
    <= ``target_deg``; returns (chosen figures, [every rung's summary]). The chosen one is the
    first that meets the target, else the last tried."""
    rungs, chosen = [], None
    for tol in tolerances:
        log.info("bench peer %s: tolerance %g", name, tol)
        figs = run_at(tol)
        err = error_of(figs)
        figs["rudder_error_vs_tight_reference_deg"] = err
        figs["rudder_error_vs_reference_deg"] = err      # docs/interfaces.md: vs the tight one
        figs["meets_accuracy"] = bool(err <= target_deg)
        rungs.append({"tolerance": tol, "wall_s": figs["wall_s"], "cpu_s": figs["cpu_s"],
                      "realtime_factor": figs["realtime_factor"],
                      "derivative_evals": figs["derivative_evals"], "steps": figs["steps"],
                      "rudder_error_vs_tight_reference_deg": err})
        chosen = figs
        if figs["meets_accuracy"]:
            break
    return chosen, rungs
