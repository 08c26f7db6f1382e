"""SUNDIALS CVODE (variable-order BDF, error-controlled) on a compiled ODE, exact Jacobian.

``CvodeIntegrator(ode, rtol, atol, max_step)`` integrates a ``yaw_drake.engine.ode.CompiledOde``
with CVODE through ``scikit-sundae`` (``sksundae.cvode.CVODE``): Newton iterations with the
compiled exact Jacobian (``jacobian="exact"``, dense LU: 32 states are too few for a sparse
factorization to pay) or CVODE's own difference quotients (``"finite_difference"``).
CVODE reuses a Jacobian across steps and refreshes it itself when Newton converges slowly or
the step size changes much (``CVodeSetJacEvalFrequency``' default, every 51 steps at most),
so the storms of loosely converged steps that Drake's Radau3 needs ``engine.stepping`` for do
not arise.

Error control: CVODE's weighted RMS norm with weights ``1 / (rtol |x_i| + atol_i)``. Drake's
integrators weigh every state as an absolute number against the accuracy (weights 1, the
model's state scaling is the weight); the simulation backend maps ``accuracy`` to
``rtol = atol = accuracy * tolerance_factor`` in the same scaled units.

Events: the exogenous inputs that jump (held-noise samples, ``CompiledOde.event_times``) split
the run into segments; each segment restarts CVODE (``CVodeReInit``: a jump in the input is a
discontinuity a multistep method must not step across) with the held inputs of that segment.
Both drivers share that segment loop and the output grid (``engine.segments``).
There are no other events: the pilot's release is a smooth STEP in the traced math.
"""

import dataclasses as dc
import logging
import os
import sys
from contextlib import contextmanager

import numpy as np

from ..errors import require, require_positive
from .cvode_native import NativeCvode, supported
from .segments import Progress, integrate_segments
from .sundials import CvodeRun, IntegrationFailed, SundialsUnavailable   # both drivers' results

log = logging.getLogger(__name__)

JACOBIANS = ("exact", "finite_difference")
DRIVERS = ("native", "scikit-sundae")
BACKENDS = ("cvode", "drake")


@dc.dataclass
class CvodeConfig:
    """CVODE's settings for ``simulation.backend: cvode`` (the rest comes from
    ``simulation.integrator``: the accuracy, the maximum step)."""
    tolerance_factor: float = 0.003  # rtol = atol = accuracy * this, in the model's scaled state
                                     # units (Drake's error weights). Measured on kick_and_rest
                                     # (60 s, accuracy 1e-3), rudder vs CVODE at 1e-8: factor
                                     # 0.1: 0.0065 deg, 0.01: 0.0009, 0.005: 0.0013, 0.003:
                                     # 0.0006 (the largest differences come from one summing-rod
                                     # contact onset at t = 2.1 s). Radau3's error estimate is
                                     # that of its embedded lower-order pair (pessimistic), BDF's
                                     # that of the method itself: hence the factor
    rtol: float = 0.0                # > 0: this relative tolerance instead
    atol: float = 0.0                # > 0: this absolute tolerance instead (scaled state units)
    max_step_s: float = 0.05         # s; 0: unbounded. Not the Drake integrator's max step
                                     # (10 ms on kick_and_rest, set against Radau3's rejected
                                     # steps): with it CVODE took 5 % more steps there and was
                                     # no more accurate; 50 ms keeps a short pilot input from
                                     # being stepped over after a long rest
    min_step_s: float = 1e-12        # s: a step that must be shorter fails the run (CVODE's
                                     # step-by-step output has no step budget; the shortest step
                                     # kick_and_rest takes at rtol 1e-8 is 4e-8 s)
    jacobian: str = "exact"          # exact (compiled) | finite_difference (CVODE's quotients)
    max_order: int = 5               # BDF order cap, 1-5 (3 measured: no better)
    driver: str = "native"           # native: CVODE calls the compiled model itself
                                     # (engine.cvode_native, no Python per evaluation);
                                     # scikit-sundae: its Cython loop with Python callbacks.
                                     # The same CVODE library and options: the same steps

    def check(self, path):
        require_positive(self, path, "tolerance_factor")
        require_positive(self, path, "rtol", "atol", "max_step_s", "min_step_s", allow_zero=True)
        require(self.jacobian in JACOBIANS, f"{path}.jacobian",
                f"must be one of {', '.join(JACOBIANS)}, got {self.jacobian!r}")
        require(1 <= self.max_order <= 5, f"{path}.max_order",
                f"must be 1-5, got {self.max_order}")
        require(self.driver in DRIVERS, f"{path}.driver",
                f"must be one of {', '.join(DRIVERS)}, got {self.driver!r}")

    def tolerances(self, accuracy: float) -> tuple:
        """(rtol, atol) for the integrator accuracy."""
        return (self.rtol or accuracy * self.tolerance_factor,
                self.atol or accuracy * self.tolerance_factor)


@contextmanager
def _c_stdout_to_stderr():
    """SUNDIALS prints its failures on the C stdout, which carries the --json object: send
    file descriptor 1 to 2 while CVODE runs."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):
        yield
        return
    try:
        os.dup2(2, 1)
        yield
    finally:
        _flush_c_stdio()
        os.dup2(saved, 1)
        os.close(saved)


def _flush_c_stdio():
    import ctypes
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def make_integrator(ode, config: CvodeConfig, accuracy: float):
    """CVODE on ``ode`` with ``config`` (``CvodeConfig``) at the integrator accuracy: the native
    driver (``engine.cvode_native``) when chosen and able to take the model, else
    scikit-sundae's; also scikit-sundae's, with a warning, where the native driver cannot load
    or check the SUNDIALS libraries (``SundialsUnavailable``). Both have
    ``integrate(t0, t1, x0, progress, output_period)``."""
    rtol, atol = config.tolerances(accuracy)
    args = (ode, rtol, atol, config.max_step_s, config.jacobian, config.max_order,
            config.min_step_s)
    if config.driver == "native" and not supported(ode):
        try:
            return NativeCvode(*args)
        except SundialsUnavailable as e:
            log.warning("native CVODE driver unavailable (%s); using scikit-sundae's driver", e)
    return CvodeIntegrator(*args)


class CvodeIntegrator:
    """See the module doc. ``max_step`` 0: unbounded; ``max_order`` BDF order cap (1-5);
    ``min_step``: the run fails rather than take shorter steps."""

    def __init__(self, ode, rtol: float, atol, max_step: float = 0.0, jacobian: str = "exact",
                 max_order: int = 5, min_step: float = 1e-12):
        import sksundae  # noqa: F401 - a missing binding fails here, not mid-run
        if jacobian not in JACOBIANS:
            raise ValueError(f"jacobian must be one of {JACOBIANS}, got {jacobian!r}")
        self.ode = ode
        opts = dict(method="BDF", rtol=float(rtol), atol=atol, max_step=float(max_step or 0.0),
                    min_step=float(min_step),
                    linsolver="dense", max_order=int(max_order), max_num_steps=100000)
        if jacobian == "exact":
            opts["jacfn"] = self._jacobian
        self._progress = None
        self._opts, self._solvers = opts, {}

    def _solver(self, progress: bool):
        """The CVODE object: with progress reports its right-hand side checks the time at
        every call; without, it is the compiled ODE's bare callback."""
        if progress not in self._solvers:
            import sksundae as sun
            rhs = self._rhs if progress else self.ode.rhs_callback()
            self._solvers[progress] = sun.cvode.CVODE(rhs, **self._opts)
        return self._solvers[progress]

    def _rhs(self, t, y, yp):
        if self._progress is not None:
            self._progress.at(t)
        self.ode.rhs(t, y, yp)

    def _jacobian(self, t, y, yp, JJ):
        self.ode.jacobian_dense(t, y, JJ)

    def integrate(self, t0: float, t1: float, x0, progress: bool = False,
                  output_period: float = 0.0) -> CvodeRun:
        """Integrate from (t0, x0) to t1: states at every step end (``output_period`` 0) or
        on the grid t0 + k * output_period (``engine.segments``). Raises ``IntegrationFailed``."""
        ode = self.ode
        evals0, jac0 = ode.evaluations, ode.jacobian_evaluations
        solver = self._solver(progress)
        self._progress = Progress(t0, t1) if progress else None

        def solve(ta, tb, x, outs, samples):
            tspan = np.array([ta, tb]) if outs is None else np.concatenate([[ta], outs])
            with _c_stdout_to_stderr():
                res = solver.solve(tspan, x)
            if not res.success:
                raise IntegrationFailed(res.t[-1], res.y[-1], res.message)
            t_seg, x_seg = np.asarray(res.t), np.asarray(res.y)
            if outs is not None and len(outs) == 1:   # tspan [ta, tb]: CVODE's every step
                t_seg, x_seg = t_seg[-2:], x_seg[-2:]  # end, of which the grid wants tb only
            samples.extend(t_seg[1:], x_seg[1:])
        try:
            t, X, steps, segments = integrate_segments(ode, t0, t1, x0, output_period, solve)
        finally:
            self._progress = None
        return CvodeRun(t, X, steps, ode.evaluations - evals0,
                        ode.jacobian_evaluations - jac0, segments)
