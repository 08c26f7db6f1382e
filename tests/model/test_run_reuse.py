"""Runs in one process that differ in parameter values only reuse what does not depend on the
values (the parsed Jacobian and logging tapes, the finalized linkage plant of the fused form,
the compiled code): a run through those caches is the same run to the bit as one built from
nothing. No timing asserted."""
import numpy as np
import yaml

from yaw_drake.model import config, linkage, simulate
from yaw_drake.model.config import load_scenario
from yaw_drake.engine import ode as engine_ode, structure, tape
from yaw_drake.systems import turbulence

BASE = ["simulation.duration_s=0.6"]
A = BASE + ["rods.front.clearance_m=7.1e-5", "cables.pretension_N=420.0"]
B = BASE + ["rods.front.clearance_m=5.3e-5", "cables.pretension_N=510.0",
            "friction.pedal.mu_static=1.31"]


def _clear_caches():
    tape._PARSED.clear()
    linkage._SHARED_PLANTS.clear()
    turbulence._gust.cache_clear()
    engine_ode._SEGMENTS.clear()
    structure._PLANS.clear()


def _odes(monkeypatch):
    """Every CompiledOde the runs build, in order."""
    built = []
    real = simulate.compiled_ode

    def spy(model, ctx):
        built.append(real(model, ctx))
        return built[-1]
    monkeypatch.setattr(simulate, "compiled_ode", spy)
    return built


def _same(a, b):
    assert (a.steps, a.derivative_evals) == (b.steps, b.derivative_evals)
    assert np.array_equal(a.t, b.t)
    for name in ("rudder_deg", "pcu_xa_m", "yaw_rate_radps", "yd_cmd_m"):
        assert np.array_equal(a[name], b[name]), name


def test_second_run_through_the_caches_equals_a_fresh_build(monkeypatch):
    odes = _odes(monkeypatch)
    _clear_caches()
    run_a = simulate.run(load_scenario("kick_and_rest", overrides=A))
    run_b = simulate.run(load_scenario("kick_and_rest", overrides=B))        # reuses A's
    _clear_caches()
    fresh_b = simulate.run(load_scenario("kick_and_rest", overrides=B))      # builds anew
    ode_a, ode_b, ode_fresh = odes
    # the values differ, the code is one: B shared A's tapes, the fresh build parsed its own
    assert not np.array_equal(ode_a._p_rhs, ode_b._p_rhs)
    assert ode_b._jac.code is ode_a._jac.code and ode_b._log.code is ode_a._log.code
    assert ode_fresh._jac.code is not ode_a._jac.code
    assert ode_b._jac._v is not ode_a._jac._v              # each tape its own slots
    assert ode_b._f is ode_a._f                            # one compiled function
    # one gust spline read once (the realization depends on the turbulence alone)
    assert ode_b._splines[0][3] is ode_a._splines[0][3]
    assert ode_fresh._splines[0][3] is not ode_a._splines[0][3]
    assert np.array_equal(ode_fresh._pack, ode_b._pack)
    # B's parameters read from A's plan are those the writers give B's fresh build
    assert len(structure._PLANS) == 1
    for k in ("_p_rhs", "_p_jac", "_p_log"):
        assert np.array_equal(getattr(ode_b, k), getattr(ode_fresh, k)), k
    _same(run_b, fresh_b)
    assert not np.array_equal(run_a["rudder_deg"][-5:], run_b["rudder_deg"][-5:])


class _PurePythonLoader(yaml.SafeLoader):
    pass


_PurePythonLoader.add_multi_constructor("!", config._construct_tagged)


def _plain(v):
    """A parsed mapping with its tags kept as keys, for comparison."""
    if isinstance(v, dict):
        return (getattr(v, "tag", None), {k: _plain(x) for k, x in v.items()})
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def test_libyaml_parses_the_scenarios_as_the_python_parser_does():
    """The scenario loader on libyaml (where PyYAML has it) gives the pure-Python parser's
    mapping, tags and values, for every package scenario."""
    text = config.SCENARIOS_FILE.read_text()
    fast = config.parse_yaml(text, "scenarios")
    slow = yaml.load(text, Loader=_PurePythonLoader)
    assert _plain(fast) == _plain(slow) and len(fast) > 5
