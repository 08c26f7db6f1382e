"""runtime.outputs: what a command may write, and what it must leave alone (the module's rules)."""
import hashlib
import json
import multiprocessing
import os

import pytest

from yaw_drake.errors import InputError
from yaw_drake.runtime import outputs
from yaw_drake.runtime.outputs import MANIFEST, TEMP_PREFIX, OutputDir


def sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


def manifest(d):
    return json.loads((d / MANIFEST).read_text())


def temps(d):
    return sorted(p.name for p in d.glob(f"{TEMP_PREFIX}*"))


def test_write_lists_the_file_with_its_hash_and_leaves_no_temporary(tmp_path):
    d = tmp_path / "new" / "deeper"
    p = outputs.write_text(d, "report.json", '{"a": 1}')
    assert p == d / "report.json" and p.read_text() == '{"a": 1}'
    entry = manifest(d)["files"]["report.json"]
    assert entry == {"sha256": sha(p), "size": p.stat().st_size}
    assert temps(d) == []
    outputs.write_text(d, "report.json", '{"a": 2}')          # ours: may be written again
    assert p.read_text() == '{"a": 2}'
    assert manifest(d)["files"]["report.json"]["sha256"] == sha(p)


def test_files_get_the_mode_open_would_give_them(tmp_path):
    mask = os.umask(0o022)
    os.umask(mask)
    p = outputs.write_text(tmp_path, "a.json", "{}")
    assert p.stat().st_mode & 0o777 == 0o666 & ~mask
    assert (tmp_path / MANIFEST).stat().st_mode & 0o777 == 0o666 & ~mask


def test_a_users_file_is_never_overwritten(tmp_path):
    user = tmp_path / "report.json"
    user.write_text("mine")
    before = sha(user)
    with pytest.raises(InputError, match="report.json.*not written by yaw-drake") as e:
        outputs.write_text(tmp_path, "report.json", "ours")
    assert "\n" not in str(e.value)
    assert sha(user) == before and temps(tmp_path) == []
    assert not (tmp_path / MANIFEST).exists()          # the check came before any write


def test_our_file_changed_by_the_user_is_refused(tmp_path):
    p = outputs.write_text(tmp_path, "summary.json", "{}")
    p.write_text('{"edited": true}')
    with pytest.raises(InputError, match="changed since"):
        outputs.write_text(tmp_path, "summary.json", "{}")
    assert p.read_text() == '{"edited": true}'


def test_a_symlink_or_folder_in_the_way_is_refused(tmp_path):
    (tmp_path / "real.txt").write_text("x")
    (tmp_path / "plot.png").symlink_to(tmp_path / "real.txt")
    (tmp_path / "sub.png").mkdir()
    for name in ("plot.png", "sub.png"):
        with pytest.raises(InputError, match="not a file yaw-drake wrote"):
            outputs.write_bytes(tmp_path, name, b"png")
    assert (tmp_path / "real.txt").read_text() == "x"


def test_target_keeps_the_suffix_and_a_failed_writer_leaves_nothing(tmp_path):
    with outputs.target(tmp_path / "table.parquet") as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".parquet"
        assert tmp.name.startswith(f"{TEMP_PREFIX}{os.getpid()}-")
        tmp.write_bytes(b"1")
    assert (tmp_path / "table.parquet").read_bytes() == b"1"
    with pytest.raises(RuntimeError):
        with outputs.target(tmp_path / "table.parquet") as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("writer died")
    assert (tmp_path / "table.parquet").read_bytes() == b"1" and temps(tmp_path) == []


def test_append_rewrites_our_file_whole(tmp_path):
    outputs.append_text(tmp_path, "results.jsonl", "a\n")
    outputs.append_text(tmp_path, "results.jsonl", "b\n")
    assert (tmp_path / "results.jsonl").read_text() == "a\nb\n"
    (tmp_path / "results.jsonl").write_text("a\nb\nuser\n")
    with pytest.raises(InputError, match="changed since"):
        outputs.append_text(tmp_path, "results.jsonl", "c\n")


def test_a_foreign_manifest_is_not_taken_for_ours(tmp_path):
    (tmp_path / MANIFEST).write_text('{"files": {"x.png": {}}}')
    (tmp_path / "x.png").write_text("user")
    with pytest.raises(InputError, match="not a yaw-drake manifest"):
        outputs.write_text(tmp_path, "x.png", "ours")
    assert (tmp_path / "x.png").read_text() == "user"


def test_makedirs_through_a_file_is_bad_input(tmp_path):
    (tmp_path / "out").write_text("a file")
    with pytest.raises(InputError, match="not a folder"):
        outputs.write_text(tmp_path / "out", "a.json", "{}")
    with pytest.raises(InputError, match="out"):
        outputs.write_text(tmp_path / "out" / "sub", "a.json", "{}")
    assert (tmp_path / "out").read_text() == "a file"


# --- sessions ------------------------------------------------------------------------------
def test_bad_input_removes_the_folders_the_session_made(tmp_path):
    old = tmp_path / "old"
    old.mkdir()
    (old / "notes.txt").write_text("keep")
    with pytest.raises(InputError):
        with outputs.session() as s:
            outputs.write_text(tmp_path / "new" / "a" / "b", "x.json", "{}")
            outputs.write_text(tmp_path / "new", "y.png", "png")
            outputs.write_text(old, "z.json", "{}")
            raise InputError("somewhere", "bad")
    assert not (tmp_path / "new").exists()
    assert set(s.created) == {tmp_path / "new", tmp_path / "new" / "a", tmp_path / "new/a/b"}
    assert (old / "notes.txt").read_text() == "keep"          # a folder from before stays
    assert (old / "z.json").exists()


def test_a_made_folder_with_a_users_file_in_it_stays(tmp_path):
    with pytest.raises(InputError):
        with OutputDir(tmp_path / "out") as od:
            od.write_text("report.json", "{}")
            (tmp_path / "out" / "notes.txt").write_text("the user's, meanwhile")
            raise InputError("x", "bad")
    assert (tmp_path / "out" / "notes.txt").read_text() == "the user's, meanwhile"
    assert (tmp_path / "out" / "report.json").exists()


def test_other_failures_keep_the_folder_for_a_resume(tmp_path):
    with pytest.raises(RuntimeError):
        with outputs.session():
            outputs.write_text(tmp_path / "out", "run_1.json", "{}")
            raise RuntimeError("integrator gave up")
    assert (tmp_path / "out" / "run_1.json").exists()


def test_output_dir_is_made_lazily(tmp_path):
    with OutputDir(tmp_path / "out") as od:
        assert not od.path.exists()
        od.check("report.json")
        assert not od.path.exists()
        od.write_json("report.json", {"a": 1})
    assert json.loads((tmp_path / "out" / "report.json").read_text()) == {"a": 1}


# --- stores written before manifests -------------------------------------------------------
PLAN = {"study": "demo", "design": {}, "runs": []}


def test_a_store_from_before_manifests_resumes(tmp_path):
    store = tmp_path / "store"
    (store / "runs").mkdir(parents=True)
    (store / "plan.json").write_text(json.dumps(PLAN))
    (store / "results.parquet").write_bytes(b"old table")
    (store / "runs" / "run_00000_abcdef012345.parquet").write_bytes(b"old run")
    (store / "notes.txt").write_text("user")
    outputs.write_bytes(store, "results.parquet", b"new table")
    outputs.write_bytes(store / "runs", "run_00000_abcdef012345.parquet", b"new run")
    m = manifest(store)
    assert m["legacy"] is True and set(m["files"]) == {"plan.json", "results.parquet"}
    assert "notes.txt" not in m["files"]
    with pytest.raises(InputError):                       # notes.txt is never adopted
        outputs.write_text(store, "notes.txt", "ours")
    assert (store / "notes.txt").read_text() == "user"
    assert (store / "runs" / "run_00000_abcdef012345.parquet").read_bytes() == b"new run"


def test_csv_adopted_only_with_our_source_line(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"stages": [], "files": {}}))
    (tmp_path / "demo.csv").write_text("# maneuver: ground\n# source: yaw-drake synth\nt_s\n0\n")
    (tmp_path / "flight.csv").write_text("# maneuver: ground\nt_s\n0\n")
    outputs.write_text(tmp_path, "summary.json", "{}")
    assert set(manifest(tmp_path)["files"]) == {"summary.json", "demo.csv"}


def test_a_simulate_folder_from_before_is_ours(tmp_path):
    (tmp_path / "kick.csv").write_text("# source: yaw-drake simulate\nt_s\n0\n")
    (tmp_path / "kick.png").write_bytes(b"old png")
    outputs.write_bytes(tmp_path, "kick.png", b"new png")
    assert set(manifest(tmp_path)["files"]) == {"kick.csv", "kick.png"}


@pytest.mark.parametrize("content", ['{"stages": 1}', '{"mine": true}', "not json"])
def test_a_folder_without_our_marker_adopts_nothing(tmp_path, content):
    (tmp_path / "summary.json").write_text(content)
    with pytest.raises(InputError, match="not written by yaw-drake"):
        outputs.write_text(tmp_path, "summary.json", "{}")
    assert (tmp_path / "summary.json").read_text() == content


def test_clean_temps_removes_only_ours_of_gone_processes(tmp_path):
    gone = multiprocessing.get_context("fork").Process(target=int)
    gone.start()
    gone.join()
    dead = tmp_path / f"{TEMP_PREFIX}{gone.pid}-run-x.parquet"
    live = tmp_path / f"{TEMP_PREFIX}{os.getpid()}-run-y.parquet"
    user = tmp_path / ".draft.tmp"
    for p in (dead, live, user):
        p.write_text("x")
    assert outputs.clean_temps(tmp_path) == 1
    assert not dead.exists() and live.exists() and user.exists()


def _write_many(args):
    d, k = args
    for i in range(8):
        outputs.write_text(d, f"rec_{k}_{i}.csv", f"{k},{i}\n")


def test_processes_writing_into_one_folder_keep_every_entry(tmp_path):
    with multiprocessing.get_context("fork").Pool(3) as pool:
        pool.map(_write_many, [(tmp_path, k) for k in range(3)])
    files = manifest(tmp_path)["files"]
    assert len(files) == 24
    assert all(files[p.name]["sha256"] == sha(p) for p in tmp_path.glob("rec_*.csv"))
