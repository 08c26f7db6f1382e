"""synth and diagnose on the command line: JSON, exit codes, bad input named by file, row and
column with nothing written under --out."""
import json
import subprocess
import sys

import pytest

GOOD_HEAD = "# maneuver: pedal_release\n# flight_case: ground\n"


def cli(*args):
    p = subprocess.run([sys.executable, "-m", "yaw_drake", *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


@pytest.mark.parametrize("text,needle", [
    (GOOD_HEAD + "t_s,pedal_pos_m,rudder_deg\n0,0,0\n0.01,nan,1\n",       # masked, and
     "pedal_pos_m (pedal_pos_m): fewer than 2 valid samples"),                   # then too few
    (GOOD_HEAD + "t_s,pedal_pos_m,rudder_deg\n0,0,0\n0.01,inf,1\n",       # masked, and
     "pedal_pos_m (pedal_pos_m): fewer than 2 valid samples"),                   # then too few
    (GOOD_HEAD + "t_s,pedal_pos_m,rudder_deg\n0,0,0\n0,1,1\n", "row 5, column t_s"),
    (GOOD_HEAD + "pedal_pos_m,rudder_deg\n0,0\n1,1\n", "column t_s"),
    (GOOD_HEAD + "t_s,pedal_pos_m,rudder_furlong\n0,0,0\n1,1,1\n", "column rudder_furlong"),
    ("", "empty file"),
    (GOOD_HEAD + "t_s,pedal_pos_m,rudder_deg\n0,0,0\n0.01,0.1\n", "row 5"),
    (GOOD_HEAD + "t_s,pedal_pos_m,rudder_deg\n0,0,0\n0.01,zero,1\n", "row 5, column pedal_pos_m"),
    (GOOD_HEAD + "t_s,rudder_deg,pcu_xa_m\n0,0,0\n0.01,1,1\n", "no input channel"),
    ("# maneuver: barrel_roll\nt_s,pedal_pos_m,rudder_deg\n0,0,0\n0.01,1,1\n",
     "row 1: unknown maneuver"),
])
def test_bad_record_exit_2_one_line_nothing_written(tmp_path, text, needle):
    bad = tmp_path / "bad.csv"
    bad.write_text(text)
    out = tmp_path / "out"
    rc, stdout, err = cli("diagnose", str(bad), "--out", str(out), "--json")
    lines = [ln for ln in err.strip().splitlines() if ln]
    assert rc == 2, err
    assert len(lines) == 1 and needle in lines[0] and str(bad) in lines[0], lines
    assert "Traceback" not in err and json.loads(stdout)["exit_code"] == 2
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]


def test_synth_json_and_bad_hide(tmp_path):
    rc, out, err = cli("synth", "--maneuver", "pedal_release", "--hide",
                       "joint_friction:static_N=9,location=pedal", "--seed", "2",
                       "-o", str(tmp_path / "r.csv"), "--json")
    assert rc == 0, err
    data = json.loads(out)
    assert data["csv"].endswith("r.csv") and data["hidden"][0]["name"] == "joint_friction"
    rc, out, err = cli("synth", "--maneuver", "pedal_release", "--hide", "warp_drive",
                       "-o", str(tmp_path / "s.csv"))
    assert rc == 2 and "unknown effect" in err and "Traceback" not in err
    assert not (tmp_path / "s.csv").exists()
