"""The linkage plant from SDF and its rigid kinematics."""
import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from yaw_drake.errors import InputError
from yaw_drake.model.linkage import (BODIES, JOINTS, JointIndex, LinkageGeometry, add_linkage_plant,
                               apply_inertia_overrides)
from yaw_drake.units import DEG, INCH


def plant_and_context(geometry=None):
    g = geometry or LinkageGeometry()
    plant, _, _ = add_linkage_plant(DiagramBuilder(), g)
    ctx = plant.CreateDefaultContext()
    apply_inertia_overrides(plant, ctx, g)
    return plant, ctx


def test_sdf_has_the_thesis_bodies_and_joints():
    plant, _ = plant_and_context()
    assert plant.num_positions() == len(JOINTS) == 7
    for b in BODIES:
        assert plant.HasBodyNamed(b)
    for j in JOINTS:
        assert plant.HasJointNamed(j)
    assert plant.GetJointByName("pcu_piston_slide").type_name() == "prismatic"
    assert plant.time_step() == 0.0   # continuous-time


def test_app_e_equivalent_masses():
    """M1 = 16.9 kg at the pedal, M2 = 17.6 kg at the aft quadrant rod (App. E, Table E.1)."""
    plant, ctx = plant_and_context()
    g = LinkageGeometry()
    M = np.diag(plant.CalcMassMatrix(ctx))
    ji = JointIndex(plant)
    gains = g.gains_per_pedal_m()
    m1 = M[ji.v["pedal_pivot"]] * gains["pedal_pivot"] ** 2 + \
        M[ji.v["forward_quadrant_pivot"]] * gains["forward_quadrant_pivot"] ** 2
    x2_per_th2 = g.aft_rod_radius_m
    m2 = (M[ji.v["aft_quadrant_pivot"]] + M[ji.v["torque_tube_pivot"]] *
          (g.aft_rod_radius_m / g.summing_lever_m) ** 2) / x2_per_th2 ** 2
    assert m1 == pytest.approx(16.9, rel=0.01)
    assert m2 == pytest.approx(17.6, rel=0.01)


def test_rigid_gearing_and_horn_radius():
    g = LinkageGeometry()
    assert g.horn_radius_m == pytest.approx(1 / (13.94451 * DEG / INCH))
    assert g.rudder_per_pedal_deg_per_in() == pytest.approx(6.3, rel=1e-3)
    # theta1 = ratio1 * x through the front rod
    assert g.pedal_rod_arm_m / g.pedal_arm_m == pytest.approx(
        g.forward_rod_radius_m * g.ratio1_rad_per_m)


def test_inertia_override_changes_the_mass_matrix():
    plant, ctx = plant_and_context(LinkageGeometry(inertia_overrides_kg_m2={"rudder": 6.0}))
    ji = JointIndex(plant)
    assert plant.CalcMassMatrix(ctx)[ji.v["rudder_hinge"], ji.v["rudder_hinge"]] == \
        pytest.approx(6.0)


@pytest.mark.parametrize("overrides,field", [({"rudder": -1.0}, "rudder"),
                                             ({"wing": 1.0}, "wing")])
def test_bad_inertia_override(overrides, field):
    with pytest.raises(InputError, match=field):
        LinkageGeometry(inertia_overrides_kg_m2=overrides).check("linkage")


def test_missing_sdf_is_named(monkeypatch, tmp_path):
    import yaw_drake.model.linkage as lk
    monkeypatch.setattr(lk, "SDF_DIR", tmp_path)
    with pytest.raises(InputError, match="not found"):
        lk.add_linkage_plant(DiagramBuilder(), LinkageGeometry())


def test_joint_selector():
    plant, _ = plant_and_context()
    ji = JointIndex(plant)
    x = np.arange(14.0)
    np.testing.assert_allclose(ji.selector("rudder_hinge") @ x, ji.joint_state(x, "rudder_hinge"))
