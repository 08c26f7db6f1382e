"""Which column of a record is which channel of the measured-data vocabulary, in which unit:
the channel map (``--map MAP.yaml``, ``load``) and, where it says nothing, the native names
(``native``); ``apply`` chooses a table's columns (``readers.Table``) by both.

The map (every key optional but ``channels``' entries' ``column`` and ``unit``)::

    time: {column: Time, unit: ms}          # the time column and its unit; any origin
    channels:                               # vocabulary column -> the file's column
      pedal_force_N: {column: PED_FORCE, unit: lbf, scale: -1.0, offset: 0.0}
      rudder_deg:    {column: RUD_POS, unit: deg}
      pcu_xa_m:      {column: fast/PCU_XA, unit: mm, time: fast/Time}   # its own time base
    metadata: {maneuver: pedal_release, flight_case: ground, yaw_damper: "off",
               turbulence: "off"}

The value of a mapped channel, in the vocabulary column's unit (its suffix: ``rudder_deg`` in
deg, ``pedal_force_N`` in N, ``pcu_xa_m`` in m)::

    vocab = scale * convert(raw, unit -> vocabulary unit) + offset

that is, the file's number ``raw`` is first converted from the map's ``unit`` to the
vocabulary column's unit by pint (``units.si_factor``; a unit with an offset such as degC
converts with it), then multiplied by ``scale`` (e.g. -1 for a sign convention) and shifted
by ``offset``, which is in the vocabulary column's unit (``pcu_xa_m: {unit: mm, offset:
0.002}`` adds 2 mm). Defaults: scale 1, offset 0.

``time`` is the time column in its ``unit`` (the origin is subtracted later, so a time of day
is fine; without ``column``, the unit of a bare ``Time``/``t`` column the names find); for
MDF4 the time base is each channel's master (s) and ``time`` may be left out. A channel's
own ``time`` names the column of its own time base (same unit as ``time``), for files whose
channels are sampled on separate time vectors. ``column`` names a
CSV/Parquet column, a MATLAB variable (``struct.field``), an HDF5 dataset by path
(``group/sub/ds``, or by its last part where that is unique) or an MDF4 channel. Units are
pint's, case-sensitive (``ms`` is not ``Ms``); the vocabulary's angles need an angle unit
(deg, rad, arcmin...), since pint counts angles as dimensionless.

``metadata`` holds the test conditions the file lacks; the file's own (``#`` lines, Parquet
schema, HDF5/MATLAB attributes or variables, MDF4 header comment) fill what the map leaves
out, and where both give a key the map's value is used (a note says so).

Refused with an ``InputError`` naming the map file and the key's path (``MAP: channels.
pedal_force_N.unit``): a key not listed above, a vocabulary name that is not one, a missing
``column`` or ``unit``, a unit pint does not know or of another dimension, a scale or offset
that is not a finite number (or a zero scale), a metadata key or value ``measured`` refuses;
and, when applied, a column not in the file (the message lists the file's columns) or one
that names several.

Without a map (and for every vocabulary channel the map leaves out) a column is a channel
when its name is a vocabulary signal and a unit (``measured.CHANNELS``): the unit after the
last underscore (``rudder_deg``) or in brackets (``Rudder [deg]``, ``rudder (deg)``), names
and units matched case-insensitively and with spaces or hyphens for underscores
(``Rudder_Deg``, ``rudder deg``, ``PEDAL-FORCE_LBF``), any pint unit of the right dimension
(``yaw_rate_deg/s``); a unit the file gives the column (a CSV line of units, an HDF5
``units`` attribute, MDF4's) serves where the name has none. The time is ``t`` or ``time``
with a time unit (``t_s``, ``t_ms``, ``Time [s]``); a bare ``t``/``Time``/``time`` column is
taken in seconds when no column names a time unit (a note says so). A vocabulary name with a
unit of the wrong dimension (``pedal_pos_deg``) is refused; two columns of one signal are
refused; every other column (no unit, a suffix that is not a unit, a name outside the
vocabulary: ``mach``, ``oat_degC``, ``wow``, ``ay_raw``) is listed once and ignored.
"""
from __future__ import annotations

import dataclasses as dc
import math
import re
from pathlib import Path

from ..errors import InputError
from .. import units as U
from . import vocabulary as V
from .readers import SNIFF_ORDER, delimiter_name
from .vocabulary import ci_units, is_unit

MAP_KEYS = ("time", "channels", "metadata")
TIME_KEYS = ("column", "unit")
CHANNEL_KEYS = ("column", "unit", "scale", "offset", "time")
TIME_NAMES = ("t", "time")
# pint expressions of the vocabulary's unit suffixes (measured.UNITS)
PINT_OF = {"s": "s", "ms": "ms", "m": "m", "mm": "mm", "um": "um", "in": "inch", "ft": "ft",
           "mps": "m/s", "inps": "inch/s", "mps2": "m/s**2", "g": "standard_gravity",
           "rad": "rad", "deg": "deg", "radps": "rad/s", "degps": "deg/s", "N": "N",
           "lbf": "lbf", "Nm": "N*m", "Pa": "Pa", "psi": "psi", "J": "J"}
_ANGLES = ("radian", "degree", "arcminute", "arcsecond", "turn", "revolution", "gradian",
           "grade", "angular_minute", "angular_second")


def vocabulary() -> dict:
    """Vocabulary column ('rudder_deg') -> (signal 'rudder', unit suffix 'deg')."""
    m = V
    return {f"{k}_{u}": (k, u) for k, u in m.CHANNELS.items()}


@dc.dataclass(frozen=True)
class Entry:
    """One entry of a map: the file's ``column``, its ``unit`` (pint), ``scale``, ``offset``
    (in the vocabulary column's unit: vocab = scale * convert(raw) + offset), its own ``time``
    column (or None). ``key``: its path in the map file."""
    key: str
    column: str
    unit: str
    scale: float = 1.0
    offset: float = 0.0
    time: str = None


@dc.dataclass
class ChannelMap:
    path: str
    time: Entry = None                     # None: the native time name, or MDF4's masters
    channels: dict = dc.field(default_factory=dict)     # vocabulary column -> Entry
    metadata: dict = dc.field(default_factory=dict)     # key -> value (checked)

    def where(self, key: str) -> str:
        return f"{self.path}: {key}"


def load(path) -> ChannelMap:
    """The map file ``path``, checked (module doc)."""
    import yaml
    path = str(path)
    if not Path(path).is_file():
        raise InputError(path, "no such map file")
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8-sig"))
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f": line {mark.line + 1}" if mark is not None else ""
        raise InputError(f"{path}{at}", f"not valid YAML ({getattr(e, 'problem', None) or e})") \
            from None
    except UnicodeDecodeError as e:
        raise InputError(path, f"not a text file ({e.reason})") from None
    cm = ChannelMap(path)
    if doc is None:
        doc = {}
    if not isinstance(doc, dict):
        raise InputError(path, f"a map is a mapping of {', '.join(MAP_KEYS)}, got "
                               f"{type(doc).__name__}")
    _keys(cm, "", doc, MAP_KEYS)
    if doc.get("time") is not None:
        cm.time = _entry(cm, "time", doc["time"], TIME_KEYS, "s", need_column=False)
    chans = doc.get("channels") or {}
    if not isinstance(chans, dict):
        raise InputError(cm.where("channels"), "must map vocabulary columns to entries")
    vocab = vocabulary()
    for name, e in chans.items():
        if name not in vocab:
            raise InputError(cm.where(f"channels.{name}"),
                             f"{name!r} is not a vocabulary column (known: "
                             f"{', '.join(vocab)})")
        cm.channels[name] = _entry(cm, f"channels.{name}", e, CHANNEL_KEYS, vocab[name][1])
    cols = {}
    for name, e in cm.channels.items():
        if e.column in cols:
            raise InputError(cm.where(f"channels.{name}.column"),
                             f"column {e.column!r} is mapped to {cols[e.column]} already")
        cols[e.column] = name
    meta = doc.get("metadata") or {}
    if not isinstance(meta, dict):
        raise InputError(cm.where("metadata"), "must be a mapping of test conditions")
    m = V
    for k, v in meta.items():
        value = _meta_value(v)
        cm.metadata[str(k)] = m.check_metadata(cm.where(f"metadata.{k}"), str(k), value,
                                                cm.metadata)
    return cm


def _meta_value(v) -> str:
    if isinstance(v, bool):              # YAML 1.1 reads an unquoted off as false
        return "on" if v else "off"
    return str(v).strip() if v is not None else ""


def _keys(cm, prefix, d, allowed):
    for k in d:
        if k not in allowed:
            key = f"{prefix}.{k}" if prefix else str(k)
            raise InputError(cm.where(key), f"unknown key {k!r} (allowed: "
                                            f"{', '.join(allowed)})")


def _number(cm, key, v, default):
    if v is None:
        return default
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(cm.where(key), f"must be a finite number, got {v!r}")
    return float(v)


def _entry(cm, key, e, allowed, vocab_unit, need_column=True) -> Entry:
    if isinstance(e, str) and need_column:
        raise InputError(cm.where(key), f"must be a mapping {{column: ..., unit: ...}}, got "
                                        f"{e!r}")
    if not isinstance(e, dict):
        raise InputError(cm.where(key), f"must be a mapping of {', '.join(allowed)}, got "
                                        f"{e!r}")
    _keys(cm, key, e, allowed)
    col = e.get("column")
    if col is None and need_column:
        raise InputError(cm.where(f"{key}.column"), "missing: the file's column")
    if col is not None and (isinstance(col, (dict, list, bool)) or not str(col).strip()):
        raise InputError(cm.where(f"{key}.column"), f"must be a column name, got {col!r}")
    unit = e.get("unit")
    if unit is None:
        if need_column:
            raise InputError(cm.where(f"{key}.unit"), f"missing: the column's unit (e.g. "
                                                      f"{PINT_OF.get(vocab_unit, vocab_unit)})")
        unit = "s"
    if isinstance(unit, (dict, list, bool)):
        raise InputError(cm.where(f"{key}.unit"), f"must be a unit, got {unit!r}")
    unit = str(unit).strip()
    factor(unit, vocab_unit, cm.where(f"{key}.unit"), pint_only=True)   # checked now
    scale = _number(cm, f"{key}.scale", e.get("scale"), 1.0)
    if scale == 0.0:
        raise InputError(cm.where(f"{key}.scale"), "must not be 0")
    offset = _number(cm, f"{key}.offset", e.get("offset"), 0.0)
    t = e.get("time")
    if t is not None and (isinstance(t, (dict, list, bool)) or not str(t).strip()):
        raise InputError(cm.where(f"{key}.time"), f"must be a column name, got {t!r}")
    return Entry(key, None if col is None else str(col).strip(), unit, scale, offset,
                 None if t is None else str(t).strip())


def factor(unit: str, vocab_unit: str, where: str, pint_only=False):
    """(factor, offset): value in ``vocab_unit`` (a vocabulary suffix: deg, N, m, radps,
    mps2, rad, s) = factor * value in ``unit`` + offset. A suffix of ``measured.UNITS``
    (matched case-insensitively unless ``pint_only``) converts by that table's factors (the
    native names' exact figures); any other unit through pint. The wrong dimension:
    ``InputError`` at ``where``."""
    m = V
    vdim, vf = m.UNITS[vocab_unit]
    key = unit if unit in m.UNITS else (None if pint_only else ci_units().get(unit.lower()))
    if key is not None and not pint_only:
        dim, f = m.UNITS[key]
        if dim != vdim:
            raise InputError(where, f"unit '{unit}' is a {dim}, not a {vdim}")
        return f / vf, 0.0
    target = PINT_OF[vocab_unit]
    if vdim in ("angle", "rate") and not _has_angle(unit):
        raise InputError(where, f"unit '{unit}' is not an angle{'' if vdim == 'angle' else ' rate'}"
                                f" (expected something like {target})")
    return U.si_factor(unit, target, where)


def _has_angle(unit: str) -> bool:
    try:
        u = U.registry().parse_units(unit)
    except Exception:      # pint's own error is raised by si_factor, naming where
        return True
    return any(any(a in str(n) for a in _ANGLES) for n in u._units)


# ---------------------------------------------------------------------------------------------
# native names
_BRACKETS = re.compile(r"^(.*?)\s*[\[(]\s*([^\])]*?)\s*[\])]\s*$")


def split_name(name: str):
    """(signal, unit) of a column name: ``Rudder [deg]`` -> ('rudder', 'deg'), ``t_ms`` ->
    ('t', 'ms'), ``pedal force lbf`` -> ('pedal_force', 'lbf'), ``mach`` -> ('mach', '').
    The signal is lower case, the unit as written."""
    s = name.strip().strip('"').strip()
    b = _BRACKETS.match(s)
    if b and b.group(1):
        sig, unit = b.group(1), b.group(2)
        return _norm(sig), unit.strip()
    n = re.sub(r"[\s\-]+", "_", s)
    n = re.sub(r"_+", "_", n).strip("_")
    sig, sep, unit = n.rpartition("_")
    if not sep or not sig:
        return n.lower(), ""
    return sig.lower(), unit


def _norm(s):
    n = re.sub(r"[\s\-]+", "_", s.strip())
    return re.sub(r"_+", "_", n).strip("_").lower()


@dc.dataclass
class Native:
    """What a column's name says: ``target`` ('t_s', a vocabulary column, or None: ignored),
    the unit, its conversion, and why it is ignored."""
    target: str
    unit: str = ""
    factor: float = 1.0
    offset: float = 0.0
    why: str = ""                  # why ignored ("no unit", "'raw' is not a unit")
    bare_time: bool = False        # t/time with no unit: seconds assumed


def native(col, where=None) -> Native:
    """The native reading of column ``col`` (a ``readers.Column``; module doc)."""
    where = where or col.where
    vocab = {s: (f"{s}_{u}", u) for s, u in V.CHANNELS.items()}
    name = col.base if col.group else col.name
    sig, unit = split_name(name)
    if not unit or (sig not in vocab and sig not in TIME_NAMES):
        whole = _norm(name)
        hit = _prefix(whole, name, vocab)
        if hit is not None:
            sig, unit = hit
        elif whole in vocab or whole in TIME_NAMES:
            sig, unit = whole, ""
    if sig in TIME_NAMES:
        unit = unit or col.unit
        if not unit:
            return Native("t_s", "s", 1.0, 0.0, bare_time=True)
        if not is_unit(unit):
            return Native(None, unit, why=f"'{unit}' is not a unit")
        f, z = factor(unit, "s", f"{where}: {sig} must be a time (t_s)")
        return Native("t_s", unit, f, z)
    if sig not in vocab:
        return Native(None, unit, why="")
    target, vunit = vocab[sig]
    unit = unit or col.unit
    if not unit:
        return Native(None, "", why=f"no unit (name it {target}, or map it)")
    if not is_unit(unit):
        return Native(None, unit, why=f"'{unit}' is not a unit")
    try:
        f, z = factor(unit, vunit, where)
    except InputError:
        dim = V.UNITS[vunit][0]
        raise InputError(where, f"{sig} is {_a(dim)}, not {_a(_dimension(unit))} (unit "
                                f"'{unit}'; expected {target})") from None
    return Native(target, unit, f, z)


def _a(word):
    return f"an {word}" if word[:1] in "aeiou" else f"a {word}"


def _dimension(unit) -> str:
    """What a unit measures: the native table's name (length, angle...), else pint's."""
    key = unit if unit in V.UNITS else ci_units().get(unit.lower())
    if key is not None:
        return V.UNITS[key][0]
    try:
        u = U.registry().parse_units(unit)
    except Exception:      # pint's failures are many kinds; a unit it does not know
        return "unknown unit"
    if _has_angle(unit) and str(u.dimensionality) == "dimensionless":
        return "angle"
    return str(u.dimensionality).replace("[", "").replace("]", "")


def _prefix(whole, name, vocab):
    """(signal, unit) where the name is a vocabulary signal and then a unit with '_' for
    '/' (``yaw_rate_deg_s``), else None."""
    for s in sorted(list(vocab) + list(TIME_NAMES), key=len, reverse=True):
        if whole.startswith(s + "_"):
            rest = name.strip()[len(s) + 1:]
            for cand in (rest, rest.replace("_", "/")):
                if is_unit(cand):
                    return s, cand
    return None


# ---------------------------------------------------------------------------------------------
@dc.dataclass
class Pick:
    """A column chosen for ``target`` ('t_s' or a vocabulary column), with its conversion:
    value in the target's unit = factor * file value + offset. ``time``: its own time base
    (a 't_s' Pick), None where it is the selection's ``time``."""
    target: str
    column: object
    factor: float = 1.0
    offset: float = 0.0
    source: str = ""               # "map channels.X" or "name"
    time: "Pick" = None


@dc.dataclass
class Selection:
    """The columns a record uses: ``time`` (None: every channel has its own), ``channels``
    (vocabulary column -> Pick, each with its time base set), the columns ignored (name and
    why) and notes."""
    time: Pick
    channels: dict
    ignored: list
    notes: list


def apply(tb, cmap: ChannelMap = None) -> Selection:
    """Choose the columns of table ``tb`` (``readers.Table``) by the map and the native
    names (module doc); each channel's time base is found: its map ``time``, its own (MDF4),
    the time column of its group (HDF5, MATLAB structs), else the record's time column."""
    if tb.single_header is not None:
        raise InputError(f"{tb.header_where}, column t_s",
                         "missing required column t_s" + _one_column(tb))
    cm = cmap or ChannelMap("")
    notes, used = [], set()
    picks = {}
    for target, e in cm.channels.items():
        col = _find(tb, cm, f"{e.key}.column", e.column)
        f, z = factor(e.unit, vocabulary()[target][1], cm.where(f"{e.key}.unit"),
                      pint_only=True)
        picks[target] = Pick(target, col, e.scale * f, e.scale * z + e.offset, f"map {e.key}")
        used.add(col.name)
    mdf = tb.format == "mdf4"
    main, group_times = None, {}
    tf = tz = None
    if cm.time is not None:
        tf, tz = factor(cm.time.unit, "s", cm.where("time.unit"), pint_only=True)
        if mdf:
            notes.append(f"{cm.path}: time not used: in MDF4 each channel's time base is "
                         f"its group's master (s)")
        elif cm.time.column is not None:
            cols = tb.find(cm.time.column)
            if not cols:
                _find(tb, cm, "time.column", cm.time.column)
            if len(cols) == 1:
                main = Pick("t_s", _single(cols[0]), tf, tz, "map time")
            else:
                groups = [c.group for c in cols]
                if len(set(groups)) < len(groups):
                    _find(tb, cm, "time.column", cm.time.column)   # ambiguous: refused
                group_times = {c.group: Pick("t_s", c, tf, tz, "map time") for c in cols}
            used.update(c.name for c in cols)
    for target, e in cm.channels.items():
        if e.time is not None:
            tcol = _find(tb, cm, f"{e.key}.time", e.time)
            ttf, ttz = (tf, tz) if tf is not None else (1.0, 0.0)
            if tf is None:
                nat = native(tcol)
                if nat.target == "t_s":
                    ttf, ttz = nat.factor, nat.offset
            picks[target].time = Pick("t_s", tcol, ttf, ttz, f"map {e.key}.time")
            used.add(tcol.name)
    ignored, native_times, bare = [], [], []
    for col in tb.columns.values():
        if col.name in used:
            continue
        nat = native(col)
        if nat.target == "t_s":
            if mdf or (cm.time is not None and cm.time.column is not None):
                ignored.append((col.name, "a time column besides the map's"
                                if not mdf else "MDF4 times are the masters"))
            elif nat.bare_time:
                bare.append((col, nat))
            else:
                native_times.append((col, nat))
            continue
        if nat.target is None:
            ignored.append((col.name, nat.why))
            continue
        if nat.target in picks:
            p = picks[nat.target]
            if p.source.startswith("map"):
                ignored.append((col.name, f"the map's {p.column.name} is {nat.target}"))
                continue
            if p.column.group == col.group:
                raise InputError(col.where, f"the same signal as column {p.column.name} "
                                            f"({nat.target})")
            raise InputError(col.where, f"the same signal as column {p.column.name} "
                                        f"({nat.target}; a map names the one to use)")
        picks[nat.target] = Pick(nat.target, _single(col), nat.factor, nat.offset, "name")
    if not mdf and main is None and not group_times:
        cands = native_times or bare
        if native_times and bare:
            ignored.extend((c.name, "a time column besides " + native_times[0][0].name)
                           for c, _ in bare)
        if cands and cm.time is not None and tf is not None:    # time: {unit: ...} only
            cands = [(c, Native("t_s", cm.time.unit, tf, tz)) if n.bare_time else (c, n)
                     for c, n in cands]
        if cands:
            groups = [c.group for c, _ in cands]
            if len(cands) == 1 or len(set(groups)) < len(groups):
                if len(cands) > 1:
                    a, b = cands[0][0], cands[1][0]
                    if a.group == b.group:
                        raise InputError(b.where, f"the same signal as column {a.name} (t_s)")
                col, nat = cands[0]
                main = Pick("t_s", _single(col), nat.factor, nat.offset, "name")
            else:
                group_times = {c.group: Pick("t_s", c, n.factor, n.offset, "name")
                               for c, n in cands}
            for c, n in cands:
                if n.bare_time:
                    notes.append(f"column {c.name}: no unit, taken in seconds (t_ms, "
                                 f"'Time [ms]' or a map say otherwise)")
    for p in picks.values():
        _time_base(tb, p, main, group_times)
    if not mdf and main is None and not group_times and \
            not all(p.time is not None for p in picks.values()):
        raise InputError(f"{tb.header_where}, column t_s",
                         "missing required column t_s" + _no_time_hint(tb, cm))
    if group_times and main is None:
        main = None      # every channel has its own group's time
    return Selection(main, picks, ignored, notes)


def _single(col):
    if col.duplicated:
        raise InputError(col.where, "column given twice (which one is meant?)")
    return col


def _find(tb, cm, key, name):
    cols = tb.find(name)
    if not cols:
        raise InputError(cm.where(key), f"column {name!r} is not in {tb.path} (its columns: "
                                        f"{tb.column_names() or 'none'}){_one_column(tb)}")
    if len(cols) > 1:
        raise InputError(cm.where(key), f"{name!r} names {len(cols)} columns of {tb.path}: "
                                        f"{', '.join(c.name for c in cols)} (give the path)")
    return _single(cols[0])


def _time_base(tb, p: Pick, main, group_times):
    col = p.column
    if p.time is None:
        if col.time is not None:
            p.time = Pick("t_s", col.time, 1.0, 0.0, "master")
        elif col.group in group_times and len(group_times[col.group].column) == len(col):
            p.time = group_times[col.group]
        elif main is not None:
            p.time = main
        elif group_times:
            raise InputError(col.where, f"no time base: no time column in its group "
                                        f"{col.group or '(top)'} (time columns: "
                                        f"{', '.join(g.column.name for g in group_times.values())}"
                                        f"; a map's channels.{p.target}.time names one)")
        else:
            return
    n, m = len(col), len(p.time.column)
    if n != m:
        raise InputError(col.where, f"{n} samples where its time base {p.time.column.name} has "
                                    f"{m} (a channel on its own time base: channels."
                                    f"{p.target}.time in a map)")


def _one_column(tb) -> str:
    """The hint for a CSV header that no delimiter split."""
    if tb.single_header is None:
        return ""
    if tb.given_delimiter is not None:
        return (f": the header is one column ({tb.single_header[:60]!r}) with the delimiter "
                f"given, {delimiter_name(tb.given_delimiter)} (without --delimiter it is "
                f"sniffed)")
    return (f": the header is one column ({tb.single_header[:60]!r}); delimiters tried: "
            f"{', '.join(SNIFF_ORDER)}, none splits the header and the rows alike "
            f"(--delimiter gives it)")


def _no_time_hint(tb, cm) -> str:
    if tb.single_header is not None:
        return _one_column(tb)
    return (f" (a time column is t_s, t_ms, 'Time [s]'...; the file's columns: "
            f"{tb.column_names(12)}; a map names it: time: {{column: NAME, unit: s}})")
