"""The generic rigs' thresholds (diagnose.calibrate.SOURCES, decide.PROXY): ``ground`` and
``flight`` are calibrated on records of a named maneuver relabelled as the rig, so that their
baseline is driven by the measured input as a user's record's is; the named maneuvers'
thresholds (the proxy) are only the fallback of a calibration that lacks them."""
import json
from pathlib import Path

import pytest

from yaw_drake.diagnose import calibrate as C, decide, driving
from yaw_drake.diagnose.synth import synth
from yaw_drake.diagnose.workflow import diagnose, Options


def _packaged():
    return json.loads(decide.PACKAGED.read_text())


@pytest.mark.parametrize("rig,source", [("ground", "pedal_release"), ("flight", "kick_and_rest")])
def test_the_generic_rigs_use_their_own_calibrated_entry(rig, source):
    cal = _packaged()
    e = cal["maneuvers"][rig]
    assert e["maneuver"] == rig and e["records"] >= 20
    assert e["records_from"].startswith(f"synth {source}") and f"'# maneuver: {rig}'" in \
        e["records_from"]
    assert e["detection_thresholds"]
    th = decide.thresholds(rig, e["duration_s"], calibration=cal)
    if rig == "flight":      # the 10 s entry for a 10 s record, as the named maneuvers'
        assert "calibrated (flight@10s, 10 s)" in decide.thresholds(rig, 10.0).source
    assert th.excess == e["excess_threshold"] and th.records == e["records"]
    assert th.source.startswith(f"calibrated ({rig},") and "relabelled" in th.source
    assert "PROXY" not in th.source
    # a measured-input baseline leaves more than a commanded one: above the proxy's threshold
    assert th.excess > cal["maneuvers"][source]["excess_threshold"]
    assert decide.detection_sizes(rig, e["duration_s"], calibration=cal) == \
        decide.detectable_sizes(e["detection_thresholds"])


def test_a_calibration_without_the_rigs_falls_back_to_the_proxy():
    cal = _packaged()
    cal["maneuvers"] = {k: v for k, v in cal["maneuvers"].items()
                        if v["maneuver"] not in ("ground", "flight")}
    th = decide.thresholds("flight", 60.0, calibration=cal)
    assert th.excess == cal["maneuvers"]["kick_and_rest"]["excess_threshold"]
    assert "closest calibrated maneuver (decide.PROXY" in th.source
    assert "no flight entry" in th.source


def test_a_rig_record_is_its_source_relabelled_and_driven_by_its_measured_input(tmp_path):
    rec = C.record("ground", tmp_path, "g.csv", noise=0.002, perturb=0.02, seed=3)
    assert rec.metadata["maneuver"] == "ground" and rec.metadata["flight_case"] == "ground"
    d = driving.drive(rec)
    assert d.scenario_name == "ground" and d.mode == "measured"
    named = driving.drive(C.record("pedal_release", tmp_path, "p.csv", noise=0.002,
                                   perturb=0.02, seed=3))
    assert named.mode == "commanded"
    # the flight rig's records fly without turbulence, as the rig does
    assert C.SOURCES["flight"][0] == "kick_and_rest"
    assert any("NoTurbulence" in s for s in C.SOURCES["flight"][1])
    assert "turbulence=!NoTurbulence {}" in C.records_from("flight")


@pytest.mark.slow
def test_a_clean_relabelled_flight_record_is_diagnosed_none(tmp_path):
    """A clean kick_and_rest record (no turbulence) relabelled '# maneuver: flight', as a
    user's file would say: its measured-force baseline stays within the flight entry."""
    src, sets = C.SOURCES["flight"]
    path, _ = synth(src, tmp_path / "f.csv", seed=2, sets=list(sets))
    text = Path(path).read_text()
    Path(path).write_text(text.replace(f"# maneuver: {src}\n", "# maneuver: flight\n", 1))
    rep = diagnose([path], None, Options(workers=2, progress=False))
    f = rep["files"][0]
    assert f["input"]["mode"] == "measured" and "calibrated (flight," in \
        f["thresholds"]["source"]
    assert rep["verdict"] == "none", (f["excess_before"], f["excess_threshold"])
    assert f["excess_before"] < f["excess_threshold"]
