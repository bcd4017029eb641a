#!/usr/bin/env python3
"""launch/path.launch with ``profile:=tuned`` (docs/tuned_profile.md) in lockstep: the thesis's
10 s circle tracked within the tuned profile's targets, and a 5 N push held.

* the circle (appendix A.3): RMS distance from the EE to the path point of the same stamp over
  the lap's first ``CIRCLE_S`` seconds (the whole lap with PANDA_SIM_LONG=1) under 2 mm; the
  thesis's PD at 100 Hz lags this circle by about 20 mm (tests/controller_path.test);
* a 5 N downward push on ``panda::panda_link7`` for 2 s (thesis 5.3, Fig. 5.4) while the arm
  follows the circle: the EE stays within 2 mm of the path point (the thesis's 50 N/m would
  give 100 mm); the expected figure is ``(Lambda Kp)^-1 f``, about 0.7 mm on z.

Both are the issue's targets; the figures are printed (rosunit XML system-out).
"""
import os
import re
import sys
import unittest

import numpy as np
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import CTRL, ControllerClient  # noqa: E402
from geometry_msgs.msg import Wrench  # noqa: E402

from panda_sim.features.paths import path_from_params  # noqa: E402
from panda_sim.ros.sim_services import BODY  # noqa: E402

LONG = os.environ.get("PANDA_SIM_LONG") == "1"
#: simulated seconds of the lap whose tracking error is measured
CIRCLE_S = 10.0 if LONG else 2.0
PUSH_N = 5.0
PUSH_S = 2.0
TARGET_M = 2e-3


def rms(values):
    return float(np.sqrt(np.mean(np.square(values))))


class TunedProfileTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_controller_tuned")
        assert rospy.get_param(CTRL + "profile") == "tuned"
        cls.client = ControllerClient()
        params = dict(rospy.get_param(CTRL + "path_params", {}) or {})
        params["type"] = rospy.get_param(CTRL + "path_type")
        cls.path = path_from_params(params)

    def _pairs(self, t0, t1):
        """(t, goal, position) for every published goal in [t0, t1] with a state of its stamp."""
        c = self.client
        positions = {round(t, 4): x for t, x, _ in c.states_since(t0)}
        return [(t, g, positions[round(t, 4)]) for t, g in list(c.goals)
                if t0 <= t <= t1 and round(t, 4) in positions]

    def test_circle_then_push(self):
        c = self.client
        c.wait_until(lambda: any("path started" in e for e in c.events), 60)
        t_start = float(re.search(r"\[t=([\d.]+) s\] path started",
                                  next(e for e in c.events if "path started" in e)).group(1))
        c.wait_until(lambda: c.now_s >= t_start + CIRCLE_S, 300)
        pairs = self._pairs(t_start, t_start + CIRCLE_S)
        # the 50 Hz ~goal, each with the state of its stamp (a loaded machine drops some states)
        self.assertGreater(len(pairs), 5 * CIRCLE_S)
        errors = np.array([np.linalg.norm(g - x) for _, g, x in pairs])
        # the goal is the path at the controller's clock
        off_path = max(np.linalg.norm(g - self.path.position(t - t_start)) for t, g, _ in pairs)
        self.assertLess(off_path, 2e-3)
        print(f"\ntuned circle ({self.path.duration_s:g} s lap, first {CIRCLE_S:g} s): RMS "
              f"{rms(errors) * 1e3:.3f} mm, max {errors.max() * 1e3:.3f} mm "
              f"(target RMS < {TARGET_M * 1e3:g} mm)")
        self.assertLess(rms(errors), TARGET_M)

        if LONG:   # the lap is over: the path holds its end point (path_loop false)
            c.wait_until(lambda: any("path done" in e for e in c.events), 120)
        wrench = Wrench()
        wrench.force.z = -PUSH_N
        t_push = c.now_s
        res = c.apply_wrench(body_name=BODY, reference_frame="world", wrench=wrench,
                             duration=rospy.Duration(PUSH_S))
        self.assertTrue(res.success, res.status_message)
        c.wait_until(lambda: c.now_s >= t_push + PUSH_S + 0.3, 300)
        pushed = self._pairs(t_push, t_push + PUSH_S + 0.3)
        self.assertGreater(len(pushed), 5 * PUSH_S)
        forces = [f for t, _, f in c.states_since(t_push) if t <= t_push + PUSH_S]
        deviation = np.array([np.linalg.norm(g - x) for _, g, x in pushed])
        print(f"tuned 5 N push for {PUSH_S:g} s ({'holding the path end' if LONG else 'during the circle'}"
              f"): deviation from the reference max {deviation.max() * 1e3:.3f} mm, "
              f"estimated force peak {max(abs(f[2]) for f in forces):.2f} N on z "
              f"(target < {TARGET_M * 1e3:g} mm)")
        # the push really happened (the estimate sees it) and was held
        self.assertGreater(max(abs(f[2]) for f in forces), 0.8 * PUSH_N)
        self.assertLess(deviation.max(), TARGET_M)


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "controller_tuned", TunedProfileTest)
