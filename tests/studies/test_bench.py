"""Smoke test of the bench code path (CI-cheap: 0.3 s simulated; no timing asserted)."""
import json
import math

import pytest
from pydrake.systems.analysis import SimulatorConfig

from yaw_drake.bench import bench as bn
from yaw_drake.bench import perf
from yaw_drake.model.build import build
from yaw_drake.errors import InputError
from yaw_drake.systems.clearance import RodEndClearance
from yaw_drake.systems.friction import AdamsFriction
from yaw_drake.systems.pcu import HydraulicPcu

KEYS = ("realtime_factor_closed_loop", "derivative_evals", "steps",
        "rudder_error_vs_reference_deg", "speedup_vs_default", "reference_runs",
        "rudder_error_vs_tight_reference_deg", "peers", "speedup_vs_lsoda")


def test_full_effects_case_has_every_effect():
    sc = bn.linkage_kick_scenario(duration_s=3.0)
    assert isinstance(sc.actuator, HydraulicPcu)
    for loc in ("front", "summing", "input"):
        assert isinstance(getattr(sc.rods, loc), RodEndClearance)
    for loc in ("forward_cable", "aft_cable", "pedal", "summing", "input_link"):
        assert isinstance(getattr(sc.friction, loc), AdamsFriction)
    assert sc.simulation.duration_s == 3.0
    assert sc.simulation.integrator.integration_scheme == bn.FAST_INTEGRATOR.integration_scheme


def test_bench_smoke_keys_and_reference(capsys):
    fast = SimulatorConfig(integration_scheme="runge_kutta3", accuracy=1e-3, max_step_size=0.01)
    out = bn.bench("linkage_kick", json=True, duration_s=0.3, integrator=fast)
    printed = json.loads(capsys.readouterr().out)
    for k in KEYS:
        assert k in out and k in printed
    assert set(out["reference_runs"]) == {"default", "reference", "tight_reference"}
    lsoda = out["peers"]["lsoda"]
    for k in ("realtime_factor", "derivative_evals", "rtol", "rudder_error_vs_reference_deg"):
        assert k in lsoda, k
    # LSODA at the loosest rung that is as accurate as the run (or the last rung tried)
    assert lsoda["meets_accuracy"] or lsoda["rtol"] == bn.LSODA_RTOLS[-1]
    if lsoda["meets_accuracy"]:
        assert lsoda["rudder_error_vs_reference_deg"] <= out["rudder_error_vs_tight_reference_deg"]
    assert [r["tolerance"] for r in lsoda["ladder"]] == list(bn.LSODA_RTOLS[:len(lsoda["ladder"])])
    assert out["peers"]["lsoda_compiled"]["rtol"] == lsoda["rtol"]
    assert out["speedup_vs_lsoda"] > 0 and out["peers"]["drake_radau3"]["derivative_evals"] > 0
    ref = out["reference_runs"]["reference"]
    assert ref["integrator"]["accuracy"] == pytest.approx(fast.accuracy / 10)
    assert (out["reference_runs"]["default"]["integrator"]["scheme"]
            == SimulatorConfig().integration_scheme)
    assert math.isfinite(out["rudder_error_vs_reference_deg"])
    assert 0.0 <= out["rudder_error_vs_reference_deg"] < 0.5    # the kick has just begun
    assert out["steps"] > 0 and out["derivative_evals"] >= out["steps"]
    assert out["simulated_s"] == pytest.approx(0.3)
    assert out["speedup_vs_default"] > 0


def test_bench_closed_loop_smoke_writes_figures(tmp_path):
    """The closed-loop case itself, 0.3 s, the product's own settings: the JSON written to
    --out holds the same figures as returned, and the plot is written."""
    out = bn.bench("kick_and_rest", duration_s=0.3, out_dir=tmp_path)
    saved = json.loads((tmp_path / "bench_kick_and_rest.json").read_text())
    for k in KEYS:
        assert (saved[k] == pytest.approx(out[k]) if isinstance(out[k], float)
                else saved[k] == out[k])
    assert out["integrator"]["backend"] == "cvode" and "realtime_factor_note" not in out
    assert out["integrator"]["rtol"] == pytest.approx(1e-3 * 0.003)
    assert out["rudder_error_vs_reference_deg"] < 0.005
    assert (tmp_path / "bench_kick_and_rest.png").stat().st_size > 10_000


def test_rudder_error_interpolates_reference():
    import numpy as np
    t = np.linspace(0.0, 1.0, 11)
    ref = {"_trace": (np.linspace(0.0, 1.0, 101), np.linspace(0.0, 2.0, 101))}
    run = {"_trace": (t, 2.0 * t + np.where(t == 0.5, 0.1, 0.0))}
    assert bn.rudder_error_deg(run, ref) == pytest.approx(0.1)


def test_unknown_case_is_input_error():
    with pytest.raises(InputError, match="no case"):
        bn.case_scenario("no_such_case")


def test_perf_helpers_on_the_full_case():
    model = build(bn.linkage_kick_scenario(duration_s=1.0))
    costs = perf.eval_costs(model, n=20)
    assert costs["diagram_us"] > 0 and costs["plant_us"] > 0 and costs["fused"]
    names = perf.state_names(model)
    assert "actuator.pA_scaled" in names and "linkage_dynamics.rudder_hinge_q" in names
    assert len(names) == model.diagram.CreateDefaultContext().num_continuous_states()
    ctx = model.diagram.CreateDefaultContext()
    from yaw_drake.engine.blocks import set_fused_default_state
    set_fused_default_state(model.diagram, ctx)
    modes = perf.stiff_modes(model, ctx, count=3, names=names)
    assert len(modes) == 3 and all(m["eig"].real < 0 for m in modes)   # at rest: stable
    nodes = perf.expression_nodes(model.wiring)
    assert nodes["total"] > nodes["d/dt linkage_dynamics.rudder_hinge_w"] > 1


def test_perf_helpers_on_the_simplified_plant():
    """The two-mass plant has no MultibodyPlant: ``plant_us`` is None, the rest is measured (its
    masses are states of the fused system)."""
    model = build(bn.simplified_scenario(bn.linkage_kick_scenario(duration_s=1.0)))
    assert model.plant is None
    costs = perf.eval_costs(model, n=20)
    assert costs["plant_us"] is None and costs["diagram_us"] > 0 and costs["fused"]
    assert costs["fused_total_us"] > 0
    names = perf.state_names(model)
    assert len(names) == model.diagram.CreateDefaultContext().num_continuous_states()
    assert any("two_mass_dynamics" in n for n in names), names
    ctx = model.diagram.CreateDefaultContext()
    from yaw_drake.engine.blocks import set_fused_default_state
    set_fused_default_state(model.diagram, ctx)
    modes = perf.stiff_modes(model, ctx, count=2, names=names)
    assert len(modes) == 2 and all(m["eig"].real < 0 for m in modes)
    assert perf.expression_nodes(model.wiring)["total"] > 1


def test_bench_has_the_simplified_plant_beside_the_full_one():
    """A full-linkage case gets a ``simplified`` section; ``<case>_simplified`` benches the
    simplified plant itself (and has no such section)."""
    from yaw_drake.systems.two_mass import TwoMassLinkage
    out = bn.bench("kick_and_rest", duration_s=0.3)
    s = out["simplified"]
    assert s["derivative_evals"] > 0 and s["realtime_factor"] > 0
    assert s["derivative_evals_full_model"] == out["derivative_evals"]
    assert s["steps_full_model"] == out["steps"] and s["cpu_s_full_model"] == out["cpu_s"]
    assert s["cpu_s"] > 0 and s["realtime_factor_cpu"] == pytest.approx(0.3 / s["cpu_s"], rel=0.05)
    assert 0.0 <= s["rudder_difference_vs_full_model_deg"] < 0.2      # 0.3 s into the kick
    sc = bn.case_scenario("kick_and_rest_simplified", 0.3)
    assert isinstance(sc.plant, TwoMassLinkage) and sc.simulation.duration_s == 0.3
    own = bn.bench("kick_and_rest_simplified", duration_s=0.3)
    assert "simplified" not in own and own["derivative_evals"] == s["derivative_evals"]


@pytest.mark.parametrize("case", ["kick_and_rest", "linkage_kick", "kick_and_rest_simplified"])
def test_bench_case_takes_the_set_overrides(case):
    """`yaw-drake bench --set` reaches the benched scenario (it was ignored once)."""
    from yaw_drake.bench.bench import case_scenario
    plain = case_scenario(case, 1.0)
    sc = case_scenario(case, 1.0, ["feel.damping_N_s_per_m=123.0",
                                   "simulation.cvode.tolerance_factor=0.01"])
    assert plain.feel.damping_N_s_per_m != 123.0
    assert sc.feel.damping_N_s_per_m == 123.0 and sc.simulation.cvode.tolerance_factor == 0.01
    assert sc.simulation.duration_s == 1.0
