"""The thesis' chapter 5 kick responses: a scenario run with and without its nonlinearities.

One family of functions used by the ch. 5 scenarios, ``simulate --json`` and the DOE alike:

* ``without_twin(scenario)``: the scenario with the nonlinearities of T:3070 off (``KickConfig``
  in ``config.py`` says how: rod-end clearances rigid, stiction off, Coulomb friction kept or
  not, the valve's too);
* ``run_reference(scenario)``: what every run of a study shares (``KickReference``): the twin's
  run and, for the two-step replay, step 1 and its recording;
* ``run_kick(scenario, reference=None)``: the scenario's run (closed loop, or step 2 of the
  replay driven by the reference's recording) and its responses against the reference;
* ``kick_responses(with_run, without_run, after_s)``: the figures, from two Results.

Two loops (``kick.loop``):

* ``two_step`` (thesis sec. 5.2.2): step 1 flies the aircraft in the closed loop (pedal profile,
  turbulence, yaw damper) with the twin's linkage and records the aircraft motion, the station
  accelerations' inputs and the yaw-damper actuator command (``simulate.recording``); step 2
  drives each linkage (with and without the nonlinearities) alone with the same pedal profile,
  the recorded yaw-damper actuator motion prescribed at the mixer, the recorded aircraft motion
  into the station accelerations (Eqn. 22) and the hinge moment (of rudder angle only when the
  scenario's C_h_beta is 0). Nothing feeds back from the rudder to the aircraft; both twins see
  the same inputs, which is what makes their difference the thesis' objective.
* ``closed``: both runs in the closed loop (each with its own aircraft response and yaw-damper
  reaction; the same turbulence realization).

Definitions (``kick_responses``), on the with-run's step times t >= ``after_s`` (the without
run interpolated there; ``end_s`` > 0 cuts the window):

* d(t) = rudder_with(t) - rudder_without(t) (deg);
* ``kick_objective_deg`` = max |d(t)|: the objective of T:2866-2868 / T:3066-3072;
* e(t) = d(t) - d(after_s): the change since the end of the pedal motion (the kick proper; the
  constant offset the clearances leave after the pedal motion, T:2885-2887, is d(after_s),
  ``offset_deg``); A = e(t*) at t* = argmax |e| (``kick_amplitude_deg``, ``kick_peak_time_s``);
* ``kick_onset_s``: t10, the last time before t* at which |e| < 0.1 |A| (the kick leaves its
  10 % band for good);
* ``kick_rise_s``: t90 - t10, t90 the first time after t10 at which |e| >= 0.9 |A|
  (the 10-90 % rise; nan when A = 0);
* ``rest_angle_change_deg``: e averaged over the last second of the window (the kick as a
  step-like change of the rest angle, T:3100-3102);
* ``kick_2s_step_deg``: the largest change of e within 2 s (signed; ``kick_2s_step_end_s`` the
  time it ends): the thesis' "0.14 degree kick, on a two second period" (T:3096);
* ``peak_rudder_rate_degps``: max |rudder rate| of the with-run; ``peak_kick_rate_degps``:
  max |de/dt|;
* ``rudder_kinetic_energy_J``: max of I_rudder omega^2 / 2 of the with-run (I about the hinge);
* ``feel_energy_J``: max potential energy stored in the primary feel unit (with-run), its
  share of the centering force integrated over the forward quadrant's pedal-equivalent
  travel; ``feel_energy_release_J`` = E(t10) - E(t90), what it gave up during the rise; the
  same for the secondary unit at the torque tube (``secondary_feel_energy*``);
* ``peak_ay_cg_g``, ``peak_ay_cockpit_g``: max |lateral acceleration| (g) at the c.g. and at the
  pilot's seat (the flight case's sensor station) of the aircraft alone (yaw damper off)
  answering e(t) as a rudder input from rest at after_s: what the kick does to the aircraft,
  the same figure in both loops; the closed loop also reports the pair's own difference
  ``loop_peak_ay_cg_g``.

Every figure is over the window only; every value is measured, never set to the thesis'.
"""
from __future__ import annotations

import dataclasses as dc
import logging

import numpy as np

from ..systems.aircraft import dimensional_matrices, flight_case
from .build_simplified import two_mass_index
from .config import KickConfig, Scenario
from ..errors import InputError
from .linkage import joint_inertias
from .simulate import Result, recording, run
from ..systems.clearance import RigidConnection, RodEndClearance
from ..systems.friction import AdamsFriction, LuGreFriction, NullFriction
from ..units import DEG, G0

log = logging.getLogger(__name__)

# The thesis' figures the responses are set beside (docs/thesis-notes.md, sec. 5.3, S4):
# a kick of about 0.14 deg (Table 5.4 max 0.14121, trial 12), about 10 s after the start
# (Fig. 5.16: 10.1 s), rising in about 2 s (trial 16, T:3100-3102).
KICK_THESIS = {"kick_objective_deg": 0.14, "kick_onset_s": 10.1, "kick_rise_s": 2.0,
               "table_5_4_range_deg": [0.095711, 0.14121]}
RESPONSE_KEYS = ("kick_objective_deg", "kick_onset_s", "kick_rise_s", "rest_angle_change_deg",
                 "kick_2s_step_deg",
                 "peak_rudder_rate_degps", "rudder_kinetic_energy_J", "feel_energy_J",
                 "peak_ay_cg_g", "peak_ay_cockpit_g")


@dc.dataclass
class KickReference:
    """What the runs of one study share: the "without" twin's run and, for the two-step replay,
    step 1's run and recording. ``twin_yaml`` identifies the twin it was made for."""
    without_run: Result
    twin_yaml: str
    recording: object = None       # build.Recording (two_step)
    step1_run: Result = None       # two_step


def kick_config(sc: Scenario) -> KickConfig:
    return sc.kick if sc.kick is not None else KickConfig()


# ---------------------------------------------------------------------------------------------
def _friction_off(p, keep_coulomb: bool):
    """A friction variant with its stiction off: the sliding part, or nothing."""
    if isinstance(p, NullFriction) or not keep_coulomb:
        return NullFriction()
    if isinstance(p, AdamsFriction):
        return dc.replace(p, effect="sliding")
    if isinstance(p, LuGreFriction):
        return AdamsFriction(mu_static=1.0, mu_dynamic=1.0, preload=p.a0,
                             transition_velocity=p.vs, viscous=p.sigma2, effect="sliding")
    raise InputError("kick", f"no stiction-off form for {type(p).__name__}")


def without_twin(sc: Scenario, keep_coulomb: bool = None) -> Scenario:
    """``sc`` without its nonlinearities (T:3070): every rod-end clearance rigid (the null
    variant ``RigidConnection``), every stiction off (ADAMS friction ``effect: sliding`` when
    Coulomb friction is kept, else no friction); the control-valve friction likewise."""
    kc = kick_config(sc)
    keep = kc.keep_coulomb if keep_coulomb is None else keep_coulomb
    rods = sc.rods
    for f in dc.fields(rods):
        if isinstance(getattr(rods, f.name), RodEndClearance):
            rigid = type(rods)().pcu_attachment if f.name == "pcu_attachment" else RigidConnection()
            rods = dc.replace(rods, **{f.name: rigid})
    fr = sc.friction
    fr = dc.replace(fr, **{f.name: _friction_off(getattr(fr, f.name), keep)
                           for f in dc.fields(fr)
                           if isinstance(getattr(fr, f.name), (NullFriction, AdamsFriction,
                                                               LuGreFriction))})
    act = sc.actuator
    valve = getattr(act, "friction", None)
    if valve is not None and hasattr(valve, "without_stiction"):
        act = dc.replace(act, friction=valve.without_stiction(keep))
    return dc.replace(sc, rods=rods, friction=fr, actuator=act,
                      description=f"without nonlinearities: {sc.description}".strip())


def _yaml(sc: Scenario) -> str:
    """The scenario's fingerprint (its description aside): the dataclasses' repr, every field
    with its value (Drake's SimulatorConfig included)."""
    return repr(dc.replace(sc, description=""))


# ---------------------------------------------------------------------------------------------
def run_reference(sc: Scenario, progress: bool = False) -> KickReference:
    """The runs a study shares: the twin (closed loop), or step 1 and the twin's step 2.
    ``progress``: each run logs its simulated time (``simulate.run``)."""
    kc = kick_config(sc)
    twin = without_twin(sc)
    if kc.loop == "closed":
        log.info("kick: without nonlinearities (closed loop)")
        return KickReference(run(twin, progress=progress), _yaml(twin))
    log.info("kick: step 1: the flight with the linkage without nonlinearities (closed loop)")
    step1 = run(twin, progress=progress)
    rec = recording(step1)
    log.info("kick: step 2: the linkage without nonlinearities, replayed")
    without = run(twin, progress=progress, replay=rec,
                  prescribe_yaw_damper=kc.prescribe_yaw_damper)
    return KickReference(without, _yaml(twin), rec, step1)


def run_kick(scenario: Scenario, reference: KickReference = None, progress: bool = False) -> dict:
    """Run ``scenario`` and its "without" twin (or reuse ``reference``, from ``run_reference`` of
    a scenario with the same twin: a DOE computes it once per study) and return
    {"responses": kick_responses(...), "with_run": Result, "without_run": Result,
    "step1_run": Result or None, "reference": KickReference}."""
    kc = kick_config(scenario)
    if reference is None:
        reference = run_reference(scenario, progress)
    elif reference.twin_yaml != _yaml(without_twin(scenario)):
        raise InputError("kick reference", "made for another twin: the scenario differs from the "
                         "reference's in more than its clearances and stiction")
    if kc.loop == "closed":
        log.info("kick: with the nonlinearities (closed loop)")
        with_run = run(scenario, progress=progress)
    else:
        log.info("kick: step 2: the linkage with the nonlinearities, replayed")
        with_run = run(scenario, progress=progress, replay=reference.recording,
                       prescribe_yaw_damper=kc.prescribe_yaw_damper)
    resp = kick_responses(with_run, reference.without_run, kc.after_s,
                          kc.end_s or None, scenario, closed_loop=kc.loop == "closed")
    return {"responses": resp, "with_run": with_run, "without_run": reference.without_run,
            "step1_run": reference.step1_run, "reference": reference}


# ---------------------------------------------------------------------------------------------
def _window(res: Result, after_s, end_s):
    t = np.asarray(res.t)
    keep = t >= after_s - 1e-12
    if end_s is not None:
        keep &= t <= end_s + 1e-12
    if keep.sum() < 2:
        raise InputError("kick.after_s", f"leaves fewer than 2 samples of the run "
                         f"({t[0]:.3g}-{t[-1]:.3g} s) after {after_s} s")
    return keep


def kick_responses(with_run: Result, without_run: Result, after_s: float, end_s: float = None,
                   scenario: Scenario = None, closed_loop: bool = None) -> dict:
    """The kick responses of a with/without pair (module docstring for every definition).
    ``scenario`` (default: the with-run's) gives the rudder inertia, the feel unit and the
    flight case."""
    sc = scenario if scenario is not None else with_run.scenario
    keep = _window(with_run, after_s, end_s)
    t = np.asarray(with_run.t)[keep]
    r_with = np.asarray(with_run["rudder_deg"])[keep]
    r_without = np.interp(t, without_run.t, without_run["rudder_deg"])
    d = r_with - r_without
    d0 = float(np.interp(after_s, t, d)) if t[0] <= after_s else float(d[0])
    e = d - d0
    k = int(np.argmax(np.abs(e)))
    amp = float(e[k])
    onset = rise = t90 = float("nan")
    if amp != 0.0:
        low = np.nonzero(np.abs(e[:k + 1]) < 0.1 * abs(amp))[0]
        i10 = int(low[-1]) if len(low) else 0
        high = np.nonzero(np.abs(e[i10:]) >= 0.9 * abs(amp))[0]
        i90 = i10 + int(high[0])
        onset, t90 = float(t[i10]), float(t[i90])
        rise = t90 - onset
    step, t_step = _largest_change(t, e, 2.0)
    last = t >= t[-1] - 1.0
    out = {"kick_objective_deg": float(np.max(np.abs(d))),
           "kick_onset_s": onset, "kick_rise_s": rise,
           "kick_amplitude_deg": amp, "kick_peak_time_s": float(t[k]), "offset_deg": d0,
           "rest_angle_change_deg": float(np.mean(e[last])),
           "kick_2s_step_deg": step, "kick_2s_step_end_s": t_step,
           "after_s": float(after_s), "window_end_s": float(t[-1])}
    rate = np.asarray(with_run["rudder_rate_degps"])[keep]
    out["peak_rudder_rate_degps"] = float(np.max(np.abs(rate)))
    out["peak_kick_rate_degps"] = float(np.max(np.abs(np.gradient(e, t)))) if len(t) > 2 else 0.0
    inertia = joint_inertias(sc.linkage)
    omega = rate * DEG
    out["rudder_kinetic_energy_J"] = float(np.max(0.5 * inertia["rudder_hinge"] * omega ** 2))
    energy = feel_energy(with_run, sc)[keep]
    out["feel_energy_J"] = float(np.max(energy))
    out["feel_energy_release_J"] = (float(np.interp(onset, t, energy) - np.interp(t90, t, energy))
                                    if np.isfinite(onset) else float("nan"))
    aft = feel_energy(with_run, sc, "secondary")[keep]
    out["secondary_feel_energy_J"] = float(np.max(aft))
    out["secondary_feel_energy_release_J"] = (
        float(np.interp(onset, t, aft) - np.interp(t90, t, aft)) if np.isfinite(onset)
        else float("nan"))
    if sc.flight_case != "ground":
        out.update(kick_lateral_acceleration(sc.flight_case, t, e))
        if closed_loop and "ay_mps2" in with_run.signals and "ay_mps2" in without_run.signals:
            ay = (np.asarray(with_run["ay_mps2"])[keep]
                  - np.interp(t, without_run.t, without_run["ay_mps2"]))
            out["loop_peak_ay_cg_g"] = float(np.max(np.abs(ay)) / G0)
    return out


def _largest_change(t, e, span_s):
    """(signed change, end time) of the largest |e(t) - e(t - span_s)| over the window."""
    j = np.searchsorted(t, t - span_s)
    ok = t - span_s >= t[0] - 1e-12
    if not ok.any():
        return float(e[-1] - e[0]), float(t[-1])
    change = np.where(ok, e - e[np.clip(j, 0, len(t) - 1)], 0.0)
    k = int(np.argmax(np.abs(change)))
    return float(change[k]), float(t[k])


def feel_energy(res: Result, sc: Scenario, unit: str = "primary") -> np.ndarray:
    """A feel unit's stored energy (J) along a run: its share of the centering force over its
    joint's pedal-equivalent travel
    (primary: forward quadrant; secondary: torque tube, build.py)."""
    primary = unit == "primary"
    share = sc.feel.primary_share if primary else 1.0 - sc.feel.primary_share
    if "q:front_mass" in res.signals:      # the simplified plant: the units on its two masses
        x = (np.asarray(res["q:front_mass"]) if primary else
             np.asarray(res["q:aft_mass"]) / two_mass_index(sc).kin.aft_per_pedal)
        return sc.feel.stored_energy(x, share)
    joint = "forward_quadrant_pivot" if primary else "torque_tube_pivot"
    x = np.asarray(res[f"q:{joint}"]) / sc.linkage.gains_per_pedal_m()[joint]
    return sc.feel.stored_energy(x, share)


def kick_lateral_acceleration(case_name: str, t, e_deg) -> dict:
    """Peak |ay| (g) at the c.g. and at the pilot's seat of the flight case's aircraft alone, from
    rest, with the rudder input e (deg) over t (resampled at 10 ms, linear)."""
    from scipy.signal import lsim
    A, B, C, D = dimensional_matrices(flight_case(case_name))
    tt = np.arange(t[0], t[-1] + 1e-9, 0.01)
    if len(tt) < 2:
        return {"peak_ay_cg_g": 0.0, "peak_ay_cockpit_g": 0.0}
    u = np.zeros((len(tt), 3))
    u[:, 1] = np.interp(tt, t, e_deg) * DEG
    _, y, _ = lsim((A, B, C[5:7], D[5:7]), u, tt - tt[0])
    return {"peak_ay_cg_g": float(np.max(np.abs(y[:, 0])) / G0),
            "peak_ay_cockpit_g": float(np.max(np.abs(y[:, 1])) / G0)}


def summary(out: dict) -> dict:
    """The responses of ``run_kick`` for JSON, with the runs' counts and the thesis' figures."""
    resp = dict(out["responses"])
    runs = {"with": out["with_run"], "without": out["without_run"], "step1": out["step1_run"]}
    resp["runs"] = {k: {"steps": r.steps, "derivative_evals": r.derivative_evals,
                        "wall_s": r.wall_s} for k, r in runs.items() if r is not None}
    resp["thesis"] = dict(KICK_THESIS)
    return resp
