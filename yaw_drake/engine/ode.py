"""A flattened diagram compiled: derivatives, exact sparse Jacobian and logged signals.

``CompiledOde(flat)`` turns a ``yaw_drake.engine.flatten.FlatOde`` into three numba-compiled
straight-line functions of (t, x, w) (``yaw_drake.engine.compiled``: constants in parameter
arrays, cached on disk): the derivatives, the Jacobian d xdot / d x (structural non-zeros by
symbolic differentiation of the same DAG, ``yaw_drake.engine.jacobian``) and the inputs of
every logger. numba compiles each on its first call, so a run that needs no Jacobian compiles
none.

The exogenous values ``w`` (sources of time alone) are filled before each call:

* a ``TrajectorySource`` of a piecewise polynomial of degree <= 3 that carries its trajectory
  (``_yaw_trajectory``, the smooth gust): its segments' coefficients are read once (four
  interior samples per segment, exact for cubics) and evaluated by compiled code, held at
  the ends as ``TrajectorySource(..., zero_derivatives_beyond_limits=True)`` does;
* a ``RandomSource`` that says its period (``_yaw_sample_period_s``, the held-noise gust):
  piecewise constant, its samples drawn by Drake's own RandomSource (the same system, seeded
  as in the diagram) in a side simulator, so they are the samples Drake's Simulator would
  use; the sample times are events (``event_times``) at which the integrator must stop,
  restart and call ``hold(t)``;
* any other stateless, input-free source: its output port evaluated at the time.
"""
from __future__ import annotations

import numba
import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator

from .compiled import compile_functions
from .cse import Dag, _deep_recursion
from .flatten import FlatOde, NotFlattenable
from .structure import code_plan
from .tape import Tape


@numba.njit(cache=True, nogil=True)
def _fill_splines(t, w, pack):
    """Every spline input of ``w`` at t, from ``pack`` (``_pack_splines``); the ends held."""
    at = 1
    for _ in range(int(pack[0])):
        off, size, nb = int(pack[at]), int(pack[at + 1]), int(pack[at + 2])
        b = pack[at + 3:at + 3 + nb]
        c0 = at + 3 + nb
        n = nb - 1
        tk = t
        if tk <= b[0]:
            tk = b[0]
        elif tk >= b[n]:
            tk = b[n]
        seg = np.searchsorted(b, tk, side="right") - 1
        if seg > n - 1:
            seg = n - 1
        if seg < 0:
            seg = 0
        s = tk - b[seg]
        for r in range(size):
            k = c0 + 4 * (seg * size + r)
            w[off + r] = pack[k] + s * (pack[k + 1] + s * (pack[k + 2] + s * pack[k + 3]))
        at = c0 + 4 * n * size


@numba.njit(cache=True, nogil=True)
def _fill_splines_many(T, W, pack):
    for i in range(T.shape[0]):
        _fill_splines(T[i], W[i], pack)


def _pack_splines(splines) -> np.ndarray:
    """[count, then per spline: offset in w, rows, breaks' count, breaks, coefficients
    (segment, row, power)]: one array, so the compiled call takes three arguments (each one
    costs numba's dispatcher ~0.3 us a call)."""
    parts = [[float(len(splines))]]
    for off, size, breaks, coefs in splines:
        parts += [[off, size, len(breaks)], breaks, coefs.ravel()]
    return np.concatenate([np.asarray(q, dtype=float) for q in parts])


@numba.njit(cache=True, nogil=True)
def _scatter(vals, rows, cols, J):
    J[:, :] = 0.0
    for k in range(vals.shape[0]):
        J[rows[k], cols[k]] = vals[k]


# (trajectory, its _cubic_segments) by the trajectory's identity: the runs of a study share
# one gust spline (systems.turbulence), read once; the trajectory is kept, so its id is not
# reused while it is here
_SEGMENTS: dict = {}


def _cubic_segments(pp):
    """(breaks, coefs[segment, row, power]) of a PiecewisePolynomial of degree <= 3 with one
    column, or None."""
    return identity_memo(_SEGMENTS, pp, _read_cubic_segments)


def identity_memo(cache: dict, obj, make, size: int = 8):
    """``make(obj)``, kept in ``cache`` by the identity of ``obj`` (held with it, so that the id
    is not reused while it is there); the oldest of ``size`` entries dropped first."""
    hit = cache.get(id(obj))
    if hit is None or hit[0] is not obj:
        if len(cache) >= size:
            cache.pop(next(iter(cache)))
        hit = (obj, make(obj))
        cache[id(obj)] = hit
    return hit[1]


def _read_cubic_segments(pp):
    n = pp.get_number_of_segments()
    if pp.cols() != 1 or any(pp.getSegmentPolynomialDegree(i) > 3 for i in range(n)):
        return None
    breaks = np.asarray(pp.get_segment_times(), dtype=float)
    frac = np.array([0.2, 0.4, 0.6, 0.8])
    h = np.diff(breaks)
    ts = (breaks[:-1, None] + h[:, None] * frac[None, :]).ravel()
    vals = np.asarray(pp.vector_values(ts)).reshape(pp.rows(), n, 4)     # row, segment, point
    s = h[:, None] * frac[None, :]                       # segment, point
    V = np.ones((n, 4, 4))                                # np.vander(s_i, 4, increasing=True)
    V[:, :, 1:] = np.multiply.accumulate(np.repeat(s[:, :, None], 3, axis=2), axis=2)
    coefs = np.linalg.solve(V, vals.transpose(1, 2, 0)).transpose(0, 2, 1)   # one batched
    return breaks, coefs


class CompiledOde:
    """The compiled ODE of a ``FlatOde`` (see the module doc)."""

    def __init__(self, flat: FlatOde, root_context=None, compiled_jacobian: bool = False):
        self.flat = flat
        self.n = len(flat.x)
        self.x0 = np.array(flat.x0, dtype=float)
        self.state_names = list(flat.state_names)
        names = {flat.t.get_id(): "t"}
        names.update({v.get_id(): f"x[{j}]" for j, v in enumerate(flat.x)})
        names.update({v.get_id(): f"w[{k}]" for k, v in enumerate(flat.w)})
        tag = f"{self.n}_{len(flat.w)}"
        self.log_names = list(flat.logged)
        self.log_sizes = [len(flat.logged[k]) for k in self.log_names]
        log_roots = [e for k in self.log_names for e in flat.logged[k]]
        with _deep_recursion():        # one DAG for the three functions (shared signals once)
            dag = Dag(list(flat.xdot) + log_roots, flat.bindings)
            # the code of this structure (written once per process), the values of this model
            plan, (self._p_rhs, self._p_jac, self._p_log) = code_plan(
                dag, names, dag.roots[:self.n], dag.roots[self.n:], flat.x, tag)
        rhs_src, jac_src, log_src = plan.rhs_src, plan.jac_src, plan.log_src
        self.rows, self.cols = plan.rows, plan.cols
        self._f = compile_functions({f"ode_rhs_{tag}": rhs_src})[f"ode_rhs_{tag}"]
        nx, nw = self.n, len(flat.w)
        if compiled_jacobian:
            self._jac = compile_functions({f"ode_jac_{tag}": jac_src})[f"ode_jac_{tag}"]
        else:
            self._jac = Tape(jac_src, nx, nw, len(self._p_jac))
        self._log = Tape(log_src, nx, nw, len(self._p_log))
        self._x = np.zeros(nx)         # x copied here: CVODE's arrays are read-only, a
                                       # second numba specialization otherwise
        self.nnz = len(self.rows)
        self._jv = np.zeros(self.nnz)
        self._w = np.zeros(len(flat.w))
        self._splines, self._ports, self._held = [], [], []
        self._root = root_context
        for e in flat.exogenous:
            self._add_exogenous(e)
        self._pack = _pack_splines(self._splines)
        self.evaluations = 0
        self.jacobian_evaluations = 0

    # ---- exogenous signals ---------------------------------------------------------
    def _add_exogenous(self, e):
        traj = getattr(e.system, "_yaw_trajectory", None)
        period = getattr(e.system, "_yaw_sample_period_s", None)
        seg = _cubic_segments(traj) if traj is not None else None
        if seg is not None:
            self._splines.append((e.offset, e.size, seg[0], seg[1]))
        elif period is not None:
            self._held.append(_HeldSamples(e, float(period), self._root))
        elif e.system.num_discrete_state_groups() or e.system.num_abstract_states():
            raise NotFlattenable(f"'{e.system.get_name()}' has events the compiled ODE "
                                 f"cannot schedule")
        else:
            if self._root is None:
                raise NotFlattenable(f"'{e.system.get_name()}' needs a context to evaluate")
            self._ports.append((e, self._root.Clone()))

    @property
    def has_events(self) -> bool:
        return bool(self._held)

    def event_times(self, t0: float, t1: float) -> np.ndarray:
        """The times in (t0, t1) at which an exogenous input jumps (held samples)."""
        ts = [h.times(t0, t1) for h in self._held]
        return np.unique(np.concatenate(ts)) if ts else np.zeros(0)

    def hold(self, t: float):
        """Set the held inputs to their values on the interval that starts at ``t``."""
        for h in self._held:
            self._w[h.offset:h.offset + h.size] = h.value(t)

    def _fill_w(self, t):
        w = self._w
        if self._splines:
            _fill_splines(t, w, self._pack)
        for e, ctx in self._ports:
            ctx.SetTime(t)
            w[e.offset:e.offset + e.size] = e.port.Eval(e.system.GetMyContextFromRoot(ctx))
        return w

    # ---- the functions -------------------------------------------------------------
    def rhs(self, t, x, out):
        """out = xdot(t, x)."""
        self.evaluations += 1
        xb = self._x
        xb[:] = x
        self._f(t, xb, self._fill_w(t), self._p_rhs, out)

    def rhs_callback(self):
        """``rhs`` for an integrator's callback, with the least Python per call (~half of
        ``rhs``'s: the spline inputs filled by one compiled call, no method lookups); it
        counts in ``evaluations`` as ``rhs`` does."""
        f, xb, w, p = self._f, self._x, self._w, self._p_rhs
        if self._ports:
            fill_w = self._fill_w

            def rhs(t, x, out):
                self.evaluations += 1
                xb[:] = x
                f(t, xb, fill_w(t), p, out)
        elif self._splines:
            pack = self._pack

            def rhs(t, x, out):
                self.evaluations += 1
                xb[:] = x
                _fill_splines(t, w, pack)
                f(t, xb, w, p, out)
        else:
            def rhs(t, x, out):
                self.evaluations += 1
                xb[:] = x
                f(t, xb, w, p, out)
        return rhs

    def jacobian_values(self, t, x, out):
        """out = the structural non-zeros of d xdot / d x (CSC order: ``rows``, ``cols``)."""
        self.jacobian_evaluations += 1
        xb = self._x
        xb[:] = x
        self._jac(t, xb, self._fill_w(t), self._p_jac, out)

    def jacobian_dense(self, t, x, J):
        """J (n x n) = d xdot / d x."""
        self.jacobian_values(t, x, self._jv)
        _scatter(self._jv, self.rows, self.cols, J)

    def jacobian(self, t, x) -> np.ndarray:
        J = np.zeros((self.n, self.n))
        self.jacobian_dense(t, np.asarray(x, dtype=float), J)
        return J

    def logged(self, t, x) -> dict:
        """The loggers' inputs at (t, x): {logger name: array}."""
        y = np.zeros(sum(self.log_sizes))
        self._log(t, np.asarray(x, dtype=float), self._fill_w(t), self._p_log, y)
        out, at = {}, 0
        for k, n in zip(self.log_names, self.log_sizes):
            out[k] = y[at:at + n].copy()
            at += n
        return out

    def logged_many(self, T, X) -> dict:
        """The loggers' inputs at every (T[k], X[k]): {logger name: (size, len(T)) array}.
        Held inputs take their value on the interval each time starts (as in the run)."""
        T = np.asarray(T, dtype=float)
        W = np.zeros((len(T), len(self._w)))
        if self._held or self._ports:
            for k, t in enumerate(T):
                if self._held:
                    self.hold(t)
                W[k] = self._fill_w(t)
        elif self._splines:
            _fill_splines_many(T, W, self._pack)
        Y = self._log.many(T, X, W, self._p_log, sum(self.log_sizes))
        out, at = {}, 0
        for name, n in zip(self.log_names, self.log_sizes):
            out[name] = Y[:, at:at + n].T.copy()
            at += n
        return out

    def sparsity(self) -> np.ndarray:
        """The structural pattern of the Jacobian (n x n, 0/1), diagonal included."""
        S = np.eye(self.n)
        S[self.rows, self.cols] = 1.0
        return S


class _HeldSamples:
    """A RandomSource's held samples, drawn by the same system in a side simulator."""

    def __init__(self, e, period: float, root):
        self.offset, self.size, self.period = e.offset, e.size, period
        self._sim = Simulator(e.system)
        ctx = self._sim.get_mutable_context()
        seed = getattr(e.system, "_yaw_seed", None)
        if seed is not None:
            e.system.SetRandomContext(ctx, RandomGenerator(int(seed)))
        elif root is not None:
            ctx.SetStateAndParametersFrom(e.system.GetMyContextFromRoot(root))
        self._sim.Initialize()
        self._port, self._values = e.port, []

    def times(self, t0, t1):
        k0 = int(np.floor(t0 / self.period + 1e-9)) + 1
        k1 = int(np.ceil(t1 / self.period - 1e-9)) - 1
        return self.period * np.arange(k0, k1 + 1, dtype=float)

    def value(self, t):
        k = int(np.floor(t / self.period + 1e-9))
        while len(self._values) <= k:
            tk = (len(self._values) + 0.5) * self.period
            self._sim.AdvanceTo(tk)
            self._values.append(np.array(self._port.Eval(self._sim.get_context()), dtype=float))
        return self._values[k]
