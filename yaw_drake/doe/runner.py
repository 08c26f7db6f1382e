"""``yaw-drake doe``: load a study, plan and check its runs, run what the store lacks on Dask,
consolidate, analyse and report. Everything about the input is checked before a cluster is
started or a file written, so bad input costs nothing already computed.
"""
import gc
import sys
from pathlib import Path

from .execute import connect, execute
from .plan import make_plan
from .report import write_report
from .store import Store
from .study import load_study


class _Clients:
    """The Dask client, started on first use only (a resumed study with nothing left to run
    starts no cluster), closed at the end."""

    def __init__(self, workers, scheduler):
        self.workers, self.scheduler = workers, scheduler
        self.client = self.cluster = None
        self.given = False

    def __call__(self):
        if self.client is None:
            self.client, self.cluster = connect(self.workers, self.scheduler)
        return self.client

    def close(self):
        if self.client is not None and not self.given:
            self.client.close()
            if self.cluster is not None:
                self.cluster.close()


def run_study(study, out_dir, workers=2, scheduler=None, overrides=(), progress=True,
              retry_failed=False, report=True, client=None) -> dict:
    """Run (or resume) ``study`` (a name, a YAML path or a loaded ``Study``) into ``out_dir``.
    ``client``: an existing Dask client to use (tests share one); else ``scheduler`` or a
    LocalCluster of ``workers``. Returns the docs/interfaces.md summary."""
    study = load_study(study) if isinstance(study, (str, Path)) else study
    plan = make_plan(study, overrides)
    gc.collect()     # free the checked scenarios (pydrake objects) here, in the main thread,
                     # not later in one of the Dask client's threads
    if scheduler:                        # an unreachable scheduler is bad input: say so first
        clients = _Clients(workers, scheduler)
        clients()
    else:
        clients = _Clients(workers, None)
    if client is not None:
        clients.client, clients.given = client, True
    store = Store(out_dir)               # the folder is made by its first file (plan.json)
    store.clean_partial()
    store.save_plan(plan)
    try:
        stats = execute(plan, store, clients, progress=progress, retry_failed=retry_failed)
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
            summary["summary"] = write_report(plan, store, rows, clients, progress=progress)
        return summary
    finally:
        clients.close()


def log(msg):
    print(msg, file=sys.stderr, flush=True)
