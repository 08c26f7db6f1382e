"""Every refusal of docs/measured-data.md's table "What is refused": the bad file (or map) given
to ``diagnose``, exit 2, the last stderr line naming the file and, where the table says, the
row or sample and the column or channel; no traceback; nothing left under --out. The table in
the doc and the cases here are the same list (a row without a case, or a case without a row,
fails)."""
import re
from pathlib import Path

import numpy as np
import pytest

from yaw_drake import cli

DOC = Path(__file__).resolve().parents[2] / "docs/measured-data.md"
HEAD = "# maneuver: pedal_release\n# flight_case: ground\n"
ROWS = "".join(f"{0.01 * i:.2f},{0.001 * i:.4f},{0.1 * i:.2f}\n" for i in range(12))
GOOD = HEAD + "t_s,pedal_pos_m,rudder_deg\n" + ROWS
FOREIGN = "Time;PED_POS;RUD\n" + "".join(f"{1000 + 10 * i};{0.04 * i:.3f};{0.1 * i:.2f}\n"
                                          for i in range(12))
MAP = ("time: {column: Time, unit: ms}\n"
       "channels:\n  pedal_pos_m: {column: PED_POS, unit: in}\n"
       "  rudder_deg: {column: RUD, unit: deg}\n"
       "metadata: {maneuver: pedal_release, flight_case: ground}\n")


def _csv(text, name="rec.csv"):
    return lambda d: ([_write(d / name, text)], [])


def _mapped(map_text, data=FOREIGN, name="rec.csv"):
    def make(d):
        return [_write(d / name, data)], ["--map", str(_write(d / "map.yaml", map_text))]
    return make


def _write(path, text):
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def _parquet_text_column(d):
    import pyarrow as pa
    import pyarrow.parquet as pq
    p = d / "rec.parquet"
    pq.write_table(pa.table({"t_s": np.arange(12) * 0.01, "pedal_pos_m": np.zeros(12),
                             "rudder_deg": ["x"] * 12}).replace_schema_metadata(
        {"maneuver": "pedal_release", "flight_case": "ground"}), p)
    return [p], []


def _mat_missing_variable(d):
    from scipy.io import savemat
    p = d / "rec.mat"
    savemat(p, {"Time": np.arange(12.0) * 10 + 1000, "PED_POS": np.zeros(12)})
    return [p], ["--map", str(_write(d / "map.yaml", MAP))]


def _h5_missing_dataset(d):
    import h5py
    p = d / "rec.h5"
    with h5py.File(p, "w") as f:
        f["rig/Time"] = np.arange(12.0) * 10 + 1000
        f["rig/PED_POS"] = np.zeros(12)
        f["rig/RUD"] = np.zeros(12)
    m = MAP.replace("column: Time", "column: rig/Time").replace("column: RUD,",
                                                                   "column: rig/RUDDER,")
    return [p], ["--map", str(_write(d / "map.yaml", m))]


def _mf4_missing_channel(d):
    from asammdf import MDF, Signal
    p = d / "rec.mf4"
    t = 3600.0 + np.arange(12) * 0.01
    mdf = MDF(version="4.10")
    mdf.append([Signal(np.zeros(12), t, name="PED_POS"), Signal(np.zeros(12), t, name="RUD")])
    mdf.save(p, overwrite=True)
    mdf.close()
    m = MAP.replace("time: {column: Time, unit: ms}\n", "").replace("column: PED_POS",
                                                                    "column: PEDAL")
    return [p], ["--map", str(_write(d / "map.yaml", m))]


# id -> (how to make the bad input, what the last stderr line holds besides the file's name)
CASES = {
    "text_in_number": (_csv(GOOD.replace("0.05,0.0050", "0.05,zero")),
                       "row 9, column pedal_pos_m: 'zero' is not a number"),
    "truncated_row": (_csv(GOOD.replace("0.05,0.0050,0.50", "0.05,0.0050")),
                      "row 9: 2 fields where the header has 3"),
    "time_repeated": (_csv(GOOD.replace("0.05,", "0.04,")),
                      "row 9, column t_s: time 0.04 s does not increase"),
    "time_backwards": (_csv(GOOD.replace("0.05,", "0.03,")),
                       "row 9, column t_s: time 0.03 s does not increase"),
    "no_time_column": (_csv(HEAD + "pedal_pos_m,rudder_deg\n0,0\n1,1\n"),
                       "column t_s: missing required column t_s"),
    "delimiter_not_found": (_csv(GOOD.replace(",", ":")), "the header is one column"),
    "no_input_channel": (_csv(GOOD.replace("pedal_pos_m", "pcu_xa_m")), "no input channel"),
    "input_all_missing": (_csv(re.sub(r"^([0-9.]+),[0-9.]+,", r"\1,,", GOOD, flags=re.M)),
                          "pedal_pos_m (pedal_pos_m): fewer than 2 valid samples"),
    "unknown_metadata_key": (_csv("# effect: backlash\n" + GOOD),
                             "row 1: unknown metadata key 'effect'"),
    "unknown_maneuver": (_csv(GOOD.replace("pedal_release", "barrel_roll")),
                         "row 1: unknown maneuver 'barrel_roll'"),
    "metadata_after_header": (_csv(GOOD.replace("0.05,", "# source: x\n0.05,", 1)),
                              "row 9: metadata line after the header"),
    "empty_file": (_csv(""), "empty file"),
    "flight_case_file_missing": (_csv(GOOD.replace("flight_case: ground",
                                                   "flight_case: my_jet.yaml")),
                                 "row 2: no flight-case file 'my_jet.yaml'"),
    "wrong_dimension": (_csv(GOOD.replace("rudder_deg", "rudder_m")),
                        "row 3, column rudder_m: rudder is an angle, not a length"),
    "signal_twice": (_csv(HEAD + "t_s,pedal_pos_m,rudder_deg,rudder_rad\n0,0,0,0\n1,1,1,1\n"),
                     "column rudder_rad: the same signal as column rudder_deg"),
    "too_few_samples": (_csv(HEAD + "t_s,pedal_pos_m,rudder_deg\n0,0,0\n"),
                        "too few data rows"),
    "binary_not_text": (_csv(b"PK\x03\x04\x00\x00binary", "rec.xlsx"), "not a text file"),
    "parquet_text_column": (_parquet_text_column, "column rudder_deg"),
    "mat_variable_missing": (_mat_missing_variable, "RUD"),
    "hdf5_dataset_missing": (_h5_missing_dataset, "rig/RUDDER"),
    "mdf4_channel_missing": (_mf4_missing_channel, "PEDAL"),
    "map_unknown_key": (_mapped(MAP + "units: {}\n"), "map.yaml"),
    "map_unknown_channel": (_mapped(MAP.replace("rudder_deg:", "rudder_angle_deg:")),
                            "channels.rudder_angle_deg"),
    "map_column_not_in_file": (_mapped(MAP.replace("column: RUD,", "column: RUDDER,")),
                               "RUDDER"),
    "map_unknown_unit": (_mapped(MAP.replace("unit: in", "unit: inches_of_rod")),
                         "channels.pedal_pos_m.unit"),
    "map_wrong_dimension": (_mapped(MAP.replace("unit: in", "unit: lbf")),
                            "channels.pedal_pos_m.unit"),
    "map_zero_scale": (_mapped(MAP.replace("unit: in}", "unit: in, scale: 0}")),
                       "channels.pedal_pos_m.scale"),
}


def doc_rows() -> dict:
    """id -> the row's message column, from the doc's table of refusals."""
    text = DOC.read_text()
    part = text.split("## What is refused", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in part.splitlines():
        m = re.match(r"\|\s*`([a-z0-9_]+)`\s*\|(.*)\|\s*(\d)\s*\|(.*)\|\s*$", line)
        if m:
            rows[m.group(1)] = (int(m.group(3)), m.group(4).strip())
    return rows


def test_the_doc_table_and_the_cases_are_one_list():
    rows = doc_rows()
    assert sorted(rows) == sorted(CASES)
    assert all(code == 2 for code, _ in rows.values())


@pytest.mark.parametrize("case", sorted(CASES))
def test_refused_exit_2_one_line_naming_where_nothing_written(case, tmp_path, capsys):
    make, needle = CASES[case]
    files, extra = make(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    out = tmp_path / "out"
    rc = cli.main(["diagnose", *map(str, files), *extra, "--out", str(out), "--workers", "0"])
    err = capsys.readouterr().err
    last = err.strip().splitlines()[-1]
    assert rc == 2, err
    assert "Traceback" not in err
    named = "map.yaml" if case.startswith("map_") else files[0].name   # the faulty file
    assert last.startswith("error: ") and needle in last and named in last, last
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == before
    assert needle_in_doc(case, last)


def needle_in_doc(case, message) -> bool:
    """The doc's message for ``case`` is the message printed (its text, `...` for the file)."""
    shown = doc_rows()[case][1].strip("`")
    parts = [p for p in re.split(r"\.\.\.|FILE", shown) if p.strip()]
    return all(p.strip() in message for p in parts)
