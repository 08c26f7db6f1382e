"""The ``yaw-drake`` command line (interfaces.md).

Every subcommand takes ``--json`` and then prints exactly one JSON object on stdout; progress
goes to stderr. Exit codes: 0 success, 2 bad input (one line naming file/field), 1 failed run.
"""
import argparse
import json
import sys
from pathlib import Path

from .jsonable import jsonable
from .errors import InputError, RunError


_jsonable = jsonable


def cmd_validate(args):
    from .plots import linkage as plots
    from .studies.validate import TARGETS, validate
    figures, runs = validate(args.set, progress=not args.json)
    if args.out:
        out = Path(args.out)
        sweep = runs["static_sweep"]
        plots.static_sweep(runs["static_sweep_friction"], figures["static_sweep"],
                           out / "static_sweep.png")
        plots.kinematics(sweep, figures["kinematics"], TARGETS["kinematic_gradient_deg_per_in"],
                         out / "kinematics.png")
        plots.pcu_force_vs_rudder(runs["rudder_sweep_takeoff"], out / "pcu_force_vs_rudder.png")
        plots.pedal_release({"1/3 deflection": runs["releases"]["one_third"],
                             "2/3 deflection": runs["releases"]["two_thirds"]}, 1.5,
                            out / "pedal_release.png")
        (out / "validation.json").write_text(json.dumps(_jsonable(figures), indent=2))
    return figures


def cmd_simulate(args):
    from .plots import linkage as plots
    from .config import load_scenario
    from .simulate import run
    sc = load_scenario(args.scenario, overrides=args.set)
    res = run(sc, progress=True)
    summary = {"scenario": args.scenario, "duration_s": float(res.t[-1]), "steps": res.steps,
               "derivative_evals": res.derivative_evals, "wall_s": res.wall_s,
               "build_s": res.build_s,
               "rudder_deg_max": float(abs(res["rudder_deg"]).max()),
               "pedal_force_N_max": float(abs(res["pedal_force_N"]).max())}
    if args.replay:
        from .plots.replay import write_replay
        print(f"writing the Meshcat replay to {args.replay}", file=sys.stderr)
        rep = write_replay(res, Path(args.replay))
        summary.update(replay=rep["path"], replay_bytes=rep["bytes"],
                       replay_frames=rep["frames"],
                       replay_rudder_indicator_gain=rep["rudder_indicator_gain"])
    if args.out:
        from . import measured
        out = Path(args.out)
        stem = Path(args.scenario).stem
        plots.time_histories(res, ["pedal_force_N", "pedal_pos_m", "rudder_deg", "pcu_xa_m"],
                             out / f"{stem}.png", title=args.scenario)
        summary["plot"] = str(out / f"{stem}.png")
        cols = measured.result_columns(res)
        meta = measured.result_metadata(sc, stem)
        summary["csv"] = str(measured.write(out / f"{stem}.csv", res.t, cols, meta))
        summary["parquet"] = str(measured.write_parquet(out / f"{stem}.parquet", res.t, cols, meta))
    return summary


def cmd_study(args):
    if args.name != "yaw-damper":
        raise InputError("study", f"unknown study {args.name!r}; known: yaw-damper")
    from .studies.yaw_damper import run_study
    summary = run_study(Path(args.out), progress=True)
    summary["out"] = str(args.out)
    return summary


def cmd_bench(args):
    from .studies.bench import bench
    return bench(args.case, json=False, duration_s=args.duration, out_dir=args.out)


def cmd_diagram(args):
    from .config import load_scenario
    from .plots.render import render_diagram
    sc = load_scenario(args.scenario, overrides=args.set)
    files = render_diagram(sc, Path(args.out), "linkage_readable", fused=False)
    files += render_diagram(sc, Path(args.out), "linkage_fused", fused=True)
    loop = load_scenario(args.closed_loop_scenario, overrides=args.set)
    files += render_diagram(loop, Path(args.out), "closed_loop_readable", fused=False)
    files += render_diagram(loop, Path(args.out), "closed_loop_fused", fused=True)
    return {"files": [str(f) for f in files]}


def cmd_run(args):
    """The main job (make run): the validation with its plots, into --out."""
    args.set = getattr(args, "set", [])
    out = Path(args.out)
    from .studies.rigs import write_plots as rig_plots
    figures = cmd_validate(args)
    print("running the friction and clearance test rigs (sec. 4.4.1, 4.4.2, Table 5.2)",
          file=sys.stderr)
    figures["rig_plots"] = [str(p) for p in rig_plots(Path(args.out))]
    print("running the yaw-damper on/off study (closed loop)", file=sys.stderr)
    args.name = "yaw-damper"
    args.out = str(Path(args.out) / "yaw_damper_study")
    figures["yaw_damper_study"] = cmd_study(args)
    print("running the benchmark (kick_and_rest: run, Drake's defaults, 10x tighter reference)",
          file=sys.stderr)
    from .studies.bench import bench
    b = bench("kick_and_rest", out_dir=out)
    figures["bench"] = {k: b[k] for k in ("realtime_factor_closed_loop", "steps",
                                          "derivative_evals", "rudder_error_vs_reference_deg",
                                          "speedup_vs_default", "plot")}
    print(f"validation figures and plots written to {out}", file=sys.stderr)
    return figures


def main(argv=None):
    ap = argparse.ArgumentParser(prog="yaw-drake", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)

    def add(name, func, help_):
        p = sub.add_parser(name, help=help_)
        p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a scenario field, e.g. rods.front=!RodEndClearance{}")
        p.set_defaults(func=func)
        return p

    p = add("validate", cmd_validate, "thesis validation tests with the targets beside")
    p.add_argument("--out", default=None, help="directory for plots and validation.json")
    p = add("simulate", cmd_simulate, "run one named scenario (or a YAML file)")
    p.add_argument("scenario")
    p.add_argument("--replay", default=None, metavar="FILE.html",
                   help="write a self-contained Meshcat replay")
    p.add_argument("--out", default=None, help="directory for the time histories: CSV in the "
                   "measured-data format, Parquet with the same columns, and a plot")
    p = add("study", cmd_study, "closed-loop studies: yaw-damper")
    p.add_argument("name", help="yaw-damper")
    p.add_argument("--out", required=True, help="directory for plots and summary.json")
    p = add("bench", cmd_bench, "performance figures against Drake's defaults and a tight reference")
    p.add_argument("--case", default="kick_and_rest", help="kick_and_rest, linkage_kick or a scenario")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the case's)")
    p.add_argument("--out", default=None, help="directory for bench_<case>.json and .png")
    p = add("diagram", cmd_diagram, "render the Drake diagrams (Graphviz)")
    p.add_argument("--out", default="diagrams")
    p.add_argument("--scenario", default="default")
    p.add_argument("--closed-loop-scenario", default="kick_and_rest")
    p = add("run", cmd_run, "the main job: validation and studies, plots and summary to --out")
    p.add_argument("--out", default="out")

    args = ap.parse_args(argv)
    try:
        result = args.func(args)
    except InputError as e:
        return _fail(args, 2, f"error: {e}")
    except RunError as e:
        return _fail(args, 1, f"run failed: {e}")
    if args.json:
        print(json.dumps(_jsonable(result)))
    else:
        print(json.dumps(_jsonable(result), indent=2))
    return 0


def _fail(args, code, message):
    print(message, file=sys.stderr)
    if getattr(args, "json", False):
        print(json.dumps({"error": message, "exit_code": code}))
    return code


if __name__ == "__main__":
    sys.exit(main())
