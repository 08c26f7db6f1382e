"""Yaw damper on/off study in the closed loop: doublet, pedal kick and sustained pedal input in
the cruise and yaw-kick flight cases; Dutch roll from the linearized closed loop and from the
simulated response; root locus over the yaw-damper gain. Plots and summary.json in --out."""
import argparse
import json
import logging

from yaw_drake.studies.yaw_damper import run_study


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/yaw_damper_study")
    args = ap.parse_args()
    logging.basicConfig(format="%(message)s")           # the study's progress on stderr
    logging.getLogger("yaw_drake").setLevel(logging.INFO)
    summary = run_study(args.out)
    for case, e in summary["cases"].items():
        for yd in ("off", "on"):
            lin = e[yd]["linearized"]
            print(f"{case:9s} yaw damper {yd:3s}: zeta {lin['zeta']:.3f}, "
                  f"wn {lin['wn_radps']:.3f} rad/s")
    print(json.dumps({"out": args.out}))


if __name__ == "__main__":
    main()
