"""Flight cases: the flight condition and the lateral derivatives the aircraft model
(``systems/aircraft.py``) is built from, and the flight-case YAML file they are read from
(docs/flight-cases.md).

A flight case is one YAML mapping: ``name``, ``description``, ``airspeed`` (true, calibrated
or equivalent: ``kind: TAS | CAS | EAS``), ``altitude``, ``mass``, ``inertia`` (Ixx, Izz,
Ixz), ``geometry`` (wing area, span, optionally the accelerometer's station), optionally
``density`` and ``pitch_attitude``, and ``derivatives`` (every field of
``StabilityDerivatives``). Every number is written the same way, ``{value: V, unit: U,
source: "where it comes from"}``, in any unit pint knows of the right kind (kt, ft, lb,
slug*ft^2, 1/deg...), and is converted to SI here (``units.si_factor``). The reading is strict:
an unknown or missing key, a unit of the wrong kind, a value that is not a finite number or
is out of range raises ``InputError`` naming the file and the key path
(``case.yaml: derivatives.C_n_beta.unit``).

The built-in cases are files of the package, ``yaw_drake/data/flight_cases/NAME.yaml``
(``known_cases()``); ``read_case`` takes such a name or the path of a file of the user's.
A file is read once per process (again if it changes); each call returns a fresh copy.
"""
import copy
import dataclasses as dc
import difflib
import math
import re
from importlib import resources
from pathlib import Path

import yaml

from ..errors import InputError, require
from ..units import G0, registry, si_factor

CASES_DIR = Path(resources.files("yaw_drake") / "data" / "flight_cases")   # package data
SUFFIXES = (".yaml", ".yml")
_R_AIR = 287.05287  # J/(kg K), ISA
_GAMMA = 1.4
_P0, _T0 = 101325.0, 288.15     # Pa, K: ISA sea level


def isa(altitude_m: float):
    """ISA temperature (K), pressure (Pa), density (kg/m^3) up to 20 km."""
    require(-500.0 <= altitude_m <= 20000.0, "altitude_m", f"outside ISA 0-20 km: {altitude_m}")
    if altitude_m <= 11000.0:
        t = _T0 - 0.0065 * altitude_m
        p = _P0 * (t / _T0) ** (G0 / (0.0065 * _R_AIR))
    else:
        t = 216.65
        p = 22632.06 * math.exp(-G0 * (altitude_m - 11000.0) / (_R_AIR * t))
    return t, p, p / (_R_AIR * t)


def speed_of_sound(altitude_m: float) -> float:
    """ISA speed of sound (m/s)."""
    return math.sqrt(_GAMMA * _R_AIR * isa(altitude_m)[0])


def tas_from_cas(cas_m_per_s: float, altitude_m: float) -> float:
    """True airspeed (m/s) from calibrated airspeed, ISA, subsonic compressible flow."""
    a0 = math.sqrt(_GAMMA * _R_AIR * _T0)
    t, p, _ = isa(altitude_m)
    qc = _P0 * ((1.0 + 0.2 * (cas_m_per_s / a0) ** 2) ** 3.5 - 1.0)
    mach = math.sqrt(5.0 * ((qc / p + 1.0) ** (2.0 / 7.0) - 1.0))
    return mach * math.sqrt(_GAMMA * _R_AIR * t)


def cas_from_tas(tas_m_per_s: float, altitude_m: float) -> float:
    """Calibrated airspeed (m/s) from true airspeed: ``tas_from_cas`` inverted."""
    t, p, _ = isa(altitude_m)
    mach = tas_m_per_s / math.sqrt(_GAMMA * _R_AIR * t)
    qc = p * ((1.0 + 0.2 * mach ** 2) ** 3.5 - 1.0)
    return math.sqrt(_GAMMA * _R_AIR * _T0) * math.sqrt(5.0 * ((qc / _P0 + 1.0) ** (2.0 / 7.0)
                                                                - 1.0))


@dc.dataclass
class StabilityDerivatives:
    """Non-dimensional lateral derivatives, per rad; p and r made non-dimensional by b/(2 U0).
    Rudder positive = trailing edge left, side force positive to the right (aircraft.py).
    The values and the source of each: the flight-case files (data/flight_cases)."""
    C_y_beta: float
    C_y_p: float
    C_y_r: float
    C_y_da: float
    C_y_dr: float
    C_l_beta: float
    C_l_p: float
    C_l_r: float
    C_l_da: float
    C_l_dr: float
    C_n_beta: float
    C_n_p: float
    C_n_r: float
    C_n_da: float
    C_n_dr: float

    def check(self, path):
        """Flag nonsense (sign conventions of aircraft.py's module docstring)."""
        for name, what in self.violations():
            raise InputError(f"{path}.{name}", f"{what}, got {getattr(self, name)!r}")

    def violations(self):
        """(name, rule) of each sign rule the derivatives break."""
        rules = [("C_y_beta", self.C_y_beta < 0, "must be < 0 (side force opposes sideslip)"),
                 ("C_l_p", self.C_l_p < 0, "must be < 0 (roll damping)"),
                 ("C_n_r", self.C_n_r < 0, "must be < 0 (yaw damping)"),
                 ("C_n_beta", self.C_n_beta > 0, "must be > 0 (weathercock stability)"),
                 ("C_l_beta", self.C_l_beta <= 0, "must be <= 0 (stable dihedral effect)"),
                 ("C_n_dr", self.C_n_dr < 0,
                  "must be < 0 (rudder trailing edge left yaws nose left)"),
                 ("C_y_dr", self.C_y_dr >= 0,
                  "must be >= 0 (rudder trailing edge left pushes the fin right)")]
        return [(name, what) for name, ok, what in rules if not ok]


DERIVATIVES = tuple(f.name for f in dc.fields(StabilityDerivatives))


@dc.dataclass
class FlightCondition:
    """Mass, inertia, geometry and flight state, SI (the values and their sources: the
    flight-case files)."""
    altitude_m: float
    true_airspeed_m_per_s: float
    mass_kg: float
    Ixx_kg_m2: float
    Izz_kg_m2: float
    Ixz_kg_m2: float
    wing_area_m2: float
    span_m: float
    density_kg_per_m3: float = 0.0      # 0: ISA at altitude_m
    theta0_rad: float = 0.0             # level flight, stability axes
    sensor_station_m: list = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # ^ the lateral accelerometer relative to the c.g., body axes (x fwd, y right, z down), m

    def check(self, path):
        for name in ("true_airspeed_m_per_s", "mass_kg", "Ixx_kg_m2", "Izz_kg_m2", "wing_area_m2",
                     "span_m"):
            v = getattr(self, name)
            require(v > 0, f"{path}.{name}", f"must be > 0, got {v!r}")
        require(self.density_kg_per_m3 >= 0, f"{path}.density_kg_per_m3",
                f"must be >= 0, got {self.density_kg_per_m3!r}")
        require(self.Ixz_kg_m2 ** 2 < self.Ixx_kg_m2 * self.Izz_kg_m2, f"{path}.Ixz_kg_m2",
                "Ixz^2 must be < Ixx*Izz")
        require(len(self.sensor_station_m) == 3, f"{path}.sensor_station_m", "needs [x, y, z] in m")

    def density(self) -> float:
        return self.density_kg_per_m3 if self.density_kg_per_m3 > 0 else isa(self.altitude_m)[2]

    def dynamic_pressure(self) -> float:
        return 0.5 * self.density() * self.true_airspeed_m_per_s ** 2


@dc.dataclass
class FlightCase:
    """A named flight case: condition + derivatives; ``sources``: key path of the file ->
    its ``source`` text; ``file``: the file it was read from."""
    name: str
    description: str
    condition: FlightCondition
    derivatives: StabilityDerivatives
    sources: dict = dc.field(default_factory=dict)
    file: str = ""

    def check(self, path):
        self.condition.check(f"{path}.condition")
        self.derivatives.check(f"{path}.derivatives")


# ---------------------------------------------------------------------------
# The file format: key -> a section (dict) or a quantity (SI unit, what it is)
@dc.dataclass(frozen=True)
class _Q:
    si_unit: str
    what: str
    optional: bool = False
    size: int = 0                   # 0: a number; n: a list of n numbers


_AIRSPEED_KINDS = ("TAS", "CAS", "EAS")
FORMAT = {
    "name": str,
    "description": str,
    "airspeed": _Q("m/s", "airspeed: TAS, CAS or EAS (kind), e.g. m/s, kt, km/h"),
    "altitude": _Q("m", "altitude (ISA), e.g. m, ft"),
    "density": _Q("kg/m^3", "air density (default: ISA at the altitude)", optional=True),
    "mass": _Q("kg", "mass, e.g. kg, lb"),
    "pitch_attitude": _Q("rad", "pitch attitude of the stability axes (default 0: level)",
                         optional=True),
    "inertia": {"Ixx": _Q("kg*m^2", "roll inertia, e.g. kg*m^2, slug*ft^2"),
                "Izz": _Q("kg*m^2", "yaw inertia"),
                "Ixz": _Q("kg*m^2", "product of inertia (stability axes)")},
    "geometry": {"wing_area": _Q("m^2", "reference wing area, e.g. m^2, ft^2"),
                 "span": _Q("m", "wing span"),
                 "sensor_station": _Q("m", "lateral accelerometer [x fwd, y right, z down] "
                                           "from the c.g. (default: at the c.g.)",
                                      optional=True, size=3)},
    "derivatives": {n: _Q("1/rad", "derivative per rad (1/rad) or per degree (1/deg)")
                    for n in DERIVATIVES},
}


def _address(file: str, path: str) -> str:
    """How a message names a key: ``file: derivatives.C_n_beta.unit`` (the file alone at the
    top)."""
    return f"{file}: {path}" if path else file


def _join(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


def _mapping(data, file: str, path: str, spec: dict) -> dict:
    """``data`` (at ``path`` of ``file``) checked as a mapping holding every required key of
    ``spec`` and no key ``spec`` lacks."""
    where = _address(file, path)
    require(isinstance(data, dict), where, f"expected a mapping, got {data!r}")
    for key in data:
        if key not in spec:
            close = difflib.get_close_matches(str(key), list(spec), n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise InputError(_address(file, _join(path, key)),
                             f"unknown key{hint} (known: {', '.join(spec)})")
    missing = [k for k, s in spec.items() if k not in data and not getattr(s, "optional", False)]
    require(not missing, where, f"missing key{'s' if len(missing) > 1 else ''}: "
                                f"{', '.join(missing)}")
    return data


def _number(v, where: str) -> float:
    if isinstance(v, str):          # YAML 1.1 reads 9e4 (no dot) as text
        try:
            v = float(v)
        except ValueError:
            pass
    require(isinstance(v, (int, float)) and not isinstance(v, bool), where,
            f"expected a number, got {v!r}")
    require(math.isfinite(v), where, f"must be a finite number, got {v!r}")
    return float(v)


def _quantity(data, file: str, path: str, q: _Q, extra: tuple = ()):
    """(value in SI, source) of ``{value, unit, source}`` (and the ``extra`` keys) at
    ``path``."""
    _mapping(data, file, path, dict.fromkeys(("value", "unit", "source") + extra, str))
    where = _address(file, path)
    unit = data["unit"]
    require(isinstance(unit, str) and bool(unit.strip()), f"{where}.unit",
            f"expected a unit (text, e.g. {q.si_unit}), got {unit!r}")
    factor, offset = si_factor(unit, q.si_unit, f"{where}.unit")
    ureg = registry()
    if ureg.get_root_units(unit)[1] != ureg.get_root_units(q.si_unit)[1]:   # radians
        raise InputError(f"{where}.unit", f"unit '{unit}' where {q.si_unit} is expected "
                         + ("(a derivative per degree is written 1/deg)" if "/rad" in q.si_unit
                            else "(an angle: rad or deg)"))
    source = data["source"]
    require(isinstance(source, str) and bool(source.strip()), f"{where}.source",
            f"expected a text saying where the value comes from, got {source!r}")
    v = data["value"]
    if q.size:
        require(isinstance(v, list) and len(v) == q.size, f"{where}.value",
                f"expected a list of {q.size} numbers, got {v!r}")
        value = [factor * _number(x, f"{where}.value[{i}]") + offset for i, x in enumerate(v)]
    else:
        value = factor * _number(v, f"{where}.value") + offset
    return value, source.strip()


_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
_SECTIONS = ("inertia", "geometry", "derivatives")


def _values(data: dict, file: str):
    """({key path: SI value}, {key path: source}) of every quantity of a case's mapping."""
    values, sources = {}, {}
    for path, spec in [("", FORMAT)] + [(s, FORMAT[s]) for s in _SECTIONS]:
        section = _mapping(data[path] if path else data, file, path, spec)
        for key, q in spec.items():
            if isinstance(q, _Q) and key in section:
                kp = _join(path, key)
                values[kp], sources[kp] = _quantity(section[key], file, kp, q,
                                                    ("kind",) if kp == "airspeed" else ())
    return values, sources


def _true_airspeed(kind: str, v: float, altitude_m: float, density: float, where: str) -> float:
    """TAS (m/s) of an airspeed of ``kind`` TAS, CAS (ISA) or EAS (at ``density``, 0: ISA)."""
    require(kind in _AIRSPEED_KINDS, f"{where}.kind",
            f"expected one of {', '.join(_AIRSPEED_KINDS)}, got {kind!r}")
    if kind == "CAS":
        require(v < speed_of_sound(0.0), f"{where}.value",
                "a calibrated airspeed at or above Mach 1 at sea level (the conversion is "
                "subsonic)")
        v = tas_from_cas(v, altitude_m)
    elif kind == "EAS":
        v *= math.sqrt(isa(0.0)[2] / (density or isa(altitude_m)[2]))
    require(v < speed_of_sound(altitude_m), f"{where}.value",
            f"true airspeed {v:.1f} m/s is supersonic (the model is subsonic)")
    return v


def parse_case(data, file: str) -> FlightCase:
    """A FlightCase from the mapping of a flight-case file (module docstring); ``file`` names
    the file in messages."""
    _mapping(data, file, "", FORMAT)
    name, description = data["name"], data["description"]
    require(isinstance(name, str) and bool(_NAME.match(name)), _address(file, "name"),
            f"expected a name of letters, digits, _ . -, got {name!r}")
    require(isinstance(description, str), _address(file, "description"),
            f"expected text, got {description!r}")
    values, sources = _values(data, file)
    positive = ["airspeed", "mass", "inertia.Ixx", "inertia.Izz", "geometry.wing_area",
                "geometry.span"] + (["density"] if "density" in values else [])
    for key in positive:
        require(values[key] > 0, _address(file, f"{key}.value"),
                f"must be > 0, got {values[key]:g} {_si_unit(key)}")
    alt = values["altitude"]
    require(-500.0 <= alt <= 20000.0, _address(file, "altitude.value"),
            f"{alt:.1f} m is outside the ISA model's -500 m to 20 km")
    require(values["inertia.Ixz"] ** 2 < values["inertia.Ixx"] * values["inertia.Izz"],
            _address(file, "inertia.Ixz.value"), "Ixz^2 must be < Ixx * Izz")
    density = values.get("density", 0.0)
    tas = _true_airspeed(data["airspeed"]["kind"], values["airspeed"], alt, density,
                         _address(file, "airspeed"))
    cond = FlightCondition(
        altitude_m=alt, true_airspeed_m_per_s=tas, mass_kg=values["mass"],
        Ixx_kg_m2=values["inertia.Ixx"], Izz_kg_m2=values["inertia.Izz"],
        Ixz_kg_m2=values["inertia.Ixz"], wing_area_m2=values["geometry.wing_area"],
        span_m=values["geometry.span"], density_kg_per_m3=density,
        theta0_rad=values.get("pitch_attitude", 0.0),
        sensor_station_m=values.get("geometry.sensor_station", [0.0, 0.0, 0.0]))
    cond.check(file)
    deriv = StabilityDerivatives(**{n: values[f"derivatives.{n}"] for n in DERIVATIVES})
    return FlightCase(name, description, cond, deriv, sources, file)


def _si_unit(key: str) -> str:
    path, _, last = key.rpartition(".")
    return (FORMAT[path] if path else FORMAT)[last].si_unit


def read_case_file(path) -> FlightCase:
    """The flight case of the YAML file ``path`` (not cached)."""
    file = str(path)
    try:
        text = Path(path).read_text()
    except UnicodeDecodeError as e:
        raise InputError(file, f"not a text file ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise InputError(file, f"cannot read the flight-case file ({e.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise InputError(file, f"not valid YAML{line}: "
                               f"{getattr(e, 'problem', None) or e}") from None
    return parse_case(data, file)


def known_cases() -> list:
    """The names of the built-in flight cases (the package's data/flight_cases/*.yaml)."""
    return sorted(p.stem for p in CASES_DIR.glob("*.yaml"))


def is_case_file(value: str) -> bool:
    """Whether a flight_case value names a file (a .yaml/.yml path) rather than a built-in."""
    return Path(str(value)).suffix.lower() in SUFFIXES


def case_reference(value: str, base_dir) -> str:
    """``value`` as a flight_case setting that holds anywhere: a name as it is, a relative file
    path made absolute against ``base_dir`` (e.g. the folder of the record that names it)."""
    if not is_case_file(value):
        return value
    p = Path(value).expanduser()
    return str(p if p.is_absolute() else (Path(base_dir) / p).resolve())


_CACHE = {}     # (resolved path, mtime_ns, size) -> FlightCase


def read_case(value: str, where: str = "flight_case"):
    """(the flight case ``value``, whether this call read its file): ``value`` a built-in name
    (``known_cases()``) or the path of a flight-case YAML file (relative: to the current
    folder). A fresh copy each call; the file is read on first use in this process and again
    when it changes. Unknown names and missing files: ``InputError`` naming ``where``."""
    value = str(value)
    if is_case_file(value):
        path = Path(value).expanduser()
        require(path.is_file(), where, f"no flight-case file '{value}'")
    elif value in known_cases():
        path = CASES_DIR / f"{value}.yaml"
    else:
        raise InputError(where, f"unknown flight case {value!r}; known: "
                                f"{', '.join(known_cases())}, or the path of a flight-case "
                                f".yaml file")
    path = path.resolve()
    st = path.stat()
    key = (str(path), st.st_mtime_ns, st.st_size)
    first = key not in _CACHE
    if first:
        case = read_case_file(path)
        if path.parent == CASES_DIR.resolve():
            require(case.name == path.stem, f"{path}: name",
                    f"a built-in case is named as its file ('{path.stem}'), got '{case.name}'")
        _CACHE[key] = case
    return copy.deepcopy(_CACHE[key]), first
