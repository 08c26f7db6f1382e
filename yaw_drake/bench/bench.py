"""Performance figures: one case on the project's backend, beside Drake's defaults, two
references and the integrators a Python user would try instead, in one process.

``bench(case, json=...)`` runs, on the same systems and the same window:

* ``run``: the case as the product runs it (``simulation.backend``, default CVODE with the
  compiled exact Jacobian, ``yaw_drake.engine.cvode``);
* ``default``: Drake's Simulator with its default settings (``SimulatorConfig()``, RK3 1e-4):
  ``speedup_vs_default``;
* ``reference``: the case at ten times tighter accuracy on its own backend
  (``rudder_error_vs_reference_deg``, docs/interfaces.md);
* ``tight_reference``: CVODE at rtol = atol = 1e-8, the bar every run and peer is measured
  against (``*_vs_tight_reference_deg``; on kick_and_rest 0.00006 deg from Drake's Radau3 at
  1e-5, an independent method);
* ``peers`` (``peers=True``): scipy's LSODA on the diagram's own derivatives, and Drake's
  Radau3 with the Jacobian refresh (the previous default), each at the loosest tolerance of
  its ladder whose rudder is as close to the tight reference as the run's
  (``yaw_drake.bench.peers``): ``speedup_vs_lsoda``, ``speedup_vs_drake_radau3``; and
  LSODA at that tolerance on the compiled ODE CVODE integrates, which shows how much of the
  gain is the integrator and how much the cheaper evaluation.

Wall times depend on the machine's load (``load_average`` is reported with the figures);
steps and evaluations do not. Cases: ``linkage_kick`` (the linkage alone with its effects
on, the ``pedal_kick`` force kick then rest to 60 s) and ``kick_and_rest`` (the closed loop);
any other name is loaded as a scenario, and a name ending in ``_simplified`` is that case on
the simplified plant (thesis App. E, ``plant: !TwoMassLinkage`` with the scenario's
clearances, ``model.build_simplified.LIKE_FOR_LIKE``).

On a full-linkage case the output also has a ``simplified`` section: the same case run once on
the simplified plant with the same integrator, its real-time factor, evaluations and its
rudder difference from the full model's run and reference (the screening error).

Figures and how they were reached: docs/performance.md.
"""
from __future__ import annotations

import dataclasses as dc
import json as _json
import logging

import numpy as np
from pydrake.systems.analysis import SimulatorConfig

from ..model.build_simplified import LIKE_FOR_LIKE
from ..model.config import (Scenario, load_scenario, scenario_names, apply_override,
                            scenario_from_mapping, scenario_mapping)
from ..model.simulate import run
from ..plots.bench import plot_bench
from ..systems.two_mass import FullLinkage
from ..jsonable import jsonable
from ..errors import InputError
from ..runtime import outputs
from .peers import ladder, lsoda_figures

log = logging.getLogger(__name__)

# The integrator the bench case runs with (see docs/performance.md): Radau3 with error
# control. The friction bristles and the light input link make eigenvalues down to -1.1e4 1/s
# (real), which hold explicit RK3 to 2.4e-4 s steps at rest (its stability limit); an
# L-stable implicit scheme steps over them at the accuracy the motion needs.
FAST_INTEGRATOR = SimulatorConfig(integration_scheme="radau3", accuracy=1e-3, max_step_size=0.1,
                                  use_error_control=True)
FULL_EFFECTS_CLEARANCE_M = 6.6e-5   # diametric, each of front/summing/input (sec. 4.3.3.1 max)


def linkage_kick_scenario(duration_s: float = 60.0, integrator: SimulatorConfig = None,
                          overrides=()) -> Scenario:
    """The linkage with its effects on (no aircraft): ``pedal_kick`` (60 N for 1 s, feet off)
    to ``duration_s``, hydraulic PCU, rod-end clearances at front/summing/input, the friction of
    ``static_sweep_friction`` at every location; then the ``--set`` strings ``overrides``."""
    c = FULL_EFFECTS_CLEARANCE_M
    ov = ["actuator=!HydraulicPcu {}"] + [
        f"rods.{loc}=!RodEndClearance {{clearance_m: {c}}}"
        for loc in ("front", "summing", "input")]
    ov.append(f"simulation.duration_s={float(duration_s)}")
    data, where = scenario_mapping("pedal_kick", overrides=ov)
    data["friction"] = scenario_mapping("static_sweep_friction")[0]["friction"]
    for o in overrides:
        data = apply_override(data, o, where)
    sc = dc.replace(scenario_from_mapping(data, where),
                    description="linkage with its effects on: pedal kick then rest")
    if any(o.startswith("simulation.integrator") for o in overrides):
        return sc
    return with_integrator(sc, integrator or FAST_INTEGRATOR)


def with_integrator(sc: Scenario, integrator: SimulatorConfig) -> Scenario:
    cfg = SimulatorConfig(integration_scheme=integrator.integration_scheme,
                          accuracy=integrator.accuracy, max_step_size=integrator.max_step_size,
                          use_error_control=integrator.use_error_control)
    return dc.replace(sc, simulation=dc.replace(sc.simulation, integrator=cfg))


SIMPLIFIED_SUFFIX = "_simplified"


def simplified_scenario(sc: Scenario) -> Scenario:
    """``sc`` on the simplified plant (its own clearances as the dead bands)."""
    return dc.replace(sc, plant=load_scenario("default", overrides=[LIKE_FOR_LIKE]).plant)


def case_scenario(case: str, duration_s: float = None, overrides=()) -> Scenario:
    """The Scenario of a bench case name (``linkage_kick``, ``kick_and_rest`` or any scenario,
    each also with ``_simplified``), with the ``--set`` strings ``overrides``."""
    if case.endswith(SIMPLIFIED_SUFFIX) and len(case) > len(SIMPLIFIED_SUFFIX):
        return simplified_scenario(case_scenario(case[:-len(SIMPLIFIED_SUFFIX)], duration_s,
                                                 overrides))
    if case == "linkage_kick":
        return linkage_kick_scenario(60.0 if duration_s is None else duration_s,
                                     overrides=overrides)
    if case not in scenario_names():
        raise InputError("bench", f"no case '{case}' (known: linkage_kick, or a scenario name: "
                                  f"{', '.join(scenario_names())}; each also with "
                                  f"'{SIMPLIFIED_SUFFIX}')")
    sc = load_scenario(case, overrides=overrides)
    if duration_s is not None:
        sc = dc.replace(sc, simulation=dc.replace(sc.simulation, duration_s=float(duration_s)))
    return sc


def with_backend(sc: Scenario, backend: str, **cvode) -> Scenario:
    """``sc`` on ``backend`` (``cvode`` settings overridden by ``cvode``)."""
    sim = dc.replace(sc.simulation, backend=backend,
                     cvode=dc.replace(sc.simulation.cvode, **cvode))
    return dc.replace(sc, simulation=sim)


def run_figures(sc: Scenario, integrator: SimulatorConfig = None, runner=None) -> dict:
    """Run ``sc`` (with ``integrator`` if given); figures plus the rudder trace (key ``_trace``)."""
    if integrator is not None:
        sc = with_integrator(sc, integrator)
    res = (runner or run)(sc)
    ig = sc.simulation.integrator
    backend = res.statistics.get("backend", "drake")
    sim_s = float(res.t[-1] - res.t[0])
    evals = int(res.derivative_evals)
    desc = {"backend": backend, "scheme": ig.integration_scheme, "accuracy": ig.accuracy,
            "max_step_size_s": ig.max_step_size, "error_control": ig.use_error_control}
    if backend == "cvode":
        desc.update(scheme="cvode bdf", rtol=res.statistics["rtol"], atol=res.statistics["atol"],
                    jacobian=res.statistics["jacobian"])
    return {
        "integrator": desc,
        "simulated_s": sim_s, "wall_s": res.wall_s, "build_s": res.build_s,
        "realtime_factor": sim_s / res.wall_s if res.wall_s > 0 else float("inf"),
        "cpu_s": float(res.statistics.get("cpu_s", float("nan"))),
        "realtime_factor_cpu": sim_s / res.statistics["cpu_s"]
        if res.statistics.get("cpu_s", 0) > 0 else float("nan"),
        "steps": int(res.steps), "derivative_evals": evals,
        "jacobian_evaluations": int(res.statistics.get("jacobian_evaluations", 0)),
        "jacobian_refreshes": int(res.statistics.get("jacobian_refreshes", 0)),
        "newton_failures": int(res.statistics.get("integrator_num_substep_failures", 0)),
        "us_per_eval": res.wall_s / evals * 1e6 if evals else float("nan"),
        "rudder_deg_max": float(np.max(np.abs(res["rudder_deg"]))),
        "_trace": (np.asarray(res.t), np.asarray(res["rudder_deg"])),
    }


def rudder_difference_deg(run: dict, ref: dict):
    """(t, |rudder(run) - rudder(ref)|) in deg at the run's step times inside the reference's
    window (ref interpolated)."""
    t, r = run["_trace"]
    tr, rr = ref["_trace"]
    inside = t <= tr[-1]
    return t[inside], np.abs(r[inside] - np.interp(t[inside], tr, rr))


def rudder_error_deg(run: dict, ref: dict) -> float:
    """Max |rudder(run) - rudder(ref)| (deg) at the run's step times (ref interpolated)."""
    return float(np.max(rudder_difference_deg(run, ref)[1]))


def tighter(cfg: SimulatorConfig, factor: float = 10.0) -> SimulatorConfig:
    return SimulatorConfig(integration_scheme=cfg.integration_scheme,
                           accuracy=cfg.accuracy / factor,
                           max_step_size=cfg.max_step_size, use_error_control=True)


TIGHT_TOLERANCE = 1e-8     # CVODE rtol = atol of the tight reference (kick_and_rest 60 s: 63k
                           # steps; 0.00006 deg from Drake's Radau3 at 1e-5)
ACCURACY_TARGET_DEG = 0.001   # a peer must be this close to the tight reference, and no
                              # farther than the project's run
LSODA_RTOLS = (3e-3, 1e-3, 3e-4, 1e-4)    # the peer's ladder, atol = rtol / 1000 (issue 15)
RADAU3_ACCURACIES = (1e-3, 3e-4, 1e-4)    # Drake's Radau3 (with the Jacobian refresh)


def _summary(figs: dict) -> dict:
    return {k: v for k, v in figs.items() if not k.startswith("_")}


def bench(case: str = "kick_and_rest", json: bool = False, duration_s: float = None,
          scenario: Scenario = None, integrator: SimulatorConfig = None, runner=None,
          out_dir=None, simplified: bool = True, peers: bool = True, overrides=()) -> dict:
    """Bench figures of ``case`` (or of ``scenario``); see the module doc. ``json``: also print
    one JSON object on stdout. ``runner(sc) -> simulate.Result`` replaces ``simulate.run``
    (e.g. for a closed loop built elsewhere). ``out_dir``: also write ``bench_<case>.json``
    and ``bench_<case>.png`` (rudder traces, differences from the reference, step sizes).
    ``simplified``: on a full-linkage case, add the ``simplified`` section. ``peers``: also
    scipy's LSODA and Drake's Radau3, each at the loosest tolerance of its ladder that is as
    accurate as the run against the tight reference. Each run is announced in the log (INFO)."""
    import os
    sc = scenario if scenario is not None else case_scenario(case, duration_s, overrides)
    if scenario is not None and duration_s is not None:
        sc = dc.replace(sc, simulation=dc.replace(sc.simulation, duration_s=float(duration_s)))
    if integrator is not None:
        sc = with_integrator(sc, integrator)
    cfg = sc.simulation.integrator
    load0 = os.getloadavg()

    runs = {}
    plan = (("run", sc, None), ("default", with_backend(sc, "drake"), SimulatorConfig()),
            ("reference", sc, tighter(cfg)),
            ("tight_reference", with_backend(sc, "cvode", rtol=TIGHT_TOLERANCE,
                                             atol=TIGHT_TOLERANCE), None))
    for name, s, ig in plan:
        c = ig or s.simulation.integrator
        if s.simulation.backend == "cvode":
            rtol, _ = s.simulation.cvode.tolerances(c.accuracy)
            log.info("bench %s: %s (CVODE, rtol %g)", case, name, rtol)
        else:
            log.info("bench %s: %s (Drake's %s, accuracy %g)", case, name,
                     c.integration_scheme, c.accuracy)
        runs[name] = run_figures(s, ig, runner)
    main, ref, dflt, tight = (runs[k] for k in ("run", "reference", "default", "tight_reference"))
    err_tight = rudder_error_deg(main, tight)
    out = {
        "case": case, "overrides": list(overrides), "simulated_s": main["simulated_s"],
        "backend": sc.simulation.backend,
        "realtime_factor_closed_loop": main["realtime_factor"],
        "derivative_evals": main["derivative_evals"], "steps": main["steps"],
        "jacobian_evaluations": main["jacobian_evaluations"],
        "us_per_eval": main["us_per_eval"], "wall_s": main["wall_s"], "build_s": main["build_s"],
        "jacobian_refreshes": main["jacobian_refreshes"],
        "newton_failures": main["newton_failures"],
        "rudder_error_vs_reference_deg": rudder_error_deg(main, ref),
        "rudder_error_vs_tight_reference_deg": err_tight,
        "speedup_vs_default": dflt["wall_s"] / main["wall_s"] if main["wall_s"] > 0 else None,
        "cpu_s": main["cpu_s"], "realtime_factor_cpu": main["realtime_factor_cpu"],
        "speedup_vs_default_cpu": dflt["cpu_s"] / main["cpu_s"] if main["cpu_s"] > 0 else None,
        "default_rudder_error_vs_reference_deg": rudder_error_deg(dflt, ref),
        "default_rudder_error_vs_tight_reference_deg": rudder_error_deg(dflt, tight),
        # cross-check on an explicit scheme, whose embedded error estimate has no Newton solve
        "rudder_error_vs_default_deg": rudder_error_deg(main, dflt),
        "integrator": main["integrator"],
        "reference_runs": {k: _summary(runs[k]) for k in ("default", "reference",
                                                         "tight_reference")},
    }
    if simplified and isinstance(sc.plant, FullLinkage):
        log.info("bench %s: simplified plant (%s, accuracy %g)", case, cfg.integration_scheme,
                 cfg.accuracy)
        runs["simplified"] = run_figures(simplified_scenario(sc), None, runner)
        out["simplified"] = simplified_section(runs)
    if peers:
        target = max(err_tight, 1e-12)
        out["peers"] = {}
        free = sc.turbulence.__class__.__name__ == "NoTurbulence" or \
            getattr(sc.turbulence, "realization", "smooth") != "held_noise"
        if free:
            lsoda, rungs = ladder(lambda r: lsoda_figures(sc, r, r * 1e-3), LSODA_RTOLS,
                                  lambda f: rudder_error_deg(f, tight), target, "lsoda")
            lsoda["ladder"] = rungs
            runs["lsoda"] = lsoda
            out["peers"]["lsoda"] = _summary(lsoda)
            out["speedup_vs_lsoda"] = lsoda["wall_s"] / main["wall_s"]
            out["speedup_vs_lsoda_cpu"] = lsoda["cpu_s"] / main["cpu_s"]
            log.info("bench %s: lsoda_compiled (LSODA rtol %g on the compiled ODE)", case,
                     lsoda["rtol"])
            lc = lsoda_figures(sc, lsoda["rtol"], lsoda["atol"], on="compiled")
            lc["rudder_error_vs_tight_reference_deg"] = rudder_error_deg(lc, tight)
            lc["rudder_error_vs_reference_deg"] = lc["rudder_error_vs_tight_reference_deg"]
            out["peers"]["lsoda_compiled"] = _summary(lc)
        else:
            out["peers_note"] = "LSODA skipped: the case has discrete events (held noise)"
        drake = with_backend(sc, "drake")
        r3, rungs = ladder(lambda a: run_figures(drake, SimulatorConfig(
            integration_scheme="radau3", accuracy=a, max_step_size=cfg.max_step_size,
            use_error_control=True), runner), RADAU3_ACCURACIES,
            lambda f: rudder_error_deg(f, tight), target, "drake_radau3")
        r3["ladder"] = rungs
        runs["drake_radau3"] = r3
        out["peers"]["drake_radau3"] = _summary(r3)
        out["speedup_vs_drake_radau3"] = r3["wall_s"] / main["wall_s"]
        out["speedup_vs_drake_radau3_cpu"] = r3["cpu_s"] / main["cpu_s"]
    out["load_average"] = {"start": list(load0), "end": list(os.getloadavg()),
                           "cores": os.cpu_count(),
                           "pinned_to": sorted(os.sched_getaffinity(0))}
    if case != "kick_and_rest":
        # the key is the closed-loop name of the spec; for another case it is this case's figure
        out["realtime_factor_note"] = f"figure of case '{case}', not of the closed loop"
    if out_dir is not None:
        from pathlib import Path
        d = Path(out_dir)
        stem = f"bench_{case}"
        outputs.write_text(d, f"{stem}.json", _json.dumps(_jsonable(out), indent=1))
        shown = [k for k in ("run", "default", "lsoda", "drake_radau3") if k in runs]
        diffs = {k: rudder_difference_deg(runs[k], tight) for k in shown}
        out["plot"] = str(plot_bench({k: runs[k] for k in shown + ["tight_reference"]}, diffs,
                                     d / f"{stem}.png",
                                     f"yaw-drake bench: {case}, {main['simulated_s']:g} s"))
    if json:
        print(_json.dumps(_jsonable(out)))
    return out


_jsonable = jsonable


def simplified_section(runs: dict) -> dict:
    """The simplified plant's figures beside the full model's run (``runs``: run, reference,
    simplified): real-time factors, evaluations, the rudder difference (the screening error)."""
    simp, main, ref = runs["simplified"], runs["run"], runs["reference"]
    d = rudder_difference_deg(simp, main)[1]
    return {
        "realtime_factor": simp["realtime_factor"],
        "realtime_factor_full_model": main["realtime_factor"],
        "speedup_vs_full_model": main["wall_s"] / simp["wall_s"] if simp["wall_s"] > 0 else None,
        "cpu_s": simp["cpu_s"], "cpu_s_full_model": main["cpu_s"],
        "realtime_factor_cpu": simp["realtime_factor_cpu"],
        "realtime_factor_cpu_full_model": main["realtime_factor_cpu"],
        "speedup_vs_full_model_cpu": main["cpu_s"] / simp["cpu_s"] if simp["cpu_s"] > 0 else None,
        "derivative_evals": simp["derivative_evals"], "steps": simp["steps"],
        "derivative_evals_full_model": main["derivative_evals"], "steps_full_model": main["steps"],
        "jacobian_evaluations": simp["jacobian_evaluations"],
        "jacobian_evaluations_full_model": main["jacobian_evaluations"],
        "us_per_eval": simp["us_per_eval"], "us_per_eval_full_model": main["us_per_eval"],
        "rudder_difference_vs_full_model_deg": float(d.max()),
        "rudder_rms_difference_vs_full_model_deg": float(np.sqrt(np.mean(d * d))),
        "rudder_difference_vs_full_reference_deg": rudder_error_deg(simp, ref),
        "full_model_rudder_deg_max": main["rudder_deg_max"],
        "plant": LIKE_FOR_LIKE.split("=", 1)[1],
        "integrator": simp["integrator"],
    }


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(prog="python -m yaw_drake.bench.bench",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="linkage_kick")
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    logging.basicConfig(format="%(message)s")           # the bench's progress on stderr
    logging.getLogger("yaw_drake").setLevel(logging.INFO)
    res = bench(a.case, json=a.json, duration_s=a.duration)
    if not a.json:
        for k, v in res.items():
            print(f"{k}: {v}")


if __name__ == "__main__":
    main()
