"""The measured-data vocabulary: the channels a record may hold and the unit of each, the unit
suffixes of the native names, the metadata keys (test conditions only) and their check. Shared
by the readers (``readers``), the channel map (``channel_map``), the data quality
(``quality``) and ``measured``, which re-exports every name here.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..systems.aircraft import flight_case, known_cases
from ..systems.flight_cases import case_reference, is_case_file
from ..units import DEG, FOOT, G0, INCH, LBF, PSI
from .. import units as U
from .config import scenario_names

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


def check_metadata(where, key, value, meta, base_dir=None):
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
            raise InputError(where, f"no flight-case file '{value}' (relative to the folder of "
                                    f"the file that names it: {ref})")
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


def ci_units() -> dict:
    return {k.lower(): k for k in UNITS}


def is_unit(text: str) -> bool:
    """Whether pint (or ````UNITS````) knows ``text`` as a unit."""
    if not text:
        return False
    if text in UNITS or text.lower() in ci_units():
        return True
    try:
        U.registry().parse_units(text)
        return True
    except Exception:      # any pint failure: not a unit
        return False
