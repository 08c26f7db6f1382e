"""The walkthrough of docs/measured-data.md, end to end: the rig's file as its data system wrote
it (semicolons, decimal comma, BOM, CRLF, foreign names and units, the force's sign flipped,
time of day in ms, a 0.3 s rudder dropout, extra channels), read with its map and diagnosed on
the command line, against the native file it was made from (``scripts/make_das_example.py``:
a front rod-end clearance of 0.8 mm hidden)."""
import json
from pathlib import Path

import numpy as np
import pytest

from yaw_drake import cli
from yaw_drake.model import measured

DATA = Path(__file__).resolve().parents[1] / "data"
FOREIGN, MAP, NATIVE = (DATA / n for n in ("das_example.csv", "das_example_map.yaml",
                                           "das_example_native.csv"))
HIDDEN = ("rod_end_backlash@front", 8e-4)      # what make_das_example.py hid (m)
DROPOUT = (1.00, 1.30)                          # s, the rudder channel empty


def test_the_foreign_file_reads_as_the_native_one_with_the_dropout_masked():
    nat = measured.read(NATIVE, warn=False)
    rec = measured.read(FOREIGN, channel_map=MAP, warn=False)
    assert rec.time_origin_s == pytest.approx(37815.25)          # 10:30:15.250 of the day
    assert np.array_equal(rec.t, nat.t)
    assert sorted(rec.ignored) == ["MACH", "OAT", "WOW"]
    assert rec.metadata["maneuver"] == "pedal_release" and rec.metadata["flight_case"] == "ground"
    # written with 4-5 decimals in lbf, in, deg and mm: equal to the native within that
    tol = {"pedal_force_N": 1e-4 * 4.45, "pedal_pos_m": 1e-5 * 0.0254, "rudder_deg": 1e-5,
           "pcu_xa_m": 1e-7}
    drop = (rec.t >= DROPOUT[0]) & (rec.t < DROPOUT[1])
    for c, atol in tol.items():
        ok = rec.valid[c]
        assert np.all(np.abs(rec[c][ok] - nat[c][ok]) <= atol * 0.51 + 1e-15), c
        assert ok.all() or c == "rudder_deg"
    assert not rec.valid["rudder_deg"][drop].any() and rec.valid["rudder_deg"][~drop].all()
    assert np.corrcoef(rec["pedal_force_N"], nat["pedal_force_N"])[0, 1] > 0.999   # sign


def _diagnose(tmp_path, capsys, *args):
    out = tmp_path / Path(args[0]).stem
    rc = cli.main(["diagnose", *map(str, args), "--out", str(out), "--json", "--workers", "2"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    return json.loads(cap.out), cap.err


@pytest.mark.slow
def test_the_walkthrough_diagnoses_as_the_native_file(tmp_path, capsys):
    rep, err = _diagnose(tmp_path, capsys, FOREIGN, "--map", MAP)
    nat, _ = _diagnose(tmp_path, capsys, NATIVE)
    assert "columns outside the measured-data vocabulary ignored: MACH, OAT, WOW" in err
    assert "delimiter sniffed: semicolon, decimal comma" in err
    assert rep["verdict"] == nat["verdict"] == "named"
    (a,), (b,) = rep["missing_effects"], nat["missing_effects"]
    assert a["key"] == b["key"] == HIDDEN[0] and a["ambiguity_set"] == b["ambiguity_set"]
    assert a["size"] == pytest.approx(b["size"], rel=0.10)
    lo, hi = a["interval_95"]["size"]
    assert lo < HIDDEN[1] < hi and hi / lo < 3.0        # holds the truth, and says something
    gaps = rep["files"][0]["data_quality"]["gaps"]
    assert [(g["channel"], g["kind"], g["samples"]) for g in gaps] == [("rudder_deg", "nan", 60)]
    assert gaps[0]["t0_s"] == pytest.approx(DROPOUT[0], abs=0.006)
    assert gaps[0]["t1_s"] == pytest.approx(DROPOUT[1], abs=0.006)
    assert rep["files"][0]["data_quality"]["masked_share"]["rudder_deg"] == pytest.approx(
        60 / 601, rel=1e-6)
    assert rep["files"][0]["time_origin_s"] == pytest.approx(37815.25)


@pytest.mark.slow
def test_the_native_record_as_mdf4_on_two_time_bases_diagnoses_as_the_native(tmp_path, capsys):
    """The native record rewritten as MDF4 (scripts/rewrite_record.py: its own names and units,
    time of day as the master, the rudder on a second time base at half the rate): the mixed
    rates go through the diagnosis, each channel compared on its own samples."""
    import sys
    sys.path.insert(0, str(DATA.parents[1] / "scripts"))
    from rewrite_record import rewrite
    (mf4, mp), = rewrite(NATIVE, tmp_path / "mdf", ["mf4"]).values()
    rec = measured.read(mf4, channel_map=mp, warn=False)
    assert rec.data_quality["rates_hz"]["rudder_deg"] == pytest.approx(100.0)
    assert rec.data_quality["rates_hz"]["pedal_pos_m"] == pytest.approx(200.0)
    rep, _ = _diagnose(tmp_path, capsys, mf4, "--map", mp)
    nat, _ = _diagnose(tmp_path, capsys, NATIVE)
    (a,), (b,) = rep["missing_effects"], nat["missing_effects"]
    assert rep["verdict"] == nat["verdict"] == "named"
    assert a["key"] == b["key"] == HIDDEN[0] and a["ambiguity_set"] == b["ambiguity_set"]
    assert a["size"] == pytest.approx(b["size"], rel=0.10)
