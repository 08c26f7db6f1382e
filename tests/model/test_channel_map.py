"""The channel map (model/channel_map.py): its format checked naming the map file and the key,
its formula (vocab = scale * convert(raw, unit) + offset), the native names' variants, and
what is ignored."""
import logging

import numpy as np
import pytest

from yaw_drake.errors import InputError
from yaw_drake.model import channel_map as cm
from yaw_drake.model import measured
from yaw_drake.units import INCH, LBF

GOOD = """time: {column: Time, unit: ms}
channels:
  pedal_force_N: {column: PED_FORCE, unit: lbf, scale: -1.0}
  pedal_pos_m:   {column: PED_POS, unit: in}
  rudder_deg:    {column: RUD_POS, unit: rad}
  pcu_xa_m:      {column: PCU_XA, unit: mm, offset: 0.002}
metadata: {maneuver: pedal_release, flight_case: ground, yaw_damper: off, turbulence: "off"}
"""
DATA = ("Time,PED_FORCE,PED_POS,RUD_POS,PCU_XA,oat_degC\n36000000,10,1,0.1,5,11\n"
        "36000010,20,2,0.2,6,11\n36000020,30,3,0.3,7,11\n")


def files(tmp_path, mp=GOOD, data=DATA):
    (tmp_path / "map.yaml").write_text(mp)
    (tmp_path / "rec.csv").write_text(data)
    return tmp_path / "rec.csv", tmp_path / "map.yaml"


def test_the_map_converts_scales_and_offsets(tmp_path):
    rec, mp = files(tmp_path)
    d = measured.read(rec, channel_map=mp, warn=False)
    np.testing.assert_array_equal(d.t, [0.0, 0.01, 0.02])
    assert d.time_origin_s == 36000.0
    np.testing.assert_allclose(d["pedal_force_N"], -LBF * np.array([10, 20, 30]), rtol=1e-12)
    np.testing.assert_allclose(d["pedal_pos_m"], INCH * np.array([1, 2, 3]), rtol=1e-12)
    np.testing.assert_allclose(d["rudder_deg"], np.degrees([0.1, 0.2, 0.3]), rtol=1e-12)
    # the offset is in the vocabulary column's unit (m), after the conversion from mm
    np.testing.assert_allclose(d["pcu_xa_m"], [0.007, 0.008, 0.009], rtol=1e-12)
    assert d.metadata == {"maneuver": "pedal_release", "flight_case": "ground",
                          "yaw_damper": "off", "turbulence": "off"}   # an unquoted off too
    assert d.ignored == ["oat_degC"]


@pytest.mark.parametrize("unit,times", [("min", [0.0, 60.0, 120.0]), ("us", [0.0, 1e-6, 2e-6]),
                                        ("s", [0.0, 1.0, 2.0]), ("h", [0.0, 3600.0, 7200.0])])
def test_time_units_pint_knows(tmp_path, unit, times):
    rec, mp = files(tmp_path, f"time: {{column: T, unit: {unit}}}\n",
                    "T,pedal_pos_m\n5,0\n6,1\n7,2\n")
    d = measured.read(rec, channel_map=mp)
    np.testing.assert_allclose(d.t, times, rtol=1e-12)


def test_percent_and_degc_are_units_and_refused_where_they_do_not_fit(tmp_path):
    assert cm.is_unit("%") and cm.is_unit("degC")
    for unit, key in (("%", "rudder_deg"), ("degC", "pedal_pos_m"), ("m", "rudder_deg")):
        rec, mp = files(tmp_path, f"channels: {{{key}: {{column: X, unit: '{unit}'}}}}\n",
                        "t_s,X\n0,0\n1,1\n")
        with pytest.raises(InputError) as e:
            measured.read(rec, channel_map=mp)
        assert f"map.yaml: channels.{key}.unit" in str(e.value), str(e.value)


@pytest.mark.parametrize("mp,key,what", [
    ("tme: {column: Time, unit: s}\n", "tme", "unknown key 'tme'"),
    ("channels: {rudder_deg: {column: R, unit: deg, sclae: 1}}\n",
     "channels.rudder_deg.sclae", "unknown key"),
    ("time: {column: Time, unit: s, scale: 2}\n", "time.scale", "unknown key"),
    ("channels: {rudder_angle: {column: R, unit: deg}}\n", "channels.rudder_angle",
     "not a vocabulary column"),
    ("channels: {rudder_deg: {unit: deg}}\n", "channels.rudder_deg.column", "missing"),
    ("channels: {rudder_deg: {column: R}}\n", "channels.rudder_deg.unit", "missing"),
    ("channels: {rudder_deg: {column: R, unit: furlongs_per_deg}}\n",
     "channels.rudder_deg.unit", "unknown unit"),
    ("channels: {pedal_force_N: {column: F, unit: in}}\n", "channels.pedal_force_N.unit",
     "not a"),
    ("channels: {pedal_force_N: {column: F, unit: N, scale: 0}}\n",
     "channels.pedal_force_N.scale", "must not be 0"),
    ("channels: {pedal_force_N: {column: F, unit: N, scale: minus}}\n",
     "channels.pedal_force_N.scale", "finite number"),
    ("channels: {pedal_force_N: {column: F, unit: N, offset: .nan}}\n",
     "channels.pedal_force_N.offset", "finite number"),
    ("channels: {pedal_force_N: {column: F, unit: N}, pedal_pos_m: {column: F, unit: m}}\n",
     "channels.pedal_pos_m.column", "mapped to pedal_force_N already"),
    ("channels: [a, b]\n", "channels", "must map"),
    ("metadata: {hidden: backlash}\n", "metadata.hidden", "unknown metadata key"),
    ("metadata: {maneuver: barrel_roll}\n", "metadata.maneuver", "unknown maneuver"),
    ("metadata: {yaw_damper: maybe}\n", "metadata.yaw_damper", "on or off"),
    ("time: {column: Time, unit: s\n", "line", "not valid YAML"),
    ("- a\n- b\n", "", "a map is a mapping"),
])
def test_map_rejections_name_the_map_and_the_key(tmp_path, mp, key, what):
    p = tmp_path / "map.yaml"
    p.write_text(mp)
    with pytest.raises(InputError) as e:
        cm.load(p)
    msg = str(e.value)
    assert (f"{p}: {key}" if key else f"{p}: ") in msg and what in msg and "\n" not in msg, msg


@pytest.mark.parametrize("mp,key,what", [
    ("channels: {pedal_force_N: {column: FORCE, unit: N}}\n", "channels.pedal_force_N.column",
     "column 'FORCE' is not in"),
    ("time: {column: Clock, unit: s}\nchannels: {pedal_force_N: {column: PED_FORCE, unit: N}}\n",
     "time.column", "column 'Clock' is not in"),
    ("channels: {pedal_force_N: {column: PED_FORCE, unit: N, time: T2}}\n",
     "channels.pedal_force_N.time", "column 'T2' is not in"),
])
def test_a_column_not_in_the_file_names_the_map_key_and_the_file(tmp_path, mp, key, what):
    rec, p = files(tmp_path, mp)
    with pytest.raises(InputError) as e:
        measured.read(rec, channel_map=p)
    msg = str(e.value)
    assert f"{p}: {key}" in msg and what in msg and str(rec) in msg, msg
    assert "its columns: Time, PED_FORCE, PED_POS" in msg


def test_the_map_wins_over_the_file_metadata_which_fills_the_rest(tmp_path):
    rec, mp = files(tmp_path, "metadata: {maneuver: static_sweep}\n",
                    "# maneuver: pedal_release\n# turbulence: off\nt_s,pedal_pos_m\n0,0\n1,1\n")
    d = measured.read(rec, channel_map=mp)
    assert d.metadata == {"maneuver": "static_sweep", "turbulence": "off"}
    assert any("the map's 'static_sweep' over the file's 'pedal_release'" in n
               for n in d.data_quality["notes"])


def test_a_loaded_map_is_taken_as_is(tmp_path):
    rec, mp = files(tmp_path)
    loaded = cm.load(mp)
    a = measured.read(rec, channel_map=loaded, warn=False)
    b = measured.read(rec, channel_map=str(mp), warn=False)
    assert all(np.array_equal(a[c], b[c]) for c in a.channels)


def test_the_map_and_native_names_together(tmp_path):
    rec, mp = files(tmp_path, "channels: {pedal_force_N: {column: F, unit: lbf}}\n",
                    "t_s,F,pedal_force_N,Rudder_Deg\n0,1,5,0\n1,2,6,1\n")
    d = measured.read(rec, channel_map=mp, warn=False)
    np.testing.assert_allclose(d["pedal_force_N"], [LBF, 2 * LBF])   # the map's, not the name's
    np.testing.assert_array_equal(d["rudder_deg"], [0.0, 1.0])       # a native name it left out
    assert d.ignored == ["pedal_force_N"]


@pytest.mark.parametrize("name,target,factor", [
    ("rudder_deg", "rudder_deg", 1.0), ("Rudder_Deg", "rudder_deg", 1.0),
    ("RUDDER_DEG", "rudder_deg", 1.0), ("rudder deg", "rudder_deg", 1.0),
    ("Rudder [deg]", "rudder_deg", 1.0), ("rudder (rad)", "rudder_deg", np.degrees(1.0)),
    ("pedal_force_lbf", "pedal_force_N", LBF), ("Pedal-Force_LBF", "pedal_force_N", LBF),
    ("pedal_force_n", "pedal_force_N", 1.0), ("pedal_pos_in", "pedal_pos_m", INCH),
    ("pcu_xa_mm", "pcu_xa_m", 1e-3), ("yaw_rate_deg/s", "yaw_rate_radps", np.radians(1.0)),
    ("yaw_rate_deg_s", "yaw_rate_radps", np.radians(1.0)), ("ay_g", "ay_mps2", 9.80665),
    ("t_ms", "t_s", 1e-3), ("T_MS", "t_s", 1e-3), ("Time [s]", "t_s", 1.0),
    ("time_min", "t_s", 60.0), ("aileron_rad", "aileron_deg", np.degrees(1.0)),
    ("mach", None, None), ("oat_degC", None, None), ("wow", None, None),
    ("ay_raw", None, None), ("rudder", None, None), ("cable_tension_1_lbf", None, None),
])
def test_native_names_and_their_variants(name, target, factor):
    from yaw_drake.model.readers import Column, Table
    tb = Table("rec.csv", "csv", "rec.csv: row 1")
    nat = cm.native(tb.add(Column(tb, name, ["0"])))
    assert nat.target == target
    if factor is not None:
        assert nat.factor == pytest.approx(factor, rel=1e-12) and nat.offset == 0.0


def test_columns_outside_the_vocabulary_are_listed_once_and_ignored(tmp_path, caplog):
    rec, _ = files(tmp_path, "", "Time,pedal_force_lbf,mach,oat_degC,wow,ay_raw,rudder\n"
                                 "0,1,0.5,11,1,0,2\n1,2,0.5,11,1,0,3\n")
    with caplog.at_level(logging.INFO, logger="yaw_drake.model.measured"):
        d = measured.read(rec)
    assert d.ignored == ["mach", "oat_degC", "wow", "ay_raw", "rudder"]
    (w,) = [r for r in caplog.records if r.levelname == "WARNING"]
    msg = w.getMessage()
    assert "mach, oat_degC, wow, ay_raw ('raw' is not a unit), rudder (no unit" in msg
    np.testing.assert_array_equal(d.t, [0.0, 1.0])        # Time without unit: seconds
    assert any("column Time: no unit, taken in seconds" in n for n in d.data_quality["notes"])


def test_a_bare_time_is_not_taken_beside_a_time_with_a_unit(tmp_path):
    rec, _ = files(tmp_path, "", "time,t_ms,pedal_pos_m\n5,0,0\n6,10,1\n")
    d = measured.read(rec, warn=False)
    np.testing.assert_array_equal(d.t, [0.0, 0.01])
    assert d.ignored == ["time"]


@pytest.mark.parametrize("header,where,what", [
    ("t_s,pedal_pos_deg", "column pedal_pos_deg", "pedal_pos is a length, not an angle"),
    ("t_s,rudder_N", "column rudder_N", "rudder is an angle, not a force"),
    ("t_m,pedal_pos_m", "column t_m", "must be a time"),
    ("t_s,Rudder_Deg,rudder_rad,pedal_pos_m", "column rudder_rad", "the same signal as column "
                                                                   "Rudder_Deg"),
    ("t_s,t_ms,pedal_pos_m", "column t_ms", "the same signal as column t_s"),
    ("pedal_pos_m,rudder_deg", "column t_s", "missing required column t_s (a time column is"),
])
def test_native_name_refusals(tmp_path, header, where, what):
    n = header.count(",") + 1
    rec, _ = files(tmp_path, "", f"{header}\n" + ",".join(["0"] * n) + "\n" +
                   ",".join(["1"] * n) + "\n")
    with pytest.raises(InputError) as e:
        measured.read(rec)
    msg = str(e.value)
    assert str(rec) in msg and where in msg and what in msg, msg


@pytest.mark.parametrize("extra,what", [
    (["--map", "MAP"], "map.yaml: channels.pedal_force_N.scael: unknown key 'scael'"),
    (["--delimiter", "semicolon"], "header is one column"),
    (["--decimal", "comma", "--delimiter", ","], "the decimal mark ',' is the delimiter too"),
])
def test_diagnose_map_and_dialect_flags_refuse_bad_input_in_one_line(tmp_path, capsys, extra,
                                                                     what):
    from yaw_drake import cli
    rec, mp = files(tmp_path, "channels: {pedal_force_N: {column: F, unit: lbf, scael: -1}}\n",
                    "t_s,F\n0,1\n1,2\n")
    argv = ["diagnose", str(rec), "--json", "--workers", "0"] + \
        [str(mp) if a == "MAP" else a for a in extra]
    assert cli.main(argv) == 2
    out = capsys.readouterr().out
    assert what in out and out.count("\n") == 1, out


def test_a_time_unit_without_a_column_is_the_bare_time_columns(tmp_path):
    rec, mp = files(tmp_path, "time: {unit: ms}\n", "Time,pedal_pos_m\n100,0\n110,1\n")
    d = measured.read(rec, channel_map=mp)
    np.testing.assert_allclose(d.t, [0.0, 0.01])
    assert not any("taken in seconds" in n for n in d.data_quality["notes"])
