"""One model variant run on a record's grid: the unit of work the workflow sends to Dask.

A ``Job`` is data (scenario name, ``--set`` strings, duration, the record's sample times and the
channels wanted), so that the diagram is built inside the worker; ``run_job`` returns the
channels interpolated at the sample times, or the failure. Compiled models are cached on disk
by structure, so variants that differ only in values rebuild in ~0.4 s.

Runs are deterministic, so their outputs are memoized on disk (``run_cache_dir()``): the key
is the job and a hash of the package's source, scenario and model files, so any change of the
model invalidates it. Diagnoses of records of the same maneuver and inputs share their
baseline and reference runs. ``YAW_DRAKE_RUN_CACHE=off`` disables it (the benchmark runs cold).
"""
from __future__ import annotations

import dataclasses as dc
import functools
import hashlib
import os
import time
from importlib import resources
from pathlib import Path

import numpy as np

from ..engine.compiled import cache_dir
from ..errors import InputError, RunError
from ..model.config import load_scenario
from ..model.linkage import SDF_DIR
from ..model.simulate import run

# signals the localization reads from the baseline run besides the measured channels
REGIME_SIGNALS = ("v:pedal_pivot", "v:rudder_hinge", "piston_force_N", "pedal_force_N",
                  "rudder_deg", "pedal_pos_m")
CACHE_MAX_BYTES = 8_000_000      # runs larger than this are not memoized


@dc.dataclass(frozen=True)
class Job:
    scenario_name: str
    overrides: tuple
    duration_s: float
    t: tuple                   # sample times (s); a tuple so a Job hashes
    channels: tuple
    extra: tuple = ()          # more signals to return (REGIME_SIGNALS)
    tag: str = ""

    @staticmethod
    def make(name, overrides, duration_s, t, channels, extra=(), tag=""):
        return Job(name, tuple(overrides), float(duration_s), tuple(np.asarray(t, float)),
                   tuple(channels), tuple(extra), tag)

    def key(self) -> str:
        h = hashlib.sha1()
        h.update(repr((self.scenario_name, self.overrides, self.duration_s, self.channels,
                       self.extra)).encode())
        h.update(np.asarray(self.t, float).tobytes())
        h.update(code_version().encode())
        return h.hexdigest()


MODEL_PARTS = ("engine", "systems", "data", "model", "units.py", "errors.py", "jsonable.py")


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """Hash of every file the model is made of (its source, the scenarios, the SDF)."""
    pkg = Path(resources.files("yaw_drake"))
    files = []
    for part in MODEL_PARTS:
        q = pkg / part
        files += sorted(f for f in q.rglob("*") if f.suffix in (".py", ".yaml")) if q.is_dir() \
            else [q]
    files += sorted(f for f in Path(SDF_DIR).rglob("*") if f.is_file() and f.suffix != ".pyc")
    h = hashlib.sha1()
    for f in files:
        if f.is_file():
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def run_cache_dir():
    """$YAW_DRAKE_RUN_CACHE ('off': none), else the compiled-code cache's sibling ``runs``."""
    v = os.environ.get("YAW_DRAKE_RUN_CACHE")
    if v == "off":
        return None
    if v:
        d = Path(v)
    else:
        d = cache_dir().parent / "runs"
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return d


def _load(path: Path, job: Job):
    try:
        with np.load(path, allow_pickle=False) as z:
            y = {k[2:]: z[k] for k in z.files if k.startswith("y:")}
            meta = z["meta"]
        return {"y": y, "steps": int(meta[0]), "evals": 0, "evals_when_run": int(meta[1]),
                "wall_s": 0.0,
                "tag": job.tag, "cached": True}
    except (OSError, ValueError, KeyError):
        return None


def _store(path: Path, out: dict):
    arrays = {f"y:{k}": v for k, v in out["y"].items() if v is not None}
    if sum(v.nbytes for v in arrays.values()) > CACHE_MAX_BYTES:
        return
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npz")
    try:
        np.savez(tmp, meta=np.array([out["steps"], out["evals"]]), **arrays)
        os.replace(tmp, path)
    except OSError:
        tmp.unlink(missing_ok=True)


def run_job(job: Job) -> dict:
    """{'y': {channel: values at job.t}, 'steps', 'evals', 'wall_s', 'tag'} or {'error': ...}."""
    cache = run_cache_dir()
    path = cache / f"{job.key()}.npz" if cache else None
    if path is not None and path.is_file():
        out = _load(path, job)
        if out is not None:
            return out
    wall = time.perf_counter()
    try:
        sc = load_scenario(job.scenario_name, overrides=list(job.overrides))
        res = run(sc, duration_s=job.duration_s)
    except (RunError, InputError) as e:
        return {"error": str(e), "tag": job.tag, "wall_s": time.perf_counter() - wall}
    t = np.asarray(job.t)
    y = {}
    for c in tuple(job.channels) + tuple(job.extra):
        if c in res.signals:
            v = np.asarray(res.signals[c], float)
            if v.ndim == 1:
                y[c] = np.interp(t, res.t, v)
    out = {"y": y, "steps": res.steps, "evals": res.derivative_evals,
           "wall_s": time.perf_counter() - wall, "tag": job.tag}
    if path is not None:
        _store(path, out)
    return out
