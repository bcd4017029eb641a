"""Forward kinematics: the DH table of thesis Fig. 3.5 against the simulated model."""
import numpy as np
import pytest

from panda_sim.model.kinematics import (T_base_ee, T_base_flange, T_flange_hand, craig_dh_transform,
                                        geometric_jacobian)
from panda_sim.experiments.plan import DEFAULT_EE_M
from panda_sim.model.panda_model import NEUTRAL_Q_RAD, PANDA_LIMITS


def test_zero_pose_flange_by_hand():
    # q = 0: z stacks 0.333 + 0.316 + 0.384 = 1.033, joint 4 offsets +0.0825 then -0.0825 in x,
    # joint 7 adds a = 0.088 in x, and the flange is 0.107 below (link7's z points down).
    T = T_base_flange(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0.088, 0.0, 1.033 - 0.107], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-12)


def test_neutral_pose_hand_position_matches_panda_simulator():
    # panda_simulator's tip at its neutral pose: about (0.311, 0.006, 0.587), the hand pointing
    # down within 0.05 rad (the thesis's goals start at x 0.3109)
    T = T_base_ee(NEUTRAL_Q_RAD)
    np.testing.assert_allclose(T[:3, 3], [0.3106, 0.0057, 0.5865], atol=1e-3)
    assert T[2, 2] == pytest.approx(-1.0, abs=1.5e-3)
    np.testing.assert_allclose(DEFAULT_EE_M, T[:3, 3], atol=1e-4)


def test_tcp_is_0_1034_m_along_hand_z():
    q = NEUTRAL_Q_RAD + 0.2
    d = T_base_ee(q, tcp=True)[:3, 3] - T_base_ee(q)[:3, 3]
    np.testing.assert_allclose(d, 0.1034 * T_base_ee(q)[:3, 2], atol=1e-12)


def test_craig_transform_is_rx_tx_rz_tz():
    a, d, alpha, theta = 0.3, 0.2, 0.7, -1.1

    def rx(t):
        return np.array([[1, 0, 0, 0], [0, np.cos(t), -np.sin(t), 0], [0, np.sin(t), np.cos(t), 0], [0, 0, 0, 1]])

    def rz(t):
        return np.array([[np.cos(t), -np.sin(t), 0, 0], [np.sin(t), np.cos(t), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])

    def tr(x, z):
        T = np.eye(4); T[0, 3] = x; T[2, 3] = z
        return T
    expected = rx(alpha) @ tr(a, 0) @ rz(theta) @ tr(0, d)
    np.testing.assert_allclose(craig_dh_transform(a, d, alpha, theta), expected, atol=1e-12)


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    q = rng.uniform(PANDA_LIMITS.q_min_rad, PANDA_LIMITS.q_max_rad)
    J = geometric_jacobian(q, T_flange_hand(tcp=True))
    h = 1e-6
    for i in range(7):
        dq = np.zeros(7); dq[i] = h
        dp = (T_base_ee(q + dq, tcp=True)[:3, 3] - T_base_ee(q - dq, tcp=True)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(J[:3, i], dp, atol=1e-6)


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
