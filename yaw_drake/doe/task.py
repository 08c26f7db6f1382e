"""What a Dask worker runs: pure functions of plain data (the run's scenario as YAML text, the
response specs, the shared reference run as arrays), returning plain data.

``run_task`` never raises for a run that fails: an integrator that gives up (``RunError``) or
any other error in the run is a row with ``status: failed`` and its message, so the study goes
on. An ``InputError`` (a response asking for a signal the run does not have, say) is the
study's mistake, not the run's: its row says ``status: input_error`` and the driver stops.
"""
import os
import socket
import time
import traceback

import dask
import numpy as np

from ..errors import InputError, RunError
from .energy import energy_breakdown
from .payload import check_finite, payload_of, scenario_of
from .protocols import reference_function, run_function
from .responses import ResponseSpec, compute

# Dask's workers sample every task thread's stack every 10 ms for the dashboard's profile
# (``distributed.worker.profile``); a run walks its expression DAG by deep recursion, and the
# sampling cost a Monte Carlo run ~0.1 s of CPU (0.48 -> 0.38 s a run, docs/performance.md).
# Off for the workers of a LocalCluster started from a process that imported this (the
# driver: its Nannies hand their workers its config), unless the environment says otherwise;
# workers started separately take DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False.
if "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED" not in os.environ:
    dask.config.set({"distributed.worker.profile.enabled": False})


def reference_task(task: dict) -> dict:
    """The study's shared reference (``protocols``: the twin's run, and for the two-step replay
    step 1's recording). Raises ``RunError`` if it fails."""
    out = reference_function(task.get("protocol", "simulate"))(task)
    out["hash"] = task.get("hash", "")
    return out


def _worker_name():
    return f"{socket.gethostname()}:{os.getpid()}"


def _run(task, reference):
    """(run, reference run) of one task under its protocol; its own reference if it has one."""
    protocol = task.get("protocol", "simulate")
    own = task.get("own_reference")
    if own:
        reference = reference_task({**own, "protocol": protocol, "where": task.get("where")})
    sc = scenario_of(task["scenario_yaml"], "", task.get("where", "run"))
    res, ref = run_function(protocol)(sc, reference)
    check_finite(res)
    return res, ref


def run_task(task: dict, reference: dict = None) -> dict:
    """One run of a study: simulate, compute the responses, return the row."""
    row = {"run_id": task["run_id"], "hash": task["hash"], "status": "done", "message": "",
           "worker": _worker_name(), "started_unix": time.time()}
    cpu0 = time.process_time()
    specs = [ResponseSpec(**r) for r in task["responses"]]
    try:
        res, ref = _run(task, reference)
        row.update(steps=int(res.steps), derivative_evals=int(res.derivative_evals),
                   wall_s=float(res.wall_s), build_s=float(res.build_s),
                   duration_s=float(res.t[-1]))
        for spec in specs:
            row.update(compute(spec, res, ref if spec.needs_reference else None))
    except InputError as e:
        row.update(status="input_error", message=f"{e.where}: {e.what}")
    except RunError as e:
        row.update(status="failed", message=str(e))
    except Exception as e:          # noqa: BLE001 - any error of one run must not stop the study
        last = traceback.extract_tb(e.__traceback__)[-1]
        row.update(status="failed", message=f"{type(e).__name__}: {e} "
                   f"({os.path.basename(last.filename)}:{last.lineno})")
    for spec in specs:
        for c in spec.columns:
            row.setdefault(c, None)
    row["finished_unix"] = time.time()
    row["cpu_s"] = time.process_time() - cpu0      # this process's CPU: build, run, responses
    return row


def history_task(task: dict, reference: dict = None) -> dict:
    """A run again with everything for its plots: its payload, the reference's rudder on the same
    times, and the linkage energy breakdown (``doe.energy``)."""
    res, ref = _run(task, reference)
    payload = payload_of(res, task)
    payload["energy"] = energy_breakdown(res)
    if ref is not None:
        payload["reference_rudder_deg"] = np.interp(res.t, ref.t, ref["rudder_deg"])
    return payload
