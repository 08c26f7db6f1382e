"""The Monte Carlo benchmark (yaw_drake.doe.benchmark): a sampled study on N local Dask
workers, timed; prints wall time, runs per minute, steps and evaluations per run, and the
projected time of a 1,000-run study at the measured rate, as JSON.

Full size (the issue's target: 1,000 configurations of a 30 s flight, 2 workers, < 15 min):
    .venv/bin/python scripts/doe_monte_carlo_bench.py --out out/mc_bench
Scaled down, before the chapter 5 scenarios exist (issue 11):
    .venv/bin/python scripts/doe_monte_carlo_bench.py --samples 40 --stand-in kick_and_rest \
        --out out/mc_bench_40
It is a study like any other: rerunning the same command resumes (runs_computed_now 0).

The cost per run against the bench (issue 25: at most 1.5): run ``yaw-drake bench --json >
BENCH.json`` just before on the same machine, then ``--bench-json BENCH.json``: the output
gains ``bench_wall_s`` and ``ratio_to_bench`` = wall_per_run_per_worker_s (workers x 60 /
runs_per_minute) / the bench run's wall_s.
"""
import argparse
import json
import sys
from pathlib import Path

from yaw_drake.doe.benchmark import bench
from yaw_drake.errors import InputError, RunError
from yaw_drake.jsonable import jsonable


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--study", default="monte_carlo")
    ap.add_argument("--samples", type=int, default=None, help="override the design's samples")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds per run")
    ap.add_argument("--stand-in", default=None, metavar="SCENARIO",
                    help="run the study's factors on this scenario instead (before issue 11)")
    ap.add_argument("--out", default="out/mc_bench")
    ap.add_argument("--bench-json", default=None, metavar="FILE",
                    help="yaw-drake bench --json output: print the cost per run against it")
    a = ap.parse_args()
    try:
        bench_wall = _bench_wall(a.bench_json) if a.bench_json else None
        res = bench(a.study, a.samples, a.workers, a.out, a.stand_in, a.duration, a.scheduler)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except RunError as e:
        print(f"run failed: {e}", file=sys.stderr)
        return 1
    if bench_wall is not None:
        per_run = res["wall_per_run_per_worker_s"]
        res["bench_wall_s"] = bench_wall
        res["ratio_to_bench"] = per_run / bench_wall if per_run else None
    print(json.dumps(jsonable(res), indent=1))
    if bench_wall is not None and res["ratio_to_bench"]:
        print(f"wall per run per worker {res['wall_per_run_per_worker_s']:.3f} s / bench "
              f"wall_s {bench_wall:.3f} s = {res['ratio_to_bench']:.2f}", file=sys.stderr)
    return 0


def _bench_wall(path: str) -> float:
    """The bench run's wall_s from ``yaw-drake bench --json`` output."""
    try:
        return float(json.loads(Path(path).read_text())["wall_s"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise InputError(path, f"no bench wall_s ({e})") from None


if __name__ == "__main__":
    sys.exit(main())
