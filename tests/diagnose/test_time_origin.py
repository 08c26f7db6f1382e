"""Any time origin (a time of day) diagnoses as a record from 0 s does; what the workflow cannot
time is refused in one line, never an IndexError."""
from decimal import Decimal

import numpy as np
import pytest

from yaw_drake.model import measured
from yaw_drake.diagnose import driving
from yaw_drake.errors import InputError

ORIGIN = Decimal(36000)         # 10:00:00 as seconds of the day


def shift(path, out, origin=ORIGIN):
    """The CSV record ``path`` with ``origin`` added to its times (decimal digits) into ``out``."""
    lines = []
    for ln in path.read_text().splitlines():
        if ln and (ln[0].isdigit() or ln[0] == "-"):
            t, rest = ln.split(",", 1)
            ln = f"{Decimal(t) + origin},{rest}"
        lines.append(ln)
    out.write_text("\n".join(lines) + "\n")
    return out


def record(maneuver, t, channel):
    return measured.MeasuredData("rec.csv", {"maneuver": maneuver}, np.asarray(t, float),
                                 {channel: np.sin(t), "rudder_deg": np.cos(t),
                                  "pedal_force_N": np.cos(t)})


@pytest.mark.parametrize("maneuver,channel", [("pedal_release", "pedal_pos_m"),
                                              ("kick_and_rest", "pedal_force_N")])
def test_drive_refuses_a_record_whose_time_does_not_start_at_0(maneuver, channel):
    t = 36000.0 + np.arange(0.0, 4.0, 0.005)     # a record made in memory, not by read
    with pytest.raises(InputError) as e:
        driving.drive(record(maneuver, t, channel))
    assert str(e.value).startswith("rec.csv: column t_s") and "36000 s" in str(e.value)


def test_drive_refuses_a_release_record_without_samples_before_the_release():
    t = np.concatenate([[0.0], np.arange(1.6, 4.0, 0.005)])    # pedal_release lets go at 1.5 s
    with pytest.raises(InputError, match=r"rec.csv: column t_s.*fewer than 2 samples before"):
        driving.drive(record("pedal_release", t, "pedal_pos_m"))


@pytest.mark.slow
def test_a_record_at_a_time_of_day_gives_the_verdict_of_the_same_record_from_0(tmp_path):
    from yaw_drake.diagnose.synth import synth
    from yaw_drake.diagnose.workflow import Options, diagnose
    path, _ = synth("pedal_release", tmp_path / "rec.csv", seed=0)
    late = shift(path, tmp_path / "rec_at_10h.csv")
    reps = [diagnose([p], options=Options(workers=0, progress=False)) for p in (path, late)]
    a, b = reps
    assert b["files"][0]["time_origin_s"] == 36000.0 and a["files"][0]["time_origin_s"] == 0.0
    assert b["verdict"] == a["verdict"]
    assert b["gap_before"] == pytest.approx(a["gap_before"], rel=1e-9)
    assert b["gap_after"] == pytest.approx(a["gap_after"], rel=1e-9)
    assert [w["t0_s"] for w in b["windows"]] == pytest.approx([w["t0_s"] for w in a["windows"]])
    assert [m["key"] for m in b["missing_effects"]] == [m["key"] for m in a["missing_effects"]]
