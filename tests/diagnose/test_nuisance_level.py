"""A nuisance level nobody knows exactly (workflow, decide, posterior): records at 3 %
nuisance and 1 % noise, diagnosed with the level stated 1.5x too low or too high."""
import pytest

from yaw_drake.diagnose.synth import synth
from yaw_drake.diagnose.workflow import Options, run_diagnosis

from .diagnose_helpers import client  # noqa: F401  (the module's Dask cluster)

LEVELS = {"noise": 0.01, "perturb": 0.03}


def diagnose(path, client, nuisance):  # noqa: F811
    return run_diagnosis([path], options=Options(client=client, progress=False,
                                                 nuisance=nuisance, next_test=False))


@pytest.mark.slow
@pytest.mark.parametrize("stated", [0.02, 0.045])
def test_a_clean_doublet_names_nothing_whatever_level_is_stated(tmp_path, client,  # noqa: F811
                                                                stated):
    """The issue's clean rudder doublet was named joint_friction 2.8 N with 'confidence 1.00'
    at the default level: its gap lay below the noise floor."""
    path, _ = synth("rudder_doublet", tmp_path / "clean.csv", seed=4, duration_s=8.0, **LEVELS)
    res = diagnose(path, client, stated)
    rep = res.report
    assert res.verdict != "named"
    if rep["gap_before"] <= rep["noise_floor"]:
        assert res.verdict == "none"
    assert rep["nuisance"]["source"] == "stated" and rep["nuisance"]["assumed"] == stated


@pytest.mark.slow
@pytest.mark.parametrize("stated", [0.02, 0.045])
def test_a_pedal_friction_is_named_whatever_level_is_stated(tmp_path, client,  # noqa: F811
                                                            stated):
    path, _ = synth("pedal_release", tmp_path / "f.csv", seed=5,
                    hides=["joint_friction:static_N=12,location=pedal"], **LEVELS)
    rep = diagnose(path, client, stated).report
    assert rep["verdict"] == "named"
    (e,) = rep["missing_effects"]
    assert e["name"] == "joint_friction" and "joint_friction@pedal" in e["location_set"]
    assert e["probability"] >= 0.5
    assert rep["gap_reduction"] >= 0.7
