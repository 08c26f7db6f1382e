"""yaw_drake.engine.stepping: Jacobian refresh where steps crowd, no step ends added, statistics
summed over the resets, explicit schemes untouched."""
import numpy as np
import pydrake.symbolic as sym
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, SymbolicVectorSystem

from yaw_drake.errors import InputError
from yaw_drake.engine.stepping import JacobianRefresh, Stepper

MU = 50.0         # Van der Pol stiffness (relaxation oscillation)


def _van_der_pol(scheme="radau3", accuracy=1e-4, log_period=0.0):
    """Van der Pol in Lienard form, x' = MU (y - (x^3/3 - x)), y' = -x / MU: fast jumps
    between slow branches, the kind of change that leaves a reused Jacobian stale."""
    x, y = sym.Variable("x"), sym.Variable("y")
    b = DiagramBuilder()
    s = b.AddSystem(SymbolicVectorSystem(state=[x, y], dynamics=[
        MU * (y - (x ** 3 / 3 - x)), -x / MU], output=[x]))
    log = LogVectorOutput(s.get_output_port(), b, log_period)
    d = b.Build()
    sim = Simulator(d)
    cfg = SimulatorConfig(integration_scheme=scheme, accuracy=accuracy, max_step_size=0.5,
                          use_error_control=True)
    ApplySimulatorConfig(cfg, sim)
    sim.get_mutable_context().SetContinuousState([2.0, 0.0])
    sim.Initialize()
    return sim, cfg, log


def _final_x(sim):
    return sim.get_context().get_continuous_state_vector().CopyToVector()


def test_refresh_where_steps_crowd_keeps_the_solution():
    """Every 5 steps count as crowded (period 1e3 s): a refresh after every 5th step. The
    solution stays the no-refresh one within the run's accuracy; statistics add up over the
    resets."""
    t_end = 20.0
    plain, _, _ = _van_der_pol()
    plain.AdvanceTo(t_end)
    sim, cfg, _ = _van_der_pol()
    st = Stepper(sim, cfg, JacobianRefresh(period_s=1e3, max_steps=5))
    st.advance_to(t_end)
    assert st.steps // 5 - 1 <= st.refreshes <= st.steps // 5 and st.refreshes > 10
    stats = st.statistics()
    assert stats["jacobian_refreshes"] == st.refreshes
    assert (stats["integrator_num_steps_taken"] == st.steps
            > sim.get_integrator().get_num_steps_taken())
    assert stats["integrator_num_derivative_evaluations"] == st.evals
    np.testing.assert_allclose(_final_x(sim), _final_x(plain), atol=1e-2)


def test_no_step_ends_added_and_none_refreshed_when_steps_are_long():
    """10 steps always span more than 1e-6 s here: no refresh, and the monitor adds no step
    end of its own (the same steps as one AdvanceTo, with a logging period's events)."""
    plain, _, _ = _van_der_pol(log_period=0.1)
    plain.AdvanceTo(7.3)
    sim, cfg, _ = _van_der_pol(log_period=0.1)
    st = Stepper(sim, cfg, JacobianRefresh(period_s=1e-6, max_steps=10))
    st.advance_to(7.3)
    assert st.refreshes == 0 and st.steps == plain.get_integrator().get_num_steps_taken()
    np.testing.assert_array_equal(_final_x(sim), _final_x(plain))


def test_explicit_scheme_untouched():
    sim, cfg, _ = _van_der_pol(scheme="runge_kutta3")
    st = Stepper(sim, cfg, JacobianRefresh(period_s=1e3, max_steps=1))
    st.advance_to(2.0)
    assert not st.active and st.refreshes == 0
    plain, _, _ = _van_der_pol(scheme="runge_kutta3")
    plain.AdvanceTo(2.0)
    assert st.steps == plain.get_integrator().get_num_steps_taken()


def test_bad_settings_name_the_field():
    with pytest.raises(InputError, match="jr.period_s"):
        JacobianRefresh(period_s=0.0).check("jr")
    with pytest.raises(InputError, match="jr.max_steps"):
        JacobianRefresh(max_steps=0).check("jr")
