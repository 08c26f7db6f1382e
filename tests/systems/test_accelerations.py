"""Station accelerations (Eqn. 22 generalized): formula, variants, fused form."""
import numpy as np
import pytest

from yaw_drake.engine.blocks import Wiring
from yaw_drake.errors import InputError
from yaw_drake.systems.accelerations import (AircraftAccelerations, NoGravity, OneGDown,
                                             StationAcceleration, station_specific_force)
from yaw_drake.systems.aircraft import dimensional_matrices, flight_case

ST = [[8.0, 0.0, -0.5], [-9.0, 0.0, -4.0]]      # pedals, PCUs in the fin (illustrative)


def _eval(blk, y, u):
    ctx = blk.CreateDefaultContext()
    blk.input("aircraft_output").FixValue(ctx, y)
    blk.input("aircraft_input").FixValue(ctx, u)
    return blk.GetOutputPort("station_acceleration").Eval(ctx)


def test_rigid_body_formula_against_numpy_cross():
    rng = np.random.default_rng(1)
    for _ in range(5):
        f, w, wd, r = (rng.normal(size=3) for _ in range(4))
        ref = f + np.cross(wd, r) + np.cross(w, np.cross(w, r))
        np.testing.assert_allclose(station_specific_force(f, w, wd, r), ref, rtol=1e-12)


def test_variants_same_ports():
    y, u = np.zeros(7), np.zeros(3)
    for p in (NoGravity(stations_m=ST), OneGDown(stations_m=ST),
              AircraftAccelerations(stations_m=ST)):
        assert StationAcceleration(p).GetOutputPort("station_acceleration").size() == 6
    np.testing.assert_array_equal(_eval(StationAcceleration(NoGravity(stations_m=ST)), y, u), 0)
    np.testing.assert_allclose(_eval(StationAcceleration(OneGDown(stations_m=ST)), y, u),
                               [0, 0, 9.80665] * 2)
    # level flight, no motion: aircraft accelerations reduce to 1 g down
    np.testing.assert_allclose(
        _eval(StationAcceleration(AircraftAccelerations(stations_m=ST)), y, u),
        [0, 0, 9.80665] * 2, atol=1e-12)


def test_aircraft_motion_lateral_component():
    A, B, C, D = dimensional_matrices(flight_case("yaw_kick"))
    x, u = np.array([0.01, 0.02, 0.03, 0.0, 0.01]), np.array([0.0, 0.005, 0.3])
    y = C @ x + D @ u
    out = _eval(StationAcceleration(AircraftAccelerations(stations_m=ST)), y, u).reshape(2, 3)
    xd = A @ x + B @ u
    for s, g_app in zip(ST, out):
        f = station_specific_force([0, y[5], -9.80665], [x[2], 0, x[4]], [xd[2], 0, xd[4]], s)
        np.testing.assert_allclose(g_app, -np.array(f), rtol=1e-12)
    # linear part of the first station equals the aircraft's own ay_sensor (same station)
    assert -out[0, 1] == pytest.approx(y[6], abs=1e-3 * abs(y[6]) + 5e-4 * 9.81)


def test_fused_matches_readable():
    blk = StationAcceleration(AircraftAccelerations(stations_m=ST))
    w = Wiring()
    w.add("acc", blk)
    w.export_input("aircraft_output", 7, "acc.aircraft_output")
    w.export_input("aircraft_input", 3, "acc.aircraft_input")
    w.export_output("station_acceleration", "acc.station_acceleration")
    _, _, iv, _, outs, _ = w.trace()
    y, u = np.linspace(-0.02, 0.05, 7), np.array([0.01, -0.003, 0.4])
    env = {**dict(zip(iv["aircraft_output"], y)), **dict(zip(iv["aircraft_input"], u))}
    fused = [e.Evaluate(env) for e in outs["station_acceleration"]]
    np.testing.assert_allclose(fused, _eval(blk, y, u), rtol=1e-12)


def test_bad_input():
    with pytest.raises(InputError, match="stations_m"):
        StationAcceleration(OneGDown(stations_m=[[1.0, 2.0]]))
    with pytest.raises(InputError, match="known: cruise"):
        StationAcceleration(AircraftAccelerations(flight_case="nope", stations_m=ST))
