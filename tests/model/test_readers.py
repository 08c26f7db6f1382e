"""Record files of other data systems (model/readers.py): CSV dialects, Parquet, MATLAB v5 and
v7.3, HDF5, MDF4, each read with a channel map into the same channels as the native record;
and each reader's strict errors, naming the file, the sample and the column."""
from pathlib import Path

import numpy as np
import pytest
import yaml

from yaw_drake.errors import InputError
from yaw_drake.model import measured, readers
from yaw_drake.units import INCH, LBF

DATA = Path(__file__).resolve().parents[1] / "data"
NATIVE = DATA / "das_example_native.csv"      # a synth pedal release, native names
ORIGIN_S = 10 * 3600 + 0.25                   # s, the time of day the rewritten records start
META = {"maneuver": "pedal_release", "flight_case": "ground", "yaw_damper": "off",
        "turbulence": "off"}


@pytest.fixture(scope="module")
def native():
    return measured.read(NATIVE, warn=False)


def foreign(rec):
    """name -> values as a data system writes them: PED_FORCE in lbf with the other sign,
    PED_POS in inches, RUD_POS in deg, PCU_XA in mm; extras MACH, OAT (deg C), WOW."""
    n = len(rec.t)
    return {"PED_FORCE": -rec["pedal_force_N"] / LBF, "PED_POS": rec["pedal_pos_m"] / INCH,
            "RUD_POS": rec["rudder_deg"], "PCU_XA": rec["pcu_xa_m"] * 1000.0,
            "MACH": np.zeros(n), "OAT": 11.5 + np.zeros(n), "WOW": np.ones(n)}


def the_map(tmp_path, time=None, names=None, name="map.yaml"):
    names = names or {}
    chans = {"pedal_force_N": {"column": names.get("PED_FORCE", "PED_FORCE"), "unit": "lbf",
                               "scale": -1.0},
             "pedal_pos_m": {"column": names.get("PED_POS", "PED_POS"), "unit": "in"},
             "rudder_deg": {"column": names.get("RUD_POS", "RUD_POS"), "unit": "deg"},
             "pcu_xa_m": {"column": names.get("PCU_XA", "PCU_XA"), "unit": "mm"}}
    doc = {"channels": chans, "metadata": dict(META)}
    if time:
        doc["time"] = time
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def same_as_native(native, rec, rtol=1e-9, t_atol=1e-9):
    """The channels of ``rec`` equal the native record's at the same times."""
    assert set(rec.channels) == set(native.channels)
    assert rec.metadata == META
    k = np.searchsorted(native.t, rec.t - t_atol)
    np.testing.assert_allclose(native.t[k], rec.t, atol=t_atol, rtol=0)
    for c in native.channels:
        v = rec.valid[c]
        span = np.ptp(native[c])
        np.testing.assert_allclose(rec[c][v], native[c][k][v], rtol=0, atol=rtol * span,
                                   err_msg=c)


def csv_text(native, delimiter=",", decimal=".", quote=False, bom=False, crlf=False,
             time_unit="ms", meta_lines=()):
    cols = foreign(native)
    t = (ORIGIN_S + native.t) * (1000.0 if time_unit == "ms" else 1.0)
    names = ["Time"] + list(cols)
    q = (lambda s: f'"{s}"') if quote else (lambda s: s)
    lines = list(meta_lines) + [delimiter.join(q(n) for n in names)]
    for i in range(len(t)):
        row = [repr(float(t[i]))] + [repr(float(v[i])) for v in cols.values()]
        if decimal == ",":
            row = [x.replace(".", ",") for x in row]
        lines.append(delimiter.join(row))
    nl = "\r\n" if crlf else "\n"
    return ("\ufeff" if bom else "") + nl.join(lines) + nl


# ---------------------------------------------------------------------------------------------
# CSV
@pytest.mark.parametrize("delimiter,decimal,quote,bom,crlf", [
    (";", ",", True, True, True),          # Excel in a decimal-comma locale
    ("\t", ".", False, False, True),
    ("\t", ",", True, False, False),
    ("|", ".", False, True, False),
    (" ", ".", False, False, False),
    (",", ".", True, True, True),
])
def test_csv_dialects_read_as_the_native_record(tmp_path, native, delimiter, decimal, quote,
                                                bom, crlf):
    p = tmp_path / "das.csv"
    p.write_bytes(csv_text(native, delimiter, decimal, quote, bom, crlf).encode())
    rec = measured.read(p, channel_map=the_map(tmp_path, {"column": "Time", "unit": "ms"}),
                        warn=False)
    same_as_native(native, rec)
    assert rec.time_origin_s == pytest.approx(ORIGIN_S)
    assert rec.ignored == ["MACH", "OAT", "WOW"]
    assert all(v.all() for v in rec.valid.values()) and rec.data_quality["gaps"] == []


def test_csv_dialect_given_instead_of_sniffed(tmp_path, native):
    p = tmp_path / "das.txt"
    p.write_text(csv_text(native, ":", ",", time_unit="s"))
    m = the_map(tmp_path, {"column": "Time", "unit": "s"})
    with pytest.raises(InputError) as e:
        measured.read(p, channel_map=m)
    msg = str(e.value)       # one column: the delimiters tried, and the flag
    assert "header is one column" in msg and "tab, semicolon, pipe, comma, whitespace" in msg
    assert "--delimiter" in msg and str(p) in msg
    rec = measured.read(p, channel_map=m, dialect={"delimiter": ":", "decimal": "comma"},
                        warn=False)
    same_as_native(native, rec)


def test_a_wrong_delimiter_without_a_map_says_what_was_tried(tmp_path):
    p = tmp_path / "rec.csv"
    p.write_text("t_s/pedal_pos_m/rudder_deg\n0/0/0\n1/1/1\n")
    with pytest.raises(InputError, match=r"column t_s: missing required column t_s: the header "
                                         r"is one column .*--delimiter"):
        measured.read(p)
    d = measured.read(p, dialect={"delimiter": "/"})
    np.testing.assert_array_equal(d["rudder_deg"], [0.0, 1.0])


def test_metadata_lines_after_a_bom_and_as_excel_pads_them(tmp_path):
    text = ('\ufeff# maneuver: pedal_release;;\r\n"# source: rig 2; run 3";;\r\n'
            't_s;pedal_pos_m;rudder_deg\r\n;;\r\n0,0;0,5;1\r\n0,01;0,25;2\r\n')
    p = tmp_path / "rec.csv"
    p.write_bytes(text.encode())
    d = measured.read(p)
    assert d.metadata == {"maneuver": "pedal_release", "source": "rig 2; run 3"}
    np.testing.assert_array_equal(d["pedal_pos_m"], [0.5, 0.25])
    np.testing.assert_array_equal(d.t, [0.0, 0.01])


def test_a_line_of_units_under_the_header(tmp_path):
    p = tmp_path / "rec.csv"
    p.write_text("Time;Pedal Force;Rudder\ns;lbf;deg\n0;1;2\n0,5;2;3\n")
    d = measured.read(p)
    np.testing.assert_allclose(d["pedal_force_N"], [LBF, 2 * LBF])
    np.testing.assert_array_equal(d.t, [0.0, 0.5])
    assert "row 2 read as the columns' units" in d.data_quality["notes"]


def test_utf16_and_cp1252_text(tmp_path):
    text = "t_s\tpedal_pos_m\trudder_deg\tOAT [°C]\n0\t0\t0\t5\n1\t1\t1\t5\n"
    p = tmp_path / "u16.txt"
    p.write_bytes(b"\xff\xfe" + text.encode("utf-16-le"))
    assert measured.read(p, warn=False).ignored == ["OAT [°C]"]
    p = tmp_path / "cp.csv"
    p.write_bytes(text.encode("cp1252"))
    assert measured.read(p, warn=False).ignored == ["OAT [°C]"]


@pytest.mark.parametrize("text,where,what", [
    ("t_s;pedal_pos_m\n0;0\n1;x,5\n", "row 3, column pedal_pos_m", "'x,5' is not a number"),
    ("t_s;pedal_pos_m\n0;0,5\n1;1.500\n", "row 3, column pedal_pos_m",
     "'.' where the decimal mark is ','"),
    ("t_s,pedal_pos_m\n0,0\n1,1,5\n", "row 3", "3 fields where the header has 2"),
    ("t_s,pedal_pos_m\n0,0\n# late: x\n", "row 3", "metadata line after the header"),
    ("# not metadata\nt_s,pedal_pos_m\n0,0\n1,1\n", "row 1", "'# key: value'"),
    ("t_s,pedal_pos_m\n0,0\n1;5,1\n", "row 3, column t_s", "'1;5' is not a number"),
    ("t_s,pedal_pos_m\n0,0\n1,1,5\n", "delimiter comma", "--delimiter"),
])
def test_csv_rejections_name_file_row_and_column(tmp_path, text, where, what):
    p = tmp_path / "rec.csv"
    p.write_text(text)
    with pytest.raises(InputError) as e:
        measured.read(p)
    msg = str(e.value)
    assert str(p) in msg and where in msg and what in msg and "\n" not in msg, msg


def test_text_in_an_ignored_column_is_never_parsed(tmp_path):
    p = tmp_path / "rec.csv"
    p.write_text("t_s,pedal_pos_m,status\n0,0,OK\n1,1,bad sensor\n")
    d = measured.read(p, warn=False)
    assert d.ignored == ["status"] and list(d.channels) == ["pedal_pos_m"]


# ---------------------------------------------------------------------------------------------
# Parquet
def test_parquet_float32_time_of_day_with_a_map(tmp_path, native):
    import pyarrow as pa
    import pyarrow.parquet as pq
    cols = {"Time": ORIGIN_S + native.t}
    cols.update({k: v.astype(np.float32) for k, v in foreign(native).items()})
    pq.write_table(pa.table(cols), tmp_path / "das.parquet")
    rec = measured.read(tmp_path / "das.parquet", warn=False,
                        channel_map=the_map(tmp_path, {"column": "Time", "unit": "s"}))
    same_as_native(native, rec, rtol=1e-6)


def test_parquet_timestamps_and_nulls(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq
    ns = np.datetime64("2024-05-02T09:41:07.500") + np.arange(4) * np.timedelta64(5, "ms")
    table = pa.table({"stamp": pa.array(ns.astype("datetime64[ns]")),
                      "pedal_pos_m": pa.array([0.0, None, 2.0, 3.0]),
                      "label": pa.array(["a", "b", "c", "d"])})
    pq.write_table(table.replace_schema_metadata({"maneuver": "pedal_release"}),
                   tmp_path / "r.parquet")
    m = tmp_path / "m.yaml"
    m.write_text("time: {column: stamp, unit: s}\n")
    d = measured.read(tmp_path / "r.parquet", channel_map=m, warn=False)
    np.testing.assert_allclose(d.t, [0.0, 0.005, 0.01, 0.015], atol=1e-15)
    assert d.time_origin_s == pytest.approx(ns[0].astype("datetime64[ns]").astype(float) * 1e-9)
    np.testing.assert_array_equal(d.valid["pedal_pos_m"], [True, False, True, True])
    assert d.ignored == ["label"] and d.metadata == {"maneuver": "pedal_release"}


def test_parquet_text_column_mapped_is_refused(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq
    pq.write_table(pa.table({"t_s": [0.0, 0.1], "F": ["1", "2"]}), tmp_path / "r.parquet")
    m = tmp_path / "m.yaml"
    m.write_text("channels: {pedal_force_N: {column: F, unit: N}}\n")
    with pytest.raises(InputError, match=r"r.parquet: schema, column F: type string is not a "
                                         r"number"):
        measured.read(tmp_path / "r.parquet", channel_map=m)


# ---------------------------------------------------------------------------------------------
# MATLAB
def test_mat_v5_vectors_and_a_struct(tmp_path, native):
    from scipy.io import savemat
    cols = foreign(native)
    savemat(tmp_path / "r.mat", {
        "Time": (ORIGIN_S + native.t)[:, None],                  # a column vector
        "PED_FORCE": cols["PED_FORCE"][None, :],                 # a row vector
        "rig": {"PED_POS": cols["PED_POS"], "RUD_POS": cols["RUD_POS"],
                "PCU_XA": cols["PCU_XA"]},                       # a struct of vectors
        "MACH": cols["MACH"], "picture": np.zeros((3, 4)),
        "metadata": "maneuver: pedal_release\nflight_case: ground"})
    m = the_map(tmp_path, {"column": "Time", "unit": "s"},
                {"PED_POS": "rig.PED_POS", "RUD_POS": "rig/RUD_POS", "PCU_XA": "PCU_XA"})
    rec = measured.read(tmp_path / "r.mat", channel_map=m, warn=False)
    same_as_native(native, rec)
    assert "MACH" in rec.ignored and "picture" in rec.ignored
    tb = readers.read_table(tmp_path / "r.mat")
    assert [(w.split(": ")[-1], k, v) for w, k, v in tb.metadata] == \
        [("variable metadata", "maneuver", "pedal_release"),
         ("variable metadata", "flight_case", "ground")]


def write_mat73(path, variables: dict, attrs=None):
    """A MATLAB v7.3 file as MATLAB writes one: HDF5 after a 512-byte header, vectors 1 x N,
    a struct a group, text uint16 with MATLAB_class char."""
    import h5py
    with h5py.File(path, "w", userblock_size=512) as f:
        def put(g, name, v):
            if isinstance(v, dict):
                sub = g.create_group(name)
                sub.attrs["MATLAB_class"] = np.bytes_("struct")
                for k, x in v.items():
                    put(sub, k, x)
            elif isinstance(v, str):
                ds = g.create_dataset(name, data=np.array([[ord(c)] for c in v], np.uint16))
                ds.attrs["MATLAB_class"] = np.bytes_("char")
            else:
                ds = g.create_dataset(name, data=np.asarray(v, float)[None, :])
                ds.attrs["MATLAB_class"] = np.bytes_("double")
        for k, v in variables.items():
            put(f, k, v)
    head = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: test HDF5 schema 1.00 ."
    with open(path, "r+b") as fh:
        fh.write(head.ljust(116) + b"\x00" * 8 + b"\x00\x02IM")


def test_mat_v73_through_h5py(tmp_path, native):
    cols = foreign(native)
    write_mat73(tmp_path / "r.mat", {"Time": ORIGIN_S + native.t, "PED_FORCE": cols["PED_FORCE"],
                                     "rig": {"PED_POS": cols["PED_POS"],
                                             "RUD_POS": cols["RUD_POS"]},
                                     "PCU_XA": cols["PCU_XA"], "WOW": cols["WOW"],
                                     "maneuver": "pedal_release"})
    m = the_map(tmp_path, {"column": "Time", "unit": "s"},
                {"PED_POS": "rig.PED_POS", "RUD_POS": "RUD_POS"})
    rec = measured.read(tmp_path / "r.mat", channel_map=m, warn=False)
    same_as_native(native, rec)
    assert rec.ignored == ["WOW"]
    assert readers.read_table(tmp_path / "r.mat").metadata[0][1:] == ("maneuver",
                                                                      "pedal_release")


def test_mat_time_that_goes_back_names_the_sample(tmp_path):
    from scipy.io import savemat
    savemat(tmp_path / "r.mat", {"t_s": [0.0, 0.1, 0.05, 0.2], "pedal_pos_m": [0.0] * 4})
    with pytest.raises(InputError, match=r"r.mat: sample 3, column t_s: time 0.05 s does not "
                                         r"increase"):
        measured.read(tmp_path / "r.mat")


def test_a_file_that_is_not_mat_is_refused_in_one_line(tmp_path):
    p = tmp_path / "r.mat"
    p.write_bytes(b"not a mat file at all, just bytes" * 10)
    with pytest.raises(InputError, match="not a readable MATLAB file") as e:
        measured.read(p)
    assert "\n" not in str(e.value)


# ---------------------------------------------------------------------------------------------
# HDF5
def test_hdf5_datasets_by_path_and_a_table(tmp_path, native):
    import h5py
    cols = foreign(native)
    n = len(native.t)
    table = np.zeros(n, dtype=[("RUD_POS", float), ("PCU_XA", float), ("flag", "i4")])
    table["RUD_POS"], table["PCU_XA"] = cols["RUD_POS"], cols["PCU_XA"]
    with h5py.File(tmp_path / "r.h5", "w") as f:
        f.attrs["maneuver"] = "pedal_release"
        f.attrs["creator"] = "a data system"          # not metadata: ignored
        f.create_dataset("rig/time", data=ORIGIN_S + native.t)
        f.create_dataset("rig/analog/PED_FORCE", data=cols["PED_FORCE"])
        f.create_dataset("rig/analog/PED_POS", data=cols["PED_POS"][:, None])   # n x 1
        f.create_dataset("rig/slow", data=table)
        f.create_dataset("aircraft/MACH", data=cols["MACH"])
    m = the_map(tmp_path, {"column": "rig/time", "unit": "s"},
                {"PED_FORCE": "rig/analog/PED_FORCE", "PED_POS": "PED_POS",
                 "RUD_POS": "rig/slow/RUD_POS", "PCU_XA": "PCU_XA"})
    rec = measured.read(tmp_path / "r.h5", channel_map=m, warn=False)
    same_as_native(native, rec)
    assert rec.ignored == ["aircraft/MACH", "rig/slow/flag"]


def test_hdf5_groups_with_their_own_time_bases(tmp_path):
    import h5py
    t = np.arange(0, 1.0, 0.01)
    with h5py.File(tmp_path / "r.h5", "w") as f:
        f.create_dataset("fast/t_s", data=t)
        f.create_dataset("fast/pedal_force_N", data=np.sin(t))
        f.create_dataset("slow/t_s", data=t[::4])
        f.create_dataset("slow/rudder_deg", data=np.cos(t[::4]))
    d = measured.read(tmp_path / "r.h5", warn=False)
    np.testing.assert_array_equal(d.t, t)
    np.testing.assert_array_equal(d.valid["rudder_deg"], np.arange(len(t)) % 4 == 0)
    np.testing.assert_allclose(d["rudder_deg"][::4], np.cos(t[::4]))
    assert d.data_quality["rates_hz"] == {"pedal_force_N": 100.0, "rudder_deg": 25.0}


@pytest.mark.parametrize("mp,where,what", [
    ("time: {column: x/time, unit: s}\nchannels: {rudder_deg: {column: a/F, unit: deg}}\n",
     "map.yaml: time.column", "'x/time' is not in"),
    ("time: {column: time, unit: s}\nchannels: {pedal_force_N: {column: F, unit: N}}\n",
     "map.yaml: channels.pedal_force_N.column", "'F' names 2 columns"),
    ("time: {column: a/time, unit: s}\nchannels: {pedal_force_N: {column: a/F, unit: N},"
     " rudder_deg: {column: short, unit: deg}}\n", "r.h5: datasets, column short",
     "3 samples where its time base a/time has 5"),
])
def test_hdf5_rejections_name_file_and_column(tmp_path, mp, where, what):
    import h5py
    with h5py.File(tmp_path / "r.h5", "w") as f:
        for g in ("a", "b"):
            f.create_dataset(f"{g}/time", data=np.arange(5.0))
            f.create_dataset(f"{g}/F", data=np.arange(5.0))
        f.create_dataset("short", data=np.arange(3.0))
    (tmp_path / "map.yaml").write_text(mp)
    with pytest.raises(InputError) as e:
        measured.read(tmp_path / "r.h5", channel_map=tmp_path / "map.yaml")
    msg = str(e.value)
    assert where in msg and what in msg and "\n" not in msg, msg


# ---------------------------------------------------------------------------------------------
# MDF4
def write_mf4(path, native, comment=None):
    from asammdf import MDF, Signal
    cols = foreign(native)
    t = ORIGIN_S + native.t
    mdf = MDF(version="4.10")
    mdf.append([Signal(cols[n], t, name=n, unit=u) for n, u in
                (("PED_FORCE", "lbf"), ("PED_POS", "in"), ("PCU_XA", "mm"), ("MACH", ""))])
    mdf.append([Signal(cols["RUD_POS"][::2], t[::2], name="RUD_POS", unit="deg")])
    if comment:
        mdf.header.comment = comment
    mdf.save(path, overwrite=True)
    mdf.close()


def test_mdf4_two_time_bases_without_time_in_the_map(tmp_path, native):
    write_mf4(tmp_path / "r.mf4", native,
              "<HDcomment><TX>rig 2\nmaneuver: pedal_release</TX><common_properties>"
              '<e name="turbulence">off</e></common_properties></HDcomment>')
    rec = measured.read(tmp_path / "r.mf4", channel_map=the_map(tmp_path), warn=False)
    same_as_native(native, rec)
    assert rec.time_origin_s == pytest.approx(ORIGIN_S)
    assert rec.data_quality["rates_hz"]["rudder_deg"] == pytest.approx(100.0)
    np.testing.assert_array_equal(rec.valid["rudder_deg"], np.arange(len(rec.t)) % 2 == 0)
    assert np.isnan(rec["rudder_deg"][1::2]).all()        # between its samples: nothing made
    un = [g for g in rec.data_quality["gaps"] if g["kind"] == "unsampled"]
    assert un == [{"channel": "rudder_deg", "t0_s": 0.0, "t1_s": rec.t[-1],
                   "samples": len(rec.t) // 2, "kind": "unsampled"}]
    tb = readers.read_table(tmp_path / "r.mf4")
    assert sorted((k, v) for _, k, v in tb.metadata) == [("maneuver", "pedal_release"),
                                                         ("turbulence", "off")]


def test_mdf4_units_of_the_channels_serve_without_a_map(tmp_path, native):
    from asammdf import MDF, Signal
    t = np.arange(0.0, 1.0, 0.01)
    mdf = MDF(version="4.10")
    mdf.append([Signal(np.sin(t), t, name="pedal_force", unit="lbf"),
                Signal(np.cos(t), t, name="Rudder", unit="deg")])
    mdf.save(tmp_path / "n.mf4", overwrite=True)
    mdf.close()
    d = measured.read(tmp_path / "n.mf4", warn=False)
    np.testing.assert_allclose(d["pedal_force_N"], np.sin(t) * LBF)
    np.testing.assert_allclose(d["rudder_deg"], np.cos(t))


def test_a_file_that_is_not_mdf_is_refused_in_one_line(tmp_path):
    p = tmp_path / "r.mf4"
    p.write_bytes(b"\x00" * 100)
    with pytest.raises(InputError, match="not a readable MDF file") as e:
        measured.read(p)
    assert str(p) in str(e.value) and "\n" not in str(e.value)


def test_a_missing_file_is_refused(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        measured.read(tmp_path / "none.h5")


@pytest.mark.parametrize("stamps,origin", [
    (["09:41:07.500", "09:41:07.505", "09:41:07,510"], 9 * 3600 + 41 * 60 + 7.5),
    (["2024-05-02T09:41:07.5", "2024-05-02 09:41:07.505", "2024-05-02T09:41:07.51"],
     1714642867.5),
])
def test_clock_times_read_as_seconds_exactly(tmp_path, stamps, origin):
    p = tmp_path / "r.csv"
    p.write_text("Time;pedal_pos_m\n" + "".join(f"{s};{i},5\n" for i, s in enumerate(stamps)))
    d = measured.read(p, warn=False)
    np.testing.assert_array_equal(d.t, [0.0, 0.005, 0.01])
    assert d.time_origin_s == pytest.approx(origin, abs=1e-6)
    np.testing.assert_array_equal(d["pedal_pos_m"], [0.5, 1.5, 2.5])
    p.write_text("Time;pedal_pos_m\n09:41:07.5;0\n09:41:08;1\nlater;2\n")
    with pytest.raises(InputError, match=r"row 4, column Time: 'later' is not a time like"):
        measured.read(p)


def test_mdf4_master_that_goes_back_names_the_sample_and_the_group(tmp_path):
    from asammdf import MDF, Signal
    mdf = MDF(version="4.10")
    mdf.append([Signal(np.arange(4.0), np.array([0.0, 0.1, 0.1, 0.3]), name="pedal_pos_m")])
    mdf.save(tmp_path / "r.mf4", overwrite=True)
    mdf.close()
    with pytest.raises(InputError, match=r"r.mf4: sample 3, column master of group 0 "
                                         r"\(pedal_pos_m\): time 0.1 s does not increase"):
        measured.read(tmp_path / "r.mf4")


def test_mdf4_a_name_in_two_groups_is_named_by_its_group(tmp_path):
    from asammdf import MDF, Signal
    t = np.arange(0.0, 1.0, 0.01)
    mdf = MDF(version="4.10")
    mdf.append([Signal(t, t, name="pedal_pos_m"), Signal(t, t, name="RUD")])
    mdf.append([Signal(2 * t[::2], t[::2], name="RUD")])
    mdf.save(tmp_path / "r.mf4", overwrite=True)
    mdf.close()
    m = tmp_path / "m.yaml"
    m.write_text("channels: {rudder_deg: {column: RUD, unit: deg}}\n")
    with pytest.raises(InputError, match=r"m.yaml: channels.rudder_deg.column: 'RUD' names 2 "
                                         r"columns .*: RUD \(group 0\), RUD \(group 1\)"):
        measured.read(tmp_path / "r.mf4", channel_map=m)
    m.write_text("channels: {rudder_deg: {column: RUD (group 1), unit: deg}}\n")
    d = measured.read(tmp_path / "r.mf4", channel_map=m, warn=False)
    np.testing.assert_allclose(d["rudder_deg"][::2], 2 * t[::2])
    assert d.ignored == ["RUD (group 0)"]
