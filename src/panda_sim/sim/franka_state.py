"""franka_ros's view of the simulated robot: the frames, the load and the state that
franka_state_controller publishes (franka_msgs/FrankaState, libfranka's ``franka::RobotState``).

No ROS here: :func:`franka_state_fields` returns the message's fields as plain values, which
:mod:`panda_sim.ros.franka_ros_interface` copies into the message.

Frames (libfranka's)
    F is the flange (panda_link8), EE the end effector (``F_T_EE``, default franka's hand TCP:
    0.1034 m along z, -pi/4 about z), K the stiffness frame (``EE_T_K``, default identity).
    ``O_T_EE = O_T_F F_T_EE``, whatever panda_simulator's hand frame (``ee_frame``) is.

Wrenches
    The simulator's estimate is the wrench at its own EE point (panda_hand or the TCP) in the
    sign ``force_sign`` picks. franka's ``O_F_ext_hat_K`` and ``K_F_ext_hat_K`` are the wrench
    at K's origin, in O and in K, in libfranka's sign (forces the robot applies to its
    environment are positive): :func:`franka_wrenches` moves the moment to K's origin, rotates
    into K and flips the sign when needed; ``tau_ext_hat_filtered`` takes the same sign.

Load
    :class:`Load` is what ``set_load`` tells the robot's model (mass, centre of mass in F,
    inertia about it); ``m_total``, ``F_x_Ctotal``, ``I_total`` combine it with the hand's.
"""
from dataclasses import dataclass, field

import numpy as np

from panda_sim.model.kinematics import T_flange_hand
from panda_sim.model.panda_model import IDENTIFIED_INERTIALS
from panda_sim.model.pose_math import pose_from_column_major
from panda_sim.model.force_sign import FORCE_SIGNS, ROBOT_ON_ENVIRONMENT

#: franka's default F_T_EE with the hand: the hand TCP
DEFAULT_F_T_EE = T_flange_hand(tcp=True)
DEFAULT_EE_T_K = np.eye(4)
#: libfranka's words for a command the robot refuses while it moves (libfranka-common's
#: ``CommandTraits<T>::kName`` and robot_impl.h's message), by franka_control service
IDLE_ONLY_COMMANDS = {
    "set_joint_impedance": "Set Joint Impedance",
    "set_cartesian_impedance": "Set Cartesian Impedance",
    "set_EE_frame": "Set NE to EE",
    "set_K_frame": "Set EE to K",
    "set_force_torque_collision_behavior": "Set Collision Behavior",
    "set_full_collision_behavior": "Set Collision Behavior",
    "set_load": "Set Load",
}


def not_idle_error(service):
    """The error a real Panda answers ``service`` with while a controller runs."""
    return (f"libfranka: {IDLE_ONLY_COMMANDS[service]} command rejected: command not possible "
            "in the current mode!")


def column_major(a):
    return np.asarray(a, dtype=float).flatten(order="F").tolist()


def transform_from_column_major(values, what):
    """A 4x4 homogeneous transform from 16 column-major values; ValueError (naming ``what``)
    unless it is one (:func:`~panda_sim.model.pose_math.pose_from_column_major`'s check)."""
    try:
        pose_from_column_major(values)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what} must be a homogeneous transform (16 values, column-major): "
                         f"{e}") from None
    return np.asarray(values, dtype=float).reshape(4, 4, order="F")


def hand_inertia_in_flange():
    """The hand's (with its fingers) mass, centre of mass and inertia in the flange frame
    (franka's ``m_ee``, ``F_x_Cee``, ``I_ee``)."""
    hand = IDENTIFIED_INERTIALS["panda_hand"]
    fingers = [IDENTIFIED_INERTIALS["panda_leftfinger"], IDENTIFIED_INERTIALS["panda_rightfinger"]]
    R = T_flange_hand()[:3, :3]
    ixx, iyy, izz, ixy, ixz, iyz = hand.inertia
    I_hand = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    mass = hand.mass_kg + sum(f.mass_kg for f in fingers)
    return mass, R @ np.asarray(hand.com_m), R @ I_hand @ R.T


@dataclass(frozen=True)
class Load:
    """A payload: mass (kg), centre of mass in F (m), inertia about it (kg m^2, 3x3)."""

    mass_kg: float = 0.0
    com_flange_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia_kgm2: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    @classmethod
    def from_request(cls, mass, F_x_center_load, load_inertia):
        """The load a ``set_load`` request asks for; ValueError if it is not one (mass finite
        and >= 0, 3 and 9 finite values, a symmetric inertia)."""
        m = float(mass)
        c = np.asarray(F_x_center_load, dtype=float)
        inertia = np.asarray(load_inertia, dtype=float)
        if not np.isfinite(m) or m < 0.0:
            raise ValueError(f"mass must be finite and >= 0 kg, got {mass}")
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ValueError(f"F_x_center_load must be 3 finite values (m), got {list(c)}")
        if inertia.shape != (9,) or not np.all(np.isfinite(inertia)):
            raise ValueError(f"load_inertia must be 9 finite values, got {list(inertia)}")
        inertia = inertia.reshape(3, 3, order="F")
        if not np.allclose(inertia, inertia.T, atol=1e-9):
            raise ValueError(f"load_inertia must be symmetric, got {inertia.tolist()}")
        return cls(m, c, inertia)


def combined_inertia(parts):
    """Mass, centre of mass and inertia about it of ``[(m, c, I), ...]`` (one frame)."""
    m = sum(p[0] for p in parts)
    if m <= 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    c = sum(p[0] * np.asarray(p[1], float) for p in parts) / m
    inertia = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        d = np.asarray(ci, float) - c
        inertia += np.asarray(Ii, float) + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, inertia


def libfranka_sign(force_sign):
    """The factor taking a value in ``force_sign``'s convention to libfranka's."""
    return FORCE_SIGNS[ROBOT_ON_ENVIRONMENT] / FORCE_SIGNS[force_sign]


def franka_wrenches(wrench_o, p_point_o, T_O_K, sign):
    """(``O_F_ext_hat_K``, ``K_F_ext_hat_K``): the wrench ``wrench_o`` (force, moment about
    ``p_point_o``, in O), times ``sign``, as the wrench at K's origin in O and in K."""
    w = sign * np.asarray(wrench_o, dtype=float)
    force = w[:3]
    moment = w[3:] + np.cross(np.asarray(p_point_o, float) - T_O_K[:3, 3], force)
    R = T_O_K[:3, :3]
    return np.r_[force, moment], np.r_[R.T @ force, R.T @ moment]


def elbow(q_rad):
    """libfranka's elbow: joint 3's position and the sign of joint 4."""
    return [float(q_rad[2]), -1.0 if q_rad[3] < 0 else 1.0]


@dataclass
class FrankaFrames:
    """What set_EE_frame, set_K_frame and set_load set, and the hand's own inertia."""

    F_T_EE: np.ndarray = field(default_factory=lambda: DEFAULT_F_T_EE.copy())
    EE_T_K: np.ndarray = field(default_factory=lambda: DEFAULT_EE_T_K.copy())
    load: Load = field(default_factory=Load)
    cartesian_stiffness: np.ndarray = field(default_factory=lambda: np.r_[np.full(3, 3000.0),
                                                                          np.full(3, 300.0)])


def franka_state_fields(sim_time_s, terms, status, T_flange_sim_ee, T_base_ee_d, estimate,
                        contact, frames, hand, force_sign, success_rate):
    """FrankaState's fields of one published instant, as ``{field: value}``.

    :param terms: the robot's model at the state (``DynamicsTerms``: q, dq, the simulator's EE
        pose ``T_base_ee``).
    :param status: the controller box's ``RobotStatus``.
    :param T_flange_sim_ee: the simulator's EE frame in F (panda_hand or its TCP).
    :param T_base_ee_d: the simulator's desired EE pose (O).
    :param estimate: the estimator's output (``tau_ext_filtered_nm``, ``wrench_o``).
    :param contact: the contact flags (``ContactFlags``).
    :param frames: :class:`FrankaFrames`; ``hand``: (m, c, I) of the hand in F.
    :param force_sign: the estimate's sign convention.
    :param success_rate: control_command_success_rate.
    The error flags are sets of names (``current_errors``, ``last_motion_errors``).
    """
    q, dq = terms.q_rad, terms.dq_radps
    F_T_sim = np.linalg.inv(T_flange_sim_ee)
    O_T_F = terms.T_base_ee @ F_T_sim
    O_T_EE = O_T_F @ frames.F_T_EE
    O_T_EE_d = T_base_ee_d @ F_T_sim @ frames.F_T_EE
    O_T_K = O_T_EE @ frames.EE_T_K
    sign = libfranka_sign(force_sign)
    o_f, k_f = franka_wrenches(estimate.wrench_o, terms.T_base_ee[:3, 3], O_T_K, sign)
    load = frames.load
    m_tot, c_tot, I_tot = combined_inertia(
        [hand, (load.mass_kg, load.com_flange_m, load.inertia_kgm2)])
    zeros6, zeros2 = [0.0] * 6, [0.0] * 2
    return dict(
        cartesian_collision=contact.cartesian_collision.tolist(),
        cartesian_contact=contact.cartesian_contact.tolist(),
        q=q.tolist(), q_d=status.q_d_rad.tolist(), dq=dq.tolist(),
        dq_d=status.dq_d_radps.tolist(), ddq_d=[0.0] * 7,
        theta=q.tolist(), dtheta=dq.tolist(),   # rigid joints: motor side = link side
        tau_J=status.tau_measured_nm.tolist(), dtau_J=status.dtau_nmps.tolist(),
        tau_J_d=status.tau_commanded_nm.tolist(),
        K_F_ext_hat_K=k_f.tolist(), O_F_ext_hat_K=o_f.tolist(),
        elbow=elbow(q), elbow_d=elbow(status.q_d_rad), elbow_c=zeros2, delbow_c=zeros2,
        ddelbow_c=zeros2,
        joint_collision=contact.joint_collision.tolist(),
        joint_contact=contact.joint_contact.tolist(),
        O_dP_EE_d=zeros6, O_dP_EE_c=zeros6, O_ddP_EE_c=zeros6,
        tau_ext_hat_filtered=(sign * np.asarray(estimate.tau_ext_filtered_nm)).tolist(),
        m_ee=float(hand[0]), F_x_Cee=list(map(float, hand[1])), I_ee=column_major(hand[2]),
        m_load=load.mass_kg, F_x_Cload=load.com_flange_m.tolist(),
        I_load=column_major(load.inertia_kgm2),
        m_total=m_tot, F_x_Ctotal=c_tot.tolist(), I_total=column_major(I_tot),
        O_T_EE=column_major(O_T_EE), O_T_EE_d=column_major(O_T_EE_d),
        O_T_EE_c=column_major(O_T_EE_d),
        F_T_EE=column_major(frames.F_T_EE), EE_T_K=column_major(frames.EE_T_K),
        time=float(sim_time_s), control_command_success_rate=float(success_rate),
        robot_mode=int(status.robot_mode),
        current_errors=set(status.errors), last_motion_errors=set(status.last_motion_errors))
