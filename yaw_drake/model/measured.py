"""Time histories as data: the measured-data CSV format (docs/measured-data.md) read strictly
and written, and the same columns as Parquet.

The format:

* lines starting with ``#`` are metadata, ``# key: value``, test conditions only
  (``METADATA_KEYS``: maneuver, flight_case, yaw_damper on/off, turbulence on/off, source);
  data never says which effects it holds;
* then one header line of column names, each ending in its unit (``t_s``, ``rudder_deg``,
  ``pedal_force_N``...), then one row of numbers per sample, comma separated.

``read(path)`` rejects a file that is not exactly that with an ``InputError`` naming the file,
the row (line number in the file) and the column: a missing ``t_s``, a time that does not
increase, NaN or inf, text in a number field, a truncated row, an unknown unit suffix, two
columns of one signal, a missing input channel, an unknown metadata key or value. Columns of a
known unit but not of the measured-data vocabulary (``CHANNELS``) are ignored with one warning
listing them; a known channel in another unit of the same dimension (``rudder_rad``,
``pedal_pos_in``) is converted to the vocabulary's unit at this edge. Any time origin is fine
(a time of day): the record's times start at 0, its ``time_origin_s`` keeps the file's first
time. A ``.parquet`` file is read the same way (the columns of ``write_parquet``, its
metadata in the schema's; rows numbered from 1, the first sample).

``write(path, t, columns, metadata)`` writes the format (atomically: a temporary file renamed
into place), ``write_parquet`` the same columns with the metadata in the schema.
``result_columns(result)`` names every signal of a ``simulate.Result`` with its unit (SI),
``result_metadata(scenario, name)`` the test conditions of a scenario.
"""
from __future__ import annotations

import dataclasses as dc
import decimal
import logging
import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..runtime import outputs
from ..systems.aircraft import flight_case, known_cases
from ..systems.flight_cases import case_reference, is_case_file
from ..systems.turbulence import NoTurbulence
from ..systems.yaw_damper import NoYawDamper
from ..units import DEG, FOOT, G0, INCH, LBF, PSI
from .config import scenario_names

log = logging.getLogger(__name__)

# unit suffix -> (dimension, factor to the dimension's SI unit)
UNITS = {
    "s": ("time", 1.0), "ms": ("time", 1e-3),
    "m": ("length", 1.0), "mm": ("length", 1e-3), "um": ("length", 1e-6), "in": ("length", INCH),
    "ft": ("length", FOOT),
    "mps": ("speed", 1.0), "inps": ("speed", INCH),
    "mps2": ("acceleration", 1.0), "g": ("acceleration", G0),
    "rad": ("angle", 1.0), "deg": ("angle", DEG),
    "radps": ("rate", 1.0), "degps": ("rate", DEG),
    "N": ("force", 1.0), "lbf": ("force", LBF),
    "Nm": ("moment", 1.0),
    "Pa": ("pressure", 1.0), "psi": ("pressure", PSI),
    "J": ("energy", 1.0),
}
# the measured-data vocabulary (docs/interfaces.md): channel -> the unit of its column
CHANNELS = {"pedal_force": "N", "pedal_pos": "m", "rudder": "deg", "pcu_xa": "m",
            "yaw_rate": "radps", "beta": "rad", "ay": "mps2", "yd_cmd": "m", "aileron": "deg"}
CHANNEL_COLUMNS = tuple(f"{k}_{u}" for k, u in CHANNELS.items())    # t_s aside
INPUTS = ("pedal_force_N", "pedal_pos_m")          # at least one of them drives the maneuver
METADATA_KEYS = ("maneuver", "flight_case", "yaw_damper", "turbulence", "source")
ON_OFF = ("on", "off")


@dc.dataclass
class MeasuredData:
    """One measured (or simulated) record: metadata, strictly increasing times (s, from 0: the
    file's time minus ``time_origin_s``) and the vocabulary's channels (column name -> values
    in that column's unit)."""
    path: str
    metadata: dict
    t: np.ndarray
    channels: dict
    ignored: list = dc.field(default_factory=list)   # columns of known units outside the vocabulary
    time_origin_s: float = 0.0   # s, the file's first time (t here is the file's minus this)

    @property
    def inputs(self) -> list:
        return [c for c in INPUTS if c in self.channels]

    def __getitem__(self, name):
        return self.channels[name]


def split_column(name: str):
    """(signal, unit) of a column name: the unit is the text after the last underscore."""
    signal, sep, unit = name.rpartition("_")
    if not sep or not signal:
        return name, ""
    return signal, unit


def known_maneuvers() -> list:
    """Maneuver names a record may carry: every scenario of the package and the aliases of
    ``MANEUVER_ALIASES`` (a maneuver is a named scenario: it says what the inputs were)."""
    return sorted(set(scenario_names()) | set(MANEUVER_ALIASES))


# docs/interfaces.md maneuver names that are not themselves scenario names
MANEUVER_ALIASES = {"pedal_release": "pedal_release_one_third"}


def maneuver_scenario(maneuver: str) -> str:
    """The scenario name of a maneuver."""
    return MANEUVER_ALIASES.get(maneuver, maneuver)


def _check_metadata(where, key, value, meta, base_dir=None):
    """``value`` of metadata ``key`` checked, as the record keeps it: a ``flight_case`` file
    path made absolute against ``base_dir`` (default: the folder of the file ``where`` starts
    with, the record's)."""
    if key not in METADATA_KEYS:
        raise InputError(where, f"unknown metadata key '{key}' "
                                f"(allowed: {', '.join(METADATA_KEYS)};"
                                f" a record states test conditions only)")
    if key in meta:
        raise InputError(where, f"metadata key '{key}' given twice")
    if key in ("yaw_damper", "turbulence") and value not in ON_OFF:
        raise InputError(where, f"metadata '{key}' must be on or off, got '{value}'")
    if key == "maneuver" and value not in known_maneuvers():
        raise InputError(where, f"unknown maneuver '{value}' (known: "
                                f"{', '.join(known_maneuvers())})")
    if key == "flight_case" and value != "ground":
        ref = case_reference(value, base_dir if base_dir is not None else _file_folder(where))
        if not is_case_file(value) and value not in known_cases():
            raise InputError(where, f"unknown flight_case '{value}' (known: ground, "
                                    f"{', '.join(known_cases())}, or a flight-case .yaml file)")
        if is_case_file(value) and not Path(ref).is_file():
            raise InputError(where, f"no flight-case file '{value}' (relative to the record's "
                                    f"folder: {ref})")
        try:
            flight_case(ref, where)                     # the file read and checked
        except InputError as e:
            raise InputError(e.where, e.what if e.where == where else
                             f"{e.what} (the flight case of {where})") from None
        return ref
    return value


def _file_folder(where: str) -> Path:
    """The folder of the longest existing file that ``where`` ("FILE: row N") starts with."""
    parts = where.split(": ")
    for n in range(len(parts), 0, -1):
        if Path(": ".join(parts[:n])).is_file():
            return Path(": ".join(parts[:n])).resolve().parent
    return Path.cwd()


@dc.dataclass
class _Table:
    """A file's contents before the record's checks: metadata, column names, the numbers
    (finite, one row per sample) and, per sample, where it is in the file (``row N``)."""
    path: str
    metadata: dict
    header: list
    header_where: str        # "FILE: row N" of the header (CSV) or "FILE: schema" (Parquet)
    data: np.ndarray         # (samples, columns)
    rows: list               # per sample: "row N"
    text: list = None        # CSV: per sample, its fields as written (the time's decimal digits)


def read(path, warn=True) -> MeasuredData:
    """A record in the measured-data format, checked strictly (module doc): CSV text, or a
    Parquet file (``.parquet``: the same columns, the metadata in the schema's metadata, as
    ``write_parquet`` writes it). The times are returned from the first sample on (t - t0;
    ``time_origin_s`` keeps t0). ``warn``: log the ignored columns (one warning)."""
    path = str(path)
    if not Path(path).is_file():
        raise InputError(path, "no such file")
    table = _parquet_table(path) if path.lower().endswith(".parquet") else _csv_table(path)
    return _record(table, warn)


def _csv_table(path) -> _Table:
    try:
        lines = Path(path).read_text().splitlines()
    except UnicodeDecodeError as e:
        raise InputError(path, f"not a text file ({e.reason} at byte {e.start})") from None
    meta, header, header_line, rows = {}, None, 0, []
    for lineno, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            if header is not None:
                raise InputError(f"{path}: row {lineno}", "metadata line after the header")
            key, sep, value = line[1:].partition(":")
            if not sep:
                raise InputError(f"{path}: row {lineno}",
                                 f"metadata line must read '# key: value', got {line!r}")
            key, value = key.strip(), value.strip()
            meta[key] = _check_metadata(f"{path}: row {lineno}", key, value, meta)
        elif header is None:
            header, header_line = [c.strip() for c in line.split(",")], lineno
        else:
            rows.append((lineno, line))
    if header is None:
        raise InputError(path, "empty file: no header line of column names")
    data = np.empty((len(rows), len(header)))
    text = []
    for i, (lineno, line) in enumerate(rows):
        fields = line.split(",")
        text.append(fields)
        if len(fields) != len(header):
            raise InputError(f"{path}: row {lineno}", f"{len(fields)} fields where the header has "
                                                      f"{len(header)} (truncated or extra data)")
        for j, f in enumerate(fields):
            try:
                v = float(f)
            except ValueError:
                raise InputError(f"{path}: row {lineno}, column {header[j]}",
                                 f"{f.strip()!r} is not a number") from None
            if not math.isfinite(v):
                raise InputError(f"{path}: row {lineno}, column {header[j]}",
                                 f"{f.strip()} is not a finite number")
            data[i, j] = v
    return _Table(path, meta, header, f"{path}: row {header_line}", data,
                  [f"row {lineno}" for lineno, _ in rows], text)


# schema metadata that Parquet writers add by themselves (not test conditions)
_PARQUET_OWN_KEYS = ("pandas", "ARROW:schema")


def _parquet_table(path) -> _Table:
    """A Parquet file as a ``_Table``; its rows are numbered from 1 (the first sample)."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    try:
        table = pq.read_table(path)
    except (pa.ArrowException, OSError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InputError(path, f"not a readable Parquet file ({first})") from None
    where = f"{path}: schema"
    meta = {}
    for k, v in (table.schema.metadata or {}).items():
        key, value = k.decode(errors="replace"), v.decode(errors="replace").strip()
        if key not in _PARQUET_OWN_KEYS:
            meta[key] = _check_metadata(f"{where} metadata", key, value, meta)
    header = [str(n).strip() for n in table.column_names]
    cols = []
    for name, col in zip(header, table.columns):
        if not (pa.types.is_floating(col.type) or pa.types.is_integer(col.type)):
            raise InputError(f"{where}, column {name}", f"type {col.type} is not a number")
        cols.append(col.to_numpy(zero_copy_only=False).astype(float))
    data = np.column_stack(cols) if cols else np.empty((0, 0))
    bad = ~np.isfinite(data)
    if bad.any():
        i, j = (int(k[0]) for k in np.nonzero(bad))
        raise InputError(f"{path}: row {i + 1}, column {header[j]}",
                         f"{data[i, j]} is not a finite number (nulls read as nan)")
    return _Table(path, meta, header, where, data, [f"row {i + 1}" for i in range(len(data))])


def _record(tb: _Table, warn: bool) -> MeasuredData:
    """The checks every format shares: the header's units, enough samples, strictly increasing
    times, an input channel; t - t0; the vocabulary's channels in their units."""
    path, header, data = tb.path, tb.header, tb.data
    columns = _parse_header(tb.header_where, header)
    if len(data) < 2:
        where = f"{path}: {tb.rows[-1]}" if tb.rows else tb.header_where
        raise InputError(where, f"too few data rows ({len(data)}; a record needs at least 2 "
                                f"samples)")
    jt = [c for c, _ in columns].index("t_s")
    t = data[:, jt] * columns[jt][1]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if len(bad):
        k = int(bad[0]) + 1
        raise InputError(f"{path}: {tb.rows[k]}, column {header[jt]}",
                         f"time {t[k]:.9g} s does not increase (previous {t[k - 1]:.9g} s)")
    t0 = float(t[0])
    if t0 != 0.0:
        t = _from_origin(tb, jt, columns[jt][1], t)
    channels, ignored = {}, []
    for j, name in enumerate(header):
        target, factor = columns[j]
        if target is None:
            ignored.append(name)
        elif target != "t_s":
            channels[target] = data[:, j] * factor
    if not any(c in channels for c in INPUTS):
        raise InputError(tb.header_where, f"no input channel: one of {', '.join(INPUTS)} is "
                                          f"required")
    if ignored and warn:
        log.warning("%s: columns outside the measured-data vocabulary ignored: %s", path,
                    ", ".join(ignored))
    return MeasuredData(path, tb.metadata, t, channels, ignored, time_origin_s=t0)


def _from_origin(tb: _Table, jt: int, factor: float, t):
    """t - t0 (s). From a CSV's decimal digits, so that a time of day costs none: 36001.5 -
    36000 is 1.5 exactly, the times a record from 0 s would give (float arithmetic would leave
    36000.005 - 36000 at 0.0050000000010; a Parquet file's binary times have no digits to go by).
    """
    if tb.text is None:
        return t - t[0]
    d = [decimal.Decimal(fields[jt].strip()) for fields in tb.text]
    return np.array([float(x - d[0]) for x in d]) * factor


def _parse_header(where_header, header):
    """Per column: (vocabulary column name or None to ignore, factor to its unit).
    ``where_header``: "FILE: row N" (or "FILE: schema") of the header."""
    seen, targets = set(), {}
    out = []
    for name in header:
        where = f"{where_header}, column {name or '(empty)'}"
        if not name:
            raise InputError(where, "empty column name")
        if name in seen:
            raise InputError(where, "column given twice")
        seen.add(name)
        signal, unit = split_column(name)
        if unit not in UNITS:
            raise InputError(where, f"unknown unit suffix '{unit}' (a column name ends in its "
                                    f"unit: {', '.join(UNITS)})")
        dim, factor = UNITS[unit]
        if signal == "t":
            if dim != "time":
                raise InputError(where, "t must be a time (t_s)")
            target = "t_s"
        elif signal in CHANNELS:
            canon = CHANNELS[signal]
            cdim, cfactor = UNITS[canon]
            if dim != cdim:
                raise InputError(where, f"{signal} is a {cdim}, not a {dim} "
                                        f"(expected {signal}_{canon})")
            target, factor = f"{signal}_{canon}", factor / cfactor
        else:
            out.append((None, 1.0))
            continue
        if target in targets:
            raise InputError(where, f"the same signal as column {targets[target]} ({target})")
        targets[target] = name
        out.append((target, factor))
    if "t_s" not in targets:
        raise InputError(f"{where_header}, column t_s", "missing required column t_s")
    return out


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
