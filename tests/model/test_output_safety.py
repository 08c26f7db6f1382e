"""Every command that writes keeps a user's folder intact (docs/interfaces.md, output safety).

One table, one row per command (``--out DIR``, ``-o FILE``, ``run``'s out/). Each row's output
goes to a folder that holds the user's record (``flight_042.csv``) and notes (``notes.txt``):
* the command succeeds and both are byte-identical afterwards;
* with a user's file named like one the command writes (``clash``) it exits 2, the last line
  on stderr names that file, and all three files are byte-identical;
* a bad input met after the command made its folder (injected at its ``fail_at``-th file
  there) exits 2 and leaves no new folder behind.
The commands run in-process (``cli.main``), at short durations where they take one.
"""
import hashlib
import json
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

from yaw_drake import cli
from yaw_drake.errors import InputError
from yaw_drake.runtime import outputs

RECORD = "flight_042.csv"
SHORT = ["--set", "simulation.duration_s=0.2"]


@dataclass
class Row:
    name: str
    argv: object                  # (out folder, record path) -> the command's arguments
    clash: str                    # a file the command writes (the first, where that is cheap)
    slow: tuple = ()              # which of "survive", "clash", "fail" are slow
    fail_at: int = 2              # the write (into its folder) at which bad input is injected
    kinds: tuple = ("survive", "clash", "fail")   # the checks run on this command


ROWS = [
    Row("synth", lambda d, rec: ["synth", "--maneuver", "pedal_release", "--duration", "1",
                                 "-o", str(d / "flight_043.csv")],
        clash="flight_043.csv", fail_at=1),
    Row("simulate", lambda d, rec: ["simulate", "pedal_release_one_third", *SHORT,
                                    "--out", str(d)], clash="pedal_release_one_third.png"),
    Row("diagram", lambda d, rec: ["diagram", "--out", str(d)], clash="linkage_readable.dot"),
    Row("diagnose", lambda d, rec: ["diagnose", str(rec), "--out", str(d), "--workers", "0"],
        clash="report.json", slow=("survive", "fail")),
    Row("doe", lambda d, rec: ["doe", "--study", "demo", "--out", str(d), "--workers", "1"],
        clash="plan.json", slow=("survive", "fail")),
    Row("diagnosis-suite", lambda d, rec: ["diagnosis-suite", "--records", "1", "--out", str(d),
                                           "--workers", "0", "--maneuver", "pedal_release"],
        clash="results.jsonl", slow=("survive", "fail")),
    Row("study ch5", lambda d, rec: ["study", "ch5", "--out", str(d), "--duration", "5"],
        clash="ch5_kick.json", slow=("survive", "fail")),
    Row("bench", lambda d, rec: ["bench", "--duration", "0.2", "--out", str(d)],
        clash="bench_kick_and_rest.json", slow=("survive", "clash", "fail")),
    Row("study yaw-damper", lambda d, rec: ["study", "yaw-damper", "--out", str(d)],
        clash="cruise_doublet.png", slow=("survive", "clash", "fail")),
    # make test keeps the survive check of every row, and the refusal and the failure where
    # they are quick: a slow command's refusal or failure takes the same session and writers
    # as the quick rows', at the cost of another full run each. validate and run (minutes
    # each, their stages rows of their own here) were checked by hand: docs/make-run.md

    Row("diagnosis-calibrate", lambda d, rec: [
        "diagnosis-calibrate", "--records", "2", "--maneuver", "pedal_release", "--workers",
        "0", "--out", str(d / "thresholds.json")],
        clash="thresholds.json", slow=("survive", "fail"), fail_at=1),
]


def cases(kind):
    return [pytest.param(r, id=r.name, marks=[pytest.mark.slow] if kind in r.slow else [])
            for r in ROWS if kind in r.kinds and (kind == "survive" or kind not in r.slow)]


def sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def record(tmp_path_factory) -> Path:
    """A pedal-release record, as a user would keep it (made once for the table)."""
    path = tmp_path_factory.mktemp("record") / RECORD
    assert cli.main(["synth", "--maneuver", "pedal_release", "-o", str(path), "--json"]) == 0
    return path


def user_folder(tmp_path, record, clash=None) -> dict:
    d = tmp_path / "WORK"
    d.mkdir()
    shutil.copyfile(record, d / RECORD)
    (d / "notes.txt").write_text("flight 42: rudder kicked at 10:04, see the record\n")
    if clash:
        (d / clash).parent.mkdir(parents=True, exist_ok=True)
        (d / clash).write_text("the user's own, not yaw-drake's\n")
    return {p: sha(p) for p in d.rglob("*") if p.is_file()}


@pytest.mark.parametrize("row", cases("survive"))
def test_the_users_folder_survives(row, record, tmp_path):
    before = user_folder(tmp_path, record)
    d = tmp_path / "WORK"
    assert cli.main(row.argv(d, d / RECORD) + ["--json"]) == 0
    assert {p: sha(p) for p in before} == before
    assert (d / outputs.MANIFEST).is_file()                    # it did write, beside them


@pytest.mark.parametrize("row", cases("clash"))
def test_a_users_file_named_like_an_output_is_refused(row, record, tmp_path, capsys):
    before = user_folder(tmp_path, record, clash=row.clash)
    d = tmp_path / "WORK"
    assert cli.main(row.argv(d, d / RECORD)) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert str(d / row.clash) in last and "not written by yaw-drake" in last, last
    assert {p: sha(p) for p in before} == before


@pytest.mark.parametrize("row", cases("fail"))
def test_bad_input_after_the_folder_was_made_leaves_no_new_folder(row, record, tmp_path,
                                                                   monkeypatch, capsys):
    commit, n = outputs._commit, []
    new = tmp_path / "new"

    def failing(tmp, path):
        if new in path.parents:                # the command's own folder (not a temporary one)
            n.append(path)
            if len(n) == row.fail_at:
                raise InputError(str(path), "bad input met after the folder was made (injected)")
        commit(tmp, path)

    monkeypatch.setattr(outputs, "_commit", failing)
    rec = tmp_path / RECORD
    shutil.copyfile(record, rec)
    assert cli.main(row.argv(new / "out", rec)) == 2
    assert "(injected)" in capsys.readouterr().err.strip().splitlines()[-1]
    assert len(n) == row.fail_at
    assert not new.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [RECORD]


# --- folders written before manifests keep working (runtime.outputs: legacy) ---------------
REPO = Path(__file__).resolve().parents[2]


def test_the_diagrams_folder_from_before_manifests_is_rendered_again(tmp_path):
    d = tmp_path / "diagrams"
    shutil.copytree(REPO / "diagrams", d)
    (d / "notes.txt").write_text("which diagram goes in the report\n")
    kept = {p: sha(p) for p in d.iterdir() if p.suffix not in (".dot", ".svg")
            and not p.name.startswith(("linkage_", "closed_loop_"))}
    assert cli.main(["diagram", "--out", str(d), "--json"]) == 0
    assert {p: sha(p) for p in kept} == kept and d / "notes.txt" in kept
    listed = json.loads((d / outputs.MANIFEST).read_text())["files"]
    assert listed["linkage_readable.dot"]["sha256"] == sha(d / "linkage_readable.dot")


@pytest.mark.slow
def test_a_doe_store_from_before_manifests_resumes(tmp_path, capsys):
    d = tmp_path / "store"
    argv = ["doe", "--study", "demo", "--out", str(d), "--workers", "1", "--json"]
    assert cli.main(argv) == 0
    capsys.readouterr()
    for m in d.rglob(outputs.MANIFEST):              # as a store written before manifests
        m.unlink()
    (d / "notes.txt").write_text("demo store, kept for the review\n")
    assert cli.main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["runs_computed_now"] == 0 and out["runs_done"] == out["runs_total"]
    assert (d / "notes.txt").read_text() == "demo store, kept for the review\n"
    assert "notes.txt" not in json.loads((d / outputs.MANIFEST).read_text())["files"]
