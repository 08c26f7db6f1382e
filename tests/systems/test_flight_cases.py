"""Flight-case files (systems/flight_cases.py, read through aircraft.flight_case): the built-in
cases carry the numbers the model was validated with, any pint unit gives the same SI case,
every bad file is refused naming the file and the key, loading logs the lateral modes once."""
import copy
import dataclasses as dc
import logging
import math
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from yaw_drake.errors import InputError
from yaw_drake.systems import flight_cases as fcs
from yaw_drake.systems.aircraft import (case_summary, dimensional_matrices, flight_case,
                                        lateral_modes, make_aircraft)
from yaw_drake.systems.flight_cases import (FlightCase, FlightCondition, StabilityDerivatives,
                                            known_cases, tas_from_cas)

# The numbers the two cases had when they were written in code (before the YAML files):
# cruise App. E.2 and the derivatives back-computed from the thesis' A, B; yaw_kick 275 KCAS at
# 15,000 ft with the cruise mass, geometry and derivatives.
OLD_DERIVATIVES = dict(C_y_beta=-1.169, C_y_p=0.0, C_y_r=1.857, C_y_da=0.03649, C_y_dr=0.2714,
                       C_l_beta=-0.1435, C_l_p=-0.6097, C_l_r=0.6760, C_l_da=0.1094,
                       C_l_dr=0.04427, C_n_beta=0.07079, C_n_p=-0.2109, C_n_r=-0.1871,
                       C_n_da=0.002531, C_n_dr=-0.1032)
OLD_CRUISE = dict(altitude_m=11278.0, true_airspeed_m_per_s=218.1, density_kg_per_m3=0.0,
                  mass_kg=15321.9, Ixx_kg_m2=9.0e4, Izz_kg_m2=3.0e5, Ixz_kg_m2=0.0,
                  wing_area_m2=48.31, span_m=19.61, theta0_rad=0.0,
                  sensor_station_m=[8.0, 0.0, -0.5])
OLD_KNOT, OLD_FOOT = 0.514444444, 0.3048      # the constants the old code converted with
OLD_YAW_KICK = dict(OLD_CRUISE, altitude_m=15000.0 * OLD_FOOT,
                    true_airspeed_m_per_s=tas_from_cas(275.0 * OLD_KNOT, 15000.0 * OLD_FOOT))


def old_case(name):
    cond = OLD_CRUISE if name == "cruise" else OLD_YAW_KICK
    return FlightCase(name, "", FlightCondition(**cond), StabilityDerivatives(**OLD_DERIVATIVES))


def write_case(folder, data, name="case.yaml"):
    path = folder / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def cruise_data():
    return yaml.safe_load((fcs.CASES_DIR / "cruise.yaml").read_text())


def test_built_in_cases_are_the_package_files():
    assert known_cases() == ["cruise", "yaw_kick"]
    assert flight_case("cruise").file == str((fcs.CASES_DIR / "cruise.yaml").resolve())


@pytest.mark.parametrize("name", ["cruise", "yaw_kick"])
def test_built_in_cases_equal_the_old_hard_coded_numbers(name):
    new, old = flight_case(name), old_case(name)
    for f in dc.fields(FlightCondition):
        # pint's knot (1852/3600 m/s) is exact, the old constant stopped at 9 digits: 9e-10
        assert getattr(new.condition, f.name) == pytest.approx(
            getattr(old.condition, f.name), rel=2e-9, abs=1e-12), f.name
    assert dc.asdict(new.derivatives) == OLD_DERIVATIVES
    m_new = lateral_modes(dimensional_matrices(new)[0])
    m_old = lateral_modes(dimensional_matrices(old)[0])
    for k in ("spiral", "roll", "dutch_roll"):
        assert m_new[k] == pytest.approx(m_old[k], rel=1e-8), k
    assert abs(m_new["heading"]) < 1e-9
    assert new.sources["derivatives.C_n_beta"].endswith("solved: N_beta = 1.852 1/s^2 "
                                                        "(illegible)")


def test_yaw_kick_tas_as_the_thesis_states():
    fc = flight_case("yaw_kick").condition
    assert fc.true_airspeed_m_per_s == pytest.approx(175.6, abs=0.05)   # sec. 5.2.2: 341 KTAS
    s = case_summary(flight_case("yaw_kick"))
    assert s["calibrated_airspeed_kt"] == pytest.approx(275.0, rel=1e-6)   # the inverse
    assert s["mach"] == pytest.approx(0.545, abs=0.001)


def test_each_call_returns_a_fresh_copy():
    a = flight_case("cruise")
    a.condition.sensor_station_m[0] = 99.0
    a.derivatives.C_n_beta = 1.0
    b = flight_case("cruise")
    assert b.condition.sensor_station_m[0] == 8.0 and b.derivatives.C_n_beta == 0.07079


def imperial(data):
    """The cruise mapping in other units: kt, ft, lb, slug ft^2, ft^2, in, deg, per deg."""
    d = copy.deepcopy(data)
    d["airspeed"].update(value=218.1 / (1852 / 3600), unit="kt")
    d["altitude"].update(value=11278.0 / 0.3048, unit="ft")
    d["mass"].update(value=15321.9 / 0.45359237, unit="lb")
    d["pitch_attitude"].update(value=0.0, unit="deg")
    slug_ft2 = 14.593902937206364 * 0.3048 ** 2
    for k in ("Ixx", "Izz", "Ixz"):
        d["inertia"][k].update(value=d["inertia"][k]["value"] / slug_ft2, unit="slug ft^2")
    d["geometry"]["wing_area"].update(value=48.31 / 0.3048 ** 2, unit="ft^2")
    d["geometry"]["span"].update(value=19.61 / 0.3048, unit="ft")
    d["geometry"]["sensor_station"].update(value=[v / 0.0254 for v in (8.0, 0.0, -0.5)],
                                           unit="in")
    for q in d["derivatives"].values():
        q.update(value=q["value"] * math.pi / 180.0, unit="1/deg")
    return d


def test_other_units_give_the_same_si_case(tmp_path):
    si = flight_case(str(write_case(tmp_path, cruise_data(), "si.yaml")))
    imp = flight_case(str(write_case(tmp_path, imperial(cruise_data()), "imperial.yaml")))
    for f in dc.fields(FlightCondition):
        assert getattr(imp.condition, f.name) == pytest.approx(
            getattr(si.condition, f.name), rel=1e-12, abs=1e-12), f.name
    for f in dc.fields(StabilityDerivatives):
        assert getattr(imp.derivatives, f.name) == pytest.approx(
            getattr(si.derivatives, f.name), rel=1e-12, abs=1e-15), f.name
    np.testing.assert_allclose(dimensional_matrices(imp)[0], dimensional_matrices(si)[0],
                               rtol=1e-10, atol=1e-12)


def test_equivalent_airspeed_and_given_density(tmp_path):
    d = cruise_data()
    d["airspeed"] = {"kind": "EAS", "value": 200.0, "unit": "kt", "source": "test"}
    d["density"] = {"value": 0.40, "unit": "kg/m^3", "source": "test: a warm day"}
    fc = flight_case(str(write_case(tmp_path, d))).condition
    assert fc.density() == 0.40
    assert fc.true_airspeed_m_per_s == pytest.approx(200.0 * 1852 / 3600 * math.sqrt(1.225 / 0.4),
                                                     rel=1e-4)
    assert fc.dynamic_pressure() == pytest.approx(0.5 * 1.225 * (200 * 1852 / 3600) ** 2,
                                                  rel=1e-4)


def test_optional_keys_default_to_isa_level_flight_and_the_cg(tmp_path):
    d = cruise_data()
    del d["pitch_attitude"], d["geometry"]["sensor_station"]
    fc = flight_case(str(write_case(tmp_path, d))).condition
    assert fc.theta0_rad == 0.0 and fc.density_kg_per_m3 == 0.0
    assert fc.sensor_station_m == [0.0, 0.0, 0.0]


def _set(d, path, value):
    *head, last = path.split(".")
    for k in head:
        d = d[k]
    if value is _DEL:
        del d[last]
    else:
        d[last] = value


_DEL = object()
BAD = [  # (key path to change, new value, key path the error names, words of the message)
    ("speed", {"value": 1}, "speed", "unknown key"),
    ("inertia.Iyy", {"value": 1, "unit": "kg*m^2", "source": "x"}, "inertia.Iyy",
     "unknown key"),
    ("derivatives.C_n_betta", {"value": 1, "unit": "1/rad", "source": "x"},
     "derivatives.C_n_betta", "did you mean 'C_n_beta'"),
    ("mass.uncertainty", 0.1, "mass.uncertainty", "unknown key"),
    ("mass", _DEL, "", "missing key: mass"),
    ("derivatives.C_l_p", _DEL, "derivatives", "missing key: C_l_p"),
    ("derivatives.C_l_p.source", _DEL, "derivatives.C_l_p", "missing key: source"),
    ("airspeed.kind", _DEL, "airspeed", "missing key: kind"),
    ("mass.unit", "lbf", "mass.unit", "not a [mass]"),
    ("altitude.unit", "s", "altitude.unit", "not a [length]"),
    ("inertia.Ixx.unit", "kg*m", "inertia.Ixx.unit", "expected something like kg*m^2"),
    ("derivatives.C_n_beta.unit", "deg", "derivatives.C_n_beta.unit", "written 1/deg"),
    ("derivatives.C_n_beta.unit", "1/s", "derivatives.C_n_beta.unit", "not a"),
    ("pitch_attitude.unit", "1/deg", "pitch_attitude.unit", "an angle"),
    ("airspeed.unit", "furlong/fortnite", "airspeed.unit", "unknown unit"),
    ("derivatives.C_y_r.value", float("nan"), "derivatives.C_y_r.value", "finite"),
    ("mass.value", float("inf"), "mass.value", "finite"),
    ("mass.value", "heavy", "mass.value", "expected a number"),
    ("mass.value", True, "mass.value", "expected a number"),
    ("mass.value", -1.0, "mass.value", "must be > 0"),
    ("geometry.span.value", 0.0, "geometry.span.value", "must be > 0"),
    ("inertia.Ixz.value", 2.0e5, "inertia.Ixz.value", "Ixz^2 must be < Ixx * Izz"),
    ("altitude.value", 30000.0, "altitude.value", "outside the ISA"),
    ("airspeed.value", 400.0, "airspeed.value", "supersonic"),
    ("airspeed.kind", "IAS", "airspeed.kind", "expected one of TAS, CAS, EAS"),
    ("geometry.sensor_station.value", [1.0, 2.0], "geometry.sensor_station.value",
     "list of 3 numbers"),
    ("geometry.sensor_station.value", [1.0, None, 2.0], "geometry.sensor_station.value[1]",
     "expected a number"),
    ("derivatives.C_n_r.source", "  ", "derivatives.C_n_r.source", "where the value comes"),
    ("derivatives.C_n_r", 0.1, "derivatives.C_n_r", "expected a mapping"),
    ("name", "my case", "name", "letters, digits"),
    ("description", 3, "description", "expected text"),
]


@pytest.mark.parametrize("change,value,key,words", BAD, ids=[f"{b[0]}={b[1]!r}" for b in BAD])
def test_bad_file_names_the_file_and_the_key(tmp_path, change, value, key, words):
    d = cruise_data()
    _set(d, change, value)
    path = write_case(tmp_path, d)
    with pytest.raises(InputError) as e:
        flight_case(str(path))
    assert e.value.where == (f"{path}: {key}" if key else str(path))
    assert words in e.value.what


@pytest.mark.parametrize("text,words", [("name: [unclosed", "not valid YAML at line 1"),
                                        ("- 1\n- 2\n", "expected a mapping"),
                                        ("", "expected a mapping")])
def test_a_file_that_is_no_case_mapping(tmp_path, text, words):
    path = tmp_path / "case.yaml"
    path.write_text(text)
    with pytest.raises(InputError, match=words) as e:
        flight_case(str(path))
    assert e.value.where == str(path)


def test_missing_file_and_unknown_name_name_where(tmp_path):
    with pytest.raises(InputError, match="no flight-case file") as e:
        flight_case(str(tmp_path / "nope.yaml"), where="scenario.flight_case")
    assert e.value.where == "scenario.flight_case"
    with pytest.raises(InputError, match="known: cruise, yaw_kick, or the path"):
        flight_case("approach")


def test_loading_logs_the_modes_once_per_file(tmp_path, caplog):
    path = write_case(tmp_path, cruise_data())
    with caplog.at_level(logging.INFO, logger="yaw_drake"):
        case = flight_case(str(path))
        flight_case(str(path))
    text = "\n".join(r.getMessage() for r in caplog.records if r.name.startswith("yaw_drake"))
    assert text.count("Dutch roll") == 1 and str(path) in text
    dr = lateral_modes(dimensional_matrices(case)[0])["dutch_roll"]
    wn, zeta = abs(dr), -dr.real / abs(dr)
    assert f"natural frequency {wn:.3f} rad/s ({wn / (2 * math.pi):.3f} Hz)" in text
    assert f"damping ratio {zeta:.3f}, period {2 * math.pi / dr.imag:.2f} s" in text
    assert wn == pytest.approx(1.7628, rel=0.01) and zeta == pytest.approx(0.033, rel=0.03)
    roll = lateral_modes(dimensional_matrices(case)[0])["roll"]
    assert f"roll mode: time constant {-1 / roll:.3f} s" in text
    assert "spiral mode: divergent, time to double" in text   # the thesis' unstable spiral
    caplog.clear()
    d = cruise_data()
    d["mass"]["value"] = 20000.0                  # the file changes: read and told again
    path.write_text(yaml.safe_dump(d))
    os.utime(path, ns=(1, 1))
    with caplog.at_level(logging.INFO, logger="yaw_drake"):
        assert flight_case(str(path)).condition.mass_kg == 20000.0
    assert sum("Dutch roll" in r.getMessage() for r in caplog.records) == 1


def test_summary_modes_equal_lateral_modes():
    case = flight_case("yaw_kick")
    s = case_summary(case)
    m = lateral_modes(dimensional_matrices(case)[0])
    dr = s["modes"]["dutch_roll"]
    assert dr["natural_frequency_rad_per_s"] == pytest.approx(abs(m["dutch_roll"]), rel=1e-12)
    assert dr["natural_frequency_hz"] == pytest.approx(abs(m["dutch_roll"]) / 2 / math.pi)
    assert s["modes"]["roll"]["time_constant_s"] == pytest.approx(-1 / m["roll"])
    assert s["modes"]["spiral"]["time_constant_s"] is None            # divergent spiral
    assert s["modes"]["spiral"]["time_to_double_s"] == pytest.approx(math.log(2) / m["spiral"])
    assert s["sign_rules_broken"] == []


def test_broken_sign_rule_is_warned_at_load_and_refused_at_build(tmp_path, caplog):
    d = cruise_data()
    d["derivatives"]["C_n_beta"]["value"] = -0.05
    path = write_case(tmp_path, d)
    with caplog.at_level(logging.INFO, logger="yaw_drake"):
        case = flight_case(str(path))
    assert any(r.levelno == logging.WARNING and "C_n_beta must be > 0" in r.getMessage()
               for r in caplog.records)
    assert case_summary(case)["sign_rules_broken"] == ["C_n_beta must be > 0 (weathercock "
                                                       "stability)"]
    with pytest.raises(InputError, match="weathercock"):
        make_aircraft(str(path))


def test_doubled_weathercock_raises_the_dutch_roll_frequency(tmp_path):
    d = cruise_data()
    d["derivatives"]["C_n_beta"]["value"] *= 2
    stiff = make_aircraft(str(write_case(tmp_path, d)))
    base = make_aircraft("cruise")
    w = [abs(lateral_modes(s.A())["dutch_roll"]) for s in (base, stiff)]
    assert w[1] > 1.2 * w[0]     # 1.76 -> 2.20 rad/s (less than sqrt 2: the dihedral couples)


def test_the_documented_example_reads_and_prints_what_the_page_says(tmp_path, caplog):
    """docs/flight-cases.md: its example case (imperial units, per-degree derivatives) loads,
    and loading it logs the lines the page shows."""
    page = (Path(__file__).resolve().parents[2] / "docs/flight-cases.md").read_text()
    blocks = page.split("```")
    example = next(b[len("yaml\n"):] for b in blocks[1::2] if b.startswith("yaml\nname:"))
    shown = next(b.strip("\n") for b in blocks[1::2] if b.startswith("\nflight case "))
    path = tmp_path / "my_jet.yaml"
    path.write_text(example)
    with caplog.at_level(logging.INFO, logger="yaw_drake"):
        case = flight_case(str(path))
    logged = "\n".join(r.getMessage() for r in caplog.records if r.name.startswith("yaw_drake"))
    assert logged == shown.replace("/data/flight_07/my_jet.yaml", str(path))
    assert case.condition.mass_kg == pytest.approx(36000 * 0.45359237, rel=1e-12)
    assert case.derivatives.C_n_beta == pytest.approx(0.0021 * 180 / math.pi, rel=1e-12)
