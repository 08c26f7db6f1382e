"""The package installs and runs without ``-e``: the wheel built from a clean copy of the tree
carries the code, the linkage model files (the top-level ``sdf/`` as ``yaw_drake.sdf``), the
scenarios, the studies and the packaged thresholds. Installed into a fresh venv that reuses this
environment's packages (nothing is downloaded), it simulates from another directory and serves
a separately started Dask scheduler and worker (not a LocalCluster) running a study."""
import fnmatch
import json
import os
import shutil
import socket
import subprocess
import sys
import sysconfig
import time
import tomllib
import types
import zipfile
from importlib import resources
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _source_files() -> list:
    """The tree's files as a clean checkout has them: tracked ones, plus new ones not ignored."""
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         cwd=ROOT, capture_output=True, check=True).stdout.decode()
    return sorted(f for f in out.split("\0") if f and (ROOT / f).is_file())


def test_every_data_file_is_package_data():
    """Each file of yaw_drake/ and sdf/ that is not code matches a package-data glob of its
    package (pyproject.toml), sdf/ being the package yaw_drake.sdf."""
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert cfg["package-dir"] == {"yaw_drake.sdf": "sdf"}
    assert (ROOT / "sdf" / "__init__.py").is_file()
    package_of = {d: pkg for pkg, d in cfg["package-dir"].items()}
    left_out = []
    for f in map(Path, _source_files()):
        if f.suffix == ".py" or f.parts[0] not in ("yaw_drake", "sdf"):
            continue
        pkg = package_of.get(str(f.parent), ".".join(f.parent.parts))
        if not any(fnmatch.fnmatch(f.name, g) for g in cfg["package-data"].get(pkg, [])):
            left_out.append(str(f))
    assert not left_out, f"not package data (add a glob to pyproject.toml): {left_out}"


def test_files_found_through_importlib_resources():
    """In this (editable) install, the model files, scenarios, studies and thresholds are the
    package's resources, and yaw_drake.sdf is the repository's top-level sdf/."""
    from yaw_drake.model import config, linkage
    from yaw_drake.diagnose import decide
    from yaw_drake.doe import study
    sdf = Path(resources.files("yaw_drake.sdf"))
    assert sdf.resolve() == (ROOT / "sdf").resolve()
    if "YAW_DRAKE_SDF_DIR" not in os.environ:
        assert linkage.SDF_DIR == sdf
    assert (sdf / "package.xml").is_file() and (sdf / "linkage.sdf").is_file()
    assert config.SCENARIOS_FILE.is_file() and decide.PACKAGED.is_file()
    assert "demo" in study.study_names()
    found = [f"{p.relative_to(ROOT)}:{i}" for p in sorted((ROOT / "yaw_drake").rglob("*.py"))
             for i, line in enumerate(p.read_text().splitlines(), 1) if "Path(__file__)" in line]
    assert not found, f"files located from __file__ instead of importlib.resources: {found}"


# ---------------------------------------------------------------------------
# the wheel, installed without -e into a fresh venv


def _env() -> dict:
    """The environment of the installed commands: nothing that points back into the tree."""
    drop = ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "YAW_DRAKE_SDF_DIR")
    return {k: v for k, v in os.environ.items() if k not in drop}


def _run(cmd, cwd, timeout=600) -> subprocess.CompletedProcess:
    p = subprocess.run([str(c) for c in cmd], cwd=cwd, env=_env(), capture_output=True,
                       text=True, timeout=timeout)
    assert p.returncode == 0, f"{' '.join(map(str, cmd))}: exit {p.returncode}\n{p.stderr[-3000:]}"
    return p


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """Build the wheel from a copy of the tree's files (no build isolation: nothing downloaded)
    and install it, without -e and without dependencies, into a venv made by this interpreter,
    whose site-packages holds this environment's as a plain path entry (its .pth files, such as
    the editable install's finder of yaw_drake, are not run there)."""
    base = tmp_path_factory.mktemp("packaging")
    src, dist, venv, elsewhere = (base / n for n in ("src", "dist", "venv", "elsewhere"))
    for f in _source_files():
        (src / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, src / f)
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index",
          "-q", "-w", dist, src], cwd=base)
    (wheel,) = dist.glob("yaw_drake-*.whl")
    _run([sys.executable, "-m", "venv", "--without-pip", venv], cwd=base)
    python = venv / "bin" / "python"
    purelib = _run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                   cwd=base).stdout.strip()
    Path(purelib, "test_environment.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index",
          "-q", wheel], cwd=base)
    elsewhere.mkdir()
    return types.SimpleNamespace(wheel=wheel, venv=venv, python=python, cwd=elsewhere,
                                 cli=venv / "bin" / "yaw-drake")


@pytest.mark.slow
def test_wheel_carries_the_package_and_its_data(installed):
    names = set(zipfile.ZipFile(installed.wheel).namelist())
    files = _source_files()
    want = {f for f in files if f.startswith("yaw_drake/")}
    want |= {f"yaw_drake/{f}" for f in files if f.startswith("sdf/")}
    assert want <= names, f"missing from the wheel: {sorted(want - names)}"
    assert {"yaw_drake/sdf/package.xml", "yaw_drake/data/studies/demo.yaml",
            "yaw_drake/data/diagnosis_thresholds.json"} <= names


@pytest.mark.slow
def test_plain_install_simulates_from_another_directory(installed):
    where = _run([installed.python, "-c", "import yaw_drake, yaw_drake.model.linkage as k; "
                  "print(yaw_drake.__file__); print(k.SDF_DIR)"], cwd=installed.cwd).stdout
    pkg, sdf = (Path(x) for x in where.split())
    assert pkg.is_relative_to(installed.venv) and sdf.is_relative_to(installed.venv), where
    p = _run([installed.cli, "simulate", "pedal_release_one_third",
              "--set", "simulation.duration_s=0.3", "--json"], cwd=installed.cwd)
    out = json.loads(p.stdout)
    assert out["scenario"] == "pedal_release_one_third"
    assert out["duration_s"] == pytest.approx(0.3, abs=1e-9)
    assert out["steps"] > 10 and out["derivative_evals"] >= out["steps"]
    assert 1.0 < out["rudder_deg_max"] < 30.0       # held at a third of full travel
    assert not any(installed.cwd.iterdir()), "simulate without --out wrote into the cwd"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(cmd, cwd, log: Path) -> subprocess.Popen:
    """A long-running process of its own session (stopped with its children in ``_stop``)."""
    f = open(log, "w")
    return subprocess.Popen([str(c) for c in cmd], cwd=cwd, env=_env(), stdout=f,
                            stderr=subprocess.STDOUT, start_new_session=True)


def _stop(proc: subprocess.Popen):
    """SIGTERM (Dask closes the worker and its nanny cleanly), then SIGKILL of its session."""
    if proc is None or proc.poll() is not None:
        return
    proc.terminate()
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, 9)
        proc.wait(timeout=30)


@pytest.mark.slow
def test_plain_install_serves_a_separate_dask_cluster(installed, tmp_path):
    """``dask scheduler`` and ``dask worker`` started apart, the worker from the installed venv
    (it imports the installed package); ``doe --study demo --scheduler`` runs every run there."""
    from dask.distributed import Client
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = worker = None
    logs = {"scheduler": tmp_path / "scheduler.log", "worker": tmp_path / "worker.log"}
    try:
        scheduler = _start([installed.python, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                            "--port", port, "--no-dashboard"], installed.cwd, logs["scheduler"])
        worker = _start([installed.python, "-m", "dask", "worker", address, "--nworkers", 1,
                         "--nthreads", 1, "--no-dashboard", "--name", "installed"],
                        installed.cwd, logs["worker"])
        deadline = time.monotonic() + 120
        while True:
            try:
                client = Client(address, timeout="5s")
                break
            except (OSError, TimeoutError):
                assert time.monotonic() < deadline and scheduler.poll() is None, \
                    logs["scheduler"].read_text()[-2000:]
        with client:
            client.wait_for_workers(1, timeout=120)
            files = client.run(eval, "__import__('yaw_drake').__file__")
        assert files and all(Path(f).is_relative_to(installed.venv) for f in files.values()), files
        out = tmp_path / "doe_demo"
        p = _run([installed.cli, "doe", "--study", "demo", "--scheduler", address,
                  "--out", out, "--json"], cwd=installed.cwd, timeout=1200)
        s = json.loads(p.stdout)
        assert s["study"] == "demo" and s["runs_total"] == 4
        assert s["runs_done"] == s["runs_succeeded"] == s["runs_computed_now"] == 4, s
        assert s["summary"]["kick_deg_max"] > s["summary"]["kick_deg_min"] >= 0.0
    finally:
        _stop(worker)
        _stop(scheduler)
    assert worker.returncode is not None and scheduler.returncode is not None
