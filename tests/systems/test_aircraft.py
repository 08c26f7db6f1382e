"""Aircraft lateral model: builder, published eigenvalues, ports, bad input."""
import dataclasses as dc

import numpy as np
import pytest

from yaw_drake.engine.linearize import zeta_wn
from yaw_drake.studies.dutch_roll import log_decrement, simulate_rudder_step
from yaw_drake.systems.aircraft import lateral_modes
from yaw_drake.errors import InputError
from yaw_drake.systems.aircraft import (build_aircraft, dimensional_matrices, flight_case, isa,
                                        make_aircraft, tas_from_cas)

PUBLISHED = {"spiral": 0.0118, "roll": -2.6458, "dr_re": -0.0580, "dr_im": 1.7618}


def test_cruise_reproduces_published_eigenvalues_within_1pct():
    modes = lateral_modes(dimensional_matrices(flight_case("cruise"))[0])
    assert abs(modes["heading"]) < 1e-9
    assert modes["spiral"] == pytest.approx(PUBLISHED["spiral"], rel=0.01)
    assert modes["roll"] == pytest.approx(PUBLISHED["roll"], rel=0.01)
    assert modes["dutch_roll"].real == pytest.approx(PUBLISHED["dr_re"], rel=0.01)
    assert modes["dutch_roll"].imag == pytest.approx(PUBLISHED["dr_im"], rel=0.01)
    z, w = zeta_wn(modes["dutch_roll"])
    assert z == pytest.approx(0.033, rel=0.01) and w == pytest.approx(1.7628, rel=0.01)


def test_builder_matches_hand_computed_matrix():
    """Legible thesis entries and the documented solved ones, by hand from the dataclasses."""
    A, B, C, D = dimensional_matrices(flight_case("cruise"))
    hand = np.array([[-0.14, 0.045, 0, 0, -0.99], [0, 0, 1, 0, 0], [-12.51, 0, -2.39, 0, 2.65],
                     [0, 0, 0, 0, 1], [1.852, 0, -0.248, 0, -0.22]])
    np.testing.assert_allclose(A, hand, rtol=2e-3, atol=1e-3)
    np.testing.assert_allclose(B[[0, 2, 4], :2], [[0.00437, 0.0325], [9.538, 3.86], [0.0662, -2.7]],
                               rtol=2e-3)
    # one entry fully by hand: N_dr = q S b C_n_dr / Izz
    fc, d = flight_case("cruise").condition, flight_case("cruise").derivatives
    q = 0.5 * isa(fc.altitude_m)[2] * fc.true_airspeed_m_per_s ** 2
    assert B[4, 1] == pytest.approx(q * fc.wing_area_m2 * fc.span_m * d.C_n_dr / fc.Izz_kg_m2,
                                    rel=1e-12)
    # gust enters as -beta/U0 of the aerodynamic terms
    np.testing.assert_allclose(B[:, 2], -A[:, 0] / fc.true_airspeed_m_per_s)


def test_yaw_kick_case_from_same_builder():
    fc = flight_case("yaw_kick").condition
    assert fc.true_airspeed_m_per_s == pytest.approx(175.6, abs=0.5)      # 275 KCAS at 15,000 ft
    assert isa(fc.altitude_m)[2] == pytest.approx(0.7708, abs=1e-3)        # ISA density
    assert tas_from_cas(100.0, 0.0) == pytest.approx(100.0, rel=1e-9)
    cr = lateral_modes(dimensional_matrices(flight_case("cruise"))[0])["dutch_roll"]
    yk = lateral_modes(dimensional_matrices(flight_case("yaw_kick"))[0])["dutch_roll"]
    assert yk.real < 0 and abs(yk) > abs(cr)          # higher q: faster, better damped Dutch roll


def test_linear_system_ports_and_lateral_acceleration():
    sys_ = make_aircraft("cruise")
    assert sys_.num_input_ports() == 1 and sys_.get_input_port().size() == 3
    assert sys_.get_output_port().size() == 7 and sys_.num_continuous_states() == 5
    A, B, C, D = dimensional_matrices(flight_case("cruise"))
    U0 = flight_case("cruise").condition.true_airspeed_m_per_s
    x, u = np.array([0.01, 0.02, -0.03, 0.1, 0.005]), np.array([0.001, 0.002, 0.5])
    xdot = A @ x + B @ u
    y = C @ x + D @ u
    assert y[5] == pytest.approx(U0 * (xdot[0] + x[4]) - 9.80665 * x[1], rel=1e-9)
    xs, _, zs = flight_case("cruise").condition.sensor_station_m
    assert y[6] == pytest.approx(y[5] + xs * xdot[4] - zs * xdot[2], rel=1e-9)


def test_rudder_step_log_decrement_matches_eigenvalue():
    t, y, _ = simulate_rudder_step("cruise", np.radians(0.5), 25.0)
    z, w = log_decrement(t, y[0], skip_s=1.0)
    z0, w0 = zeta_wn(lateral_modes(dimensional_matrices(flight_case("cruise"))[0])["dutch_roll"])
    assert z == pytest.approx(z0, abs=0.008) and w == pytest.approx(w0, rel=0.02)
    peak_g = np.max(np.abs(y[5])) / 9.80665
    assert 0.005 < peak_g < 0.1     # thesis sec. 1.2: "about 0.01 g" (we get ~0.04 g, see report)


def test_unknown_case_lists_known_ones():
    with pytest.raises(InputError, match="known: cruise, yaw_kick"):
        make_aircraft("landing")


@pytest.mark.parametrize("field,value,msg", [("C_y_beta", 0.3, "side force"),
                                             ("C_n_r", 0.1, "yaw damping"),
                                             ("C_n_beta", -0.05, "weathercock")])
def test_nonsense_derivatives_flagged(field, value, msg):
    case = flight_case("cruise")
    case = dc.replace(case, derivatives=dc.replace(case.derivatives, **{field: value}))
    with pytest.raises(InputError, match=msg):
        build_aircraft(case)


def test_unstable_dutch_roll_flagged_unless_allowed():
    case = flight_case("cruise")
    # weak yaw damping and adverse N_p: the Dutch roll goes unstable, signs still "plausible"
    case = dc.replace(case, derivatives=dc.replace(case.derivatives, C_n_r=-0.01, C_n_p=-0.6))
    assert lateral_modes(dimensional_matrices(case)[0])["dutch_roll"].real > 0
    with pytest.raises(InputError, match="Dutch roll unstable"):
        build_aircraft(case)
    assert build_aircraft(case, allow_unstable=True).num_continuous_states() == 5
