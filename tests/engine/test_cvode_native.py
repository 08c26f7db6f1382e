"""The native CVODE driver (engine.cvode_native: CVODE calling the compiled model through
numba cfuncs) against scikit-sundae's driver of the same CVODE library: the same steps, the
same states, on the closed loop with smooth and held-noise turbulence, with the exact and the
finite-difference Jacobian, on an output grid; failures name the time; the library layout is
checked before use."""

import logging

import numpy as np
import pytest

from yaw_drake.engine import cvode, sundials
from yaw_drake.model.config import load_scenario
from yaw_drake.errors import InputError, RunError
from yaw_drake.model.simulate import run


def _runs(name, overrides):
    out = {}
    for driver in ("native", "scikit-sundae"):
        sc = load_scenario(name, overrides=list(overrides) + [f"simulation.cvode.driver={driver}"])
        out[driver] = run(sc)
    return out["native"], out["scikit-sundae"]


@pytest.mark.parametrize("realization", ["smooth", "held_noise"])
def test_same_steps_and_states_as_scikit_sundae(realization):
    """kick_and_rest over the kick and release (2 s): the same CVODE with the same options and
    bitwise the same derivatives takes the same steps; the states agree to round-off."""
    nat, sks = _runs("kick_and_rest", ["simulation.duration_s=2.0",
                                       f"turbulence.realization={realization}"])
    assert nat.statistics["driver"] == "NativeCvode"
    assert sks.statistics["driver"] == "CvodeIntegrator"
    assert nat.steps == sks.steps and nat.derivative_evals == sks.derivative_evals
    assert nat.statistics["jacobian_evaluations"] == sks.statistics["jacobian_evaluations"]
    assert nat.statistics["segments"] == sks.statistics["segments"]
    np.testing.assert_allclose(nat.t, sks.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(nat["rudder_deg"], sks["rudder_deg"], rtol=0, atol=1e-9)


def test_finite_difference_jacobian_and_output_grid():
    """CVODE's own difference quotients (no Jacobian callback) and an output period: the same
    grid, and the rudder as scikit-sundae's driver gives it."""
    nat, sks = _runs("pedal_release_one_third", ["simulation.duration_s=1.0",
                                                 "simulation.cvode.jacobian=finite_difference",
                                                 "simulation.log_period_s=0.01"])
    assert len(nat.t) == len(sks.t) == 101
    np.testing.assert_allclose(nat.t, sks.t, atol=1e-12)
    np.testing.assert_allclose(nat["rudder_deg"], sks["rudder_deg"], atol=1e-9)


def test_failure_names_time_and_state():
    """A minimum step the run cannot keep: CVODE gives up, RunError with the time and the
    joints named (the same message as scikit-sundae's driver)."""
    sc = load_scenario("pedal_release_one_third", overrides=["simulation.cvode.min_step_s=0.02"])
    with pytest.raises(RunError, match=r"integrator gave up at t = .*CVODE.*rudder_hinge="):
        run(sc)


def test_unknown_driver_is_input_error():
    with pytest.raises(InputError, match="simulation.cvode.driver"):
        load_scenario("pedal_release_one_third", overrides=["simulation.cvode.driver=fast"])


def test_unsupported_model_falls_back(monkeypatch):
    """A model the native driver cannot take (an input evaluated as a Drake port) runs on
    scikit-sundae's driver instead."""
    monkeypatch.setattr(cvode, "supported", lambda ode: "test: not this one")   # as make_integrator
    sc = load_scenario("pedal_release_one_third", overrides=["simulation.duration_s=0.5"])
    assert run(sc).statistics["driver"] == "CvodeIntegrator"


def test_output_grid_across_input_jumps():
    """Held-noise inputs jump every sample (segments) between the points of a grid they do not
    divide: both drivers give the grid and the run's end only (no sample at a jump), the
    same states."""
    nat, sks = _runs("kick_and_rest", ["simulation.duration_s=1.0",
                                       "turbulence.realization=held_noise",
                                       "simulation.log_period_s=0.03"])
    assert nat.statistics["segments"] > 10
    expect = np.append(0.03 * np.arange(34), 1.0)
    np.testing.assert_allclose(nat.t, expect, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(nat.t, sks.t)
    assert nat.derivative_evals == sks.derivative_evals
    np.testing.assert_allclose(nat["rudder_deg"], sks["rudder_deg"], rtol=0, atol=1e-9)


def test_sundials_unavailable_falls_back_to_scikit_sundae(tmp_path, monkeypatch, caplog):
    """The native driver cannot load SUNDIALS (a directory without it): the run goes on with
    scikit-sundae's driver and says so in a warning."""
    monkeypatch.setattr(sundials, "_LIB", None)        # loaded afresh, from the bad directory
    monkeypatch.setenv("YAW_DRAKE_SUNDIALS_DIR", str(tmp_path))
    sc = load_scenario("pedal_release_one_third", overrides=["simulation.duration_s=0.5"])
    with caplog.at_level(logging.WARNING, logger="yaw_drake.engine.cvode"):
        res = run(sc)
    assert res.statistics["driver"] == "CvodeIntegrator"
    assert np.isfinite(res["rudder_deg"]).all() and res.steps > 0
    warned = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warned) == 1 and "libsundials_core" in warned[0].getMessage()
    assert "scikit-sundae" in warned[0].getMessage()


def test_library_elsewhere_is_refused(tmp_path, monkeypatch):
    """SUNDIALS looked for in a directory without it: SundialsUnavailable naming the library."""
    from yaw_drake.engine import sundials
    monkeypatch.setenv("YAW_DRAKE_SUNDIALS_DIR", str(tmp_path))
    with pytest.raises(sundials.SundialsUnavailable, match="libsundials_core"):
        sundials._Lib()


def test_data_address_reads_vectors_and_matrices():
    """The layout the compiled callbacks rely on, checked as library() does: a vector's and a
    dense matrix's data pointer read from their structs equal SUNDIALS' own accessors."""
    import ctypes
    from yaw_drake.engine import sundials
    lib = sundials.library()
    ctx = ctypes.c_void_p()
    assert lib.SUNContext_Create(0, ctypes.byref(ctx)) == 0
    v, m = lib.N_VNew_Serial(5, ctx), lib.SUNDenseMatrix(5, 4, ctx)
    try:
        assert sundials._data_address_cfunc.ctypes(v) == lib.N_VGetArrayPointer(v)
        assert sundials._data_address_cfunc.ctypes(m) == lib.SUNDenseMatrix_Data(m)
        a = sundials.as_array(lib.N_VGetArrayPointer(v), 5)
        a[:] = np.arange(5.0)
        assert np.array_equal(sundials.as_array(lib.N_VGetArrayPointer(v), 5), np.arange(5.0))
    finally:
        lib.N_VDestroy(v)
        lib.SUNMatDestroy(m)
        lib.SUNContext_Free(ctypes.byref(ctx))
