"""CPU cost of a study's runs in one process: N runs of one scenario that differ only in
parameter values (as a Dask worker of a Monte Carlo runs them), each run's CPU time split
into its build (diagram, flattening, code, tapes) and its integration, with steps and
derivative evaluations. CPU time, not wall: a loaded machine's wall time lies.

    PYTHONPATH=$PWD python scripts/run_sequence_cost.py [N] [duration_s] [scenario]

Defaults: 10 runs of ch5_kick_closed_loop over 30 s; run 0 at the scenario's values, runs 1..N-1
with the front rod-end clearance, the pedal's static friction ratio, the cable pretension and
the feel unit's damping drawn at random (seed 0) around them."""
import sys
import time

import numpy as np

from yaw_drake.model import config, simulate


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    duration = float(sys.argv[2]) if len(sys.argv) > 2 else 30.0
    name = sys.argv[3] if len(sys.argv) > 3 else "ch5_kick_closed_loop"
    rng = np.random.default_rng(0)
    rows = []
    for i in range(n):
        ov = [f"simulation.duration_s={duration}"]
        if i:
            ov += [f"rods.front.clearance_m={1.3208e-4 * rng.uniform(0.5, 1.5):.6g}",
                   f"friction.pedal.mu_static={rng.uniform(1.1, 1.5):.4g}",
                   f"cables.pretension_N={rng.uniform(300, 600):.4g}",
                   f"feel.damping_N_s_per_m={rng.uniform(150.0, 300.0):.4g}"]
        c0 = time.process_time()
        res = simulate.run(config.load_scenario(name, overrides=ov))
        cpu = time.process_time() - c0
        integ = res.statistics.get("cpu_s", float("nan"))
        rows.append((cpu, integ, res.steps, res.derivative_evals))
        print(f"run {i}: cpu {cpu:6.2f} s (integration {integ:5.2f} s, the rest {cpu - integ:5.2f}"
              f" s)  steps {res.steps}  evaluations {res.derivative_evals}", flush=True)
    if n > 1:
        later = np.array(rows[1:])
        print(f"runs 1-{n - 1}: mean cpu {later[:, 0].mean():.2f} s, integration "
              f"{later[:, 1].mean():.2f} s, the rest {(later[:, 0] - later[:, 1]).mean():.2f} s; "
              f"{later[:, 2].mean():.0f} steps, {later[:, 3].mean():.0f} evaluations")


if __name__ == "__main__":
    main()
