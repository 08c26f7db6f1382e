"""The Monte Carlo benchmark: a sampled study (``monte_carlo``: 1,000 configurations of a 30 s
flight) on N local workers, timed: wall time of the runs, runs per minute, the cost per run in
steps and derivative evaluations (deterministic, unlike the wall time on a shared machine), and
the time a full-size study would take at the measured rate and, since a shared machine's
wall time says little, from each run's own CPU time (what it takes on a core of its own).

``stand_in``: before the chapter 5 scenarios exist (issue 11), the same factors on another
closed-loop scenario (``kick_and_rest``): factors whose paths that scenario lacks are dropped,
and the kick responses are replaced by the max |rudder - reference rudder| after ``after_s``.
"""
import dataclasses as dc
import os
import time
from pathlib import Path

from ..errors import InputError
from ..model.config import apply_override, scenario_from_mapping, scenario_mapping

from .plan import make_plan
from .runner import run_study
from .study import load_study


def stand_in(raw: dict, scenario: str, after_s: float = 4.0) -> dict:
    """A study's raw mapping moved to ``scenario``: factors and reference overrides that
    scenario cannot hold dropped (listed in the description), the kick responses replaced."""
    raw = dict(raw)
    base, _ = scenario_mapping(scenario, overrides=list(raw.get("set", [])))

    def fits(overrides):
        data = base
        try:
            for ov in overrides:
                data = apply_override(data, ov)
            scenario_from_mapping(data, "scenario")
            return True
        except InputError:
            return False

    keep, dropped = [], []
    for f in raw["factors"]:
        v = (f.get("levels") or f.get("range"))[0]
        (keep if fits([f"{p}={v}" for p in f.get("paths", [f.get("path")])]) else dropped).append(f)
    raw["factors"] = keep
    # the twin by plain overrides (the kick protocol is issue 11's): every rod-end clearance
    # rigid, every ADAMS friction's static coefficient at its dynamic one (stiction off)
    twin = []
    for loc, conn in (base.get("rods") or {}).items():
        if getattr(conn, "tag", "") == "RodEndClearance":
            twin.append(f"rods.{loc}=!RigidConnection {{}}")
    for loc, fr in (base.get("friction") or {}).items():
        if getattr(fr, "tag", "") == "AdamsFriction":
            twin.append(f"friction.{loc}.mu_static={fr.get('mu_dynamic', 0.9)}")
    set_rods = [ov for ov in raw.get("set", [])
                if ov.startswith("rods.") and "RodEndClearance" in ov]
    twin += [ov.split("=")[0] + "=!RigidConnection {}" for ov in set_rods]
    raw["reference"] = {"set": twin}
    raw["scenario"] = scenario
    raw["responses"] = [{"max_abs_difference": {"signal": "rudder_deg", "after_s": after_s}},
                        {"rest_change": {"signal": "rudder_deg", "at_s": after_s}}]
    raw["objective"] = "max_abs_difference_rudder_deg"
    raw["thesis"] = None
    raw["description"] = (f"stand-in on {scenario}; dropped: "
                          f"{', '.join(f['name'] for f in dropped) or 'none'}")
    return raw


def bench(study="monte_carlo", samples=None, workers=2, out_dir="out/doe_bench",
          stand_in_scenario=None, duration_s=None, scheduler=None, progress=True) -> dict:
    s = load_study(study, (lambda raw: stand_in(raw, stand_in_scenario)) if stand_in_scenario
                   else None)
    if samples:
        s.design = dc.replace(s.design, samples=int(samples))
    dropped = s.description.split("dropped: ")[-1] if stand_in_scenario else ""
    overrides = [f"simulation.duration_s={duration_s}"] if duration_s else []
    plan = make_plan(s, overrides)      # checked before the clock starts
    t0 = time.perf_counter()
    summary = run_study(s, Path(out_dir), workers=workers, scheduler=scheduler,
                        overrides=overrides, progress=progress)
    total = time.perf_counter() - t0
    import pyarrow.parquet as pq
    rows = [r for r in pq.read_table(summary["results_path"]).to_pylist() if r["status"] == "done"]
    n_now = summary["runs_computed_now"]
    rate = n_now / summary["wall_runs_s"] * 60 if n_now and summary["wall_runs_s"] else None

    def mean(k):
        v = [r[k] for r in rows if r.get(k) is not None]
        return sum(v) / len(v) if v else None

    full = 1000
    out = {"study": s.name, "scenario": s.scenario, "stand_in_dropped_factors": dropped,
           "design": plan.design.info["type"], "factors": len(s.factors),
           "runs": len(plan.runs), "runs_computed_now": n_now, "workers": workers,
           "duration_s": mean("duration_s"), "wall_total_s": total,
           "wall_connect_s": summary["wall_connect_s"], "wall_runs_s": summary["wall_runs_s"],
           "runs_per_minute": rate,
           # everything a run costs a worker (build, responses, scheduling): what issue 25
           # holds against the bench run's wall_s
           "wall_per_run_per_worker_s": workers * 60.0 / rate if rate else None,
           "mean_run": {"steps": mean("steps"), "derivative_evals": mean("derivative_evals"),
                        "wall_s": mean("wall_s"), "build_s": mean("build_s")},
           "projected_minutes_for_1000_runs": (summary["wall_connect_s"] + full / rate * 60) / 60
           if rate else None,
           # each run's own CPU time (build, integration, responses) is what it would take on an
           # unloaded core: the projection a loaded machine's wall time cannot give
           "mean_run_cpu_s": mean("cpu_s"),
           "projected_minutes_for_1000_runs_from_cpu": (
               full / workers * mean("cpu_s") / 60 if mean("cpu_s") else None),
           "load_average_1min": os.getloadavg()[0], "cpus": os.cpu_count(),
           "results_path": summary["results_path"], "summary": summary.get("summary", {})}
    return out
