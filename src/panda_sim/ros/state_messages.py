"""Filling franka_core_msgs-compatible state messages from the simulated robot.

Message objects are built once and refilled each cycle; arrays are column-major as libfranka
vectorises them.
"""
import numpy as np
from sensor_msgs.msg import JointState

from panda_sim.msg import EndPointState, Errors, JointLimits, RobotState
from panda_sim.model.panda_model import ARM_JOINT_NAMES, FINGER_JOINT_NAMES, PANDA_LIMITS
from panda_sim.model.kinematics import T_flange_hand
from panda_sim.sim.franka_state import column_major, hand_inertia_in_flange

ERROR_FIELDS = Errors.__slots__


def errors_message(flags):
    msg = Errors()
    for name in flags:
        setattr(msg, name, True)
    return msg


class StateMessageBuilder:
    """Builds RobotState, EndPointState and JointState for one arm.

    :param ee_tcp: whether the EE frame is the hand TCP (else panda_hand).
    :param finger_opening_m: finger joint positions reported until :meth:`fill` is given them.
    :param prefix: joint-name prefix for several robots.
    """

    def __init__(self, ee_tcp, finger_opening_m, prefix="", frame_id="panda_link0"):
        self.robot_state = RobotState()
        self.tip_state = EndPointState()
        self.joint_state = JointState()
        self.joint_state.name = [prefix + n for n in ARM_JOINT_NAMES + FINGER_JOINT_NAMES]
        self._fingers = [finger_opening_m, finger_opening_m]
        self.frame_id = prefix + frame_id
        F_T_EE = T_flange_hand(tcp=ee_tcp)
        rs = self.robot_state
        rs.header.frame_id = self.frame_id
        rs.F_T_EE = column_major(F_T_EE)
        rs.F_T_NE = column_major(F_T_EE)
        rs.NE_T_EE = column_major(np.eye(4))
        rs.EE_T_K = column_major(np.eye(4))
        m_ee, c_ee, I_ee = hand_inertia_in_flange()
        rs.m_ee, rs.m_load, rs.m_total = m_ee, 0.0, m_ee
        rs.F_x_Cee = c_ee.tolist()
        rs.F_x_Cload = [0.0] * 3
        rs.F_x_Ctotal = c_ee.tolist()
        rs.I_ee = column_major(I_ee)
        rs.I_load = [0.0] * 9
        rs.I_total = column_major(I_ee)
        self.tip_state.header.frame_id = self.frame_id
        for w in (self.tip_state.O_F_ext_hat_K, self.tip_state.K_F_ext_hat_K):
            w.header.frame_id = self.frame_id
        self.tip_state.K_F_ext_hat_K.header.frame_id = prefix + ("panda_EE" if ee_tcp else "panda_hand")
        self._zeros7 = [0.0] * 7
        self._errors_cache = {}

    def fill(self, stamp, sim_time_s, terms, status, tau_ext_nm=None, wrench_o=None,
             wrench_k=None, contact=None, finger_q_m=None, finger_dq_mps=None,
             T_base_ee_d=None):
        """Refill all three messages and return them (RobotState, EndPointState, JointState).

        :param terms: the robot's model at the published state (``DynamicsTerms``): q, dq, M,
            C dq, g, J and the EE pose all of that one instant.
        :param T_base_ee_d: the desired EE pose of that instant (``O_T_EE_d``; the simulated
            arm's ``T_base_ee_d``); None or ``terms.T_base_ee`` itself: the measured pose.
        :param finger_q_m, finger_dq_mps: the finger joints' positions and velocities (two
            each) for the JointState.
        """
        rs = self.fill_robot_state(stamp, sim_time_s, terms, status, tau_ext_nm, contact,
                                   T_base_ee_d)
        tip = self.fill_tip_state(stamp, terms, wrench_o, wrench_k)
        js = self.fill_joint_state(stamp, terms, status, finger_q_m, finger_dq_mps)
        return rs, tip, js

    def fill_robot_state(self, stamp, sim_time_s, terms, status, tau_ext_nm=None, contact=None,
                         T_base_ee_d=None):
        """Refill and return the RobotState (the arguments as :meth:`fill`'s)."""
        dq, jacobian = terms.dq_radps, terms.jacobian_ee
        rs = self.robot_state
        rs.header.stamp = stamp
        rs.time = sim_time_s
        rs.O_dP_EE = (jacobian.dot(dq)).tolist()
        rs.q_d = status.q_d_rad.tolist()
        rs.dq_d = status.dq_d_radps.tolist()
        rs.tau_J_d = status.tau_commanded_nm.tolist()
        rs.dtau_J = status.dtau_nmps.tolist()
        rs.gravity = terms.gravity_nm.tolist()
        rs.coriolis = terms.coriolis_nm.tolist()
        rs.mass_matrix = terms.mass_matrix.ravel(order="F").tolist()
        rs.O_Jac_EE = jacobian.ravel(order="F").tolist()
        measured = T_base_ee_d is None or T_base_ee_d is terms.T_base_ee
        rs.O_T_EE_d = (terms.T_base_ee if measured else T_base_ee_d).ravel(order="F").tolist()
        rs.tau_ext_hat_filtered = self._zeros7 if tau_ext_nm is None else tau_ext_nm.tolist()
        if contact is not None:
            rs.joint_contact = contact.joint_contact.tolist()
            rs.joint_collision = contact.joint_collision.tolist()
            rs.cartesian_contact = contact.cartesian_contact.tolist()
            rs.cartesian_collision = contact.cartesian_collision.tolist()
        rs.robot_mode = status.robot_mode
        rs.current_errors = self._errors(status.errors)
        rs.last_motion_errors = self._errors(status.last_motion_errors)
        return rs

    def fill_tip_state(self, stamp, terms, wrench_o=None, wrench_k=None):
        """Refill and return the EndPointState: the measured EE pose and the estimated wrench
        in O and in K."""
        tip = self.tip_state
        tip.header.stamp = stamp
        tip.O_T_EE = terms.T_base_ee.ravel(order="F").tolist()
        for w, v in ((tip.O_F_ext_hat_K, wrench_o), (tip.K_F_ext_hat_K, wrench_k)):
            w.header.stamp = stamp
            v = self._zeros7[:6] if v is None else v.tolist()
            w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = v[:3]
            w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = v[3:]
        return tip

    def fill_joint_state(self, stamp, terms, status, finger_q_m=None, finger_dq_mps=None):
        """Refill and return the JointState: 7 arm joints (effort: the measured torque) and
        the two fingers."""
        js = self.joint_state
        js.header.stamp = stamp
        if finger_q_m is not None:
            self._fingers = list(finger_q_m)
        js.position = terms.q_rad.tolist() + self._fingers
        js.velocity = terms.dq_radps.tolist() + (list(finger_dq_mps) if finger_dq_mps is not None
                                                 else [0.0, 0.0])
        js.effort = status.tau_measured_nm.tolist() + [0.0, 0.0]
        return js

    def _errors(self, flags):
        """An Errors message of these flags, built once per set of flags (not refilled)."""
        key = frozenset(flags)
        msg = self._errors_cache.get(key)
        if msg is None:
            if len(self._errors_cache) > 64:
                self._errors_cache.clear()
            msg = self._errors_cache[key] = errors_message(key)
        return msg


def joint_limits_message(prefix=""):
    msg = JointLimits()
    msg.joint_names = [prefix + n for n in ARM_JOINT_NAMES]
    msg.position_lower = PANDA_LIMITS.q_min_rad.tolist()
    msg.position_upper = PANDA_LIMITS.q_max_rad.tolist()
    msg.velocity = PANDA_LIMITS.dq_max_radps.tolist()
    msg.accel = PANDA_LIMITS.ddq_max_radps2.tolist()
    msg.effort = PANDA_LIMITS.tau_max_nm.tolist()
    return msg
