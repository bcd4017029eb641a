"""Constants of the Franka Emika Panda: joints, limits, DH table, identified dynamics.

Sources:

* joint and Cartesian limits: Franka's control-parameters documentation;
* DH table: thesis Fig. 3.5, in Craig's (modified) convention;
* inertials and friction: Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca, "Dynamic
  Identification of the Franka Emika Panda Robot With Retrieval of Feasible Parameters Using
  Penalty-Based Optimization", IEEE RA-L 2019 (also franka_ros ``inertial.yaml``).

Everything here is data; no rospy, no PyBullet.
"""
from dataclasses import dataclass

import numpy as np

ARM_JOINT_NAMES = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINT_NAMES = ("panda_finger_joint1", "panda_finger_joint2")
LINK_NAMES = tuple(f"panda_link{i}" for i in range(0, 9)) + (
    "panda_hand", "panda_leftfinger", "panda_rightfinger")
N_JOINTS = 7

#: panda_simulator's neutral pose (rad; its robot_details.yaml ``/robot_config/neutral_pose``,
#: which franka_ros_interface's ``move_to_neutral`` reads): the simulator's start pose too.
NEUTRAL_Q_RAD = np.array([-0.017792060227770554, -0.7601235411041661, 0.019782607023391807,
                          -2.342050140544315, 0.029840531355804868, 1.5411935298621688,
                          0.7534486589746342])


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits, arrays of 7 in joint order."""

    q_min_rad: np.ndarray
    q_max_rad: np.ndarray
    dq_max_radps: np.ndarray
    ddq_max_radps2: np.ndarray
    dddq_max_radps3: np.ndarray
    tau_max_nm: np.ndarray
    dtau_max_nmps: np.ndarray


PANDA_LIMITS = JointLimits(
    q_min_rad=np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]),
    q_max_rad=np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]),
    dq_max_radps=np.array([2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100]),
    ddq_max_radps2=np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]),
    dddq_max_radps3=np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]),
    tau_max_nm=np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]),
    dtau_max_nmps=np.full(7, 1000.0),
)

#: How far beyond the software limits the simulated mechanical end stops sit (rad).
MECHANICAL_STOP_MARGIN_RAD = 0.05

#: Cartesian limits of the end effector.
CARTESIAN_MAX_SPEED_MPS = 1.7
CARTESIAN_MAX_ACCEL_MPS2 = 13.0
CARTESIAN_MAX_JERK_MPS3 = 6500.0
CARTESIAN_MAX_ANGULAR_SPEED_RADPS = 2.5
CARTESIAN_MAX_ANGULAR_ACCEL_RADPS2 = 25.0
CARTESIAN_MAX_ANGULAR_JERK_RADPS3 = 12500.0

#: Modified (Craig) DH parameters per joint: (a_{i-1} m, d_i m, alpha_{i-1} rad).
#: Each joint transform is Rx(alpha) Tx(a) Rz(theta) Tz(d). The last row is the flange
#: (panda_link8), a fixed transform with theta = 0.
DH_CRAIG = (
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -np.pi / 2),
    (0.0, 0.316, np.pi / 2),
    (0.0825, 0.0, np.pi / 2),
    (-0.0825, 0.384, -np.pi / 2),
    (0.0, 0.0, np.pi / 2),
    (0.088, 0.0, np.pi / 2),
)
DH_FLANGE = (0.0, 0.107, 0.0)

#: panda_hand sits at the flange, rotated -pi/4 about z; its TCP 0.1034 m further along z.
HAND_YAW_RAD = -np.pi / 4
HAND_TCP_OFFSET_M = 0.1034


@dataclass(frozen=True)
class LinkInertial:
    """Mass (kg), centre of mass in the link frame (m) and inertia about it (kg m^2)."""

    mass_kg: float
    com_m: tuple
    inertia: tuple  # ixx, iyy, izz, ixy, ixz, iyz


#: Gaz et al. 2019 identified parameters (link frames are the URDF/DH frames).
IDENTIFIED_INERTIALS = {
    "panda_link0": LinkInertial(0.629769, (-0.041018, -0.00014, 0.049974),
                                (0.00315, 0.00388, 0.004285, 8.2904e-07, 0.00015, 8.2299e-06)),
    "panda_link1": LinkInertial(4.970684, (0.003875, 0.002081, -0.04762),
                                (0.70337, 0.70661, 0.009117, -0.000139, 0.006772, 0.019169)),
    "panda_link2": LinkInertial(0.646926, (-0.003141, -0.02872, 0.003495),
                                (0.007962, 0.02811, 0.025995, -0.003925, 0.010254, 0.000704)),
    "panda_link3": LinkInertial(3.228604, (0.027518, 0.039252, -0.066502),
                                (0.037242, 0.036155, 0.01083, -0.004761, -0.011396, -0.012805)),
    "panda_link4": LinkInertial(3.587895, (-0.05317, 0.104419, 0.027454),
                                (0.025853, 0.019552, 0.028323, 0.007796, -0.001332, 0.008641)),
    "panda_link5": LinkInertial(1.225946, (-0.011953, 0.041065, -0.038437),
                                (0.035549, 0.029474, 0.008627, -0.002117, -0.004037, 0.000229)),
    "panda_link6": LinkInertial(1.666555, (0.060149, -0.014117, -0.010517),
                                (0.001964, 0.004354, 0.005433, 0.000109, -0.001158, 0.000341)),
    "panda_link7": LinkInertial(0.735522, (0.010517, -0.004252, 0.061597),
                                (0.012516, 0.010027, 0.004815, -0.000428, -0.001196, -0.000741)),
    "panda_hand": LinkInertial(0.73, (-0.01, 0.0, 0.03), (0.001, 0.0025, 0.0017, 0.0, 0.0, 0.0)),
    "panda_leftfinger": LinkInertial(0.015, (0.0, 0.0, 0.0), (2.375e-06, 2.375e-06, 7.5e-07, 0, 0, 0)),
    "panda_rightfinger": LinkInertial(0.015, (0.0, 0.0, 0.0), (2.375e-06, 2.375e-06, 7.5e-07, 0, 0, 0)),
}

#: Friction model tau_f(dq) = A / (1 + exp(-alpha (dq + s))) - A / (1 + exp(-alpha s)).
FRICTION_A_NM = np.array([0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489])
FRICTION_S_RADPS = np.array([0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526])
FRICTION_ALPHA_SPRAD = np.array([5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336])


def friction_torque_nm(dq_radps):
    """Identified joint friction (Gaz et al. 2019) at joint velocities ``dq_radps`` (Nm).

    It has the sign of the velocity: it is the torque a drive must add to overcome friction,
    so the friction torque acting on the link is its negative. Zero at rest by construction.
    """
    dq = np.asarray(dq_radps, dtype=float)
    return FRICTION_A_NM / (1.0 + np.exp(_MINUS_FRICTION_ALPHA_SPRAD * (dq + FRICTION_S_RADPS))) \
        - _FRICTION_AT_REST_NM


#: the sigmoid of :func:`friction_torque_nm` at rest, the offset that makes it zero there
_FRICTION_AT_REST_NM = FRICTION_A_NM / (1.0 + np.exp(-FRICTION_ALPHA_SPRAD * FRICTION_S_RADPS))
_MINUS_FRICTION_ALPHA_SPRAD = -FRICTION_ALPHA_SPRAD


#: panda_simulator's arm, as its description had it when the thesis ran it
#: (justagist/franka_panda_description @ 62335618e7f141755524836c738efe9c01396440, 2021-06-02,
#: ``robots/panda_arm.xacro`` and ``robots/hand.xacro``, loaded by ``panda_arm_hand.urdf.xacro``
#: with ``load_gazebo``; the repository's last commit, 2021-10, changes collision meshes only):
#: the identified links 1-7 (Gaz et al.), except panda_link1's centre of mass at z = -0.175 m
#: (along joint 1's axis: no effect on the dynamics); panda_link0 3.06 kg with 0.3 kg m^2
#: (fixed to the world: no effect either); a 0.73 kg hand and 0.1 kg fingers with their own
#: centres of mass and inertias; panda_link8 massless.
GAZEBO_INERTIALS = dict(
    IDENTIFIED_INERTIALS,
    panda_link0=LinkInertial(3.06, (0.0, 0.0, 0.0), (0.3, 0.3, 0.3, 0.0, 0.0, 0.0)),
    panda_link1=LinkInertial(4.970684, (0.003875, 0.002081, -0.175),
                             IDENTIFIED_INERTIALS["panda_link1"].inertia),
    panda_hand=LinkInertial(0.73, (0.0, 0.0015244, 0.0275912),
                            (0.00278560230025, 0.000400033405336, 0.00256378041832, 0.0, 0.0, 0.0)),
    panda_leftfinger=LinkInertial(0.1, (0.0, 0.0145644, 0.0227941),
                                  (3.01220925051e-05, 2.95873808038e-05, 6.95125211657e-06,
                                   0.0, 0.0, 0.0)),
    panda_rightfinger=LinkInertial(0.1, (0.0, -0.0145644, 0.0227941),
                                   (3.01220925051e-05, 2.95873808038e-05, 6.95125211657e-06,
                                    0.0, 0.0, 0.0)),
)
#: Its joints' viscous damping (Nm s/rad; the same revision's ``<dynamics damping>``). Its
#: ``friction`` attributes (5/2/2/0.5/1/0.5/0.5 Nm) never acted between the limits: the
#: description sets ``<implicitSpringDamper>`` on panda_joint1-7 (``robots/panda.gazebo.xacro``),
#: Gazebo-classic then emulates the damping by setting both of ODE's joint stops to the current
#: angle, and ODE switches a joint's motor off while its stops are equal
#: (https://github.com/gazebosim/gazebo-classic/issues/2257), the motor being how Gazebo
#: applies a joint's dry friction. So the arm has no dry friction.
GAZEBO_JOINT_DAMPING_NMSPRAD = np.array([10.0, 5.0, 5.0, 1.0, 2.0, 1.0, 1.0])
