"""The replay picture of docs/model.md: run a scenario, write its Meshcat replay, and take a
headless Chromium screenshot of the page at a given time of the recording.

    .venv/bin/python scripts/replay_screenshot.py [--scenario kick_and_rest] [--at 1.5]
        [--html out/kick_and_rest_replay.html] [--png diagrams/replay.png]

The default moment, 1.5 s, is the end of the pedal kick (rudder near its 1.4 deg peak).
"""
import argparse
import logging
from pathlib import Path

from yaw_drake.model.config import load_scenario
from yaw_drake.plots.replay import screenshot, write_replay
from yaw_drake.model.simulate import run


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="kick_and_rest")
    ap.add_argument("--at", type=float, default=1.5, help="time in the recording (s)")
    ap.add_argument("--html", default=None, help="default: out/<scenario>_replay.html")
    ap.add_argument("--png", default="diagrams/replay.png")
    ap.add_argument("--size", default="1280x720", help="window size WxH (px)")
    a = ap.parse_args()
    logging.basicConfig(format="%(message)s")           # the run's progress on stderr
    logging.getLogger("yaw_drake").setLevel(logging.INFO)
    html = Path(a.html or f"out/{a.scenario}_replay.html")
    res = run(load_scenario(a.scenario), progress=True)
    info = write_replay(res, html)
    w, h = (int(v) for v in a.size.split("x"))
    png = screenshot(html, a.png, size=(w, h), at_s=a.at)
    print(f"{info['path']} ({info['bytes'] / 1e6:.1f} MB, {info['frames']} frames) -> {png}")


if __name__ == "__main__":
    main()
