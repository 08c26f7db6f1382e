"""The simplified-vs-full comparison table (studies/simplified.py): limits, zero references,
nested keys, and the kick figures on synthetic runs (the runs themselves are validate's)."""
import dataclasses as dc

import numpy as np
import pytest

from yaw_drake.studies.simplified import ch5_figures, compare, outside, rudder_difference


def test_compare_limits_and_nesting():
    full = {"kinematic_gradient_deg_per_in": 6.13, "static_sweep": {"breakout_force_N": 50.0},
            "pedal_release": {"one_third": {"overshoot_deg": 0.0, "steps": 300}}, "x": "text"}
    simp = {"kinematic_gradient_deg_per_in": 6.40, "static_sweep": {"breakout_force_N": 54.0},
            "pedal_release": {"one_third": {"overshoot_deg": 0.01, "steps": 200}}, "x": "other"}
    t = compare(full, simp)
    k = t["kinematic_gradient_deg_per_in"]
    assert k["limit_pct"] == 3.0 and not k["within"]                  # +4.4 % > 3 %
    assert k["difference_pct"] == pytest.approx(100 * 0.27 / 6.13)
    assert t["static_sweep"]["breakout_force_N"]["within"]            # +8 % < 10 %
    o = t["pedal_release"]["one_third"]
    assert o["overshoot_deg"]["difference_pct"] is None and o["overshoot_deg"]["within"]
    assert "steps" not in o and "x" not in t                          # costs and text left out
    assert outside(t) == ["kinematic_gradient_deg_per_in"]


@dc.dataclass
class _Res:
    t: np.ndarray
    signals: dict
    steps: int = 10
    derivative_evals: int = 100

    def __getitem__(self, k):
        return self.signals[k]


def _res(rudder, t):
    n = len(t)
    return _Res(t, {"rudder_deg": rudder, "yaw_rate_radps": 0.01 * rudder,
                    "ay_mps2": np.full(n, 0.5), "psi_rad": np.linspace(0, 0.1, n)})


def test_ch5_figures_and_difference():
    """The ch. 5 responses picked from a run_kick output, the three runs' costs summed, and the
    rudder difference between the plants at the full run's times."""
    t = np.linspace(0.0, 10.0, 1001)
    r = np.where(t > 5.0, 0.14, 0.0)
    out = {"responses": {"kick_objective_deg": 0.14, "kick_onset_s": 5.0, "peak_ay_cg_g": 1e-3,
                         "thesis": {"kick_objective_deg": 0.14}},
           "with_run": _res(r, t), "without_run": _res(0 * r, t),
           "step1_run": _Res(t, {}, steps=3, derivative_evals=7)}
    f = ch5_figures(out)
    assert f == {"kick_objective_deg": 0.14, "kick_onset_s": 5.0, "peak_ay_cg_g": 1e-3,
                 "steps": 23, "derivative_evals": 207}
    out["step1_run"] = None                                          # the closed loop: two runs
    assert ch5_figures(out)["derivative_evals"] == 200
    d = rudder_difference(_res(r, t), _res(r + 0.01, t))
    assert d["max_deg"] == pytest.approx(0.01) and d["rms_deg"] == pytest.approx(0.01)
    assert d["full_peak_deg"] == pytest.approx(0.14)


def test_simplified_validation_puts_the_ch5_kicks_side_by_side(monkeypatch, tmp_path):
    """``simplified_validation`` wired with stand-in runs: the ch. 5 responses of both
    scenarios on both plants in the table (a 50 % smaller kick is outside, a 5 % later onset
    inside), the full model's beside, the rudder difference of the with-runs; the plots written."""
    from yaw_drake.studies import simplified as sv
    t = np.linspace(0.0, 20.0, 201)
    sweep = _Res(t, {"pedal_pos_m": 0.001 * t, "rudder_deg": 0.2 * t, "pedal_force_N": t})
    ground_figs = {"kinematic_gradient_deg_per_in": 6.13, "kinematics": {},
                   "static_sweep": {"breakout_force_N": 53.6}, "pedal_release": {}}
    ground_runs = {"static_sweep": sweep, "static_sweep_friction": sweep,
                   "releases": {"one_third": sweep, "two_thirds": sweep}}
    monkeypatch.setattr(sv, "ground", lambda ov: (dict(ground_figs), dict(ground_runs)))
    monkeypatch.setattr(sv, "dutch_roll", lambda ov: {"yd_off": {"zeta": 0.033}})
    seen = []

    def fake_kick(name, ov):
        simp = sv.LIKE_FOR_LIKE in ov
        seen.append((name, simp))
        r = np.where(t > 9.0, 0.16, 0.0) * (0.5 if simp else 1.0)
        return {"responses": {"kick_objective_deg": 0.16 * (0.5 if simp else 1.0),
                              "kick_onset_s": 9.3 * (1.05 if simp else 1.0)},
                "with_run": _res(r, t), "without_run": _res(0 * r, t), "step1_run": None}
    monkeypatch.setattr(sv, "ch5_kick", fake_kick)
    monkeypatch.setattr(sv, "summing_gap", lambda res, at_s: {"after_s": at_s})
    full = dict(ground_figs, dutch_roll={"yd_off": {"zeta": 0.033}})
    out, runs = sv.simplified_validation(full, ground_runs, with_app_e=False)
    assert sorted(seen) == sorted([(n, s) for n in sv.CH5_SCENARIOS for s in (False, True)]
                                  + [(sv.SUMMING_RIGID_SCENARIO, s) for s in (False, True)])
    assert out["summing_gap"]["ch5_kick"]["full"] == {"after_s": 4.0}  # scenario's kick.after_s
    assert out["summing_clearance_rigid"]["comparison"]["kick_objective_deg"]["difference_pct"] \
        == pytest.approx(-50.0)
    for name in sv.CH5_SCENARIOS:
        row = out["comparison"][name]
        assert row["kick_objective_deg"]["difference_pct"] == pytest.approx(-50.0)
        assert row["kick_onset_s"]["within"] and not row["kick_objective_deg"]["within"]
        assert f"{name}.kick_objective_deg" in out["outside_limits"]
        assert out[f"{name}_full_model"]["kick_objective_deg"] == pytest.approx(0.16)
        assert out[f"{name}_rudder_difference"]["max_deg"] == pytest.approx(0.08)
        assert name in runs and f"full_{name}" in runs
    assert "kick_and_rest" not in out["comparison"]
    files = sv.write_simplified_outputs(ground_runs, runs, tmp_path)
    assert [f.name for f in map(__import__("pathlib").Path, files)] == ["simplified_vs_full.png"]
    assert (tmp_path / "simplified_vs_full.png").stat().st_size > 0


def test_summing_gap_on_both_plants():
    """The summing clearance's two sides in pedal-equivalent mm: the full model's torque tube
    where the run left it, the two-mass plant's dead-band output dz(x2) (0 inside the band)."""
    from yaw_drake.model.config import load_scenario
    from yaw_drake.model.build_simplified import two_mass_index
    from yaw_drake.studies.simplified import LIKE_FOR_LIKE, summing_gap
    t = np.linspace(0.0, 10.0, 11)
    sc = load_scenario("ch5_kick")
    g = sc.linkage.gains_per_pedal_m()
    full = _res(0 * t, t)
    full.scenario = sc
    full.signals.update({"q:aft_quadrant_pivot": np.full(11, 0.3e-3 * g["aft_quadrant_pivot"]),
                         "q:torque_tube_pivot": 0.6e-3 * g["torque_tube_pivot"] * (1 - t / 20)})
    f = summing_gap(full, 4.0)
    half = 0.5 * 2.6416e-4 / (g["aft_quadrant_pivot"] * sc.linkage.aft_rod_radius_m) * 1e3
    assert f["half_gap_pedal_mm"] == pytest.approx(half) and 0.3 < half < 0.4
    assert f["upstream_pedal_mm_after"] == pytest.approx(0.3)
    assert f["downstream_pedal_mm_after"] == pytest.approx(0.48)
    assert f["downstream_pedal_mm_end"] == pytest.approx(0.3)
    ssc = load_scenario("ch5_kick", overrides=[LIKE_FOR_LIKE])
    k = two_mass_index(ssc).kin
    simp = _res(0 * t, t)
    simp.scenario = ssc
    simp.signals["q:aft_mass"] = k.aft_per_pedal * np.where(t < 5, 0.3e-3, 0.5e-3)
    s = summing_gap(simp, 4.0)
    assert s["half_gap_pedal_mm"] == pytest.approx(half)             # the same clearance
    assert s["downstream_pedal_mm_after"] == 0.0                     # inside the band: centred
    assert s["downstream_pedal_mm_end"] == pytest.approx(0.5 - half)
