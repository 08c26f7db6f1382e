"""The main job (``yaw-drake run``, ``make run``): every study in turn, into one directory.

Stages, each announced with its progress (logged at INFO: on stderr unless ``--quiet``): the
thesis validation (figures, checks against the targets within ``validate.TOLERANCES``, plots),
the friction and clearance rigs, the yaw-damper on/off study, the benchmark, a Meshcat replay
of ``kick_and_rest``, a small design of experiments (the ``demo`` study on a two-worker
LocalCluster) and the diagnosis demonstration (one effect hidden in a pedal-release record,
found, added: ``diagnose.demo``).
``summary.json`` holds every figure; ``table`` is what a person reads on stdout.
"""
import json
import logging
import textwrap
import time
from pathlib import Path

from ..bench.bench import bench
from ..diagnose.demo import run_demo
from ..doe.command import run_for_make
from ..jsonable import jsonable
from ..model.config import load_scenario
from ..model.simulate import run
from ..plots.replay import write_replay
from ..runtime import outputs
from ..studies.rigs import write_plots as rig_plots
from ..studies.simplified import simplified_validation, write_simplified_outputs
from ..studies.validate import validate, write_outputs
from ..studies.yaw_damper import run_study

log = logging.getLogger(__name__)

REPLAY_CASE = "kick_and_rest"
STAGES = 7
BENCH_KEYS = ("realtime_factor_closed_loop", "steps", "derivative_evals", "wall_s",
              "rudder_error_vs_reference_deg", "speedup_vs_default", "speedup_vs_lsoda",
              "simulated_s", "plot")


def run_all(out_dir, overrides=()) -> dict:
    """Run every stage into ``out_dir``; return the summary (also written to summary.json).
    The validation figures sit at the top level, as ``validate --json`` prints them."""
    out = Path(out_dir)               # made by its first file (runtime.outputs)
    stages, files = [], {}
    t_start = time.perf_counter()

    def stage(name, n):
        log.info("[%d/%d] %s", n, STAGES, name)
        stages.append({"stage": name, "t0": time.perf_counter()})

    def done():
        s = stages[-1]
        s["wall_s"] = time.perf_counter() - s.pop("t0")
        log.info("      done in %.0f s", s["wall_s"])

    stage("thesis validation: sweeps, pedal releases, stick-slip rig, PCU, Dutch roll; the "
          "simplified plant (App. E) beside the full one", 1)
    figures, runs = validate(overrides)
    figures["simplified_model"], simplified = simplified_validation(figures, runs, overrides)
    files["validation"] = [str(p) for p in write_simplified_outputs(runs, simplified, out)]
    files["validation"] += [str(p) for p in write_outputs(figures, runs, out)]
    done()

    stage("friction and clearance test rigs (sec. 4.4.1, 4.4.2, App. E.3, Table 5.2)", 2)
    files["rigs"] = [str(p) for p in rig_plots(out)]
    done()

    stage("yaw-damper on/off study (closed loop, cruise and yaw-kick cases)", 3)
    study_dir = out / "yaw_damper_study"
    study = run_study(study_dir)
    files["yaw_damper_study"] = [str(study_dir)]
    done()

    stage("benchmark kick_and_rest: run, Drake's defaults, 10x tighter reference", 4)
    b = bench("kick_and_rest", out_dir=out)
    files["bench"] = [str(out / "bench_kick_and_rest.json"), b["plot"]]
    done()

    stage(f"Meshcat replay of {REPLAY_CASE}", 5)
    res = run(load_scenario(REPLAY_CASE, overrides=overrides), progress=True)
    replay = write_replay(res, out / f"{REPLAY_CASE}_replay.html")
    replay.update(scenario=REPLAY_CASE, steps=res.steps, derivative_evals=res.derivative_evals,
                  wall_s=res.wall_s)
    files["replay"] = [replay["path"]]
    done()

    stage("design of experiments: the demo study (summing x input clearance, closed loop) on a "
          "two-worker LocalCluster", 6)
    doe = run_for_make(out)
    files["doe"] = [doe["results_path"]] + list(doe["plots"])
    done()

    stage("diagnosis demonstration: one effect hidden in a pedal-release record, found, added", 7)
    demo = run_demo(out, progress=True)
    files["diagnosis_demo"] = [demo["report"]] + list(demo["plots"])
    done()

    summary = dict(figures)
    summary.update(rig_plots=files["rigs"], yaw_damper_study=dict(study, out=str(study_dir)),
                   bench={k: b.get(k) for k in BENCH_KEYS}, replay=replay, doe_demo=doe,
                   diagnosis_demo=demo,
                   stages=stages, wall_s=time.perf_counter() - t_start,
                   summary_json=str(out / "summary.json"), files=files)
    files["summary"] = [summary["summary_json"]]
    outputs.write_text(out, "summary.json", json.dumps(jsonable(summary), indent=2))
    return summary


def _num(v: float) -> str:
    a = abs(v)
    if a >= 1000:
        return f"{v:,.0f}"
    if a == 0 or a >= 0.01:
        return f"{v:.3g}"
    return f"{v:.2g}"


def _tolerance(row) -> str:
    k, t = row["kind"], row["tolerance"]
    if row["target_text"]:                 # the tolerance is the bound itself
        bound = f"<= {_num(t)}"
    else:
        bound = {"abs": f"+-{_num(t)}", "rel": f"+-{t * 100:g} %", "max": "at most",
                 "min": "at least"}[k]
    return f"{bound} ({row['tag']})"


def _wrap(text, indent=""):
    return textwrap.wrap(text, width=96, initial_indent=indent,
                         subsequent_indent=indent + "    ")


def _count(comparison) -> int:
    return sum(1 if "within" in v else _count(v) for v in comparison.values())


def table(summary: dict) -> str:
    """The readable result of a run: one line per validation check (model, thesis target,
    tolerance, inside or OUTSIDE), the bench line, the replay, where the files are."""
    rows = summary["checks"]
    w = max(len(r["figure"]) for r in rows) + 2
    head = f"{'figure':<{w}}{'model':>12}  {'thesis':>8}  {'tolerance':<24}"
    lines = ["yaw-drake run: the model against the thesis", "", head, "-" * (len(head) + 7)]
    for r in rows:
        model = f"{_num(r['model'])} {r['unit']}".rstrip()
        target = r["target_text"] or _num(r["target"])
        tol = _tolerance(r)
        verdict = "inside" if r["inside"] else "OUTSIDE"
        lines.append(f"{r['figure']:<{w}}{model:>12}  {target:>8}  {tol:<24}{verdict}")
    n_in = sum(r["inside"] for r in rows)
    lines += ["", f"{n_in} of {len(rows)} inside the tolerance (each tolerance's source: "
              "summary.json, 'checks')."]
    for r in rows:
        if not r["inside"]:
            lines += _wrap(f"OUTSIDE {r['figure']}: tolerance from {r['source']}.")
    b = summary["bench"]
    text = (f"bench kick_and_rest ({b['simulated_s']:g} s, closed loop, force kick then rest): "
            f"{b['realtime_factor_closed_loop']:.1f}x real time, {b['steps']:,} steps, "
            f"{b['derivative_evals']:,} evaluations, {b['rudder_error_vs_reference_deg']:.2g} deg "
            f"from the 10x tighter reference, {b['speedup_vs_default']:.1f}x faster than Drake's "
            f"default integrator" + (
                f", {b['speedup_vs_lsoda']:.1f}x faster than scipy's LSODA at equal accuracy"
                if b.get("speedup_vs_lsoda") else "") +
            " (wall-clock figures vary with the machine's load)")
    lines += [""] + _wrap(text)
    sm = summary.get("simplified_model")
    if sm:
        n = _count(sm["comparison"])
        bad = sm["outside_limits"]
        groups = {}                  # outside figures by what they belong to (ch5_kick: 13)
        for k in bad:
            head, _, rest = k.partition(".")
            groups.setdefault(head if rest and head.startswith("ch5") else k, []).append(k)
        named = [g if len(v) == 1 else f"{g} ({len(v)} figures)" for g, v in groups.items()]
        lines += [""] + _wrap(f"simplified plant (App. E, {sm['plant']}) beside the full one: "
                              f"{n - len(bad)} of {n} figures within 3 % (kinematics) / 10 % "
                              f"(the rest)" + (f"; outside: {', '.join(named)} "
                                               "(docs/simplified-plant.md)" if bad else ""))
    rp = summary["replay"]
    lines += _wrap(f"replay {rp['scenario']}: {rp['path']} ({rp['bytes'] / 1e6:.1f} MB, "
                   f"{rp['frames']} frames; opens offline in a browser)")
    d = summary.get("doe_demo")
    if d:
        lines += _wrap(f"design of experiments {d['study']}: {d['runs_done']} of "
                       f"{d['runs_total']} runs done ({d['runs_computed_now']} computed now); "
                       f"kick objective {_num(d['kick_deg_min'])}..{_num(d['kick_deg_max'])} deg"
                       if d.get("kick_deg_max") is not None else
                       f"design of experiments {d['study']}: {d['runs_done']} of "
                       f"{d['runs_total']} runs done")
    lines += _demo_lines(summary.get("diagnosis_demo"))
    out = Path(summary["summary_json"]).parent
    f = summary["files"]
    names = lambda paths: ", ".join(Path(p).name for p in paths)   # noqa: E731
    lines += ["", f"written to {out}/:"]
    for text in (f"summary.json (every figure), {names(f['validation'][-1:])}",
                 f"validation plots: {names(f['validation'][:-1])}",
                 f"rig plots: {names(f['rigs'])}",
                 "yaw_damper_study/ (on/off time histories, root loci, turbulence PSD, "
                 "summary.json)",
                 f"bench: {names(f['bench'])}; replay: {names(f['replay'])}"
                 + (f"; diagnosis demo: {names(f['diagnosis_demo'])}"
                    if f.get("diagnosis_demo") else ""),
                 f"doe_demo/: {names(f.get('doe', []))}"):
        lines += _wrap(text, indent="  ")
    lines += ["", f"done in {summary['wall_s'] / 60:.1f} min"]
    return "\n".join(lines)


def _demo_lines(demo) -> list:
    """The diagnosis demonstration in one line: hidden vs named, the gap before and after."""
    if not demo:
        return []
    hidden = ", ".join(f"{h['name']} {_params(h['parameters'])}" for h in demo["hidden"])
    named = ", ".join(f"{e['name']} {_params(e['parameters'])}" for e in demo["named"]) or "nothing"
    return _wrap(f"diagnosis demo (pedal release): hidden {hidden}; named {named} "
                 f"({demo['verdict']}); gap {demo['gap_before']:.3g} -> {demo['gap_after']:.3g}")


def _params(p: dict) -> str:
    return "(" + ", ".join(f"{k} {_num(v) if isinstance(v, (int, float)) else v}"
                           for k, v in p.items()) + ")"
