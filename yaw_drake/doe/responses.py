"""A study's responses: numbers computed from a finished run, or from a run and the study's
shared reference run (the twin without the nonlinearities).

A response is a function ``f(run, reference=None, **params) -> {column: float}`` of
``simulate.Result``s. A study lists them by name with their parameters:

```yaml
responses:
  - {peak_abs: {signal: rudder_deg, after_s: 2.0}}
  - {max_abs_difference: {signal: rudder_deg, after_s: 2.0}}     # needs the reference
  - kick                 # the chapter 5 responses (after_s: the scenario's kick.after_s)
  - {call: {function: my_package.module:fn, columns: [a, b], needs_reference: true,
            params: {x: 1}}}                                      # any importable function
```

The code that runs a study knows nothing of which responses it has: a worker imports the
function by its name (``module:function``) and calls it.
"""
import dataclasses as dc
import difflib
import importlib
import inspect
import math

import numpy as np

from ..errors import InputError
from ..model.kick import kick_config, kick_responses
from .energy import feel_energies, kinetic_energies

# the chapter 5 kick responses (issue 11, yaw_drake.model.kick.kick_responses): agreed keys
KICK_COLUMNS = ("kick_objective_deg", "kick_onset_s", "kick_rise_s", "rest_angle_change_deg",
                "peak_rudder_rate_degps", "rudder_kinetic_energy_J", "feel_energy_J",
                "peak_ay_cg_g", "peak_ay_cockpit_g")
KICK_EXTRA = ("kick_amplitude_deg", "offset_deg", "kick_peak_time_s", "feel_energy_release_J",
              "kick_2s_step_deg", "kick_2s_step_end_s", "secondary_feel_energy_J",
              "secondary_feel_energy_release_J")
# kick_2s_step_deg, the largest change within 2 s, is the kick proper apart from the offset the
# objective also holds: what separates the yaw damper on from off (thesis Fig. 5.17)


@dc.dataclass
class ResponseSpec:
    name: str                  # as the study names it
    function: str              # module:function a worker calls
    params: dict
    columns: list              # the columns it gives
    needs_reference: bool
    optional: list = dc.field(default_factory=list)   # columns it may leave out (None then)

    def as_dict(self):
        return dc.asdict(self)


def _window(res, after_s=0.0, before_s=math.inf):
    t = np.asarray(res.t)
    keep = (t >= after_s) & (t <= before_s)
    if not keep.any():
        raise InputError("responses", f"no samples between {after_s} and {before_s} s "
                         f"(the run ends at {t[-1]:.3g} s)")
    return keep


def _signal(res, name):
    if name not in res.signals:
        close = difflib.get_close_matches(name, list(res.signals), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise InputError("responses", f"no signal {name!r} in the run{hint}")
    return np.asarray(res[name])


def peak_abs(run, reference=None, signal="rudder_deg", after_s=0.0, before_s=math.inf):
    """max |signal| over [after_s, before_s]."""
    keep = _window(run, after_s, before_s)
    return {f"peak_abs_{signal}": float(np.max(np.abs(_signal(run, signal)[keep])))}


def rest_change(run, reference=None, signal="rudder_deg", at_s=0.0):
    """signal at the end of the run minus its value at ``at_s`` (after the input: the change of
    the rest angle)."""
    x = _signal(run, signal)
    return {f"rest_change_{signal}": float(x[-1] - np.interp(at_s, run.t, x))}


def max_abs_difference(run, reference=None, signal="rudder_deg", after_s=0.0):
    """max over t >= after_s of |signal(t) - signal_reference(t)| (the thesis' objective,
    T:2866-2868, for signal rudder_deg), on the union of both runs' sample times."""
    t = np.union1d(run.t, reference.t)
    t = t[(t >= after_s) & (t <= min(run.t[-1], reference.t[-1]))]
    if not len(t):
        raise InputError("responses", f"no samples after {after_s} s")
    a = np.interp(t, run.t, _signal(run, signal))
    b = np.interp(t, reference.t, _signal(reference, signal))
    return {f"max_abs_difference_{signal}": float(np.max(np.abs(a - b)))}


def peak_kinetic_energy(run, reference=None, body="rudder", after_s=0.0):
    """Peak kinetic energy (J) of one linkage body over t >= after_s (thesis Table 5.3's
    objective is the rudder's)."""
    keep = _window(run, after_s)
    key = f"kinetic:{body}"
    ke = kinetic_energies(run)
    if key not in ke:
        raise InputError("responses", f"no body {body!r} (known: {', '.join(k[8:] for k in ke)})")
    return {f"peak_kinetic_energy_{body}_J": float(np.max(ke[key][keep]))}


def peak_feel_energy(run, reference=None, after_s=0.0):
    """Peak potential energy (J) stored in the primary feel unit (thesis Figs. 5.14-5.15)."""
    keep = _window(run, after_s)
    return {"peak_primary_feel_energy_J":
            float(np.max(feel_energies(run)["potential:primary_feel"][keep]))}


def kick(run, reference=None, after_s=None, end_s=None):
    """The chapter 5 kick responses (``yaw_drake.model.kick.kick_responses``, issue 11) of a
    run against the study's "without" twin; ``after_s``/``end_s`` default to the scenario's
    ``kick:`` block."""
    kc = kick_config(run.scenario)
    after = kc.after_s if after_s is None else after_s
    end = (kc.end_s if end_s is None else end_s) or None
    return kick_responses(run, reference, after, end, run.scenario,
                          closed_loop=kc.loop == "closed")


# name -> (function, needs_reference, columns(params) -> list)
BUILTIN = {
    "peak_abs": (peak_abs, False, lambda p: [f"peak_abs_{p.get('signal', 'rudder_deg')}"]),
    "rest_change": (rest_change, False, lambda p: [f"rest_change_{p.get('signal', 'rudder_deg')}"]),
    "max_abs_difference": (max_abs_difference, True,
                           lambda p: [f"max_abs_difference_{p.get('signal', 'rudder_deg')}"]),
    "peak_kinetic_energy": (peak_kinetic_energy, False,
                            lambda p: [f"peak_kinetic_energy_{p.get('body', 'rudder')}_J"]),
    "peak_feel_energy": (peak_feel_energy, False, lambda p: ["peak_primary_feel_energy_J"]),
}


def import_function(spec: str, where: str = "function"):
    module, _, name = spec.partition(":")
    try:
        fn = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as e:
        raise InputError(where, f"cannot import {spec} ({e})") from None
    if not callable(fn):
        raise InputError(where, f"{spec} is not callable")
    return fn


def _check_params(fn, params, where, skip=2):
    sig = inspect.signature(fn)
    ps = list(sig.parameters.values())[skip:]
    if any(p.kind == p.VAR_KEYWORD for p in ps):
        return
    known = [p.name for p in ps]
    for k in params:
        if k not in known:
            close = difflib.get_close_matches(k, known, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise InputError(f"{where}.{k}", f"unknown parameter{hint} (known: {', '.join(known)})")
    for p in ps:
        if p.default is p.empty and p.name not in params:
            raise InputError(where, f"parameter {p.name!r} is required")


def check_responses(items, where) -> list:
    """The study's response list as ``ResponseSpec``s (names and parameters checked)."""
    if not isinstance(items, list) or not items:
        raise InputError(where, "expected a non-empty list of responses")
    out = []
    for i, item in enumerate(items):
        if isinstance(item, ResponseSpec):
            out.append(item)
            continue
        w = f"{where}[{i}]"
        if isinstance(item, str):
            name, params = item, {}
        elif isinstance(item, dict) and len(item) == 1:
            (name, params), = item.items()
            params = dict(params or {})
        else:
            raise InputError(w, f"expected a name or {{name: {{parameters}}}}, got {item!r}")
        if name == "kick":
            import_function("yaw_drake.model.kick:kick_responses",
                            f"{w}.kick (the chapter 5 kick responses, issue 11)")
            _check_params(kick, params, f"{w}.kick")
            out.append(ResponseSpec("kick", f"{__name__}:kick", params,
                                    list(KICK_COLUMNS + KICK_EXTRA), True, list(KICK_EXTRA)))
        elif name == "call":
            out.append(_call_spec(params, f"{w}.call"))
        elif name in BUILTIN:
            fn, needs_ref, cols = BUILTIN[name]
            _check_params(fn, params, f"{w}.{name}")
            out.append(ResponseSpec(name, f"{__name__}:{fn.__name__}", params, cols(params),
                                    needs_ref))
        else:
            known = sorted(BUILTIN) + ["kick", "call"]
            close = difflib.get_close_matches(str(name), known, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise InputError(w, f"unknown response {name!r}{hint} (known: {', '.join(known)})")
    cols = [c for r in out for c in r.columns]
    dup = sorted({c for c in cols if cols.count(c) > 1})
    if dup:
        raise InputError(where, f"two responses give the same columns {dup}")
    return out


def _call_spec(p, where):
    known = {"function", "columns", "needs_reference", "params"}
    for k in p:
        if k not in known:
            raise InputError(f"{where}.{k}", f"unknown key (known: {', '.join(sorted(known))})")
    if "function" not in p or "columns" not in p:
        raise InputError(where, "needs function (module:function) and columns")
    fn = import_function(p["function"], f"{where}.function")
    params = dict(p.get("params") or {})
    _check_params(fn, params, f"{where}.params")
    return ResponseSpec("call", p["function"], params, list(p["columns"]),
                        bool(p.get("needs_reference", False)))


def compute(spec: ResponseSpec, run, reference=None) -> dict:
    """The columns of one response on a finished run (on a worker)."""
    fn = import_function(spec.function, f"responses.{spec.name}")
    values = fn(run, reference, **spec.params)
    missing = [c for c in spec.columns if c not in values and c not in spec.optional]
    if missing:
        raise InputError(f"responses.{spec.name}", f"{spec.function} gave no {missing}")
    return {c: _number(values.get(c)) for c in spec.columns}


def _number(v):
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None
