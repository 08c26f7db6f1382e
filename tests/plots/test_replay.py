"""The Meshcat replay: written from a finished run, framed and coloured, checked in a real
headless browser (Debian's chromium, installed by the Makefile's set-up)."""
import numpy as np
import pytest
from matplotlib.colors import rgb_to_hsv

from yaw_drake.model.config import load_scenario
from yaw_drake.plots import replay
from yaw_drake.model.simulate import run

# hue bands (0..1) of the SDF body colours as rendered (saturated, not dark)
HUES = {"pedal (blue)": (0.55, 0.70), "quadrants (orange)": (0.04, 0.11),
        "rudder (yellow)": (0.11, 0.18), "torque tube (green)": (0.25, 0.45)}


@pytest.fixture(scope="module")
def kick():
    """2 s of kick_and_rest: the pedal kick moves the rudder about 1.4 deg."""
    return run(load_scenario("kick_and_rest", overrides=["simulation.duration_s=2.0"]))


@pytest.fixture(scope="module")
def html(kick, tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "kick.html"
    info = replay.write_replay(kick, path)
    return path, info


def test_replay_is_the_run_and_carries_the_scene_settings(kick, html):
    path, info = html
    assert info["frames"] == int(round(2.0 * replay.FPS)) + 1
    assert info["bytes"] == path.stat().st_size > 100_000
    assert info["rudder_indicator_gain"] == 10.0          # 1.4 deg peak: x10 on the gauge
    text = path.read_text()
    assert "yaw_drake: body labels" in text and '"text": "rudder"' in text
    assert text.rstrip().endswith("</html>")


def test_indicator_gain_keeps_the_dial_readable():
    assert replay.indicator_gain(1.4) == 10.0
    assert replay.indicator_gain(10.0) == 5.0
    assert replay.indicator_gain(25.0) == 2.0
    assert replay.indicator_gain(80.0) == 1.0


def test_rods_join_their_bodies(kick):
    """Each rod's two ends are the attachment points; its pose puts the cylinder between them."""
    p, q = np.array([0.0, 0.0, 0.0]), np.array([1.0, 2.0, 2.0])
    X = replay._along(p, q)
    np.testing.assert_allclose(X.translation(), 0.5 * (p + q))
    np.testing.assert_allclose(X.rotation().matrix()[:, 2], (q - p) / 3.0, atol=1e-12)


@pytest.mark.skipif(not replay.browser(),
                    reason="chromium is not installed: the Makefile's set-up installs Debian's "
                           "chromium with apt; here apt could not (no network or no root)")
def test_browser_draws_the_linkage_framed_pedals_to_rudder(html, tmp_path):
    path, _ = html
    png = replay.screenshot(path, tmp_path / "replay.png", size=(800, 450), at_s=0.5)
    import matplotlib.pyplot as plt
    rgb = plt.imread(png)[..., :3]
    h, s, v = np.moveaxis(rgb_to_hsv(rgb), -1, 0)
    coloured = (s > 0.5) & (v > 0.3)
    counts, spans = {}, {}
    for name, (lo, hi) in HUES.items():
        m = coloured & (h >= lo) & (h < hi)
        counts[name] = int(m.sum())
        xs = np.nonzero(m)[1]
        spans[name] = (xs.min(), xs.max()) if len(xs) else None
    # every body colour is on the screen (a blank or grey scene has none)
    assert counts["rudder (yellow)"] > 1500, counts       # 800 x 450: about 3,300
    assert counts["quadrants (orange)"] > 60, counts      # about 200
    assert counts["pedal (blue)"] > 12, counts            # about 45
    assert counts["torque tube (green)"] > 4, counts      # about 20
    # framed on the whole linkage: pedal in the left quarter, rudder in the right quarter
    width = rgb.shape[1]
    assert spans["pedal (blue)"][0] < 0.25 * width, spans
    assert spans["rudder (yellow)"][1] > 0.75 * width, spans
    # the light background chosen for contrast (Meshcat's default is a mid grey)
    assert rgb[5, 5].mean() > 0.85 and rgb[-5, 5].mean() > 0.8
    # the deflection gauge's red needle is drawn
    red = coloured & ((h < 0.03) | (h > 0.95))
    assert red.sum() > 30                                 # about 130
