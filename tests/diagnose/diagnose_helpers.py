"""Helpers of the diagnosis tests: hide effects with synth (seeded) and diagnose the record;
the ``client`` fixture (one local Dask cluster per module that imports it: a helpers module,
not a conftest, so that only the modules that need a cluster start one)."""
import pytest

from yaw_drake.diagnose import decide, effects as E
from yaw_drake.diagnose.calibrate import entry_name


def threshold_size(maneuver, duration, key):
    """The calibrated detection threshold (size) of a candidate on a maneuver."""
    entry = decide.load_calibration()["maneuvers"][entry_name(maneuver, duration)]
    return entry["detection_thresholds"][key]["size"]


def hide_at(maneuver, key, multiple, duration=None):
    """``--hide`` text of candidate ``key`` at ``multiple`` x its detection threshold."""
    from yaw_drake.model import measured
    from yaw_drake.model.config import load_scenario
    eff, loc = E.split_key(key)
    base = load_scenario(measured.maneuver_scenario(maneuver))
    placed = E.at_size(base, eff, loc, multiple * threshold_size(maneuver, duration, key))
    return eff + ":" + ",".join(f"{k}={v}" for k, v in placed.parameters().items()), placed


def run_diagnosis(tmp_path, client, maneuver, hides=(), seed=0, duration=None, sets=(),
                  name="rec", out=None, **synth_kw):
    from yaw_drake.diagnose.synth import synth
    from yaw_drake.diagnose.workflow import Options, diagnose
    path, truth = synth(maneuver, tmp_path / f"{name}.csv", hides=list(hides), seed=seed,
                        duration_s=duration, sets=list(sets), **synth_kw)
    rep = diagnose([path], out=out, options=Options(client=client, progress=False))
    return rep, truth


def estimate_at(rep, key):
    """(named entry, estimate at ``key``: the named effect or its alternative there)."""
    eff, _ = E.split_key(key)
    for e in rep["missing_effects"]:
        if e["name"] != eff:
            continue
        if e["key"] == key:
            return e, e
        for a in e.get("alternatives", []):
            if a["key"] == key:
                return e, a
        return e, None
    return None, None


@pytest.fixture(scope="module")
def client():
    from yaw_drake.runtime.parallel import Runner
    r = Runner(workers=2, progress=False)
    yield r.client
    r.close()
