"""Record files read into one raw table of named columns (``read_table``), before any channel
is chosen, converted or checked (``channel_map`` chooses and converts, ``quality`` masks,
``measured.read`` puts them together).

The format goes by the file's suffix:

* ``.parquet``: pyarrow; numeric, boolean and timestamp columns (a timestamp is a time in s);
  nulls read as NaN; the schema's metadata is the record's metadata (the keys pandas and
  Arrow add for themselves aside). Samples are named ``row N`` (N from 1, the first sample).
* ``.mat``: MATLAB v5 (and v4) through ``scipy.io.loadmat``, v7.3 (an HDF5 file) through h5py.
  Each numeric vector variable is a column named as the variable; the fields of a struct are
  columns ``struct.field`` (also found as ``struct/field``); matrices, cells and objects are
  listed and ignored. A ``metadata`` variable (a struct of strings, or text of ``key: value``
  lines) and variables named by a metadata key (``maneuver = 'pedal_release'``) are metadata.
* ``.h5``/``.hdf5``/``.he5``: h5py. Each 1-D numeric dataset (or n x 1, 1 x n) is a column
  named by its path without the leading ``/`` (``group/sub/ds``; found by its last part as
  well, where that is unique); each field of a compound (table) dataset is a column
  ``path/field``. Attributes (of the root, a group or the dataset) named by a metadata key,
  and a ``metadata`` attribute or string dataset of ``key: value`` lines, are metadata; a
  dataset's ``units``/``unit`` attribute is its unit where its name has none.
* ``.mf4``/``.mdf``/``.dat`` with an MDF header: asammdf. Each channel is a column with its own
  time base, its group's master (s); a name that occurs in several groups is ``NAME
  (group G)``. The channel's unit is its unit where the map gives none. Metadata: the header
  comment's ``key: value`` lines and ``<e name="key">value</e>`` properties.
* anything else: text, CSV in any dialect (below). Samples are named ``row N``, N the line
  number in the file.

CSV text: UTF-8 with or without a byte-order mark (Excel's), UTF-16 with its mark, else
cp1252; LF or CRLF. Lines starting with ``#`` before the header are metadata ``# key:
value``; blank lines (and lines of delimiters only, as Excel pads them) are skipped. The
delimiter is sniffed among tab, semicolon, pipe, comma and whitespace: the first (in that
order) that splits the header into two or more names and at least 90 % of the first 50 data
lines into as many fields; the decimal mark is a comma when the delimiter is not and a
numeric field reads ``1,5``. Both can be given (``Dialect``: ``--delimiter``, ``--decimal``).
Quotes (``"..."``) around names and fields are removed. A column of clock times
(``09:41:07.500``) or dates and times (``2024-05-02T09:41:07.5``) reads as seconds (of the
day, or since 1970), exactly. Empty fields and ``nan``, ``NA``,
``N/A``, ``#N/A``, ``null``, ``none`` (any case) read as NaN (masked later, not refused).
One line right after the header whose every field is text (``s;lbf;deg``) is a line of
units. A field that is not a number in a column the record uses is an ``InputError`` naming
the file, the row and the column (columns nobody uses are never parsed); so is a row with
fewer fields than the header (truncated), or more that are not empty.
"""
from __future__ import annotations

import csv
import dataclasses as dc
import decimal
import logging
import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from .vocabulary import METADATA_KEYS, is_unit

log = logging.getLogger(__name__)

DELIMITERS = {"tab": "\t", "semicolon": ";", "pipe": "|", "comma": ",", "whitespace": " "}
SNIFF_ORDER = ("tab", "semicolon", "pipe", "comma", "whitespace")
DECIMALS = {"point": ".", "comma": ","}
MISSING = ("", "nan", "-nan", "+nan", "na", "n/a", "#n/a", "null", "none")
SNIFF_LINES = 50           # data lines the dialect is sniffed on
SNIFF_SHARE = 0.9          # share of them that must split as the header does
# schema metadata that Parquet writers add by themselves (not test conditions)
PARQUET_OWN_KEYS = ("pandas", "ARROW:schema", "org.apache.spark.version",
                    "org.apache.spark.sql.parquet.row.metadata")
_DECIMAL_COMMA = re.compile(r"^[-+]?(\d+,\d*|,\d+)([eE][-+]?\d+)?$")
# a clock time (09:41:07.5) or a date and time (2024-05-02T09:41:07.500, or with a space)
_CLOCK = re.compile(r"^(\d{4}-\d{2}-\d{2}[T ])?(\d{1,2}):(\d{2}):(\d{2}(?:[.,]\d+)?)$")


@dc.dataclass(frozen=True)
class Dialect:
    """How a CSV file is written: ``delimiter`` (a character, or one of ``DELIMITERS``'
    names), ``decimal`` ('.' or ',', or point/comma). None: sniffed."""
    delimiter: str = None
    decimal: str = None

    @staticmethod
    def make(value) -> "Dialect":
        """A Dialect from None, a Dialect, or a dict {delimiter, decimal} (names or
        characters); bad values: ``InputError``."""
        if value is None or isinstance(value, Dialect):
            return value or Dialect()
        if not isinstance(value, dict):
            raise InputError("dialect", f"expected a mapping of delimiter, decimal, got "
                                        f"{value!r}")
        bad = set(value) - {"delimiter", "decimal"}
        if bad:
            raise InputError("dialect", f"unknown key(s) {', '.join(sorted(bad))} (allowed: "
                                        f"delimiter, decimal)")
        d, m = value.get("delimiter"), value.get("decimal")
        if d is not None:
            d = DELIMITERS.get(str(d).lower(), "\t" if d == "\\t" else d)
            if len(d) != 1 or d in "\"\r\n" or d.isalnum() or d == ".":
                raise InputError("--delimiter", f"{value['delimiter']!r} is not a delimiter "
                                                f"(a character, or {', '.join(DELIMITERS)})")
        if m is not None:
            m = DECIMALS.get(str(m).lower(), m)
            if m not in (".", ","):
                raise InputError("--decimal", f"{value['decimal']!r} is not a decimal mark "
                                              f"(point or comma)")
        if d is not None and m is not None and d == m:
            raise InputError("--decimal", f"the decimal mark {m!r} is the delimiter too")
        return Dialect(d, m)


def delimiter_name(d: str) -> str:
    return {v: k for k, v in DELIMITERS.items()}.get(d, repr(d))


class Column:
    """One column of a table: its ``name`` as the file has it, its values and, per sample,
    where the sample is (``label`` N: "row 12", "sample 12"). ``group``: the HDF5 group or
    MATLAB struct it sits in ("" at the top). ``time``: its own time base (a Column; MDF4),
    None where the table's rows are its samples. ``unit``: the unit the file gives it (MDF4,
    an HDF5 ``units`` attribute, a CSV line of units), "" where none."""

    def __init__(self, table, name, values, group="", time=None, unit="", label="row",
                 numbers=None, kind="number", base=None):
        self.table, self.name, self.group, self.time = table, name, group, time
        self.unit, self.label = unit, label
        self.base = base or name        # its own name, without the group's
        self.duplicated = False
        self._values = values        # CSV: list of str; else a numpy array (or None: text)
        self._numbers = numbers
        self.kind = kind             # "number", "text", "time" (a timestamp: int ns)

    def __len__(self):
        return len(self._values) if self._values is not None else 0

    @property
    def where(self) -> str:
        return f"{self.table.header_where}, column {self.name}"

    def sample_where(self, i: int) -> str:
        """Where sample ``i`` (from 0) is: 'FILE: row N, column NAME'."""
        n = self.table.rows[i] if self.label == "row" and self.table.rows is not None \
            else i + 1
        return f"{self.table.path}: {self.label} {n}, column {self.name}"

    def numbers(self) -> np.ndarray:
        """The values as floats (NaN where missing); text where a number belongs:
        ``InputError`` naming the file, sample and column."""
        if self._numbers is None:
            self._numbers = self._parse()
        return self._numbers

    def _parse(self):
        v = self._values
        if self.kind == "text":
            raise InputError(self.where, f"type {self.table.types.get(self.name, 'text')} is "
                                         f"not a number")
        if self.kind == "time":
            return np.asarray(v, np.int64).astype(float) * 1e-9
        if not isinstance(v, list):
            return np.asarray(v, float)
        dec = self.table.dialect.decimal if self.table.dialect else "."
        fields = [f.strip() for f in v]
        if dec == ",":
            for i, f in enumerate(fields):
                if "." in f and not _CLOCK.match(f):
                    raise InputError(self.sample_where(i),
                                     f"{f!r} has a '.' where the decimal mark is ',' (a "
                                     f"thousands separator? --decimal point if '.' is the "
                                     f"decimal mark)")
            fields = [f.replace(",", ".") for f in fields]
        try:
            return np.array(fields, dtype=float)
        except ValueError:
            pass
        first = next((f for f in fields if f.lower() not in MISSING), "")
        if _CLOCK.match(first):
            return self._clock(fields)
        out = np.empty(len(fields))
        for i, f in enumerate(fields):
            if f.lower() in MISSING:
                out[i] = np.nan
                continue
            try:
                out[i] = float(f)
            except ValueError:
                hint = ""
                if dec == "." and _DECIMAL_COMMA.match(f):
                    hint = " (a decimal comma? --decimal comma)"
                elif i == 0:
                    hint = " (a second header line? give the units in a map, or remove it)"
                raise InputError(self.sample_where(i), f"{v[i].strip()!r} is not a number"
                                                       f"{hint}") from None
        return out

    def _clock(self, fields):
        """Clock times (s of the day) or dates and times (s since 1970, UTC as written) of a
        text column; their integer ns kept for exact differences (``int_ticks``)."""
        ticks = np.zeros(len(fields), np.int64)
        out = np.full(len(fields), np.nan)
        for i, f in enumerate(fields):
            if f.lower() in MISSING:
                continue
            m = _CLOCK.match(f)
            if not m:
                raise InputError(self.sample_where(i), f"{f!r} is not a time like the "
                                                       f"column's first, {fields[0]!r}")
            sec = decimal.Decimal(m.group(4).replace(",", "."))
            ns = int((int(m.group(2)) * 3600 + int(m.group(3)) * 60) * 10 ** 9
                     + sec * 10 ** 9)
            if m.group(1):
                day = np.datetime64(m.group(1)[:10], "ns").astype(np.int64)
                ns += int(day)
            ticks[i] = ns
            out[i] = ns * 1e-9
        self._ticks = ticks
        self.unit = self.unit or "s"
        return out

    def decimal_offsets(self):
        """CSV: per sample, the value minus the first present one as exact decimals (the
        time of day costs no digits), None elsewhere or where a field is missing."""
        if not isinstance(self._values, list):
            return None
        dec = self.table.dialect.decimal if self.table.dialect else "."
        try:
            d = [decimal.Decimal(f.strip().replace(",", ".") if dec == "," else f.strip())
                 for f in self._values]
        except decimal.InvalidOperation:
            return None
        if not all(x.is_finite() for x in d):
            return None
        return d

    def int_ticks(self):
        """A timestamp's (or a clock time's) integer ns (exact differences), else None."""
        if getattr(self, "_ticks", None) is not None:
            return self._ticks
        return np.asarray(self._values, np.int64) if self.kind == "time" else None


@dc.dataclass
class Table:
    """A file's columns before any choice: ``columns`` by name, in the file's order;
    ``metadata``: [(where, key, value)] as written (checked by ``measured``); ``rows``: per
    row, its number in the file (CSV line numbers; None: 1, 2, ...). ``notes``: what the
    reader decided (the dialect sniffed...)."""
    path: str
    format: str                    # csv, parquet, mat, hdf5, mdf4
    header_where: str              # "FILE: row N" of the CSV header, or "FILE: schema"...
    columns: dict = dc.field(default_factory=dict)
    metadata: list = dc.field(default_factory=list)
    rows: list = None
    dialect: Dialect = None
    notes: list = dc.field(default_factory=list)
    skipped: list = dc.field(default_factory=list)   # variables that are not columns
    types: dict = dc.field(default_factory=dict)     # column -> its type, where not a number
    single_header: str = None      # CSV: the header, when it is one field (no delimiter)
    given_delimiter: str = None    # CSV: the delimiter given (--delimiter), not sniffed

    def add(self, col: Column):
        name = col.name
        if name in self.columns:
            k = 2
            while f"{name} ({k})" in self.columns:
                k += 1
            col.name = f"{name} ({k})"
            self.columns[name].duplicated = True
            col.duplicated = True
        self.columns[col.name] = col
        return col

    def find(self, name: str) -> list:
        """The columns ``name`` designates: the exact name; else with '/' and '.' taken
        alike and without a leading '/'; else every column whose last part is ``name``."""
        if name in self.columns:
            return [self.columns[name]]
        key = str(name).strip().lstrip("/")
        alike = [c for n, c in self.columns.items() if n.replace(".", "/") ==
                 key.replace(".", "/")]
        if alike:
            return alike
        return [c for c in self.columns.values() if c.group and c.base == key]

    def column_names(self, limit=30) -> str:
        names = list(self.columns)
        more = f", ... ({len(names) - limit} more)" if len(names) > limit else ""
        return ", ".join(names[:limit]) + more


def read_table(path, dialect=None) -> Table:
    """The raw table of the record file ``path`` (module doc), by its suffix."""
    path = str(path)
    if not Path(path).is_file():
        raise InputError(path, "no such file")
    dialect = Dialect.make(dialect)
    suffix = Path(path).suffix.lower()
    if suffix == ".parquet":
        return _parquet(path)
    if suffix == ".mat":
        return _mat(path)
    if suffix in (".h5", ".hdf5", ".he5", ".hdf"):
        return _hdf5(path, "hdf5")
    if suffix in (".mf4", ".mdf") or (suffix == ".dat" and _is_mdf(path)):
        return _mdf4(path)
    return _csv(path, dialect)


# ---------------------------------------------------------------------------------------------
# CSV
def _text(path) -> str:
    raw = Path(path).read_bytes()
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            text = raw.decode("utf-16")
        except UnicodeDecodeError as e:
            raise InputError(path, f"not a text file (UTF-16: {e.reason})") from None
        if "\x00" not in text:
            return text
    if b"\x00" in raw:
        at = raw.index(b"\x00")
        raise InputError(path, f"not a text file (a NUL byte at byte {at}; a binary format? "
                               f"Parquet, .mat, .h5 and .mf4 go by the file's suffix)")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        pass
    try:
        return raw.decode("cp1252")
    except UnicodeDecodeError as e:
        raise InputError(path, f"not a text file ({e.reason} at byte {e.start})") from None


def _split(line: str, d: str) -> list:
    if d == " ":
        return next(csv.reader([line.strip().replace("\t", " ")], delimiter=" ",
                               skipinitialspace=True))
    return next(csv.reader([line], delimiter=d, skipinitialspace=True))


def _blank(line: str, d=None) -> bool:
    s = line.strip()
    if not s:
        return True
    chars = set(s) - {" ", "\t"}
    return d is not None and chars <= {d}


def _trim(fields: list) -> list:
    while fields and not fields[-1].strip():
        fields = fields[:-1]
    return fields


def _sniff(header: str, sample: list, dialect: Dialect):
    """(delimiter, decimal, note): module doc."""
    d, note = dialect.delimiter, None
    if d is None:
        best = None
        for name in SNIFF_ORDER:
            c = DELIMITERS[name]
            n = len(_trim(_split(header, c)))
            if n < 2:
                continue
            fit = sum(1 for ln in sample if len(_trim(_split(ln, c))) == n or
                      len(_split(ln, c)) == n)
            share = fit / len(sample) if sample else 1.0
            if share >= SNIFF_SHARE:
                best = c
                break
            if best is None or share > best[1]:
                best = (c, share)
        if isinstance(best, tuple):
            best = best[0]
        d = best
        if d is not None and d != ",":
            note = f"CSV delimiter sniffed: {delimiter_name(d)}"
    m = dialect.decimal
    if m is None:
        m = "."
        if d not in (",", None):
            for ln in sample:
                if any(_DECIMAL_COMMA.match(f.strip()) for f in _split(ln, d)):
                    m = ","
                    note = (note or f"CSV delimiter {delimiter_name(d)}") + ", decimal comma"
                    break
    return d, m, note


def _csv(path, dialect: Dialect) -> Table:
    lines = _text(path).splitlines()
    meta_lines, header_no, k = [], None, 0
    for k, ln in enumerate(lines):
        s = ln.strip()
        if _blank(s):
            continue
        if s.startswith("#") or s.startswith('"#'):
            meta_lines.append((k + 1, s))
            continue
        header_no = k
        break
    if header_no is None:
        raise InputError(path, "empty file: no header line of column names")
    header = lines[header_no]
    sample = [ln for ln in lines[header_no + 1:header_no + 1 + 4 * SNIFF_LINES]
              if not _blank(ln) and not ln.strip().startswith("#")][:SNIFF_LINES]
    d, m, note = _sniff(header, sample, dialect)
    tb = Table(path, "csv", f"{path}: row {header_no + 1}", dialect=Dialect(d, m))
    if note:
        tb.notes.append(note)
    for lineno, s in meta_lines:
        if s.startswith('"') and d is not None:
            s = _split(s, d)[0].strip()
        elif d is not None and d != " ":
            s = s.rstrip(d + " \t")
        key, sep, value = s[1:].partition(":")
        if not sep:
            raise InputError(f"{path}: row {lineno}",
                             f"metadata line must read '# key: value', got {s!r}")
        tb.metadata.append((f"{path}: row {lineno}", key.strip(), value.strip().strip('"')))
    names = [n.strip() for n in (_trim(_split(header, d)) if d else [header.strip()])]
    if len(names) == 1:
        tb.single_header = header.strip()
        tb.given_delimiter = dialect.delimiter
    ncol = len(names)
    fields, rows, units = [[] for _ in names], [], None
    for k in range(header_no + 1, len(lines)):
        ln = lines[k]
        if _blank(ln, d):
            continue
        if ln.strip().startswith("#"):
            raise InputError(f"{path}: row {k + 1}", "metadata line after the header (a '#' "
                                                     "line belongs before the header)")
        f = _split(ln, d) if d else [ln.strip()]
        if len(f) > ncol and not any(x.strip() for x in f[ncol:]):
            f = f[:ncol]
        if len(f) != ncol:
            raise InputError(f"{path}: row {k + 1}",
                             f"{len(f)} fields where the header has {ncol} (truncated or "
                             f"extra data{_delim_hint(d)})")
        if not rows and units is None and _units_line(f):
            units = [x.strip() for x in f]
            tb.notes.append(f"row {k + 1} read as the columns' units")
            continue
        for j, x in enumerate(f):
            fields[j].append(x)
        rows.append(k + 1)
    tb.rows = rows
    for j, n in enumerate(names):
        tb.add(Column(tb, n or f"(column {j + 1})", fields[j],
                      unit=units[j] if units else ""))
    return tb


def _delim_hint(d):
    return f"; delimiter {delimiter_name(d)}: --delimiter to give another" if d else ""


def _units_line(fields) -> bool:
    """A line of units: every field a unit (pint's or the native suffixes) or empty, at least
    one not empty."""
    vals = [x.strip() for x in fields]
    if not any(vals):
        return False
    for v in vals:
        if v.lower() in MISSING:
            continue
        try:
            float(v.replace(",", "."))
            return False
        except ValueError:
            pass
        if len(v) > 16 or not re.search(r"[A-Za-z%°]", v) or not is_unit(v.strip("[]() ")):
            return False
    return True


# ---------------------------------------------------------------------------------------------
# Parquet
def _parquet(path) -> Table:
    import pyarrow as pa
    import pyarrow.parquet as pq
    try:
        table = pq.read_table(path)
    except (pa.ArrowException, OSError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InputError(path, f"not a readable Parquet file ({first})") from None
    tb = Table(path, "parquet", f"{path}: schema")
    for k, v in (table.schema.metadata or {}).items():
        key, value = k.decode(errors="replace"), v.decode(errors="replace").strip()
        if key not in PARQUET_OWN_KEYS:
            tb.metadata.append((f"{path}: schema metadata", key, value))
    for name, col in zip(table.column_names, table.columns):
        name = str(name).strip()
        typ = col.type
        arr = col.combine_chunks() if col.num_chunks != 1 else col.chunk(0)
        if pa.types.is_timestamp(typ):
            ticks = arr.cast(pa.timestamp("ns")).cast(pa.int64())
            nulls = ticks.is_null().to_numpy(zero_copy_only=False)
            vals = ticks.fill_null(0).to_numpy(zero_copy_only=False)
            c = Column(tb, name, vals, kind="time", unit="s")
            num = vals.astype(float) * 1e-9
            num[nulls] = np.nan
            c._numbers = num
            c._nulls = nulls
            tb.add(c)
            continue
        if pa.types.is_floating(typ) or pa.types.is_integer(typ) or pa.types.is_boolean(typ) \
                or pa.types.is_decimal(typ):
            nulls = arr.is_null().to_numpy(zero_copy_only=False)
            vals = arr.cast(pa.float64()).fill_null(float("nan")).to_numpy(zero_copy_only=False)
            vals = np.array(vals, float)
            vals[nulls] = np.nan
            tb.add(Column(tb, name, vals))
        else:
            tb.types[name] = str(typ)
            tb.add(Column(tb, name, np.empty(len(arr)), kind="text"))
    return tb


# ---------------------------------------------------------------------------------------------
# MATLAB
def _mat(path) -> Table:
    with open(path, "rb") as f:
        head = f.read(128)
    import h5py
    if b"MATLAB 7.3" in head or h5py.is_hdf5(path):
        return _hdf5(path, "mat")
    import scipy.io
    try:
        data = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False,
                                chars_as_strings=True)
    except (ValueError, TypeError, OSError, NotImplementedError) as e:
        raise InputError(path, f"not a readable MATLAB file ({type(e).__name__}: "
                               f"{str(e).splitlines()[0] if str(e) else ''})") from None
    tb = Table(path, "mat", f"{path}: variables")
    for name, v in data.items():
        if name.startswith("__"):
            continue
        _mat_var(tb, name, v, "")
    return tb


def _mat_var(tb, name, v, group):
    import scipy.io.matlab as sm
    full = f"{group}.{name}" if group else name
    if isinstance(v, sm.mat_struct):
        if name == "metadata" and not group:
            for f in v._fieldnames:
                tb.metadata.append((f"{tb.path}: variable metadata.{f}", f,
                                    _mat_text(getattr(v, f))))
            return
        for f in v._fieldnames:
            _mat_var(tb, f, getattr(v, f), full)
        return
    if isinstance(v, str):
        _text_metadata(tb, f"{tb.path}: variable {full}", name, v, group)
        return
    a = np.asarray(v)
    if a.dtype.kind in "biuf" and a.ndim == 1 and a.size >= 1:
        tb.add(Column(tb, full, a.astype(float), group=group, label="sample", base=name))
        return
    if a.dtype.kind in "U" and a.size == 1:
        _text_metadata(tb, f"{tb.path}: variable {full}", name, str(a.item()), group)
        return
    tb.skipped.append(f"{full} ({'x'.join(map(str, a.shape)) or 'scalar'} {a.dtype.kind})")


def _mat_text(v) -> str:
    a = np.asarray(v)
    return str(a.item() if a.size == 1 else v).strip()


def _text_metadata(tb, where, name, text, group):
    """A string variable: the record's metadata when it is ``metadata`` (``key: value``
    lines) or named by a metadata key; otherwise nothing."""
    text = str(text)
    if name == "metadata" and not group:
        for ln in re.split(r"[\n;]+", text):
            if ln.strip():
                key, sep, value = ln.strip().lstrip("#").partition(":")
                if not sep:
                    raise InputError(where, f"metadata must read 'key: value' lines, got "
                                            f"{ln.strip()!r}")
                tb.metadata.append((where, key.strip(), value.strip()))
    elif name in METADATA_KEYS:
        tb.metadata.append((where, name, text.strip()))
    else:
        tb.skipped.append(f"{name} (text)")


# ---------------------------------------------------------------------------------------------
# HDF5 (and MATLAB v7.3)
def _hdf5(path, fmt) -> Table:
    import h5py
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise InputError(path, f"not a readable HDF5 file ({str(e).splitlines()[0]})") from None
    tb = Table(path, fmt, f"{path}: datasets" if fmt == "hdf5" else f"{path}: variables")
    sep = "." if fmt == "mat" else "/"
    with f:
        def attrs(obj, where):
            for k, v in obj.attrs.items():
                if k in METADATA_KEYS:
                    tb.metadata.append((f"{where} attribute {k}", k, _attr_text(v)))
                elif k == "metadata":
                    _text_metadata(tb, f"{where} attribute metadata", "metadata",
                                   _attr_text(v), "")

        attrs(f, f"{path}:")

        def visit(name, obj):
            if name.startswith(("#refs#", "#subsystem#")):
                return
            where = f"{path}: {name}"
            parent = name.rsplit("/", 1)[0] if "/" in name else ""
            if isinstance(obj, h5py.Group):
                attrs(obj, where)
                return
            attrs(obj, where)
            mclass = _attr_text(obj.attrs.get("MATLAB_class", b""))
            col = name.replace("/", sep)
            if mclass == "char" or obj.dtype.kind in "SUO":
                text = _h5_text(obj, mclass)
                base = name.rsplit("/", 1)[-1]
                if text is not None and (base == "metadata" or base in METADATA_KEYS):
                    _text_metadata(tb, where, base, text, parent)
                else:
                    tb.skipped.append(f"{col} (text)")
                return
            if obj.dtype.names:          # a compound (table) dataset: its fields
                if obj.ndim != 1:
                    tb.skipped.append(f"{col} ({'x'.join(map(str, obj.shape))} table)")
                    return
                data = obj[()]
                for fld in obj.dtype.names:
                    a = np.asarray(data[fld])
                    c = f"{col}/{fld}"
                    if a.dtype.kind in "biuf" and a.ndim == 1:
                        tb.add(Column(tb, c, a.astype(float), group=name, label="sample",
                                      unit=_unit_attr(obj, fld), base=fld))
                    else:
                        tb.types[c] = str(a.dtype)
                        tb.add(Column(tb, c, np.empty(len(a)), group=name, kind="text",
                                      label="sample", base=fld))
                return
            shape = obj.shape
            if obj.dtype.kind not in "biuf" or len(shape) not in (1, 2) or \
                    (len(shape) == 2 and min(shape) != 1) or obj.size < 2 or \
                    mclass in ("cell", "struct"):
                tb.skipped.append(f"{col} ({'x'.join(map(str, shape)) or 'scalar'} "
                                  f"{mclass or obj.dtype})")
                return
            tb.add(Column(tb, col, np.asarray(obj[()], float).ravel(), group=parent,
                          label="sample", unit=_unit_attr(obj), base=name.rsplit("/", 1)[-1]))

        try:
            f.visititems(visit)
        except (OSError, KeyError, TypeError) as e:
            raise InputError(path, f"cannot read the HDF5 file ({type(e).__name__}: "
                                   f"{str(e).splitlines()[0] if str(e) else ''})") from None
    return tb


def _attr_text(v) -> str:
    if isinstance(v, bytes):
        return v.decode(errors="replace").strip()
    a = np.asarray(v)
    if a.dtype.kind == "S":
        return b"".join(a.ravel().tolist()).decode(errors="replace").strip()
    if a.size == 1:
        return str(a.item()).strip()
    return str(v).strip()


def _unit_attr(obj, field=None) -> str:
    for k in ("units", "unit", "Units", "Unit"):
        if field is not None:
            k2 = f"{field}_{k}"
            if k2 in obj.attrs:
                return _attr_text(obj.attrs[k2])
            continue
        if k in obj.attrs:
            return _attr_text(obj.attrs[k])
    return ""


def _h5_text(obj, mclass):
    try:
        v = obj[()]
    except (OSError, TypeError):
        return None
    if mclass == "char":
        a = np.asarray(v, dtype=np.uint16)
        return "".join(chr(c) for c in a.T.ravel() if c)
    return _attr_text(v)


# ---------------------------------------------------------------------------------------------
# MDF4
def _is_mdf(path) -> bool:
    with open(path, "rb") as f:
        return f.read(8).startswith(b"MDF")


def _mdf4(path) -> Table:
    try:
        from asammdf import MDF
    except ImportError:
        raise InputError(path, "reading MDF4 needs asammdf (make install)") from None
    try:
        mdf = MDF(path)
    except Exception as e:      # asammdf raises many kinds on a foreign file
        raise InputError(path, f"not a readable MDF file ({type(e).__name__}: "
                               f"{str(e).splitlines()[0] if str(e) else ''})") from None
    tb = Table(path, "mdf4", f"{path}: channels")
    with mdf:
        _mdf_metadata(tb, getattr(mdf.header, "comment", "") or "")
        entries = []
        for name, occ in mdf.channels_db.items():
            for g, i in occ:
                if mdf.masters_db.get(g) == i:
                    continue
                entries.append((name, g, i, len(occ)))
        entries.sort(key=lambda e: (e[1], e[2]))
        names = {}
        for name, g, i, nocc in entries:
            names.setdefault(name, set()).add(g)
        times = {}
        for name, g, i, _ in entries:
            label = name if len(names[name]) == 1 else f"{name} (group {g})"
            if label in tb.columns:
                continue
            try:
                sig = mdf.get(name, group=g, index=i)
            except Exception as e:   # asammdf: conversion and read errors of many kinds
                tb.skipped.append(f"{label} ({type(e).__name__})")
                continue
            if g not in times:
                ts = np.asarray(sig.timestamps, float)
                times[g] = Column(tb, f"(master of group {g})", ts, group="", label="sample",
                                  unit="s")
            s = np.asarray(sig.samples)
            time = times[g]
            if s.dtype.kind in "biuf" and s.ndim == 1:
                c = Column(tb, label, s.astype(float), time=time, label="sample",
                           unit=str(sig.unit or ""), group=f"group {g}", base=name)
            else:
                tb.types[label] = str(s.dtype)
                c = Column(tb, label, np.empty(len(s)), time=time, label="sample",
                           kind="text", group=f"group {g}", base=name)
            tb.add(c)
        for g, tc in times.items():         # the master named by what it times
            members = [c.name for c in tb.columns.values() if c.time is tc]
            more = ", ..." if len(members) > 3 else ""
            tc.name = f"master of group {g} ({', '.join(members[:3])}{more})"
    return tb


def _mdf_metadata(tb, comment: str):
    """Metadata keys from the MDF header comment: ``<e name="key">value</e>`` properties and
    ``key: value`` lines (of the text or its ``<TX>``); other text is not metadata."""
    where = f"{tb.path}: header comment"
    seen = set()
    for k, v in re.findall(r'<e\s+name="([^"]+)"[^>]*>([^<]*)</e>', comment):
        if k in METADATA_KEYS and k not in seen:
            tb.metadata.append((where, k, v.strip()))
            seen.add(k)
    tx = re.findall(r"<TX>(.*?)</TX>", comment, re.S)
    text = "\n".join(tx) if tx else (comment if "<" not in comment else "")
    for ln in text.splitlines():
        k, sep, v = ln.strip().lstrip("#").partition(":")
        k = k.strip()
        if sep and k in METADATA_KEYS and k not in seen:
            tb.metadata.append((where, k, v.strip()))
            seen.add(k)
