"""The ``yaw-drake`` command line: a Drake model of a business jet's rudder control system
(pedals, cables, PCU hydraulics, friction, rod-end clearance, yaw damper, lateral aircraft)
in one closed loop, validated against the thesis it comes from.

Every subcommand takes ``--json`` and then prints exactly one JSON object on stdout, an
argument error included (``{"error": ..., "exit_code": 2}``); progress and logs go to stderr
(``--quiet``: warnings only, ``--verbose``: debug, with tracebacks). Exit codes: 0 success,
2 bad input, 1 failed run; the last line on stderr is then the error, one line naming the
file, field or address. No traceback reaches the user (one only under ``--verbose``).
"""
import argparse
import json
import logging
import os
import sys
import textwrap
import traceback
from pathlib import Path

from . import __version__
from .jsonable import jsonable
from .errors import InputError, RunError
from .runtime import outputs

log = logging.getLogger(__name__)

_jsonable = jsonable


def cmd_validate(args):
    from .studies.simplified import simplified_validation, write_simplified_outputs
    from .studies.validate import validate, write_outputs
    figures, runs = validate(args.set)
    figures["simplified_model"], simplified = simplified_validation(figures, runs, args.set)
    if args.out:
        write_outputs(figures, runs, Path(args.out))
        write_simplified_outputs(runs, simplified, Path(args.out))
    return figures


def cmd_simulate(args):
    if args.input is not None:
        return _simulate_record(args)
    for k in ("map", "delimiter", "decimal"):
        if getattr(args, k, None) is not None:
            raise InputError(f"--{k}", "reads a record: only with --input FILE")
    if args.scenario is None:
        raise InputError("simulate", "name a scenario (or a YAML file), or a record with "
                                     "--input FILE")
    from .plots import linkage as plots
    from .model.config import load_scenario
    from .model.simulate import run
    sc = load_scenario(args.scenario, overrides=args.set)
    kick = None
    if sc.kick is not None:      # the ch. 5 kick responses: the run and its "without" twin
        from .model.kick import run_kick, summary as kick_summary
        out = run_kick(sc, progress=True)
        res, kick = out["with_run"], kick_summary(out)
    else:
        res = run(sc, progress=True)
    summary = {"scenario": args.scenario, "duration_s": float(res.t[-1]), "steps": res.steps,
               "derivative_evals": res.derivative_evals, "wall_s": res.wall_s,
               "build_s": res.build_s,
               "rudder_deg_max": float(abs(res["rudder_deg"]).max()),
               "pedal_force_N_max": float(abs(res["pedal_force_N"]).max())}
    if kick is not None:
        summary["kick_loop"] = sc.kick.loop
        summary.update(kick)
    if args.replay:
        from .plots.replay import write_replay
        log.info("writing the Meshcat replay to %s", args.replay)
        rep = write_replay(res, Path(args.replay))
        summary.update(replay=rep["path"], replay_bytes=rep["bytes"],
                       replay_frames=rep["frames"],
                       replay_rudder_indicator_gain=rep["rudder_indicator_gain"])
    if args.out:
        from .model import measured
        from .model.config import record_maneuver, scenario_file_ref
        from .diagnose.synth import record_metadata
        out = Path(args.out)
        ref = scenario_file_ref(args.scenario)     # a user's file: named by its scenario
        stem = args.scenario if ref is None else ref[1] or ref[0].stem
        plots.time_histories(res, ["pedal_force_N", "pedal_pos_m", "rudder_deg", "pcu_xa_m"],
                             out / f"{stem}.png", title=args.scenario)
        summary["plot"] = str(out / f"{stem}.png")
        cols = measured.result_columns(res)
        # the package scenario's name, else the generic rig (ground / flight) it is
        meta = record_metadata(sc, record_maneuver(args.scenario, sc), "yaw-drake simulate")
        summary["csv"] = str(measured.write(out / f"{stem}.csv", res.t, cols, meta))
        summary["parquet"] = str(measured.write_parquet(out / f"{stem}.parquet", res.t, cols, meta))
    return summary


def _simulate_record(args):
    """simulate --input FILE: the model driven by the record's inputs (the baseline diagnose
    builds, ``driving.baseline_run``), its response on the record's time base (the file's own
    times: the origin added back), under the vocabulary's names; --out FILE.csv / .parquet,
    or a directory (RECORD_model.csv and .parquet there)."""
    from .diagnose import driving
    from .diagnose.synth import record_metadata
    from .model import measured
    if args.scenario is not None:
        raise InputError(f"simulate {args.scenario}", "--input runs the record's own maneuver: "
                                                      "give a scenario or --input, not both")
    out = Path(args.out) if args.out else None
    suffix = out.suffix.lower() if out else ""
    if suffix and suffix not in (".csv", ".parquet"):
        raise InputError(f"--out {args.out}", "with --input: a .csv or .parquet file, or a "
                                              "directory")
    rec = measured.read(args.input, warn=True, channel_map=args.map, dialect=_dialect(args))
    run = driving.baseline_run(rec, args.set, progress=True)
    drv, res = run["drive"], run["result"]
    summary = {"input": str(args.input), "scenario": drv.scenario_name,
               "maneuver": rec.metadata.get("maneuver"), "samples": len(rec.t),
               "duration_s": drv.duration_s, "time_origin_s": rec.time_origin_s,
               "steps": res.steps, "derivative_evals": res.derivative_evals,
               "wall_s": res.wall_s,
               "drive": {"input_channel": drv.input_channel, "mode": drv.mode,
                         "note": drv.note, "knots": drv.knots, "timing": drv.timing},
               "compared": run["compared"]}
    if args.replay:
        from .plots.replay import write_replay
        rep = write_replay(res, Path(args.replay))
        summary.update(replay=rep["path"], replay_bytes=rep["bytes"])
    if out is not None:
        meta = record_metadata(run["scenario"], rec.metadata.get("maneuver"),
                               f"yaw-drake simulate --input {Path(args.input).name}")
        t = rec.t + rec.time_origin_s
        if suffix:
            writer = measured.write_parquet if suffix == ".parquet" else measured.write
            summary[suffix[1:]] = str(writer(out, t, run["columns"], meta))
        else:
            stem = f"{Path(args.input).stem}_model"
            summary["csv"] = str(measured.write(out / f"{stem}.csv", t, run["columns"], meta))
            summary["parquet"] = str(measured.write_parquet(out / f"{stem}.parquet", t,
                                                            run["columns"], meta))
    return summary


def cmd_study(args):
    if args.name == "ch5":
        from .studies.ch5 import run_study as run_ch5
        return run_ch5(Path(args.out), duration_s=getattr(args, "duration", None), sets=args.set)
    if args.name != "yaw-damper":
        raise InputError("study", f"unknown study {args.name!r}; known: yaw-damper, ch5")
    from .studies.yaw_damper import run_study
    summary = run_study(Path(args.out), sets=args.set)
    summary["out"] = str(args.out)
    return summary


def cmd_bench(args):
    from .bench.bench import bench
    return bench(args.case, json=False, duration_s=args.duration, out_dir=args.out,
                 overrides=args.set)


def cmd_diagram(args):
    from .model.config import load_scenario
    from .plots.render import render_diagram
    sc = load_scenario(args.scenario, overrides=args.set)
    files = render_diagram(sc, Path(args.out), "linkage_readable", fused=False)
    files += render_diagram(sc, Path(args.out), "linkage_fused", fused=True)
    loop = load_scenario(args.closed_loop_scenario, overrides=args.set)
    files += render_diagram(loop, Path(args.out), "closed_loop_readable", fused=False)
    files += render_diagram(loop, Path(args.out), "closed_loop_fused", fused=True)
    return {"files": [str(f) for f in files]}


def cmd_doe(args):
    from .doe.command import command
    return command(args)


def cmd_synth(args):
    from .diagnose.synth import synth
    channels = [c.strip() for c in args.channels.split(",") if c.strip()] if args.channels else None
    path, truth = synth(args.maneuver, args.o, hides=args.hide, noise=args.noise,
                        perturb=args.perturb, seed=args.seed, sets=args.set, rate_hz=args.rate,
                        channels=channels, duration_s=args.duration, bits=args.bits,
                        progress=True)
    return {"csv": str(path), **truth.to_json()}


def cmd_diagnose(args):
    from .diagnose.report import print_summary
    from .diagnose.workflow import Options, run_diagnosis
    opts = Options(nuisance=args.nuisance, input_mode=args.input, max_effects=args.max_effects,
                   workers=args.workers, scheduler=args.scheduler, baseline_sets=args.set,
                   thresholds=args.thresholds, channel_map=args.map, dialect=_dialect(args),
                   next_test=not args.no_next_test,
                   run_budget=args.run_budget if args.run_budget > 0 else None)
    result = run_diagnosis(args.files, out=args.out, options=opts)
    print_summary(result.report)
    return result.report


def _positive_or_zero(text: str) -> int:
    """A count of 0 or more (argparse type: a bad one exits 2 with its reason)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, not {n}")
    return n


def _dialect(args):
    """--delimiter/--decimal as measured.read's dialect (None: sniffed)."""
    d = {k: getattr(args, k, None) for k in ("delimiter", "decimal")}
    return {k: v for k, v in d.items() if v is not None} or None


def _record_arguments(p):
    """--map, --delimiter, --decimal: how a record file is read (measured.read)."""
    p.add_argument("--map", default=None, metavar="MAP.yaml", help="channel map: which column "
                   "is each vocabulary channel (column, unit, scale, offset), the time column "
                   "and unit, the metadata the file lacks (docs/measured-data.md); default: "
                   "the native names (t_s, rudder_deg, pedal_force_N...)")
    p.add_argument("--delimiter", default=None, metavar="D", help="CSV delimiter: comma, "
                   "semicolon, tab, pipe, whitespace or one character (default: sniffed among "
                   "those)")
    p.add_argument("--decimal", default=None, choices=("point", "comma"), help="CSV decimal "
                   "mark (default: comma where the delimiter is not a comma and the numbers "
                   "read 1,5; else point)")


def _refuse_set(args, why):
    if args.set:
        raise InputError(f"--set {args.set[0]}", f"{args.command} does not take --set: {why}")


def cmd_diagnosis_suite(args):
    _refuse_set(args, "it draws its own differences (decoys) and scores them with thresholds "
                "calibrated on the nominal baseline")
    from .diagnose.suite import MANEUVERS, markdown, run_suite
    s = run_suite(args.out, args.records, args.seed, tuple(args.maneuver or MANEUVERS),
                  args.scheduler, args.workers, progress=True, thresholds=args.thresholds,
                  perturb=args.perturb, noise=args.noise)
    print(markdown(s), file=sys.stderr)
    return s


def cmd_diagnosis_calibrate(args):
    _refuse_set(args, "the thresholds are measured on the nominal baseline, which diagnose "
                "compares every record with")
    from .diagnose.calibrate import calibrate, thresholds_out
    from .runtime.parallel import Runner
    from .diagnose.suite import split_maneuver
    mans = None
    if args.maneuver:
        mans = {}
        for m in args.maneuver:
            name, dur = split_maneuver(m)
            mans.setdefault(name, []).append(dur)
    out = thresholds_out(args.out)          # refused before any cluster starts
    with Runner(args.scheduler, args.workers) as r:
        data = calibrate(mans, args.records, args.perturb, args.noise, args.false_alarm,
                         path=out, runner=r, redo=args.redo)
    return {"thresholds_file": str(out), "use": f"diagnose --thresholds {out}",
            "maneuvers": {k: {"excess_threshold": v["excess_threshold"], "records": v["records"]}
                          for k, v in data["maneuvers"].items()}}


def cmd_flight_case(args):
    """A flight case (a built-in name or a flight-case YAML file) read and summarized: the
    loading logs the readable lines on stderr; the summary is the result."""
    _refuse_set(args, "it reads a flight case, not a scenario")
    from .systems.aircraft import case_summary, flight_case
    return case_summary(flight_case(args.case, where="flight-case"))


def cmd_run(args):
    """The main job (make run): every study into --out, summary.json there."""
    from .app.main_run import run_all
    return run_all(Path(args.out), args.set)


DESCRIPTION = """\
yaw-drake: a Drake model of a business jet's rudder control system (pedals, rods, cables,
feel units, PCU hydraulics, friction, rod-end clearance, hinge moment, yaw damper,
turbulence, lateral aircraft) in one closed loop, to find out why the rudder moves when
nobody asked it to (uncommanded yaw kicks). Validated against the thesis it comes from."""

EPILOG = """\
Every subcommand takes --json (one JSON object on stdout, an argument error included;
progress always on stderr), --quiet / --verbose (log level WARNING / DEBUG, default INFO) and
--set KEY=VALUE (override any scenario field, YAML tags allowed, e.g.
--set "rods.front=!RodEndClearance {clearance_m: 6.6e-5}"; diagnosis-suite and
diagnosis-calibrate refuse it, see their help). Exit codes: 0 ok, 2 bad input (the last
stderr line names the file, field or address), 1 failed run (time and state named).
Scenarios: yaw_drake/data/scenarios.yaml. Start with `yaw-drake run` (what `make run` does)."""


class ArgumentError(Exception):
    """An argument the parser refused (exit 2): raised instead of argparse's exit."""

    def __init__(self, message, usage=""):
        super().__init__(message)
        self.usage = usage


class HelpFormatter(argparse.HelpFormatter):
    """Help text wrapped at spaces only: a path (docs/measured-data.md) or a unit (deg/s)
    stays whole."""

    def _split_lines(self, text, width):
        return textwrap.wrap(" ".join(text.split()), width, break_on_hyphens=False) or [""]


class Parser(argparse.ArgumentParser):
    """argparse that raises ``ArgumentError`` (main() reports it, as JSON under --json)
    instead of printing the usage and exiting."""

    def error(self, message):
        raise ArgumentError(f"{self.prog}: {message}", self.format_usage().strip())


def version() -> str:
    """The installed distribution's version, else the source tree's."""
    from importlib import metadata
    try:
        return metadata.version("yaw_drake")
    except metadata.PackageNotFoundError:
        return __version__


def _scenario_names() -> str:
    """The scenario names, read cheaply (no model import) for the help text."""
    import re
    from importlib import resources
    text = (resources.files("yaw_drake") / "data" / "scenarios.yaml").read_text()
    return ", ".join(re.findall(r"^([A-Za-z_][\w]*):", text, flags=re.M))


def parser() -> argparse.ArgumentParser:
    ap = Parser(prog="yaw-drake", description=DESCRIPTION, epilog=EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name, func, help_, description,
            set_help="override a scenario field, e.g. rods.front=!RodEndClearance{}"):
        p = sub.add_parser(name, help=help_, description=description,
                           formatter_class=HelpFormatter)
        p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=set_help)
        level = p.add_mutually_exclusive_group()
        level.add_argument("-q", "--quiet", action="store_true",
                           help="log warnings and errors only")
        level.add_argument("-v", "--verbose", action="store_true",
                           help="log debug lines too (Dask's included), a traceback on failure")
        p.set_defaults(func=func)
        return p

    p = add("run", cmd_run, "the main job: every study into --out, a readable table on stdout",
            "Run the thesis validation (with plots), the friction and clearance test rigs, the "
            "yaw-damper on/off study, the benchmark and a Meshcat replay of kick_and_rest. "
            "stdout: one table (each validation figure, the thesis target, the tolerance, "
            "inside or OUTSIDE; the bench line; where the files are); every figure goes to "
            "OUT/summary.json. About 2-5 minutes.")
    p.add_argument("--out", default="out", help="output directory (default: out)")
    p = add("validate", cmd_validate, "thesis validation tests with the targets beside",
            "Kinematics and static sweeps (with the Fig. 4.11 friction), pedal releases "
            "(Table 4.11), the sec. 4.4.2 stick-slip rig, PCU stall load and rate, Dutch roll "
            "with the yaw damper off and on, rudder steps; each figure with its thesis target "
            "and tolerance ('checks'). Then the same tests and the chapter 5 kicks (ch5_kick, "
            "ch5_kick_closed_loop) on the simplified two-mass plant of App. E beside the full "
            "linkage ('simplified_model').")
    p.add_argument("--out", default=None, help="directory for plots and validation.json")
    p = add("simulate", cmd_simulate, "run one named scenario (or a YAML file)",
            "Integrate one scenario with its error-controlled integrator and report steps, "
            "derivative evaluations and wall time. Scenarios: " + _scenario_names() + ".")
    p.add_argument("scenario", nargs="?", default=None, help="a scenario name or a YAML "
                   "scenario file (FILE.yaml, or FILE.yaml:NAME of a file of named scenarios); "
                   "not with --input")
    p.add_argument("--input", default=None, metavar="FILE", help="a measured record: the model "
                   "driven by its inputs under its conditions (the baseline diagnose builds), "
                   "its response written on the record's time base (--out) and compared "
                   "channel by channel in the summary")
    _record_arguments(p)
    p.add_argument("--replay", default=None, metavar="FILE.html",
                   help="also write a self-contained Meshcat replay of the run (opens offline "
                        "in a browser): the linkage framed pedals to rudder, a rudder gauge")
    p.add_argument("--out", default=None, help="directory for the time histories: CSV in the "
                   "measured-data format, Parquet with the same columns, and a plot; with "
                   "--input a file OUT.csv or OUT.parquet, or a directory (RECORD_model.csv "
                   "and .parquet)")
    p = add("study", cmd_study, "studies: yaw-damper (closed loop on/off), ch5 (the ch. 5 kicks)",
            "yaw-damper: the closed loop with the yaw damper off and on, cruise and yaw-kick "
            "cases: linearized Dutch roll, doublet, kick and sustained-pedal responses, gain "
            "root loci; plots and summary.json in --out. ch5: every chapter 5 kick scenario "
            "(two-step replay and closed loop, yaw damper off, gravity only, the other "
            "clearance placement, the Coulomb-free reference, the feel damper at 0/110/440 "
            "N*s/m), each against its twin without clearance and stiction; one JSON and plot "
            "per case in --out as it completes (a rerun resumes), summary.json.",
            set_help="applies to every scenario the study builds. yaw-damper: on top of each "
                     "(flight_case, yaw_damper, pilot, simulation.duration_s are the study's "
                     "own: refused); ch5: after each case's scenario, before the case's own "
                     "overrides (a rerun with other --set recomputes)")
    p.add_argument("name", help="yaw-damper or ch5")
    p.add_argument("--out", required=True, help="directory for plots and summary.json")
    p.add_argument("--duration", type=float, default=None,
                   help="ch5: simulated seconds of each run (default: the scenarios')")
    p = add("bench", cmd_bench, "performance against Drake's defaults and a tight reference",
            "Run a case three times in one process: with its own integrator, with Drake's "
            "default integrator settings (the speed-up) and at 10x tighter accuracy (the "
            "accuracy reference); report real-time factor, steps, evaluations and the rudder "
            "difference; and once on the simplified two-mass plant of App. E ('simplified': "
            "its real-time factor and rudder difference from the full model).")
    p.add_argument("--case", default="kick_and_rest",
                   help="kick_and_rest, linkage_kick or a scenario; add _simplified for the "
                        "two-mass plant")
    p.add_argument("--duration", type=float, default=None,
                   help="simulated seconds (default: the case's)")
    p.add_argument("--out", default=None, help="directory for bench_<case>.json and .png")
    p = add("diagram", cmd_diagram, "render the Drake diagrams (Graphviz)",
            "Render the linkage and the closed-loop Drake diagrams, readable (one system per "
            "block) and fused, as .dot and, where Graphviz is installed, .svg and .png.")
    p.add_argument("--out", default="diagrams", help="output directory (default: diagrams)")
    p.add_argument("--scenario", default="default", help="the linkage scenario")
    p.add_argument("--closed-loop-scenario", default="kick_and_rest",
                   help="the closed-loop scenario")
    p = add("doe", cmd_doe, "the yaw-kick design of experiments on Dask (resumable, parallel)",
            "Run (or resume) a study of yaw_drake/data/studies (or a study YAML file) on a "
            "Dask LocalCluster of --workers processes, or on the scheduler at --scheduler; "
            "each finished run is written to OUT/runs as it lands, OUT/results.parquet holds "
            "them all; the report (markdown, summary.json, plots) sets ours beside the "
            "thesis' tables. Rerunning the same command computes nothing already done. "
            "--compare A B runs two studies of one design and sets them side by side; "
            "--screen runs the study on the simplified plant beside the full one.")
    p.add_argument("--study", default="combined", help="a study name (yaw_drake/data/studies) "
                   "or a study YAML file (default: combined)")
    p.add_argument("--out", required=True, help="the study's results store and report")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="an existing Dask scheduler (tcp://host:port) instead of a LocalCluster")
    p.add_argument("--retry-failed", action="store_true",
                   help="run again the runs whose integrator failed")
    p.add_argument("--compare", nargs=2, metavar=("A", "B"), default=None,
                   help="run studies A and B (same design) into OUT/A, OUT/B and compare them")
    p.add_argument("--screen", action="store_true",
                   help="run --study on the full linkage (OUT/full) and on the simplified "
                   "two-mass plant (OUT/simplified) and report the screening error "
                   "(OUT/screening)")
    p = add("synth", cmd_synth, "write 'measured' data from the truth model with effects hidden",
            "Simulate a maneuver's truth model with the named effects hidden in it (any effect "
            "of the diagnosis library, several at once), seeded nuisance differences from "
            "nominal (--perturb) and sensor noise and quantization (--noise, --bits), and write "
            "it in the measured-data CSV format. The file says only the test conditions. "
            "--set applies to the truth only (a difference no library holds).",
            set_help="override a field of the truth model only (a difference no library holds)")
    p.add_argument("--maneuver", required=True, help="static_sweep, pedal_release, kick_and_rest, "
                   "rudder_doublet, ground, flight or any scenario name; or a scenario YAML "
                   "file (FILE.yaml, or FILE.yaml:NAME of a file of named scenarios): the "
                   "record then says maneuver ground or flight")
    p.add_argument("--hide", action="append", default=[], metavar="EFFECT[:k=v,...]",
                   help="an effect of the vocabulary, e.g. rod_end_backlash:clearance_m=8e-4,"
                        "location=front (repeatable)")
    p.add_argument("--noise", type=float, default=0.002, help="sensor noise: standard deviation "
                   "as a fraction of each channel's span (default 0.002)")
    p.add_argument("--perturb", type=float, default=0.02, help="nuisance differences from nominal "
                   "within +-F (default 0.02)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--rate", type=float, default=200.0, help="sample rate, Hz (default 200)")
    p.add_argument("--channels", default=None, help="comma-separated columns to write (default: "
                   "every channel of the maneuver)")
    p.add_argument("--duration", type=float, default=None, help="record length, s (default: the "
                   "maneuver's)")
    p.add_argument("--bits", type=int, default=12, help="quantization: span / 2^bits (0: none)")
    p.add_argument("-o", "--output", dest="o", required=True, metavar="FILE.csv")
    p = add("diagnose", cmd_diagnose, "localize the gap, name the missing effect, add it",
            "Simulate the baseline model with the measured inputs and conditions, localize the "
            "residual (windows, regimes), tell which candidates the channels cannot separate, "
            "fit each candidate effect (bounded, multistart, on Dask), decide by an information "
            "criterion with calibrated thresholds (named / none / unexplained), add the named "
            "effects (augmented_scenario.yaml) and report the gap before and after.",
            set_help="override a field of the baseline model (and of every candidate)")
    p.add_argument("files", nargs="+", metavar="FILE.csv", help="records: CSV (any delimiter), "
                   ".parquet, .mat, .h5/.hdf5, .mf4")
    p.add_argument("--out", default=None, help="directory for report.json, "
                   "augmented_scenario.yaml and the plots")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler (default: a "
                   "local cluster)")
    p.add_argument("--workers", type=int, default=2, help="local cluster workers (0: in process)")
    p.add_argument("--nuisance", type=float, default=None, help="assumed nuisance F (default: "
                   "the thresholds' calibration level)")
    p.add_argument("--input", default="auto", choices=("auto", "commanded", "measured"),
                   help="how the measured input drives the baseline")
    p.add_argument("--max-effects", type=int, default=2)
    p.add_argument("--thresholds", default=None, metavar="FILE.json", help="a calibration "
                   "diagnosis-calibrate wrote (default: the packaged thresholds)")
    p.add_argument("--no-next-test", action="store_true", help="no next_test: skip designing "
                   "the test that would tell an ambiguity set apart (its runs)")
    p.add_argument("--run-budget", type=_positive_or_zero, default=50, metavar="N",
                   help="simulations of each record the diagnosis may spend, next test aside "
                   "(default 50; 0: no cap); the searches it cuts short are in "
                   "report.json cost.budget")
    _record_arguments(p)
    p = add("diagnosis-suite", cmd_diagnosis_suite, "N records drawn from a seed, diagnosed and "
            "scored (resumable)",
            "Draw N records from a seed (0, 1 or 2 hidden effects, magnitudes log-uniform "
            "between 0.5x and 5x each effect's detection threshold, about 10 % out-of-library "
            "decoys through --set), diagnose each (one JSON per record in --out as it "
            "completes; a rerun resumes) and write the confusion matrix, isolation rate, false "
            "alarms, decoys flagged, parameter errors, interval coverage, location claims, "
            "probability calibration (reliability.png) and time per record. --perturb and "
            "--noise draw the records at other levels (sizes relative to the detection "
            "threshold at those levels; diagnose is not told them).",
            set_help="refused (exit 2): the suite draws its own differences and scores them "
                     "with thresholds calibrated on the nominal baseline")
    p.add_argument("--out", required=True, help="directory for the records and summary.json")
    p.add_argument("--records", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--maneuver", action="append", default=None, metavar="M[@SECONDS]")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--scheduler", default=None)
    p.add_argument("--thresholds", default=None, metavar="FILE.json", help="a calibration "
                   "diagnosis-calibrate wrote (default: the packaged thresholds; maneuvers it "
                   "lacks are calibrated into OUT/diagnosis_thresholds.json)")
    p.add_argument("--perturb", type=float, default=None, metavar="F", help="nuisance level "
                   "the records are drawn at (default: the calibration's); a resume at other "
                   "levels is refused")
    p.add_argument("--noise", type=float, default=None, metavar="N", help="sensor noise the "
                   "records are drawn at, fraction of span (default: the calibration's)")
    p = add("diagnosis-calibrate", cmd_diagnosis_calibrate, "measure the diagnosis thresholds "
            "on clean perturbed records (into a file of yours)",
            "Synthesize clean perturbed noisy records of each maneuver, diagnose them against "
            "the baseline and set each decision threshold at the chosen false-alarm rate; "
            "written to --out FILE (default: diagnosis_thresholds.json in the user data "
            "directory; finished maneuvers are kept, --redo starts over), never into the "
            "package, whose yaw_drake/data/diagnosis_thresholds.json stays the default. "
            "diagnose --thresholds FILE uses it.",
            set_help="refused (exit 2): the thresholds are measured on the nominal baseline, "
                     "which diagnose compares every record with")
    p.add_argument("--records", type=int, default=20)
    p.add_argument("--perturb", type=float, default=0.02)
    p.add_argument("--noise", type=float, default=0.002)
    p.add_argument("--false-alarm", type=float, default=0.01)
    p.add_argument("--maneuver", action="append", default=None, metavar="M[@SECONDS]",
                   help="a maneuver to calibrate (default: all); ground and flight, the "
                   "generic rigs, on records of pedal_release / kick_and_rest relabelled, "
                   "driven by their measured input")
    p.add_argument("--redo", action="store_true")
    p.add_argument("--out", default=None, metavar="FILE.json", help="the thresholds file to "
                   "write, resumed if it exists (default: in the user data directory)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--scheduler", default=None)
    p = add("flight-case", cmd_flight_case, "read a flight case and show its lateral modes",
            "Read a flight case, a built-in name (cruise, yaw_kick) or a flight-case YAML file "
            "(docs/flight-cases.md), strictly, and report its airspeeds (TAS, CAS, EAS, Mach), "
            "altitude, mass, inertias and the lateral modes of its linear model: the Dutch "
            "roll's natural frequency (rad/s, Hz), damping ratio and period, the roll and "
            "spiral modes' time constants (a divergent spiral's time to double).",
            set_help="refused (exit 2): a flight case is not a scenario")
    p.add_argument("case", metavar="FILE_OR_NAME", help="cruise, yaw_kick or a .yaml file")
    return ap


def main(argv=None):
    """Exit codes: 0 ok; 2 bad input (``InputError``, an argument error, an unreachable
    scheduler); 1 a failed run (``RunError``) or any other exception, one line each."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = parser().parse_args(argv)
    except ArgumentError as e:
        if not _wants_json(argv):
            print(e.usage, file=sys.stderr)
        return _fail(argparse.Namespace(json=_wants_json(argv)), 2, f"error: {e}")
    except SystemExit as e:              # --help, --version: printed, exit 0
        return e.code if isinstance(e.code, int) else 0
    _configure_logging(args)
    try:
        with outputs.session():      # bad input: no new output folder left behind
            result = args.func(args)
        if args.json:
            text = json.dumps(_jsonable(result))
        elif args.command == "run":
            from .app.main_run import table
            text = table(result)
        else:
            text = json.dumps(_jsonable(result), indent=2)
    except InputError as e:
        return _fail(args, 2, f"error: {e}")
    except RunError as e:
        return _fail(args, 1, f"run failed: {e}")
    except KeyboardInterrupt:
        return _fail(args, 130, "interrupted")
    except Exception as e:               # noqa: BLE001 - the contract: never a traceback
        if args.verbose:
            traceback.print_exc()
        hint = "" if args.verbose else " (--verbose shows the traceback)"
        return _fail(args, 1, f"internal error: {type(e).__name__}: {e}{hint}")
    print(text)
    return 0


def _wants_json(argv) -> bool:
    """--json among the arguments (or an abbreviation argparse would take for it)."""
    argv = argv[:argv.index("--")] if "--" in argv else argv
    return any(a.startswith("--j") and "--json".startswith(a) for a in argv)


def _configure_logging(args):
    """Log lines on stderr. The project's: WARNING with --quiet, DEBUG with --verbose, else
    INFO; other libraries' WARNING and above, their INFO too with --verbose (Dask's included:
    its config sets its loggers' levels, here and in the workers it spawns, hence the
    variable)."""
    level = (logging.WARNING if args.quiet else logging.DEBUG if args.verbose
             else logging.INFO)
    root = logging.getLogger()
    for h in [h for h in root.handlers if isinstance(h, _StderrHandler)]:
        root.removeHandler(h)       # main() called again in one process: one handler
    root.addHandler(_StderrHandler())
    root.setLevel(logging.INFO if args.verbose else logging.WARNING)
    logging.getLogger("yaw_drake").setLevel(level)
    if args.verbose:                # asked for: also where an earlier call set "warning"
        os.environ["DASK_LOGGING__DISTRIBUTED"] = "info"
    else:
        os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "warning")
        logging.getLogger("distributed").setLevel(logging.WARNING)


class _StderrHandler(logging.StreamHandler):
    """Log lines on whatever ``sys.stderr`` is when they are written, above any progress bar
    drawn (tqdm's, ``runtime.parallel``). The project's progress (its INFO lines) as plain
    lines, as a user reads them; anything else with its level and logger
    (``WARNING yaw_drake.model.measured: ...``)."""

    def __init__(self):
        super().__init__()
        self.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):
        pass

    def format(self, record):
        if record.levelno == logging.INFO and record.name.startswith("yaw_drake"):
            return record.getMessage()
        return super().format(record)

    def emit(self, record):
        bars = sys.modules.get("tqdm")      # not imported: no bar is drawn
        if bars is None:
            return super().emit(record)
        try:
            bars.tqdm.write(self.format(record), file=sys.stderr)
        except Exception:                   # noqa: BLE001 - logging's own contract
            self.handleError(record)


def _fail(args, code, message):
    """Report a failure: one line on stderr (and, under --json, one JSON object on stdout)."""
    message = " / ".join(ln.strip() for ln in str(message).splitlines() if ln.strip())
    print(message, file=sys.stderr, flush=True)
    if getattr(args, "json", False):
        print(json.dumps({"error": message, "exit_code": code}))
    return code


if __name__ == "__main__":
    sys.exit(main())
