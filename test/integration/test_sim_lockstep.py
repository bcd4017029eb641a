#!/usr/bin/env python3
"""Closed-loop behaviour of the simulator in lockstep (deterministic; no flakes from load)."""
import os
import sys
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from std_msgs.msg import Float64

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lockstep_client import NS, LockstepClient  # noqa: E402

from panda_sim.msg import ErrorRecoveryAction, ErrorRecoveryGoal, JointCommand, RobotState  # noqa: E402
from panda_sim.model.panda_model import ARM_JOINT_NAMES  # noqa: E402
from panda_sim.model.pose_math import quaternion_from_rotation_matrix  # noqa: E402
from panda_sim.features.task_space_control import TaskSpaceController, TaskSpaceGains  # noqa: E402

ZERO = np.zeros(7)


def task_space_policy(goal_offset_m):
    """tau = J^T F with the thesis's gains towards the start pose + ``goal_offset_m``."""
    ctrl = TaskSpaceController(TaskSpaceGains())

    def policy(snap):
        if not ctrl.has_goal:
            ctrl.set_goal(snap.position_m + goal_offset_m,
                          quaternion_from_rotation_matrix(snap.T_base_ee[:3, :3]))
        return ctrl.torques(snap.T_base_ee, snap.twist, snap.jacobian)
    return policy, ctrl


class SimLockstepTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_lockstep")
        cls.client = LockstepClient()

    def test_a_torque_client_reaches_a_pose_goal(self):
        offset = np.array([0.10, 0.15, -0.10])
        policy, ctrl = task_space_policy(offset)
        self.client.reset(policy=policy)
        snaps = self.client.run_for(8.0)
        err = np.linalg.norm(snaps[-1].position_m - ctrl.goal_position_m)
        self.assertLess(err, 5e-3, f"final position error {err * 1000:.2f} mm")
        # MOVE throughout, but for stale holds where lockstep stepped on without a late answer
        # (more than lockstep_timeout_s of wall time on a loaded machine)
        self.assertGreater(np.mean([s.robot_mode == RobotState.ROBOT_MODE_MOVE
                                    for s in snaps[5:]]), 0.9)

    def test_b_lockstep_gives_the_same_trajectory_twice(self):
        runs = []
        for _ in range(2):
            policy, _ = task_space_policy(np.array([0.0, 0.2, 0.05]))
            self.client.reset(policy=policy)
            snaps = self.client.run_for(1.0)
            runs.append(np.array([s.position_m for s in snaps[:1000]]))
        self.assertEqual(runs[0].shape, runs[1].shape)
        moved = np.linalg.norm(runs[0][-1] - runs[0][0])
        self.assertGreater(moved, 0.02)  # it did move
        np.testing.assert_allclose(runs[0], runs[1], atol=1e-9)

    def test_c_zero_torque_holds_and_the_timeout_falls_back_to_the_hold(self):
        self.client.reset(policy=lambda snap: ZERO)
        snaps = self.client.run_for(2.0)
        drift = np.linalg.norm(snaps[-1].position_m - snaps[0].position_m)
        self.assertLess(drift, 0.5e-3)
        self.assertEqual(snaps[-1].robot_mode, RobotState.ROBOT_MODE_MOVE)
        # push joint 7 round with a small torque, then stop sending
        spin = np.array([0, 0, 0, 0, 0, 0, 0.01])  # joint 7's inertia is about 0.0067 kg m^2
        t0 = []

        def spin_then_stop(snap):
            t0.append(snap.time_s)
            return spin if snap.time_s - t0[0] < 0.3 else None
        self.client.reset(policy=spin_then_stop)
        snaps = self.client.run_for(1.5)
        stop_t = t0[0] + 0.3
        moving = [s for s in snaps if s.time_s < stop_t - 0.002]
        self.assertGreater(np.abs(moving[-1].twist[3:]).max(), 0.1)   # under the command
        self.assertEqual(moving[-1].robot_mode, RobotState.ROBOT_MODE_MOVE)
        # a torque is not replayed for long: about 3 of the client's 1 ms command periods after
        # the last command the arm is held (stale hold), still MOVE until the 0.2 s timeout;
        # replayed, the torque would have spun joint 7 faster still
        stale = [s for s in snaps if stop_t + 0.01 < s.time_s < stop_t + 0.15]
        self.assertTrue(stale and all(s.robot_mode == RobotState.ROBOT_MODE_MOVE for s in stale))
        self.assertLess(np.abs(stale[-1].twist[3:]).max(),
                        0.2 * np.abs(moving[-1].twist[3:]).max())
        held = [s for s in snaps if s.time_s > stop_t + 0.6]
        self.assertTrue(held and all(s.robot_mode == RobotState.ROBOT_MODE_IDLE for s in held))
        self.assertLess(np.abs(held[-1].twist).max(), 1e-2)
        self.assertLess(np.linalg.norm(held[-1].position_m - held[0].position_m), 1e-3)

    def test_d_bad_input_is_rejected_and_changes_nothing(self):
        self.client.reset(policy=lambda snap: ZERO)
        start = self.client.run_for(0.2)[-1]
        names = list(ARM_JOINT_NAMES)
        bad = {
            "not_finite": dict(effort=[0.0] * 6 + [float("nan")]),
            "wrong_length": dict(effort=[1.0] * 5),
            "unknown_joint": dict(effort=[5.0] * 7, names=names[:6] + ["elbow"]),
            "unknown_mode": dict(effort=[5.0] * 7, mode=42),
            "position_limits": dict(effort=[], mode=JointCommand.POSITION_MODE, position=[0.0] * 7),
            "missing_joint": dict(effort=[1.0] * 6, names=names[:6]),
        }
        for kind, fields in bad.items():
            # 20 of each; on a starved machine the simulator's queue of one can drop a whole
            # burst, so go on (at most 3 s: at most two throttled lines) until one is logged
            deadline = time.monotonic() + 3.0
            sent = 0
            while sent < 20 or (not self.client.errors_logged("rejected joint_command/" + kind)
                                and time.monotonic() < deadline):
                self.client.command(**fields)
                sent += 1
                time.sleep(0.01)
        timeout_pub = rospy.Publisher(NS + "motion_controller/arm/joint_command_timeout", Float64,
                                      queue_size=1)
        time.sleep(0.5)
        timeout_pub.publish(Float64(float("nan")))
        res = self.client.reset_srv([0.0, 0.0, 0.0, 0.5, 0.0, 1.0, 0.0])  # joint 4 above its limit
        self.assertFalse(res.success)
        self.assertIn("panda_joint4", res.message)
        time.sleep(1.0)
        end = self.client.run_for(0.5)[-1]
        self.assertLess(np.linalg.norm(end.position_m - start.position_m), 0.5e-3)
        self.assertEqual(end.robot_mode, RobotState.ROBOT_MODE_MOVE)   # the valid zero commands
        for kind in bad:
            logged = self.client.errors_logged("rejected joint_command/" + kind)
            self.assertGreaterEqual(len(logged), 1, kind)
            self.assertLessEqual(len(logged), 3, f"{kind}: not throttled ({len(logged)} messages)")
        self.assertTrue(self.client.errors_logged("rejected joint_command_timeout"))
        self.assertTrue(self.client.errors_logged("rejected reset"))

    def test_e_a_joint_limit_crossing_is_a_reflex(self):
        push = np.array([0, 0, 0, 12.0, 0, 0, 0])  # drive joint 4 up to its limit
        self.client.reset(policy=lambda snap: push)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            snaps = self.client.run_for(0.0)
            if snaps[-1].robot_mode == RobotState.ROBOT_MODE_REFLEX:
                break
            time.sleep(0.05)
        rs = rospy.wait_for_message(NS + "custom_franka_state_controller/robot_state", RobotState, timeout=10)
        self.assertEqual(rs.robot_mode, RobotState.ROBOT_MODE_REFLEX)
        self.assertTrue(rs.current_errors.joint_reflex)
        self.assertTrue(rs.current_errors.joint_position_limits_violation
                        or rs.current_errors.joint_velocity_violation)
        t_reflex = snaps[-1].time_s
        later = [s for s in self.client.run_for(snaps[-1].time_s - snaps[0].time_s + 1.0)
                 if s.time_s > t_reflex + 0.5]
        self.assertTrue(all(s.robot_mode == RobotState.ROBOT_MODE_REFLEX for s in later))  # commands ignored
        self.assertLess(np.abs(later[-1].twist).max(), 0.02)                              # braked
        # franka_control's error recovery action clears it
        self.client.policy = None
        recovery = actionlib.SimpleActionClient("/franka_control/error_recovery", ErrorRecoveryAction)
        self.assertTrue(recovery.wait_for_server(rospy.Duration(10)))
        recovery.send_goal(ErrorRecoveryGoal())
        self.assertTrue(recovery.wait_for_result(rospy.Duration(10)))
        self.assertEqual(recovery.get_state(), actionlib.GoalStatus.SUCCEEDED)
        rs3 = rospy.wait_for_message(NS + "custom_franka_state_controller/robot_state", RobotState, timeout=10)
        self.assertEqual(rs3.robot_mode, RobotState.ROBOT_MODE_IDLE)
        self.assertFalse(rs3.current_errors.joint_reflex)
        self.assertTrue(rs3.last_motion_errors.joint_reflex)
        self.client.reset(policy=None)

    def test_f_pause_and_step(self):
        self.client.reset(policy=None)
        self.client.pause()
        time.sleep(0.2)
        t_before = self.client.step(0).sim_time
        res = self.client.step(25)
        self.assertTrue(res.success)
        self.assertAlmostEqual(res.sim_time - t_before, 0.025, places=9)
        time.sleep(0.2)
        self.assertAlmostEqual(self.client.step(0).sim_time, res.sim_time, places=9)  # still paused
        self.client.resume()
        self.assertFalse(self.client.step(1).success)  # stepping needs a pause


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "sim_lockstep", SimLockstepTest)
