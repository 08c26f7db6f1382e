"""runtime.parallel.Runner, the one way every peer runs work in parallel: results in order in
this process and on a two-worker LocalCluster (one for the module), a task that raises reported
in the driver (not a hang), Dask's retries and the scheduler's for a worker that dies
mid-task, a shutdown that leaves no process behind, an unreachable scheduler refused as bad
input within the connect timeout, and progress only where someone watches."""
import logging
import os
import sys
import time

import cloudpickle
import psutil
import pytest

from yaw_drake.errors import InputError
from yaw_drake.runtime import parallel
from yaw_drake.runtime.parallel import Bar, Runner

# the tasks below travel to spawned workers by value (this module is not importable there)
cloudpickle.register_pickle_by_value(sys.modules[__name__])


def square(x):
    time.sleep(0.01 * (x % 3))          # finish out of order
    return x * x


def fail_on_three(x):
    if x == 3:
        raise ValueError("three is refused")
    return x


def raise_once(path):
    if not os.path.exists(path):
        open(path, "w").close()
        raise RuntimeError("first attempt fails")
    return "second attempt"


def die_once(path):
    """Kill this worker process the first time (as a crash or the OOM killer would)."""
    if not os.path.exists(path):
        with open(path, "w") as f:
            f.write(str(os.getpid()))
        os._exit(1)
    return os.getpid()


def dask_children():
    """This process' children that a cluster started (not multiprocessing's resource
    tracker, which the standard library keeps until the interpreter exits)."""
    return [p for p in psutil.Process().children(recursive=True)
            if "resource_tracker" not in " ".join(p.cmdline())]


@pytest.fixture(scope="module")
def runner():
    with Runner(workers=2, progress=False) as r:
        yield r


def test_in_process_map_in_order_and_error_raised():
    r = Runner(workers=0, progress=False)
    assert r.in_process and r.client is None
    assert r.map(square, range(7), "squares") == [x * x for x in range(7)]
    assert list(r.as_completed(square, [3, 4])) == [(0, 9), (1, 16)]
    with pytest.raises(ValueError, match="three is refused"):
        r.map(fail_on_three, range(5))
    assert r.map(square, []) == []
    r.close()
    assert not dask_children()          # nothing was started


def test_cluster_map_in_order_as_completed_every_index(runner):
    items = list(range(12))
    assert runner.map(square, items, "squares") == [x * x for x in items]
    seen = dict(runner.as_completed(square, items))
    assert seen == {i: x * x for i, x in enumerate(items)}


def test_cluster_task_that_raises_is_reported_not_a_hang(runner):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="three is refused"):
        runner.map(fail_on_three, range(6))
    assert time.perf_counter() - t0 < 30
    assert runner.map(square, [2]) == [4]        # the runner still serves


def test_dask_retries_rerun_a_task_that_raised(tmp_path, runner):
    with pytest.raises(RuntimeError, match="first attempt"):
        runner.map(raise_once, [str(tmp_path / "a")])          # retries=0: a raise is a result
    retrying = Runner(client=runner.client, progress=False, retries=1)
    assert retrying.map(raise_once, [str(tmp_path / "b")]) == ["second attempt"]
    retrying.close()
    assert runner.client.status == "running"     # a given client is not closed


def test_worker_killed_mid_task_the_task_runs_elsewhere(tmp_path, runner):
    out = runner.map(die_once, [str(tmp_path / "died")])
    died = int((tmp_path / "died").read_text())              # a worker did die in it
    assert not psutil.pid_exists(died)
    assert out[0] != died and out[0] in runner.client.run(os.getpid).values()


def test_shutdown_leaves_no_process_and_lazy_start():
    before = {p.pid for p in dask_children()}
    with Runner(workers=2, progress=False) as r:
        assert r._cluster is None                # nothing started before the first task
        assert r.map(square, [1, 2]) == [1, 4]
        started = [p for p in dask_children() if p.pid not in before]
        assert len(started) >= 2                 # the two worker processes
    gone, alive = psutil.wait_procs(started, timeout=30)
    assert not alive, f"left running: {[p.cmdline() for p in alive]}"


def test_unreachable_scheduler_is_input_error_quickly(monkeypatch):
    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT_S", 1)
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=r"--scheduler.*tcp://127.0.0.1:9"):
        Runner(scheduler="tcp://127.0.0.1:9")
    assert time.perf_counter() - t0 < 8
    with pytest.raises(InputError, match="--scheduler"):
        Runner(scheduler="nonsense://::")


def test_negative_workers_refused():
    with pytest.raises(InputError, match="--workers"):
        Runner(workers=-1).map(square, [1])


class Tty:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


@pytest.mark.parametrize("tty, level, progress, drawn, line", [
    (True, logging.INFO, True, True, False),
    (False, logging.INFO, True, False, True),          # a log file: one line at the end
    (True, logging.WARNING, True, False, False),       # --quiet
    (True, logging.INFO, False, False, False),         # progress=False
])
def test_bar_only_where_someone_watches(monkeypatch, caplog, tty, level, progress, drawn, line):
    stream = Tty(tty)
    monkeypatch.setattr(sys, "stderr", stream)
    caplog.set_level(level, logger="yaw_drake")
    with Bar("stage", 3, initial=1, unit="runs", enabled=progress) as bar:
        bar.update(failed=1)
        bar.update()
    assert ("3/3" in stream.text) == drawn
    logged = [r.getMessage() for r in caplog.records if r.name == parallel.__name__]
    assert logged == (["stage: 3/3 runs, 1 failed, " + logged[0].split(", ")[-1]] if line
                      else [])


def _memory_settings(dask_worker):
    import dask
    return (dask.config.get("distributed.worker.memory.pause"),
            dask.config.get("distributed.worker.memory.terminate"),
            dask_worker.memory_manager.memory_limit)


def test_local_workers_restart_rather_than_pause_on_memory(runner):
    """A worker whose memory grows run by run must be restarted by its nanny, never paused
    (a paused worker waits for memory that a leak never gives back: the study stops)."""
    settings = runner.client.run(_memory_settings)
    assert len(settings) == 2
    for pause, terminate, limit in settings.values():
        assert pause is False and terminate == 0.95
        assert 0 < limit <= parallel.WORKER_MEMORY_LIMIT
