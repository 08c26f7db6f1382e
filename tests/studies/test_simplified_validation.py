"""The simplified-vs-full comparison table (studies/simplified.py): limits, zero references,
nested keys, and the kick figures on synthetic runs (the runs themselves are validate's)."""
import dataclasses as dc

import numpy as np
import pytest

from yaw_drake.studies.simplified import compare, kick_figures, outside, rudder_difference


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


def test_kick_figures_and_difference():
    t = np.linspace(0.0, 10.0, 1001)
    twin = _res(np.zeros_like(t), t)
    r = np.where(t > 5.0, 0.14, 0.0) + np.where(t < 1.0, 2.0, 0.0)   # the pedal's own 2 deg first
    k = kick_figures(_res(r, t), twin)
    assert k["kick_objective_deg"] == pytest.approx(0.14)            # only after the kick ends
    assert k["objective_in_rest_deg"] == pytest.approx(0.14)
    assert k["kick_time_s"] > 5.0 and k["rest_rudder_deg"] == pytest.approx(0.14)
    assert k["peak_rudder_deg"] == 2.0 and k["peak_ay_g"] == pytest.approx(0.5 / 9.80665)
    d = rudder_difference(_res(r, t), _res(r + 0.01, t))
    assert d["max_deg"] == pytest.approx(0.01) and d["rms_deg"] == pytest.approx(0.01)
