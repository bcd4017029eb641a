#!/usr/bin/env python3
"""The whole sequence a franka_ros_interface (FRI) ArmInterface script runs, made by a client of
this test's own (fri_like_client.py, written from the reference sheet) against sim.launch on
the realistic plant (a plant that is not its model) in real time, states at 100 Hz:
construction, move_to_neutral, endpoint_pose, a 100 Hz zero-torque loop for 1 s,
move_to_joint_positions, a joint-velocity reflex cleared by RobotEnable().enable()."""
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from franka_core_msgs.msg import RobotState

from fri_like_client import FriLikeArm
from panda_sim.srv import ResetArm
from waiting import wait_for

#: move_to_neutral must end this close to the neutral pose (rad)
TOLERANCE_RAD = 1e-3
#: a state this much later than the least late one comes from a simulator behind real time (s)
STATE_LAG_S = 0.05


def error_flags(errors):
    """The names of the franka_msgs/Errors flags that are set."""
    return [name for name in errors.__slots__ if getattr(errors, name)]


class FriClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_fri_client")
        cls.arm = FriLikeArm()

    def assert_moved(self, result, why):
        """As FRI judges a move (the sheet, l. 59): it ended on a result or with every joint
        within the threshold (a simulator slower than real time may send the result later);
        a result that came says success."""
        self.assertIn(why, ("result", "within the threshold"))
        if result is not None:
            self.assertEqual(result.error_code, 0, result.error_string)

    def assert_at(self, positions, tolerance_rad, what):
        q = self.arm.joint_angles()
        err = max(abs(q[n] - positions[n]) for n in self.arm.names)
        print(f"{what}: {err:.2e} rad from the target", flush=True)
        self.assertLess(err, tolerance_rad, what)

    def test_a_construction_finds_the_arm(self):
        arm = self.arm
        self.assertEqual(arm.ns, "/panda_simulator")
        self.assertEqual(len(arm.names), 7)
        self.assertEqual(arm.arm_id, "panda")
        self.assertFalse(arm.moveit)
        self.assertIsNotNone(arm.collision_behaviour)   # found within FRI's 1 s wait
        self.assertEqual(arm.running_motion_controllers(),
                         [arm.controllers["default_controller"]])

    def test_b_move_to_neutral_from_away_ends_at_the_neutral_pose(self):
        arm = self.arm
        away = [arm.neutral[n] + d for n, d in zip(arm.names,
                                                   (0.3, -0.2, 0.25, 0.3, -0.3, 0.2, 0.4))]
        reset = rospy.ServiceProxy(arm.ns + "/reset", ResetArm)
        reset.wait_for_service(30)
        self.assertTrue(reset(joint_positions=away).success)
        self.assertTrue(wait_for(lambda: np.abs(arm.ordered_angles() - away).max() < 5e-3, 10.0))
        time.sleep(0.5)
        self.assert_moved(*arm.move_to_neutral())
        self.assert_at(arm.neutral, TOLERANCE_RAD, "move_to_neutral")
        pose = arm.endpoint_pose()           # endpoint_pose(): a rigid transform
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-6)
        self.assertEqual(pose[3].tolist(), [0.0, 0.0, 0.0, 1.0])

    def test_c_zero_torque_loop_at_100_hz_stays_in_move_without_errors(self):
        arm = self.arm
        zeros = {n: 0.0 for n in arm.names}
        samples, flags, sent = [], set(), []
        start = time.monotonic()
        end = start + 1.0
        next_s = start
        while time.monotonic() < end:
            arm.set_joint_torques(zeros)
            sent.append(time.monotonic() - start)
            st = arm.robot_state()
            if time.monotonic() > end - 0.9:   # after the first commands arrived
                lag_s = (rospy.Time.now() - st.header.stamp).to_sec()
                samples.append((round(time.monotonic() - start, 3), st.robot_mode, lag_s))
            flags.update(error_flags(st.current_errors))
            next_s += 0.01
            time.sleep(max(next_s - time.monotonic(), 0.0))
        # a state that arrives STATE_LAG_S later than the loop's least late one comes from a
        # simulator that fell behind real time (a starved process catching up): it took the
        # commands late, and may have timed them out; every state of a simulator keeping pace
        # says MOVE
        least_lag_s = min(m[2] for m in samples)
        on_time = [m for m in samples if m[2] <= least_lag_s + STATE_LAG_S]
        moving = [m for m in samples if m[1] == RobotState.ROBOT_MODE_MOVE]
        print(f"torque loop: {len(sent)} commands, largest gap {np.diff(sent).max() * 1e3:.1f} "
              f"ms; {len(on_time)} of {len(samples)} states on time; not MOVE: "
              f"{[m for m in samples if m[1] != RobotState.ROBOT_MODE_MOVE]}", flush=True)
        self.assertGreater(len(moving), 0.5 * len(samples))
        self.assertEqual([m for m in on_time if m[1] != RobotState.ROBOT_MODE_MOVE], [])
        self.assertNotIn(RobotState.ROBOT_MODE_REFLEX, {m[1] for m in samples})
        self.assertEqual(flags, set())
        # let the last commands in flight arrive: one taken after move_to_joint_positions
        # stopped the torque controller would start it again (a loaded machine delays them)
        time.sleep(0.3)

    def test_d_move_to_joint_positions(self):
        arm = self.arm
        target = {n: arm.neutral[n] + d for n, d in zip(arm.names,
                                                        (0.2, 0.1, -0.2, 0.2, 0.2, -0.1, -0.3))}
        self.assert_moved(*arm.move_to_joint_positions(target))
        self.assert_at(target, TOLERANCE_RAD, "move_to_joint_positions")

    def test_e_joint_velocity_reflex_is_cleared_by_robot_enable(self):
        arm = self.arm
        spin = {n: 0.0 for n in arm.names}
        spin[arm.names[-1]] = 10.0            # joint 7 up to its velocity limit
        deadline = time.monotonic() + 30.0
        while (arm.robot_state().robot_mode != RobotState.ROBOT_MODE_REFLEX
               and time.monotonic() < deadline):
            arm.set_joint_torques(spin)
            time.sleep(0.01)
        st = arm.robot_state()
        self.assertEqual(st.robot_mode, RobotState.ROBOT_MODE_REFLEX)
        self.assertTrue(st.current_errors.joint_velocity_violation)
        time.sleep(0.5)                      # braked; commands stopped
        sent = arm.enable()
        self.assertGreater(sent, 0)
        self.assertTrue(wait_for(lambda: arm.robot_state().robot_mode
                                 != RobotState.ROBOT_MODE_REFLEX, 2.0))
        st = arm.robot_state()
        self.assertEqual(error_flags(st.current_errors), [])
        self.assertTrue(st.last_motion_errors.joint_velocity_violation)
        # and the arm takes commands again: back to neutral
        self.assert_moved(*arm.move_to_neutral())
        self.assert_at(arm.neutral, TOLERANCE_RAD, "move_to_neutral after the recovery")


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "fri_client", FriClientTest, sys.argv)
