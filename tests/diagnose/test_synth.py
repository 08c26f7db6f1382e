"""synth: the truth with effects hidden, seeded nuisance and sensors; the file says only the
test conditions."""
import numpy as np
import pytest

from yaw_drake.model import measured
from yaw_drake.model.config import load_scenario
from yaw_drake.diagnose.synth import synth, truth_scenario
from yaw_drake.errors import InputError
from yaw_drake.model.simulate import run


def test_record_holds_test_conditions_only(tmp_path):
    path, truth = synth("pedal_release", tmp_path / "a.csv",
                        hides=["rod_end_backlash:clearance_m=4e-4,location=front"], seed=1)
    text = path.read_text()
    meta = [ln for ln in text.splitlines() if ln.startswith("#")]
    assert {ln.split(":")[0][2:] for ln in meta} <= set(measured.METADATA_KEYS)
    assert "backlash" not in text and "clearance" not in text and "synth" in text
    rec = measured.read(path)
    assert rec.metadata["maneuver"] == "pedal_release"
    assert set(rec.channels) == {"pedal_force_N", "pedal_pos_m", "rudder_deg", "pcu_xa_m"}
    assert truth.hidden[0].key == "rod_end_backlash@front"
    assert truth.sizes["rod_end_backlash@front"] == pytest.approx(4e-4)


def test_seeded_and_never_the_baseline(tmp_path):
    a, _ = synth("pedal_release", tmp_path / "a.csv", seed=3)
    b, _ = synth("pedal_release", tmp_path / "b.csv", seed=3)
    c, _ = synth("pedal_release", tmp_path / "c.csv", seed=4)
    assert a.read_text() == b.read_text() != c.read_text()
    _, truth = truth_scenario("pedal_release", perturb=0.02, seed=3)
    assert truth.perturbation and all(0.98 <= k <= 1.02 for k in truth.perturbation.values())
    assert any(abs(k - 1.0) > 1e-3 for k in truth.perturbation.values())


def test_noise_definition_fraction_of_span(tmp_path):
    clean, _ = synth("pedal_release", tmp_path / "c.csv", noise=0.0, perturb=0.0, bits=0)
    noisy, _ = synth("pedal_release", tmp_path / "n.csv", noise=0.01, perturb=0.0, bits=0, seed=2)
    c, n = measured.read(clean), measured.read(noisy)
    for ch in c.channels:
        sd = np.std(n[ch] - c[ch])
        assert sd == pytest.approx(0.01 * np.ptp(c[ch]), rel=0.15), ch
    # without noise or nuisance the record is the nominal model
    res = run(load_scenario("pedal_release_one_third"))
    np.testing.assert_allclose(c["rudder_deg"], np.interp(c.t, res.t, res["rudder_deg"]),
                               atol=1e-9)


def test_sensor_lag_channels_rate_and_scenario_sets(tmp_path):
    p, truth = synth("pedal_release", tmp_path / "l.csv", noise=0.0, perturb=0.0, bits=0,
                     rate_hz=100.0, channels=["pedal_pos_m", "rudder_deg"],
                     sets=["sensors.rudder_deg.lag_s=0.05", "feel.breakout_N=50"])
    rec = measured.read(p)
    assert set(rec.channels) == {"pedal_pos_m", "rudder_deg"}
    assert np.allclose(np.diff(rec.t), 0.01)
    assert truth.sensors["rudder_deg"].lag_s == 0.05
    assert "feel.breakout_N=50" in truth.overrides


@pytest.mark.parametrize("kw,needle", [
    ({"channels": ["rudder_deg"]}, "input channel"),
    ({"channels": ["yaw_rate_radps", "pedal_pos_m"]}, "not a channel of this maneuver"),
    ({"sets": ["sensors.rudder_deg.delay=1"]}, "unknown sensor field"),
    ({"sets": ["sensors.beta_rad.lag_s=1"]}, "no channel"),
    ({"noise": -1.0}, "--noise"),
    ({"hides": ["cable_stretch:stiffness_factor=0.5", "cable_stretch:stiffness_factor=0.6"]},
     "hidden twice"),
])
def test_bad_synth_input(tmp_path, kw, needle):
    with pytest.raises(InputError, match=needle):
        synth("pedal_release", tmp_path / "x.csv", **kw)
    assert not (tmp_path / "x.csv").exists()


def test_unknown_maneuver(tmp_path):
    with pytest.raises(InputError, match="unknown maneuver"):
        synth("barrel_roll", tmp_path / "x.csv")
