"""Driving the baseline from a record, residual statistics, windows, isolability arithmetic."""
import numpy as np
import pytest

from yaw_drake.model import measured
from yaw_drake.diagnose import driving, isolability, residuals as R
from yaw_drake.diagnose.synth import synth


def test_noise_sigma_and_simplify():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 2, 401)
    y = np.interp(t, [0, 0.5, 1.5, 2], [0, 1, 1, 0]) + rng.normal(0, 0.01, len(t))
    assert driving.noise_sigma(y) == pytest.approx(0.01, rel=0.15)
    idx = driving.simplify(t, np.interp(t, [0, 0.5, 1.5, 2], [0, 1, 1, 0]), 1e-6)
    assert list(t[idx]) == pytest.approx([0, 0.5, 1.5, 2])


def test_effective_sample_size_and_whiteness():
    rng = np.random.default_rng(1)
    w = rng.normal(size=4000)
    ar = np.zeros_like(w)
    for i in range(1, len(w)):
        ar[i] = 0.9 * ar[i - 1] + w[i]
    assert R.effective_sample_size(w) == pytest.approx(4000, rel=0.1)
    assert R.effective_sample_size(ar) == pytest.approx(4000 * 0.1 / 1.9, rel=0.25)
    assert R.whiteness(w)["white_at_5pct"] and not R.whiteness(ar)["white_at_5pct"]


def test_commanded_input_when_it_agrees_else_measured(tmp_path):
    path, _ = synth("pedal_release", tmp_path / "a.csv", seed=0)
    rec = measured.read(path)
    d = driving.drive(rec)
    assert d.mode == "commanded" and d.input_channel == "pedal_pos_m"
    # position forced until the release, compared after it; force compared before it
    assert (not d.masks["pedal_pos_m"][rec.t < 1.5].any()
            and d.masks["pedal_pos_m"][rec.t > 1.6].all())
    assert not d.masks["pedal_force_N"][rec.t > 1.5].any()
    # the rig leg's corners (0 s, 0.5 s) are left out
    assert not d.masks["rudder_deg"][np.abs(rec.t - 0.5) < 0.02].any()
    # the same test run later than commanded: the measured input drives
    text = path.read_text().splitlines()
    head = ([ln for ln in text if ln.startswith("#")]
            + [text[len([x for x in text if x.startswith("#")])]])
    rows = [ln.split(",") for ln in text[len(head):]]
    shifted = tmp_path / "b.csv"
    n = 40
    body = [",".join([r[0]] + rows[max(i - n, 0)][1:]) for i, r in enumerate(rows)]
    shifted.write_text("\n".join(head + body) + "\n")
    d2 = driving.drive(measured.read(shifted))
    assert d2.mode == "measured" and d2.knots >= 3
    assert any(o.startswith("pilot=!PedalPositionProfile") for o in d2.overrides)


def test_conditions_from_metadata():
    from yaw_drake.model.config import load_scenario
    sc = load_scenario("kick_and_rest")
    sets = driving.conditions(sc, {"yaw_damper": "off", "turbulence": "off"}, "x")
    assert sets == ["yaw_damper.enabled=false", "turbulence=!NoTurbulence {}"]
    assert driving.conditions(sc, {"yaw_damper": "on", "turbulence": "on"}, "x") == []


def _problem(t, y):
    masks = {"c": np.ones(len(t), bool)}
    return R.Problem(t, ["c"], {"c": y}, masks, {"c": 0.01}, {"c": 1.0})


def test_gap_windows_and_regimes():
    rng = np.random.default_rng(2)
    t = np.linspace(0, 4, 801)
    model = np.sin(t)
    y = model + rng.normal(0, 0.01, len(t)) + np.where((t > 1) & (t < 2), 0.2, 0.0)
    p = _problem(t, y)
    p.sigma["c"] = driving.noise_sigma(y)
    p.scale_tol = p.bias_tol = 0.0          # no sensor calibration here: the step as it is
    res = p.residuals({"c": model})
    assert p.raw_gap(res) > p.noise_floor() and p.gap(res) > 0.05
    wins = R.windows(p, {"c": model}, 0.02)
    assert len(wins) == 1 and wins[0]["t0_s"] == pytest.approx(1.0, abs=0.1)
    assert wins[0]["t1_s"] == pytest.approx(2.0, abs=0.1)
    reg = R.regimes(p, wins[0], {"c": model, "v:rudder_hinge": np.cos(t),
                                 "v:pedal_pivot": np.cos(t)})
    assert "at reversals" in reg["regime"] and reg["features"]["band"] == "quasi-static"
    assert p.gap(p.residuals({"c": y})) == 0.0      # the data itself: nothing left


def test_sensor_calibration_is_bounded():
    t = np.linspace(0, 1, 101)
    p = _problem(t, 1.03 * np.sin(6 * t) + 0.005)
    p.scale_tol, p.bias_tol = 0.05, 0.01
    a, b, r = p.calibrate("c", np.sin(6 * t))
    assert a == pytest.approx(0.03, abs=1e-6) and b == pytest.approx(0.005, abs=1e-6)
    p.scale_tol = 0.01                      # beyond the tolerance: left in the residual
    a, _, r = p.calibrate("c", np.sin(6 * t))
    assert a == pytest.approx(0.01) and np.abs(r).max() > 0.01


def test_isolability_arithmetic():
    a = np.array([1.0, 0.0, 0.0])
    b = np.array([2.0, 0.01, 0.0])
    c = np.array([0.0, 1.0, 1.0])
    assert isolability.remaining(a, b) < 1e-3 and isolability.remaining(a, c) == pytest.approx(1.0)
    groups = isolability._components(["a", "b", "c"], [["a", "b", 0.0]])
    assert sorted(map(sorted, groups)) == [["a", "b"], ["c"]]
