"""The DOE's run-level helpers on the simplified plant (``plant: !TwoMassLinkage``): the finite
check on its coordinates, the energy breakdown on its masses (``doe.energy``), and the responses
that read them."""
import dataclasses as dc

import numpy as np
import pytest

from yaw_drake.model.config import load_scenario
from yaw_drake.doe import energy, responses
from yaw_drake.doe.payload import check_finite
from yaw_drake.errors import RunError
from yaw_drake.model.simulate import run
from yaw_drake.studies.simplified import LIKE_FOR_LIKE


@pytest.fixture(scope="module")
def simplified_run():
    sc = load_scenario("kick_and_rest", overrides=[LIKE_FOR_LIKE, "simulation.duration_s=0.6"])
    return run(sc)


def test_check_finite_reads_the_runs_own_coordinates(simplified_run):
    check_finite(simplified_run)                       # no q:pedal_pivot needed
    v = np.array(simplified_run["v:aft_mass"], dtype=float)
    v[5:] = np.nan
    bad = dc.replace(simplified_run, signals=dict(simplified_run.signals, **{"v:aft_mass": v}))
    with pytest.raises(RunError, match=r"aft_mass\)"):
        check_finite(bad)


def test_energy_breakdown_on_the_two_masses(simplified_run):
    """Kinetic energy of M1, M2 and the lumped rudder from their own masses; the feel units on
    the masses they act on (against the closed form of the primary unit's stored energy); the
    cable stretch from the quadrant angles of its kinematics; their sum."""
    from yaw_drake.model.build_simplified import lumped_rudder_inertia
    res = simplified_run
    e = energy.energy_breakdown(res)
    p = res.scenario.plant
    assert set(k for k in e if k.startswith("kinetic:")) == {
        "kinetic:front_mass", "kinetic:aft_mass", "kinetic:rudder"}
    np.testing.assert_allclose(e["kinetic:aft_mass"], 0.5 * p.aft_mass_kg * res["v:aft_mass"] ** 2)
    np.testing.assert_allclose(e["kinetic:rudder"], 0.5 * lumped_rudder_inertia(res.scenario)
                               * res["v:rudder_hinge"] ** 2)
    assert np.max(e["kinetic:front_mass"]) > 0            # the pedal kick moves M1
    feel = res.scenario.feel
    want = feel.stored_energy(np.asarray(res["q:front_mass"]), feel.primary_share)
    k = int(np.argmax(np.abs(res["q:front_mass"])))
    assert e["potential:primary_feel"][k] == pytest.approx(want[k], rel=1e-3)
    assert e["potential:primary_feel"][k] > 0
    for key in ("potential:cable_run_1", "potential:cable_run_2", "total"):
        assert np.all(np.isfinite(e[key])) and len(e[key]) == len(res.t)
    assert abs(e["potential:cable_run_1"][0]) < 1e-9       # at the rigged rest
    parts = sum(v for key, v in e.items() if key != "total")
    np.testing.assert_allclose(e["total"], parts)
    assert responses.peak_feel_energy(res)["peak_primary_feel_energy_J"] == pytest.approx(
        float(np.max(e["potential:primary_feel"])))
    assert responses.peak_kinetic_energy(res)["peak_kinetic_energy_rudder_J"] > 0


def test_screening_error_from_a_comparison():
    """Per-run differences, their maximum (absolute and relative), the rank correlation passed
    through, and the top main effects (interactions left out) of each plant."""
    from yaw_drake.doe.screening import screening_error
    res = {"labels": ["full", "simplified"], "column": "kick_objective_deg",
           "rank_correlation_of_runs": 0.8,
           "runs": [{"run_id": 1, "full": 0.10, "simplified": 0.09},
                    {"run_id": 2, "full": 0.20, "simplified": 0.25},
                    {"run_id": 3, "full": 0.0, "simplified": 0.01}],
           "effects": [{"term": "a:b", "full_rank": 1, "simplified_rank": 3},
                       {"term": "a", "full_rank": 2, "simplified_rank": 1},
                       {"term": "b", "full_rank": 3, "simplified_rank": 2}]}
    e = screening_error(res)
    assert [r["difference"] for r in e["runs"]] == pytest.approx([-0.01, 0.05, 0.01])
    assert e["runs"][1]["difference_pct"] == pytest.approx(25.0)
    assert e["runs"][2]["difference_pct"] is None                    # full model's 0
    assert e["max_abs_difference"] == pytest.approx(0.05)
    assert e["max_abs_difference_pct"] == pytest.approx(25.0)
    assert e["top_main_effects"] == {"full": ["a", "b"], "simplified": ["a", "b"]}
    assert e["same_top_main_effects"] and e["rank_correlation_of_runs"] == 0.8
    res["effects"][2]["simplified_rank"] = 0                          # b first on the simplified
    assert not screening_error(res)["same_top_main_effect"]


def test_doe_screen_option_runs_both_plants(monkeypatch, tmp_path):
    """``yaw-drake doe --screen``: the study on the full linkage and, with the simplified plant's
    --set added after the user's, on the two-mass plant; then their comparison."""
    from yaw_drake import cli
    from yaw_drake.doe import screening
    calls = []
    monkeypatch.setattr(screening, "run_study", lambda study, out, overrides=(), **kw:
                        calls.append((study, out.name, list(overrides))) or {"out": str(out)})
    fake = {"labels": ["full", "simplified"], "column": "x", "rank_correlation_of_runs": None,
            "runs": [{"run_id": 1, "full": 1.0, "simplified": 1.1}],
            "effects": [{"term": "a", "full_rank": 1, "simplified_rank": 1}]}

    def fake_compare(a, b, out, labels):
        out.mkdir(parents=True)
        return fake
    monkeypatch.setattr(screening, "compare", fake_compare)     # the names screening calls
    args = cli.parser().parse_args(["doe", "--study", "demo", "--out", str(tmp_path), "--screen",
                                    "--set", "simulation.duration_s=1.0"])
    out = args.func(args)
    assert calls == [("demo", "full", ["simulation.duration_s=1.0"]),
                     ("demo", "simplified", ["simulation.duration_s=1.0",
                                             screening.SIMPLIFIED_SET])]
    assert out["screening_error"]["max_abs_difference"] == pytest.approx(0.1)
    assert (tmp_path / "screening" / "screening_error.json").is_file()
