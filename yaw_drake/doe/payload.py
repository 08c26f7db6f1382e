"""Runs as plain data: a scenario from its YAML text, a finished run as arrays (a
``simulate.Result`` holds Drake objects that do not pickle) and back, and the check that a run
stayed finite."""
import numpy as np

from ..model.config import scenario_from_yaml
from ..errors import RunError
from ..model.simulate import Result
from .responses import import_function


def scenario_of(yaml_text: str, transform: str = "", where: str = "run"):
    """The scenario of ``yaml_text``, then each ``module:function`` of ``transform`` (several
    separated by commas, applied in order)."""
    sc = scenario_from_yaml(yaml_text, where)
    for spec in filter(None, (t.strip() for t in transform.split(","))):
        sc = import_function(spec, "reference.transform")(sc)
    return sc


def payload_of(res, task: dict) -> dict:
    """A finished run as plain arrays (a ``simulate.Result`` holds Drake objects that do not
    pickle): what goes from worker to worker and to the store."""
    return {"t": np.asarray(res.t), "signals": {k: np.asarray(v) for k, v in res.signals.items()},
            "steps": int(res.steps), "derivative_evals": int(res.derivative_evals),
            "wall_s": float(res.wall_s), "build_s": float(res.build_s),
            "scenario_yaml": task["scenario_yaml"], "transform": task.get("transform", ""),
            "hash": task.get("hash", "")}


def result_of(payload: dict):
    """A ``simulate.Result`` again, its scenario loaded from the payload's YAML."""
    sc = scenario_of(payload["scenario_yaml"], payload.get("transform", ""))
    return Result(payload["t"], dict(payload["signals"]), payload["steps"],
                  payload["derivative_evals"], payload["wall_s"], sc,
                  build_s=payload.get("build_s", 0.0))


def check_finite(res):
    """A run whose state went non-finite has failed even if the integrator did not say so (a
    fixed-step scheme past its stability limit): ``RunError`` with the time and the coordinates.
    Every ``q:``/``v:`` signal the run logged: the full linkage's joints, or the simplified
    plant's masses and rudder."""
    coords = sorted({k[2:] for k in res.signals if k[:2] in ("q:", "v:")})
    bad = np.zeros(len(res.t), dtype=bool)
    for c in coords:
        for k in (f"q:{c}", f"v:{c}"):
            if k in res.signals:
                bad |= ~np.isfinite(np.asarray(res[k]))
    if bad.any():
        i = int(np.argmax(bad))
        names = [c for c in coords if not all(np.isfinite(res[k][i]) for k in (f"q:{c}", f"v:{c}")
                                               if k in res.signals)]
        raise RunError(f"non-finite linkage state from t = {res.t[i]:.6g} s "
                       f"({', '.join(names)}) after {res.steps} steps")
