#!/usr/bin/env python3
"""franka_ros_interface's (FRI's) controller-manager calls and the trajectory goal of its
move_to_joint_positions, made by this test and by fri_like_client's FriLikeArm, both following
../shared/reference/franka_interface_compat.md ("the sheet"). Real time, vendor types only."""
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from controller_manager_msgs.srv import (ListControllers, ListControllerTypes, LoadController,
                                         ReloadControllerLibraries, SwitchController,
                                         SwitchControllerRequest, UnloadController)
import actionlib
from control_msgs.msg import FollowJointTrajectoryAction, FollowJointTrajectoryGoal
from franka_core_msgs.msg import JointCommand, RobotState
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint

from fri_like_client import FriLikeArm
from panda_sim.srv import ResetArm
from waiting import wait_for

NS = "/panda_simulator/"
SC = NS + "custom_franka_state_controller/"
CM = "/controller_manager/"   # the sheet, "Controller manager services"
# the sheet, "FRI's non-motion set in simulation"
NON_MOTION = {"panda_simulator/" + n for n in (
    "custom_franka_state_controller", "panda_gripper_controller",
    "effort_joint_gravity_controller", "joint_state_controller")}


class FriControllersTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_fri_controllers")
        cls.lock = threading.Lock()
        cls.state = None
        cls.q = cls.dq = None
        rospy.Subscriber(SC + "robot_state", RobotState, cls._on_state, queue_size=1)
        rospy.Subscriber("/joint_states", JointState, cls._on_joints, queue_size=1)
        cls.cmd = rospy.Publisher(NS + "motion_controller/arm/joint_commands", JointCommand,
                                  queue_size=1, tcp_nodelay=True)
        rospy.wait_for_message(SC + "robot_state", RobotState, timeout=60)
        for name in ("list_controllers", "switch_controller", "load_controller"):
            rospy.wait_for_service(CM + name, timeout=30)
        cls.list = rospy.ServiceProxy(CM + "list_controllers", ListControllers)
        cls.switch = rospy.ServiceProxy(CM + "switch_controller", SwitchController)
        cls.load = rospy.ServiceProxy(CM + "load_controller", LoadController)
        # the sheet, "Parameters PS loads": /controllers_config
        cls.config = rospy.get_param("/controllers_config")
        assert wait_for(lambda: cls.cmd.get_num_connections() > 0, 30.0)

    @classmethod
    def _on_state(cls, msg):
        with cls.lock:
            cls.state = msg

    @classmethod
    def _on_joints(cls, msg):
        with cls.lock:
            cls.q = np.asarray(msg.position[:7])
            cls.dq = np.asarray(msg.velocity[:7])

    def joints(self):
        with self.lock:
            return self.q.copy(), self.dq.copy()

    def running(self):
        """{name: state}, and the running motion controllers as FRI counts them (the sheet:
        any running name outside its non-motion set)."""
        states = {c.name: c.state for c in self.list().controller}
        return states, [n for n, s in states.items() if s == "running" and n not in NON_MOTION]

    def stream(self, mode, duration_s, **arrays):
        """Commands at 100 Hz for ``duration_s`` (the sheet: FRI's loops run at 100 Hz)."""
        msg = JointCommand(mode=mode, names=[f"panda_joint{i}" for i in range(1, 8)], **arrays)
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            msg.header.stamp = rospy.Time.now()
            self.cmd.publish(msg)
            time.sleep(0.01)

    def test_a_other_services_answer(self):
        for name, cls in (("unload_controller", UnloadController),
                          ("list_controller_types", ListControllerTypes),
                          ("reload_controller_libraries", ReloadControllerLibraries)):
            rospy.wait_for_service(CM + name, timeout=10)
        types = rospy.ServiceProxy(CM + "list_controller_types", ListControllerTypes)()
        self.assertTrue(types.types)
        self.assertEqual(len(types.types), len(types.base_classes))
        self.assertTrue(rospy.ServiceProxy(CM + "reload_controller_libraries",
                                           ReloadControllerLibraries)(False).ok)

    def test_b_default_controller_and_fixed_ones(self):
        # the sheet: joint_state_controller running, effort_joint_gravity_controller stopped,
        # exactly one motion controller: the default after the command timeout
        time.sleep(0.5)
        states, motion = self.running()
        self.assertEqual(states["panda_simulator/joint_state_controller"], "running")
        self.assertEqual(states["panda_simulator/effort_joint_gravity_controller"], "stopped")
        self.assertEqual(motion, [self.config["default_controller"]])

    def test_c_motion_controller_follows_the_command_mode(self):
        # the sheet: TORQUE -> torque controller, VELOCITY -> velocity; default after timeout
        for mode, arrays, key in ((JointCommand.TORQUE_MODE, dict(effort=[0.0] * 7),
                                   "torque_controller"),
                                  (JointCommand.VELOCITY_MODE, dict(velocity=[0.0] * 7),
                                   "velocity_controller")):
            seen = []
            thread = threading.Thread(target=self.stream, args=(mode, 1.0), kwargs=arrays)
            thread.start()
            time.sleep(0.5)
            seen.append(self.running()[1])
            thread.join()
            self.assertEqual(seen, [[self.config[key]]])
            self.assertTrue(wait_for(lambda: self.running()[1] ==
                                     [self.config["default_controller"]], 10.0))

    def test_d_stop_holds_then_start_makes_current(self):
        # the sheet: move_to_joint_positions stops the running motion controller (STRICT, one
        # name per call, 0.5 s sleep), asserts none is running, loads, starts the position one
        q0, _ = self.joints()
        _, motion = self.running()
        for name in motion:
            self.assertTrue(self.switch(start_controllers=[], stop_controllers=[name],
                                        strictness=SwitchControllerRequest.STRICT,
                                        start_asap=False, timeout=0.0).ok)
            time.sleep(0.5)
        self.assertEqual(self.running()[1], [])
        q1, dq1 = self.joints()
        self.assertLess(np.max(np.abs(q1 - q0)), 1e-3)   # held
        self.assertLess(np.max(np.abs(dq1)), 1e-2)
        # STRICT stop of a controller that is not running fails
        self.assertFalse(self.switch([], [self.config["torque_controller"]],
                                     SwitchControllerRequest.STRICT, False, 0.0).ok)
        position = self.config["position_controller"]
        self.assertTrue(self.load(position).ok)
        self.assertTrue(self.switch([position], [], SwitchControllerRequest.STRICT,
                                    False, 0.0).ok)
        self.assertEqual(self.running()[1], [position])
        self.assertFalse(self.load("no_such_controller").ok)

    def test_e_move_to_neutral_like_fri(self):
        # start away from the neutral pose (the sheet: /robot_config/neutral_pose)
        neutral = rospy.get_param("/robot_config/neutral_pose")
        names = rospy.get_param("/robot_config/joint_names")
        q_away = [neutral[n] + d for n, d in zip(names, (0.3, -0.2, 0.25, 0.3, -0.3, 0.2, 0.4))]
        self.assertTrue(rospy.ServiceProxy(NS + "reset", ResetArm)(q_away).success)
        time.sleep(0.5)
        arm = FriLikeArm()           # FRI's move_to_joint_positions, at speed 0.3
        arm.speed_ratio = 0.3
        _, why = arm.move_to_joint_positions(neutral, timeout_s=30.0)
        self.assertIn(why, ("result", "within the threshold"))
        self.assertTrue(arm.trajectory.wait_for_result(rospy.Duration(10.0)))
        result = arm.trajectory.get_result()
        self.assertIsNotNone(result)
        self.assertEqual(result.error_code, 0, result.error_string)
        q, _ = self.joints()
        err = np.max(np.abs(q - np.asarray([neutral[n] for n in names])))
        self.assertLess(err, 1e-3)
        self.assertEqual(self.running()[1], [self.config["position_controller"]])
        time.sleep(1.0)   # the last point is held
        q, _ = self.joints()
        self.assertLess(np.max(np.abs(q - np.asarray([neutral[n] for n in names]))), 1e-3)

    def test_f_bad_goal_is_rejected(self):
        client = actionlib.SimpleActionClient(
            "/position_joint_trajectory_controller/follow_joint_trajectory",
            FollowJointTrajectoryAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(3.0)))
        goal = FollowJointTrajectoryGoal()
        goal.trajectory.joint_names = ["panda_joint1"]
        goal.trajectory.points = [JointTrajectoryPoint(positions=[0.0],
                                                       time_from_start=rospy.Duration(1.0))]
        client.send_goal(goal)
        self.assertTrue(client.wait_for_result(rospy.Duration(10.0)))
        self.assertEqual(client.get_result().error_code, -2)   # INVALID_JOINTS


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "fri_controllers", FriControllersTest, sys.argv)
