"""Yaw damper on/off study in the closed loop (thesis sec. 2.1.3.5, 5.3.3.2).

For each flight case (cruise, yaw_kick) and the damper off and on:
* the Dutch roll of the linearized closed loop (whole diagram, finite differences about rest;
  the PCU valve overlap is set to zero for the linearization only: a dead band has no
  small-signal gain, so a linearization through it would show no yaw damper at all);
* the Dutch roll from the simulated nonlinear response to a pedal doublet (full hydraulics
  with the overlap): a damped sinusoid fitted to the yaw rate over the first two cycles after
  the pedal release (``damping_fit``), compared with the linearization and, where they differ
  by more than 20 %, why (``transient_notes``); the residual oscillation left at the end of the
  record (in cruise with the damper on, a limit cycle of the valve overlap: measured), read
  apart, and again without the overlap;
* a pedal kick: peak yaw rate and lateral acceleration;
* a sustained pedal input: the washout must let it through (yaw rate at the end, on vs off);
* a gain sweep of both channels: the Dutch-roll root locus of the linearized closed loop.

``sets`` (the command's ``--set``) apply on top of every scenario the study builds; the keys it
varies itself (``OWN_KEYS``) are refused. The aircraft-only pictures (``aircraft/``) use no
scenario.
"""
import json
import logging
from pathlib import Path

import numpy as np

from ..model.build import build
from ..model.config import load_scenario
from ..errors import InputError
from ..plots import aircraft as pa, study as plots_study
from ..systems.yaw_damper import YawDamper, YawDamperChannel
from .damping_fit import (SUSTAINED_MIN_FRACTION, SUSTAINED_OVER_TRANSIENT, fit_sustained,
                          fit_transient)
from . import dutch_roll
from .dutch_roll import dutch_roll_of, simulate_rudder_step
from ..runtime import outputs
from ..model.simulate import make_simulator, run
from ..units import G0

log = logging.getLogger(__name__)

CASES = ("cruise", "yaw_kick")
YD = {"off": "yaw_damper=!NoYawDamper {}", "on": "yaw_damper=!YawDamper {}"}
SMALL_SIGNAL = "actuator=!HydraulicPcu {hydraulics: {overlap_m: 0.0}}"
KICK = "pilot=!PedalForceProfile {times_s: [0.0, 0.1, 0.6, 0.7], forces_N: [0, 50, 50, 0]}"
OWN_KEYS = ("flight_case", "yaw_damper", "pilot", "simulation.duration_s")
NO_FRICTION = "friction={}"
DOUBLET_S = 20.0        # s, the doublet's record
FIT_CYCLES = 2.0        # damped periods of the transient fitted after the pedal release
TAIL_S = 6.0            # s, the record's end where the residual (limit-cycle) oscillation is read
RELEASE_FRACTION = 0.01  # the pedal is released once its force stays below 1 % of its peak
AGREE = 0.20            # the transient's zeta and the linearized one agree within 20 %
LARGE_RESIDUAL = 0.05   # a residual oscillation over 5 % of the transient biases the fit (assumed:
#                         on synthetic records 2 % moved zeta by up to 11 % when left unfitted)
GOOD_FIT_R2 = 0.98      # below this one damped mode does not describe the transient (assumed;
#                         the study's four doublets fit with R^2 0.992-1.000)


def check_sets(sets) -> list:
    """``sets`` checked before anything runs: none of ``OWN_KEYS`` (or below one), and each
    scenario the study builds loads with them."""
    for ov in sets:
        key = ov.partition("=")[0].strip()
        own = [k for k in OWN_KEYS if key == k or key.startswith(k + ".")]
        if own:
            raise InputError(f"--set {key}", f"study yaw-damper sets {own[0]} itself "
                             f"(it varies {', '.join(OWN_KEYS)})")
    for name in ("rudder_doublet", "sustained_pedal"):
        load_scenario(name, overrides=[f"flight_case={CASES[0]}", *sets])
    return list(sets)


def linearized_dutch_roll(case: str, yd: str, extra=()) -> dict:
    sc = load_scenario("rudder_doublet", overrides=[f"flight_case={case}", YD[yd], SMALL_SIGNAL,
                                                    "pilot=!PedalForceProfile {}", *extra])
    model = build(sc)
    sim = make_simulator(model)
    sim.AdvanceTo(1.0)                     # settle the pressures at rest
    z, w, lam, _ = dutch_roll_of(model.diagram, sim.get_context())
    return {"zeta": float(z), "wn_radps": float(w), "eigenvalue": [float(lam.real),
                                                                    float(lam.imag)]}


def simulated(case: str, yd: str, maneuver: str, duration: float, extra=()):
    overrides = [f"flight_case={case}", YD[yd], f"simulation.duration_s={duration}", *extra]
    if maneuver == "kick":
        overrides.append(KICK)
    name = "sustained_pedal" if maneuver == "sustained" else "rudder_doublet"
    return run(load_scenario(name, overrides=overrides)).resample(0.01)


def release_time(t, force) -> float:
    """The time (s) from which the pedal force stays below ``RELEASE_FRACTION`` of its peak."""
    f = np.abs(np.asarray(force, float))
    above = np.nonzero(f > RELEASE_FRACTION * f.max())[0] if f.max() > 0 else []
    if len(above) == 0 or above[-1] + 1 >= len(t):
        return float(t[0])
    return float(t[above[-1] + 1])


def free_response_damping(t, r, t_release: float, no_overlap_r=None) -> tuple:
    """(log_decrement, limit_cycle, fit) of the yaw rate r (rad/s) after the pedal release.

    log_decrement: the transient's damping, from a damped sinusoid fitted over the first
    ``FIT_CYCLES`` cycles (``damping_fit.fit_transient``). limit_cycle: the sinusoid left over
    the last ``TAIL_S`` s (``damping_fit.fit_sustained``), beside the fitted transient's envelope
    extrapolated there, and the same reading of ``no_overlap_r`` (the doublet with the PCU valve
    overlap set to zero) when given."""
    tail = fit_sustained(t, r, TAIL_S)
    try:
        fit = fit_transient(t, r, t_release, FIT_CYCLES, sustained=tail)
    except ValueError as e:
        return {"zeta": None, "wn_radps": None, "note": f"no transient to fit: {e}"}, None, None
    envelope = float(fit.envelope(tail.window_s[0]))
    logdec = {
        "zeta": fit.zeta, "wn_radps": fit.wn_radps,
        "method": f"damped sinusoid (plus offset and slope) fitted to the yaw rate over "
                  f"{FIT_CYCLES:g} damped periods from its first peak after the pedal release "
                  f"(damping_fit.fit_transient); the transient's damping, not the residual "
                  f"oscillation's (limit_cycle)",
        "release_s": t_release, "window_s": [round(v, 6) for v in fit.window_s],
        "n_cycles": fit.n_cycles,
        "r_squared": fit.r_squared, "transient_amplitude_radps": fit.amplitude,
        "with_sustained_term": fit.sustained_radps is not None}
    limit = {"amplitude_radps": tail.amplitude, "frequency_radps": tail.frequency_radps,
             "window_s": list(tail.window_s), "r_squared": tail.r_squared,
             "over_transient": tail.amplitude / fit.amplitude,
             "transient_envelope_radps": envelope,
             "sustained": tail.amplitude > SUSTAINED_OVER_TRANSIENT * envelope}
    if no_overlap_r is not None:
        limit["without_valve_overlap_radps"] = fit_sustained(t, no_overlap_r, TAIL_S).amplitude
    limit["note"] = limit_cycle_note(limit)
    return logdec, limit, fit


def limit_cycle_note(limit: dict) -> str:
    """What the record's end holds, in one sentence computed from ``limit``."""
    amp, (t0, t1) = limit["amplitude_radps"], limit["window_s"]
    if not limit["sustained"]:
        return (f"the record's end ({amp:.2g} rad/s at {t0:.0f}-{t1:.0f} s) is the transient "
                f"still decaying (its envelope there {limit['transient_envelope_radps']:.2g} "
                f"rad/s): no sustained oscillation can be told from it")
    if limit["over_transient"] < SUSTAINED_MIN_FRACTION:
        return (f"a residual of {amp:.2g} rad/s ({100 * limit['over_transient']:.2g} % of the "
                f"transient) remains at {t0:.0f}-{t1:.0f} s: negligible, under the "
                f"{100 * SUSTAINED_MIN_FRACTION:.0f} % that would bias the transient's fit")
    note = (f"a sustained oscillation of {amp:.2g} rad/s at {limit['frequency_radps']:.2f} "
            f"rad/s ({100 * limit['over_transient']:.1f} % of the transient) remains at "
            f"{t0:.0f}-{t1:.0f} s, where the transient has decayed to "
            f"{limit['transient_envelope_radps']:.1g} rad/s")
    bare = limit.get("without_valve_overlap_radps")
    if bare is None:
        return note
    if bare < 0.2 * amp:
        return note + (f"; with the PCU valve overlap set to zero it is {bare:.2g} rad/s: the "
                       f"valve's dead band sustains it")
    return note + f"; without the valve overlap it stays ({bare:.2g} rad/s)"


def transient_notes(logdec: dict, limit: dict, lin: dict, lin_free: dict) -> dict:
    """The transient's zeta against the linearized one: ratio, agreement within ``AGREE``, the
    notes computed from the numbers, and ``why`` (the notes that explain it) where they differ
    by more than that."""
    est, z = logdec["zeta"], lin["zeta"]
    ratio = est / z
    agrees = abs(ratio - 1.0) <= AGREE
    notes = [f"the transient's zeta {est:.3f} is {100 * (ratio - 1):+.0f} % from the "
             f"linearized {z:.3f} ({'within' if agrees else 'beyond'} {100 * AGREE:.0f} %)"]
    why = []
    zf = lin_free["zeta"]
    beyond = (est - z) * (zf - z) > 0 and abs(est - z) > abs(zf - z)
    if abs(zf / z - 1.0) > AGREE and (est - z) * (zf - z) > 0:
        side = "beyond the friction-free one" if beyond else "between them"
        why.append(f"the linearization about rest holds the linkage in stiction (the friction's "
                   f"pre-sliding stiffness), zeta {z:.3f}; without friction it is {zf:.3f}; the "
                   f"transient lies {side}: the friction slides during the doublet")
    if limit["sustained"] and limit["over_transient"] > LARGE_RESIDUAL:
        why.append(f"the residual oscillation is {100 * limit['over_transient']:.0f} % of the "
                   f"transient's amplitude, which the fitted decay partly takes for its own")
    if logdec["r_squared"] < GOOD_FIT_R2:
        why.append(f"one damped mode fits the transient with R^2 {logdec['r_squared']:.3f} only: "
                   f"a second mode, or a damping that changes with the amplitude")
    if not agrees and not why:
        why.append(f"not explained by the friction's state (zeta {zf:.3f} without it), the "
                   f"residual oscillation ({100 * limit['over_transient']:.1f} % of the "
                   f"transient) or the fit (R^2 {logdec['r_squared']:.3f})")
    return {"linearized_zeta": z, "over_linearized": ratio, "agrees_within": AGREE,
            "agrees": agrees, "notes": notes + why, "why": None if agrees else "; ".join(why)}


def doublet_damping(case: str, yd: str, sets=()) -> dict:
    """The doublet's damping beside the linearizations, for one case and damper setting:
    ``{"linearized", "linearized_without_friction", "log_decrement", "limit_cycle"}``, and
    the runs behind them (``"doublet"``, the ``Result``; ``"fit"``, the ``TransientFit``)."""
    lin = linearized_dutch_roll(case, yd, sets)
    lin_free = linearized_dutch_roll(case, yd, [*sets, NO_FRICTION])
    doublet = simulated(case, yd, "doublet", DOUBLET_S, sets)
    bare = simulated(case, yd, "doublet", DOUBLET_S, [*sets, SMALL_SIGNAL])
    t, r = doublet.t, doublet["yaw_rate_radps"]
    logdec, limit, fit = free_response_damping(t, r, release_time(t, doublet["pedal_force_N"]),
                                               bare["yaw_rate_radps"])
    if fit is not None:
        logdec.update(transient_notes(logdec, limit, lin, lin_free))
    return {"linearized": lin, "linearized_without_friction": lin_free, "log_decrement": logdec,
            "limit_cycle": limit, "doublet": doublet, "fit": fit}


def gain_sweep(case: str, factors=(0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0), sets=()):
    """Both channels' gain times each factor (of the designed YawDamperChannel gain)."""
    gain = YawDamperChannel().gain_m_per_rad_s
    rows = []
    for f in factors:
        extra = [f"yaw_damper.channels=[{{gain_m_per_rad_s: {gain * f}}}, "
                 f"{{gain_m_per_rad_s: {gain * f}}}]", *sets]
        d = linearized_dutch_roll(case, "on", extra)
        rows.append({"gain_factor": f, **d})
    return rows


def run_study(out_dir: Path, sets=()) -> dict:
    sets = check_sets(sets)
    out_dir = Path(out_dir)
    summary = {"cases": {}, "sets": sets}
    for case in CASES:
        entry = {}
        runs, fits = {}, {}
        for yd in ("off", "on"):
            log.info("  %s, yaw damper %s", case, yd)
            damping = doublet_damping(case, yd, sets)
            doublet, fits[yd] = damping.pop("doublet"), damping.pop("fit")
            kick = simulated(case, yd, "kick", 10.0, sets)
            sustained = simulated(case, yd, "sustained", 30.0, sets)
            entry[yd] = {**damping,
                         "kick_peak_yaw_rate_radps": float(np.abs(kick["yaw_rate_radps"]).max()),
                         "kick_peak_ay_g": float(np.abs(kick["ay_mps2"]).max() / G0),
                         "sustained_yaw_rate_end_radps": float(sustained["yaw_rate_radps"][-1])}
            runs[yd] = {"doublet": doublet, "kick": kick, "sustained": sustained}
        off, on = entry["off"]["sustained_yaw_rate_end_radps"], entry["on"][
            "sustained_yaw_rate_end_radps"]
        entry["sustained_on_over_off"] = float(on / off) if off else None
        entry["gain_sweep"] = gain_sweep(case, sets=sets)
        summary["cases"][case] = entry
        for maneuver in ("doublet", "kick", "sustained"):
            plots_study.on_off(runs, maneuver, out_dir / f"{case}_{maneuver}.png",
                               f"{case}: {maneuver}, yaw damper off vs on",
                               fits if maneuver == "doublet" else None)
        plots_study.root_locus(entry["gain_sweep"], out_dir / f"{case}_root_locus.png", case)
    summary["aircraft_plots"] = [str(p) for p in aircraft_plots(out_dir / "aircraft")]
    outputs.write_text(out_dir, "summary.json", json.dumps(summary, indent=2))
    return summary


def aircraft_plots(out_dir) -> list:
    """The aircraft-side pictures (``plots.aircraft``): turbulence PSD, the yaw-damper root locus
    of the ideal-actuator loop (gain x 0..2), 0.5 deg rudder steps with the damper off and on."""
    out_dir = Path(out_dir)
    sweeps = {case: dutch_roll.gain_sweep(case, YawDamper(), np.linspace(0, 2, 41))
              for case in CASES}
    paths = [pa.plot_turbulence_psd(str(out_dir)), pa.plot_yaw_damper_locus(str(out_dir), sweeps)]
    step = np.radians(0.5)
    for case in CASES:
        t, y, _ = simulate_rudder_step(case, step, 30.0)
        on = simulate_rudder_step(case, step, 30.0, YawDamper())
        paths.append(pa.plot_rudder_step(str(out_dir), case, (t, y), on))
    return paths
