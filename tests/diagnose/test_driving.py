"""A record's baseline from its own timing and inputs (diagnose/driving.py): a release off the
schedule, the generic ground and flight rigs, dropouts and spikes, a slower channel, the
aileron; simulate --input; and, slow, the diagnoses these must give (issue 23 item 3)."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from .diagnose_helpers import client, hide_at  # noqa: F401 (fixture)
from yaw_drake import cli
from yaw_drake.diagnose import decide, driving
from yaw_drake.diagnose.evaluate import run_job
from yaw_drake.diagnose.fitting import Case
from yaw_drake.diagnose.residuals import Problem
from yaw_drake.diagnose.synth import synth
from yaw_drake.errors import InputError
from yaw_drake.model import measured

# a pedal release that is no named maneuver: 45 mm in 0.7 s, held, let go at 1.9 s
GROUND_SETS = ["pilot.times_s=[0.0, 0.7]", "pilot.positions_m=[0.0, 0.045]",
               "pilot.release_time_s=1.9"]


def relabel(path, maneuver="ground"):
    """The record ``path`` saying ``# maneuver: MANEUVER`` (as a user's rig record would)."""
    out = path.with_name(f"{path.stem}_{maneuver}.csv")
    out.write_text(path.read_text().replace("# maneuver: pedal_release", f"# maneuver: {maneuver}"))
    return out


def rewrite(path, out, nan=None, spike=None, every=None):
    """The CSV record ``path`` into ``out`` with the columns of ``nan`` = (t0, t1, columns) NaN
    over [t0, t1), one sample of ``spike`` = (t, column) at 1e308, and the columns of ``every``
    = (k, columns) kept on every k-th row only (empty fields: a slower channel)."""
    lines = path.read_text().splitlines()
    head = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
    names = lines[head].split(",")
    rows = []
    for k, ln in enumerate(lines[head + 1:]):
        f = ln.split(",")
        t = float(f[0])
        if nan and nan[0] <= t < nan[1]:
            for c in nan[2]:
                f[names.index(c)] = "nan"
        if spike and abs(t - spike[0]) < 1e-9:
            f[names.index(spike[1])] = "1e308"
        if every and k % every[0]:
            for c in every[1]:
                f[names.index(c)] = ""
        rows.append(",".join(f))
    out.write_text("\n".join(lines[:head + 1] + rows) + "\n")
    return out


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    d = tmp_path_factory.mktemp("driving")
    on, _ = synth("pedal_release", d / "on.csv", seed=0)
    late, _ = synth("pedal_release", d / "late.csv", seed=0, sets=["pilot.release_time_s=2.3"])
    ground, _ = synth("pedal_release", d / "g.csv", seed=0, sets=GROUND_SETS, duration_s=3.5)
    sweep, _ = synth("static_sweep", d / "sweep.csv", seed=0, duration_s=20.0)
    kick, _ = synth("kick_and_rest", d / "kick.csv", seed=0, duration_s=10.0)
    return {"on": on, "late": late, "ground": relabel(ground), "sweep": sweep, "kick": kick,
            "dir": d}


def baseline_excess(rec, drv):
    p = Problem.make(rec, drv, 0.02)
    out = run_job(Case(drv, p, tuple(p.channels)).job(()))
    return p.excess(p.residuals(out["y"])), p


def test_no_release_on_a_static_sweep_or_a_kick_and_rest_record(records):
    sweep = driving.drive(measured.read(records["sweep"], warn=False))
    assert sweep.timing["releases"] == [] and sweep.timing["release_s"] is None
    assert [round(r["t_s"]) for r in sweep.timing["reversals"]] == [15]
    kick = driving.drive(measured.read(records["kick"], warn=False))
    assert kick.timing["releases"] == [] and kick.input_channel == "pedal_force_N"
    holds = [(round(h["t0_s"], 2), round(h["t1_s"], 2)) for h in kick.timing["holds"]]
    assert holds == [(0.3, 1.5), (2.0, 10.0)]               # the schedule's 50 N, then feet off
    assert [(round(r["t_s"], 2), r["to"]) for r in kick.timing["reversals"]] == \
        [(1.5, "decreasing")]


def test_a_release_on_schedule_keeps_the_schedule(records):
    d = driving.drive(measured.read(records["on"], warn=False))
    assert d.mode == "commanded" and d.overrides == []       # the schedule's own run
    assert d.timing["release_s"] == 1.5 and d.timing["release_source"].startswith("schedule")
    assert abs(d.timing["releases"][0]["t_s"] - 1.5) < 1e-3


def test_a_release_later_than_the_schedule_is_the_record_s(records):
    rec = measured.read(records["late"], warn=False)
    d = driving.drive(rec)
    assert d.timing["release_source"] == "detected"
    assert d.timing["release_s"] == pytest.approx(2.3, abs=1e-3)
    assert d.mode == "commanded"
    assert d.overrides == [f"pilot.release_time_s={d.timing['release_s']!r}"]
    assert "release at 2.3000 s: detected; the schedule's 1.5 s not used" in d.note
    t = rec.t
    assert not d.masks["pedal_pos_m"][t < 2.3].any() and d.masks["pedal_pos_m"][t > 2.35].all()
    assert d.masks["pedal_force_N"][(t > 1.0) & (t < 2.25)].all()
    assert not d.masks["pedal_force_N"][t > 2.3].any()
    assert d.scenario().pilot.release_time_s == d.timing["release_s"]


def test_a_ground_record_is_driven_by_its_measured_pedal_alone(records):
    rec = measured.read(records["ground"], warn=False)
    d = driving.drive(rec)
    assert d.scenario_name == "ground" and d.mode == "measured"
    assert d.timing["release_s"] == pytest.approx(1.9, abs=1e-3)
    assert d.timing["schedule_release_s"] is None
    [h] = d.timing["holds"]
    assert h["t0_s"] == pytest.approx(0.7, abs=0.01) and h["t1_s"] < 1.9
    p = d.scenario().pilot
    assert p.release_time_s == d.timing["release_s"] and 3 <= len(p.times_s) <= 5
    assert p.positions_m[-1] == p.positions_m[-2]            # the hold is flat
    assert any(abs(k - 0.7) < 0.003 for k in p.times_s)      # the ramp's corner, not rounded
    assert "no schedule" in d.note and "pedal_release" in d.note
    th = decide.thresholds("ground", 3.5)      # its own entry, calibrated on relabelled records
    assert "calibrated (ground" in th.source and "pedal_release" in th.source
    assert "kick_and_rest" in decide.thresholds("flight", 10.0).source
    with pytest.raises(InputError, match="has none"):
        driving.drive(rec, "commanded")
    exc, _ = baseline_excess(rec, d)           # clean: within the ground entry's threshold
    assert exc < th.excess, exc / th.excess


def test_a_dropout_and_a_spike_are_left_out_and_bridged_for_driving_only(records):
    clean = measured.read(records["on"], warn=False)
    cols = list(clean.channels)
    path = rewrite(records["on"], records["dir"] / "drop.csv", nan=(0.8, 1.3, cols),
                   spike=(2.0, "rudder_deg"))
    rec = measured.read(path, warn=False)
    d, d0 = driving.drive(rec), driving.drive(clean)
    t = rec.t
    assert d.mode == d0.mode == "commanded" and d.overrides == d0.overrides
    gap = (t > 0.795) & (t < 1.3 + driving.SETTLE_S["ground"])
    for c in d.outputs:
        assert not d.masks[c][gap].any(), c                  # the gap and its settling time
        assert (d.masks[c][~gap] == (d0.masks[c][~gap] & rec.valid[c][~gap])).all(), c
    assert not d.masks["rudder_deg"][np.argmin(abs(t - 2.0))]
    assert d.masks["pcu_xa_m"][np.argmin(abs(t - 2.0))]
    assert [g["channel"] for g in d.timing["input_gaps"]] == ["pedal_pos_m", "pedal_force_N"]
    p, p0 = Problem.make(rec, d, 0.02), Problem.make(clean, d0, 0.02)
    for c in p.channels:
        assert p.sigma[c] == pytest.approx(p0.sigma[c], rel=0.1), c
        assert np.isfinite(p.y[c][p.masks[c]]).all()
    for c in ("rudder_deg", "pcu_xa_m", "pedal_force_N"):   # the pedal's is compared after
        assert p.spans[c] == pytest.approx(p0.spans[c], rel=0.05), c   # 1.5 s: 0.1 s less
    exc, _ = baseline_excess(rec, d)
    assert np.isfinite(exc)


def test_a_slower_force_channel_is_read_on_its_own_samples(records):
    path = rewrite(records["ground"], records["dir"] / "slow.csv",
                   every=(4, ["pedal_force_N", "pcu_xa_m"]))       # 50 Hz on 200 Hz rows
    rec = measured.read(path, warn=False)
    assert rec.valid["pedal_force_N"].sum() == math.ceil(len(rec.t) / 4)
    d = driving.drive(rec)
    r = d.timing["releases"][0]
    assert r["resolution_s"] > 0.005                 # no force sample on the fall ...
    assert d.timing["release_s"] == pytest.approx(1.9, abs=1e-3)     # ... placed by the pedal
    assert "placed by the pedal's fall" in d.timing["release_source"]
    assert d.timing["input_gaps"] == []              # its own spacing is no gap
    p = Problem.make(rec, d, 0.02)
    full = Problem.make(measured.read(records["ground"], warn=False),
                        driving.drive(measured.read(records["ground"], warn=False)), 0.02)
    assert p.sigma["pcu_xa_m"] == pytest.approx(full.sigma["pcu_xa_m"], rel=0.2)
    assert p.n("pcu_xa_m") < 0.3 * full.n("pcu_xa_m")


def _flight_record(flight_case="yaw_kick"):
    t = np.arange(0.0, 6.0, 0.01)
    rng = np.random.default_rng(0)
    force = np.interp(t, [0.0, 0.3, 1.5, 1.8], [0.0, 40.0, 40.0, 0.0])
    ail = np.interp(t, [0.0, 2.0, 2.5, 4.0, 4.5], [0.0, 0.0, 5.0, 5.0, 0.0])
    chans = {"pedal_force_N": force + rng.normal(0, 0.2, len(t)),
             "aileron_deg": ail + rng.normal(0, 0.02, len(t)),
             "rudder_deg": rng.normal(0, 0.1, len(t)), "yaw_rate_radps": rng.normal(0, 1e-3,
                                                                                      len(t))}
    return measured.MeasuredData("flight.csv", {"maneuver": "flight", "flight_case": flight_case},
                                 t, chans)


def test_a_flight_record_drives_the_aileron_where_the_rig_flies():
    d = driving.drive(_flight_record())
    assert d.scenario_name == "flight" and d.mode == "measured"
    assert d.input_channel == "pedal_force_N" and "aileron_deg" not in d.outputs
    sc = d.scenario()
    a = sc.aileron
    assert type(a).__name__ == "AileronProfile"
    assert max(a.angles_rad) == pytest.approx(math.radians(5.0), rel=0.02)
    assert min(abs(k - 2.5) for k in a.times_s) < 0.02 and len(a.times_s) <= 8
    assert sc.pilot.forces_N and max(sc.pilot.forces_N) == pytest.approx(40.0, rel=0.02)
    rev = [r for r in d.timing["reversals"] if r["channel"] == "aileron_deg"]
    assert [(round(r["t_s"], 1), r["to"]) for r in rev] == [(4.0, "decreasing")]
    g = driving.drive(_flight_record("ground"))
    assert not any(o.startswith("aileron=") for o in g.overrides)
    assert "aileron_deg measured, not driven: the rig does not fly" in g.note


def test_simulate_input_writes_the_model_on_the_record_s_times(records, tmp_path, capsys):
    out = tmp_path / "model.csv"
    assert cli.main(["simulate", "--input", str(records["on"]), "--out", str(out),
                     "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    rec = measured.read(records["on"], warn=False)
    back = measured.read(out, warn=False)
    assert np.array_equal(back.t, rec.t) and back.metadata["maneuver"] == "pedal_release"
    assert set(rec.channels) <= set(back.channels)
    assert summary["drive"]["mode"] == "commanded" and summary["scenario"] == \
        "pedal_release_one_third"
    for c, v in summary["compared"].items():
        assert v["rms_of_span"] < 0.05 and v["samples"] > 50, c
    d = driving.drive(rec)
    base = run_job(Case(d, Problem.make(rec, d), tuple(d.outputs)).job(()))
    for c in d.outputs:                       # exactly the baseline diagnose runs
        assert back[c] == pytest.approx(base["y"][c], abs=1e-9 * (np.ptp(base["y"][c]) + 1))


@pytest.mark.parametrize("argv,what", [
    (["pedal_release_one_third", "--input", "REC"], "give a scenario or --input, not both"),
    (["pedal_release_one_third", "--map", "m.yaml"], "only with --input FILE"),
    (["--input", "REC", "--out", "OUT/model.txt"], "a .csv or .parquet file, or a directory"),
    ([], "name a scenario"),
])
def test_simulate_input_refusals(records, tmp_path, capsys, argv, what):
    argv = [a.replace("REC", str(records["on"])).replace("OUT", str(tmp_path)) for a in argv]
    assert cli.main(["simulate", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert what in err and not list(tmp_path.iterdir())


# ---------------------------------------------------------------------------
# the diagnoses (slow): a late release, a ground rig, a dropout and a spike
def _diagnose(client, path):  # noqa: F811
    from yaw_drake.diagnose.workflow import Options, diagnose
    return diagnose([path], options=Options(client=client, progress=False, max_effects=1,
                                            nuisance_draws=2))


def _named(rep):
    assert rep["verdict"] == "named", (rep["verdict"], rep["gap_before"], rep["gap_after"])
    [e] = rep["missing_effects"]
    return e


@pytest.mark.slow
def test_a_late_release_is_diagnosed_as_the_one_on_schedule(tmp_path, client):  # noqa: F811
    key = "joint_friction@summing"
    hide, _ = hide_at("pedal_release", key, 5.0)
    on, _ = synth("pedal_release", tmp_path / "on.csv", hides=[hide], seed=11)
    late, _ = synth("pedal_release", tmp_path / "late.csv", hides=[hide], seed=11,
                    sets=["pilot.release_time_s=2.3"])
    a, b = _named(_diagnose(client, on)), _named(_diagnose(client, late))
    assert key in a["ambiguity_set"] and key in b["ambiguity_set"]
    assert b["key"] in a["ambiguity_set"]
    assert b["size"] == pytest.approx(a["size"], rel=0.2)


@pytest.mark.slow
def test_a_ground_rig_record_is_diagnosed(tmp_path, client):  # noqa: F811
    key = "rod_end_backlash@input"
    hide, placed = hide_at("pedal_release", key, 5.0)
    path, _ = synth("pedal_release", tmp_path / "g.csv", hides=[hide], seed=11, sets=GROUND_SETS,
                    duration_s=3.5)
    rep = _diagnose(client, relabel(path))
    e = _named(rep)
    assert key in e["ambiguity_set"]
    assert rep["files"][0]["input"]["timing"]["release_s"] == pytest.approx(1.9, abs=1e-3)
    est = e if e["key"] == key else next(x for x in e["alternatives"] if x["key"] == key)
    assert est["parameters"]["clearance_m"] == pytest.approx(placed.value("clearance_m"),
                                                             rel=0.25)


@pytest.mark.slow
def test_a_dropout_and_a_spike_leave_the_verdict_of_the_clean_record(tmp_path, client):  # noqa: F811
    key = "joint_friction@summing"
    hide, _ = hide_at("pedal_release", key, 5.0)
    clean, _ = synth("pedal_release", tmp_path / "clean.csv", hides=[hide], seed=11)
    rec = measured.read(clean, warn=False)
    damaged = rewrite(clean, tmp_path / "damaged.csv", nan=(0.8, 1.3, list(rec.channels)),
                      spike=(2.0, "rudder_deg"))
    a, b = _named(_diagnose(client, clean)), _named(_diagnose(client, damaged))
    assert key in b["ambiguity_set"] and set(b["ambiguity_set"]) == set(a["ambiguity_set"])
    rep_gaps = measured.read(damaged, warn=False).data_quality["gaps"]
    assert {g["kind"] for g in rep_gaps} == {"nan", "spike"}
    assert Path(damaged).is_file()


def test_a_slower_channel_s_residual_windows_are_read_on_its_own_samples():
    from yaw_drake.diagnose import residuals as R
    rng = np.random.default_rng(8)
    t = np.arange(0.0, 4.0, 0.005)
    own = np.zeros(len(t), bool)
    own[::4] = True                                         # 50 Hz on a 200 Hz base
    y = np.where(own, np.sin(t) + rng.normal(0, 0.01, len(t)) + np.where((t > 1) & (t < 2),
                                                                         0.2, 0.0), np.nan)
    p = R.Problem(t, ["c"], {"c": y}, {"c": own}, {"c": 0.01}, {"c": 2.0})
    p.scale_tol = p.bias_tol = 0.0
    [w] = R.windows(p, {"c": np.sin(t)}, 0.02)
    assert w["t0_s"] == pytest.approx(1.0, abs=0.1) and w["t1_s"] == pytest.approx(2.0, abs=0.1)
    assert w["rms"] == pytest.approx(0.2, rel=0.1)          # not diluted by the unsampled rows
    dense = R.Problem(t, ["c"], {"c": np.where(own, y, np.sin(t) + np.where((t > 1) & (t < 2),
                                                                            0.2, 0.0))},
                      {"c": np.ones(len(t), bool)}, {"c": 0.01}, {"c": 2.0})
    dense.scale_tol = dense.bias_tol = 0.0
    [wd] = R.windows(dense, {"c": np.sin(t)}, 0.02)
    assert w["energy"] == pytest.approx(wd["energy"], rel=0.15)   # per unit time alike
