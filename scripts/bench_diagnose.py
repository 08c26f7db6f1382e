"""Benchmark: ``diagnose`` of one 60 s kick_and_rest record (issue 12: at most 3 minutes on the
2-core machine). Not a test: the wall time depends on the machine's load; the model runs and
derivative evaluations are reported beside it.

    python scripts/bench_diagnose.py [--hide EFFECT:...] [--seed S] [--out DIR] [--warm]

The record is written by synth (nuisance 2 %, noise 0.2 %); the diagnosis runs on a fresh
LocalCluster of 2 workers with the run cache off (``--warm`` keeps it: a second diagnosis of
the same maneuver's inputs reuses the baseline and reference runs). Compiled models come from
the numba cache (a first run on a fresh machine also compiles each structure once).
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hide", default="valve_friction:static_N=12")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--out", default="out/bench_diagnose")
    ap.add_argument("--warm", action="store_true", help="keep the run cache")
    ap.add_argument("--duration", type=float, default=None, help="record length (default 60 s)")
    a = ap.parse_args()
    if not a.warm:
        os.environ["YAW_DRAKE_RUN_CACHE"] = "off"
    from yaw_drake.diagnose.synth import synth
    from yaw_drake.diagnose.workflow import Options, diagnose
    from yaw_drake.runtime import outputs
    out = Path(a.out)
    t0 = time.perf_counter()
    rec, truth = synth("kick_and_rest", out / "kick_and_rest.csv", hides=[a.hide], seed=a.seed,
                       duration_s=a.duration)
    t_synth = time.perf_counter() - t0
    t1 = time.perf_counter()
    rep = diagnose([rec], out=out / "diagnosis", options=Options(workers=2))
    wall = time.perf_counter() - t1
    load = os.getloadavg()
    res = {"record": str(rec), "hidden": truth.to_json()["hidden"], "verdict": rep["verdict"],
           "named": [(e["key"], e["parameters"]) for e in rep["missing_effects"]],
           "diagnose_wall_s": wall, "budget_s": 180.0, "within_budget": wall <= 180.0,
           "model_runs": rep["cost"]["model_runs"], "synth_wall_s": t_synth,
           "load_average_1_5_15": load, "run_cache": "warm" if a.warm else "off"}
    outputs.write_text(out, "bench_diagnose.json", json.dumps(res, indent=1))
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    sys.exit(main())
