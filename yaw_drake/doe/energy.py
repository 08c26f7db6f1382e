"""Where the linkage's energy sits during a run (thesis Figs. 5.14-5.15): kinetic energy of
each body, potential energy of the primary and secondary feel units and of the two cable runs'
stretch, from a finished run's joint states and its scenario's parameters.

* Kinetic: each body turns (slides) on its own joint to the world, so the plant's mass matrix
  is diagonal and body j carries 0.5 M_jj v_j^2 (M from the MultibodyPlant, inertia overrides
  applied).
* Feel unit: the integral of its static centering force (``FeelParams.force`` with zero rate,
  at its share) over the pedal-equivalent displacement of its joint, from neutral.
* Cable run: the integral of the Fig. 4.14 tension over its elongation from the rigged rest
  (pretension), so a run at rest holds 0 and a slack one gives back what rigging stored.
"""
import numpy as np

from ..linkage import BODIES, JOINTS, JointIndex, apply_inertia_overrides, make_linkage_plant


def joint_inertias(scenario) -> dict:
    """Diagonal of the linkage mass matrix by joint (kg m^2; kg for the piston slide)."""
    plant = make_linkage_plant()
    ctx = plant.CreateDefaultContext()
    apply_inertia_overrides(plant, ctx, scenario.linkage)
    m = plant.CalcMassMatrix(ctx)
    ji = JointIndex(plant)
    return {j: float(m[ji.v[j], ji.v[j]]) for j in JOINTS}


def kinetic_energies(res, inertias=None) -> dict:
    """Kinetic energy (J) of each body against time: name ``kinetic:<body>``."""
    inertias = inertias or joint_inertias(res.scenario)
    return {f"kinetic:{b}": 0.5 * inertias[j] * np.asarray(res[f"v:{j}"]) ** 2
            for b, j in zip(BODIES, JOINTS)}


def _integral_from_zero(force, x, n=4001):
    """int_0^x force(s) ds for every entry of x (trapezoid on a grid spanning 0 and x)."""
    lo, hi = min(0.0, float(np.min(x))), max(0.0, float(np.max(x)))
    if hi - lo == 0.0:
        return np.zeros_like(x, dtype=float)
    s = np.linspace(lo, hi, n)
    f = np.array([float(force(v)) for v in s])
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(s))])
    return np.interp(x, s, cum) - np.interp(0.0, s, cum)


def feel_energies(res) -> dict:
    """Potential energy (J) in the primary (forward quadrant) and secondary (torque tube) feel
    units against time."""
    sc = res.scenario
    gains = sc.linkage.gains_per_pedal_m()
    out = {}
    for name, joint, share in (("primary_feel", "forward_quadrant_pivot", sc.feel.primary_share),
                               ("secondary_feel", "torque_tube_pivot", 1.0 - sc.feel.primary_share)):
        x = np.asarray(res[f"q:{joint}"]) / gains[joint]
        out[f"potential:{name}"] = _integral_from_zero(lambda v: sc.feel.force(v, share), x)
    return out


def cable_energies(res) -> dict:
    """Potential energy (J) of the two cable runs' stretch, relative to the rigged rest."""
    sc, g = res.scenario, res.scenario.linkage
    p = sc.cables
    c = p.stiffness_factor / p.installation_factor
    e0 = p.installed_strain

    def stored(eps):
        eps = np.maximum(eps, 0.0)
        return p.length_m * c * (p.e1 * eps ** 2 / 2 + p.e2 * eps ** 3 / 3)

    d = (g.forward_groove_radius_m * np.asarray(res["q:forward_quadrant_pivot"]) -
         g.aft_groove_radius_m * np.asarray(res["q:aft_quadrant_pivot"]))
    rest = stored(e0)
    return {"potential:cable_run_1": stored(d / p.length_m + e0) - rest,
            "potential:cable_run_2": stored(-d / p.length_m + e0) - rest}


def energy_breakdown(res) -> dict:
    """Every term above (J, arrays over ``res.t``) and their sum ``total``."""
    out = {**kinetic_energies(res), **feel_energies(res), **cable_energies(res)}
    out["total"] = np.sum([v for v in out.values()], axis=0)
    return out
