"""Advancing a Simulator with the implicit integrators' Jacobian kept fresh.

Drake's implicit integrators (Radau3, implicit Euler) reuse one finite-difference Jacobian
across steps and recompute it only when a Newton iteration fails outright
(``ImplicitIntegrator::MaybeFreshenMatrices``, trials 1-3). A Jacobian that has gone stale
without making Newton fail (the input link came off its rod-end contact, a friction location
went from stick to slip) still lets Newton "converge" at small steps, slowly and only
approximately; the error estimate (Radau3 minus implicit trapezoid, both from those Newton
solutions) is then polluted and the step-size control settles at 1e-5 s steps for whole tenths
of a second while the motion is smooth. Measured on ``kick_and_rest`` (60 s, Radau3 1e-3):
28.6k steps, two such "storms" of 12.4k and 7.3k steps in one second each; a fresh Radau3
started from the state inside a storm steps 1.25 ms at once (15 steps per 10 ms against 400).

pydrake 1.51 binds none of the implicit integrators' settings (Jacobian reuse, scheme), so
``Stepper`` does what ``set_reuse(false)`` would do, only where it pays: a Simulator monitor
(called after every step) counts the steps, and when ``max_steps`` steps have covered less
than ``period_s`` of simulated time it stops ``AdvanceTo`` there; the Stepper resets the
integrator (dropping its Jacobian and iteration matrices), re-applies the accuracy, maximum
step and error-control settings, asks for the last largest step (capped at the maximum) as
the next one and carries on. Error control stays in charge of every step; no step end is
added. Statistics are summed over the resets.

An earlier form checked fixed windows of ``period_s`` (AdvanceTo each window end): a storm
was then caught only at its window's end, after up to a thousand steps of drift from the
loosely converged Newton solutions (kick_and_rest, Radau3 1e-4: 0.012 deg off an RK3 1e-6
run at t = 2.12 s, where the monitor's form is within 0.0003 deg).
"""
import dataclasses as dc
import logging

from pydrake.systems.framework import EventStatus

from ..errors import require, require_positive

log = logging.getLogger(__name__)


@dc.dataclass
class JacobianRefresh:
    """When ``Stepper`` refreshes an implicit integrator's Jacobian (see the module doc)."""
    enabled: bool = True
    period_s: float = 0.05   # s: ``max_steps`` steps in less simulated time than this ...
    max_steps: int = 10      # ... refresh (a mean step under 5 ms, while a fresh Radau3 takes
                             # ~1 ms or more in the kick_and_rest rest)

    def check(self, path):
        require_positive(self, path, "period_s")
        require(self.max_steps >= 1, f"{path}.max_steps", f"must be >= 1, got {self.max_steps}")


IMPLICIT_SCHEMES = ("radau1", "radau3", "implicit_euler", "velocity_implicit_euler")


class Stepper:
    """Advances ``simulator`` (configured by ``cfg``, a SimulatorConfig) with ``refresh``.

    Installs a monitor on the simulator (replacing any other)."""

    def __init__(self, simulator, cfg, refresh: JacobianRefresh = None):
        self.sim, self.cfg = simulator, cfg
        self.refresh = refresh if refresh is not None else JacobianRefresh()
        self.active = (self.refresh.enabled and cfg.use_error_control
                       and cfg.integration_scheme in IMPLICIT_SCHEMES)
        self.steps = self.evals = self.refreshes = 0
        self.summary = {}
        self._counted = (0, 0)
        self._n, self._t_count = 0, None
        self._progress = None                   # (t_end, next report time, report interval)
        if self.active:
            simulator.set_monitor(self._monitor)
        else:
            simulator.clear_monitor()

    def _monitor(self, context):
        t = context.get_time()
        if self._progress is not None and t >= self._progress[1]:
            t_end, nxt, every = self._progress
            log.info("  simulated %6.1f / %.1f s", t, t_end)
            self._progress = (t_end, nxt + every, every)
        if self._t_count is None:
            self._t_count = t
        self._n += 1
        if self._n < self.refresh.max_steps:
            return EventStatus.DidNothing()
        crowded = t - self._t_count < self.refresh.period_s
        self._n, self._t_count = 0, t
        if not crowded:
            return EventStatus.DidNothing()
        return EventStatus.ReachedTermination(None, "Jacobian refresh (yaw_drake.engine.stepping)")

    def _harvest(self):
        ig = self.sim.get_integrator()
        s, e = ig.get_num_steps_taken(), ig.get_num_derivative_evaluations()
        self.steps += s - self._counted[0]
        self.evals += e - self._counted[1]
        self._counted = (s, e)

    def _reset(self):
        ig = self.sim.get_mutable_integrator()
        for k, v in ig.GetStatisticsSummary():
            if "num_" in k:
                self.summary[k] = self.summary.get(k, 0) + v
        h = ig.get_largest_step_size_taken()
        ig.Reset()
        ig.set_maximum_step_size(self.cfg.max_step_size)
        ig.set_target_accuracy(self.cfg.accuracy)
        ig.set_fixed_step_mode(False)
        if h == h and h > 0:          # not NaN
            ig.request_initial_step_size_target(min(h, self.cfg.max_step_size))
        ig.Initialize()
        self._counted = (0, 0)
        self.refreshes += 1

    def advance_to(self, t_end: float, progress: bool = False):
        t = self.sim.get_context().get_time()
        if not self.active:
            self._advance_plain(t, t_end, progress)
            return
        if progress:
            every = max((t_end - t) / 20.0, 0.5)
            self._progress = (t_end, t + every, every)
        while True:
            self.sim.AdvanceTo(t_end)          # returns early only when the monitor stops it
            self._harvest()
            if self.sim.get_context().get_time() >= t_end:
                break
            self._reset()
        self._progress = None

    def _advance_plain(self, t, t_end, progress):
        if progress:
            chunk = max((t_end - t) / 20.0, 0.5)
            while t < t_end:
                t = min(t + chunk, t_end)
                self.sim.AdvanceTo(t)
                log.info("  simulated %6.1f / %.1f s", t, t_end)
        else:
            self.sim.AdvanceTo(t_end)
        self._harvest()

    def statistics(self) -> dict:
        """The integrator's statistics summed over the refreshes, plus ``refreshes``."""
        out = dict(self.summary)
        for k, v in self.sim.get_integrator().GetStatisticsSummary():
            if "num_" in k:
                out[k] = out.get(k, 0) + v
        out["jacobian_refreshes"] = self.refreshes
        return out
