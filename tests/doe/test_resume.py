"""Resume after the driver is killed: ``kill -9`` of ``yaw-drake doe`` half way, its worker
processes go with it, and the same command again finishes with every run exactly once, the
runs written before the kill untouched."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
# pytest fixtures from the helpers module. Ruff reads a test's parameter of the same name as
# a redefinition of this unused import (F811), hence the noqa on those tests.
from .doe_helpers import tiny  # noqa: F401 (fixtures)

ROOT = Path(__file__).resolve().parents[2]


def command(study, out):
    return [sys.executable, "-m", "yaw_drake", "doe", "--study", str(study), "--out", str(out),
            "--workers", "2", "--json"]


def finished_files(out):
    d = out / "runs"
    return {p.name: p.stat().st_mtime_ns for p in d.glob("run_*.parquet")} if d.is_dir() else {}


@pytest.mark.slow
def test_driver_killed_half_way_resumes_every_run_exactly_once(tmp_path, tiny):  # noqa: F811
    # 8 runs of 12 s simulated each; killed as soon as the first is written (on a quick machine
    # with the compiled models cached, 4 s runs once all finished between the 3rd and the kill)
    study = tiny(tmp_path / "tiny.yaml", duration=12.0, levels3=True)
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    driver = subprocess.Popen(command(study, out), cwd=ROOT, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL)
    proc = psutil.Process(driver.pid)
    deadline = time.time() + 300
    children = []
    while not finished_files(out) and time.time() < deadline and driver.poll() is None:
        children = proc.children(recursive=True) or children
        time.sleep(0.02)
    assert driver.poll() is None, "the study finished before it could be killed"
    children = proc.children(recursive=True) or children      # the workers, as at the kill
    os.kill(driver.pid, signal.SIGKILL)
    driver.wait()
    gone, alive = psutil.wait_procs(children, timeout=60)
    for p in alive:
        p.kill()
    assert not alive, f"worker processes outlived the driver: {[p.pid for p in alive]}"
    before = finished_files(out)
    assert 1 <= len(before) < 8
    done = subprocess.run(command(study, out), cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    s = json.loads(done.stdout)
    assert s["runs_total"] == 8 and s["runs_done"] == 8
    assert s["runs_computed_now"] == 8 - len(before)
    after = finished_files(out)
    assert len(after) == 8
    assert all(after[name] == mtime for name, mtime in before.items())   # not recomputed
    import pyarrow.parquet as pq
    ids = [r["run_id"] for r in pq.read_table(out / "results.parquet").to_pylist()]
    assert sorted(ids) == list(range(1, 9))
