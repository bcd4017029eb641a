"""The PyBullet arm against the robot's model: its kinematics are the DH table of thesis
Fig. 3.5, its dynamics the model's (pinocchio) of the same arm, and the gazebo plant is viscous
without dry friction."""
import numpy as np
import pytest

from unit.model.test_dynamics import _states

from panda_sim.model.dynamics import PandaDynamics
from panda_sim.model.kinematics import T_base_ee, T_flange_hand, geometric_jacobian
from panda_sim.model.panda_model import GAZEBO_INERTIALS, NEUTRAL_Q_RAD, PANDA_LIMITS
from panda_sim.sim.plants import plant_by_name
from panda_sim.sim.pybullet_arm import PyBulletWorld


@pytest.fixture(scope="module")
def pybullet_arm():
    from panda_sim.sim.pybullet_arm import PyBulletWorld
    world = PyBulletWorld()
    yield world.add_arm(), world.add_arm(ee_tcp=True)
    world.close()


def test_simulated_model_matches_dh_table(pybullet_arm):
    rng = np.random.default_rng(7)
    for arm, tcp in zip(pybullet_arm, (False, True)):
        for _ in range(20):
            q = rng.uniform(PANDA_LIMITS.q_min_rad, PANDA_LIMITS.q_max_rad)
            arm.reset(q)
            np.testing.assert_allclose(arm.T_base_ee(), T_base_ee(q, tcp=tcp), atol=1e-6)
            np.testing.assert_allclose(arm.ee_jacobian(q),
                                       geometric_jacobian(q, T_flange_hand(tcp)), atol=1e-6)


def test_simulated_model_uses_identified_masses(pybullet_arm):
    import pybullet
    arm = pybullet_arm[0]
    mass = pybullet.getDynamicsInfo(arm.body, arm.link_ids["panda_link4"],
                                    physicsClientId=arm.client)[0]
    assert mass == pytest.approx(3.587895)


def test_joint7_inertia_is_the_identified_hand_and_link7(pybullet_arm):
    # about joint 7's axis: link7 (Izz + m d^2), the hand (Izz + m d^2) and the two fingers;
    # body-less frames (link8, grasptarget) must add nothing
    arm = pybullet_arm[0]
    m7, c7 = 0.735522, (0.010517, -0.004252)
    expected = (0.004815 + m7 * (c7[0] ** 2 + c7[1] ** 2)
                + 0.0017 + 0.73 * 0.01 ** 2
                + 2 * (7.5e-07 + 0.015 * 0.04 ** 2))
    M = arm.mass_matrix(NEUTRAL_Q_RAD)
    assert M[6, 6] == pytest.approx(expected, rel=0.02)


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
