"""Running a study's runs on Dask distributed, resumably.

``runtime.parallel.connect(workers, scheduler)``: a ``LocalCluster`` of ``workers`` single-threaded worker
processes on this machine, or a ``Client`` of the scheduler at ``scheduler`` (unchanged; its
workers need ``yaw_drake`` importable). ``execute(plan, store, client)``: the runs the store
does not hold yet, as in Dask's own examples: one pure task per run (``task.run_task``),
``as_completed`` in the driver, each finished run written to the store as it lands.

* The reference twin is one task whose result every run task takes as an argument: computed
  once per study (or read back from the store on a resumed study) and shipped to each worker
  once. Until it is done the other workers wait (one run's time at the start).
* A worker that dies takes only the run it had: the scheduler re-runs it elsewhere (a
  LocalCluster's nanny restarts the worker); a run whose workers keep dying
  (``distributed.scheduler.allowed-failures``, 3) is written as ``lost`` and retried on the
  next invocation.
* A run whose integrator fails is a ``failed`` row with its message; the study goes on.
"""
import sys
import time
import uuid

from ..errors import InputError, RunError
from ..runtime.parallel import connect  # noqa: F401 - doe.runner imports it from here
from .task import reference_task, run_task

class Progress:
    """A progress bar on stderr: rewritten in place on a terminal, a line every few seconds
    (and at the end) otherwise."""

    def __init__(self, name, total, already, enabled=True, stream=None, every_s=5.0):
        self.name, self.total, self.done, self.failed = name, total, already, 0
        self.already = already
        self.enabled, self.stream = enabled, stream or sys.stderr
        self.t0, self.last, self.every_s = time.time(), 0.0, every_s
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.show(force=True)

    def update(self, status):
        self.done += 1
        self.failed += status != "done"
        self.show(force=self.done == self.total)

    def show(self, force=False):
        if not self.enabled:
            return
        now = time.time()
        if not (force or self.tty or now - self.last >= self.every_s):
            return
        self.last = now
        width = 30
        fill = int(width * self.done / max(self.total, 1))
        elapsed = now - self.t0
        new = self.done - self.already
        left = (self.total - self.done) * elapsed / new if new else float("nan")
        eta = f", ~{_mmss(left)} left" if new and self.done < self.total else ""
        line = (f"doe {self.name}: [{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total}"
                f" runs ({self.failed} not done) {_mmss(elapsed)} elapsed{eta}")
        if self.tty:
            self.stream.write("\r" + line + ("\n" if self.done == self.total else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def _mmss(s):
    return f"{int(s // 60)}:{int(s % 60):02d}" if s == s else "?"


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


def execute(plan, store, client_factory, progress=True, retry_failed=False) -> dict:
    """Run what the store does not hold; return counts. ``client_factory()`` gives the Dask
    client (called only if there is something to run)."""
    from dask.distributed import as_completed
    from distributed.scheduler import KilledWorker
    done = store.finished(plan, retry_failed)
    todo = [r for r in plan.runs if r.run_id not in done]
    stats = {"runs_total": len(plan.runs), "runs_already_done": len(done),
             "runs_computed_now": 0, "runs_failed_now": 0, "reference_computed_now": False}
    if not todo:
        return stats
    wall0 = time.perf_counter()
    client = client_factory()
    stats["wall_connect_s"] = time.perf_counter() - wall0
    wall0 = time.perf_counter()
    token = uuid.uuid4().hex[:8]
    name = plan.study.name
    ref_future, computing_ref = None, False
    if plan.reference is not None and not plan.reference.per_run:
        payload = store.load_reference(plan.reference.hash)
        if payload is None:
            ref_future = client.submit(reference_task, plan.reference_task(), pure=False,
                                       key=f"doe-{name}-reference-{token}")
            computing_ref = True
        else:
            ref_future = client.scatter(payload)
    futures = {}
    for run in todo:
        f = client.submit(run_task, plan.task(run), ref_future, pure=False,
                          key=f"doe-{name}-{run.run_id:05d}-{token}")
        futures[f] = run
    bar = Progress(name, len(plan.runs), len(done), enabled=progress)
    pending = list(futures) + ([ref_future] if computing_ref else [])
    try:
        for fut in as_completed(pending):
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
            bar.update(computed.get("status"))
            fut.release()
    finally:
        for f in futures:
            f.cancel()
    stats["wall_runs_s"] = time.perf_counter() - wall0
    return stats


def _reference_done(fut, store):
    try:
        payload = fut.result()
    except RunError as e:
        raise RunError(f"the reference twin failed, no run can be compared with it: {e}") from None
    store.save_reference(payload)
    return payload
