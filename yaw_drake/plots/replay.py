"""The Meshcat replay of a finished run: one self-contained HTML file that opens offline.

The writer takes a ``Result`` (it never simulates): the linkage plant from ``sdf/linkage.sdf``
(coloured bodies, its own SceneGraph and ``MeshcatVisualizer``) is posed at the run's logged
joint positions, one frame every 1/``FPS`` s, into a Meshcat recording, the way Drake replays
a trajectory. So the replay shows exactly the run that ``simulate`` reports (same steps, same
evaluations), integrated on the scenario's backend (CVODE on the flattened closed loop by
default).

Drawn besides the bodies (all under ``/linkage_extras``, named in Meshcat's scene tree):

* the two cable runs between the quadrant grooves (straight: a cable translating along
  itself keeps its tangent lines), and the push-pull rods between their attachment points,
  posed every frame from the two bodies' poses (schematic attachment points, see ``RODS``);
* a rudder deflection indicator above the hinge: a pointer turned by ``gain`` times the rudder
  angle over a dial with a tick per degree of rudder, since 1-2 deg of a 0.9 m chord is a
  few pixels at the scale of the 15 m linkage;
* a label beside each body (three.js sprites with canvas text, added to the page's viewer),
  the camera framed on pedals to rudder, a light background and a faint grid under the floor.
"""
import json
import shutil
import subprocess
import tempfile
import uuid
from pathlib import Path

import numpy as np
from pydrake.geometry import (Box, Cylinder, Meshcat, MeshcatVisualizer, MeshcatVisualizerParams,
                              Rgba, Sphere)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import DiagramBuilder

from ..model.linkage import JOINTS, LinkageGeometry, add_linkage_plant
from ..runtime import outputs
from .replay_bodies import add_aircraft, with_linkage_joints

FPS = 30.0                             # frames per simulated second in the recording
CAMERA_M = (8.0, -15.5, 5.5)           # camera position (world, m): left of the linkage, above
TARGET_M = (8.0, 0.0, 2.0)             # the point it looks at: mid-way pedals to rudder
AMBIENT = 0.9                          # ambient light intensity (Meshcat's default 0.3)
FOV_DEG = 40.0                         # vertical field of view: long lens, little distortion
BACKGROUND = {"top_color": [1.0, 1.0, 1.0], "bottom_color": [0.82, 0.85, 0.9]}
GAUGE_M = (15.25, 0.0, 4.45)           # centre of the rudder deflection gauge, above the rudder
DIAL_R_M = 0.85                        # its radius
TICK_RGBA = Rgba(0.1, 0.1, 0.1, 1.0)
NEEDLE_RGBA = Rgba(0.85, 0.0, 0.0, 1.0)
ROD_RGBA = Rgba(0.25, 0.25, 0.25, 1.0)
CABLE_RGBA = Rgba(0.35, 0.35, 0.35, 1.0)
EXTRAS = "/linkage_extras"

# Labels: body -> (text, position in world, m). Beside each body at its rest pose.
LABELS = {
    "pedal": ("pedal", (0.0, 0.0, 0.45)),
    "forward_quadrant": ("fwd quadrant", (1.0, 0.0, -0.75)),
    "cables": ("cables", (6.6, 0.0, 0.3)),
    "aft_quadrant": ("aft quadrant", (12.0, 0.0, -0.75)),
    "torque_tube": ("torque tube", (12.6, 0.0, 0.75)),
    "pcu_input_link": ("input link", (13.3, 0.0, 2.8)),
    "pcu_piston": ("PCU piston", (13.4, 0.0, 1.9)),
    "rudder": ("rudder", (16.1, 0.0, 1.2)),
}


def rods(g: LinkageGeometry):
    """The push-pull rods drawn between two bodies: (name, body A, point in A, body B, point
    in B), points in the body frames (m). The lever arms are the model's (``LinkageGeometry``);
    their directions on the bodies are schematic (the force elements use only the arms)."""
    return (
        ("pedal_rod", "pedal", (0, 0, -g.pedal_rod_arm_m),
         "forward_quadrant", (0, 0, -g.forward_rod_radius_m)),
        ("aft_rod", "aft_quadrant", (0, 0, g.aft_rod_radius_m),
         "torque_tube", (0, 0, -g.summing_lever_m)),
        ("command_rod", "torque_tube", (0, 0, g.ratio2_m_per_rad),
         "pcu_input_link", (0, 0, -g.input_link_arm_m)),
        ("piston_to_horn", "pcu_piston", (0.15, 0, 0), "rudder", (0, -g.horn_radius_m, 0)),
    )


def cables(g: LinkageGeometry, plant, ctx):
    """The two cable runs as world segments between the quadrants' groove tangents (m)."""
    a = plant.GetBodyByName("forward_quadrant").EvalPoseInWorld(ctx).translation()
    b = plant.GetBodyByName("aft_quadrant").EvalPoseInWorld(ctx).translation()
    return {"cable_upper": (a + (0, 0, g.forward_groove_radius_m),
                            b + (0, 0, g.aft_groove_radius_m)),
            "cable_lower": (a - (0, 0, g.forward_groove_radius_m),
                            b - (0, 0, g.aft_groove_radius_m))}


def indicator_gain(rudder_deg_max: float) -> float:
    """How many times the rudder angle the pointer turns: the largest of 1, 2, 5, 10 that keeps
    the run's largest deflection within 60 deg on the dial."""
    for gain in (10.0, 5.0, 2.0):
        if gain * rudder_deg_max <= 60.0:
            return gain
    return 1.0


def tick_step_deg(gain: float) -> float:
    """Degrees of rudder between the gauge's ticks."""
    return 1.0 if gain >= 5 else 5.0


def write_replay(res, html_path, fps: float = FPS) -> dict:
    """Write the replay of ``res`` (a ``simulate.Result``) to ``html_path``; return what was
    written: path, bytes, frames, the indicator's gain. The simplified plant is shown on the
    linkage (``replay_bodies``); in flight the aircraft is drawn beside it."""
    res = with_linkage_joints(res)
    g = res.scenario.linkage
    meshcat = Meshcat()
    builder = DiagramBuilder()
    plant, scene_graph, _ = add_linkage_plant(builder, g)
    vis = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                         MeshcatVisualizerParams(publish_period=np.inf))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    plant_ctx = plant.GetMyMutableContextFromRoot(ctx)
    vis_ctx = vis.GetMyContextFromRoot(ctx)

    _scene(meshcat)
    for name, (p, q) in cables(g, plant, plant_ctx).items():
        _segment(meshcat, f"{EXTRAS}/{name}", p, q, 0.012, CABLE_RGBA)
    rudder_deg = np.asarray(res["rudder_deg"])
    gain = indicator_gain(float(np.max(np.abs(rudder_deg))))
    _dial(meshcat, gain)
    rod_list = rods(g)
    lengths = {}
    for name, a, pa, b, pb in rod_list:
        lengths[name] = np.linalg.norm(_point(plant, plant_ctx, b, pb) -
                                       _point(plant, plant_ctx, a, pa))
        meshcat.SetObject(f"{EXTRAS}/{name}/bar", Cylinder(0.012, lengths[name]), ROD_RGBA)

    t_frames = np.arange(res.t[0], res.t[-1] + 0.5 / fps, 1.0 / fps)
    q_frames = {j: np.interp(t_frames, res.t, res[f"q:{j}"]) for j in JOINTS}
    rudder_frames = np.interp(t_frames, res.t, rudder_deg)
    q_index = {j: plant.GetJointByName(j).position_start() for j in JOINTS}
    q = np.zeros(plant.num_positions())
    meshcat.StartRecording(frames_per_second=fps, set_visualizations_while_recording=False)
    for i, t in enumerate(t_frames):
        ctx.SetTime(float(t))
        for j in JOINTS:
            q[q_index[j]] = q_frames[j][i]
        plant.SetPositions(plant_ctx, q)
        vis.ForcedPublish(vis_ctx)
        for name, a, pa, b, pb in rod_list:
            meshcat.SetTransform(f"{EXTRAS}/{name}", _along(_point(plant, plant_ctx, a, pa),
                                                             _point(plant, plant_ctx, b, pb)),
                                 float(t))
        turn = RotationMatrix.MakeYRotation(np.radians(gain * rudder_frames[i]))
        meshcat.SetTransform(f"{EXTRAS}/rudder_indicator/needle",
                             RigidTransform(turn, GAUGE_M), float(t))
    aircraft_labels = add_aircraft(meshcat, res, t_frames)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    html = _with_labels(meshcat.StaticHtml(), gain, tick_step_deg(gain), aircraft_labels)
    html_path = outputs.write_text(Path(html_path).parent, Path(html_path).name, html)
    return {"path": str(html_path), "bytes": html_path.stat().st_size,
            "frames": int(len(t_frames)), "rudder_indicator_gain": gain}


def _scene(meshcat):
    for key, value in BACKGROUND.items():
        meshcat.SetProperty("/Background", key, value)
    meshcat.SetProperty("/Axes", "visible", False)
    meshcat.SetProperty("/Grid", "visible", False)
    # more ambient light: the faces turned to the camera keep their colours
    meshcat.SetProperty("/Lights/AmbientLight/<object>", "intensity", AMBIENT)
    meshcat.SetCamera(Meshcat.PerspectiveCamera(fov=FOV_DEG))
    meshcat.SetCameraPose(np.array(CAMERA_M), np.array(TARGET_M))


def _dial(meshcat, gain):
    """A gauge facing the camera above the rudder: ticks every degree of rudder (every
    ``gain`` degrees on the dial), a longer neutral tick at the top, and the needle (its pose
    is recorded per frame). The needle turns clockwise, seen from the left, for a positive
    rudder angle (trailing edge right)."""
    base = f"{EXTRAS}/rudder_indicator"
    step_deg = tick_step_deg(gain)
    n = int(60.0 // (gain * step_deg))
    for k in range(-n, n + 1):
        a = np.radians(gain * step_deg * k)
        length = 0.22 if k == 0 else (0.14 if k % 5 == 0 else 0.08)
        p = np.array(GAUGE_M) + (DIAL_R_M + length / 2) * np.array([np.sin(a), 0.0, np.cos(a)])
        meshcat.SetObject(f"{base}/tick_{k:+d}", Box(0.03, 0.03, length), TICK_RGBA)
        meshcat.SetTransform(f"{base}/tick_{k:+d}",
                             RigidTransform(RotationMatrix.MakeYRotation(a), p))
    meshcat.SetObject(f"{base}/hub", Sphere(0.06), TICK_RGBA)
    meshcat.SetTransform(f"{base}/hub", RigidTransform(GAUGE_M))
    meshcat.SetObject(f"{base}/needle/bar", Box(0.05, 0.05, DIAL_R_M), NEEDLE_RGBA)
    meshcat.SetTransform(f"{base}/needle/bar", RigidTransform([0.0, 0.0, DIAL_R_M / 2]))
    meshcat.SetTransform(f"{base}/needle", RigidTransform(GAUGE_M))


def _point(plant, ctx, body, p_B):
    return plant.GetBodyByName(body).EvalPoseInWorld(ctx) @ np.asarray(p_B, dtype=float)


def _along(p, q) -> RigidTransform:
    """The pose putting a z-axis cylinder centred between p and q, along p -> q."""
    d = np.asarray(q) - np.asarray(p)
    z = d / np.linalg.norm(d)
    x = np.cross([0.0, 1.0, 0.0], z)
    if np.linalg.norm(x) < 1e-9:
        x = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    R = RotationMatrix(np.column_stack([x, np.cross(z, x), z]))
    return RigidTransform(R, 0.5 * (np.asarray(p) + np.asarray(q)))


def _segment(meshcat, path, p, q, radius, rgba):
    meshcat.SetObject(f"{path}/bar", Cylinder(radius, float(np.linalg.norm(np.asarray(q) - p))),
                      rgba)
    meshcat.SetTransform(path, _along(p, q))


def _with_labels(html: str, gain: float, step: float, extra=None) -> str:
    """``html`` with a script that adds a text sprite per label to the page's Meshcat viewer
    (``viewer.handle_command``, the meshcat viewer's own command API; canvas-text textures are
    its ``_text`` type). Drake's Meshcat has no text call, hence the script."""
    labels = dict(LABELS, rudder_indicator=(f"rudder x{gain:g}, {step:g} deg/tick",
                                            (GAUGE_M[0], 0.0, GAUGE_M[2] + DIAL_R_M + 0.45)),
                  **(extra or {}))
    commands = [_label_command(f"/labels/{key}", text, pos) for key, (text, pos) in labels.items()]
    script = ("<script>\n  // yaw_drake: body labels (text sprites)\n"
              f"  for (const cmd of {json.dumps(commands)}) {{ viewer.handle_command(cmd); }}\n"
              "</script>\n")
    i = html.rfind("</body>")
    return html[:i] + script + html[i:]


def _label_command(path, text, pos, size_m=2.2):
    """A sprite ``size_m`` wide (the canvas text shrinks to fit its 256 px: longer texts get a
    wider sprite, so that every label has about the same letter size)."""
    tex, mat, obj = (str(uuid.uuid5(uuid.NAMESPACE_URL, path + k)) for k in ("t", "m", "o"))
    s = size_m * max(1.0, len(text) / 14.0)
    matrix = [s, 0, 0, 0, 0, s, 0, 0, 0, 0, s, 0, pos[0], pos[1], pos[2], 1]   # column-major
    return {"type": "set_object", "path": path, "object": {
        "metadata": {"version": 4.5, "type": "Object"},
        "geometries": [], "images": [],
        "textures": [{"uuid": tex, "type": "_text", "text": text, "font_size": 36,
                      "font_face": "sans-serif"}],
        "materials": [{"uuid": mat, "type": "SpriteMaterial", "map": tex, "transparent": True,
                       "depthTest": False, "depthWrite": False}],
        "object": {"uuid": obj, "type": "Sprite", "material": mat, "matrix": matrix}}}


CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                  "--disable-quic", "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync")


def browser() -> str:
    """The headless browser used to look at a replay (Debian's ``chromium``), or ``""``."""
    return shutil.which("chromium") or shutil.which("chromium-browser") or ""


def screenshot(html_path, png_path, size=(1280, 720), at_s: float = 1.5,
               timeout_s: float = 600.0) -> Path:
    """A PNG of the replay ``html_path`` as a browser shows it ``at_s`` seconds after opening
    (the page's virtual time: the recording plays from its start). Chromium runs headless with
    a fresh profile and without its background network services (which otherwise hang it
    where there is no network); WebGL is rendered in software (swiftshader: about 0.1-0.5 s per
    rendered frame on a busy 2-core machine, so keep ``size`` and ``at_s`` small in tests)."""
    exe = browser()
    if not exe:
        raise FileNotFoundError("chromium not found (Debian package 'chromium'; `make test` "
                                "and `make run` install it)")
    png_path = Path(png_path)
    with tempfile.TemporaryDirectory(prefix="yaw_drake_chromium_") as profile, \
            outputs.target(png_path) as tmp:
        tmp.unlink()                  # chromium's own file: its absence says it wrote none
        subprocess.run([exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                        f"--window-size={size[0]},{size[1]}",
                        f"--virtual-time-budget={int(at_s * 1000)}",
                        f"--screenshot={tmp.resolve()}",
                        Path(html_path).resolve().as_uri()],
                       capture_output=True, timeout=timeout_s, check=True)
        if not tmp.is_file():
            raise RuntimeError(f"chromium wrote no screenshot of {html_path}")
    return png_path
