"""Replay bodies drawn from logged signals: the aircraft's pose from heading and bank, the
simplified plant posed on the linkage, and the aircraft's track in a flight replay."""
import base64
import re

import numpy as np

from yaw_drake.model.config import load_scenario
from yaw_drake.model.linkage import JOINTS
from yaw_drake.plots.replay import write_replay
from yaw_drake.plots.replay_bodies import aircraft_pose, angle_scale, with_linkage_joints
from yaw_drake.model.simulate import run


def test_top_view_turns_with_heading_and_front_view_with_bank():
    """The replay's camera looks along +y (screen right +x, up +z). Top view: nose up on the
    screen, turned right by a right heading; front view: the right wing on the screen's left,
    down for a right bank."""
    nose = aircraft_pose(np.radians(30), 0.3, "top_view").rotation().matrix() @ [1, 0, 0]
    np.testing.assert_allclose(nose, [0.5, 0.0, np.cos(np.radians(30))], atol=1e-12)
    wing = aircraft_pose(0.3, np.radians(20), "front_view").rotation().matrix() @ [0, 1, 0]
    np.testing.assert_allclose(wing, [-np.cos(np.radians(20)), 0, -np.sin(np.radians(20))],
                               atol=1e-12)
    level = aircraft_pose(0.0, 0.0, "front_view").rotation().matrix()
    np.testing.assert_allclose(level @ [1, 0, 0], [0, -1, 0], atol=1e-12)   # nose to camera
    assert angle_scale(np.radians(0.5)) == 10 and angle_scale(np.radians(40)) == 1


def _animated_paths(html):
    for chunk in re.findall(r"base64,([A-Za-z0-9+/=]+)", html.read_text()):
        data = base64.b64decode(chunk)
        if b"animation" in data:
            return data
    return b""


def test_simplified_flight_replay_shows_the_linkage_and_the_aircraft(tmp_path):
    """The simplified plant's run posed on the linkage (its joints from the two masses), the
    aircraft's pose recorded beside it."""
    sc = load_scenario("rudder_doublet", overrides=[
        "plant=!TwoMassLinkage {}", "simulation.duration_s=0.5"])
    res = run(sc)
    posed = with_linkage_joints(res)
    for j in JOINTS:
        assert f"q:{j}" in posed.signals
        assert f"q:{j}" not in res.signals or j == "rudder_hinge"   # the lumped body's angle
    k = res.scenario.linkage
    np.testing.assert_allclose(posed["q:pedal_pivot"] * k.pedal_arm_m, res["pedal_pos_m"])
    np.testing.assert_allclose(posed["q:pcu_piston_slide"], res["pcu_xa_m"])
    html = tmp_path / "replay.html"
    rep = write_replay(res, html)
    assert rep["frames"] >= 15
    anim = _animated_paths(html)
    assert b"/aircraft/top_view" in anim and b"/aircraft/front_view" in anim
    assert b"rudder_linkage" in anim and "heading x" in html.read_text()


def test_ground_run_has_no_aircraft(tmp_path):
    res = run(load_scenario("default", overrides=["simulation.duration_s=0.2"]))
    assert with_linkage_joints(res) is res
    write_replay(res, tmp_path / "r.html")
    assert b"/aircraft" not in _animated_paths(tmp_path / "r.html")
