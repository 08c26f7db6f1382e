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
``advance`` does what ``set_reuse(false)`` would do, only where it pays: it advances in windows
of ``period_s`` and, when a window took more than ``max_steps`` steps, resets the integrator
(dropping its Jacobian and iteration matrices), re-applies the accuracy, maximum step and
error-control settings, asks for the last window's largest step as the next one and carries
on. Error control stays in charge of every step. Statistics are summed over the resets.
"""
import dataclasses as dc
import math
import sys

from .errors import require, require_positive


@dc.dataclass
class JacobianRefresh:
    """When ``advance`` refreshes an implicit integrator's Jacobian (see the module doc)."""
    enabled: bool = True
    period_s: float = 0.05   # s; the window (the kick_and_rest gust sample period: its samples
                             # stop the integrator anyway, so windows add no step ends there)
    max_steps: int = 10      # steps per window above which the Jacobian is refreshed (10 in 50 ms:
                             # a mean step under 5 ms, while a fresh Radau3 takes ~1 ms or more)

    def check(self, path):
        require_positive(self, path, "period_s")
        require(self.max_steps >= 0, f"{path}.max_steps", f"must be >= 0, got {self.max_steps}")


IMPLICIT_SCHEMES = ("radau1", "radau3", "implicit_euler", "velocity_implicit_euler")


class Stepper:
    """Advances ``simulator`` (configured by ``cfg``, a SimulatorConfig) with ``refresh``."""

    def __init__(self, simulator, cfg, refresh: JacobianRefresh = None):
        self.sim, self.cfg = simulator, cfg
        self.refresh = refresh if refresh is not None else JacobianRefresh()
        self.active = (self.refresh.enabled and cfg.use_error_control
                       and cfg.integration_scheme in IMPLICIT_SCHEMES)
        self.steps = self.evals = self.refreshes = 0
        self.summary = {}
        self._counted = (0, 0)

    def _harvest(self):
        ig = self.sim.get_integrator()
        s, e = ig.get_num_steps_taken(), ig.get_num_derivative_evaluations()
        ds, de = s - self._counted[0], e - self._counted[1]
        self.steps += ds
        self.evals += de
        self._counted = (s, e)
        return ds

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
        period = self.refresh.period_s
        next_report = t
        report_every = max((t_end - t) / 20.0, 0.5)
        k = math.floor(t / period + 1e-9)
        while t < t_end - 1e-12:
            # window ends at k * period exactly, the times Drake computes for periodic events of
            # that period (a sum t + period drifts by 1e-16 s from them: a step of that size)
            k += 1
            t = min(k * period, t_end)
            self.sim.AdvanceTo(t)
            if self._harvest() > self.refresh.max_steps and t < t_end:
                self._reset()
            if progress and t >= next_report + report_every - 1e-9:
                next_report = t
                print(f"  simulated {t:6.1f} / {t_end:.1f} s", file=sys.stderr, flush=True)
        self._harvest()

    def _advance_plain(self, t, t_end, progress):
        if progress:
            chunk = max((t_end - t) / 20.0, 0.5)
            while t < t_end:
                t = min(t + chunk, t_end)
                self.sim.AdvanceTo(t)
                print(f"  simulated {t:6.1f} / {t_end:.1f} s", file=sys.stderr, flush=True)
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
