"""Forward kinematics: the DH table of thesis Fig. 3.5, by hand and by finite differences.
(The simulated model against it: sim/test_pybullet_arm.py.)"""
import numpy as np

from panda_sim.model.kinematics import (T_base_ee, T_base_flange, T_flange_hand, craig_dh_transform,
                                        geometric_jacobian)
from panda_sim.model.panda_model import NEUTRAL_Q_RAD, PANDA_LIMITS


def test_zero_pose_flange_by_hand():
    # q = 0: z stacks 0.333 + 0.316 + 0.384 = 1.033, joint 4 offsets +0.0825 then -0.0825 in x,
    # joint 7 adds a = 0.088 in x, and the flange is 0.107 below (link7's z points down).
    T = T_base_flange(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0.088, 0.0, 1.033 - 0.107], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-12)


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
