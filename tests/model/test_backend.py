"""The CVODE backend (simulation.backend: cvode) reproduces Drake's Simulator: the validation
scenarios' figures and time histories, the closed loop with its turbulence (smooth and held
noise), the same logged signals and failure messages. No timing asserted."""
import dataclasses as dc

import numpy as np
import pytest

from yaw_drake.model.config import load_scenario
from yaw_drake.errors import RunError
from yaw_drake.model.simulate import run
from yaw_drake.studies import validate as va


def _on(sc, backend):
    return dc.replace(sc, simulation=dc.replace(sc.simulation, backend=backend))


def _both(name, overrides=()):
    sc = load_scenario(name, overrides=list(overrides))
    return run(_on(sc, "cvode")), run(_on(sc, "drake"))


def _max_diff(a, b, signal, dt=1e-3):
    ra, rb = a.resample(dt), b.resample(dt)
    n = min(len(ra.t), len(rb.t))
    return float(np.max(np.abs(np.asarray(ra[signal])[:n] - np.asarray(rb[signal])[:n])))


def test_pedal_release_figures_and_history_match_drake():
    """Table 4.11's figures within their resolution (settle time to 1 ms, overshoot to
    0.001 deg) and the rudder within 0.005 deg all along."""
    sc = load_scenario("pedal_release_one_third")
    cv, dr = _both("pedal_release_one_third")
    assert cv.statistics["backend"] == "cvode" and "backend" not in dr.statistics
    fc = va.pedal_release_figures(cv.resample(0.001), sc.pilot.release_time_s)
    fd = va.pedal_release_figures(dr.resample(0.001), sc.pilot.release_time_s)
    assert fc["settle_time_s"] == pytest.approx(fd["settle_time_s"], abs=2e-3)
    assert fc["overshoot_deg"] == pytest.approx(fd["overshoot_deg"], abs=1e-3)
    assert _max_diff(cv, dr, "rudder_deg") < 0.005
    for sig in ("pedal_force_N", "piston_force_N", "pcu_pressures_Pa", "cable_tensions_N"):
        assert set(np.shape(cv[sig])[1:]) == set(np.shape(dr[sig])[1:])


def test_static_sweep_with_friction_figures_match_drake():
    """The static-sweep validation figures (Fig. 4.11 friction) on both backends: within
    0.5 % (the thesis' comparisons are to a few per cent)."""
    cv, dr = _both("static_sweep_friction")
    fc = va.static_sweep_figures(cv.resample(0.01))
    fd = va.static_sweep_figures(dr.resample(0.01))
    for k in ("breakout_force_N", "push_gradient_N_per_m", "pull_gradient_N_per_m",
              "friction_at_pedal_N"):
        assert fc[k] == pytest.approx(fd[k], rel=5e-3), k
    kc, kd = va.kinematic_figures(cv.resample(0.01)), va.kinematic_figures(dr.resample(0.01))
    assert kc["gradient_deg_per_in"] == pytest.approx(kd["gradient_deg_per_in"], rel=2e-3)


@pytest.mark.parametrize("realization", ["smooth", "held_noise"])
def test_closed_loop_matches_drake(realization):
    """kick_and_rest over the kick and release (3 s): the rudder, yaw rate and yaw-damper
    command of CVODE and of Drake's Radau3 at ten times its accuracy agree; with held noise
    CVODE restarts at every sample (a segment each)."""
    ov = ["simulation.duration_s=3.0", f"turbulence.realization={realization}",
          "simulation.integrator.accuracy=1e-4"]
    cv, dr = _both("kick_and_rest", ov)
    assert _max_diff(cv, dr, "rudder_deg") < 0.005
    assert _max_diff(cv, dr, "yaw_rate_radps") < 1e-5
    assert _max_diff(cv, dr, "yd_cmd_m") < 1e-6
    segments = cv.statistics["segments"]
    assert (segments == 1 if realization == "smooth"
            else segments == pytest.approx(3.0 / 0.05, abs=1))


def test_failure_names_time_and_state(monkeypatch):
    """A derivative that turns NaN makes CVODE give up: RunError with time and joints named."""
    from yaw_drake.engine import ode as ode_mod
    real = ode_mod.CompiledOde.rhs_callback

    def poisoned(self):
        f = real(self)

        def rhs(t, x, out):
            f(t, x, out)
            if t > 0.2:
                out[:] = np.nan
        return rhs
    monkeypatch.setattr(ode_mod.CompiledOde, "rhs_callback", poisoned)
    sc = load_scenario("pedal_release_one_third",
                       overrides=["simulation.cvode.driver=scikit-sundae"])   # its callbacks
    with pytest.raises(RunError, match=r"integrator gave up at t = 0\.2.*CVODE.*rudder_hinge="):
        run(_on(sc, "cvode"))


def test_readable_form_runs_on_drake_or_flattened_alike():
    """A diagram of Python Blocks and the MultibodyPlant (fused: false) is flattened too (the
    Blocks' own math, the plant by Drake's symbolic conversion): the same rudder."""
    ov = ["simulation.duration_s=1.0"]
    sc = load_scenario("pedal_release_one_third", overrides=ov)
    readable = run(_on(sc, "cvode"), fused=False)
    fused = run(_on(sc, "cvode"))
    assert _max_diff(readable, fused, "rudder_deg") < 1e-3
