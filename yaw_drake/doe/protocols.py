"""How a study's runs are made from their scenarios, and what they share (the reference).

A protocol is two functions of plain data, run on the workers:

* ``reference(task) -> payload``: what every run of the study shares, computed once (a dict of
  arrays, so it pickles and ships to each worker once);
* ``run(scenario, payload) -> (run, reference_run)``: one run of the study, and the run its
  responses compare with (None without a reference).

``simulate`` (the default): the reference is ``simulate.run`` of the reference scenario (the
study's scenario with ``reference.set`` on top, ``reference.transform`` applied); each run is
``simulate.run`` of its own scenario.

``kick`` (thesis ch. 5, ``yaw_drake.model.kick``, issue 11): the scenario's ``kick:`` block
says how. The reference is ``run_reference`` of the study's scenario: the twin without the
nonlinearities (``without_twin``) and, in the two-step replay, step 1's flight and its
recording. Each run is step 2 with the run's own linkage driven by that recording
(``kick.loop: two_step``), or the closed loop (``closed``); its responses compare it with the
twin's run. The twin of every run of a study is the study scenario's: the factors change
clearances (made rigid in the twin) and static friction (off in the twin).
"""
import dataclasses as dc

from ..engine.ode import identity_memo
from ..model.build import Recording
from ..model.kick import kick_config, run_reference
from ..model.simulate import run
from .payload import check_finite, payload_of, result_of, scenario_of

PROTOCOLS = ("simulate", "kick")
TWIN_TRANSFORM = "yaw_drake.model.kick:without_twin"


def _payload(res, scenario_yaml, transform=""):
    return payload_of(res, {"scenario_yaml": scenario_yaml, "transform": transform})


# --- simulate ---------------------------------------------------------------------------
def simulate_reference(task: dict) -> dict:
    sc = scenario_of(task["scenario_yaml"], task.get("transform", ""), task.get("where", "run"))
    res = run(sc)
    check_finite(res)
    return {"protocol": "simulate", "run": _payload(res, task["scenario_yaml"],
                                                    task.get("transform", ""))}


def simulate_run(sc, reference: dict = None):
    return run(sc), (result_of(reference["run"]) if reference else None)


# --- kick (thesis ch. 5) --------------------------------------------------------------------
def _kick_config(sc):
    return kick_config(sc)


def kick_reference(task: dict) -> dict:
    sc = scenario_of(task["scenario_yaml"], task.get("transform", ""), task.get("where", "run"))
    ref = run_reference(sc)
    check_finite(ref.without_run)
    rec = ref.recording
    # the twin's scenario as loadable data: the task's YAML and its transforms, then the twin
    # (ref.twin_yaml is only the twin's fingerprint)
    twin = ",".join(filter(None, (task.get("transform", ""), TWIN_TRANSFORM)))
    return {"protocol": "kick", "twin_yaml": ref.twin_yaml,
            "run": _payload(ref.without_run, task["scenario_yaml"], twin),
            "step1": None if ref.step1_run is None else _payload(ref.step1_run,
                                                                 task["scenario_yaml"], twin),
            "recording": None if rec is None else {f.name: getattr(rec, f.name)
                                                   for f in dc.fields(rec)}}


# The shared reference as a Result, per worker process: every run of a study gets the same
# payload object, and loading its scenario from YAML again costs ~0.1 s a run. Keyed by the
# payload's identity (the payload is kept, so the identity is not reused).
_REFERENCE_RESULTS: dict = {}


def _reference_result(payload: dict):
    return identity_memo(_REFERENCE_RESULTS, payload, result_of, size=4)


def kick_run(sc, reference: dict):
    kc = _kick_config(sc)
    if kc.loop == "closed" or reference.get("recording") is None:
        res = run(sc)
    else:
        res = run(sc, replay=Recording(**reference["recording"]),
                  prescribe_yaw_damper=kc.prescribe_yaw_damper)
    return res, _reference_result(reference["run"])


def reference_function(name: str):
    return {"simulate": simulate_reference, "kick": kick_reference}[name]


def run_function(name: str):
    return {"simulate": simulate_run, "kick": kick_run}[name]
