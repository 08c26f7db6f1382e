"""Rewrite a native record (the measured-data CSV ``synth`` writes) the way other data systems
write it, with the channel map that reads it back: the files the format check of
docs/measured-data.md diagnoses.

    python scripts/rewrite_record.py RECORD.csv --out DIR [--formats csv,parquet,mat,mat73,h5,mf4]

Each format gets ``DIR/<stem>.<ext>`` and ``DIR/<stem>_<fmt>_map.yaml``. What each one does:

* every format: foreign names and units (``Time`` as the time of day, ``PED_FORCE`` in lbf with
  the opposite sign, ``PED_POS`` in inches, ``RUD_POS`` in degrees, ``PCU_XA`` in mm, other
  channels under their own names in SI), extra channels (``MACH``, ``OAT`` in deg C, ``WOW``),
  the test conditions in the map only;
* ``csv``: semicolons, decimal comma, a byte-order mark, CRLF, quoted header names, time in ms;
* ``parquet``: float32 columns, time in s of the day;
* ``mat``: MATLAB v5 (scipy.io), one variable per channel, time in s;
* ``mat73``: MATLAB v7.3 (HDF5 with MATLAB's 512-byte header), column vectors as MATLAB
  stores them (1 x N), time in s;
* ``h5``: HDF5 with the channels in groups (``/rig/analog/PED_FORCE``...), named by path;
* ``mf4``: MDF4 (asammdf) with two time bases: the rudder at half the rate of the other
  channels (its own samples only, nothing interpolated); no ``time`` in the map (the master).
"""
from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np
import yaml

from yaw_drake.model import measured
from yaw_drake.runtime import outputs
from yaw_drake.units import INCH, LBF

log = logging.getLogger("rewrite_record")

FORMATS = ("csv", "parquet", "mat", "mat73", "h5", "mf4")
ORIGIN_S = 9 * 3600 + 41 * 60 + 7.5          # 09:41:07.5, the time of day the record starts
# vocabulary column -> (foreign name, unit of the foreign column, factor SI->foreign, scale)
FOREIGN = {
    "pedal_force_N": ("PED_FORCE", "lbf", -1.0 / LBF, -1.0),
    "pedal_pos_m": ("PED_POS", "in", 1.0 / INCH, 1.0),
    "rudder_deg": ("RUD_POS", "deg", 1.0, 1.0),
    "pcu_xa_m": ("PCU_XA", "mm", 1000.0, 1.0),
}
_SI_UNITS = {"radps": "rad/s", "rad": "rad", "mps2": "m/s**2", "m": "m", "N": "N", "deg": "deg"}


def _foreign(rec):
    """{foreign name: (values, map entry)} of a record's channels, plus the extra channels."""
    cols = {}
    for c, v in rec.channels.items():
        if c in FOREIGN:
            name, unit, factor, scale = FOREIGN[c]
            entry = {"column": name, "unit": unit}
            if scale != 1.0:
                entry["scale"] = scale
            cols[c] = (name, np.asarray(v) * factor, entry)
        else:
            sig, unit = measured.split_column(c)
            name = sig.upper()
            cols[c] = (name, np.asarray(v), {"column": name, "unit": _SI_UNITS.get(unit, unit)})
    n = len(rec.t)
    extra = {"MACH": np.zeros(n), "OAT": 11.5 + 0.01 * np.sin(rec.t), "WOW": np.ones(n)}
    return cols, extra


def _map(rec, cols, fmt, time=None, paths=None):
    chans = {}
    for c, (name, _, entry) in cols.items():
        e = dict(entry)
        if paths:
            e["column"] = paths[name]
        chans[c] = e
    m = {}
    if time:
        m["time"] = time
    m["channels"] = chans
    m["metadata"] = {k: v for k, v in rec.metadata.items() if k != "source"}
    m["metadata"]["source"] = f"{Path(rec.path).name} rewritten as {fmt}"
    return m


def rewrite(path, out: Path, formats=FORMATS) -> dict:
    """{format: (data file, map file)} of ``path`` rewritten into ``out``."""
    rec = measured.read(path, warn=False)
    cols, extra = _foreign(rec)
    stem = Path(path).stem
    out = Path(out)
    t_day = ORIGIN_S + rec.t
    done = {}
    for fmt in formats:
        fn = {"csv": _csv, "parquet": _parquet, "mat": _mat, "mat73": _mat73, "h5": _h5,
              "mf4": _mf4}[fmt]
        data, mp = fn(out / stem, rec, t_day, cols, extra)
        map_path = out / f"{stem}_{fmt}_map.yaml"
        with outputs.target(map_path) as tmp:
            Path(tmp).write_text(yaml.safe_dump(mp, sort_keys=False))
        done[fmt] = (data, map_path)
        log.info("%s: %s + %s", fmt, data, map_path)
    return done


def _csv(base, rec, t_day, cols, extra):
    path = base.with_name(base.name + "_das.csv")
    names = ["Time"] + [n for n, _, _ in cols.values()] + list(extra)
    vals = [t_day * 1000.0] + [v for _, v, _ in cols.values()] + list(extra.values())
    lines = [";".join(f'"{n}"' for n in names)]
    for row in np.column_stack(vals):
        lines.append(";".join(repr(float(x)).replace(".", ",") for x in row))
    with outputs.target(path) as tmp:
        Path(tmp).write_bytes(("\ufeff" + "\r\n".join(lines) + "\r\n").encode())
    return path, _map(rec, cols, "csv", time={"column": "Time", "unit": "ms"})


def _parquet(base, rec, t_day, cols, extra):
    import pyarrow as pa
    import pyarrow.parquet as pq
    path = base.with_suffix(".parquet")
    table = {"Time": t_day}
    table.update({n: v.astype(np.float32) for n, v, _ in cols.values()})
    table.update({n: v.astype(np.float32) for n, v in extra.items()})
    with outputs.target(path) as tmp:
        pq.write_table(pa.table(table), tmp)
    return path, _map(rec, cols, "parquet", time={"column": "Time", "unit": "s"})


def _mat(base, rec, t_day, cols, extra):
    from scipy.io import savemat
    path = base.with_suffix(".mat")
    d = {"Time": t_day[:, None]}
    d.update({n: v[:, None] for n, v, _ in cols.values()})
    d.update({n: v[:, None] for n, v in extra.items()})
    with outputs.target(path) as tmp:
        savemat(tmp, d)
    return path, _map(rec, cols, "mat", time={"column": "Time", "unit": "s"})


def _mat73(base, rec, t_day, cols, extra):
    import h5py
    path = base.with_name(base.name + "_v73.mat")
    with outputs.target(path) as tmp:
        with h5py.File(tmp, "w", userblock_size=512) as f:
            for n, v in [("Time", t_day)] + [(n, v) for n, v, _ in cols.values()] \
                    + list(extra.items()):
                ds = f.create_dataset(n, data=np.asarray(v, float)[None, :])  # MATLAB: 1 x N
                ds.attrs["MATLAB_class"] = np.bytes_("double")
        head = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: yaw-drake HDF5 schema 1.00 ."
        with open(tmp, "r+b") as fh:
            fh.write(head.ljust(116) + b"\x00" * 8 + b"\x00\x02IM")
    return path, _map(rec, cols, "mat73", time={"column": "Time", "unit": "s"})


def _h5(base, rec, t_day, cols, extra):
    import h5py
    path = base.with_suffix(".h5")
    paths = {}
    with outputs.target(path) as tmp, h5py.File(tmp, "w") as f:
        f.create_dataset("rig/time", data=t_day)
        for n, v, _ in cols.values():
            paths[n] = f"rig/analog/{n}"
            f.create_dataset(paths[n], data=v)
        for n, v in extra.items():
            f.create_dataset(f"aircraft/{n}", data=v)
    return path, _map(rec, cols, "h5", time={"column": "rig/time", "unit": "s"}, paths=paths)


def _mf4(base, rec, t_day, cols, extra):
    from asammdf import MDF, Signal
    path = base.with_suffix(".mf4")
    mdf = MDF(version="4.10")
    fast, slow = [], []
    for c, (n, v, _) in cols.items():
        if c == "rudder_deg":
            slow.append(Signal(v[::2], t_day[::2], name=n, unit="deg"))
        else:
            fast.append(Signal(v, t_day, name=n))
    fast += [Signal(v, t_day, name=n) for n, v in extra.items()]
    mdf.append(fast, comment="rig analog 200 Hz")
    mdf.append(slow, comment="rudder RVDT, half rate")
    with outputs.target(path) as tmp:
        mdf.save(tmp, overwrite=True)
    mdf.close()
    return path, _map(rec, cols, "mf4")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("record", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--formats", default=",".join(FORMATS))
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    rewrite(args.record, args.out, [f.strip() for f in args.formats.split(",") if f.strip()])


if __name__ == "__main__":
    main()
