#!/usr/bin/env python3
"""The calls franka_ros_interface (FRI) makes before and around motion, made by a client of
this test's own, following ../shared/reference/franka_interface_compat.md ("the sheet"):
the robot parameters ArmInterface reads, the neutral pose, RobotEnable().enable()'s raw
error-recovery goals, and the collision behaviour service (through fri_like_client's
FriLikeArm). Real time, vendor message types only (as FRI imports them)."""
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from franka_core_msgs.msg import JointCommand, RobotState
from franka_msgs.msg import ErrorRecoveryActionGoal, ErrorRecoveryActionResult
from gazebo_msgs.srv import ApplyBodyWrench, ApplyBodyWrenchRequest, BodyRequest
from sensor_msgs.msg import JointState

from fri_like_client import FriLikeArm

from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD
from panda_sim.srv import ResetArm
from waiting import wait_for

NS = "/panda_simulator/"   # the sheet: /SIMULATOR_ true -> FRI's namespace /panda_simulator
SC = NS + "custom_franka_state_controller/"
RECOVERY = NS + "franka_control/error_recovery/"   # the sheet, "Error recovery"
#: the simulator's default thresholds (config/sim.yaml): contact 20 Nm / 20 N, collision 300
DEFAULT_THRESHOLDS = ([20.0] * 7, [300.0] * 7, [20.0] * 6, [300.0] * 6)


class FriBasicsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_fri_basics")
        cls.lock = threading.Lock()
        cls.state = None
        cls.q = None
        cls.results = []
        rospy.Subscriber(SC + "robot_state", RobotState, cls._on_state, queue_size=1)
        rospy.Subscriber("/joint_states", JointState, cls._on_joints, queue_size=1)
        rospy.Subscriber(RECOVERY + "result", ErrorRecoveryActionResult, cls._on_result,
                         queue_size=1000)
        cls.cmd = rospy.Publisher(NS + "motion_controller/arm/joint_commands", JointCommand,
                                  queue_size=1, tcp_nodelay=True)
        # the sheet: RobotEnable publishes raw ActionGoals (empty goal ids) on .../goal
        cls.goal_pub = rospy.Publisher(RECOVERY + "goal", ErrorRecoveryActionGoal, queue_size=10)
        rospy.wait_for_message(SC + "robot_state", RobotState, timeout=60)
        assert wait_for(lambda: cls.cmd.get_num_connections() > 0, 30.0)
        time.sleep(0.5)

    @classmethod
    def _on_state(cls, msg):
        with cls.lock:
            cls.state = msg

    @classmethod
    def _on_joints(cls, msg):
        with cls.lock:
            cls.q = np.asarray(msg.position[:7])

    @classmethod
    def _on_result(cls, msg):
        with cls.lock:
            cls.results.append(msg)

    def mode(self):
        with self.lock:
            return self.state.robot_mode

    def joints(self):
        with self.lock:
            return self.q.copy()

    def test_a_robot_parameters(self):
        # the sheet, "Parameters PS loads"
        self.assertIs(rospy.get_param("/SIMULATOR_"), True)
        self.assertEqual(rospy.get_param("/robot_config/joint_names"), list(ARM_JOINT_NAMES))
        self.assertEqual(rospy.get_param("/robot_config/arm_id"), "panda")
        neutral = rospy.get_param("/robot_config/neutral_pose")
        self.assertEqual([neutral[n] for n in ARM_JOINT_NAMES], NEUTRAL_Q_RAD.tolist())
        limits = rospy.get_param("/robot_config/joint_config")
        self.assertEqual(limits["joint_velocity_limit"]["panda_joint7"], 2.61)
        self.assertEqual(limits["joint_position_limit"]["upper"]["panda_joint4"], -0.0698)
        self.assertEqual(rospy.get_param("/gripper_config/joint_names"),
                         ["panda_finger_joint1", "panda_finger_joint2"])
        self.assertEqual(rospy.get_param("/gripper_config/default_grasp_epsilon/inner"), 0.005)
        self.assertEqual(rospy.get_param("/controllers_config/default_controller"),
                         "panda_simulator/position_joint_position_controller")
        # the sheet: never the semantic description; the gripper address only with its
        # actions (served); no root /X/type (FRI would list it as a controller)
        self.assertFalse(rospy.has_param("/robot_description_semantic"))
        self.assertTrue(rospy.has_param("/franka_gripper/robot_ip"))
        topics = {t for t, _ in rospy.get_published_topics()}
        for action in ("homing", "grasp", "move", "stop"):
            self.assertIn(f"/franka_gripper/{action}/status", topics)
        for name in rospy.get_param_names():
            parts = name.strip("/").split("/")
            self.assertFalse(len(parts) == 2 and parts[1] == "type", name)

    def test_b_start_and_reset_pose_is_the_neutral_pose(self):
        np.testing.assert_allclose(self.joints(), NEUTRAL_Q_RAD, atol=2e-3)
        reset = rospy.ServiceProxy(NS + "reset", ResetArm)
        reset.wait_for_service(30)
        self.assertTrue(reset(joint_positions=(NEUTRAL_Q_RAD + 0.1).tolist()).success)
        self.assertTrue(wait_for(lambda: np.abs(self.joints() - NEUTRAL_Q_RAD - 0.1).max()
                                 < 2e-3, 10.0))
        self.assertTrue(reset(joint_positions=[]).success)   # empty: the neutral pose
        self.assertTrue(wait_for(lambda: np.abs(self.joints() - NEUTRAL_Q_RAD).max() < 2e-3,
                                 10.0))

    def provoke_joint_velocity_reflex(self):
        """Spin joint 7 with a torque streamed at 100 Hz until the velocity limit trips."""
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and self.mode() != RobotState.ROBOT_MODE_REFLEX:
            self.cmd.publish(JointCommand(header=rospy.Header(stamp=rospy.Time.now()),
                                          mode=JointCommand.TORQUE_MODE,
                                          names=list(ARM_JOINT_NAMES),
                                          effort=[0.0] * 6 + [10.0]))
            time.sleep(0.01)
        with self.lock:
            state = self.state
        self.assertEqual(state.robot_mode, RobotState.ROBOT_MODE_REFLEX)
        self.assertTrue(state.current_errors.joint_velocity_violation)

    def publish_raw_recovery_goals(self, until, max_s):
        """RobotEnable().enable() as the sheet describes it: a fresh ActionGoal with an empty
        goal id every 10 ms until ``until()`` or ``max_s``. Returns how many were sent."""
        sent = 0
        deadline = time.monotonic() + max_s
        while time.monotonic() < deadline and not until():
            self.goal_pub.publish(ErrorRecoveryActionGoal())
            sent += 1
            time.sleep(0.01)
        return sent

    def test_c_raw_recovery_goals_at_100_hz_clear_a_reflex(self):
        self.assertTrue(wait_for(lambda: self.goal_pub.get_num_connections() > 0, 30.0),
                        "nobody serves " + RECOVERY)
        self.provoke_joint_velocity_reflex()
        time.sleep(0.5)   # braked and held
        self.assertEqual(self.mode(), RobotState.ROBOT_MODE_REFLEX)
        with self.lock:
            del self.results[:]
        sent = self.publish_raw_recovery_goals(
            lambda: self.mode() != RobotState.ROBOT_MODE_REFLEX, 5.0)   # the sheet: 5 s at most
        self.assertNotEqual(self.mode(), RobotState.ROBOT_MODE_REFLEX)
        with self.lock:
            state = self.state
        self.assertFalse(state.current_errors.joint_velocity_violation)
        self.assertTrue(state.last_motion_errors.joint_velocity_violation)
        # goals while nothing is to be cleared are goals too: a second burst of a second
        sent += self.publish_raw_recovery_goals(lambda: False, 1.0)
        # every goal, each with an id of its own, succeeded
        self.assertTrue(wait_for(lambda: len(self.results) >= sent, 30.0, 0.05),
                        f"{len(self.results)} results for {sent} goals")
        with self.lock:
            results = list(self.results)
        self.assertEqual(len(results), sent)
        self.assertEqual({r.status.status for r in results}, {GoalStatus.SUCCEEDED})
        self.assertEqual(len({r.status.goal_id.id for r in results}), sent)
        self.assertNotIn("", {r.status.goal_id.id for r in results})
        # the arm holds still where the reflex braked it
        q = self.joints()
        time.sleep(0.5)
        self.assertLess(np.abs(self.joints() - q).max(), 0.01)

    def test_d_impedance_commands_carrying_an_old_effort_ignore_it(self):
        # the sheet, "Command stream as FRI sends it": one JointCommand reused, so after a
        # torque command its impedance commands still carry that effort
        self.assertNotEqual(self.mode(), RobotState.ROBOT_MODE_REFLEX)
        q_cmd = self.joints()
        msg = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES),
                           effort=[0.0] * 6 + [0.5])   # 0.5 Nm: 0.01 rad on joint 7's spring
        msg.header.stamp = rospy.Time.now()
        self.cmd.publish(msg)
        time.sleep(0.01)
        msg.mode = JointCommand.IMPEDANCE_MODE
        msg.position, msg.velocity = q_cmd.tolist(), [0.0] * 7
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline:
            msg.header.stamp = rospy.Time.now()
            self.cmd.publish(msg)
            time.sleep(0.01)
        self.assertEqual(self.mode(), RobotState.ROBOT_MODE_MOVE)
        self.assertLess(np.abs(self.joints() - q_cmd).max(), 2e-3)

    def flags_over(self, seconds):
        """The Cartesian contact and collision flags of every state seen in ``seconds``, each
        as the set of components flagged in some state."""
        contact, collision = set(), set()
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            with self.lock:
                st = self.state
            contact |= {i for i, f in enumerate(st.cartesian_contact) if f}
            collision |= {i for i, f in enumerate(st.cartesian_collision) if f}
            time.sleep(0.01)
        return contact, collision

    def test_e_collision_thresholds_change_the_contact_flags(self):
        arm = FriLikeArm()      # the sheet, l. 91-93: found within its 1 s wait
        self.assertIsNotNone(arm.collision_behaviour)
        apply = rospy.ServiceProxy("/gazebo/apply_body_wrench", ApplyBodyWrench)
        clear = rospy.ServiceProxy("/gazebo/clear_body_wrenches", BodyRequest)
        push = ApplyBodyWrenchRequest(body_name="panda::panda_link7")
        push.wrench.force.z = -40.0      # 40 N down on the hand, held by the arm
        push.duration = rospy.Duration(-1.0)
        self.assertTrue(apply(push).success)
        try:
            time.sleep(1.0)              # the estimate settles within 0.1 s
            contact, collision = self.flags_over(0.3)
            self.assertTrue(contact)     # 40 N: above the 20 N contact threshold
            self.assertEqual(collision, set())
            # collision from 30 N, contact from 10 N: the same push is a collision now
            res = arm.set_collision_behaviour([20.0] * 7, [300.0] * 7, [10.0] * 6, [30.0] * 6)
            self.assertTrue(res.success, res.error)
            time.sleep(0.1)
            contact, collision = self.flags_over(0.3)
            self.assertTrue(collision)
            self.assertLessEqual(collision, contact)
            # contact from 60 N: no flag at all
            res = arm.set_collision_behaviour([20.0] * 7, [300.0] * 7, [60.0] * 6, [300.0] * 6)
            self.assertTrue(res.success, res.error)
            time.sleep(0.1)
            self.assertEqual(self.flags_over(0.3), (set(), set()))
            # refused, changing nothing: lower above upper, a negative threshold
            res = arm.set_collision_behaviour([20.0] * 7, [300.0] * 7, [10.0] * 6, [5.0] * 6)
            self.assertFalse(res.success)
            self.assertIn("upper_force_thresholds_nominal", res.error)
            res = arm.set_collision_behaviour([-1.0] * 7, [300.0] * 7, [10.0] * 6, [30.0] * 6)
            self.assertFalse(res.success)
            self.assertIn("lower_torque_thresholds_nominal", res.error)
            time.sleep(0.1)
            self.assertEqual(self.flags_over(0.3), (set(), set()))
        finally:
            res = arm.set_collision_behaviour(*DEFAULT_THRESHOLDS)
            clear(body_name="panda::panda_link7")
        self.assertTrue(res.success, res.error)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "fri_basics", FriBasicsTest, sys.argv)
