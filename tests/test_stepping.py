"""yaw_drake.stepping: Jacobian refresh where steps crowd, windows on period multiples,
statistics summed over the resets, explicit schemes untouched."""
import numpy as np
import pydrake.symbolic as sym
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, SymbolicVectorSystem

from yaw_drake.errors import InputError
from yaw_drake.stepping import JacobianRefresh, Stepper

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
    """max_steps 0: a refresh after every window (but the last). The solution stays the
    no-refresh one within the run's accuracy; statistics add up over the resets."""
    t_end, period = 20.0, 0.5
    plain, _, _ = _van_der_pol()
    plain.AdvanceTo(t_end)
    sim, cfg, _ = _van_der_pol()
    st = Stepper(sim, cfg, JacobianRefresh(period_s=period, max_steps=0))
    st.advance_to(t_end)
    assert st.refreshes == round(t_end / period) - 1
    stats = st.statistics()
    assert stats["jacobian_refreshes"] == st.refreshes
    assert stats["integrator_num_steps_taken"] == st.steps > sim.get_integrator().get_num_steps_taken()
    assert stats["integrator_num_derivative_evaluations"] == st.evals
    np.testing.assert_allclose(_final_x(sim), _final_x(plain), atol=1e-2)


def test_no_refresh_when_steps_are_few():
    sim, cfg, _ = _van_der_pol()
    st = Stepper(sim, cfg, JacobianRefresh(period_s=0.5, max_steps=10 ** 6))
    st.advance_to(5.0)
    assert st.refreshes == 0 and st.steps == sim.get_integrator().get_num_steps_taken()


def test_windows_end_on_period_multiples():
    """Windows of the logging period add no step ends of their own: the same steps as one
    AdvanceTo (a window end that drifted off k * period by rounding cost a 1e-16 s step)."""
    period = 0.1
    plain, _, _ = _van_der_pol(log_period=period)
    plain.AdvanceTo(7.3)
    sim, cfg, _ = _van_der_pol(log_period=period)
    st = Stepper(sim, cfg, JacobianRefresh(period_s=period, max_steps=10 ** 6))
    st.advance_to(7.3)
    assert st.steps == plain.get_integrator().get_num_steps_taken()


def test_explicit_scheme_untouched():
    sim, cfg, _ = _van_der_pol(scheme="runge_kutta3")
    st = Stepper(sim, cfg, JacobianRefresh(period_s=0.05, max_steps=0))
    st.advance_to(2.0)
    assert not st.active and st.refreshes == 0
    plain, _, _ = _van_der_pol(scheme="runge_kutta3")
    plain.AdvanceTo(2.0)
    assert st.steps == plain.get_integrator().get_num_steps_taken()


def test_bad_settings_name_the_field():
    with pytest.raises(InputError, match="jr.period_s"):
        JacobianRefresh(period_s=0.0).check("jr")
    with pytest.raises(InputError, match="jr.max_steps"):
        JacobianRefresh(max_steps=-1).check("jr")
