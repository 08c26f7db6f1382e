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

On the simplified plant (thesis App. E, ``plant: !TwoMassLinkage``) the same terms on its own
coordinates: the kinetic energy of M1, M2 and the lumped pistons + rudder (``front_mass``,
``aft_mass``, ``rudder``), the feel units on the masses they act on (primary on x1, secondary on
x2 referred to the pedal, as ``build_simplified`` applies them), the cable runs between the
quadrant angles its kinematics give (``plots.replay_bodies.with_linkage_joints``).
"""
import numpy as np

from ..model.build_simplified import lumped_rudder_inertia, two_mass_index
from ..model.linkage import BODIES, JOINTS
from ..model.linkage import joint_inertias as linkage_joint_inertias
from ..plots.replay_bodies import with_linkage_joints


def joint_inertias(scenario) -> dict:
    """Diagonal of the linkage mass matrix by joint (kg m^2; kg for the piston slide): the
    model's own ``linkage.joint_inertias`` (one parsed plant per process)."""
    return linkage_joint_inertias(scenario.linkage)


def _two_mass(res) -> bool:
    return "q:front_mass" in res.signals


def kinetic_energies(res, inertias=None) -> dict:
    """Kinetic energy (J) of each body against time: name ``kinetic:<body>``."""
    if _two_mass(res):
        p = res.scenario.plant
        masses = {"front_mass": p.front_mass_kg, "aft_mass": p.aft_mass_kg,
                  "rudder": lumped_rudder_inertia(res.scenario)}
        coord = {"front_mass": "front_mass", "aft_mass": "aft_mass", "rudder": "rudder_hinge"}
        return {f"kinetic:{b}": 0.5 * m * np.asarray(res[f"v:{coord[b]}"]) ** 2
                for b, m in masses.items()}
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
    out = {}
    for name, share, x in (("primary_feel", sc.feel.primary_share, _feel_travel(res, "primary")),
                           ("secondary_feel", 1.0 - sc.feel.primary_share,
                            _feel_travel(res, "secondary"))):
        out[f"potential:{name}"] = _integral_from_zero(lambda v: sc.feel.force(v, share), x)
    return out


def _feel_travel(res, unit: str):
    """The pedal-equivalent displacement (m) a feel unit sees: its joint's (forward quadrant,
    torque tube) on the full linkage, its mass's (x1; x2 referred to the pedal) on the
    simplified plant."""
    sc = res.scenario
    if _two_mass(res):
        if unit == "primary":
            return np.asarray(res["q:front_mass"])
        return np.asarray(res["q:aft_mass"]) / two_mass_index(sc).kin.aft_per_pedal
    joint = "forward_quadrant_pivot" if unit == "primary" else "torque_tube_pivot"
    return np.asarray(res[f"q:{joint}"]) / sc.linkage.gains_per_pedal_m()[joint]


def cable_energies(res) -> dict:
    """Potential energy (J) of the two cable runs' stretch, relative to the rigged rest."""
    if _two_mass(res):
        res = with_linkage_joints(res)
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
