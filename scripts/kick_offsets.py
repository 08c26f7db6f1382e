"""Where a chapter 5 kick run's offset sits: each linkage joint's position with and without the
nonlinearities, as rudder degrees through the rigid kinematics, and the stretch of the front and
summing rods against their half clearance (docs/chapter5.md, "Table 5.4's sensitivities").

    .venv/bin/python scripts/kick_offsets.py [--scenario ch5_kick] [--set KEY=VALUE ...]
        [--times 3.8 4 12 19.9]

A joint j at q_j (rad) is at q_j / g_j metres of pedal (g_j: LinkageGeometry.gains_per_pedal_m),
so its with-minus-without difference times the rigid rudder gain (deg per m of pedal) is the
rudder angle it would give alone; the step from one joint to the next is what the element
between them (a rod's clearance, a cable run's stretch) adds.
"""
import argparse
import logging

import numpy as np

from yaw_drake.model.config import load_scenario
from yaw_drake.model.kick import run_kick
from yaw_drake.units import DEG, INCH

JOINTS = ("pedal_pivot", "forward_quadrant_pivot", "aft_quadrant_pivot", "torque_tube_pivot",
          "rudder_hinge")


def offsets(result_with, result_without, geometry, t):
    """{joint: rudder-equivalent difference (deg)} and the two rods' stretches (m) at time t."""
    gains = geometry.gains_per_pedal_m()
    deg_per_m = gains["rudder_hinge"] / DEG

    def at(res, name):
        return float(np.interp(t, res.t, np.asarray(res[name])))

    diff = {j: (at(result_with, "q:" + j) - at(result_without, "q:" + j)) / gains[j] * deg_per_m
            for j in JOINTS}
    q = {j: at(result_with, "q:" + j) for j in JOINTS}
    front = geometry.pedal_rod_arm_m * q["pedal_pivot"] - geometry.forward_rod_radius_m * q[
        "forward_quadrant_pivot"]
    summing = geometry.aft_rod_radius_m * q["aft_quadrant_pivot"] - geometry.summing_lever_m * q[
        "torque_tube_pivot"]
    return diff, {"front_rod": front, "summing_rod": summing}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="ch5_kick")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--times", type=float, nargs="*", default=[3.8, 4.0, 12.0, 19.9])
    a = ap.parse_args()
    logging.basicConfig(level=logging.WARNING)
    sc = load_scenario(a.scenario, overrides=a.set)
    out = run_kick(sc)
    print(f"kick_objective_deg {out['responses']['kick_objective_deg']:.4f}, "
          f"offset_deg {out['responses']['offset_deg']:.4f}")
    for t in a.times:
        diff, rods = offsets(out["with_run"], out["without_run"], sc.linkage, t)
        steps = " ".join(f"{j.split('_')[0]} {v:+.4f}" for j, v in diff.items())
        print(f"t {t:5.1f} s  rudder-equivalent (deg): {steps}  | rod stretch (in): "
              + " ".join(f"{k} {v / INCH:+.5f}" for k, v in rods.items()))


if __name__ == "__main__":
    main()
