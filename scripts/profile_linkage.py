"""Profile the full-effects linkage case (yaw_drake.bench.bench.linkage_kick_scenario).

Prints: the cost of one derivative evaluation (diagram, plant alone, fused system's
derivatives and outputs), the traced expression-tree sizes, the fastest eigenvalues of the
linearized diagram at a few times (and the states they live in), and the integrator steps
per window of simulated time for the chosen integrator.

    .venv/bin/python scripts/profile_linkage.py [--scheme radau3] [--accuracy 1e-3]
        [--max-step 0.05] [--duration 10] [--json]
"""
import argparse
import json

from pydrake.systems.analysis import SimulatorConfig

from yaw_drake.bench import perf
from yaw_drake.bench.bench import linkage_kick_scenario
from yaw_drake.model.build import build
from yaw_drake.model.simulate import make_simulator


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scheme", default="radau3")
    ap.add_argument("--accuracy", type=float, default=1e-3)
    ap.add_argument("--max-step", type=float, default=0.05)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--eig-times", type=float, nargs="*", default=[0.0, 0.5, 1.5, 5.0])
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    cfg = SimulatorConfig(integration_scheme=a.scheme, accuracy=a.accuracy,
                          max_step_size=a.max_step, use_error_control=True)
    sc = linkage_kick_scenario(a.duration, cfg)
    model = build(sc)
    report = {"eval_costs_us": perf.eval_costs(model), "expression_nodes": perf.expression_nodes(
        model.wiring)}
    # eigenvalues along a reference trajectory (explicit RK3, fine)
    ref_model = build(linkage_kick_scenario(a.duration, SimulatorConfig(
        integration_scheme="runge_kutta3", accuracy=1e-4, max_step_size=0.01)))
    ref = make_simulator(ref_model)
    ref.Initialize()
    eig = {}
    names = perf.state_names(ref_model)
    for t in sorted(a.eig_times):
        ref.AdvanceTo(t)
        modes = perf.stiff_modes(ref_model, ref.get_context(), 6, names)
        eig[f"t={t:g}"] = [{"eig": [m["eig"].real, m["eig"].imag], "states": m["states"]}
                           for m in modes]
    report["stiff_modes"] = eig
    sim = make_simulator(model)
    sim.Initialize()
    edges = [t for t in (0.2, 0.5, 1.0, 1.4, 1.6, 1.8, 2.0, 3.0, 5.0, 10.0, 20.0, 40.0, 60.0)
             if t < a.duration] + [a.duration]
    report["step_profile"] = perf.step_profile(sim, edges)
    if a.json:
        print(json.dumps(report, indent=1))
        return
    c = report["eval_costs_us"]
    print(f"diagram {c['diagram_us']:.1f} us/eval; plant alone {c['plant_us']:.1f} us")
    for f in c["fused"]:
        print(f"  {f['name']}: {f['states']} states, derivatives {f['derivatives_us']:.1f} us, "
              f"outputs {f['output_us']:.1f} us")
    n = report["expression_nodes"]
    print(f"expression tree nodes per evaluation: {n['total']}")
    for k, v in sorted(n.items(), key=lambda kv: -kv[1])[1:8]:
        print(f"  {k}: {v}")
    for t, modes in eig.items():
        print(f"fastest modes at {t}:")
        for m in modes:
            print(f"  {m['eig'][0]:10.4g} {m['eig'][1]:+10.4g}j  {m['states']}")
    print(f"steps with {a.scheme} accuracy {a.accuracy:g}, max step {a.max_step:g} s:")
    for r in report["step_profile"]:
        print(f"  {r['t0_s']:5.2f}-{r['t1_s']:5.2f} s: {r['steps']:6d} steps "
              f"{r['derivative_evals']:7d} evals {r['wall_s']:6.2f} s wall")


if __name__ == "__main__":
    main()
