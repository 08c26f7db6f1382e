"""From a study to the runs it needs: each run's full scenario (YAML text, what a worker
loads), its factor values, and a hash of everything its responses depend on (its scenario,
the responses, the reference twin), which is how the results store knows a finished run.

Every factor level (or range end) is applied to the study's scenario and put through the
scenario's own checks here, before anything runs: a path that is not a scenario field, or a
value its dataclass rejects, is an ``InputError`` naming the study file, the factor and the
value. Designs of up to ``CHECK_EVERY_RUN_UP_TO`` runs have every run's scenario checked too.
"""
import dataclasses as dc
import hashlib
import json

from ..model.config import (dump_mapping, scenario_from_mapping, scenario_mapping, set_path,
                            apply_override, parse_yaml)
from ..errors import InputError
from .designs import DesignMatrix, generate
from .responses import import_function
from .study import Study

CHECK_EVERY_RUN_UP_TO = 64


@dc.dataclass
class RunSpec:
    run_id: int                # 1-based, in design order (trial number)
    values: dict               # factor name -> value
    coded: dict                # factor name -> coded level (-1/+1) or unit-cube coordinate
    scenario_yaml: str         # the run's full scenario mapping (tags kept)
    hash: str                  # identity of the run's result


@dc.dataclass
class ReferenceSpec:
    scenario_yaml: str
    transform: str
    per_run: bool
    set: list
    hash: str
    protocol: str = "simulate"


@dc.dataclass
class Plan:
    study: Study
    design: DesignMatrix
    runs: list
    reference: ReferenceSpec = None
    overrides: list = dc.field(default_factory=list)   # the command line's --set

    @property
    def responses(self):
        return self.study.responses

    def task(self, run: RunSpec) -> dict:
        """What a worker needs for one run (plain data)."""
        ref = self.reference
        return {"run_id": run.run_id, "hash": run.hash, "scenario_yaml": run.scenario_yaml,
                "where": f"{self.study.name} run {run.run_id}",
                "protocol": "simulate" if ref is None else ref.protocol,
                "responses": [r.as_dict() for r in self.responses],
                "own_reference": None if ref is None or not ref.per_run else {
                    "scenario_yaml": _reference_yaml(run.scenario_yaml, ref.set),
                    "transform": ref.transform}}

    def reference_task(self) -> dict:
        ref = self.reference
        return {"scenario_yaml": ref.scenario_yaml, "transform": ref.transform,
                "where": f"{self.study.name} reference", "hash": ref.hash,
                "protocol": ref.protocol}


def _digest(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()


def _reference_yaml(run_yaml: str, overrides):
    data = parse_yaml(run_yaml, "reference")
    for ov in overrides:
        data = apply_override(data, ov, "reference.set")
    return dump_mapping(data)


def apply_values(base: dict, factors, values: dict) -> dict:
    data = base
    for f in factors:
        for path in f.paths:
            data = set_path(data, path, values[f.name])
    return data


def _check_level(study, base, factor, value):
    data = base
    for path in factor.paths:
        data = set_path(data, path, value)
    try:
        scenario_from_mapping(data, "scenario")
    except InputError as e:
        raise InputError(f"{study.where}: factors.{factor.name}",
                         f"value {value!r}: {e.where.split(': ', 1)[-1]}: {e.what}") from None


def make_plan(study: Study, overrides=(), limits=None) -> Plan:
    """The study's runs, every level checked against the scenario (InputError before anything
    runs). ``overrides``: the command line's ``--set``, applied on top of the study's ``set``;
    ``limits``: fleet factors' limits other than those in force (``doe.fleet``)."""
    overrides = list(overrides)
    try:
        base, where = scenario_mapping(study.scenario, overrides=list(study.set) + overrides)
        scenario_from_mapping(base, where)
    except InputError as e:
        raise InputError(f"{study.where}: scenario {study.scenario!r}", f"{e.where}: {e.what}") \
            from None
    for f in study.factors:
        ends = f.levels if f.levels is not None else f.range
        for value in ends:
            _check_level(study, base, f, value)
    design = generate(study.design, study.factors, f"{study.where}: design", limits)
    reference = None
    if study.reference is not None:
        reference = _reference(study, base)
    responses = [r.as_dict() for r in study.responses]
    runs = []
    n = len(design.values)
    for i, (values, coded) in enumerate(zip(design.values, design.coded)):
        data = apply_values(base, study.factors, values)
        if n <= CHECK_EVERY_RUN_UP_TO or i in (0, n - 1):
            try:
                scenario_from_mapping(data, "scenario")
            except InputError as e:
                raise InputError(f"{study.where}: run {i + 1} {values}",
                                 f"{e.where.split(': ', 1)[-1]}: {e.what}") from None
        text = dump_mapping(data)
        h = _digest({"scenario": text, "responses": responses,
                     "reference": None if reference is None else reference.hash})
        runs.append(RunSpec(i + 1, values, {f.name: float(c) for f, c in
                                            zip(study.factors, coded)}, text, h))
    return Plan(study, design, runs, reference, overrides)


def _reference(study, base) -> ReferenceSpec:
    ref = study.reference
    data = base
    for ov in ref.set:
        data = apply_override(data, ov, f"{study.where}: reference.set")
    try:
        sc = scenario_from_mapping(data, "scenario")
    except InputError as e:
        raise InputError(f"{study.where}: reference", f"{e.where.split(': ', 1)[-1]}: {e.what}") \
            from None
    if ref.transform:
        fn = import_function(ref.transform, f"{study.where}: reference.transform")
        sc = fn(sc)      # fails here, not on a worker
    if ref.protocol == "kick":
        import_function("yaw_drake.model.kick:run_reference", f"{study.where}: reference.protocol")
        if getattr(sc, "kick", None) is None:
            raise InputError(f"{study.where}: reference.protocol",
                             f"kick needs a scenario with a kick: block; "
                             f"{study.scenario!r} has none")
    text = dump_mapping(data)
    return ReferenceSpec(text, ref.transform, ref.per_run, list(ref.set),
                         _digest({"reference": text, "transform": ref.transform,
                                  "per_run": ref.per_run, "protocol": ref.protocol}),
                         ref.protocol)
