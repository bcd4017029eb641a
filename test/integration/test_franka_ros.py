#!/usr/bin/env python3
"""A client written only against franka_ros 0.7.1's names and franka_msgs (plus ros_control's
controller manager, dynamic_reconfigure, tf2 and control_msgs, as franka_ros users have them),
run against launch/franka_sim.launch's defaults (franka_ros.test).

It reads franka_states and F_ext; finds set_load refused while the controller runs, stops it
with switch_controller, sets the load the plant carries (the at-rest residual drops); lowers the collision thresholds below the at-rest residual
(the collision reflex on, as franka_control's) and recovers through error_recovery; starts the
controller again and drives the equilibrium pose as franka_example_controllers'
interactive_marker.py does (start pose from franka_states, 200 Hz, stamp 0, x and y clamped to
[-0.6, 0.6], z to [0.05, 0.9]), then from a frame other than the base, and sees a goal in an
unknown frame change nothing; closes the gripper through gripper_action."""
import time
import unittest

import actionlib
import dynamic_reconfigure.client
import numpy as np
import rospy
import rostest
import tf2_ros
from control_msgs.msg import GripperCommand, GripperCommandAction, GripperCommandGoal
from controller_manager_msgs.srv import SwitchController
from franka_msgs.msg import ErrorRecoveryAction, ErrorRecoveryGoal, FrankaState
from franka_msgs.srv import (SetCartesianImpedance, SetEEFrame, SetForceTorqueCollisionBehavior,
                             SetJointImpedance, SetKFrame, SetLoad)
from geometry_msgs.msg import PoseStamped, TransformStamped, WrenchStamped

from panda_sim.model.pose_math import quat_to_xyzw, quaternion_from_rotation_matrix
from waiting import wait_for

CONTROLLER = "cartesian_impedance_example_controller"
LIMITS_M = [[-0.6, 0.6], [-0.6, 0.6], [0.05, 0.9]]   # interactive_marker.py's
IDLE, MOVE, REFLEX = FrankaState.ROBOT_MODE_IDLE, FrankaState.ROBOT_MODE_MOVE, \
    FrankaState.ROBOT_MODE_REFLEX
#: franka_control_node.yaml's collision thresholds
TORQUE_NM = [20.0, 20.0, 18.0, 18.0, 16.0, 14.0, 12.0]
FORCE = [20.0, 20.0, 20.0, 25.0, 25.0, 25.0]
CAMERA = "test_camera"
#: the camera in the base frame: 0.5 m along x, 0.2 m up, turned 90 degrees about z
CAMERA_T = np.array([[0, -1, 0, 0.5], [1, 0, 0, 0.0], [0, 0, 1, 0.2], [0, 0, 0, 1.0]])
#: the realistic plant is not the model: at rest the law leaves its residual / K (1-3 N
#: over 200 N/m)
ARRIVED_M = 0.02
#: franka_ros.test's plant carries 0.5 kg at 0.1 m along the flange's z; the matching set_load
LOAD = (0.5, [0.0, 0.0, 0.1], [0.0] * 9)


def _ee(msg):
    return np.reshape(msg.O_T_EE, (4, 4), order="F")


def _xyzw(R):
    return quat_to_xyzw(quaternion_from_rotation_matrix(R)).tolist()


class FrankaRosTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_franka_ros")
        cls.state = None
        cls.f_ext = None
        rospy.Subscriber("/franka_state_controller/franka_states", FrankaState,
                         lambda m: setattr(cls, "state", m), queue_size=1)
        rospy.Subscriber("/franka_state_controller/F_ext", WrenchStamped,
                         lambda m: setattr(cls, "f_ext", m), queue_size=1)
        cls.goal = PoseStamped()
        cls.pub_710 = rospy.Publisher("/equilibrium_pose", PoseStamped, queue_size=10)
        cls.pub_08 = rospy.Publisher(f"/{CONTROLLER}/equilibrium_pose", PoseStamped,
                                     queue_size=10)
        for name in ("set_load", "set_force_torque_collision_behavior"):
            rospy.wait_for_service("/franka_control/" + name, 60.0)
        rospy.wait_for_service("/controller_manager/switch_controller", 60.0)
        cls.set_load = rospy.ServiceProxy("/franka_control/set_load", SetLoad)
        cls.set_collision = rospy.ServiceProxy(
            "/franka_control/set_force_torque_collision_behavior", SetForceTorqueCollisionBehavior)
        cls.switch = rospy.ServiceProxy("/controller_manager/switch_controller",
                                        SwitchController)
        cls.set_ee = rospy.ServiceProxy("/franka_control/set_EE_frame", SetEEFrame)
        cls.set_k = rospy.ServiceProxy("/franka_control/set_K_frame", SetKFrame)
        cls.set_joint_impedance = rospy.ServiceProxy("/franka_control/set_joint_impedance",
                                                     SetJointImpedance)
        cls.set_cartesian_impedance = rospy.ServiceProxy(
            "/franka_control/set_cartesian_impedance", SetCartesianImpedance)
        cls.recovery = actionlib.SimpleActionClient("/franka_control/error_recovery",
                                                    ErrorRecoveryAction)
        cls.gripper = actionlib.SimpleActionClient("/franka_gripper/gripper_action",
                                                   GripperCommandAction)
        assert cls.recovery.wait_for_server(rospy.Duration(60.0))
        assert cls.gripper.wait_for_server(rospy.Duration(60.0))
        cls.static_tf = tf2_ros.StaticTransformBroadcaster()
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "panda_link0", CAMERA
        t.transform.translation.x, t.transform.translation.z = 0.5, 0.2
        t.transform.rotation.z = t.transform.rotation.w = np.sqrt(0.5)
        cls.static_tf.sendTransform(t)

    def _mode(self, mode, timeout_s=30.0):
        return wait_for(lambda: self.state is not None and self.state.robot_mode == mode,
                        timeout_s)

    def _arrive(self, position_m, timeout_s=60.0):
        return wait_for(lambda: np.linalg.norm(_ee(self.state)[:3, 3] - position_m) < ARRIVED_M,
                        timeout_s)

    def _residual_n(self):
        """|force| of the at-rest estimate, once it settled (about 1 s of robot time)."""
        t0 = self.state.time
        wait_for(lambda: self.state.time > t0 + 1.0, 30.0)
        return float(np.linalg.norm(self.state.K_F_ext_hat_K[:3]))

    def _publish_marker_pose(self, _event):
        self.goal.header.frame_id = "panda_link0"
        self.goal.header.stamp = rospy.Time(0)
        self.pub_710.publish(self.goal)

    def test_a_franka_ros_client(self):
        # -- the state topics
        self.assertTrue(self._mode(MOVE, 60.0), "the controller never ran")
        self.assertTrue(wait_for(lambda: self.f_ext is not None, 10.0))
        self.assertEqual(self.f_ext.header.frame_id, "panda_K")
        s = self.state
        self.assertEqual(len(s.current_errors.__slots__), 36)   # franka_msgs 0.7.1's Errors
        F_T_EE = np.reshape(s.F_T_EE, (4, 4), order="F")
        self.assertAlmostEqual(F_T_EE[2, 3], 0.1034)
        # the null-space spring on (franka 0.7.1 starts at 0; the elbow then drifts)
        dynamic_reconfigure.client.Client("/dynamic_reconfigure_compliance_param_node",
                                          timeout=30).update_configuration(
            {"nullspace_stiffness": 10.0})

        # -- idle-only calls: refused while the controller runs, taken once it is stopped
        res = self.set_load(*LOAD)
        self.assertFalse(res.success)
        self.assertIn("command not possible in the current mode", res.error)
        self.assertTrue(self.switch(start_controllers=[], stop_controllers=[CONTROLLER],
                                    strictness=2).ok)
        self.assertTrue(self._mode(IDLE), "stopping the controller did not make the robot idle")
        unloaded_n = self._residual_n()
        res = self.set_load(*LOAD)
        self.assertTrue(res.success, res.error)
        self.assertTrue(wait_for(lambda: abs(self.state.m_load - LOAD[0]) < 1e-9, 10.0))
        residual_n = self._residual_n()
        # the payload's weight (4.9 N) was in the residual, and is no longer
        self.assertLess(residual_n, unloaded_n - 2.0, (unloaded_n, residual_n))

        # -- the frames: set_EE_frame moves O_T_EE and panda_EE, set_K_frame panda_K
        before = _ee(self.state)
        flange = np.eye(4)                      # F_T_EE: the flange itself
        self.assertTrue(self.set_ee(flange.flatten(order="F").tolist()).success)
        self.assertTrue(wait_for(lambda: np.allclose(np.reshape(
            self.state.F_T_EE, (4, 4), order="F"), flange), 10.0))
        # the hand TCP is 0.1034 m along the flange's z (pointing down here)
        moved = _ee(self.state)[:3, 3] - before[:3, 3]
        self.assertAlmostEqual(float(np.linalg.norm(moved)), 0.1034, delta=0.002)
        self.assertTrue(self.set_ee(F_T_EE.flatten(order="F").tolist()).success)
        K = np.eye(4)
        K[2, 3] = 0.05
        self.assertTrue(self.set_k(K.flatten(order="F").tolist()).success)
        self.assertTrue(wait_for(lambda: abs(self.state.EE_T_K[14] - 0.05) < 1e-12, 10.0))
        self.assertTrue(self.set_k(np.eye(4).flatten(order="F").tolist()).success)
        self.assertTrue(self.set_joint_impedance([600.0] * 4 + [250.0, 150.0, 50.0]).success)
        self.assertTrue(self.set_cartesian_impedance([3000.0] * 3 + [300.0] * 3).success)

        # -- collision thresholds below the at-rest residual: a reflex; error_recovery
        low = min(0.5 * residual_n, 0.05)
        res = self.set_collision([low] * 7, [low] * 7, [low] * 6, [low] * 6)
        self.assertTrue(res.success, res.error)
        self.assertTrue(self._mode(REFLEX, 20.0),
                        f"no reflex with thresholds {low:.3f} below the residual {residual_n:.3f} N")
        e = self.state.current_errors
        self.assertTrue(e.cartesian_reflex or e.joint_reflex)
        self.assertTrue(self.set_collision(TORQUE_NM, TORQUE_NM, FORCE, FORCE).success)
        self.recovery.send_goal(ErrorRecoveryGoal())
        self.assertTrue(self.recovery.wait_for_result(rospy.Duration(30.0)))
        self.assertEqual(self.recovery.get_state(), actionlib.GoalStatus.SUCCEEDED)
        self.assertTrue(self._mode(IDLE))

        # -- the controller again, driven as interactive_marker.py drives it
        self.assertTrue(self.switch(start_controllers=[CONTROLLER], stop_controllers=[],
                                    strictness=2).ok)
        self.assertTrue(self._mode(MOVE))
        start = _ee(self.state)
        x = start[:3, 3] + [0.05, 0.0, -0.05]
        clamped = [max(min(v, hi), lo) for v, (lo, hi) in zip(x, LIMITS_M)]
        q = _xyzw(start[:3, :3])
        p, o = self.goal.pose.position, self.goal.pose.orientation
        p.x, p.y, p.z = clamped
        o.x, o.y, o.z, o.w = q
        timer = rospy.Timer(rospy.Duration(0.005), self._publish_marker_pose)
        try:
            self.assertTrue(self._arrive(np.array(clamped)),
                            f"EE at {_ee(self.state)[:3, 3]}, goal {clamped}")
        finally:
            timer.shutdown()

        # -- a goal in another frame (0.8's topic name), transformed by tf2
        goal_base = np.array(clamped) + [0.0, 0.05, 0.05]
        goal_camera = np.linalg.solve(CAMERA_T, np.r_[goal_base, 1.0])[:3]
        q_cam = _xyzw(CAMERA_T[:3, :3].T @ start[:3, :3])
        msg = PoseStamped()
        msg.header.frame_id = CAMERA
        p, o = msg.pose.position, msg.pose.orientation
        p.x, p.y, p.z = goal_camera
        o.x, o.y, o.z, o.w = q_cam
        self.pub_08.publish(msg)
        self.assertTrue(self._arrive(goal_base), f"EE at {_ee(self.state)[:3, 3]}, goal "
                        f"{goal_base} (from {CAMERA})")
        # -- an unknown frame changes nothing
        msg.header.frame_id = "no_such_frame"
        self.pub_08.publish(msg)
        here = _ee(self.state)[:3, 3]
        time.sleep(1.0)
        self.assertLess(np.linalg.norm(_ee(self.state)[:3, 3] - here), ARRIVED_M)
        self.assertLess(np.linalg.norm(_ee(self.state)[:3, 3] - goal_base), ARRIVED_M)

        # -- the gripper through gripper_action: out of range aborted, closing a grasp
        self.gripper.send_goal(GripperCommandGoal(GripperCommand(position=0.05, max_effort=10.0)))
        self.assertTrue(self.gripper.wait_for_result(rospy.Duration(30.0)))
        self.assertEqual(self.gripper.get_state(), actionlib.GoalStatus.ABORTED)
        self.gripper.send_goal(GripperCommandGoal(GripperCommand(position=0.0, max_effort=10.0)))
        self.assertTrue(self.gripper.wait_for_result(rospy.Duration(60.0)))
        self.assertEqual(self.gripper.get_state(), actionlib.GoalStatus.SUCCEEDED)
        self.assertLess(self.gripper.get_result().position, 0.005)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "franka_ros", FrankaRosTest)
