"""``synth``: "measured" data from the truth model, with effects of the library hidden in it.

The truth is the maneuver's scenario with the named effects put in by the library's switch
(``effects.EFFECTS``), the seeded nuisance differences of ``--perturb`` (``nuisance``) and the
user's ``--set`` strings on top (keys under ``sensors.`` go to the sensor model, every other
key to the truth scenario: a difference in no library, for a decoy). Its run is sampled at
``rate_hz`` through the sensors (scale, bias, lag, noise, quantization) and written in the
measured-data format with the test conditions as metadata, never what was hidden.

The maneuver is a named one (a package scenario, or an alias of one) or a scenario YAML file
of the user's (``FILE.yaml``, ``FILE.yaml:NAME``; ``config.scenario_file_ref``): its record then
says ``maneuver: ground`` or ``flight`` (by whether it flies), the generic rigs a diagnosis
drives with the record's measured inputs, with the scenario's flight case, yaw damper and
turbulence as the other test conditions.
"""
from __future__ import annotations

import dataclasses as dc
from pathlib import Path

import numpy as np

from ..model import measured
from ..model.config import load_scenario, record_maneuver, scenario_file_ref
from ..errors import InputError
from ..model.simulate import run
from . import effects, nuisance

DEFAULT_NOISE = 0.002     # sensor noise, fraction of each channel's span (module doc of nuisance)
DEFAULT_PERTURB = 0.02    # nuisance differences, fraction of each nominal value
DEFAULT_RATE_HZ = 200.0


@dc.dataclass
class Truth:
    """What synth hid (for the suite and the tests; never written into the record)."""
    maneuver: str                 # as the record says it (a scenario file's: ground or flight)
    hidden: list                  # effects.Placed
    sizes: dict                   # effect key -> size over the maneuver's baseline
    perturbation: dict            # nuisance -> factor
    sensors: dict                 # column -> Sensor
    sets: list                    # the user's --set strings
    overrides: list               # every --set string of the truth scenario
    scenario: str = ""            # the scenario run: a package name or the user's file

    def to_json(self):
        return {"maneuver": self.maneuver, "scenario": self.scenario,
                "hidden": [{"name": p.effect, "parameters": p.parameters(),
                            "size": self.sizes[p.key]} for p in self.hidden],
                "perturbation": self.perturbation,
                "sensors": {c: dc.asdict(s) for c, s in self.sensors.items()},
                "sets": self.sets}


def truth_scenario(maneuver: str, hides=(), perturb: float = DEFAULT_PERTURB, seed: int = 0,
                   sets=()):
    """(truth Scenario, Truth) of a maneuver (a named one or a scenario file, module doc) with
    ``hides`` (``EFFECT[:k=v,...]`` strings or ``effects.Placed``) and the nuisance draw of
    ``seed``."""
    if scenario_file_ref(maneuver) is not None:
        name = maneuver
        base = load_scenario(name)
        said = record_maneuver(name, base)
    else:
        name, said = measured.maneuver_scenario(maneuver), maneuver
        if maneuver not in measured.known_maneuvers():
            raise InputError("--maneuver", f"unknown maneuver {maneuver!r} (known: "
                                           f"{', '.join(measured.known_maneuvers())}; or a "
                                           f"scenario file FILE.yaml[:NAME])")
        base = load_scenario(name)
    placed = [h if isinstance(h, effects.Placed) else effects.parse_hide(h, base) for h in hides]
    keys = [p.key for p in placed]
    dup = {k for k in keys if keys.count(k) > 1}
    if dup:
        raise InputError("--hide", f"{', '.join(sorted(dup))} hidden twice")
    eff_sets = [s for p in placed for s in p.overrides(base)]
    sc_sets = [s for s in sets if not s.startswith("sensors.")]
    with_effects = load_scenario(name, overrides=eff_sets)
    pert_sets, factors = nuisance.perturbation(with_effects, perturb, seed)
    overrides = eff_sets + pert_sets + list(sc_sets)
    truth = load_scenario(name, overrides=overrides)
    info = Truth(said, placed, {p.key: p.size(base) for p in placed}, factors, {},
                 list(sets), overrides, scenario=name)
    return truth, info


def record_metadata(sc, maneuver: str, source: str) -> dict:
    """The test conditions a record of scenario ``sc`` run as ``maneuver`` (what the record
    says: ``Truth.maneuver``, ``config.record_maneuver``) carries; a flight case given as a
    file is written as its absolute path (a record's relative path would resolve against the
    record's folder)."""
    meta = measured.result_metadata(sc, maneuver, source=source)
    case = str(meta.get("flight_case", ""))
    if Path(case).suffix.lower() in (".yaml", ".yml") and not Path(case).is_absolute():
        meta["flight_case"] = str(Path(case).resolve())
    return meta


def synth(maneuver: str, out, hides=(), noise: float = DEFAULT_NOISE,
          perturb: float = DEFAULT_PERTURB, seed: int = 0, sets=(),
          rate_hz: float = DEFAULT_RATE_HZ, channels=None, duration_s: float = None,
          bits: int = 12, progress: bool = False):
    """Write the record of ``maneuver`` to ``out`` (CSV; ``.parquet`` beside it if asked by the
    suffix). Returns (path, Truth)."""
    for name, v in (("--noise", noise), ("--perturb", perturb)):
        if not (v >= 0 and np.isfinite(v)):
            raise InputError(name, f"must be a finite number >= 0, got {v}")
    if not rate_hz > 0:
        raise InputError("--rate", f"must be > 0, got {rate_hz}")
    truth, info = truth_scenario(maneuver, hides, perturb, seed, sets)
    if duration_s is not None and not duration_s > 0:
        raise InputError("--duration", f"must be > 0, got {duration_s}")
    res = run(truth, duration_s=duration_s, progress=progress)
    t_end = float(res.t[-1])
    t = np.arange(0.0, t_end + 1e-9, 1.0 / rate_hz)
    present = [c for c in (f"{k}_{u}" for k, u in measured.CHANNELS.items()) if c in res.signals]
    wanted = present if not channels else list(channels)
    for c in wanted:
        if c not in present:
            raise InputError("--channels", f"{c} is not a channel of this maneuver (channels: "
                                           f"{', '.join(present)})")
    if not any(c in wanted for c in measured.INPUTS):
        raise InputError("--channels", f"a record needs an input channel: one of "
                                       f"{', '.join(measured.INPUTS)}")
    true = {c: (lambda tt, v=np.asarray(res.signals[c]): np.interp(tt, res.t, v)) for c in wanted}
    spans = {c: float(np.ptp(true[c](t))) for c in wanted}
    sensor_sets = [s for s in sets if s.startswith("sensors.")]
    sens = nuisance.sensors(wanted, noise, perturb, seed, spans, sensor_sets, bits)
    info.sensors = sens
    rng = np.random.default_rng([int(seed), 13])
    cols = {c: sens[c].measure(t, true[c], spans[c], rng) for c in wanted}
    meta = record_metadata(truth, info.maneuver, source="yaw-drake synth")
    path = measured.write(Path(out), t, cols, meta)
    return path, info
