#!/usr/bin/env python3
"""launch/all_features.launch in lockstep: a path with compliance on (thesis 4.2.3).

The arm runs the circle; a 40 N push switches to force mode after the 0.3 s detection delay:
the path's clock stops, the tool leaves the path (the operator moves it), and after the release
the arm returns at ``return_speed_mps`` to the point where the path stopped and the path resumes
from there (the goal continues along the path from the paused point). Fails at once, with
the reading, if the simulator's external wrench estimate does not read a push.
"""
import os
import re
import sys
import unittest

import numpy as np
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import (CTRL, ControllerClient, check_estimator,  # noqa: E402
                               node_path)
from test_controller_compliance import event_time  # noqa: E402



class PathComplianceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_controller_path_compliance")
        cls.client = ControllerClient()
        cls.path = node_path()
        cls.return_speed = rospy.get_param(CTRL + "return_speed_mps")
        check_estimator(cls.client)

    def test_a_a_push_moves_the_tool_off_the_path_and_the_path_resumes(self):
        c = self.client
        c.restart()
        c.wait_until(lambda: any("path started" in e for e in c.events), 60)
        c.run_for(2.0)
        t0 = c.now_s
        c.push([40.0, 0.0, 0.0], 0.7)
        c.run_for(0.8)
        paused = event_time(c.events, "path paused", t0)
        self.assertIsNotNone(paused, c.events)
        t_path = float(re.search(r"path paused at t = ([\d.]+) s",
                                 next(e for e in c.events if "path paused" in e)).group(1))
        p_paused = self.path.position(t_path)
        off = max(np.linalg.norm(x - p_paused) for _, x, _ in c.states_since(t0))
        c.run_for(off / self.return_speed + 1.0)
        t_resume = event_time(c.events, "RETURNING -> STIFFNESS", t0)
        self.assertIsNotNone(t_resume, c.events)
        c.run_for(1.5)
        after = [(t, g) for t, g in list(c.goals) if t_resume < t <= t_resume + 1.5]
        # the goal continues along the path from the paused point, on the robot's clock
        deviation = max(np.linalg.norm(g - self.path.position(t_path + (t - t_resume)))
                        for t, g in after)
        moved_on = np.linalg.norm(after[-1][1] - p_paused)
        positions = {round(t, 4): x for t, x, _ in c.states_since(t_resume + 1.0)}
        tracking = max(np.linalg.norm(g - positions[round(t, 4)]) for t, g in after
                       if round(t, 4) in positions)
        print(f"\n40 N push at path t = {t_path:.2f} s: {off * 1e3:.0f} mm off the path, back and "
              f"resumed {t_resume - paused:.2f} s after the pause; goal vs path after the resume "
              f"{deviation * 1e3:.2f} mm, moved on {moved_on * 1e3:.0f} mm in 1.5 s, tracking "
              f"error "
              f"{tracking * 1e3:.1f} mm; modes {c.mode_sequence()}")
        self.assertGreater(off, 0.05)
        self.assertEqual(c.mode_sequence()[-3:], ["force", "returning", "stiffness"])
        self.assertLess(deviation, 2e-3)
        self.assertGreater(moved_on, 0.05)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "controller_path_compliance", PathComplianceTest)
