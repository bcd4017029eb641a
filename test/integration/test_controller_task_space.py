#!/usr/bin/env python3
"""launch/task_space.launch (appendix A.1) against the simulator in lockstep.

Expected figures come from the gains: the time to settle within 5 mm is the PD's closed loop
``m ddx + D dx + P x = P r`` on the arm's Cartesian inertia along the move
(``ln(e0 / (tol sqrt(1 - zeta^2))) / (zeta omega_n)``), with the heaviest principal Cartesian
mass (the slowest mode, which the inertia coupling excites on any move); the arm must be, and
stay for 1 s, within 2.5 mm (half the 5 mm asked) before 1.25 times that (for 2.5 mm) plus
0.5 s, and end within 5 mm.
"""
import math
import os
import sys
import time
import unittest

import dynamic_reconfigure.client
import numpy as np
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import (CTRL, ControllerClient, heaviest_mass_kg,  # noqa: E402
                               settle_time_s, start_pose)

from visualization_msgs.msg import InteractiveMarkerControl  # noqa: E402


class TaskSpaceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_controller_task_space")
        cls.client = ControllerClient()
        cls.marker = cls.client.wait_for_marker_server()

    def test_a_the_marker_sits_at_the_start_pose(self):
        markers = {m.name: m for m in self.marker.markers}
        self.assertIn("ee_goal", markers)
        m = markers["ee_goal"]
        self.assertEqual(m.header.frame_id, "panda_link0")
        modes = [c.interaction_mode for c in m.controls]
        self.assertIn(InteractiveMarkerControl.MOVE_ROTATE_3D, modes)
        self.assertEqual(modes.count(InteractiveMarkerControl.MOVE_AXIS), 3)
        self.assertEqual(modes.count(InteractiveMarkerControl.ROTATE_AXIS), 3)
        p = m.pose.position
        self.assertLess(np.linalg.norm(np.array([p.x, p.y, p.z]) - self.client.position_m), 2e-3)

    def test_b_the_arm_reaches_a_marker_goal_within_5_mm(self):
        c = self.client
        c.restart()
        x0, q0 = start_pose()
        offset = np.array([0.10, 0.15, -0.10])
        goal = x0 + offset
        mass = heaviest_mass_kg()
        gains = rospy.get_param(CTRL + "p_pos"), rospy.get_param(CTRL + "d_pos")
        # settled = within half the 5 mm for 1 s, so the check at the end has margin
        t_settle = settle_time_s(gains[0], gains[1], mass, np.linalg.norm(offset), 2.5e-3)
        t0 = c.now_s
        c.send_goal(goal, q0)
        c.wait_until(lambda: c.goals and np.linalg.norm(c.goals[-1][1] - goal) < 1e-9, 30)
        took, _ = c.run_until(lambda x: np.linalg.norm(x - goal) < 2.5e-3,
                              1.25 * t_settle + 0.5)
        err = np.linalg.norm(c.position_m - goal)
        print(f"\nmarker goal {np.round(offset, 3)} m away: heaviest principal mass "
              f"{mass:.2f} kg, predicted 2.5 mm settling within {t_settle:.2f} s, settled after "
              f"{took if took is None else round(took, 2)} s, error {err * 1e3:.2f} mm after "
              f"{c.now_s - t0:.2f} s")
        self.assertIsNotNone(took, f"not within 2.5 mm after {1.25 * t_settle + 0.5:.1f} s")
        self.assertLess(err, 5e-3)

    def test_c_bad_goals_are_refused_and_change_nothing(self):
        c = self.client
        c.restart()
        x0, q0 = start_pose()
        goal_before = c.goals[-1][1].copy()
        bad = {
            "nan position": ([math.nan, 0.0, 0.5], q0, "panda_link0"),
            "inf position": ([0.3, math.inf, 0.5], q0, "panda_link0"),
            "zero quaternion": (x0 + 0.1, [0.0, 0.0, 0.0, 0.0], "panda_link0"),
            "nan quaternion": (x0 + 0.1, [math.nan, 0.0, 0.0, 1.0], "panda_link0"),
            "other frame": (x0 + 0.1, q0, "world_elsewhere"),
        }
        for position, quat, frame in bad.values():
            for _ in range(15):
                c.send_goal(position, quat, frame_id=frame)
                time.sleep(0.01)
        c.run_for(1.0)
        self.assertEqual(c.goals[-1][1].tolist(), goal_before.tolist())
        self.assertLess(np.linalg.norm(c.position_m - x0), 1e-3)
        refused = c.controller_logs("goal refused")
        self.assertGreaterEqual(len(refused), 2)
        self.assertLessEqual(len(refused), 8, f"not throttled: {len(refused)} messages")
        self.assertTrue(c.controller_logs("previous goal kept"))
        self.assertTrue(c.controller_logs("frame"))

    def test_d_reconfigure_refuses_nan_negative_and_disordered_values(self):
        dr = dynamic_reconfigure.client.Client("/panda_controller", timeout=30)
        before = dr.get_configuration(timeout=10)
        for change in ({"p_pos": -10.0}, {"d_pos": float("nan")},
                       {"wall_stiffness_npm": -1.0},
                       {"security_threshold_n": 10.0},     # below the minimum force (20 N)
                       {"p_ori": float("inf")}):
            after = dr.update_configuration(change)
            for name in change:
                self.assertEqual(after[name], before[name], f"{change} was not refused")
            self.assertEqual(rospy.get_param(CTRL + list(change)[0]), before[list(change)[0]])
        refused = self.client.controller_logs("reconfigure refused")
        time.sleep(0.5)
        refused = self.client.controller_logs("reconfigure refused")
        self.assertGreaterEqual(len(refused), 5)
        self.assertTrue(any("p_pos" in m.msg for m in refused))
        self.assertTrue(any("security_threshold_n" in m.msg for m in refused))
        ok = dr.update_configuration({"p_pos": 60.0})
        self.assertEqual(ok["p_pos"], 60.0)
        dr.update_configuration({"p_pos": before["p_pos"]})


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "controller_task_space", TaskSpaceTest)
