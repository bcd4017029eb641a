#!/usr/bin/env python3
"""The calls franka_ros_interface's GripperInterface makes, made by a client of this test's
own, following ../shared/reference/franka_interface_compat.md ("the sheet"), section "Gripper
(FRI GripperInterface, fixed namespace /franka_gripper/)", lines 79-88; the arm moves with the
trajectory action of section "Trajectory action" (lines 51-62). Real time, vendor message
types only (as FRI imports them).

The box of fri_gripper.test (0.05 m, 0.2 kg, friction 1.0) stands between the open fingers at
the start pose; it is grasped by friction alone, carried at up to 0.3 m/s and put back."""
import threading
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from control_msgs.msg import FollowJointTrajectoryAction, FollowJointTrajectoryGoal
from franka_core_msgs.msg import EndPointState
from franka_gripper.msg import (GraspAction, GraspEpsilon, GraspGoal, HomingAction, HomingGoal,
                                MoveAction, MoveGoal, StopAction, StopGoal)
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint
from visualization_msgs.msg import MarkerArray

from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD
from waiting import wait_for

GRIPPER = "/franka_gripper/"          # the sheet, line 79: the fixed namespace
TIP = "/panda_simulator/custom_franka_state_controller/tip_state"
TRAJECTORY = "/position_joint_trajectory_controller/follow_joint_trajectory"  # sheet, line 52
BOX_M = 0.05
EPSILON_M = 0.005                     # /gripper_config/default_grasp_epsilon (sheet, line 17)
GRASP_FORCE_N = 20.0
#: the carrying motion: joints 1, 2, 4, 6 (rad); over CARRY_S the hand peaks near 0.29 m/s
CARRY_DQ_RAD = np.array([0.6, -0.25, 0.0, 0.2, 0.0, 0.45, 0.0])
CARRY_S = 1.8
MAX_HAND_SPEED_MPS = 0.3


class FriGripperTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_fri_gripper")
        cls.lock = threading.Lock()
        cls.width = None
        cls.arm_q = None
        cls.T_hand = None
        cls.box = None
        rospy.Subscriber(GRIPPER + "joint_states", JointState, cls._on_fingers, queue_size=1)
        rospy.Subscriber("/joint_states", JointState, cls._on_arm, queue_size=1)
        rospy.Subscriber(TIP, EndPointState, cls._on_tip, queue_size=10)
        rospy.Subscriber("/panda_sim/obstacles", MarkerArray, cls._on_objects, queue_size=1)
        # the sheet, line 80: GripperInterface reads /franka_gripper/robot_ip first
        assert rospy.has_param(GRIPPER + "robot_ip")
        # the sheet, lines 80-81: the four action servers, with franka_gripper's types
        cls.clients = {name: actionlib.SimpleActionClient(GRIPPER + name, action)
                       for name, action in (("homing", HomingAction), ("grasp", GraspAction),
                                            ("move", MoveAction), ("stop", StopAction))}
        for client in cls.clients.values():
            assert client.wait_for_server(rospy.Duration(60.0))
        cls.trajectory = actionlib.SimpleActionClient(TRAJECTORY, FollowJointTrajectoryAction)
        assert cls.trajectory.wait_for_server(rospy.Duration(30.0))
        assert wait_for(lambda: cls.width is not None and cls.box is not None
                        and cls.T_hand is not None, 30.0)

    @classmethod
    def _on_fingers(cls, msg):
        # the sheet, line 80: panda_finger_joint1/2 at width/2 each
        with cls.lock:
            positions = dict(zip(msg.name, msg.position))
            cls.width = positions["panda_finger_joint1"] + positions["panda_finger_joint2"]
            cls.finger_names = list(msg.name)

    @classmethod
    def _on_arm(cls, msg):
        with cls.lock:
            cls.arm_q = np.asarray(msg.position[:7])

    @classmethod
    def _on_tip(cls, msg):
        with cls.lock:
            cls.T_hand = np.asarray(msg.O_T_EE).reshape(4, 4, order="F")

    @classmethod
    def _on_objects(cls, msg):
        with cls.lock:
            for m in msg.markers:
                if m.text == "box":
                    p = m.pose.position
                    cls.box = np.array([p.x, p.y, p.z])

    # -- helpers ---------------------------------------------------------------------------
    def current_width(self):
        with self.lock:
            return self.width

    def assertWidth(self, width_m, tolerance_m):
        """The finger width reaches ``width_m`` within ``tolerance_m`` (joint_states come at
        30 Hz: the newest may be older than a result)."""
        wait_for(lambda: abs(self.current_width() - width_m) <= tolerance_m, 1.0)
        self.assertAlmostEqual(self.current_width(), width_m, delta=tolerance_m)

    def box_in_hand(self):
        """The box centre in the hand frame (m)."""
        with self.lock:
            T, p = self.T_hand.copy(), self.box.copy()
        return T[:3, :3].T @ (p - T[:3, 3])

    def send(self, name, goal, timeout_s=15.0):
        """Send a goal and wait for its result (at most ``timeout_s``)."""
        client = self.clients[name]
        client.send_goal(goal)
        self.assertTrue(client.wait_for_result(rospy.Duration(timeout_s)), name)
        return client.get_result()

    def move_arm(self, q_target, duration_s):
        """A trajectory goal as the sheet (lines 57-59) says FRI sends it: two points (the
        current q at 1e-4 s, the target at T), velocities 1e-4, goal_time_tolerance 0.1 s,
        header.stamp now."""
        with self.lock:
            q_now = self.arm_q.copy()
        goal = FollowJointTrajectoryGoal()
        goal.trajectory.joint_names = list(ARM_JOINT_NAMES)
        goal.trajectory.points = [
            JointTrajectoryPoint(positions=q_now.tolist(), velocities=[1e-4] * 7,
                                 time_from_start=rospy.Duration(1e-4)),
            JointTrajectoryPoint(positions=list(q_target), velocities=[1e-4] * 7,
                                 time_from_start=rospy.Duration(duration_s))]
        goal.goal_time_tolerance = rospy.Duration(0.1)
        goal.trajectory.header.stamp = rospy.Time.now()
        self.trajectory.send_goal(goal)
        self.assertTrue(self.trajectory.wait_for_result(rospy.Duration(duration_s + 10.0)))
        self.assertEqual(self.trajectory.get_result().error_code, 0)

    def hand_speed_peak(self, duration_s):
        """Peak hand speed (m/s) over ``duration_s``, from successive tip states."""
        samples = []
        deadline = time.monotonic() + duration_s
        while time.monotonic() < deadline:
            msg = rospy.wait_for_message(TIP, EndPointState, timeout=5.0)
            samples.append((msg.header.stamp.to_sec(), np.asarray(msg.O_T_EE)[12:15]))
        speeds = [np.linalg.norm(p1 - p0) / (t1 - t0) for (t0, p0), (t1, p1)
                  in zip(samples, samples[1:]) if t1 - t0 > 5e-3]
        return max(speeds)

    # -- the sequence ------------------------------------------------------------------------
    def test_grasp_carry_release(self):
        # joint states: both finger names, the 0.08 m opening at the start
        self.assertEqual(self.finger_names, ["panda_finger_joint1", "panda_finger_joint2"])
        self.assertWidth(0.08, 1e-3)

        # homing (HomingGoal, empty: the sheet, line 83)
        result = self.send("homing", HomingGoal())
        self.assertTrue(result.success, result.error)
        self.assertWidth(0.08, 2e-3)

        # open(): a move to 0.2 m, clamped to the 0.08 m opening (the sheet, line 86)
        result = self.send("move", MoveGoal(width=0.2, speed=0.1))
        self.assertTrue(result.success, result.error)
        self.assertWidth(0.08, 2e-3)

        # close(): a grasp of 0.0 at 0.1 m/s; the box stops the fingers, the grasp reports
        # failure, and the client sends stop (the sheet, lines 87-88; the force is this
        # test's choice: the sheet gives none)
        result = self.send("grasp", GraspGoal(width=0.0, speed=0.1, force=GRASP_FORCE_N,
                                              epsilon=GraspEpsilon(EPSILON_M, EPSILON_M)))
        self.assertFalse(result.success)
        self.assertWidth(BOX_M, EPSILON_M)
        result = self.send("stop", StopGoal())
        self.assertTrue(result.success, result.error)

        # open again, then grasp the box at its width
        self.assertTrue(self.send("move", MoveGoal(width=0.2, speed=0.1)).success)
        self.assertWidth(0.08, 2e-3)
        result = self.send("grasp", GraspGoal(width=BOX_M, speed=0.1, force=GRASP_FORCE_N,
                                              epsilon=GraspEpsilon(EPSILON_M, EPSILON_M)))
        self.assertTrue(result.success, result.error)
        self.assertWidth(BOX_M, EPSILON_M)
        time.sleep(0.3)   # a marker period or more: the box's pose after the grasp
        box_start = self.box.copy()
        offset_start = self.box_in_hand()

        # carry it: the hand up and aside at up to 0.3 m/s
        q_start = NEUTRAL_Q_RAD
        peak = {}
        watcher = threading.Thread(target=lambda: peak.setdefault(
            "v", self.hand_speed_peak(CARRY_S + 0.5)))
        watcher.start()
        self.move_arm(q_start + CARRY_DQ_RAD, CARRY_S)
        watcher.join()
        self.assertLessEqual(peak["v"], MAX_HAND_SPEED_MPS)
        self.assertGreater(peak["v"], 0.2)    # the claim is about fast carrying, not creeping
        time.sleep(0.5)
        moved = self.box - box_start
        self.assertGreater(np.linalg.norm(moved), 0.2, moved)
        self.assertGreater(self.box[2], box_start[2] + 0.1)         # lifted off the pedestal
        np.testing.assert_allclose(self.box_in_hand(), offset_start, atol=0.005)
        self.assertWidth(BOX_M, EPSILON_M)

        # put it back and release it: open() (the sheet, line 86)
        self.move_arm(q_start, CARRY_S)
        time.sleep(0.5)
        np.testing.assert_allclose(self.box, box_start, atol=0.01)
        self.assertTrue(self.send("move", MoveGoal(width=0.2, speed=0.1)).success)
        self.assertWidth(0.08, 2e-3)
        self.assertTrue(wait_for(lambda: abs(self.box[2] - box_start[2]) < 0.01, 5.0))


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "test_fri_gripper", FriGripperTest)
