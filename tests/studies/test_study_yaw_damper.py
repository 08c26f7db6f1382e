"""Yaw damper on/off in the linearized closed loop (whole diagram) against the thesis."""
import pytest

from yaw_drake.studies.yaw_damper import linearized_dutch_roll


@pytest.mark.parametrize("case", ["cruise", "yaw_kick"])
def test_yaw_damper_damps_the_dutch_roll(case):
    off = linearized_dutch_roll(case, "off")
    on = linearized_dutch_roll(case, "on")
    assert on["zeta"] >= 0.3
    assert on["zeta"] > 2 * off["zeta"]


def test_closed_loop_without_damper_keeps_published_dutch_roll():
    """Cruise, damper off: the linkage and hinge moment barely change the published mode
    (zeta 0.033, wn 1.76 rad/s; within 5 %: the rudder floats a little on its hinge moment)."""
    off = linearized_dutch_roll("cruise", "off")
    assert off["wn_radps"] == pytest.approx(1.76, rel=0.05)
    assert off["zeta"] == pytest.approx(0.033, rel=0.15)
