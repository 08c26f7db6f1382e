"""Output safety: how every command writes into a folder a user gave it (``--out DIR``,
``-o FILE``, ``make run``'s ``out/``) without harming what is there (docs/interfaces.md).

The rules
---------
* **Only what we make.** A command writes only the files it makes. Nothing here deletes a
  file, except our own temporaries and, when a command fails on bad input, the files of a
  folder that command created itself (below).
* **Ours or not: the manifest.** Each folder we write a file into holds
  ``.yaw-drake-manifest.json``, listing each file of that folder we wrote with its size and
  sha256. A file is *ours* when the manifest of its folder lists it with the size and sha256 it
  has now. Writing over a file that exists and is not ours (a user's file, or one of ours
  changed since) is refused: ``InputError`` naming the file (exit 2, one line), the file left
  as it was. A manifest lists only the files of its own folder (by name), so a folder moved or
  copied elsewhere still tells its files.
* **Atomic.** A file is written to a temporary beside it (``.yaw-drake-tmp-<pid>-...``), then
  ``os.replace``d over its name, so a reader or a killed writer never sees half a file. The
  manifest is updated the same way, under an exclusive ``flock`` of the folder (several
  processes, e.g. the Dask workers of ``diagnosis-suite`` writing their records, may write
  into one folder). ``clean_temps`` removes the temporaries of processes that are gone.
* **Nothing new left behind on exit 2.** Folders are made by the first write into them.
  Within a ``session()`` (the CLI runs every command in one) or an ``OutputDir``, the folders
  made are remembered; when an ``InputError`` ends it, each of them that holds only our files
  is removed again, deepest first. A folder that existed before keeps what it holds.
* **Stores written before manifests keep resuming (legacy).** A folder without a manifest
  is *ours from before* when it holds one of our marker files (``LEGACY_MARKERS``, each
  recognized by its name and its content: a DOE store's ``plan.json``; the ``summary.json`` of
  ``make run``, of a study, of a DOE report or of the diagnosis suite; ``validation.json``;
  diagnose's ``report.json``; ``compare.json``; ``bench_<case>.json``; the suite's
  ``results.jsonl``; a Graphviz ``.dot`` of ``diagram``; a CSV of ``simulate --out``, its header
  saying ``# source: yaw-drake simulate``), or when its parent folder is ours
  from before (``runs/`` of a DOE store, ``records/`` of a suite, ``aircraft/`` of the
  yaw-damper study). At the first write into such a folder, its present files of the kinds we
  write (``LEGACY_KINDS``; a CSV only where its header says ``# source: yaw-drake``) are
  adopted: listed in the new manifest with their present hashes, as ours. A file of another
  kind (``notes.txt``) is never adopted, and a folder without a marker adopts nothing.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import threading
import tempfile
from pathlib import Path

from ..errors import InputError

try:
    import fcntl
except ImportError:        # not POSIX: no folder lock (then one writing process per folder)
    fcntl = None

log = logging.getLogger(__name__)

MANIFEST = ".yaw-drake-manifest.json"
TEMP_PREFIX = ".yaw-drake-tmp-"
FORMAT = "yaw-drake output manifest"
VERSION = 1

# legacy markers: file name (a glob) -> the key sets its JSON object may carry (any one set
# whole; of results.jsonl, its first line), or the text it starts with (a CSV: a header line)
LEGACY_MARKERS = {
    "plan.json": [("study", "design", "runs")],
    "summary.json": [("stages", "files"), ("cases",), ("objective", "objective_unit"),
                     ("records_scored", "isolation_rate_type")],
    "validation.json": [("kinematic_gradient_deg_per_in",)],
    "report.json": [("verdict", "gap_before")],
    "compare.json": [("labels", "column")],
    "bench_*.json": [("case", "realtime_factor_closed_loop")],
    "results.jsonl": [("spec",)],
    "*.dot": "digraph",
    "*.csv": "# source: yaw-drake simulate",
}
LEGACY_KINDS = (".json", ".jsonl", ".md", ".png", ".svg", ".dot", ".html", ".parquet", ".npz",
                ".yaml")
_CSV_SOURCE = "# source: yaw-drake"
_REFUSAL = "not overwritten (move it away, or choose another output)"


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_MODE = 0o666 & ~_umask()      # what open() would give a new file (mkstemp gives 0o600)


class Refused(InputError):
    """A file in the way that is not ours (an ``InputError``: exit 2). Code that turns a
    failure into a result (a suite's failed record) lets this one through."""


# --- writing -------------------------------------------------------------------------------
def write_text(out_dir, relpath, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``out_dir/relpath``; returns the path."""
    return write_bytes(out_dir, relpath, text.encode("utf-8"))


def write_bytes(out_dir, relpath, data: bytes) -> Path:
    path = Path(out_dir) / relpath
    with target(path) as tmp:
        tmp.write_bytes(data)
    return path


def write_json(out_dir, relpath, obj, indent=1) -> Path:
    return write_text(out_dir, relpath, json.dumps(obj, indent=indent))


def append_text(out_dir, relpath, text: str) -> Path:
    """Append ``text`` to ``out_dir/relpath`` (made when absent), which must be ours: the file
    is written again whole (atomic), its old bytes first."""
    path = Path(out_dir) / relpath
    check(path)
    old = path.read_bytes() if path.is_file() else b""
    return write_bytes(path.parent, path.name, old + text.encode("utf-8"))


@contextlib.contextmanager
def target(path):
    """A temporary file beside ``path`` (same suffix) for writers that want a file name
    (matplotlib's ``savefig``, pyarrow, numpy, h5py, a subprocess): write it inside the
    ``with``; on leaving, it replaces ``path``, which must be absent or ours, and the
    manifest records it. On an exception it is removed and ``path`` is untouched. The
    ownership is checked before the work too, so a refusal costs nothing computed."""
    path = Path(path)
    check(path)
    makedirs(path.parent)
    fd, name = tempfile.mkstemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-{path.stem[:60]}-",
                                suffix=path.suffix, dir=path.parent)
    _chmod(fd)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        _commit(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def check(path) -> Path:
    """Raise ``InputError`` (one line naming ``path``) unless ``path`` is absent or ours: call
    it before a long computation whose result goes to ``path``."""
    path = Path(path)
    if os.path.lexists(path):
        _refuse_unless_ours(path, _manifest(path.parent))
    return path


def is_ours(path) -> bool:
    try:
        check(path)
    except InputError:
        return False
    return os.path.lexists(path)


def makedirs(folder) -> Path:
    """Make ``folder`` and its missing parents; every open session remembers those it made."""
    folder = Path(folder)
    missing = []
    p = folder
    while not p.exists():
        missing.append(p)
        if p.parent == p:
            break
        p = p.parent
    if os.path.lexists(folder) and not folder.is_dir():
        raise Refused(str(folder), "exists and is not a folder; choose another output")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise Refused(str(folder), "a part of this path is a file, not a folder") from None
    except OSError as e:
        raise Refused(str(folder), f"cannot make the folder: {e.strerror}") from None
    with _LOCK:
        for s in _SESSIONS:
            s.created.extend(p for p in missing if p not in s.created)
    return folder


def clean_temps(folder) -> int:
    """Remove our temporaries in ``folder`` whose writing process is gone; how many."""
    folder = Path(folder)
    n = 0
    if not folder.is_dir():
        return 0
    for p in folder.glob(f"{TEMP_PREFIX}*"):
        pid = p.name[len(TEMP_PREFIX):].split("-", 1)[0]
        if pid.isdigit() and not _alive(int(pid)):
            p.unlink(missing_ok=True)
            n += 1
    return n


# --- sessions: no new folder left behind on bad input --------------------------------------
_SESSIONS: list = []
_LOCK = threading.Lock()


class _Session:
    def __init__(self):
        self.created: list[Path] = []


@contextlib.contextmanager
def session():
    """Remember the folders made inside; on an ``InputError`` remove those that hold only
    our files (deepest first), then let the error go on."""
    s = _Session()
    with _LOCK:
        _SESSIONS.append(s)
    try:
        yield s
    except InputError:
        _remove_created(s.created)
        raise
    finally:
        with _LOCK:
            _SESSIONS.remove(s)


class OutputDir:
    """One output folder: ``with OutputDir(out) as od: od.write_text("report.json", text)``.
    Made lazily by its first write; on an ``InputError`` inside the ``with`` the folders made
    are removed again where they hold only our files."""

    def __init__(self, path):
        self.path = Path(path)
        self._session = None

    def __truediv__(self, relpath) -> Path:
        return self.path / relpath

    def __enter__(self):
        self._session = session()
        self._session.__enter__()
        return self

    def __exit__(self, *exc):
        s, self._session = self._session, None
        return s.__exit__(*exc)

    def check(self, relpath) -> Path:
        return check(self.path / relpath)

    def write_text(self, relpath, text: str) -> Path:
        return write_text(self.path, relpath, text)

    def write_bytes(self, relpath, data: bytes) -> Path:
        return write_bytes(self.path, relpath, data)

    def write_json(self, relpath, obj, indent=1) -> Path:
        return write_json(self.path, relpath, obj, indent)

    def append_text(self, relpath, text: str) -> Path:
        return append_text(self.path, relpath, text)

    def target(self, relpath):
        return target(self.path / relpath)


def _remove_created(created):
    for folder in sorted(set(created), key=lambda p: len(p.parts), reverse=True):
        if not folder.is_dir():
            continue
        try:
            entries = list(folder.iterdir())
            m = _read_manifest(folder) if (folder / MANIFEST).is_file() else {"files": {}}
            theirs = [p for p in entries if not _removable(p, m)]
        except (OSError, InputError):
            theirs = [folder]
        if theirs:
            log.warning("%s: left in place, it holds %s not written by yaw-drake",
                        folder, theirs[0].name)
            continue
        for p in entries:
            p.unlink()
        folder.rmdir()
        log.info("%s: removed (made by a command that then stopped on bad input)", folder)


def _removable(p: Path, m: dict) -> bool:
    if p.name == MANIFEST or (p.name.startswith(TEMP_PREFIX) and p.is_file()):
        return True
    e = m["files"].get(p.name)
    return (e is not None and p.is_file() and not p.is_symlink()
            and _digest(p) == (e.get("sha256"), e.get("size")))


# --- the manifest --------------------------------------------------------------------------
def _commit(tmp: Path, path: Path):
    digest, size = _digest(tmp)
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)                    # the bytes on disk before the name points at them
    finally:
        os.close(fd)
    with _locked(path.parent):
        m = _manifest(path.parent)
        _refuse_unless_ours(path, m)
        os.replace(tmp, path)
        m["files"][path.name] = {"sha256": digest, "size": size}
        _write_manifest(path.parent, m)


def _refuse_unless_ours(path: Path, m: dict):
    if not os.path.lexists(path):
        return
    if path.is_symlink() or not path.is_file():
        raise Refused(str(path), f"exists and is not a file yaw-drake wrote; {_REFUSAL}")
    e = m["files"].get(path.name)
    if e is None:
        raise Refused(str(path), f"exists and was not written by yaw-drake; {_REFUSAL}")
    if _digest(path) != (e.get("sha256"), e.get("size")):
        raise Refused(str(path), f"was changed since yaw-drake wrote it; {_REFUSAL}")


def _manifest(folder: Path) -> dict:
    """The manifest of ``folder``; a new one (legacy files adopted) where there is none."""
    if (folder / MANIFEST).is_file() or os.path.lexists(folder / MANIFEST):
        return _read_manifest(folder)
    m = {"format": FORMAT, "version": VERSION, "files": {}}
    if folder.is_dir() and _legacy(folder):
        m["legacy"] = True
        m["files"] = _adopt(folder)
    return m


def _read_manifest(folder: Path) -> dict:
    p = folder / MANIFEST
    try:
        m = json.loads(p.read_text())
    except (OSError, ValueError) as e:
        raise Refused(str(p), f"is not a yaw-drake manifest ({type(e).__name__}); move it "
                              f"away") from None
    if not isinstance(m, dict) or m.get("format") != FORMAT or not isinstance(m.get("files"),
                                                                              dict):
        raise Refused(str(p), "is not a yaw-drake manifest; move it away")
    return m


def _write_manifest(folder: Path, m: dict):
    fd, name = tempfile.mkstemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-manifest-", dir=folder)
    try:
        _chmod(fd)
        with os.fdopen(fd, "w") as fh:
            fh.write(_manifest_text(m))
        os.replace(name, folder / MANIFEST)
    finally:
        Path(name).unlink(missing_ok=True)


def _manifest_text(m: dict) -> str:
    """The manifest as one line of JSON (json's C encoder: a store of 1,000 runs rewrites it
    1,000 times)."""
    return json.dumps(m, sort_keys=True) + "\n"


@contextlib.contextmanager
def _locked(folder: Path):
    if fcntl is None:
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)          # releases the lock


def _digest(path: Path):
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
            size += len(block)
    return h.hexdigest(), size


def _chmod(fd):
    if hasattr(os, "fchmod"):
        os.fchmod(fd, _MODE)


def _alive(pid: int) -> bool:
    if os.name == "nt":             # os.kill would end the process there: keep its temporaries
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# --- legacy: folders written before manifests ----------------------------------------------
def _legacy(folder: Path) -> bool:
    if _has_marker(folder):
        return True
    parent = folder.parent
    if parent == folder:
        return False
    if (parent / MANIFEST).is_file():
        try:
            return bool(_read_manifest(parent).get("legacy"))
        except InputError:
            return False
    return _has_marker(parent)


def _has_marker(folder: Path) -> bool:
    for pattern, want in LEGACY_MARKERS.items():
        for p in folder.glob(pattern):
            if p.is_file() and _marks(p, want):
                return True
    return False


def _marks(p: Path, want) -> bool:
    if isinstance(want, str) and p.suffix == ".csv":
        return _csv_source(p, want)
    try:
        with open(p, encoding="utf-8", errors="replace") as fh:
            if isinstance(want, str):
                return fh.read(len(want) + 64).lstrip().startswith(want)
            text = fh.readline() if p.suffix == ".jsonl" else fh.read()
        obj = json.loads(text)
    except (OSError, ValueError):
        return False
    return isinstance(obj, dict) and any(all(k in obj for k in keys) for keys in want)


def _adopt(folder: Path) -> dict:
    files = {}
    for p in sorted(folder.iterdir()):
        if p.name == MANIFEST or p.name.startswith(TEMP_PREFIX):
            continue
        if not p.is_file() or p.is_symlink():
            continue
        if p.suffix in LEGACY_KINDS or (p.suffix == ".csv" and _csv_source(p, _CSV_SOURCE)):
            sha, size = _digest(p)
            files[p.name] = {"sha256": sha, "size": size, "adopted": True}
    if files:
        log.info("%s: written before manifests; %d files taken as ours", folder, len(files))
    return files


def _csv_source(p: Path, source: str) -> bool:
    """A CSV whose metadata lines (``# key: value``, before the header) include ``source``."""
    try:
        with open(p, encoding="utf-8", errors="replace") as fh:
            for _ in range(12):
                line = fh.readline()
                if not line.startswith("#"):
                    return False
                if line.startswith(source):
                    return True
    except OSError:
        return False
    return False
