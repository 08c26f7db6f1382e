"""Write the walkthrough's example record (docs/measured-data.md): a pedal release from the truth
model, rewritten the way a rig's data system writes it.

    python scripts/make_das_example.py [--out tests/data]

What it does to the synth record (seed 3, a front rod-end clearance of 0.8 mm hidden), each a
thing real files do:

* semicolon separated, decimal comma, a UTF-8 byte-order mark and CRLF line ends (a
  spreadsheet's export in a European locale);
* its own channel names and units: ``Time`` in ms of the day (the record starts at 10:30:15.250),
  ``PED_FORCE`` in lbf with the opposite sign (the rig's load cell reads pull positive),
  ``PED_POS`` in inches, ``RUD_POS`` in degrees, ``PCU_XA`` in millimetres;
* channels the diagnosis has no use for: ``MACH``, ``OAT`` (deg C), ``WOW`` (weight on wheels);
* a dropout: the rudder channel empty for 0.30 s during the hold;
* no ``#`` lines: the test conditions come from the map (``das_example_map.yaml``, written
  beside it).

Writes ``das_example.csv`` and ``das_example_map.yaml`` (never over a file yaw-drake did not
write) and the native record it came from, ``das_example_native.csv``.
"""
from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np

from yaw_drake.diagnose.synth import synth
from yaw_drake.model import measured
from yaw_drake.runtime import outputs
from yaw_drake.units import INCH, LBF

HIDE = "rod_end_backlash:clearance_m=8e-4,location=front"
SEED = 3
ORIGIN_MS = ((10 * 60 + 30) * 60 + 15.25) * 1000.0      # 10:30:15.250 in ms of the day
DROPOUT_S = (1.00, 1.30)                                # rudder channel empty (s from start)

MAP = """\
# The rig's data system -> yaw-drake (docs/measured-data.md). value = scale * unit->SI + offset
time: {column: Time, unit: ms}
channels:
  pedal_force_N: {column: PED_FORCE, unit: lbf, scale: -1.0}   # load cell reads pull positive
  pedal_pos_m:   {column: PED_POS, unit: in}
  rudder_deg:    {column: RUD_POS, unit: deg}
  pcu_xa_m:      {column: PCU_XA, unit: mm, offset: 0.0}
metadata: {maneuver: pedal_release, flight_case: ground, yaw_damper: "off", turbulence: "off",
           source: "rig 2 data system, run 14 (yaw-drake synth, rewritten)"}
"""


def _num(v: float, digits: int) -> str:
    return f"{v:.{digits}f}".replace(".", ",")


def make(out: Path) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    native, truth = synth("pedal_release", out / "das_example_native.csv", hides=[HIDE],
                          seed=SEED)
    rec = measured.read(native, warn=False)
    t = rec.t
    rng = np.random.default_rng(SEED)
    mach = 0.0 * t
    oat = 11.5 + 0.05 * rng.standard_normal(len(t))
    drop = (t >= DROPOUT_S[0]) & (t < DROPOUT_S[1])
    lines = ["Time;PED_FORCE;PED_POS;RUD_POS;PCU_XA;MACH;OAT;WOW"]
    for i, ti in enumerate(t):
        rud = "" if drop[i] else _num(rec["rudder_deg"][i], 5)
        lines.append(";".join([
            _num(ORIGIN_MS + ti * 1000.0, 1),
            _num(-rec["pedal_force_N"][i] / LBF, 4),
            _num(rec["pedal_pos_m"][i] / INCH, 5),
            rud,
            _num(rec["pcu_xa_m"][i] * 1000.0, 4),
            _num(mach[i], 3), _num(oat[i], 2), "1"]))
    csv = out / "das_example.csv"
    with outputs.target(csv) as tmp:
        Path(tmp).write_bytes(("\ufeff" + "\r\n".join(lines) + "\r\n").encode("utf-8"))
    mp = out / "das_example_map.yaml"
    with outputs.target(mp) as tmp:
        Path(tmp).write_text(MAP)
    return {"csv": str(csv), "map": str(mp), "native": str(native), "truth": truth,
            "dropped_samples": int(drop.sum())}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("tests/data"))
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    info = make(args.out)
    logging.info("wrote %s and %s (%d rudder samples dropped); from %s", info["csv"],
                 info["map"], info["dropped_samples"], info["native"])


if __name__ == "__main__":
    main()
