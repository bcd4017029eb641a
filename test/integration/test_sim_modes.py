#!/usr/bin/env python3
"""Joint modes, e-stop, error recovery and the collision reflex, through ROS, in lockstep."""
import os
import sys
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from std_msgs.msg import Bool, Float64

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lockstep_client import NS, LockstepClient  # noqa: E402

from panda_sim.msg import ErrorRecoveryAction, ErrorRecoveryGoal, JointCommand, RobotState  # noqa: E402
from panda_sim.model.panda_model import ARM_JOINT_NAMES, NEUTRAL_Q_RAD  # noqa: E402
from panda_sim.srv import ApplyBodyWrenchRequest  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

TARGET = NEUTRAL_Q_RAD + np.array([0.3, -0.2, 0.2, 0.3, -0.3, 0.2, 0.4])


class JointStates:
    def __init__(self):
        self.msgs = []
        rospy.Subscriber("/joint_states", JointState, self.msgs.append, queue_size=100)

    def q(self):
        return np.asarray(self.msgs[-1].position[:7])


class SimModesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_modes")
        cls.client = LockstepClient()
        cls.js = JointStates()
        cls.estop = rospy.Publisher("/sim_estop", Bool, queue_size=1, latch=True)
        cls.speed = rospy.Publisher(NS + "arm/set_speed_ratio", Float64, queue_size=1, latch=True)
        cls.recovery = actionlib.SimpleActionClient("/franka_control/error_recovery", ErrorRecoveryAction)
        assert cls.recovery.wait_for_server(rospy.Duration(30))
        cls.apply = cls.client.sim.apply_wrench
        time.sleep(1.0)

    def command_policy(self, mode, **fields):
        """Answer every state with the same JointCommand of ``mode``."""
        def policy(snap):
            self.client.pub.publish(JointCommand(mode=mode, names=list(ARM_JOINT_NAMES), **fields))
            return None
        return policy

    def recover(self):
        self.recovery.send_goal(ErrorRecoveryGoal())
        self.assertTrue(self.recovery.wait_for_result(rospy.Duration(10)))

    def test_a_position_mode_reaches_its_target_at_the_speed_ratio(self):
        self.speed.publish(Float64(0.2))
        time.sleep(0.3)
        self.client.reset(policy=self.command_policy(JointCommand.POSITION_MODE, position=TARGET.tolist()))
        snaps = self.client.run_for(6.0)
        self.assertLess(np.abs(self.js.q() - TARGET).max(), 1e-3)
        self.assertEqual(snaps[-1].robot_mode, RobotState.ROBOT_MODE_MOVE)
        # the joint speed stayed within 0.2 of the limits
        dq = np.array([m.velocity[:7] for m in self.js.msgs[-3000:]])
        self.assertLess(np.abs(dq).max(axis=0)[0], 0.2 * 2.175 + 0.02)

    def test_b_impedance_and_velocity_modes(self):
        self.client.reset(policy=self.command_policy(
            JointCommand.IMPEDANCE_MODE, position=TARGET.tolist(), velocity=[0.0] * 7))
        self.client.run_for(3.0)
        self.assertLess(np.abs(self.js.q() - TARGET).max(), 5e-3)
        v = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2])
        self.client.reset(policy=self.command_policy(JointCommand.VELOCITY_MODE, velocity=v.tolist()))
        self.client.run_for(1.0)
        self.assertAlmostEqual(self.js.msgs[-1].velocity[6], 0.2, delta=0.01)

    def test_c_estop_brakes_and_recovery_resumes(self):
        v = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3]
        self.client.reset(policy=self.command_policy(JointCommand.VELOCITY_MODE, velocity=v))
        self.client.run_for(0.5)
        self.estop.publish(Bool(True))
        time.sleep(1.0)
        later = self.client.run_for(self.client.snapshots[-1].time_s - self.client.snapshots[0].time_s + 0.5)
        self.assertEqual(later[-1].robot_mode, RobotState.ROBOT_MODE_USER_STOPPED)
        self.assertLess(np.abs(self.js.msgs[-1].velocity[:7]).max(), 0.01)   # braked, commands ignored
        self.estop.publish(Bool(False))
        time.sleep(1.0)
        self.client.reset(policy=self.command_policy(JointCommand.VELOCITY_MODE, velocity=v))
        self.client.run_for(0.5)
        self.assertAlmostEqual(self.js.msgs[-1].velocity[6], 0.3, delta=0.02)

    def test_d_collision_reflex_and_error_recovery(self):
        self.client.reset(policy=None)  # the stiff hold resists the push (a free arm would fly off)
        req = ApplyBodyWrenchRequest(body_name="panda::panda_link7")
        req.wrench.force.x = 100.0   # above the 60 N collision threshold of this test
        req.duration = rospy.Duration(0.3)
        self.assertTrue(self.apply(req).success)
        deadline = time.monotonic() + 30
        rs = None
        while time.monotonic() < deadline:
            rs = rospy.wait_for_message(NS + "custom_franka_state_controller/robot_state", RobotState, timeout=10)
            if rs.robot_mode == RobotState.ROBOT_MODE_REFLEX:
                break
        self.assertEqual(rs.robot_mode, RobotState.ROBOT_MODE_REFLEX)
        self.assertTrue(rs.current_errors.cartesian_reflex)
        self.assertEqual(rs.cartesian_collision[0], 1.0)
        # the push ends 0.3 s of simulated time after it began (the reflex came after it began):
        # recovering earlier would meet it again; wall time says nothing about simulated time
        push_over_s = rs.header.stamp.to_sec() + req.duration.to_sec() + 0.1
        deadline = time.monotonic() + 60
        while rs.header.stamp.to_sec() < push_over_s and time.monotonic() < deadline:
            rs = rospy.wait_for_message(NS + "custom_franka_state_controller/robot_state",
                                        RobotState, timeout=10)
        self.assertGreaterEqual(rs.header.stamp.to_sec(), push_over_s, "the push did not end")
        self.recover()
        # states already on their way when the recovery answered may still read REFLEX
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            rs = rospy.wait_for_message(NS + "custom_franka_state_controller/robot_state",
                                        RobotState, timeout=10)
            if rs.robot_mode != RobotState.ROBOT_MODE_REFLEX:
                break
        self.assertEqual(rs.robot_mode, RobotState.ROBOT_MODE_IDLE)
        self.assertFalse(rs.current_errors.cartesian_reflex)
        self.assertTrue(rs.last_motion_errors.cartesian_reflex)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "sim_modes", SimModesTest)
