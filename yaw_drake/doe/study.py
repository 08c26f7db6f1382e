"""A study is data: a YAML file naming a scenario, the factors (scenario paths with their levels
or ranges), a design, the responses and, where the thesis tabulates its runs, the thesis'
figures to set ours beside.

```yaml
base: combined_open_loop            # optional: another study merged underneath this one
description: ...
scenario: kick_and_rest              # a scenario name (scenarios.yaml) or a scenario YAML file
set: ["simulation.duration_s=30"]    # overrides on it, as --set
reference:                           # the twin without the nonlinearities (optional)
  set: ["rods.summing=!RigidConnection {}"]
  protocol: simulate                 # or kick: the scenario's kick: block makes the twin and
                                     # the two-step replay (doe.protocols)
  transform: yaw_drake.model.kick:without_twin   # optional: Scenario -> Scenario
  per_run: false                     # false: computed once per study and shared
design: {type: full_factorial}       # fractional_factorial (generators | resolution),
                                     # plackett_burman, latin_hypercube, sobol_sequence,
                                     # saltelli (samples, seed)
factors:
  - name: summing_clearance
    paths: [rods.summing.clearance_m]     # one or several paths set to the same value
    levels: [2.032e-5, 2.6416e-4]         # two-level designs; any YAML value, tags allowed
    # range: [low, high], scale: linear | log   (sampled designs)
responses:
  - {max_abs_difference: {signal: rudder_deg, after_s: 4.0}}
objective: max_abs_difference_rudder_deg
```

Everything is checked key by key when the study is loaded (the closest valid name is
suggested), and every factor level is applied to the scenario and put through the scenario's
own checks before anything runs (``yaw_drake.doe.plan``).
"""
import dataclasses as dc
import difflib
import typing
from pathlib import Path

from ..model.config import DATA_DIR, check_keys, deep_merge, parse_yaml
from ..errors import InputError
from .protocols import PROTOCOLS
from .responses import check_responses
from .tolerances import parse as parse_tolerance

STUDIES_DIR = DATA_DIR / "studies"
DESIGN_TYPES = ("full_factorial", "fractional_factorial", "plackett_burman", "latin_hypercube",
                "sobol_sequence", "saltelli")
TWO_LEVEL = ("full_factorial", "fractional_factorial", "plackett_burman")


@dc.dataclass
class Factor:
    name: str = ""
    paths: typing.List[str] = dc.field(default_factory=list)   # scenario paths set to the value
    path: str = ""                     # shorthand for a single path
    levels: typing.Any = None          # [low, high] for two-level designs (any YAML values)
    range: typing.Any = None           # [low, high] for sampled designs (numbers, SI)
    scale: str = "linear"              # linear | log (sampled uniformly in log10)
    unit: str = ""                     # for labels only (the values are SI)
    thesis_name: str = ""              # the thesis' name of the factor (F1...)
    description: str = ""
    fleet: typing.Any = None           # the fleet study: new part, wear, limit (doe.tolerances);
                                       # sampled designs then draw from it instead of range
    tolerance: typing.Any = dc.field(default=None, repr=False)   # fleet, parsed (set by checks)

    @property
    def numeric(self) -> bool:
        vals = self.levels if self.levels is not None else self.range
        return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals)

    def label(self) -> str:
        return f"{self.name} ({self.unit})" if self.unit else self.name


@dc.dataclass
class Design:
    type: str = "full_factorial"
    generators: str = ""               # fractional: e.g. "a b c abc" (pyDOE3.fracfact)
    resolution: int = 0                # fractional: the smallest design of this resolution
    samples: int = 0                   # sampled designs: number of points (saltelli: base N)
    seed: int = 0
    second_order: bool = False         # saltelli: also the second-order Sobol indices


@dc.dataclass
class Reference:
    set: typing.List[str] = dc.field(default_factory=list)    # overrides on the study's scenario
    transform: str = ""                # "module:function" taking and returning a Scenario
    per_run: bool = False              # True: each run's own twin (its factor values under it)
    protocol: str = "simulate"         # how runs and the reference are made (doe.protocols):
                                       # simulate, or kick (thesis ch. 5: the scenario's kick:
                                       # block, its twin, the two-step replay's recording)


@dc.dataclass
class Thesis:
    """The thesis' figures for this study (validation targets, never our values)."""
    source: str = ""                   # table / figure and lines
    response: str = ""                 # our response column they compare with
    unit: str = ""                     # as printed: deg, lbf_in (converted at the edge)
    runs: typing.List[float] = dc.field(default_factory=list)     # design order (trial 1, 2...)
    main_effects: typing.Dict[str, float] = dc.field(default_factory=dict)   # as printed
    interactions: typing.Dict[str, float] = dc.field(default_factory=dict)   # "a:b" -> value
    findings: typing.List[str] = dc.field(default_factory=list)   # what the text says


@dc.dataclass
class Study:
    name: str = ""
    description: str = ""
    scenario: str = ""
    set: typing.List[str] = dc.field(default_factory=list)
    reference: typing.Optional[Reference] = None
    design: Design = dc.field(default_factory=Design)
    factors: typing.List[Factor] = dc.field(default_factory=list)
    responses: typing.List[typing.Any] = dc.field(default_factory=list)
    objective: str = ""                # the response column the analysis ranks effects on
    threshold: float = 0.0             # Monte Carlo: the objective's limit for the tolerance band
    thesis: Thesis = dc.field(default_factory=Thesis)
    fleet: typing.Any = None           # the fleet study's block (doe.fleet.FleetSpec): response,
                                       # threshold, target, refinement and verification runs
    where: str = ""                    # the file it came from (messages)


def study_names():
    return sorted(p.stem for p in STUDIES_DIR.glob("*.yaml"))


def study_file(name: str) -> Path:
    p = Path(name)
    if p.suffix in (".yaml", ".yml"):
        if not p.is_file():
            raise InputError(str(p), "study file not found")
        return p
    p = STUDIES_DIR / f"{name}.yaml"
    if not p.is_file():
        known = study_names()
        close = difflib.get_close_matches(name, known, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise InputError("--study", f"no study '{name}'{hint} (known: {', '.join(known)})")
    return p


def _dataclass_from(cls, data, where, path):
    """``cls`` from a mapping: keys checked (closest name suggested), then constructed."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(f"{where}: {path}", f"expected a mapping, got {data!r}")
    check_keys(cls, dict(data), where, path)
    return cls(**dict(data))


def _raw(file: Path, seen=()) -> dict:
    """The study file's mapping, with the study it names as ``base:`` merged underneath
    (mappings key by key, lists and values replaced)."""
    where = str(file)
    data = parse_yaml(file.read_text(), where)
    if not isinstance(data, dict):
        raise InputError(where, "expected a mapping (scenario, factors, design, responses...)")
    data = dict(data)
    base = data.pop("base", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise InputError(f"{where}: base", f"expected a study name, got {base!r}")
    bfile = study_file(base) if Path(base).suffix else STUDIES_DIR / f"{base}.yaml"
    if not bfile.is_file():
        raise InputError(f"{where}: base", f"no study '{base}' to inherit from")
    if bfile.resolve() in seen or bfile.resolve() == file.resolve():
        raise InputError(f"{where}: base", f"inheritance loop through '{base}'")
    return deep_merge(_raw(bfile, seen + (file.resolve(),)), data)


def load_study(name: str, edit=None) -> Study:
    """The study ``name`` (a file in ``yaw_drake/data/studies`` or a path), checked.
    ``edit``: a function of the file's raw mapping, applied before the checks (a variant of a
    named study, e.g. the benchmark's stand-in)."""
    file = study_file(name)
    where = str(file)
    data = _raw(file)
    if edit is not None:
        data = edit(data)
    factors = data.pop("factors", None)
    design = data.pop("design", None)
    reference = data.pop("reference", None)
    thesis = data.pop("thesis", None)
    study = _dataclass_from(Study, data, where, "study")
    study.name = study.name or file.stem
    study.where = where
    study.design = _dataclass_from(Design, design, where, "design")
    study.reference = None if reference is None else _dataclass_from(
        Reference, reference, where, "reference")
    study.thesis = _dataclass_from(Thesis, thesis, where, "thesis")
    for f in dc.fields(Thesis):           # null in a study clears what its base said
        if getattr(study.thesis, f.name) is None:
            setattr(study.thesis, f.name, f.default_factory() if f.default_factory is not
                    dc.MISSING else f.default)
    if not isinstance(factors, list) or not factors:
        raise InputError(f"{where}: factors", "expected a non-empty list of factors")
    study.factors = [_dataclass_from(Factor, f, where, f"factors[{i}]")
                     for i, f in enumerate(factors)]
    check_study(study)
    return study


def _strings(value, where, what):
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputError(where, f"{what} must be a list of strings, got {value!r}")


def check_study(s: Study):
    """Everything about a study that does not need the scenario: names, levels, ranges, design."""
    w = s.where
    if not isinstance(s.scenario, str) or not s.scenario:
        raise InputError(f"{w}: scenario", "name the scenario the study runs")
    _strings(s.set, f"{w}: set", "set")
    if s.reference is not None:
        _strings(s.reference.set, f"{w}: reference.set", "reference.set")
        if s.reference.protocol not in PROTOCOLS:
            raise InputError(f"{w}: reference.protocol", f"unknown protocol "
                             f"{s.reference.protocol!r} (known: {', '.join(PROTOCOLS)})")
        if s.reference.transform and ":" not in s.reference.transform:
            raise InputError(f"{w}: reference.transform",
                             f"expected module:function, got {s.reference.transform!r}")
    d = s.design
    if d.type not in DESIGN_TYPES:
        close = difflib.get_close_matches(str(d.type), DESIGN_TYPES, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise InputError(f"{w}: design.type", f"unknown design {d.type!r}{hint} "
                         f"(known: {', '.join(DESIGN_TYPES)})")
    if d.type not in TWO_LEVEL and (not isinstance(d.samples, int) or d.samples < 2):
        raise InputError(f"{w}: design.samples",
                         f"a {d.type} needs samples >= 2, got {d.samples!r}")
    names = set()
    for i, f in enumerate(s.factors):
        where = f"{w}: factors[{i}]"
        if not f.name or not isinstance(f.name, str) or not f.name.isidentifier():
            raise InputError(f"{where}.name",
                             f"a factor needs a name (an identifier), got {f.name!r}")
        if f.name in names:
            raise InputError(f"{where}.name", f"factor {f.name!r} given twice")
        names.add(f.name)
        where = f"{w}: factors.{f.name}"
        if f.path:
            f.paths = [f.path] + list(f.paths)
            f.path = ""
        _strings(f.paths, f"{where}.paths", "paths")
        if not f.paths:
            raise InputError(f"{where}.paths", "a factor needs at least one scenario path")
        if f.fleet is not None:
            if d.type in TWO_LEVEL:
                raise InputError(f"{where}.fleet", f"a fleet distribution needs a sampled "
                                 f"design, not {d.type}")
            if f.range is not None:
                raise InputError(f"{where}.range", "give range or fleet, not both")
            f.tolerance = parse_tolerance(f.fleet, f.name, f"{where}.fleet")
            f.range = list(f.tolerance.support())      # the fleet's span at the limits in force
            continue
        if d.type in TWO_LEVEL:
            if f.levels is None:
                raise InputError(f"{where}.levels", f"a {d.type} needs levels: [low, high]")
            if not isinstance(f.levels, list) or len(f.levels) != 2:
                raise InputError(f"{where}.levels",
                                 f"expected two levels [low, high], got {f.levels!r}")
            if f.numeric and f.levels[0] == f.levels[1]:
                raise InputError(f"{where}.levels", f"low and high are equal ({f.levels[0]})")
        else:
            if f.range is None:
                raise InputError(f"{where}.range", f"a {d.type} needs range: [low, high]")
            if (not isinstance(f.range, list) or len(f.range) != 2 or not f.numeric):
                raise InputError(f"{where}.range", f"expected [low, high] numbers, got {f.range!r}")
            lo, hi = f.range
            if not lo < hi:
                raise InputError(f"{where}.range", f"low {lo} is not below high {hi}")
            if f.scale not in ("linear", "log"):
                raise InputError(f"{where}.scale", f"expected linear or log, got {f.scale!r}")
            if f.scale == "log" and lo <= 0:
                raise InputError(f"{where}.range", f"a log scale needs low > 0, got {lo}")
    s.responses = check_responses(s.responses, f"{w}: responses")
    columns = [c for r in s.responses for c in r.columns]
    clash = names & set(columns)
    if clash:
        raise InputError(f"{w}: responses",
                         f"response columns clash with factor names: {sorted(clash)}")
    if s.objective and s.objective not in columns:
        close = difflib.get_close_matches(s.objective, columns, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise InputError(f"{w}: objective", f"{s.objective!r} is not a response column{hint} "
                         f"(responses give: {', '.join(columns)})")
    if not s.objective:
        s.objective = columns[0]
    needs_ref = [r.name for r in s.responses if r.needs_reference]
    if needs_ref and s.reference is None:
        raise InputError(f"{w}: reference", f"responses {needs_ref} need a reference twin")
    t = s.thesis
    for k in list(t.main_effects) + [p for key in t.interactions for p in key.split(":")]:
        if k not in names:
            raise InputError(f"{w}: thesis", f"{k!r} is not a factor of the study")
    if t.runs and t.response and t.response not in columns:
        raise InputError(f"{w}: thesis.response", f"{t.response!r} is not a response column")
