"""``simulate --out`` of every named scenario: CSV and Parquet with a unit on every column (a
vector signal one column per element), the vocabulary's channels under their names, both files
read back as written; and diagnose's reader takes them (docs/interfaces.md)."""
import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from yaw_drake import cli
from yaw_drake.model import measured
from yaw_drake.model.config import load_scenario, scenario_names

DURATION_S = 0.2
FLIGHT_CHANNELS = {"yaw_rate_radps", "beta_rad", "ay_mps2"}
LINKAGE_CHANNELS = {"pedal_force_N", "pedal_pos_m", "rudder_deg", "pcu_xa_m"}


def sets(name):
    """A short run; a chapter 5 kick scenario's response window (kick.after_s, 4 s) moved inside
    it, else its kick responses refuse the run."""
    out = [f"simulation.duration_s={DURATION_S}"]
    if load_scenario(name).kick is not None:
        out.append(f"kick.after_s={DURATION_S / 2}")
    return out


def simulate_out(name, out, monkeypatch, capsys):
    """Run ``yaw-drake simulate NAME --out OUT --json`` in this process; (its JSON, what it gave
    measured.write and measured.write_parquet: {kind: (t, columns, metadata)})."""
    written = {}

    def spy(kind, fn):
        def write(path, t, columns, metadata=None):
            written[kind] = (np.array(t, float), {k: np.array(v, float) for k, v in
                                                  columns.items()}, dict(metadata))
            return fn(path, t, columns, metadata)
        return write

    monkeypatch.setattr(measured, "write", spy("csv", measured.write))
    monkeypatch.setattr(measured, "write_parquet", spy("parquet", measured.write_parquet))
    argv = ["simulate", name, "--out", str(out), "--json"]
    for s in sets(name):
        argv += ["--set", s]
    code = cli.main(argv)
    cap = capsys.readouterr()
    assert code == 0, cap.err
    return json.loads(cap.out), written


def csv_numbers(path):
    lines = [ln for ln in open(path).read().splitlines() if ln and not ln.startswith("#")]
    return lines[0].split(","), np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])


@pytest.mark.slow
@pytest.mark.parametrize("name", scenario_names())
def test_every_named_scenario_writes_csv_and_parquet_with_units_read_back_as_written(
        name, tmp_path, monkeypatch, capsys):
    summary, written = simulate_out(name, tmp_path, monkeypatch, capsys)
    t, cols, meta = written["csv"]
    tp, colsp, metap = written["parquet"]
    assert np.array_equal(t, tp) and meta == metap and list(cols) == list(colsp)
    assert meta["maneuver"] == name and t[-1] == pytest.approx(DURATION_S)
    names = ["t_s"] + list(cols)
    for c in names:          # every column ends in a known unit, a vector one per element
        assert measured.split_column(c)[1] in measured.UNITS, c
    assert LINKAGE_CHANNELS <= set(cols)
    if load_scenario(name).flight_case != "ground":
        assert FLIGHT_CHANNELS | {"aircraft_aileron_rad", "aircraft_rudder_rad", "side_gust_mps",
                                  "phi_rad", "roll_rate_radps", "psi_rad"} <= set(cols)
    # the files hold exactly what was written (CSV digits: repr, round trip exact)
    header, rows = csv_numbers(summary["csv"])
    table = pq.read_table(summary["parquet"])
    assert header == names and table.column_names == names
    assert np.array_equal(rows[:, 0], t)
    assert {k.decode(): v.decode() for k, v in table.schema.metadata.items()} == meta
    for j, c in enumerate(names[1:], start=1):
        assert np.array_equal(rows[:, j], cols[c]), c
        assert np.array_equal(table.column(c).to_numpy(), cols[c]), c
    # and the reader gives back the vocabulary's channels, the rest ignored
    for path in (summary["csv"], summary["parquet"]):
        rec = measured.read(path, warn=False)
        assert rec.metadata == meta and rec.time_origin_s == 0.0
        assert np.array_equal(rec.t, t)
        assert set(rec.channels) == {c for c in cols if c in measured.CHANNEL_COLUMNS}
        for c, v in rec.channels.items():
            assert np.array_equal(v, cols[c]), c
        assert rec.ignored == [c for c in cols if c not in measured.CHANNEL_COLUMNS]


def test_diagnose_reads_the_csv_and_parquet_of_a_flight_scenario(tmp_path, monkeypatch, capsys):
    from yaw_drake.diagnose.workflow import Diagnosis, Options
    summary, _ = simulate_out("kick_and_rest", tmp_path, monkeypatch, capsys)
    recs = [measured.read(summary[k], warn=False) for k in ("csv", "parquet")]
    assert set(recs[0].channels) == LINKAGE_CHANNELS | FLIGHT_CHANNELS | {"yd_cmd_m"}
    for c in recs[0].channels:
        assert np.array_equal(recs[0][c], recs[1][c]), c
    d = Diagnosis([summary["csv"], summary["parquet"]], Options(workers=0, progress=False))
    for drv in d.drives:        # the force the scenario drives, every other channel compared
        assert drv.scenario_name == "kick_and_rest" and drv.input_channel == "pedal_force_N"
        assert drv.duration_s == pytest.approx(DURATION_S)
        assert set(drv.outputs) == set(recs[0].channels) - {"pedal_force_N"}
    assert d.drives[0].overrides == d.drives[1].overrides


@pytest.mark.parametrize("text,ref,stem,maneuver,case,yd", [
    ("roll:\n  base: flight\n  aileron: !AileronProfile {times_s: [0.0, 0.1], "
     "angles_rad: [0.0, 0.02]}\n", "{f}:roll", "roll", "flight", "yaw_kick", "on"),
    ("base: ground\npilot: !PedalPositionProfile {times_s: [0.0, 0.2], positions_m: [0.0, 0.01]}"
     "\n", "{f}", "mine", "ground", "ground", "off"),
])
def test_a_user_scenario_file_writes_vocabulary_and_ground_or_flight(
        tmp_path, monkeypatch, capsys, text, ref, stem, maneuver, case, yd):
    """simulate FILE.yaml[:NAME] --out: the files named by the scenario, the metadata a record
    reads (maneuver ground or flight by whether it flies, its flight case, yaw damper), the
    vocabulary's channels (the aileron profile's aileron_deg among them) equal in the CSV and
    the Parquet, every other column with its unit."""
    f = tmp_path / "mine.yaml"
    f.write_text(text)
    summary, written = simulate_out(ref.format(f=f), tmp_path / "out", monkeypatch, capsys)
    assert summary["csv"].endswith(f"{stem}.csv") and summary["parquet"].endswith(
        f"{stem}.parquet")
    recs = [measured.read(summary[k], warn=False) for k in ("csv", "parquet")]
    _, cols, meta = written["csv"]
    for rec in recs:
        assert rec.metadata == meta
        assert {k: rec.metadata[k] for k in ("maneuver", "flight_case", "yaw_damper",
                                             "turbulence")} == {
            "maneuver": maneuver, "flight_case": case, "yaw_damper": yd, "turbulence": "off"}
        assert LINKAGE_CHANNELS <= set(rec.channels)
        assert all(measured.split_column(c)[1] in measured.UNITS for c in rec.ignored)
    assert set(recs[0].channels) == set(recs[1].channels)
    if maneuver == "flight":
        assert FLIGHT_CHANNELS | {"aileron_deg", "yd_cmd_m"} <= set(recs[0].channels)
        assert recs[0]["aileron_deg"][-1] == pytest.approx(np.rad2deg(0.02))
    else:
        assert not FLIGHT_CHANNELS & set(recs[0].channels)
        assert recs[0]["pedal_pos_m"].max() == pytest.approx(0.01, rel=0.05)
    np.testing.assert_array_equal(recs[0].t, recs[1].t)
    for c in recs[0].channels:
        np.testing.assert_array_equal(recs[0][c], recs[1][c], err_msg=c)
        np.testing.assert_array_equal(recs[0][c], cols[c], err_msg=c)
