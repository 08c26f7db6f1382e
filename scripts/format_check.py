"""The format check of docs/measured-data.md: records from the truth model, each rewritten as
other data systems write it (``rewrite_record.py``: CSV in a European dialect, Parquet, MATLAB
v5 and v7.3, HDF5, MDF4 with the rudder at half rate), each diagnosed with its map, against
the diagnosis of the native file: the same verdict, the same effect and location (or the same
ambiguity set), the size within 10 %.

    python scripts/format_check.py --out out/format_check [--cases pedal_release:...]

A case is ``MANEUVER/EFFECT:k=v,.../SEED``. Writes ``results.json`` and ``summary.md`` in
``--out`` (resumable: a case's formats already in ``results.json`` are not run again).
"""
from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rewrite_record import FORMATS, rewrite                      # noqa: E402

from yaw_drake.diagnose.synth import synth                      # noqa: E402
from yaw_drake.diagnose.workflow import Options, diagnose       # noqa: E402
from yaw_drake.runtime import outputs                           # noqa: E402
from yaw_drake.runtime.parallel import Runner                   # noqa: E402

log = logging.getLogger("format_check")
CASES = (
    "pedal_release/rod_end_backlash:clearance_m=8e-4,location=front/0",
    "pedal_release/joint_friction:static_N=6,location=pedal/1",
    "pedal_release/valve_deadband:overlap_m=1e-4/2",
    "rudder_doublet/joint_friction:static_N=3,location=summing/3",
)
TOLERANCE = 0.10


def summary(rep) -> dict:
    named = [{"key": e["key"], "size": e["size"], "ambiguity_set": sorted(e["ambiguity_set"])}
             for e in rep["missing_effects"]]
    return {"verdict": rep["verdict"], "named": named}


def agrees(a, b) -> tuple:
    """(agrees, why) of a format's summary ``b`` against the native ``a``."""
    if a["verdict"] != b["verdict"]:
        return False, f"verdict {b['verdict']} (native {a['verdict']})"
    if len(a["named"]) != len(b["named"]):
        return False, "another number of effects"
    worst = 0.0
    for x, y in zip(a["named"], b["named"]):
        if x["key"] != y["key"] and y["key"] not in x["ambiguity_set"]:
            return False, f"{y['key']} (native {x['key']})"
        worst = max(worst, abs(y["size"] / x["size"] - 1.0))
    return worst <= TOLERANCE, f"size {100 * worst:+.1f} %" if a["named"] else "none named"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--cases", nargs="*", default=list(CASES))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    for name in ("yaw_drake", "distributed"):
        logging.getLogger(name).setLevel(logging.WARNING)
    store = args.out / "results.json"
    results = json.loads(store.read_text()) if store.exists() else {}
    runner = Runner(workers=args.workers, progress=False)
    try:
        for case in args.cases:
            maneuver, hide, seed = case.split("/")
            stem = f"{maneuver}_{hide.split(':')[0]}_{seed}"
            folder = args.out / stem
            native, _ = synth(maneuver, folder / f"{stem}.csv", hides=[hide], seed=int(seed))
            files = {"native": (native, None)}
            files.update(rewrite(native, folder, FORMATS))
            row = results.setdefault(case, {})
            for fmt, (data, mp) in files.items():
                if fmt in row:
                    continue
                rep = diagnose([data], options=Options(client=runner.client, progress=False,
                                                       channel_map=mp and str(mp)))
                row[fmt] = summary(rep)
                log.info("%s %s: %s", case, fmt, row[fmt])
                with outputs.target(store) as tmp:
                    Path(tmp).write_text(json.dumps(results, indent=1))
    finally:
        runner.close()
    lines = ["| record | native | " + " | ".join(FORMATS) + " |",
             "| --- | --- | " + " | ".join("---" for _ in FORMATS) + " |"]
    bad = 0
    for case, row in results.items():
        nat = row["native"]
        head = ", ".join(f"{e['key']} {e['size']:.4g}" for e in nat["named"]) or nat["verdict"]
        cells = []
        for fmt in FORMATS:
            ok, why = agrees(nat, row[fmt])
            bad += not ok
            cells.append(("same, " if ok else "**differs**: ") + why)
        lines.append(f"| `{case}` | {head} | " + " | ".join(cells) + " |")
    table = "\n".join(lines) + "\n"
    with outputs.target(args.out / "summary.md") as tmp:
        Path(tmp).write_text(table)
    print(table)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
