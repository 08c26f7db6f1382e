"""Yaw damper on/off study in the closed loop (thesis sec. 2.1.3.5, 5.3.3.2).

For each flight case (cruise, yaw_kick) and the damper off and on:
* the Dutch roll of the linearized closed loop (whole diagram, finite differences about rest;
  the PCU valve overlap is set to zero for the linearization only: a dead band has no
  small-signal gain, so a linearization through it would show no yaw damper at all);
* the Dutch roll from the simulated nonlinear response to a pedal doublet (log decrement of
  the yaw rate, full hydraulics with the overlap);
* a pedal kick: peak yaw rate and lateral acceleration;
* a sustained pedal input: the washout must let it through (yaw rate at the end, on vs off);
* a gain sweep of both channels: the Dutch-roll root locus of the linearized closed loop.

``sets`` (the command's ``--set``) apply on top of every scenario the study builds; the keys it
varies itself (``OWN_KEYS``) are refused. The aircraft-only pictures (``aircraft/``) use no
scenario.
"""
import json
import sys
from pathlib import Path

import numpy as np

from ..build import build
from ..config import load_scenario
from ..errors import InputError
from .dutch_roll import dutch_roll_of, log_decrement
from ..runtime import outputs
from ..simulate import make_simulator, run
from ..units import G0

CASES = ("cruise", "yaw_kick")
YD = {"off": "yaw_damper=!NoYawDamper {}", "on": "yaw_damper=!YawDamper {}"}
SMALL_SIGNAL = "actuator=!HydraulicPcu {hydraulics: {overlap_m: 0.0}}"
KICK = "pilot=!PedalForceProfile {times_s: [0.0, 0.1, 0.6, 0.7], forces_N: [0, 50, 50, 0]}"
OWN_KEYS = ("flight_case", "yaw_damper", "pilot", "simulation.duration_s")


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


def free_response_damping(t, r, skip_s: float = 4.0, floor: float = 0.05) -> dict:
    """Log decrement of the free yaw-rate oscillation after the doublet (feet off at 2.1 s).

    The first seconds carry the linkage's own transient, so they are skipped; extrema smaller
    than ``floor`` of the largest are ignored (turbulence-free, but friction leaves ripples).
    A response too damped to show 4 extrema is reported as such, not guessed."""
    keep = t >= skip_s
    t, r = t[keep], r[keep]
    big = np.abs(r) > floor * np.abs(r).max()
    if big.sum() < 10:
        return {"zeta": None, "wn_radps": None, "note": "no free oscillation left"}
    last = np.nonzero(big)[0][-1]
    try:
        z, w = log_decrement(t[:last + 1], r[:last + 1])
    except ValueError as e:
        return {"zeta": None, "wn_radps": None, "note": f"heavily damped: {e}"}
    return {"zeta": float(z), "wn_radps": float(w)}


def gain_sweep(case: str, factors=(0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0), sets=()):
    """Both channels' gain times each factor (of the designed YawDamperChannel gain)."""
    from ..systems.yaw_damper import YawDamperChannel
    gain = YawDamperChannel().gain_m_per_rad_s
    rows = []
    for f in factors:
        extra = [f"yaw_damper.channels=[{{gain_m_per_rad_s: {gain * f}}}, "
                 f"{{gain_m_per_rad_s: {gain * f}}}]", *sets]
        d = linearized_dutch_roll(case, "on", extra)
        rows.append({"gain_factor": f, **d})
    return rows


def run_study(out_dir: Path, progress=True, sets=()) -> dict:
    from ..plots import study as plots_study
    sets = check_sets(sets)
    out_dir = Path(out_dir)
    summary = {"cases": {}, "sets": sets}
    for case in CASES:
        entry = {}
        runs = {}
        for yd in ("off", "on"):
            if progress:
                print(f"  {case}, yaw damper {yd}", file=sys.stderr, flush=True)
            lin = linearized_dutch_roll(case, yd, sets)
            doublet = simulated(case, yd, "doublet", 20.0, sets)
            kick = simulated(case, yd, "kick", 10.0, sets)
            sustained = simulated(case, yd, "sustained", 30.0, sets)
            logdec = free_response_damping(doublet.t, doublet["yaw_rate_radps"])
            entry[yd] = {"linearized": lin, "log_decrement": logdec,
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
                               f"{case}: {maneuver}, yaw damper off vs on")
        plots_study.root_locus(entry["gain_sweep"], out_dir / f"{case}_root_locus.png", case)
    summary["aircraft_plots"] = [str(p) for p in aircraft_plots(out_dir / "aircraft")]
    outputs.write_text(out_dir, "summary.json", json.dumps(summary, indent=2))
    return summary


def aircraft_plots(out_dir) -> list:
    """The aircraft-side pictures (``plots.aircraft``): turbulence PSD, the yaw-damper root locus
    of the ideal-actuator loop (gain x 0..2), 0.5 deg rudder steps with the damper off and on."""
    from ..plots import aircraft as pa
    from ..systems.yaw_damper import YawDamper
    from .dutch_roll import gain_sweep, simulate_rudder_step
    out_dir = Path(out_dir)
    sweeps = {case: gain_sweep(case, YawDamper(), np.linspace(0, 2, 41)) for case in CASES}
    paths = [pa.plot_turbulence_psd(str(out_dir)), pa.plot_yaw_damper_locus(str(out_dir), sweeps)]
    step = np.radians(0.5)
    for case in CASES:
        t, y, _ = simulate_rudder_step(case, step, 30.0)
        on = simulate_rudder_step(case, step, 30.0, YawDamper())
        paths.append(pa.plot_rudder_step(str(out_dir), case, (t, y), on))
    return paths
