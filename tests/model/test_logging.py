"""One way to speak: progress and status through ``logging`` on stderr, at INFO by default,
warnings only under ``--quiet``, DEBUG lines too under ``--verbose``; Dask's INFO lines only
under ``--verbose``. The command's product (the JSON on stdout) is the same at every level."""
import json
import logging
import os
import subprocess
import sys

import pytest

from yaw_drake import cli
from yaw_drake.model import measured

SHORT = ["simulate", "kick_and_rest", "--set", "simulation.duration_s=1"]


def simulate(flag, capsys):
    assert cli.main(SHORT + ([flag] if flag else [])) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["duration_s"] == pytest.approx(1.0)
    return cap.err.splitlines()


def test_default_shows_the_progress_and_no_debug(capsys, restore_logging):
    err = simulate(None, capsys)
    assert [ln.strip() for ln in err if "simulated" in ln] == ["simulated    0.5 / 1.0 s",
                                                               "simulated    1.0 / 1.0 s"]
    assert not [ln for ln in err if ln.startswith("DEBUG")]


def test_quiet_leaves_warnings_only(capsys, restore_logging):
    err = simulate("--quiet", capsys)
    assert all(ln.startswith(("WARNING", "ERROR")) for ln in err), err


def test_verbose_adds_the_debug_lines(capsys, restore_logging):
    err = simulate("--verbose", capsys)
    assert any("simulated" in ln for ln in err)
    assert any(ln.startswith("DEBUG yaw_drake.model.simulate: CVODE") and "steps" in ln
               for ln in err), err


def test_a_warning_says_its_level_and_logger(tmp_path, capsys, restore_logging):
    rec = tmp_path / "rec.csv"
    rec.write_text("t_s,pedal_pos_in,rudder_deg,cable_tension_1_lbf\n0,0,0,1\n0.01,0,0,1\n")
    cli._configure_logging(cli.parser().parse_args(["simulate", "x", "--quiet"]))
    measured.read(rec)
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("WARNING yaw_drake.model.measured: ")
    assert line.endswith("ignored: cable_tension_1_lbf")


def test_main_twice_leaves_one_handler(capsys, restore_logging):
    for _ in range(2):
        assert cli.main(["study", "no_such", "--out", "unused"]) == 2
    capsys.readouterr()
    assert sum(isinstance(h, cli._StderrHandler) for h in logging.getLogger().handlers) == 1


def dask_info_lines(stderr: str) -> list:
    """Dask's INFO lines, in its own format ("distributed.scheduler - INFO - ...") or ours."""
    return [ln for ln in stderr.splitlines() if "distributed" in ln and "INFO" in ln]


@pytest.mark.slow
def test_dask_info_lines_only_under_verbose(tmp_path):
    runs = {}
    for flag in ("", "--verbose"):
        argv = ["doe", "--study", "demo", "--out", str(tmp_path / (flag or "default"))]
        env = {k: v for k, v in os.environ.items() if k != "DASK_LOGGING__DISTRIBUTED"}
        p = subprocess.run([sys.executable, "-m", "yaw_drake", *argv] + ([flag] if flag else []),
                           capture_output=True, text=True, timeout=900, env=env)
        assert p.returncode == 0, p.stderr[-3000:]
        runs[flag] = p.stderr
    assert dask_info_lines(runs[""]) == [], runs[""]
    assert "doe demo: 4/4 runs" in runs[""]
    assert any("distributed.scheduler" in ln for ln in dask_info_lines(runs["--verbose"]))
