"""``yaw-drake doe``: load a study, plan and check its runs, run what the store lacks on Dask,
consolidate, analyse and report. Everything about the input is checked before a cluster is
started or a file written, so bad input costs nothing already computed.
"""
import gc
from pathlib import Path

from ..runtime.parallel import Runner
from .execute import execute
from .fleet import run_fleet
from .plan import make_plan
from .report import write_report
from .store import Store
from .study import load_study


def run_study(study, out_dir, workers=2, scheduler=None, overrides=(), progress=True,
              retry_failed=False, report=True, client=None) -> dict:
    """Run (or resume) ``study`` (a name, a YAML path or a loaded ``Study``) into ``out_dir``.
    ``client``: an existing Dask client to use (tests share one); else ``scheduler`` or a
    LocalCluster of ``workers``. Returns the docs/interfaces.md summary."""
    study = load_study(study) if isinstance(study, (str, Path)) else study
    if study.fleet is not None:
        return _fleet(study, out_dir, workers, scheduler, overrides, progress, retry_failed,
                      client)
    plan = make_plan(study, overrides)
    gc.collect()     # free the checked scenarios (pydrake objects) here, in the main thread,
                     # not later in one of the Dask client's threads
    # an unreachable scheduler is bad input, said first; a LocalCluster starts on first use only
    # (a resumed study with nothing left to run starts none)
    with Runner(None if client is not None else scheduler, workers, progress, client) as runner:
        store = Store(out_dir)           # the folder is made by its first file (plan.json)
        store.clean_partial()
        store.save_plan(plan)
        stats = execute(plan, store, runner, retry_failed=retry_failed)
        rows = store.consolidate(plan)
        summary = {"study": study.name, "runs_total": len(plan.runs),
                   "runs_done": sum(r["status"] in ("done", "failed") for r in rows),
                   "runs_succeeded": sum(r["status"] == "done" for r in rows),
                   "runs_failed": sum(r["status"] == "failed" for r in rows),
                   "runs_lost": sum(r["status"] == "lost" for r in rows),
                   "runs_computed_now": stats["runs_computed_now"],
                   "reference_computed_now": stats["reference_computed_now"],
                   "wall_connect_s": stats.get("wall_connect_s", 0.0),
                   "wall_runs_s": stats.get("wall_runs_s", 0.0),
                   "results_path": str(store.results_path), "out": str(store.dir),
                   "design": plan.design.info}
        if report:
            summary["summary"] = write_report(plan, store, rows, runner)
        return summary


def _fleet(study, out_dir, workers, scheduler, overrides, progress, retry_failed, client):
    """A study with a ``fleet:`` block: its stages (``doe.fleet``), each a store under
    ``out_dir``; the summary's counts are over every stage's runs."""
    with Runner(None if client is not None else scheduler, workers, progress, client) as runner:
        s = run_fleet(study, out_dir, runner, overrides, retry_failed=retry_failed)
    stages = s["cost"]["stages"]
    return {"study": study.name, "runs_total": sum(t["runs"] for t in stages),
            "runs_done": sum(t["runs_succeeded"] + t["runs_failed"] for t in stages),
            "runs_succeeded": sum(t["runs_succeeded"] for t in stages),
            "runs_computed_now": s["cost"]["runs_computed_now"],
            "results_path": str(Path(out_dir) / "survey" / "results.parquet"),
            "out": str(out_dir), "summary": s}
