"""The measured-data CSV format (docs/interfaces.md): strict reading, writing, Parquet, and the
time histories of a run written in it."""
import json
import subprocess
import sys

import numpy as np
import pytest

from yaw_drake.model import measured
from yaw_drake.errors import InputError

GOOD = """# maneuver: pedal_release
# flight_case: ground
# yaw_damper: off
# turbulence: off
# source: rig test 12
t_s,pedal_pos_m,pedal_force_N,rudder_deg
0.0,0.0,0.0,0.0
0.01,0.001,1.5,0.25
0.02,0.002,3.0,0.5
"""


def write(tmp_path, text, name="rec.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_reads_metadata_and_channels(tmp_path):
    d = measured.read(write(tmp_path, GOOD))
    assert d.metadata == {"maneuver": "pedal_release", "flight_case": "ground",
                          "yaw_damper": "off", "turbulence": "off", "source": "rig test 12"}
    np.testing.assert_allclose(d.t, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(d["rudder_deg"], [0.0, 0.25, 0.5])
    assert d.inputs == ["pedal_force_N", "pedal_pos_m"]


def test_converts_units_at_the_edge_and_ignores_unknown_channels(tmp_path, caplog):
    text = "t_ms,pedal_pos_in,rudder_rad,cable_tension_1_lbf\n0,1,0.1,100\n10,2,0.2,101\n"
    d = measured.read(write(tmp_path, text))
    np.testing.assert_allclose(d.t, [0.0, 0.01])
    np.testing.assert_allclose(d["pedal_pos_m"], [0.0254, 0.0508])
    np.testing.assert_allclose(d["rudder_deg"], np.degrees([0.1, 0.2]))
    (warned,) = [r for r in caplog.records if r.name == "yaw_drake.model.measured"]
    assert d.ignored == ["cable_tension_1_lbf"] and warned.levelname == "WARNING"
    assert "cable_tension_1_lbf" in warned.getMessage()


@pytest.mark.parametrize("text,where,what", [
    ("", "rec.csv", "empty file"),
    ("# maneuver: pedal_release\n", "rec.csv", "empty file"),
    ("pedal_pos_m,rudder_deg\n0,0\n1,1\n", "column t_s", "missing required column"),
    ("t_s,pedal_pos_m,rudder_furlong\n0,0,0\n1,1,1\n", "column rudder_furlong",
     "rudder is an angle, not a length"),
    ("t_s,pedal_pos_m,rudder_deg\n0,0,0\n1,abc,1\n", "row 3, column pedal_pos_m", "not a number"),
    ("t_s,pedal_pos_m,rudder_deg\n0,0,0\n0,1,1\n", "row 3, column t_s", "does not increase"),
    ("t_s,pedal_pos_m,rudder_deg\n0,0,0\n1,1,1\n0.5,2,2\n", "row 4, column t_s",
     "does not increase"),
    ("t_s,pedal_pos_m,rudder_deg\n0,0,0\n1,1\n", "row 3", "truncated"),
    ("t_s,pedal_pos_m,rudder_deg\n0,0,0\n", "row 2", "too few data rows"),
    ("t_s,rudder_deg\n0,0\n1,1\n", "row 1", "no input channel"),
    ("# maneuver: barrel_roll\nt_s,pedal_pos_m\n0,0\n1,1\n", "row 1", "unknown maneuver"),
    ("# hidden: rod_end_backlash\nt_s,pedal_pos_m\n0,0\n1,1\n", "row 1", "unknown metadata key"),
    ("# yaw_damper: maybe\nt_s,pedal_pos_m\n0,0\n1,1\n", "row 1", "on or off"),
    ("t_s,pedal_pos_m,pedal_pos_m\n0,0,0\n1,1,1\n", "column pedal_pos_m", "given twice"),
    ("t_s,pedal_pos_deg\n0,0\n1,1\n", "column pedal_pos_deg", "is a length"),
])
def test_rejections_name_file_row_and_column(tmp_path, text, where, what):
    p = write(tmp_path, text)
    with pytest.raises(InputError) as e:
        measured.read(p)
    msg = str(e.value)
    assert str(p) in msg and where in msg and what in msg, msg


def test_nan_and_inf_samples_are_masked_not_refused(tmp_path):
    text = "t_s,pedal_pos_m,rudder_deg\n0,0,0\n1,nan,1\n2,2,inf\n3,3,\n4,4,4\n"
    d = measured.read(write(tmp_path, text), warn=False)
    np.testing.assert_array_equal(d.valid["pedal_pos_m"], [True, False, True, True, True])
    np.testing.assert_array_equal(d.valid["rudder_deg"], [True, True, False, False, True])
    assert np.isnan(d["rudder_deg"][2]) and np.isnan(d["pedal_pos_m"][1])
    kinds = {(g["channel"], g["kind"]) for g in d.data_quality["gaps"]}
    assert kinds == {("pedal_pos_m", "nan"), ("rudder_deg", "spike"), ("rudder_deg", "nan")}
    assert d.data_quality["masked_share"] == {"pedal_pos_m": 0.2, "rudder_deg": 0.4}


def test_binary_file_is_rejected(tmp_path):
    p = tmp_path / "rec.csv"
    p.write_bytes(b"\x00\x01\xfft_s")
    with pytest.raises(InputError, match="not a text file"):
        measured.read(p)


def test_write_read_round_trip_and_parquet(tmp_path):
    t = np.linspace(0.0, 1.0, 11)
    cols = {"pedal_force_N": np.sin(t), "rudder_deg": 1e-7 * t, "piston_force_N": t ** 2}
    meta = {"maneuver": "kick_and_rest", "flight_case": "yaw_kick", "yaw_damper": "on",
            "turbulence": "on"}
    p = measured.write(tmp_path / "a.csv", t, cols, meta)
    d = measured.read(p, warn=False)
    assert d.metadata == meta and d.ignored == ["piston_force_N"]
    np.testing.assert_array_equal(d["pedal_force_N"], cols["pedal_force_N"])   # repr: exact
    np.testing.assert_array_equal(d["rudder_deg"], cols["rudder_deg"])
    import pyarrow.parquet as pq
    table = pq.read_table(measured.write_parquet(tmp_path / "a.parquet", t, cols, meta))
    assert table.column_names == ["t_s", "pedal_force_N", "rudder_deg", "piston_force_N"]
    assert table.schema.metadata[b"maneuver"] == b"kick_and_rest"
    assert not list(tmp_path.glob(".*tmp"))


def test_write_refuses_a_metadata_key_that_is_not_a_test_condition(tmp_path):
    with pytest.raises(InputError, match="not a test condition"):
        measured.write(tmp_path / "a.csv", [0, 1], {"rudder_deg": [0, 1]},
                       {"hidden_effect": "joint_friction"})
    assert not list(tmp_path.iterdir())


def test_simulate_out_writes_csv_and_parquet_with_the_same_columns(tmp_path):
    p = subprocess.run([sys.executable, "-m", "yaw_drake", "simulate", "pedal_release_one_third",
                        "--json", "--out", str(tmp_path), "--set", "simulation.duration_s=1.6"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["wall_s"] > 0
    d = measured.read(out["csv"], warn=False)
    assert d.metadata["maneuver"] == "pedal_release_one_third" and d.metadata["yaw_damper"] == "off"
    assert {"pedal_force_N", "pedal_pos_m", "rudder_deg", "pcu_xa_m"} <= set(d.channels)
    assert d.t[-1] == pytest.approx(1.6) and d["rudder_deg"].max() > 5.0    # held at 1/3 travel
    import pyarrow.parquet as pq
    table = pq.read_table(out["parquet"])
    header = open(out["csv"]).read().splitlines()[5].split(",")
    assert table.column_names == header
    np.testing.assert_allclose(table.column("rudder_deg").to_numpy(), d["rudder_deg"])
    q = measured.read(out["parquet"], warn=False)        # read back as the CSV is
    assert q.metadata == d.metadata and set(q.channels) == set(d.channels)
    np.testing.assert_array_equal(q.t, d.t)
    np.testing.assert_array_equal(q["rudder_deg"], d["rudder_deg"])


# ---------------------------------------------------------------------------------------------
# Parquet read as the CSV is; any time origin (t - t0)
META = {"maneuver": "pedal_release", "flight_case": "ground", "yaw_damper": "off",
        "turbulence": "off"}


def parquet(tmp_path, columns: dict, metadata=None, name="rec.parquet"):
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.table(columns).replace_schema_metadata(metadata)
    pq.write_table(table, tmp_path / name)
    return tmp_path / name


def test_parquet_is_read_as_the_csv_is(tmp_path):
    t = np.linspace(0.0, 1.0, 21)
    cols = {"pedal_pos_m": 0.01 * np.sin(t), "rudder_deg": np.cos(t), "piston_force_N": t}
    a = measured.read(measured.write(tmp_path / "a.csv", t, cols, META), warn=False)
    b = measured.read(measured.write_parquet(tmp_path / "a.parquet", t, cols, META), warn=False)
    assert a.metadata == b.metadata == META and a.ignored == b.ignored == ["piston_force_N"]
    assert np.array_equal(a.t, b.t) and set(a.channels) == set(b.channels) == \
        {"pedal_pos_m", "rudder_deg"}
    for c in a.channels:
        np.testing.assert_array_equal(a[c], b[c])


def test_parquet_nulls_and_inf_are_masked(tmp_path):
    p = parquet(tmp_path, {"t_s": [0.0, 0.1, 0.2, 0.3], "pedal_pos_m": [0.0, None, 1.0, 2.0],
                           "rudder_deg": [0.0, 1.0, float("inf"), 3.0]})
    d = measured.read(p)
    np.testing.assert_array_equal(d.valid["pedal_pos_m"], [True, False, True, True])
    np.testing.assert_array_equal(d.valid["rudder_deg"], [True, True, False, True])
    assert np.isnan(d["pedal_pos_m"][1]) and np.isnan(d["rudder_deg"][2])


def test_parquet_units_convert_and_foreign_writer_keys_are_not_metadata(tmp_path):
    p = parquet(tmp_path, {"t_ms": [0, 10, 20], "pedal_pos_in": [0.0, 1.0, 2.0]},
                {"maneuver": "pedal_release", "pandas": "{}"})
    d = measured.read(p)
    np.testing.assert_allclose(d.t, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(d["pedal_pos_m"], [0.0, 0.0254, 0.0508])
    assert d.metadata == {"maneuver": "pedal_release"}


@pytest.mark.parametrize("columns,metadata,where,what", [
    ({"t_s": [0.0, 0.1, 0.1, 0.3], "pedal_pos_m": [0.0] * 4}, None, "row 3, column t_s",
     "does not increase"),
    ({"t_s": [0.0, 0.2, 0.1, 0.3], "pedal_pos_m": [0.0] * 4}, None, "row 3, column t_s",
     "does not increase"),
    ({"t_s": [0.0, 0.1], "pedal_pos_m": ["a", "b"]}, None, "schema, column pedal_pos_m",
     "not a number"),
    ({"pedal_pos_m": [0.0, 1.0]}, None, "column t_s", "missing required column"),
    ({"t_s": [0.0, 0.1], "pedal_pos_m": [0.0, 1.0]}, {"hidden": "joint_friction"}, "schema",
     "unknown metadata key"),
    ({"t_s": [0.0, 0.1], "pedal_pos_m": [0.0, 1.0]}, {"yaw_damper": "maybe"}, "schema",
     "on or off"),
    ({"t_s": [0.0], "pedal_pos_m": [0.0]}, None, "row 1", "too few data rows"),
])
def test_parquet_rejections_name_file_row_and_column(tmp_path, columns, metadata, where, what):
    p = parquet(tmp_path, columns, metadata)
    with pytest.raises(InputError) as e:
        measured.read(p)
    msg = str(e.value)
    assert str(p) in msg and where in msg and what in msg and "\n" not in msg, msg


def test_a_file_that_is_not_parquet_is_refused_in_one_line(tmp_path):
    p = tmp_path / "rec.parquet"
    p.write_text(GOOD)
    with pytest.raises(InputError, match="not a readable Parquet file") as e:
        measured.read(p)
    assert str(p) in str(e.value) and "\n" not in str(e.value)


def shifted(text, origin, unit_factor=1):
    """``text`` (a CSV record) with ``origin`` added to its times, in decimal digits."""
    from decimal import Decimal
    out = []
    for ln in text.splitlines():
        if ln and (ln[0].isdigit() or ln[0] == "-"):
            f = ln.split(",")
            f[0] = str(Decimal(f[0]) + Decimal(origin) * unit_factor)
            ln = ",".join(f)
        out.append(ln)
    return "\n".join(out) + "\n"


@pytest.mark.parametrize("origin", ["36000", "36000.005", "-12.5", "1718000000.25"])
def test_any_time_origin_reads_from_zero_and_keeps_the_origin(tmp_path, origin):
    a = measured.read(write(tmp_path, GOOD, "a.csv"))
    b = measured.read(write(tmp_path, shifted(GOOD, origin), "b.csv"))
    assert b.time_origin_s == float(origin) and a.time_origin_s == 0.0
    assert np.array_equal(a.t, b.t)          # the same floats: from the decimal digits
    assert b.metadata == a.metadata
    for c in a.channels:
        np.testing.assert_array_equal(a[c], b[c])


def test_time_origin_in_ms_and_in_parquet(tmp_path):
    text = "t_ms,pedal_pos_m\n36000000,0\n36000010,1\n36000020,2\n"
    d = measured.read(write(tmp_path, text))
    np.testing.assert_array_equal(d.t, [0.0, 0.01, 0.02])
    assert d.time_origin_s == 36000.0
    p = parquet(tmp_path, {"t_s": 36000.0 + np.array([0.0, 0.005, 0.01]),
                           "pedal_pos_m": [0.0, 1.0, 2.0]})
    d = measured.read(p)
    assert d.time_origin_s == 36000.0 and d.t[0] == 0.0
    np.testing.assert_allclose(d.t, [0.0, 0.005, 0.01], atol=1e-10)


@pytest.mark.parametrize("times,row", [((36000.0, 36000.01, 36000.01), 4),
                                       ((36000.0, 36000.02, 36000.01), 4)])
def test_a_time_of_day_that_does_not_increase_is_refused_naming_the_row(tmp_path, times, row):
    text = "t_s,pedal_pos_m\n" + "".join(f"{t!r},0\n" for t in times)
    p = write(tmp_path, text)
    with pytest.raises(InputError) as e:
        measured.read(p)
    msg = str(e.value)
    assert f"{p}: row {row}, column t_s" in msg and f"time {times[2]!r} s" in msg, msg


def test_two_columns_of_one_signal_are_refused(tmp_path):
    p = write(tmp_path, "t_s,pedal_pos_m,rudder_deg,rudder_rad\n0,0,0,0\n1,1,1,1\n")
    with pytest.raises(InputError, match="column rudder_rad.*same signal as column rudder_deg"):
        measured.read(p)
