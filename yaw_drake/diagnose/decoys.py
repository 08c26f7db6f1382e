"""Out-of-library differences for the diagnosis suite (``suite``): a truth the library cannot
name, put in through ``--set``, which a diagnosis must report as ``unexplained``.

``DECOYS``: name -> (needs flight?, function(base scenario) -> --set strings).
``calibrate.decoy_visibility`` (a Dask task) measures, like an effect's detection threshold,
whether a maneuver can show a decoy at all: its noise-free excess over the nominal baseline against
the maneuver's threshold. The suite draws decoys only among the visible ones of the maneuver.
"""
from __future__ import annotations

from .nuisance import joint_inertias


def _inertia(body):
    return joint_inertias()[body]


# out-of-library differences: name -> (flight only?, function(base scenario) -> --set strings)
DECOYS = {
    "rudder_sensor_lag": (False, lambda sc: ["sensors.rudder_deg.lag_s=0.04"]),
    "feel_breakout_high": (False, lambda sc: [f"feel.breakout_N={sc.feel.breakout_N * 1.5!r}"]),
    "feel_damping_high": (False, lambda sc: [
        f"feel.damping_N_s_per_m={sc.feel.damping_N_s_per_m * 2.5!r}"]),
    "pedal_inertia_high": (False, lambda sc: [
        f"linkage.inertia_overrides_kg_m2.pedal={_inertia('pedal') * 1.8!r}"]),
    "yaw_stiffness_low": (True, lambda sc: ["aircraft_derivative_factors.C_n_beta=0.7"]),
    "rudder_power_low": (True, lambda sc: ["aircraft_derivative_factors.C_n_dr=0.75",
                                          "aircraft_derivative_factors.C_y_dr=0.75"]),
}


def applicable(base) -> list:
    """The decoys a maneuver's scenario can carry (the flight ones need an aircraft)."""
    return [k for k, (flight, _) in DECOYS.items() if not flight or base.flight_case != "ground"]


def visible_decoys(entry, base) -> list:
    """The decoys to draw on a maneuver: the applicable ones its calibration entry measured
    visible (all applicable ones when the entry has no such measurement)."""
    names = applicable(base)
    vis = (entry or {}).get("decoys")
    if vis:
        shown = [k for k in names if vis.get(k, {}).get("visible")]
        if shown:
            return shown
    return names

