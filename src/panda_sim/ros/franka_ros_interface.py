"""franka_ros 0.7.1's own interface of one simulated arm, beside panda_simulator's.

Under the robot's root namespace (``/`` or ``/<robot>/``), with franka_msgs 0.7.1's types:

* franka_state_controller's topics, at ``~franka_state_publish_rate_hz`` of simulated time
  (franka_ros's ``publish_rate``, 30 Hz), each of the instant of a published RobotState:
  ``franka_state_controller/franka_states`` (FrankaState), ``franka_state_controller/F_ext``
  (WrenchStamped, K_F_ext_hat_K in ``panda_K``), ``franka_state_controller/joint_states`` and
  ``franka_state_controller/joint_states_desired`` (the 7 arm joints), and TF
  panda_link8 -> panda_EE (F_T_EE) -> panda_K (EE_T_K);
* franka_control's services ``franka_control/set_load``, ``set_EE_frame``, ``set_K_frame``,
  ``set_force_torque_collision_behavior``, ``set_full_collision_behavior``,
  ``set_joint_impedance`` and ``set_cartesian_impedance``: each refused with libfranka's error
  string while a controller runs (robot mode MOVE), as the robot does.

The numbers are :mod:`panda_sim.sim.franka_state`'s; this module copies them into messages.
"""
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped, WrenchStamped
from sensor_msgs.msg import JointState

from panda_sim.model import interface_names as names
from panda_sim.model import robot_modes
from panda_sim.model.kinematics import T_flange_hand
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.model.pose_math import pose_from_transform
from panda_sim.model.throttle import PeriodGate
from panda_sim.msg import FrankaState
from panda_sim.ros.state_messages import errors_message
from panda_sim.sim import franka_state as fs
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.joint_command import TORQUE_MODE
from panda_sim.srv import (SetCartesianImpedance, SetCartesianImpedanceResponse, SetEEFrame,
                           SetEEFrameResponse, SetForceTorqueCollisionBehavior,
                           SetForceTorqueCollisionBehaviorResponse, SetFullCollisionBehavior,
                           SetFullCollisionBehaviorResponse, SetJointImpedance,
                           SetJointImpedanceResponse, SetKFrame, SetKFrameResponse, SetLoad,
                           SetLoadResponse)

#: franka_example_controllers' controllers the controller manager can report, by name
CONTROLLER_TYPES = {names.CARTESIAN_IMPEDANCE_CONTROLLER:
                    "franka_example_controllers/CartesianImpedanceExampleController"}


def _transform_msg(parent, child, T, stamp):
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id, t.child_frame_id = parent, child
    pose = pose_from_transform(T)
    tr, r, q = t.transform.translation, t.transform.rotation, pose.orientation_quat
    tr.x, tr.y, tr.z = pose.position_m.tolist()
    r.x, r.y, r.z, r.w = q.x, q.y, q.z, q.w
    return t


class FrankaRosInterface:
    """franka_ros's topics and services of one arm.

    :param context: the simulator's :class:`~panda_sim.ros.sim_context.SimContext`.
    :param sim_arm: the arm's :class:`~panda_sim.sim.world.SimulatedArm`.
    :param robot_names: its :class:`~panda_sim.model.interface_names.RobotNames`.
    :param prefix: its joints' and frames' prefix ("" or "robot1/").
    :param controller_manager: its :class:`~panda_sim.ros.controller_manager_services.ControllerManagerServices`.
    :param setup: the :class:`~panda_sim.sim.simulator_setup.SimulatorSetup`: franka_state_controller's
        rate (simulated time), the estimate's sign convention, and the franka_example_controllers
        controller the controller manager reports for torque commands, which runs only while
        started (``~franka_controller``), or "none".
    """

    def __init__(self, context, sim_arm, robot_names, prefix, controller_manager, setup):
        controller = setup.franka_controller
        if controller != "none":
            controller_manager.book.add_exclusive(controller, CONTROLLER_TYPES[controller],
                                                  TORQUE_MODE)
        self.context = context
        self.sim = sim_arm
        self.prefix = prefix
        self.force_sign = setup.estimator.force_sign
        self.frames = fs.FrankaFrames()
        self.gate = PeriodGate.from_rate_hz(setup.franka_state_publish_rate_hz)
        self.hand = fs.hand_inertia_in_flange()
        self.T_flange_sim_ee = T_flange_hand(tcp=sim_arm.model.ee_tcp)
        self.frame = {"flange_frame": prefix + names.FLANGE_FRAME,
                      "ee_frame": prefix + names.EE_FRAME, "k_frame": prefix + names.K_FRAME,
                      "base_frame": prefix + names.BASE_FRAME}
        self.state = FrankaState()
        self.state.header.frame_id = self.frame["base_frame"]
        self.f_ext = WrenchStamped()
        self.f_ext.header.frame_id = self.frame["k_frame"]
        joints = [prefix + n for n in ARM_JOINT_NAMES]
        self.js, self.js_d = JointState(name=joints), JointState(name=joints)
        self.pub_state = rospy.Publisher(robot_names.franka_states, FrankaState, queue_size=1)
        self.pub_f_ext = rospy.Publisher(robot_names.franka_f_ext, WrenchStamped, queue_size=1)
        self.pub_js = rospy.Publisher(robot_names.franka_joint_states, JointState, queue_size=1)
        self.pub_js_d = rospy.Publisher(robot_names.franka_joint_states_desired, JointState,
                                        queue_size=1)
        self.tf = tf2_ros.TransformBroadcaster()
        handlers = {
            "set_load": (SetLoad, SetLoadResponse, self._set_load),
            "set_EE_frame": (SetEEFrame, SetEEFrameResponse, self._set_ee_frame),
            "set_K_frame": (SetKFrame, SetKFrameResponse, self._set_k_frame),
            "set_force_torque_collision_behavior": (
                SetForceTorqueCollisionBehavior, SetForceTorqueCollisionBehaviorResponse,
                self._set_collision),
            "set_full_collision_behavior": (SetFullCollisionBehavior,
                                            SetFullCollisionBehaviorResponse, self._set_collision),
            "set_joint_impedance": (SetJointImpedance, SetJointImpedanceResponse,
                                    self._set_joint_impedance),
            "set_cartesian_impedance": (SetCartesianImpedance, SetCartesianImpedanceResponse,
                                        self._set_cartesian_impedance)}
        for name in names.FRANKA_CONTROL_SERVICES:
            srv, response, handler = handlers[name]
            rospy.Service(robot_names.franka_control(name), srv,
                          lambda req, n=name, h=handler, r=response: self._serve(n, r, h, req))

    # -- services --------------------------------------------------------------------------
    def _serve(self, name, response_class, handler, req):
        """Refuse while a controller runs (franka's string); else apply ``handler`` under the
        simulator's lock (a ValueError: refused, nothing changed)."""
        with self.context.lock:
            if self.sim.robot.status.robot_mode == robot_modes.MOVE:
                error = fs.not_idle_error(name)
            else:
                try:
                    handler(req)
                    error = ""
                except ValueError as e:
                    error = f"{name}: {e}; nothing changed"
        if error:
            self.context.reject("franka_control/" + name, f"{self.prefix}{error}")
            return response_class(False, error)
        rospy.loginfo("panda_sim: %sfranka_control/%s done", self.prefix, name)
        return response_class(True, "")

    def _set_load(self, req):
        load = fs.Load.from_request(req.mass, req.F_x_center_load, req.load_inertia)
        self.sim.set_load(load.mass_kg, load.com_flange_m, load.inertia_kgm2)
        self.frames.load = load

    def _set_ee_frame(self, req):
        self.frames.F_T_EE = fs.transform_from_column_major(req.F_T_EE, "F_T_EE")

    def _set_k_frame(self, req):
        self.frames.EE_T_K = fs.transform_from_column_major(req.EE_T_K, "EE_T_K")

    def _set_collision(self, req):
        """Both services set the one set of thresholds: the nominal ones (the simulated
        robot does not tell acceleration phases apart; those are checked, then unused)."""
        sim = self.sim
        if hasattr(req, "lower_torque_thresholds_acceleration"):
            ContactThresholds(req.lower_torque_thresholds_acceleration,
                              req.upper_torque_thresholds_acceleration,
                              req.lower_force_thresholds_acceleration,
                              req.upper_force_thresholds_acceleration).validated()
        sim.set_contact_thresholds(ContactThresholds.from_collision_behavior(
            req, collision_reflex=sim.contact_thresholds.collision_reflex))

    def _set_joint_impedance(self, req):
        self.sim.robot.set_position_loop_stiffness(req.joint_stiffness)

    def _set_cartesian_impedance(self, req):
        k = np.asarray(req.cartesian_stiffness, dtype=float)
        if k.shape != (6,) or not np.all(np.isfinite(k)) or np.any(k < 0):
            raise ValueError(f"cartesian_stiffness must be 6 finite values >= 0, got {list(k)}")
        self.frames.cartesian_stiffness = k   # stored and reported; no Cartesian loop
        rospy.loginfo("panda_sim: %sCartesian stiffness %s (N/m, Nm/rad) stored; the simulated "
                      "robot has no internal Cartesian impedance loop", self.prefix,
                      k.tolist())

    # -- per published state ---------------------------------------------------------------
    def publish(self, stamp, sim_time_s):
        """At the rate: franka_state_controller's messages of this state (under the lock)."""
        if not self.gate.due(sim_time_s):
            return
        sim = self.sim
        fields = fs.franka_state_fields(
            sim_time_s, sim.terms, sim.robot.status, self.T_flange_sim_ee, sim.T_base_ee_d,
            sim.estimate, sim.contact, self.frames, self.hand, self.force_sign,
            sim.watchdog.success_rate)
        msg = self.state
        msg.header.stamp = stamp
        for key in ("current_errors", "last_motion_errors"):
            setattr(msg, key, errors_message(fields.pop(key)))
        for key, value in fields.items():
            setattr(msg, key, value)
        self.pub_state.publish(msg)
        w = self.f_ext
        w.header.stamp = stamp
        k = fields["K_F_ext_hat_K"]
        w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = k[:3]
        w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = k[3:]
        self.pub_f_ext.publish(w)
        for js, q, dq, tau in ((self.js, "q", "dq", "tau_J"),
                               (self.js_d, "q_d", "dq_d", "tau_J_d")):
            js.header.stamp = stamp
            js.position, js.velocity, js.effort = fields[q], fields[dq], fields[tau]
        self.pub_js.publish(self.js)
        self.pub_js_d.publish(self.js_d)
        self.tf.sendTransform([
            _transform_msg(self.frame["flange_frame"], self.frame["ee_frame"],
                           self.frames.F_T_EE, stamp),
            _transform_msg(self.frame["ee_frame"], self.frame["k_frame"], self.frames.EE_T_K,
                           stamp)])
