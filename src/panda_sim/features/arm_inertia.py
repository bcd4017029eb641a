"""The arm's translational Cartesian inertia: from a Jacobian and a mass matrix, and the Panda's
at the neutral pose from the identified model (Gaz et al. 2019) with the DH kinematics.

The inertia a task-space law acting on the end effector moves: what the path feasibility check
and the tracking prediction (:mod:`panda_sim.features.tracking_prediction`) put into the
closed loop. No ROS.
"""
import functools

import numpy as np

from panda_sim.model.kinematics import T_flange_hand, geometric_jacobian, link_transforms
from panda_sim.model.operational_space import cartesian_inertia
from panda_sim.model.panda_model import IDENTIFIED_INERTIALS, NEUTRAL_Q_RAD

__all__ = ["cartesian_inertia_kg", "neutral_cartesian_inertia_kg"]


def cartesian_inertia_kg(jacobian, mass_matrix):
    """Translational Cartesian inertia (3x3, kg): the translational block of the exact 6x6
    ``Lambda = (J M^-1 J^T)^-1`` (:func:`~panda_sim.model.operational_space.cartesian_inertia`
    without regularisation), the inertia felt with the orientation held (the thesis's
    controller also servoes orientation). ``jacobian`` is 6xn (linear rows first),
    ``mass_matrix`` nxn.
    """
    return cartesian_inertia(jacobian, mass_matrix, regularisation=0.0)[0][:3, :3]


def _identified_mass_matrix(q_rad):
    """Joint-space mass matrix (7x7, kg m^2) of the identified model (Gaz et al. 2019).

    ``M = sum_b m_b Jv_b^T Jv_b + Jw_b^T R_b I_b R_b^T Jw_b`` over links 1-7, the hand and the
    fingers (placed at the hand's centre line 0.0584 m out, their opening ignored: 15 g
    each), with the DH kinematics. It agrees with PyBullet's ``calculateMassMatrix`` on the
    simulator's URDF to about 5e-5 kg m^2.
    """
    Ts = link_transforms(q_rad)  # panda_link1 ... panda_link7, then the flange
    hand = Ts[7] @ T_flange_hand()
    fingers = hand.copy()
    fingers[:3, 3] = hand[:3, 3] + 0.0584 * hand[:3, 2]
    bodies = [(f"panda_link{i + 1}", Ts[i], i + 1) for i in range(7)]
    bodies += [("panda_hand", hand, 7), ("panda_leftfinger", fingers, 7),
               ("panda_rightfinger", fingers, 7)]
    axes = [T[:3, 2] for T in Ts[:7]]
    origins = [T[:3, 3] for T in Ts[:7]]
    M = np.zeros((7, 7))
    for name, T, moved_by in bodies:
        inertial = IDENTIFIED_INERTIALS[name]
        R = T[:3, :3]
        com = T[:3, 3] + R @ np.asarray(inertial.com_m)
        Jv, Jw = np.zeros((3, 7)), np.zeros((3, 7))
        for i in range(moved_by):
            Jv[:, i] = np.cross(axes[i], com - origins[i])
            Jw[:, i] = axes[i]
        ixx, iyy, izz, ixy, ixz, iyz = inertial.inertia
        I_link = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        M += inertial.mass_kg * Jv.T @ Jv + Jw.T @ (R @ I_link @ R.T) @ Jw
    return M


@functools.lru_cache(maxsize=1)
def _neutral_inertia():
    q = NEUTRAL_Q_RAD
    inertia = cartesian_inertia_kg(geometric_jacobian(q), _identified_mass_matrix(q))
    inertia = 0.5 * (inertia + inertia.T)
    inertia.setflags(write=False)
    return inertia


def neutral_cartesian_inertia_kg():
    """The Panda's translational Cartesian inertia at the neutral pose (3x3, kg, base frame).

    ``cartesian_inertia_kg(J, M)`` at franka_ros_interface's neutral pose
    (``panda_model.NEUTRAL_Q_RAD``) for the panda_hand point (panda_simulator's EE), with the
    DH Jacobian and the identified model's mass matrix: about ``diag(11.0, 4.3, 5.1)`` kg
    with a 1.1 kg x-z coupling, i.e. 4.7 kg along a circle in the y-z plane. The default of
    :func:`~panda_sim.features.path_feasibility.check_path_feasibility` and
    :func:`~panda_sim.features.tracking_prediction.predict_tracking` when no inertia is given.
    Computed once (a few ms); returns a copy.
    """
    return _neutral_inertia().copy()
