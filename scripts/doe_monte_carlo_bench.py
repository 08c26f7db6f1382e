"""The Monte Carlo benchmark (yaw_drake.doe.benchmark): a sampled study on N local Dask
workers, timed; prints wall time, runs per minute, steps and evaluations per run, and the
projected time of a 1,000-run study at the measured rate, as JSON.

Full size (the issue's target: 1,000 configurations of a 30 s flight, 2 workers, < 15 min):
    .venv/bin/python scripts/doe_monte_carlo_bench.py --out out/mc_bench
Scaled down, before the chapter 5 scenarios exist (issue 11):
    .venv/bin/python scripts/doe_monte_carlo_bench.py --samples 40 --stand-in kick_and_rest \
        --out out/mc_bench_40
It is a study like any other: rerunning the same command resumes (runs_computed_now 0).
"""
import argparse
import json
import sys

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
    a = ap.parse_args()
    try:
        res = bench(a.study, a.samples, a.workers, a.out, a.stand_in, a.duration, a.scheduler)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except RunError as e:
        print(f"run failed: {e}", file=sys.stderr)
        return 1
    print(json.dumps(jsonable(res), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
