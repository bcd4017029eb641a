#!/usr/bin/env python3
"""launch/path.launch (appendix A.3) against the simulator in lockstep: one lap of the cubic
circle, tracked as ``panda_sim.features.tracking_prediction`` predicts from the gains and the arm's inertia.

The prediction integrates ``Lambda ddx + D dx + P x = P r(t)`` along the path with the
Cartesian inertia at the path's start. The measured error (EE to the goal at the same time)
may exceed it by what the model leaves out, each bounded from the run's own numbers:

* the inertia changes round the circle: the error scales at most with the heaviest-to-start
  principal mass ratio seen along the lap (``sqrt`` of it for the natural frequency, but the
  lag ``D/P`` does not depend on the mass, so the ratio itself bounds it);
* the 100 Hz zero-order hold: on average half a period late, ``v_peak / (2 rate)``;
* the approach leaves the arm within the 5 mm approach tolerance, not at rest on the start.
"""
import os
import re
import sys
import unittest

import numpy as np
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import (CTRL, ControllerClient, cartesian_inertia_now_kg,  # noqa: E402
                               node_path)

from panda_sim.features.path_feasibility import check_path_feasibility  # noqa: E402
from panda_sim.features.tracking_prediction import predict_tracking  # noqa: E402
from panda_sim.features.task_space_control import TaskSpaceGains  # noqa: E402


def rms(values):
    return float(np.sqrt(np.mean(np.square(values))))


class PathTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_controller_path")
        cls.client = ControllerClient()
        cls.path = node_path()
        cls.p_pos = rospy.get_param(CTRL + "p_pos")
        cls.d_pos = rospy.get_param(CTRL + "d_pos")
        cls.rate_hz = rospy.get_param(CTRL + "rate_hz")
        cls.tolerance_m = rospy.get_param(CTRL + "path_approach_tolerance_m")

    def test_a_the_circle_is_tracked_as_predicted(self):
        c = self.client
        c.restart()
        c.wait_until(lambda: any("path started" in e for e in c.events), 60)
        t_start = float(re.search(r"\[t=([\d.]+) s\] path started",
                                  next(e for e in c.events if "path started" in e)).group(1))
        inertia0 = cartesian_inertia_now_kg()
        masses = []
        while c.now_s < t_start + self.path.duration_s:
            masses.append(np.linalg.eigvalsh(cartesian_inertia_now_kg()))
            c.run_for(1.0)
        positions = {round(t, 4): x for t, x, _ in c.states_since(t_start)}
        pairs = [(t, g, positions[round(t, 4)]) for t, g in list(c.goals)
                 if t_start <= t <= t_start + self.path.duration_s and round(t, 4) in positions]
        self.assertGreater(len(pairs), 100)
        errors = np.array([np.linalg.norm(g - x) for _, g, x in pairs])
        # the goal is the path at the controller's clock: check it follows the path's shape
        ts = np.array([t - t_start for t, _, _ in pairs])
        goal_vs_path = max(np.linalg.norm(g - self.path.position(t)) for (_, g, _), t in
                           zip(pairs, ts))
        self.assertLess(goal_vs_path, 2e-3)

        prediction = predict_tracking(self.path, self.p_pos, self.d_pos, inertia0)
        predicted = prediction.error_m[prediction.time_s <= self.path.duration_s]
        gains = TaskSpaceGains(p_pos=self.p_pos, d_pos=self.d_pos)
        verdict = check_path_feasibility(self.path, inertia_kg=inertia0, gains=gains)
        m0 = float(np.max(np.linalg.eigvalsh(inertia0)))
        m_ratio = max(1.0, max(float(m.max()) for m in masses) / m0)
        hold_m = self.path.peak_speed_mps() / (2.0 * self.rate_hz)
        bound = m_ratio * rms(predicted) + hold_m + self.tolerance_m
        print(f"\ncircle ({self.path.duration_s:g} s lap, peak "
              f"{self.path.peak_speed_mps():.3f} m/s)"
              f" at {self.rate_hz:g} Hz with P {self.p_pos:g} N/m, D {self.d_pos:g} N s/m: "
              f"measured RMS error {rms(errors) * 1e3:.2f} mm (max {errors.max() * 1e3:.2f} mm), "
              f"predicted RMS {rms(predicted) * 1e3:.2f} mm (max {predicted.max() * 1e3:.2f} mm, "
              f"contour {prediction.max_contour_error_m * 1e3:.2f} mm); bound {bound * 1e3:.2f} mm "
              f"(mass ratio {m_ratio:.2f}, hold {hold_m * 1e3:.2f} mm); feasibility: "
              f"{'ok' if verdict.ok else verdict.summary()}")
        self.assertTrue(verdict.ok, verdict.summary())
        self.assertLess(rms(errors), bound)
        self.assertLess(errors.max(), m_ratio * predicted.max() + hold_m + self.tolerance_m)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "controller_path", PathTest)
