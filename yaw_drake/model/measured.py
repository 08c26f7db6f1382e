"""Time histories as data: records read from a test engineer's files (CSV in any dialect,
Parquet, MATLAB, HDF5, MDF4) strictly, with a channel map or by the native names, masked where
the data are missing or bad; and the native measured-data CSV format written, with the same
columns as Parquet.

The native format (what ``write`` and ``synth`` write, and the names read without a map):

* lines starting with ``#`` are metadata, ``# key: value``, test conditions only
  (``METADATA_KEYS``: maneuver, flight_case, yaw_damper on/off, turbulence on/off, source);
  data never says which effects it holds;
* then one header line of column names, each ending in its unit (``t_s``, ``rudder_deg``,
  ``pedal_force_N``...), then one row of numbers per sample, comma separated.

``read(path, channel_map=None, warn=True, dialect=None)`` reads any record in four steps:

1. ``readers.read_table``: the file as named columns, by its suffix (``.parquet``, ``.mat``
   v5 and v7.3, ``.h5``/``.hdf5``, ``.mf4``; anything else is CSV text, its delimiter and
   decimal mark sniffed or given by ``dialect``, BOM, CRLF, quotes, ``#`` metadata lines);
2. the metadata: the file's, each checked (``check_metadata``), then the map's ``metadata``
   over them (the map wins where both give a key);
3. ``channel_map.apply``: which column is the time and which each vocabulary channel
   (``CHANNELS``), by the map (``--map``: column, unit, scale, offset; value = scale *
   convert(raw, unit -> vocabulary unit) + offset) and, for what it leaves out, the native
   names (unit suffixes matched case-insensitively, with spacing variants, any pint unit of
   the right dimension); every other column is listed once (one warning) and ignored;
4. ``quality.assemble``: the common time base (t - t0 from the first sample; the origin,
   a time of day, kept as ``time_origin_s``; several time bases joined as their union),
   each channel masked where a sample is missing (a dropout: an interval over 1.5 x the
   median, empty or NaN samples), a single-sample spike (``quality.spikes``) or not finite,
   and valid only at its own samples where it is slower. ``rec.t`` is never filled in;
   masked samples are NaN in ``channels`` and False in ``valid``; ``data_quality`` lists the
   gaps, the masked share and the rate per channel, and notes.

Refused with an ``InputError`` naming the file, the row (CSV: its line number; Parquet: the
sample from 1; MATLAB, HDF5, MDF4: "sample N") and the column: no time column (with the
delimiters tried when the header is one column), a time that repeats or goes back, text in a
number field of a used column, a truncated row, two columns of one signal, a vocabulary name
with a unit of the wrong dimension, fewer than 2 samples, no input channel, an unknown
metadata key or value; a bad map names the map file and the key's path (``channel_map``).
A native record (``write``'s) reads exactly as it was written: its times from the decimal
digits, its values unchanged, every sample valid.

``write(path, t, columns, metadata)`` writes the native format (atomically: a temporary file
renamed into place), ``write_parquet`` the same columns with the metadata in the schema.
``result_columns(result)`` names every signal of a ``simulate.Result`` with its unit (SI),
``result_metadata(scenario, name)`` the test conditions of a scenario.
"""
from __future__ import annotations

import dataclasses as dc
import logging
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..runtime import outputs
from ..systems.turbulence import NoTurbulence
from ..systems.yaw_damper import NoYawDamper
from . import channel_map as cmaps
from . import quality, readers
from .vocabulary import (CHANNEL_COLUMNS, CHANNELS, INPUTS, MANEUVER_ALIASES,  # noqa: F401
                         METADATA_KEYS, ON_OFF, UNITS, check_metadata, known_maneuvers,
                         maneuver_scenario, split_column)

log = logging.getLogger(__name__)



@dc.dataclass
class MeasuredData:
    """One measured (or simulated) record: metadata, strictly increasing times (s, from 0: the
    file's time minus ``time_origin_s``; the union of the channels' time bases, never filled
    in) and the vocabulary's channels (column name -> values in that column's unit, NaN where
    not valid). ``valid``: per channel, False where a sample is masked (a dropout, NaN, a
    spike) or not sampled by that channel (a slower one); ``data_quality``: ``{"gaps":
    [{"channel", "t0_s", "t1_s", "samples", "kind"}], "masked_share": {channel: share},
    "rates_hz": {channel: Hz}, "notes": [...]}`` (``quality``)."""
    path: str
    metadata: dict
    t: np.ndarray
    channels: dict
    ignored: list = dc.field(default_factory=list)   # columns outside the vocabulary
    time_origin_s: float = 0.0   # s, the file's first time (t here is the file's minus this)
    valid: dict = dc.field(default_factory=dict)     # channel -> bool per sample of t
    data_quality: dict = dc.field(default_factory=dict)

    def __post_init__(self):
        for c, v in self.channels.items():       # a record built in code: valid where finite
            if c not in self.valid:
                self.valid[c] = np.isfinite(np.asarray(v, float))
        for k, v in (("gaps", []), ("masked_share", {}), ("rates_hz", {}), ("notes", [])):
            self.data_quality.setdefault(k, v)

    @property
    def inputs(self) -> list:
        return [c for c in INPUTS if c in self.channels]

    def __getitem__(self, name):
        return self.channels[name]


def read(path, warn=True, channel_map=None, dialect=None) -> MeasuredData:
    """A record, checked strictly (module doc): CSV in any dialect, Parquet, MATLAB, HDF5 or
    MDF4 (``readers``), its columns chosen by ``channel_map`` (a map file's path or a loaded
    ``channel_map.ChannelMap``; None: the native names only), masked where the data are
    missing or bad (``quality``). The times are returned from the first sample on (t - t0;
    ``time_origin_s`` keeps t0). ``dialect``: a CSV's ``{"delimiter", "decimal"}`` (or a
    ``readers.Dialect``; None: sniffed). ``warn``: log the ignored columns and the masked
    data (one warning each)."""
    path = str(path)
    table = readers.read_table(path, dialect)
    cmap = channel_map
    if cmap is not None and not isinstance(cmap, cmaps.ChannelMap):
        cmap = cmaps.load(cmap)
    meta, notes = _metadata(table, cmap)
    sel = cmaps.apply(table, cmap)
    rec = quality.assemble(path, sel)
    dq = rec.data_quality
    dq["notes"] = table.notes + notes + dq["notes"]
    if not any(c in rec.channels for c in INPUTS):
        left = [n for n in dq["notes"] if "left out" in n]
        raise InputError(table.header_where, f"no input channel: one of {', '.join(INPUTS)} is "
                                             f"required" + (f" ({'; '.join(left)})" if left
                                                            else ""))
    ignored = [n for n, _ in sel.ignored] + [s.split(" (")[0] for s in table.skipped]
    if warn:
        listed = [f"{n} ({why})" if why else n for n, why in sel.ignored] + table.skipped
        if listed:
            log.warning("%s: columns outside the measured-data vocabulary ignored: %s", path,
                        ", ".join(listed))
        lost = [g for g in dq["gaps"] if g["kind"] != "unsampled"]
        if lost:
            kinds = sorted({g["kind"] for g in lost})
            share = ", ".join(f"{c} {v:.1%}" for c, v in dq["masked_share"].items() if v > 0)
            log.warning("%s: %d gap(s) masked out of the comparison (%s; masked share %s)",
                        path, len(lost), ", ".join(kinds), share)
    for n in dq["notes"]:
        log.info("%s: %s", path, n)
    return MeasuredData(path, meta, rec.t, rec.channels, ignored, time_origin_s=rec.t0,
                        valid=rec.valid, data_quality=dq)


def _metadata(table, cmap):
    """The record's metadata: the file's (each checked), then the map's over them."""
    meta, notes = {}, []
    for where, key, value in table.metadata:
        meta[key] = check_metadata(where, key, value, meta)
    if cmap is not None:
        for k, v in cmap.metadata.items():
            if k in meta and meta[k] != v:
                notes.append(f"metadata {k}: the map's {v!r} over the file's {meta[k]!r}")
            meta[k] = v
    return meta, notes


def _fmt(v) -> str:
    return repr(float(v)) if v != 0 else "0"


def _column_names(path, columns) -> list:
    """t_s, then the columns' names; each must end in a known unit."""
    names = ["t_s"] + [c for c in columns if c != "t_s"]
    for c in names:
        if split_column(c)[1] not in UNITS:
            raise InputError(str(path), f"column {c} does not end in a known unit")
    return names


def write(path, t, columns: dict, metadata: dict = None) -> Path:
    """Write the CSV format: ``columns`` maps column name (with unit suffix) -> values at ``t``
    (s). Metadata keys must be test conditions (``METADATA_KEYS``). Atomic, and never over a
    file yaw-drake did not write (``runtime.outputs``)."""
    path = Path(path)
    meta = dict(metadata or {})
    for k in meta:
        if k not in METADATA_KEYS:
            raise InputError(str(path), f"metadata key '{k}' is not a test condition "
                                        f"(allowed: {', '.join(METADATA_KEYS)})")
    names = _column_names(path, columns)
    arr = np.column_stack([np.asarray(t, float)]
                          + [np.asarray(columns[c], float) for c in names[1:]])
    with outputs.target(path) as tmp, open(tmp, "w") as f:
        for k, v in meta.items():
            f.write(f"# {k}: {v}\n")
        f.write(",".join(names) + "\n")
        for row in arr:
            f.write(",".join(_fmt(v) for v in row) + "\n")
    return path


def write_parquet(path, t, columns: dict, metadata: dict = None) -> Path:
    """The same columns as a Parquet table (pyarrow), the metadata in the schema's metadata."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    path = Path(path)
    names = _column_names(path, columns)
    table = pa.table({"t_s": np.asarray(t, float), **{c: np.asarray(columns[c], float)
                                                       for c in names[1:]}})
    table = table.replace_schema_metadata({k: str(v) for k, v in (metadata or {}).items()})
    with outputs.target(path) as tmp:
        pq.write_table(table, tmp)
    return path


# ---------------------------------------------------------------------------
# simulate.Result -> columns
_JOINT_UNITS = {"pcu_piston_slide": ("m", "mps"), "front_mass": ("m", "mps"),
                "aft_mass": ("m", "mps")}     # the last two: the simplified plant's coordinates


# vector signals of a Result: per element, the name of what it is and its unit (SI)
_ELEMENTS = {
    # systems/aircraft.py, input u = [aileron (rad), rudder (rad), side gust (m/s)]
    "aircraft_input": (("aircraft_aileron", "rad"), ("aircraft_rudder", "rad"),
                       ("side_gust", "mps")),   # "aileron_rad" would read as aileron_deg
}


def result_columns(res) -> dict:
    """Every signal of a ``simulate.Result`` as columns named with their unit (SI; the rudder
    in deg as the vocabulary has it). Vector signals get one column per element, named by what
    the element is; the vocabulary's channels come first. A signal without a unit is a
    ``ValueError`` (name it here or in the model)."""
    cols = {c: np.asarray(res.signals[c]) for c in CHANNEL_COLUMNS if c in res.signals}
    for key, v in res.signals.items():
        if key in cols:
            continue
        v = np.asarray(v)
        if key.startswith(("q:", "v:")):
            joint = key[2:]
            qu, vu = _JOINT_UNITS.get(joint, ("rad", "radps"))
            cols[f"{key[0]}_{joint}_{qu if key[0] == 'q' else vu}"] = v
        elif v.ndim == 1:
            if split_column(key)[1] not in UNITS:
                raise ValueError(f"signal {key!r} has no unit suffix")
            cols[key] = v
        else:
            cols.update(_vector_columns(key, v))
    return cols


def _vector_columns(key, v):
    n = v.shape[1]
    if key in _ELEMENTS:
        if len(_ELEMENTS[key]) != n:
            raise ValueError(f"signal {key!r} has {n} elements, not {len(_ELEMENTS[key])}")
        return {f"{nm}_{unit}": v[:, i] for i, (nm, unit) in enumerate(_ELEMENTS[key])}
    signal, unit = split_column(key)
    if unit not in UNITS:
        raise ValueError(f"signal {key!r} has no unit suffix")
    if signal == "pcu_pressures":       # chambers A and B (of each PCU)
        names = ["pcu_pA", "pcu_pB"] if n == 2 else [f"pcu{i // 2 + 1}_p{'AB'[i % 2]}"
                                                      for i in range(n)]
    elif signal == "cable_tensions":    # runs 1 and 2 (systems/cable.py)
        names = [f"cable_tension_{i + 1}" for i in range(n)]
    else:
        names = [f"{signal}_{i + 1}" for i in range(n)]
    return {f"{nm}_{unit}": v[:, i] for i, nm in enumerate(names)}


def result_metadata(sc, maneuver: str, source: str = "yaw-drake simulate") -> dict:
    """The test conditions of scenario ``sc`` run as ``maneuver``, as metadata."""
    yd = sc.yaw_damper
    yd_on = not isinstance(yd, NoYawDamper) and getattr(yd, "enabled", True)
    tb = sc.turbulence
    tb_on = not isinstance(tb, NoTurbulence) and getattr(tb, "sigma_m_per_s", 0.0) > 0
    return {"maneuver": maneuver, "flight_case": sc.flight_case,
            "yaw_damper": "on" if yd_on else "off", "turbulence": "on" if tb_on else "off",
            "source": source}
