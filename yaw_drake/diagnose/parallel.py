"""Where the workflow's model runs go: a Dask cluster (a LocalCluster by default, or an existing
scheduler by address), or this process (``workers=0``), with a progress bar on stderr. A
scheduler that cannot be reached is bad input (``InputError`` naming the address, within
``runtime.parallel.CONNECT_TIMEOUT_S``), as for ``doe``.

Task functions are pure and small (``evaluate.run_job``, ``fitting.fit_candidate``): data in,
data out, the diagram built inside the worker.
"""
from __future__ import annotations

import logging
import sys
import time

from ..runtime.parallel import connect_scheduler


class Runner:
    def __init__(self, scheduler: str = None, workers: int = 2, progress: bool = True,
                 client=None):
        self.progress = progress
        self.client, self._own = client, False
        self.cluster = None
        self.tasks = 0
        if client is None and (scheduler or workers):
            from dask.distributed import Client, LocalCluster
            if scheduler:
                self.client = connect_scheduler(scheduler)
            else:
                self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                            processes=True, dashboard_address=":0",
                                            silence_logs=logging.ERROR)
                self.client = Client(self.cluster)
            self._own = True

    def map(self, fn, items, label: str = "") -> list:
        """``[fn(x) for x in items]``, in parallel when there is a cluster, in order."""
        items = list(items)
        self.tasks += len(items)
        if not items:
            return []
        bar = _Bar(label, len(items), self.progress)
        if self.client is None:
            out = []
            for x in items:
                out.append(fn(x))
                bar.step()
            bar.done()
            return out
        from dask.distributed import as_completed
        futures = self.client.map(fn, items, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        out = [None] * len(items)
        for f in as_completed(futures):
            out[index[f.key]] = f.result()
            bar.step()
        bar.done()
        return out

    def close(self):
        if self._own and self.client is not None:
            self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class _Bar:
    """A progress bar redrawn in place on a terminal; one line per stage otherwise."""

    def __init__(self, label, n, on):
        self.label, self.n, self.k, self.on = label, n, 0, on
        self.tty = on and sys.stderr.isatty()
        self.t0 = time.perf_counter()
        self._draw()

    def _draw(self):
        if not self.tty:
            return
        w = 24
        fill = int(w * self.k / self.n)
        sys.stderr.write(f"\r  {self.label:<28s} [{'#' * fill}{'.' * (w - fill)}] {self.k}/{self.n}"
                         f" {time.perf_counter() - self.t0:5.1f} s")
        sys.stderr.flush()

    def step(self):
        self.k += 1
        self._draw()

    def done(self):
        if self.tty:
            sys.stderr.write("\n")
        elif self.on:
            sys.stderr.write(f"  {self.label}: {self.n} runs, {time.perf_counter() - self.t0:.1f} s\n")
        sys.stderr.flush()
