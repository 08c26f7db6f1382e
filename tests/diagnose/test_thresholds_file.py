"""Whose thresholds a diagnosis uses: the packaged ones are read-only defaults; a calibration
goes to ``diagnosis-calibrate --out FILE`` (default: the user data directory), never into the
installed package, and a diagnosis uses it only when told (``diagnose --thresholds FILE``)."""
import json
import subprocess
import sys
from pathlib import Path

import platformdirs
import pytest

from yaw_drake.diagnose import calibrate as C, decide
from yaw_drake.diagnose.synth import synth
from yaw_drake.diagnose.workflow import Diagnosis, Options
from yaw_drake.errors import InputError
from yaw_drake.runtime import outputs


def cli(*args):
    p = subprocess.run([sys.executable, "-m", "yaw_drake", *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def test_the_packaged_thresholds_are_the_default():
    packaged = json.loads(decide.PACKAGED.read_text())
    assert decide.load_calibration() == packaged
    assert {"pedal_release", "static_sweep"} <= set(packaged["maneuvers"])


@pytest.mark.parametrize("text,needle", [(None, "not found"), ("{", "not a thresholds file"),
                                         ("{}", "'maneuvers'"), ("[1, 2]", "'maneuvers'")])
def test_a_named_thresholds_file_must_hold_a_calibration(tmp_path, text, needle):
    f = tmp_path / "thr.json"
    if text is not None:
        f.write_text(text)
    with pytest.raises(InputError, match=needle) as e:
        decide.load_calibration(f)
    assert e.value.where == str(f)


def test_a_calibration_goes_to_the_user_data_directory_by_default(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    out = C.thresholds_out(None)
    assert out == Path(platformdirs.user_data_dir("yaw-drake")) / "diagnosis_thresholds.json"
    assert out.is_relative_to(tmp_path)
    assert C.thresholds_out(tmp_path / "mine.json") == tmp_path / "mine.json"
    with pytest.raises(InputError, match="directory"):
        C.thresholds_out(tmp_path)


def test_calibrate_refuses_to_write_the_packaged_thresholds():
    before = decide.PACKAGED.read_bytes()
    with pytest.raises(InputError, match="read-only"):
        C.thresholds_out(decide.PACKAGED)
    rc, out, err = cli("diagnosis-calibrate", "--out", str(decide.PACKAGED), "--json")
    assert rc == 2 and "read-only" in json.loads(out)["error"], err
    assert "Traceback" not in err
    assert decide.PACKAGED.read_bytes() == before


def test_calibrate_refuses_a_file_it_did_not_write(tmp_path):
    """A user's file at --out (even one holding thresholds) is refused before any work."""
    f = tmp_path / "mine.json"
    f.write_bytes(decide.PACKAGED.read_bytes())
    rc, out, err = cli("diagnosis-calibrate", "--out", str(f), "--workers", "0", "--json")
    assert rc == 2 and str(f) in json.loads(out)["error"], err
    assert f.read_bytes() == decide.PACKAGED.read_bytes()


def test_diagnose_uses_the_thresholds_file_it_is_given(tmp_path):
    """The same record against the packaged thresholds and against a file whose pedal release
    threshold is 4x: the diagnosis' threshold follows the file, and says which it used."""
    path, _ = synth("pedal_release", tmp_path / "rec.csv", seed=2)
    mine = json.loads(decide.PACKAGED.read_text())
    mine["maneuvers"]["pedal_release"]["excess_threshold"] *= 4.0
    f = tmp_path / "mine.json"
    f.write_text(json.dumps(mine))
    packaged = Diagnosis([path], Options(workers=0, progress=False))
    given = Diagnosis([path], Options(workers=0, progress=False, thresholds=str(f)))
    assert packaged.calibration_file is None and given.calibration_file == str(f)
    assert given.tau[0] == pytest.approx(4.0 * packaged.tau[0], rel=1e-12)
    as_dict = Diagnosis([path], Options(workers=0, progress=False, thresholds=mine))
    assert as_dict.tau[0] == pytest.approx(given.tau[0], rel=1e-12)


@pytest.mark.slow
def test_calibrate_writes_its_out_file_and_resumes_from_it(tmp_path):
    """A thresholds file of a calibration whose pedal release entry lacks the decoys'
    visibility: calibrate --out that file measures only what is missing (in this process),
    writes it there and leaves the packaged file alone."""
    before = decide.PACKAGED.read_bytes()
    cal = json.loads(before)
    del cal["maneuvers"]["pedal_release"]["decoys"]
    f = outputs.write_json(tmp_path, "mine.json", cal)      # as a calibration writes it
    rc, out, err = cli("diagnosis-calibrate", "--maneuver", "pedal_release", "--workers", "0",
                       "--out", str(f), "--json")
    assert rc == 0, err
    res = json.loads(out)
    assert res["thresholds_file"] == str(f) and str(f) in res["use"]
    written = json.loads(f.read_text())
    decoys = written["maneuvers"]["pedal_release"]["decoys"]
    assert decoys and all("visible" in v for v in decoys.values())
    packaged = json.loads(before)["maneuvers"]["pedal_release"]
    assert {k: v["visible"] for k, v in decoys.items()} == \
        {k: v["visible"] for k, v in packaged["decoys"].items()}
    assert written["maneuvers"]["static_sweep"] == cal["maneuvers"]["static_sweep"]   # kept
    assert decide.PACKAGED.read_bytes() == before
