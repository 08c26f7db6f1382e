"""The command line: JSON on stdout, exit codes 0/1/2 (docs/interfaces.md)."""
import json
import subprocess
import sys

import pytest


def cli(*args):
    p = subprocess.run([sys.executable, "-m", "yaw_drake", *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def test_simulate_json_is_one_object():
    rc, out, err = cli("simulate", "default", "--json", "--set", "simulation.duration_s=0.2")
    assert rc == 0, err
    data = json.loads(out)
    assert data["steps"] > 0 and data["duration_s"] == pytest.approx(0.2)


@pytest.mark.parametrize("args,needle", [
    (("simulate", "default", "--set", "feel.breakout_n=3"), "feel.breakout_n"),
    (("simulate", "default", "--set", "cables.pretension_N=-5"), "cables.pretension_N"),
    (("simulate", "no_such"), "no scenario 'no_such'"),
    (("simulate", "default", "--set", "friction.pedal=!AdamsFriction {mu_static: 0.5}"),
     "below dynamic friction"),
    (("simulate", "default", "--set", "friction.summing=!AdamsFriction {transition_velocity: 0}"),
     "friction.summing.transition_velocity"),
    (("simulate", "default", "--set", "rods.input=!RodEndClearance {clearance_m: -1e-4}"),
     "rods.input.clearance_m"),
    (("simulate", "default", "--set", "actuator=!HydraulicPcu {hydraulics: {bulk_modulus_Pa: 0}}"),
     "bulk_modulus_Pa"),
    (("simulate", "default", "--set",
      "actuator=!HydraulicPcu {hydraulics: {return_pressure_Pa: 3.0e7}}"), "return_pressure_Pa"),
])
def test_bad_input_exit_2_one_line(args, needle):
    rc, out, err = cli(*args)
    assert rc == 2
    lines = [ln for ln in err.strip().splitlines() if ln]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in err


def test_missing_sdf_exit_2(tmp_path):
    import os
    env = dict(os.environ, YAW_DRAKE_SDF_DIR=str(tmp_path))
    p = subprocess.run([sys.executable, "-m", "yaw_drake", "simulate", "default"],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 2 and "package.xml" in p.stderr and "Traceback" not in p.stderr


def test_integrator_failure_exit_1_names_time_and_state():
    # a clearance stiffness of 1e30 makes the integrator give up
    rc, out, err = cli("simulate", "rate_sweep", "--json", "--set",
                       "rods.front=!RodEndClearance {stiffness_N_per_m: 1e30, clearance_m: 0}",
                       "--set", "simulation.integrator.max_step_size=0.01")
    assert rc == 1, err
    assert "t =" in err and "pedal_pivot=" in err
    assert json.loads(out)["exit_code"] == 1


def test_replay_html(tmp_path):
    html = tmp_path / "replay.html"
    rc, out, err = cli("simulate", "default", "--json", "--set", "simulation.duration_s=0.3",
                       "--replay", str(html))
    assert rc == 0, err
    text = html.read_text()
    assert len(text) > 100_000 and "<html" in text.lower()


def _subcommands():
    from yaw_drake.cli import parser
    import argparse
    (sub,) = [a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return sorted(sub.choices)


@pytest.mark.parametrize("command", [None] + _subcommands())
def test_help_says_what_it_does_inside_the_project(command):
    """--help exits 0, says something, and names no file outside the project."""
    import re
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    rc, out, err = cli(*([command] if command else []), "--help")
    assert rc == 0, err
    assert len(out.split()) > 30
    assert "../" not in out and "~/" not in out
    assert not re.search(r"(^|[\s(`'\"])/[A-Za-z]", out), "absolute path in the help"
    for token in re.findall(r"[\w./<>-]+\.(?:md|txt|pdf|yaml|yml|sdf|py|toml)\b", out):
        if "/" in token or token.endswith((".md", ".txt", ".pdf")):
            assert (root / token).exists(), f"help names {token}, which is not in the project"


def test_simulate_json_prints_the_kick_responses():
    """A scenario with the ch. 5 kick responses: the docs/interfaces.md keys, the thesis' beside."""
    rc, out, err = cli("simulate", "ch5_kick", "--json", "--set", "simulation.duration_s=2.5",
                       "--set", "kick.after_s=2.0")
    assert rc == 0, err
    data = json.loads(out)
    for key in ("kick_objective_deg", "kick_onset_s", "kick_rise_s", "steps", "derivative_evals"):
        assert key in data
    assert data["kick_objective_deg"] >= 0 and data["thesis"]["kick_objective_deg"] == 0.14
    assert data["kick_loop"] == "two_step" and data["runs"]["step1"]["steps"] > 0
