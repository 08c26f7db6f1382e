"""Running a study's runs on Dask distributed, resumably.

``execute(plan, store, runner)``: the runs the store does not hold yet, on the
``runtime.parallel.Runner`` (a ``LocalCluster`` of single-threaded worker processes on this
machine, or the scheduler at an address; its workers need ``yaw_drake`` importable), as in
Dask's own examples: one pure task per run (``task.run_task``), ``as_completed`` in the driver,
each finished run written to the store as it lands, a progress bar on stderr.

* The reference twin is one task whose result every run task takes as an argument: computed
  once per study (or read back from the store on a resumed study) and shipped to each worker
  once. Until it is done the other workers wait (one run's time at the start).
* A worker that dies takes only the run it had: the scheduler re-runs it elsewhere (a
  LocalCluster's nanny restarts the worker); a run whose workers keep dying
  (``distributed.scheduler.allowed-failures``, 3) is written as ``lost`` and retried on the
  next invocation.
* A run whose integrator fails is a ``failed`` row with its message; the study goes on.
"""
import time
import uuid
from contextlib import closing

from ..errors import InputError, RunError
from .task import reference_task, run_task


def run_row(plan, run, computed: dict) -> dict:
    """The store's row of one run: its configuration (factor values and coded levels, the full
    scenario), what the worker computed (status, message, responses, cost)."""
    row = {"study": plan.study.name, "run_id": run.run_id, "hash": run.hash}
    for f in plan.study.factors:
        v = run.values[f.name]
        row[f.name] = v if isinstance(v, (int, float)) and not isinstance(v, bool) else repr(v)
        row[f"coded_{f.name}"] = run.coded[f.name]
    row.update(computed)
    row["scenario_yaml"] = run.scenario_yaml
    return row


def _lost(run, err) -> dict:
    return {"run_id": run.run_id, "hash": run.hash, "status": "lost",
            "message": f"its workers kept dying ({type(err).__name__}: {err}); retried next time"}


def execute(plan, store, runner, retry_failed=False) -> dict:
    """Run what the store does not hold; return counts. ``runner``: a ``runtime.parallel.Runner``
    (its cluster is started only if there is something to run)."""
    from distributed.scheduler import KilledWorker
    done = store.finished(plan, retry_failed)
    todo = [r for r in plan.runs if r.run_id not in done]
    stats = {"runs_total": len(plan.runs), "runs_already_done": len(done),
             "runs_computed_now": 0, "runs_failed_now": 0, "reference_computed_now": False}
    if not todo:
        return stats
    if runner.in_process:        # the runs take the reference twin's task: they need a cluster
        raise InputError("--workers", f"must be >= 1, got {runner.workers}")
    wall0 = time.perf_counter()
    runner.start()
    stats["wall_connect_s"] = time.perf_counter() - wall0
    wall0 = time.perf_counter()
    token = uuid.uuid4().hex[:8]
    name = plan.study.name
    ref_future, computing_ref = None, False
    if plan.reference is not None and not plan.reference.per_run:
        payload = store.load_reference(plan.reference.hash)
        if payload is None:
            ref_future = runner.submit(reference_task, plan.reference_task(),
                                       key=f"doe-{name}-reference-{token}")
            computing_ref = True
        else:
            ref_future = runner.scatter(payload)
    futures = {}
    for run in todo:
        f = runner.submit(run_task, plan.task(run), ref_future,
                          key=f"doe-{name}-{run.run_id:05d}-{token}")
        futures[f] = run
    pending = list(futures) + ([ref_future] if computing_ref else [])
    with runner.bar(f"doe {name}", len(plan.runs), len(done), unit="runs") as bar, \
            closing(runner.completed(pending)) as landed:
        for fut in landed:
            if computing_ref and fut is ref_future:
                _reference_done(fut, store)
                stats["reference_computed_now"] = True
                continue
            run = futures.pop(fut)
            try:
                computed = fut.result()
            except KilledWorker as e:
                computed = _lost(run, e)
            except Exception as e:       # noqa: BLE001
                if ref_future is not None and ref_future.status == "error":
                    _reference_done(ref_future, store)      # raises the reference's failure
                computed = {"run_id": run.run_id, "hash": run.hash, "status": "failed",
                            "message": f"{type(e).__name__}: {e}"}
            if computed.get("status") == "input_error":
                raise InputError(f"{plan.study.where}: responses", computed["message"])
            store.write_run(run_row(plan, run, computed))
            stats["runs_computed_now"] += 1
            stats["runs_failed_now"] += computed.get("status") != "done"
            bar.update(not_done=stats["runs_failed_now"])
            fut.release()
    stats["wall_runs_s"] = time.perf_counter() - wall0
    return stats


def _reference_done(fut, store):
    try:
        payload = fut.result()
    except RunError as e:
        raise RunError(f"the reference twin failed, no run can be compared with it: {e}") from None
    store.save_reference(payload)
    return payload
