"""Forward kinematics of the Panda from the DH table of thesis Fig. 3.5 (Craig's convention).

Used to check the simulated model's kinematics and to compute end-effector frames without a
simulator. Transforms are 4x4 homogeneous matrices named ``T_<from>_<to>``.
"""
import numpy as np

from panda_sim.model.panda_model import DH_CRAIG, DH_FLANGE, HAND_TCP_OFFSET_M, HAND_YAW_RAD


def craig_dh_transform(a_m, d_m, alpha_rad, theta_rad):
    """One modified-DH joint transform Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    ca, sa = np.cos(alpha_rad), np.sin(alpha_rad)
    ct, st = np.cos(theta_rad), np.sin(theta_rad)
    return np.array([
        [ct, -st, 0.0, a_m],
        [st * ca, ct * ca, -sa, -d_m * sa],
        [st * sa, ct * sa, ca, d_m * ca],
        [0.0, 0.0, 0.0, 1.0],
    ])


def link_transforms(q_rad):
    """``T_link0_linki`` for i = 1..8 (8 is the flange), from the 7 joint angles."""
    q = np.asarray(q_rad, dtype=float)
    if q.shape != (7,):
        raise ValueError(f"expected 7 joint positions, got shape {q.shape}")
    T = np.eye(4)
    out = []
    for (a, d, alpha), theta in zip(DH_CRAIG, q):
        T = T @ craig_dh_transform(a, d, alpha, theta)
        out.append(T)
    a, d, alpha = DH_FLANGE
    out.append(T @ craig_dh_transform(a, d, alpha, 0.0))
    return out


def T_flange_hand(tcp=False):
    """Flange (panda_link8) to panda_hand: -pi/4 about z; with ``tcp`` also 0.1034 m along z."""
    c, s = np.cos(HAND_YAW_RAD), np.sin(HAND_YAW_RAD)
    T = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, HAND_TCP_OFFSET_M if tcp else 0.0],
                  [0, 0, 0, 1.0]])
    return T


def T_base_flange(q_rad):
    """Flange pose in panda_link0."""
    return link_transforms(q_rad)[-1]


def T_base_ee(q_rad, tcp=False):
    """End-effector pose: panda_hand (panda_simulator's tip) or, with ``tcp``, the hand TCP."""
    return T_base_flange(q_rad) @ T_flange_hand(tcp)


def geometric_jacobian(q_rad, T_flange_point=None):
    """6x7 geometric Jacobian (linear; angular) in the base frame at a point on the flange.

    ``T_flange_point`` places the point (default: the flange origin).
    """
    Ts = link_transforms(q_rad)
    T_point = Ts[-1] @ (np.eye(4) if T_flange_point is None else T_flange_point)
    p = T_point[:3, 3]
    J = np.zeros((6, 7))
    for i in range(7):
        z = Ts[i][:3, 2]
        o = Ts[i][:3, 3]
        J[:3, i] = np.cross(z, p - o)
        J[3:, i] = z
    return J
