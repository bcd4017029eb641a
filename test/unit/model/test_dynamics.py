"""The robot's model (pinocchio) against the plant's own view of the same arm (PyBullet)."""
import numpy as np
import pytest

from panda_sim.model.dynamics import PandaDynamics, scaled_inertials
from panda_sim.model.panda_model import GAZEBO_INERTIALS, NEUTRAL_Q_RAD
from panda_sim.sim.plants import plant_by_name
from panda_sim.sim.pybullet_arm import PyBulletWorld


def _states(n=4, seed=0):
    rng = np.random.default_rng(seed)
    return [(NEUTRAL_Q_RAD + rng.uniform(-0.6, 0.6, 7), rng.uniform(-1.5, 1.5, 7))
            for _ in range(n)]


@pytest.mark.parametrize("plant,ee_tcp", [("identified", False), ("identified", True),
                                          ("gazebo", False)])
def test_model_matches_pybullet_of_the_same_arm(plant, ee_tcp):
    world = PyBulletWorld(time_step_s=1e-3)
    try:
        spec = plant_by_name(plant)
        arm = world.add_arm(ee_tcp=ee_tcp, plant=spec)
        model = PandaDynamics(spec.inertials, ee_tcp=ee_tcp)
        for q, dq in _states():
            arm.reset(q)
            t = model.evaluate(q, dq)
            g = arm.gravity_nm(q)
            np.testing.assert_allclose(t.mass_matrix, arm.mass_matrix(q), atol=1e-9)
            np.testing.assert_allclose(t.mass_matrix, t.mass_matrix.T, atol=0)
            np.testing.assert_allclose(t.gravity_nm, g, atol=1e-9)
            np.testing.assert_allclose(t.coriolis_nm,
                                       arm.inverse_dynamics(q, dq, np.zeros(7)) - g, atol=1e-9)
            np.testing.assert_allclose(t.jacobian_ee, arm.ee_jacobian(q), atol=1e-9)
            np.testing.assert_allclose(t.T_base_ee, arm.T_base_ee(), atol=1e-6)
            ddq = np.linspace(-1.0, 1.0, 7)
            np.testing.assert_allclose(model.inverse_dynamics(q, dq, ddq),
                                       arm.inverse_dynamics(q, dq, ddq), atol=1e-8)
    finally:
        world.close()


def test_coriolis_transpose_obeys_the_skew_symmetry_of_dm_dt():
    """dM/dt = C + C^T, so (dM/dt) dq = C dq + C^T dq (central difference along dq)."""
    model = PandaDynamics()
    for q, dq in _states(seed=3):
        t = model.evaluate(q, dq)
        h = 1e-6
        dM = (model.mass_matrix(q + h * dq) - model.mass_matrix(q - h * dq)) / (2 * h)
        np.testing.assert_allclose(dM @ dq, t.coriolis_nm + t.coriolis_transpose_nm, atol=1e-6)


def test_terms_are_copies_not_views_of_the_scratch_data():
    model = PandaDynamics()
    (q1, dq1), (q2, dq2) = _states(2)
    t1 = model.evaluate(q1, dq1)
    M1, g1, J1 = t1.mass_matrix.copy(), t1.gravity_nm.copy(), t1.jacobian_ee.copy()
    model.evaluate(q2, dq2)
    model.inverse_dynamics(q2, dq2, dq2)
    np.testing.assert_array_equal(t1.mass_matrix, M1)
    np.testing.assert_array_equal(t1.gravity_nm, g1)
    np.testing.assert_array_equal(t1.jacobian_ee, J1)


def test_the_gazebo_arm_is_as_light_wristed_as_the_identified_one():
    """Joint 7's inertia at the neutral pose: about 0.008 kg m^2 on both arms (the thesis's
    wrist gains are stable on panda_simulator's arm through its joint damping, not its inertia:
    test_thesis_gains)."""
    m_gz = PandaDynamics(GAZEBO_INERTIALS).mass_matrix(NEUTRAL_Q_RAD)
    m_id = PandaDynamics().mass_matrix(NEUTRAL_Q_RAD)
    assert 0.005 < m_gz[6, 6] < 0.012
    assert 0.005 < m_id[6, 6] < 0.012


def test_scaled_inertials_scale_mass_and_inertia_only():
    base = plant_by_name("identified").inertials
    out = scaled_inertials(base, {"panda_link3": 1.1})
    assert out["panda_link3"].mass_kg == pytest.approx(1.1 * base["panda_link3"].mass_kg)
    assert out["panda_link3"].com_m == base["panda_link3"].com_m
    np.testing.assert_allclose(out["panda_link3"].inertia,
                               1.1 * np.asarray(base["panda_link3"].inertia))
    assert out["panda_link4"] == base["panda_link4"]


def _gazebo_arm_with_joint7_torque(extra_nm, steps):
    """The gazebo plant, gravity compensated by its model, joint 7 given ``extra_nm`` more,
    for ``steps`` steps from the neutral pose; returns the final (q, dq)."""
    world = PyBulletWorld(time_step_s=1e-3)
    try:
        arm = world.add_arm(plant=plant_by_name("gazebo"))
        model = PandaDynamics(GAZEBO_INERTIALS)
        arm.reset(NEUTRAL_Q_RAD)
        for _ in range(steps):
            q, dq = arm.joint_state()
            tau = model.gravity_nm(q)
            tau[6] += extra_nm
            arm.apply_joint_torques(tau)
            world.step()
        return arm.joint_state()
    finally:
        world.close()


@pytest.mark.parametrize("extra_nm", [0.0, 0.05, 0.2])
def test_the_gazebo_plant_is_viscous_without_dry_friction(extra_nm):
    """Any torque on joint 7 moves it, at the speed its 1 Nm s/rad damping allows (no dry
    friction holds it), and with none the arm stays where it is (gravity compensated)."""
    q, dq = _gazebo_arm_with_joint7_torque(extra_nm, 300)
    assert dq[6] == pytest.approx(extra_nm / 1.0, rel=0.03, abs=1e-6)
    assert np.abs(q[:6] - NEUTRAL_Q_RAD[:6]).max() < 1e-3
