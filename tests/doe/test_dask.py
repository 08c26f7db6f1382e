"""The machinery through a real two-worker Dask LocalCluster (one for the session): a tiny
design on a short horizon runs, records an integrator failure and goes on, resumes without
recomputing, survives a worker killed mid-run, and rejects bad input without touching what is
already computed."""
import json
import os
import signal
import threading
import time

import pyarrow.parquet as pq
import pytest

from yaw_drake import cli
from yaw_drake.doe.runner import run_study
# pytest fixtures from the helpers module. Ruff reads a test's parameter of the same name as
# a redefinition of this unused import (F811), hence the noqa on those tests.
from .doe_helpers import tiny, dask_client  # noqa: F401 (fixtures)


def rows_of(out):
    return pq.read_table(out / "results.parquet").to_pylist()


def run_files(out):
    """The finished runs' files (not the folder's manifest of runtime.outputs)."""
    return sorted((out / "runs").glob("run_*.parquet"))


def snapshot(out):
    return {p.name: p.stat().st_mtime_ns for p in sorted((out / "runs").iterdir())} | {
        "results.parquet": (out / "results.parquet").stat().st_mtime_ns}


def test_tiny_design_failure_recorded_and_resume(tmp_path, tiny, dask_client):  # noqa: F811
    study = tiny(tmp_path / "tiny.yaml", duration=0.3, failing=True)
    out = tmp_path / "out"
    s = run_study(str(study), out, client=dask_client, progress=False)
    assert s["runs_total"] == 4 and s["runs_done"] == 4 and s["runs_computed_now"] == 4
    assert s["reference_computed_now"] and s["runs_failed"] == 2 and s["runs_succeeded"] == 2
    rows = rows_of(out)
    assert sorted(r["run_id"] for r in rows) == [1, 2, 3, 4]
    failed = [r for r in rows if r["status"] == "failed"]
    assert {r["run_id"] for r in failed} == {2, 4}            # the explicit-Euler level
    assert all("non-finite linkage state" in r["message"] for r in failed)
    assert all(r["max_abs_difference_rudder_deg"] is None for r in failed)
    done = {r["run_id"]: r for r in rows if r["status"] == "done"}
    # more clearance, more difference from the rigid twin
    assert done[3]["max_abs_difference_rudder_deg"] > done[1]["max_abs_difference_rudder_deg"] > 0
    assert "clearance_m: 0.00026" in done[3]["scenario_yaml"] and done[3]["steps"] > 0
    summary = s["summary"]
    assert summary["kick_deg_max"] == pytest.approx(done[3]["max_abs_difference_rudder_deg"])
    # every run at the integrator's second level failed: its effect cannot be estimated
    assert set(summary["main_effects"]) == {"summing_clearance"}
    assert summary["effects"]["not_estimable"] == ["integrator"]
    assert (out / "pareto.png").is_file() and (out / "worst_run_energy.png").is_file()
    assert json.loads((out / "summary.json").read_text())["worst_run"]["run_id"] == 3
    assert len(summary["failures"]) == 2
    before = snapshot(out)
    again = run_study(str(study), out, client=dask_client, progress=False)
    assert again["runs_computed_now"] == 0 and not again["reference_computed_now"]
    assert again["summary"]["kick_deg_max"] == summary["kick_deg_max"]
    assert {k: v for k, v in snapshot(out).items() if k != "results.parquet"} == \
        {k: v for k, v in before.items() if k != "results.parquet"}
    retried = run_study(str(study), out, client=dask_client, progress=False, retry_failed=True,
                        report=False)
    assert retried["runs_computed_now"] == 2 and retried["runs_failed"] == 2


def test_worker_killed_mid_run_is_retried(tmp_path, tiny, dask_client):  # noqa: F811
    study = tiny(tmp_path / "tiny.yaml", duration=4.0, levels3=True)     # 8 runs, ~1-2 s each
    out = tmp_path / "out"
    result = {}
    th = threading.Thread(target=lambda: result.update(
        run_study(str(study), out, client=dask_client, progress=False, report=False)))
    th.start()
    killed = None
    deadline = time.time() + 240
    while killed is None and time.time() < deadline and th.is_alive():
        for addr, keys in dask_client.processing().items():
            runs = [k for k in keys if "-reference-" not in str(k) and str(k).startswith("doe-")]
            if runs and len(run_files(out)) >= 1:
                pid = dask_client.run(os.getpid, workers=[addr])[addr]
                os.kill(pid, signal.SIGKILL)
                killed = (pid, str(runs[0]))
                break
        time.sleep(0.05)
    th.join(timeout=300)
    assert killed is not None, "no run seen processing"
    assert result["runs_total"] == 8 and result["runs_done"] == 8
    rows = rows_of(out)
    assert sorted(r["run_id"] for r in rows) == list(range(1, 9))   # every run exactly once
    assert all(r["status"] == "done" for r in rows)
    run_id = int(killed[1].split("-")[-2])
    retried = next(r for r in rows if r["run_id"] == run_id)
    assert not retried["worker"].endswith(f":{killed[0]}")           # finished elsewhere
    assert len(run_files(out)) == 8


def test_bad_input_exits_2_and_keeps_the_store(tmp_path, tiny, dask_client, capsys):  # noqa: F811
    study = tiny(tmp_path / "tiny.yaml", duration=0.3)
    out = tmp_path / "out"
    run_study(str(study), out, client=dask_client, progress=False, report=False)
    before = snapshot(out)
    bad_level = tmp_path / "bad_level.yaml"
    bad_level.write_text(study.read_text().replace("levels: [150.0, 300.0]",
                                                   "levels: [150.0, -1.0]"))
    bad_path = tmp_path / "bad_path.yaml"
    bad_path.write_text(study.read_text().replace("feel.damping_N_s_per_m", "feel.damping"))
    bad_range = tmp_path / "bad_range.yaml"
    bad_range.write_text(study.read_text().replace("{type: full_factorial}",
                                                   "{type: latin_hypercube, samples: 3}")
                         .replace("levels: [2.0e-5, 2.6e-4]", "range: [3.0e-4, 2.0e-5]")
                         .replace("levels: [150.0, 300.0]", "range: [150.0, 300.0]"))
    cases = [(str(bad_level), []), (str(bad_path), []), (str(bad_range), []),
             (str(study), ["--scheduler", "tcp://127.0.0.1:9"])]
    for path, extra in cases:
        code = cli.main(["doe", "--study", path, "--out", str(out), "--json"] + extra)
        captured = capsys.readouterr()
        assert code == 2, captured
        err = captured.err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: ")
        assert json.loads(captured.out)["exit_code"] == 2
    assert snapshot(out) == before
    assert len(rows_of(out)) == 4
