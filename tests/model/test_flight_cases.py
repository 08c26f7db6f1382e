"""A user's flight case in the model: a scenario's ``flight_case`` (and ``--set``) naming a
flight-case YAML file, a record's ``# flight_case: case.yaml`` beside it, and
``yaw-drake flight-case``."""
import json

import pytest
import yaml

from yaw_drake import cli
from yaw_drake.diagnose.driving import conditions
from yaw_drake.errors import InputError
from yaw_drake.model import measured
from yaw_drake.model.build import build
from yaw_drake.model.config import load_scenario
from yaw_drake.systems import flight_cases as fcs
from yaw_drake.systems.aircraft import lateral_modes


def yaw_kick_data(**derivative_factors):
    d = yaml.safe_load((fcs.CASES_DIR / "yaw_kick.yaml").read_text())
    d["name"] = "my_case"
    for name, k in derivative_factors.items():
        d["derivatives"][name]["value"] *= k
    return d


def write(path, data):
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def dutch_roll_wn(sc):
    model = build(sc, fused=False)
    return abs(lateral_modes(model.diagram.GetSubsystemByName("aircraft").A())["dutch_roll"])


def test_set_flight_case_file_is_the_built_aircraft(tmp_path):
    same = write(tmp_path / "same.yaml", yaw_kick_data())
    stiff = write(tmp_path / "stiff.yaml", yaw_kick_data(C_n_beta=2.0))
    base = load_scenario("rudder_doublet")
    assert base.flight_case == "yaw_kick"
    w0 = dutch_roll_wn(base)
    assert dutch_roll_wn(load_scenario("rudder_doublet", overrides=[f"flight_case={same}"])) \
        == pytest.approx(w0, rel=1e-8)
    sc = load_scenario("rudder_doublet", overrides=[f"flight_case={stiff}"])
    assert sc.flight_case == str(stiff)
    assert dutch_roll_wn(sc) > 1.2 * w0      # 2.21 -> 2.74 rad/s


def test_set_flight_case_errors_name_the_key_or_the_case_file(tmp_path):
    with pytest.raises(InputError, match="no flight-case file") as e:
        load_scenario("rudder_doublet", overrides=[f"flight_case={tmp_path / 'nope.yaml'}"])
    assert "scenario.flight_case" in e.value.where
    d = yaw_kick_data()
    d["mass"]["unit"] = "lbf"
    bad = write(tmp_path / "bad.yaml", d)
    with pytest.raises(InputError, match=r"unit 'lbf' is a .* not a \[mass\]") as e:
        load_scenario("rudder_doublet", overrides=[f"flight_case={bad}"])
    assert e.value.where.endswith(f"{bad}: mass.unit")


def record(folder, case_line, name="rec.csv"):
    path = folder / name
    path.write_text(f"# maneuver: rudder_doublet\n# flight_case: {case_line}\n"
                    "t_s,pedal_pos_m,rudder_deg\n0,0,0\n0.1,0.001,0.01\n0.2,0.002,0.02\n")
    return path


def test_record_names_a_case_file_beside_it(tmp_path, monkeypatch):
    data = tmp_path / "flight_07"
    data.mkdir()
    case = write(data / "case.yaml", yaw_kick_data(C_n_beta=2.0))
    rec_path = record(data, "case.yaml")
    monkeypatch.chdir(tmp_path)             # not the record's folder
    rec = measured.read(rec_path)
    assert rec.metadata["flight_case"] == str(case.resolve())
    sc = load_scenario("rudder_doublet")
    sets = conditions(sc, rec.metadata, str(rec_path))
    assert f"flight_case={case.resolve()}" in sets
    assert load_scenario("rudder_doublet", overrides=[f"flight_case={case.resolve()}"]) \
        .flight_case == str(case.resolve())


def test_a_map_names_a_case_file_beside_the_map(tmp_path, monkeypatch):
    """A channel map's metadata.flight_case is taken from the map's folder (the map and its
    case travel together), wherever the record and the working folder are."""
    maps, data = tmp_path / "maps", tmp_path / "runs"
    maps.mkdir()
    data.mkdir()
    case = write(maps / "case.yaml", yaw_kick_data(C_n_beta=2.0))
    (maps / "map.yaml").write_text("metadata: {flight_case: case.yaml}\nchannels: {}\n")
    rec_path = data / "rec.csv"
    rec_path.write_text("# maneuver: rudder_doublet\n"
                        "t_s,pedal_pos_m,rudder_deg\n0,0,0\n0.1,0.001,0.01\n0.2,0.002,0.02\n")
    monkeypatch.chdir(tmp_path)
    rec = measured.read(rec_path, channel_map=maps / "map.yaml")
    assert rec.metadata["flight_case"] == str(case.resolve())
    (maps / "case.yaml").unlink()
    with pytest.raises(InputError, match="no flight-case file 'case.yaml' .*folder of the file "
                                         "that names it") as e:
        measured.read(rec_path, channel_map=maps / "map.yaml")
    assert str(e.value.where).startswith(str(maps / "map.yaml"))


def test_record_case_errors(tmp_path):
    with pytest.raises(InputError, match="no flight-case file 'missing.yaml'") as e:
        measured.read(record(tmp_path, "missing.yaml"))
    assert e.value.where == f"{tmp_path / 'rec.csv'}: row 2"
    with pytest.raises(InputError, match=r"known: ground, cruise, yaw_kick, or a flight-case"):
        measured.read(record(tmp_path, "approach"))
    d = yaw_kick_data()
    d["derivatives"]["C_l_p"]["value"] = float("nan")     # YAML .nan
    write(tmp_path / "case.yaml", d)
    with pytest.raises(InputError, match=r"finite .*\(the flight case of .*rec.csv: row 2\)") as e:
        measured.read(record(tmp_path, "case.yaml"))
    assert e.value.where == f"{(tmp_path / 'case.yaml').resolve()}: derivatives.C_l_p.value"
    assert measured.read(record(tmp_path, "yaw_kick")).metadata["flight_case"] == "yaw_kick"


def test_cli_flight_case_json(tmp_path, capsys):
    path = write(tmp_path / "case.yaml", yaw_kick_data(C_n_beta=2.0))
    assert cli.main(["flight-case", str(path), "--json"]) == 0
    out, err = capsys.readouterr()
    s = json.loads(out)
    assert s["name"] == "my_case" and s["calibrated_airspeed_kt"] == pytest.approx(275.0)
    dr = s["modes"]["dutch_roll"]
    assert dr["natural_frequency_rad_per_s"] == pytest.approx(2.739, abs=2e-3)
    assert dr["natural_frequency_hz"] == pytest.approx(dr["natural_frequency_rad_per_s"]
                                                       / 6.283185307179586)
    assert 0 < dr["damping_ratio"] < 1 and s["modes"]["roll"]["time_constant_s"] > 0
    assert "Dutch roll: natural frequency 2.739 rad/s (0.436 Hz)" in err


def test_cli_flight_case_refusals(tmp_path, capsys):
    d = yaw_kick_data()
    d["inertia"]["Izz"]["unit"] = "slug"
    path = write(tmp_path / "case.yaml", d)
    assert cli.main(["flight-case", str(path), "--json"]) == 2
    out, err = capsys.readouterr()
    assert f"{path}: inertia.Izz.unit" in json.loads(out)["error"]
    assert err.strip().splitlines()[-1].startswith(f"error: {path}: inertia.Izz.unit")
    assert cli.main(["flight-case", "cruise", "--set", "mass=1"]) == 2
    assert "does not take --set" in capsys.readouterr().err
