"""Inspection limits that bring P(exceed) under a target while tightening as little as
possible.

Each factor's limit moves from its current value ``from`` toward a ``floor`` (the tightest a
maintenance manual could ask for) on a grid of ``steps`` equal steps. ``p_of_limits`` is a
deterministic function of the limits (the caller evaluates a metamodel on one fixed sample:
common random numbers, so two allocations differ by the limits, not by the sample). The cost
is by default the sum of the relative tightenings ``(from - to) / (from - floor)``, or a
callable of the limits, or a dict of weights per factor on the relative tightenings.

The search (greedy, then a loosening pass):
1. from all limits at ``from``, take one grid step on the factor that lowers p most per unit
   of added cost, until p <= target (where no single step lowers p, the step that does is a
   factor's whole remaining range, the one best per unit cost);
2. then loosen each factor, most tightened first, to the loosest grid level (scanned from
   ``from``) at which p stays under the target, until no factor can be loosened (p need not
   be monotone in one limit, so the scan does not stop at the first level that fails).
For a p that is additive over factors and linear in each limit this reaches the optimum of the
linear programme (tighten the factors by p per unit cost, best first); in general it is a
local optimum on the grid. When even all floors do not meet the target, ``feasible`` is False
and the limits are the floors with the p they reach.

``buys[f]`` is what factor f's allocated tightening alone buys: ``p(from) - p(from, but f at
its allocated limit)``.
"""
import logging

import numpy as np

from ..errors import InputError, require

log = logging.getLogger(__name__)


def _cost_function(bounds, cost):
    names = list(bounds)

    def relative(limits, f):
        a, b = bounds[f]
        return (a - limits[f]) / (a - b)

    if cost is None:
        return lambda limits: float(sum(relative(limits, f) for f in names))
    if isinstance(cost, dict):
        require(set(cost) == set(names), "allocation.cost",
                f"weights must name exactly the factors {names}, got {sorted(cost)}")
        return lambda limits: float(sum(cost[f] * relative(limits, f) for f in names))
    require(callable(cost), "allocation.cost", "cost must be None, a dict or a callable")
    return lambda limits: float(cost(limits))


def allocate(p_of_limits, bounds: dict, target: float, steps=20, cost=None) -> dict:
    """Limits per factor that bring ``p_of_limits`` to at most ``target`` at least cost
    (module docstring). ``bounds``: {factor: (from, floor)}, from != floor (a floor above
    ``from`` is a lower inspection limit raised toward it)."""
    where = "allocation.allocate"
    require(len(bounds) >= 1, where, "no factors")
    require(0.0 < target < 1.0, where, f"target must be in (0, 1), got {target!r}")
    require(int(steps) >= 1, where, f"steps must be >= 1, got {steps!r}")
    for f, (a, b) in bounds.items():
        require(np.isfinite(a) and np.isfinite(b) and a != b, f"allocation.bounds.{f}",
                f"need finite from != floor, got ({a!r}, {b!r})")
    names, steps = list(bounds), int(steps)
    cost_of = _cost_function(bounds, cost)

    def limits_of(level):
        return {f: bounds[f][0] - (bounds[f][0] - bounds[f][1]) * level[f] / steps
                for f in names}

    memo = {}

    def p_at(level):
        key = tuple(level[f] for f in names)
        if key not in memo:
            p = float(p_of_limits(limits_of(level)))
            if not np.isfinite(p):
                raise InputError(where, f"p_of_limits gave {p} at {limits_of(level)}")
            memo[key] = p
        return memo[key]

    level = {f: 0 for f in names}
    p0 = p_at(level)
    path = [{"move": "start", "limits": limits_of(level), "p": p0, "cost": cost_of(
        limits_of(level))}]
    floors = {f: steps for f in names}
    p_floor = p_at(floors)
    if p_floor > target:
        log.info("allocation: even the floors give p %.4g > target %.4g", p_floor, target)
        return _result(limits_of(floors), p_floor, cost_of(limits_of(floors)), path, False,
                       names, p_at, floors, p0, target)
    p = p0
    while p > target:
        c = cost_of(limits_of(level))
        best = None
        for jump in (1, None):                # one step; else a factor's whole remaining range
            for f in names:
                if level[f] == steps:
                    continue
                trial = {**level, f: steps if jump is None else level[f] + 1}
                dp = p - p_at(trial)
                dc = cost_of(limits_of(trial)) - c
                gain = dp / dc if dc > 0 else (np.inf if dp > 0 else -np.inf)
                if dp > 0 and (best is None or gain > best[0]):
                    best = (gain, f, trial)
            if best is not None:
                break
        if best is None:                      # nothing lowers p any more, yet floors do
            level = floors
        else:
            level = best[2]
        p = p_at(level)
        path.append({"move": f"tighten {best[1] if best else 'all to floors'}",
                     "limits": limits_of(level), "p": p, "cost": cost_of(limits_of(level))})
    changed = True
    while changed:
        changed = False
        for f in sorted(names, key=lambda g: -level[g]):
            # the loosest level that keeps p under the target, scanned from "from": p need
            # not be monotone in one limit (a metamodel between regions the runs saw)
            for lv in range(level[f]):
                trial = {**level, f: lv}
                if p_at(trial) <= target:
                    level, changed = trial, True
                    p = p_at(level)
                    path.append({"move": f"loosen {f}", "limits": limits_of(level), "p": p,
                                 "cost": cost_of(limits_of(level))})
                    break
    return _result(limits_of(level), p, cost_of(limits_of(level)), path, True, names, p_at,
                   level, p0, target)


def _result(limits, p, cost, path, feasible, names, p_at, level, p0, target):
    buys = {f: p0 - p_at({**{g: 0 for g in names}, f: level[f]}) for f in names}
    return {"limits": limits, "p": p, "cost": cost, "path": path, "feasible": feasible,
            "buys": buys, "p_from": p0, "target": target,
            "method": "greedy steepest descent in p per unit cost on the grid, then loosening"}
