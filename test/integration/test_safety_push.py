#!/usr/bin/env python3
"""The safety stop under a push ramped from 0 to 120 N in 1.2 s (a body wrench at panda_link7),
through the nodes, on the default plant and the default 80 N security threshold.

Asserted per direction (+y, -z): SAFETY_STOP at most 50 ms after the estimate's magnitude first
reaches the threshold; while the push is at most 100 N after the stop, the hand stays within 5 mm
of where it stopped, and no joint reflex, through the rest of the push (up to 120 N and down
again); ``~clear_stop`` then returns the arm.
"""
import os
import sys

import numpy as np
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import SafetyTestCase, check_estimator  # noqa: E402
from test_controller_compliance import event_time  # noqa: E402
from panda_sim.experiments.plan import trapezoid_layers  # noqa: E402
from panda_sim.msg import RobotState  # noqa: E402
from panda_sim.ros.sim_services import BODY  # noqa: E402

RAMP_S, PEAK_N, HELD_PUSH_N = 1.2, 120.0, 100.0
MAX_LATENCY_S, MAX_MOVED_M = 0.050, 5e-3
LAYERS = 60          # the ramp in 2 N steps every 20 ms
DIRECTIONS = {"+y": (0.0, 1.0, 0.0), "-z": (0.0, 0.0, -1.0)}


class SafetyPushTest(SafetyTestCase):
    NODE = "test_safety_push"

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        check_estimator(cls.client)

    def setUp(self):
        self.client.restart()

    def _push(self, name):
        c = self.client
        u = np.asarray(DIRECTIONS[name])
        t0 = c.now_s + 0.05
        for start, duration, share in trapezoid_layers(PEAK_N, t0, 0.0, RAMP_S, LAYERS):
            c.push(u * share, duration, start_s=start)
        t_held = t0 + RAMP_S * HELD_PUSH_N / PEAK_N      # the push reaches 100 N
        states = c.run_for(t_held - c.now_s + 0.05)
        reflex = c.robot_mode() == RobotState.ROBOT_MODE_REFLEX
        crossed = next((t for t, _, f in states if np.linalg.norm(f) >= self.threshold_n), None)
        t_stop = event_time(c.events, "SAFETY_STOP", t0)
        x_stop = None if t_stop is None else min(states, key=lambda s: abs(s[0] - t_stop))[1]
        moved = None if x_stop is None else max(
            (np.linalg.norm(x - x_stop) for t, x, _ in states if t_stop <= t <= t_held),
            default=None)
        print(f"\n{name}: estimate reached {self.threshold_n:g} N at "
              f"{'never' if crossed is None else f'{crossed - t0:.3f} s'} into the push, "
              f"SAFETY_STOP {'never' if t_stop is None else f'{t_stop - t0:.3f} s'}; the hand "
              f"then moved {'-' if moved is None else f'{moved * 1e3:.2f} mm'} while the push "
              f"<= {HELD_PUSH_N:g} N; reflex {reflex}")
        c.run_for(t0 + 2.0 * RAMP_S + 0.2 - c.now_s)    # the rest of the push, up and down
        reflex_after = c.robot_mode() == RobotState.ROBOT_MODE_REFLEX
        c.clear_wrenches(BODY)
        if reflex or reflex_after:
            c.recover()
        self.assertIsNotNone(crossed, "the estimate never reached the threshold")
        self.assertIsNotNone(t_stop, c.events)
        self.assertLessEqual(t_stop - crossed, MAX_LATENCY_S)
        self.assertIsNotNone(moved, f"the stop at {t_stop:.3f} s came after the push reached "
                                    f"{HELD_PUSH_N:g} N")
        self.assertLess(moved, MAX_MOVED_M)
        self.assertFalse(reflex)
        self.assertFalse(reflex_after)
        self.assertEqual(c.mode, "safety_stop")
        self.assertTrue(c.clear_stop().success)
        c.run_for(1.0)
        print(f"after the push: reflex {reflex_after}; modes {c.mode_sequence()}")
        self.assertEqual(c.mode_sequence()[-3:-1], ["safety_stop", "returning"])

    def test_a_push_along_plus_y(self):
        self._push("+y")

    def test_b_push_along_minus_z(self):
        self._push("-z")


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "safety_push", SafetyPushTest)
