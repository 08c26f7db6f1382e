"""The results store of a study, a directory:

* ``runs/run_<id>_<hash>.parquet``: one file per finished run (one row: full configuration,
  factor values, responses, status, message), written atomically (temporary file, then
  ``os.replace``) by the driver as each run completes, so a killed driver loses at most the
  runs it had not yet written, and never leaves half a file;
* ``results.parquet``: the consolidated table of the current design's runs (rewritten from the
  run files at the end of every invocation);
* ``reference.npz`` + ``reference.json``: the shared reference twin's time history, keyed by
  its hash, so a resumed study does not compute it again;
* ``plan.json``: the design (type, alias structure, runs and their hashes) for the record.

A run is finished when a file with its id and hash exists and its status is ``done`` or
``failed`` (an integrator failure is a result); ``lost`` (its workers kept dying) is retried.

Every file goes through ``runtime.outputs``: a store shares its folder with a user's files
safely (never over a file it did not write), and a store written before manifests resumes
(its ``plan.json`` marks it ours).
"""
import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..jsonable import jsonable
from ..runtime import outputs

FINISHED = ("done", "failed")


def _savez(path, arrays):
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)


def _atomic(path: Path, write):
    with outputs.target(path) as tmp:
        write(tmp)
    return path


def _flatten(d: dict, prefix=""):
    """(arrays, values): every numpy array of a nested dict under its "a/b/c" key, the rest
    (strings, numbers, None) likewise as JSON-able values."""
    arrays, values = {}, {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            a, m = _flatten(v, key + "/")
            arrays.update(a)
            values.update(m)
            values.setdefault(key + "/", {})      # keeps empty dicts
        elif isinstance(v, np.ndarray):
            arrays[key] = v
        else:
            values[key] = v
    return arrays, values


def _unflatten(arrays: dict, values: dict) -> dict:
    out = {}
    for key, v in list(values.items()) + list(arrays.items()):
        parts = key.rstrip("/").split("/")
        node = out
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        if key.endswith("/"):
            node.setdefault(parts[-1], {})
        else:
            node[parts[-1]] = v
    return out


class Store:
    def __init__(self, out_dir):
        self.dir = Path(out_dir)
        self.runs_dir = self.dir / "runs"
        self.results_path = self.dir / "results.parquet"

    def clean_partial(self):
        """Remove the temporary files a killed driver left half written (ours only: never a
        finished run, nor any other file)."""
        for d in (self.dir, self.runs_dir):
            outputs.clean_temps(d)

    def run_path(self, run_id: int, h: str) -> Path:
        return self.runs_dir / f"run_{run_id:05d}_{h[:12]}.parquet"

    def write_run(self, row: dict) -> Path:
        table = pa.Table.from_pylist([row])
        return _atomic(self.run_path(row["run_id"], row["hash"]),
                       lambda p: pq.write_table(table, p))

    def finished(self, plan, retry_failed=False) -> dict:
        """run_id -> row of each of the plan's runs already in the store (same hash)."""
        out = {}
        ok = ("done",) if retry_failed else FINISHED
        for run in plan.runs:
            p = self.run_path(run.run_id, run.hash)
            if p.is_file():
                row = pq.read_table(p).to_pylist()[0]
                if row.get("hash") == run.hash and row.get("status") in ok:
                    out[run.run_id] = row
        return out

    def consolidate(self, plan) -> list:
        """Rewrite ``results.parquet`` from the run files of ``plan``; the rows, in run order."""
        rows = []
        for run in plan.runs:
            p = self.run_path(run.run_id, run.hash)
            if p.is_file():
                rows.append(pq.read_table(p).to_pylist()[0])
        if rows:
            table = pa.Table.from_pylist(rows)
            _atomic(self.results_path, lambda p: pq.write_table(table, p))
        return rows

    # --- the shared reference (doe.protocols: nested dicts of arrays and plain values) ------
    def save_reference(self, payload: dict):
        arrays, meta = _flatten(payload)
        _atomic(self.dir / "reference.npz", lambda p: _savez(p, arrays))
        _atomic(self.dir / "reference.json",
                lambda p: p.write_text(json.dumps(jsonable({"hash": payload.get("hash", ""),
                                                            "values": meta}), indent=1)))

    def load_reference(self, h: str):
        meta_p, data_p = self.dir / "reference.json", self.dir / "reference.npz"
        if not (meta_p.is_file() and data_p.is_file()):
            return None
        meta = json.loads(meta_p.read_text())
        if meta.get("hash") != h:
            return None
        with np.load(data_p) as z:
            arrays = {k: z[k] for k in z.files}
        return _unflatten(arrays, meta["values"])

    # --- cached histories (the worst run, for its plots) -----------------------------------
    def save_history(self, name: str, payload: dict):
        arrays = {"t": payload["t"]}
        arrays.update({f"signal:{k}": v for k, v in payload["signals"].items()})
        arrays.update({f"energy:{k}": v for k, v in payload.get("energy", {}).items()})
        if "reference_rudder_deg" in payload:
            arrays["reference_rudder_deg"] = payload["reference_rudder_deg"]
        arrays["hash"] = np.array(payload.get("hash", ""))
        _atomic(self.dir / f"{name}.npz", lambda p: _savez(p, arrays))

    def load_history(self, name: str, h: str):
        p = self.dir / f"{name}.npz"
        if not p.is_file():
            return None
        with np.load(p) as z:
            if str(z["hash"]) != h:
                return None
            out = {"t": z["t"], "hash": h,
                   "signals": {k[7:]: z[k] for k in z.files if k.startswith("signal:")},
                   "energy": {k[7:]: z[k] for k in z.files if k.startswith("energy:")}}
            if "reference_rudder_deg" in z.files:
                out["reference_rudder_deg"] = z["reference_rudder_deg"]
        return out

    def save_plan(self, plan):
        doc = {"study": plan.study.name, "scenario": plan.study.scenario,
               "set": plan.study.set, "command_line_set": plan.overrides,
               "design": plan.design.info,
               "reference": None if plan.reference is None else {
                   "set": plan.reference.set, "transform": plan.reference.transform,
                   "per_run": plan.reference.per_run, "hash": plan.reference.hash},
               "runs": [{"run_id": r.run_id, "hash": r.hash, "values": r.values}
                        for r in plan.runs]}
        _atomic(self.dir / "plan.json", lambda p: p.write_text(json.dumps(jsonable(doc), indent=1)))
