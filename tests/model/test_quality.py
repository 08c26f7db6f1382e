"""Data quality (model/quality.py): dropouts, NaN runs, single-sample spikes and mixed rates
masked (never bridged, nothing invented), reported as data_quality; the spike test silent on
clean synth records and catching a sample read as 0, 1e-320 or +-1e308."""
import numpy as np
import pytest

from yaw_drake.diagnose.synth import synth
from yaw_drake.model import measured, quality

RECORDS = {"pedal_release": {}, "pedal_release_noise0": {"noise": 0.0, "bits": 0},
           "static_sweep": {"duration_s": 20.0}, "kick_and_rest": {"duration_s": 20.0}}


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    d = tmp_path_factory.mktemp("synth")
    out = {}
    for i, (name, kw) in enumerate(RECORDS.items()):
        man = name.replace("_noise0", "")
        out[name], _ = synth(man, d / f"{name}.csv", seed=40 + i, **kw)
    out["pedal_release_backlash"], _ = synth(
        "pedal_release", d / "backlash.csv", seed=7,
        hides=["rod_end_backlash:clearance_m=1.5e-3,location=front"])
    return out


def rows(path):
    """(header and metadata lines, data lines as lists of fields) of a native record."""
    lines = path.read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
    return lines[:k + 1], [ln.split(",") for ln in lines[k + 1:]]


def rewrite(path, head, data, name):
    p = path.with_name(name)
    p.write_text("\n".join(head + [",".join(f) for f in data]) + "\n")
    return p


@pytest.mark.parametrize("name", list(RECORDS) + ["pedal_release_backlash"])
def test_no_spike_in_clean_synth_records(records, name):
    rec = measured.read(records[name], warn=False)
    assert rec.data_quality["gaps"] == []
    assert all(v.all() for v in rec.valid.values())
    for c, x in rec.channels.items():
        assert len(quality.spikes(x)) == 0, c


@pytest.mark.parametrize("name", ["pedal_release", "pedal_release_noise0", "static_sweep",
                                  "kick_and_rest"])
@pytest.mark.parametrize("value", ["1e-320", "0", "1e308", "-1e308"])
def test_a_single_bad_sample_is_masked_as_a_spike(records, tmp_path, name, value):
    path = records[name]
    rec = measured.read(path, warn=False)
    head, data = rows(path)
    header = head[-1].split(",")
    for c in ("rudder_deg", "pedal_pos_m", "pcu_xa_m"):
        x = rec[c]
        j = header.index(c)
        # a held or slow part where the signal is far from 0: a 0 there is a wrong sample
        far = np.nonzero(np.abs(x) > 0.4 * np.ptp(x))[0]
        far = far[(far > 10) & (far < len(x) - 10)]
        i = int(far[len(far) // 2])
        bad = [list(f) for f in data]
        bad[i][j] = value
        r = measured.read(rewrite(path, head, bad, f"bad_{c}.csv"), warn=False)
        assert not r.valid[c][i] and np.isnan(r[c][i])
        assert r.valid[c].sum() == len(r.t) - 1, c         # that sample only
        (g,) = r.data_quality["gaps"]
        assert (g["channel"], g["kind"], g["samples"]) == (c, "spike", 1)
        assert g["t0_s"] == r.t[i - 1] and g["t1_s"] == r.t[i + 1]
        for other in r.channels:
            if other != c:
                np.testing.assert_array_equal(r[other], rec[other])


def test_spikes_rule_on_steps_ramps_and_outliers():
    rng = np.random.default_rng(1)
    step = np.r_[np.zeros(50), np.ones(50)] + 1e-3 * rng.standard_normal(100)
    assert len(quality.spikes(step)) == 0                       # a step is not a spike
    ramp = np.linspace(0, 1, 100)
    assert len(quality.spikes(ramp)) == 0
    x = step.copy()
    x[20], x[70], x[73] = 0.5, 0.0, 5.0
    assert list(quality.spikes(x)) == [20, 70, 73]              # 70 found in the second pass
    x[73] = 0.0                             # two alike within 5 samples: not caught (doc)
    assert list(quality.spikes(x)) == [20]
    x = ramp.copy()
    x[0] = 9.0
    assert len(quality.spikes(x)) == 0                          # the ends are not tested
    assert len(quality.spikes(np.ones(8))) == 0                 # too short to test


def test_a_dropout_is_reported_and_never_filled(records, tmp_path):
    path = records["pedal_release"]
    rec = measured.read(path, warn=False)
    head, data = rows(path)
    cut = data[:200] + data[300:]                               # 0.5 s missing at 200 Hz
    r = measured.read(rewrite(path, head, cut, "dropout.csv"), warn=False)
    assert len(r.t) == len(rec.t) - 100
    np.testing.assert_array_equal(r.t, np.r_[rec.t[:200], rec.t[300:]])
    (g,) = r.data_quality["gaps"]
    assert g == {"channel": "all", "t0_s": rec.t[199], "t1_s": rec.t[300], "samples": 100,
                 "kind": "time_gap"}
    for c in rec.channels:
        assert r.valid[c].all()
        assert r.data_quality["masked_share"][c] == pytest.approx(100 / len(rec.t))


def test_runs_of_nan_are_masked_with_their_span(records):
    path = records["pedal_release"]
    head, data = rows(path)
    j = head[-1].split(",").index("rudder_deg")
    for i in list(range(100, 120)) + [0, 1]:
        data[i][j] = "" if i % 2 else "NaN"
    r = measured.read(rewrite(path, head, data, "nan.csv"), warn=False)
    gaps = [g for g in r.data_quality["gaps"] if g["kind"] == "nan"]
    assert gaps == [
        {"channel": "rudder_deg", "t0_s": r.t[0], "t1_s": r.t[2], "samples": 2, "kind": "nan"},
        {"channel": "rudder_deg", "t0_s": r.t[99], "t1_s": r.t[120], "samples": 20,
         "kind": "nan"}]
    assert (~r.valid["rudder_deg"]).sum() == 22 and np.isnan(r["rudder_deg"][100:120]).all()
    assert r.data_quality["masked_share"]["rudder_deg"] == pytest.approx(22 / len(r.t))


def test_a_slower_channel_on_a_faster_time_column(records):
    path = records["pedal_release"]
    head, data = rows(path)
    j = head[-1].split(",").index("rudder_deg")
    for i in range(len(data)):
        if i % 4:
            data[i][j] = ""                                    # 50 Hz on the 200 Hz rows
    data[40][j] = ""                                           # and one of its own missing
    r = measured.read(rewrite(path, head, data, "slow.csv"), warn=False)
    dq = r.data_quality
    assert dq["rates_hz"]["rudder_deg"] == 50.0 and dq["rates_hz"]["pedal_force_N"] == 200.0
    kinds = [(g["kind"], g["samples"]) for g in dq["gaps"]]
    assert ("nan", 1) in kinds and kinds.count(("nan", 1)) == 1
    (un,) = [g for g in dq["gaps"] if g["kind"] == "unsampled"]
    own = (len(r.t) + 3) // 4                                  # its rows, row 40 included
    assert un["samples"] == len(r.t) - own - 6                 # the gap's 7 rows are not
    assert r.valid["rudder_deg"].sum() == own - 1
    assert dq["masked_share"]["rudder_deg"] == pytest.approx(1 / own)


def test_inf_is_masked_as_a_spike_and_a_sample_without_time_dropped(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("t_s,pedal_pos_m\n0,0\n0.1,inf\n,5\n0.2,2\n0.3,3\n")
    r = measured.read(p, warn=False)
    np.testing.assert_array_equal(r.t, [0.0, 0.1, 0.2, 0.3])
    assert [g["kind"] for g in r.data_quality["gaps"]] == ["spike"]
    assert "1 sample(s) of t_s without a time dropped" in r.data_quality["notes"]


def test_a_channel_without_samples_is_left_out(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("t_s,pedal_pos_m,rudder_deg\n0,0,\n0.1,1,\n0.2,2,\n")
    r = measured.read(p, warn=False)
    assert list(r.channels) == ["pedal_pos_m"]
    assert any("rudder_deg (rudder_deg): fewer than 2 valid samples, left out" in n
               for n in r.data_quality["notes"])
    p.write_text("t_s,pedal_pos_m,rudder_deg\n0,,0\n0.1,,1\n")
    with pytest.raises(Exception, match="no input channel.*pedal_pos_m .*left out"):
        measured.read(p)


def test_time_bases_joined_where_their_floats_differ(tmp_path):
    import h5py
    fast = np.arange(300) * 0.01
    slow = np.arange(100) * 0.03                     # 0.03 * k is not 0.01 * 3k in floats
    assert (np.isin(slow, fast)).mean() < 1.0
    with h5py.File(tmp_path / "r.h5", "w") as f:
        f.create_dataset("a/t_s", data=fast)
        f.create_dataset("a/pedal_pos_m", data=fast)
        f.create_dataset("b/t_s", data=slow)
        f.create_dataset("b/rudder_deg", data=slow)
    r = measured.read(tmp_path / "r.h5", warn=False)
    assert len(r.t) == 300
    assert r.valid["rudder_deg"].sum() == 100
    np.testing.assert_allclose(r["rudder_deg"][r.valid["rudder_deg"]], slow)


def test_a_variable_step_time_base_gets_no_dropout_test(tmp_path):
    t = np.cumsum(np.r_[0.0, np.geomspace(1e-4, 5e-2, 200)])
    p = tmp_path / "sim.csv"
    p.write_text("t_s,pedal_pos_m\n" + "".join(f"{float(x)!r},{float(x)!r}\n" for x in t))
    r = measured.read(p, warn=False)
    assert r.data_quality["gaps"] == []
    assert any("is not regular" in n for n in r.data_quality["notes"])
