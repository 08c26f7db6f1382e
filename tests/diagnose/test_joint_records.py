"""Several records of one unit diagnosed together (workflow): one effect set fitted on both,
no spurious second effect, the location the second record tells, at a nuisance level nobody
stated (3 %, diagnose assumes the calibration's 2 %) and 1 % sensor noise."""
import math

import pytest

from yaw_drake.diagnose.synth import synth
from yaw_drake.diagnose.workflow import Options, run_diagnosis

from .diagnose_helpers import client  # noqa: F401  (the module's Dask cluster)

TRUTH_N = 12.0           # N, static friction hidden at the summing lever (static_N)
LEVELS = {"noise": 0.01, "perturb": 0.03}


@pytest.fixture(scope="module")
def sweep_and_release(tmp_path_factory, client):  # noqa: F811
    """A static sweep (all five friction locations one ambiguity group) and a pedal release
    (which separates the pedal and forward cable from the summing lever's side)."""
    d = tmp_path_factory.mktemp("joint")
    hide = [f"joint_friction:static_N={TRUTH_N},location=summing"]
    recs = [synth(m, d / f"{m}.csv", hides=hide, seed=22, **LEVELS)[0]
            for m in ("static_sweep", "pedal_release")]
    return run_diagnosis(recs, options=Options(client=client, progress=False,
                                               next_test=False))


@pytest.mark.slow
def test_one_friction_named_at_the_summing_lever_side_and_nothing_spurious(sweep_and_release):
    """Before, the pair gave the pedal and a spurious cable stretch, verdict unexplained: the
    summing lever was never fitted (its group's representative, the input link, screened
    first), and the sweep's residual under an understated nuisance was called unexplained."""
    res = sweep_and_release
    rep = res.report
    assert res.verdict == "named"
    assert [e["name"] for e in rep["missing_effects"]] == ["joint_friction"]
    e = rep["missing_effects"][0]
    assert "joint_friction@summing" in e["location_set"]
    assert not {"joint_friction@pedal", "joint_friction@forward_cable"} & set(e["location_set"])
    if e["location_claimed"]:
        assert e["key"] == "joint_friction@summing"
    if e["key"] == "joint_friction@summing":
        lo, hi = e["interval_95"]["static_N"]
        assert lo <= TRUTH_N <= hi
    assert rep["gap_reduction"] >= 0.7
    assert e["probability"] >= 0.5
    # what the record says of the nuisance covers the level the records were drawn at
    lo, hi = rep["nuisance"]["interval_95"]
    assert lo <= LEVELS["perturb"] * 1.5 and hi >= LEVELS["perturb"] / 1.5
    assert math.isfinite(rep["posterior"]["p_unexplained"])
