"""Dask distributed for every peer that runs work in parallel (doe, diagnose, the diagnosis
suite and calibration): a ``LocalCluster`` of single-threaded worker processes on this machine
by default, or a ``Client`` of a scheduler at an address (its workers need only ``pip install``
of this package). A scheduler that does not answer is bad input (exit 2), named.
"""
import logging

from ..errors import InputError

CONNECT_TIMEOUT_S = 10       # s: a scheduler on a loaded machine still answers; a dead address fails


def connect_scheduler(address: str):
    """A client of the Dask scheduler at ``address``; one that does not answer within
    ``CONNECT_TIMEOUT_S`` (or a malformed address) is bad input, named."""
    from dask.distributed import Client
    try:
        return Client(address, timeout=f"{CONNECT_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError, TypeError) as e:
        first = (str(e).strip().splitlines() or [type(e).__name__])[0]
        raise InputError("--scheduler", f"no Dask scheduler reachable at {address!r} "
                         f"({first})") from None


def connect(workers: int = 2, scheduler: str = None):
    """(client, cluster): cluster is None for an existing scheduler."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        return connect_scheduler(scheduler), None
    if workers < 1:
        raise InputError("--workers", f"must be >= 1, got {workers}")
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.CRITICAL)
    # CRITICAL: a worker's own ERROR lines are its heartbeat failing while the cluster shuts
    # down (a traceback per worker after every study); the driver reports lost and failed runs
    return Client(cluster), cluster
