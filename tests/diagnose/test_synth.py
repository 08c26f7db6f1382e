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


def test_scenario_file_maneuver_says_ground_with_its_conditions(tmp_path):
    """synth --maneuver FILE.yaml: the scenario of the file (base: allowed), effects hidden in
    it as in a named maneuver; the record says maneuver ground (it does not fly), its flight
    case and yaw damper / turbulence off, and holds the pilot input channels."""
    f = tmp_path / "rig.yaml"
    f.write_text("base: pedal_release_one_third\nsimulation: {duration_s: 2.0}\n")
    kw = dict(noise=0.0, perturb=0.0, bits=0)
    clean, _ = synth(str(f), tmp_path / "clean.csv", **kw)
    hid, truth = synth(str(f), tmp_path / "hid.csv",
                       hides=["rod_end_backlash:clearance_m=8e-4,location=front"], **kw)
    a, b = measured.read(clean), measured.read(hid)
    assert a.metadata == {"maneuver": "ground", "flight_case": "ground", "yaw_damper": "off",
                          "turbulence": "off", "source": "yaw-drake synth"}
    assert truth.maneuver == "ground" and truth.scenario == str(f)
    assert truth.hidden[0].key == "rod_end_backlash@front"
    assert {"pedal_force_N", "pedal_pos_m"} <= set(a.channels)
    assert a.t[-1] == pytest.approx(2.0)
    # the file's scenario is the named maneuver's here: the same record; the hidden effect shows
    named, _ = synth("pedal_release_one_third", tmp_path / "named.csv", duration_s=2.0, **kw)
    np.testing.assert_array_equal(measured.read(named)["rudder_deg"], a["rudder_deg"])
    assert np.max(np.abs(b["rudder_deg"] - a["rudder_deg"])) > 0.01


def test_named_scenario_of_a_file_flies_with_an_aileron_profile(tmp_path):
    """FILE.yaml:NAME of a file of named scenarios (a base in the file, then the package's):
    the record says maneuver flight, the flight case and the yaw damper on, and carries the
    aileron profile as aileron_deg next to the pilot input channels."""
    f = tmp_path / "mine.yaml"
    f.write_text("roll:\n  base: flight\n  simulation: {duration_s: 1.0}\n"
                 "  aileron: !AileronProfile {times_s: [0.0, 0.2, 0.4], "
                 "angles_rad: [0.0, 0.0, 0.03]}\n"
                 "other:\n  base: roll\n")
    path, truth = synth(f"{f}:roll", tmp_path / "roll.csv", noise=0.0, perturb=0.0, bits=0)
    rec = measured.read(path)
    assert rec.metadata["maneuver"] == "flight" and rec.metadata["flight_case"] == "yaw_kick"
    assert rec.metadata["yaw_damper"] == "on" and rec.metadata["turbulence"] == "off"
    assert {"pedal_force_N", "pedal_pos_m", "aileron_deg", "yaw_rate_radps"} <= set(rec.channels)
    want = np.interp(rec.t, [0.0, 0.2, 0.4], [0.0, 0.0, 0.03]) / np.deg2rad(1.0)
    # the run's steps interpolated at the samples: exact but next to a knot (0.3 % of the step)
    np.testing.assert_allclose(rec["aileron_deg"], want, atol=0.005)
    assert rec["aileron_deg"][-1] == pytest.approx(0.03 / np.deg2rad(1.0), rel=1e-9)
    assert truth.maneuver == "flight"


def test_ground_and_flight_rigs_write_the_pilot_input(tmp_path):
    """The generic rigs themselves are maneuvers: ground with a pilot of the user's (--set)
    writes its pedal channels, flight without any input writes them at rest."""
    g, _ = synth("ground", tmp_path / "g.csv", noise=0.0, perturb=0.0, bits=0, sets=[
        "pilot=!PedalPositionProfile {times_s: [0, 0.5], positions_m: [0, 0.02], "
        "release_time_s: 1.0}", "simulation.duration_s=2.0"])
    rec = measured.read(g)
    assert rec.metadata["maneuver"] == "ground"
    assert np.max(rec["pedal_pos_m"]) == pytest.approx(0.02, rel=0.05)
    assert np.max(np.abs(rec["pedal_force_N"])) > 10.0
    fl, _ = synth("flight", tmp_path / "f.csv", duration_s=0.5)
    rec = measured.read(fl)
    assert rec.metadata["maneuver"] == "flight"
    assert {"pedal_force_N", "pedal_pos_m", "yd_cmd_m"} <= set(rec.channels)
    assert "aileron_deg" not in rec.channels


def test_bad_scenario_file_maneuver(tmp_path):
    with pytest.raises(InputError, match=r"nothere\.yaml: scenario file not found"):
        synth(str(tmp_path / "nothere.yaml"), tmp_path / "x.csv")
    f = tmp_path / "two.yaml"
    f.write_text("a: {base: ground}\nb: {base: flight}\n")
    with pytest.raises(InputError, match=r"two\.yaml: holds 2 scenarios \(a, b\)"):
        synth(str(f), tmp_path / "x.csv")
    assert not (tmp_path / "x.csv").exists()
