"""``yaw-drake doe`` (``command``) and ``make run``'s part of it (``run_for_make``)."""
from pathlib import Path

from .compare import compare
from .runner import run_study
from .screening import screen


def command(args) -> dict:
    """``yaw-drake doe``: one study (``--study``), two side by side (``--compare A B``), or one on
    the simplified plant beside the full linkage (``--screen``, ``doe.screening``)."""
    common = dict(workers=args.workers, scheduler=args.scheduler, overrides=args.set,
                  progress=True, retry_failed=args.retry_failed)
    out = Path(args.out)
    if getattr(args, "screen", False):
        return screen(args.study, out, **common)
    if args.compare:
        a, b = args.compare
        sa = run_study(a, out / Path(a).stem, **common)
        sb = run_study(b, out / Path(b).stem, **common)
        res = compare(out / Path(a).stem, out / Path(b).stem,
                      out / f"compare_{Path(a).stem}_vs_{Path(b).stem}")
        return {"studies": [sa, sb], "compare": res}
    return run_study(args.study, out, **common)


def run_for_make(out_dir, workers=2) -> dict:
    """``make run``'s part (for ``cli.cmd_run``): the small ``demo`` study (4 runs, a short
    closed-loop horizon) into ``out_dir/doe_demo`` with its plots; resumes like any study."""
    s = run_study("demo", Path(out_dir) / "doe_demo", workers=workers)
    return {k: s[k] for k in ("study", "runs_total", "runs_done", "runs_computed_now",
                              "results_path")} | {
        "plots": s["summary"]["plots"],
        **{k: s["summary"].get(k) for k in ("objective", "kick_deg_min", "kick_deg_max")}}
