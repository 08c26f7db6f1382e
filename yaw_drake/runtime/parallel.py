"""One way to run work in parallel, for every peer that does (doe, diagnose, the diagnosis suite
and calibration): ``Runner``, a context manager over Dask distributed.

* Where: a ``LocalCluster`` of ``workers`` single-threaded worker processes on this machine
  (default 2), started on first use only (a resumed study with nothing left to run starts
  none); a ``Client`` of the scheduler at ``scheduler`` (its workers need only ``pip install``
  of this package), connected at once, so that a scheduler that does not answer is bad input
  (exit 2, named) before anything is computed; this process (``workers=0``: the suite's
  records inside its workers, quick tests); or a ``client`` given (tests share one; not closed
  here).
* What: ``map(fn, items, label)`` is ``[fn(x) for x in items]`` in order; ``as_completed(fn,
  items, label)`` yields ``(i, fn(items[i]))`` as each lands, for a writer that stores each
  result at once; ``submit`` and ``completed`` for a caller that chains tasks (doe's reference
  twin). Task functions are pure and small, data in, data out. A task that raises raises in
  the driver, and the tasks still pending are cancelled.
* Retries: a task lost with its worker is run again elsewhere by the scheduler (a
  LocalCluster's nanny restarts the worker), up to ``distributed.scheduler.allowed-failures``
  (3) times; then its result is ``KilledWorker`` (doe writes that run ``lost`` and runs it again
  on the next invocation). ``retries`` (Dask's own, default 0) runs a task that raised again:
  the tasks here are deterministic, so a raise is a result (doe's ``failed`` row), not bad luck.
* Progress: a tqdm bar on stderr per stage (``Bar``), drawn only on a terminal, with
  ``progress=True`` and this package's logging at INFO or louder (not under ``--quiet``);
  otherwise, under the same two conditions, one INFO line at the stage's end.
* Shutdown: the client closed, then the cluster. Its workers' logs are silenced
  (``silence_logs``): at shutdown each worker's heartbeat fails with an ERROR line and a
  traceback, after every study; the driver reports lost and failed tasks itself.
"""
import logging
import sys
import time
from contextlib import closing

from tqdm import tqdm

from ..errors import InputError

CONNECT_TIMEOUT_S = 10       # s: a scheduler on a loaded machine still answers;
                             # a dead address fails

log = logging.getLogger(__name__)


# A worker's memory grew ~4-6 MB a run until commit 1c28cf8 (measured 2026-12-25 on the fleet
# study: each run's Drake diagram stayed alive, 4.7 GB after ~1,250 runs a worker; the causes
# and their fix: yaw_drake/engine/lifetime.py; now ~0.15 MB a run, docs/performance.md). These
# settings stay as a safety net. Dask's default pauses a worker at 80 % of its limit and waits
# for memory that may never come back: a long study then stops. Here a worker is never paused
# and its nanny restarts it at 95 % of a limit of at most WORKER_MEMORY_LIMIT (its in-flight
# run goes to another worker; a restart costs a few seconds). Workers started by hand take the
# same settings from DASK_DISTRIBUTED__WORKER__MEMORY__PAUSE=False and
# `dask worker --memory-limit 3GB` (docs/doe.md).
WORKER_MEMORY_LIMIT = 3 * 2 ** 30
WORKER_MEMORY_CONFIG = {"distributed.worker.memory.target": False,
                        "distributed.worker.memory.spill": False,
                        "distributed.worker.memory.pause": False,
                        "distributed.worker.memory.terminate": 0.95}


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
    import psutil
    limit = min(psutil.virtual_memory().total // workers, WORKER_MEMORY_LIMIT)
    import dask
    dask.config.set(WORKER_MEMORY_CONFIG)       # this process' nannies hand it to their workers
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.CRITICAL,
                           memory_limit=limit)
    # CRITICAL: a worker's own ERROR lines are its heartbeat failing while the cluster shuts
    # down (a traceback per worker after every study); the driver reports lost and failed runs
    return Client(cluster), cluster


class Runner:
    """Where tasks run, with progress and a clean shutdown (module doc)."""

    def __init__(self, scheduler: str = None, workers: int = 2, progress: bool = True,
                 client=None, retries: int = 0):
        self.scheduler, self.workers = scheduler, workers
        self.progress, self.retries = progress, retries
        self._client, self._cluster, self._own = client, None, False
        self.tasks = 0                   # tasks run so far
        if client is None and scheduler:
            self._connect()              # an unreachable scheduler is bad input: said first

    @property
    def in_process(self) -> bool:
        return self._client is None and not self.scheduler and self.workers == 0

    @property
    def client(self):
        """The Dask client, connected on first use; None in this process (``workers=0``)."""
        if self._client is None and not self.in_process:
            self._connect()
        return self._client

    def start(self):
        """Start the cluster (or connect) now, not at the first task; the client."""
        return self.client

    def _connect(self):
        if self.workers < 0 and not self.scheduler:
            raise InputError("--workers", f"must be >= 0 (0: in this process), "
                                          f"got {self.workers}")
        self._client, self._cluster = connect(self.workers, self.scheduler)
        self._own = True

    def bar(self, label: str, total: int, initial: int = 0, unit: str = "tasks") -> "Bar":
        return Bar(label, total, initial, unit, enabled=self.progress)

    @staticmethod
    def write(text: str):
        """A line on stderr, above a bar that is drawn."""
        tqdm.write(text, file=sys.stderr)

    def map(self, fn, items, label: str = "") -> list:
        """``[fn(x) for x in items]``, in parallel on a cluster, in order."""
        items = list(items)
        out = [None] * len(items)
        for i, result in self.as_completed(fn, items, label):
            out[i] = result
        return out

    def as_completed(self, fn, items, label: str = ""):
        """``(i, fn(items[i]))`` as each task lands (in order in this process)."""
        items = list(items)
        self.tasks += len(items)
        if not items:
            return
        with self.bar(label, len(items)) as bar:
            if self.client is None:
                for i, x in enumerate(items):
                    result = fn(x)
                    bar.update()
                    yield i, result
                return
            futures = self.client.map(fn, items, pure=False, retries=self.retries)
            index = {f.key: i for i, f in enumerate(futures)}
            with closing(self.completed(futures)) as landed:
                for f in landed:
                    result = f.result()
                    bar.update()
                    yield index[f.key], result

    def submit(self, fn, *args, key: str = None):
        """One task on the cluster (a future; another task may take it as an argument)."""
        client = self.client
        if client is None:
            raise ValueError("Runner.submit needs a cluster (workers >= 1 or a scheduler)")
        self.tasks += 1
        return client.submit(fn, *args, key=key, pure=False, retries=self.retries)

    def scatter(self, data):
        """``data`` on the cluster once, as a future every task can take."""
        return self.client.scatter(data)

    @staticmethod
    def completed(futures):
        """The futures as each finishes; those still pending when the caller stops (a task
        that raised, an interrupt) are cancelled as it is closed (``contextlib.closing``)."""
        from dask.distributed import as_completed
        futures = list(futures)
        try:
            yield from as_completed(futures)
        finally:
            for f in futures:
                if not f.done():
                    f.cancel()

    def close(self):
        """The client, then the cluster, if this runner started them."""
        client, cluster, own = self._client, self._cluster, self._own
        self._client = self._cluster = None
        self._own = False
        if own and client is not None:
            client.close()
        if own and cluster is not None:
            cluster.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Bar:
    """One stage's progress on stderr (module doc): a tqdm bar on a terminal, else one INFO
    line at its end. ``update(n, **counts)``: n more done, counts shown beside the bar."""

    def __init__(self, label: str, total: int, initial: int = 0, unit: str = "tasks",
                 enabled: bool = True):
        self.label, self.total, self.initial, self.n = label, total, initial, initial
        self.unit, self.counts = unit, {}
        self.enabled = enabled and log.isEnabledFor(logging.INFO)
        drawn = self.enabled and getattr(sys.stderr, "isatty", lambda: False)()
        self.t0 = time.perf_counter()
        self._tqdm = tqdm(total=total, initial=initial, desc=label, unit=unit, file=sys.stderr,
                          disable=not drawn, dynamic_ncols=True)

    def update(self, n: int = 1, **counts):
        self.n += n
        if counts:
            self.counts.update(counts)
            self._tqdm.set_postfix(self.counts, refresh=False)
        self._tqdm.update(n)

    def close(self, finished: bool = True):
        drawn = not self._tqdm.disable
        self._tqdm.close()
        if self.enabled and not drawn and finished:
            extra = "".join(f", {v} {k.replace('_', ' ')}" for k, v in self.counts.items())
            log.info("%s: %d/%d %s%s, %.1f s", self.label, self.n, self.total, self.unit, extra,
                     time.perf_counter() - self.t0)

    def __enter__(self):
        return self

    def __exit__(self, kind, *exc):
        self.close(finished=kind is None)
