"""What the Meshcat replay (``plots/replay.py``) draws beside the linkage from a run's logged
signals: the aircraft at its heading and bank (the thesis' App. E animation of the simplified
model did this), and, for the simplified plant (App. E, ``plant: !TwoMassLinkage``), the
linkage's joint positions from its two masses, so that it is shown on the same linkage.

The aircraft's heading ``psi_rad`` (nose right positive) turns a model seen from the top and
its bank ``phi_rad`` (right wing down positive) a model seen from the front, both about its
body axes (x forward, y right, z down); small angles are shown magnified (``angle_scale``,
written in the label).
"""
import dataclasses as dc

import numpy as np
from pydrake.geometry import Box, Rgba
from pydrake.math import RigidTransform, RotationMatrix

from ..model.build_simplified import two_mass_index
from ..systems.two_mass import FullLinkage

# The aircraft is drawn twice, as the thesis' App. E animation did (draw_aircraft_top,
# draw_aircraft_front): seen from the top, turned by the heading, and from the front, banked;
# both behind the linkage and above it in the replay's view (its camera looks along +y, screen
# right +x, up +z), as scale models.
AIRCRAFT_SCALE = 0.18                    # model size: the 20 m aircraft drawn 3.6 m long
VIEWS_M = {"top_view": (4.0, 10.0, 6.6), "front_view": (11.0, 10.0, 7.4)}   # centres (world)
# body-axes boxes (x fwd, y right, z down): name -> (size, centre), m; a ~20 m business jet
AIRCRAFT_PARTS = {"fuselage": ((20.0, 2.0, 2.0), (0.0, 0.0, 0.0)),
                  "wing": ((3.0, 19.0, 0.3), (0.5, 0.0, 0.6)),
                  "fin": ((3.0, 0.3, 4.0), (-8.5, 0.0, -3.0)),
                  "tailplane": ((2.0, 7.0, 0.25), (-9.2, 0.0, -4.9)),
                  "nose": ((1.0, 0.6, 0.6), (10.2, 0.0, -0.4))}
AIRCRAFT_RGBA = Rgba(0.45, 0.5, 0.62, 1.0)
NOSE_RGBA = Rgba(0.85, 0.2, 0.1, 1.0)
# body axes (x fwd, y right, z down) -> world, level: columns are the body axes in the world
VIEW_ROTATIONS = {
    "top_view": RotationMatrix(np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])),
    # nose up on the screen, right wing to the right, the top facing the camera
    "front_view": RotationMatrix(np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])),
    # nose toward the camera, right wing on the screen's left, fin up
}
MAX_SHOWN_DEG = 45.0                     # angle_scale: the largest of 10, 5, 2 within this


def angle_scale(max_angle_rad: float) -> float:
    """How many times the true angle the view turns: the largest of 10, 5, 2 (else 1) that
    keeps the run's largest heading or bank within ``MAX_SHOWN_DEG``."""
    for gain in (10.0, 5.0, 2.0):
        if gain * np.degrees(max_angle_rad) <= MAX_SHOWN_DEG:
            return gain
    return 1.0


def aircraft_pose(psi, phi, view="top_view", scale=1.0) -> RigidTransform:
    """The pose of one view's model at heading psi and bank phi (rad) times ``scale``; the top
    view turns by the heading only, the front view by the bank only."""
    turn = (RotationMatrix.MakeZRotation(scale * psi) if view == "top_view"
            else RotationMatrix.MakeXRotation(scale * phi))
    return RigidTransform(VIEW_ROTATIONS[view].multiply(turn), np.asarray(VIEWS_M[view], float))


def add_aircraft(meshcat, res, t_frames, path="/aircraft"):
    """Draw the two views of the aircraft and record their poses at ``t_frames`` (s; a Meshcat
    recording is on) from ``res``'s heading and bank. Returns the labels to write beside them
    ({key: (text, position)}), or {} (nothing drawn) for a run without the aircraft."""
    if "psi_rad" not in res.signals:
        return {}
    psi = np.interp(t_frames, res.t, res["psi_rad"])
    phi = np.interp(t_frames, res.t, res["phi_rad"])
    gains = {"top_view": angle_scale(np.abs(psi).max()),
             "front_view": angle_scale(np.abs(phi).max())}
    k = AIRCRAFT_SCALE
    for view in VIEWS_M:
        for name, (size, centre) in AIRCRAFT_PARTS.items():
            meshcat.SetObject(f"{path}/{view}/{name}", Box(*(k * np.asarray(size))),
                              NOSE_RGBA if name == "nose" else AIRCRAFT_RGBA)
            meshcat.SetTransform(f"{path}/{view}/{name}", RigidTransform(k * np.asarray(centre)))
        for t, a, b in zip(t_frames, psi, phi):
            meshcat.SetTransform(f"{path}/{view}",
                                 aircraft_pose(a, b, view, gains[view]), float(t))
    labels = {}
    for view, what in (("top_view", "heading"), ("front_view", "bank")):
        x, y, z = VIEWS_M[view]
        text = what + (f" x{gains[view]:g}" if gains[view] != 1 else "")
        labels[f"aircraft_{view}"] = (text, (x, y, z - 2.6 if view == "top_view" else z - 1.6))
    return labels


def _dead(x, width):
    half = 0.5 * width
    return np.maximum(x - half, 0.0) + np.minimum(x + half, 0.0)


def with_linkage_joints(res):
    """``res`` itself for the full linkage; for the simplified plant a copy with ``q:<joint>``
    of every linkage joint from its rigid kinematics and dead bands (``systems.two_mass``):
    pedal x1 / arm, forward quadrant ratio1 y1 (y1 through the front gap, relative to M2),
    aft quadrant x2 / R3, torque tube x_cmd(before the mixer) / ratio2, input link
    x_cmd / arm, piston r_h delta, rudder delta."""
    if isinstance(res.scenario.plant, FullLinkage):
        return res
    k, g = two_mass_index(res.scenario).kin, res.scenario.linkage
    x1, x2 = np.asarray(res["q:front_mass"]), np.asarray(res["q:aft_mass"])
    m2 = x2 / k.aft_per_pedal
    y1 = m2 + _dead(x1 - m2, k.front_play_m)
    q = {"pedal_pivot": x1 / k.pedal_arm_m, "forward_quadrant_pivot": k.ratio1_rad_per_m * y1,
         "aft_quadrant_pivot": x2 / k.aft_rod_radius_m,
         "torque_tube_pivot": k.command_per_aft_m * _dead(x2, k.aft_play_m) / g.ratio2_m_per_rad,
         "pcu_input_link_pivot": np.asarray(res["pcu_command_m"]) / g.input_link_arm_m,
         "pcu_piston_slide": np.asarray(res["pcu_xa_m"]),
         "rudder_hinge": np.asarray(res["q:rudder_hinge"])}
    signals = dict(res.signals, **{f"q:{j}": v for j, v in q.items()})
    return dc.replace(res, signals=signals)
