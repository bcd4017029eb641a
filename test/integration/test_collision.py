#!/usr/bin/env python3
"""A collision with a wall versus a push by hand, seen through the external-force estimate:
the compliance controller's security threshold stops the arm in both, and the documented calls
recover it (``~reset`` after a collision, ``~clear_stop`` after a push)."""
import os
import sys

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import CTRL, SafetyTestCase  # noqa: E402

WALL_FACE_X_M = 0.40
#: wall-clock patience (s): lockstep on a loaded machine can run at a few % of real time
PATIENCE_S = 400.0
LONG = os.environ.get("PANDA_SIM_LONG") == "1"


def peak(states, t0, t1):
    """The largest estimated force (3,) between ``t0`` and ``t1``."""
    window = [s[2] for s in states if t0 <= s[0] <= t1]
    return max(window, key=np.linalg.norm) if window else np.zeros(3)


class CollisionTest(SafetyTestCase):
    NODE = "test_collision"

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.client.wait_for_marker_server()

    def _stop_time(self):
        c = self.client
        c.wait_until(lambda: c.mode == "safety_stop", PATIENCE_S)
        return c.now_s

    def test_a_collision_then_push(self):
        c = self.client
        start = c.position_m
        goal = start + np.array([0.3, 0.0, 0.0])      # 0.2 m behind the wall's face
        t_goal = c.now_s
        g = rospy.wait_for_message(CTRL + "goal", PoseStamped, timeout=10).pose.orientation
        quat = [g.x, g.y, g.z, g.w]
        c.send_goal(goal, quat)
        t_stop = self._stop_time()
        states = c.run_for(0.5, PATIENCE_S)
        allstates = c.states_since(t_goal)
        x_max = max(s[1][0] for s in allstates)
        f_stop = peak(allstates, t_stop - 0.05, t_stop + 0.002)
        contact = [s for s in allstates if np.linalg.norm(s[2]) > 20.0]
        t_contact = contact[0][0] if contact else float("nan")
        moved_after = float(np.linalg.norm(states[-1][1] - states[0][1]))
        speed_end = float(np.linalg.norm(states[-1][1] - states[-20][1]) / (states[-1][0] - states[-20][0]))
        print(f"\ncollision: EE reached x = {x_max:.4f} m (wall face {WALL_FACE_X_M} m, the hand's "
              f"frame sits behind its front); estimate above 20 N at t = {t_contact:.3f} s, "
              f"SAFETY_STOP at t = {t_stop:.3f} s ({(t_stop - t_contact) * 1e3:.0f} ms later) with "
              f"|F| = {np.linalg.norm(f_stop):.1f} N, F = {np.round(f_stop, 1).tolist()} N; moved "
              f"{moved_after * 1e3:.2f} mm in the 0.5 s after the stop, final speed "
              f"{speed_end * 1e3:.2f} mm/s")
        self.assertLess(x_max, WALL_FACE_X_M)               # the wall held it
        self.assertGreaterEqual(np.linalg.norm(f_stop), self.threshold_n * 0.9)
        self.assertLess(f_stop[0], -0.7 * np.linalg.norm(f_stop))   # the wall pushes along -x
        self.assertLess(moved_after, 0.02)   # held where it stopped, against the wall
        self.assertLess(speed_end, 0.01)
        self.assertEqual(c.mode, "safety_stop")            # latched
        # recover after a collision: ~reset (hold here; the old goal is behind the wall)
        res = c.reset_controller()
        self.assertTrue(res.success, res.message)
        c.wait_until(lambda: c.mode == "stiffness", PATIENCE_S)
        rest = c.run_for(0.5, PATIENCE_S)
        f_rest = float(np.linalg.norm(rest[-1][2]))
        print(f"after ~reset: mode stiffness, |F| {f_rest:.1f} N, EE moved "
              f"{np.linalg.norm(rest[-1][1] - rest[0][1]) * 1e3:.2f} mm")
        self.assertLess(f_rest, 20.0)
        self.assertEqual(c.mode, "stiffness")
        # a push by hand of 1.5 x the threshold, lifting the hand, for 0.1 s (a step, which a
        # hand does not do: sideways, along y, a 90 N step on link7 spins the wrist past joint
        # 5's 2.61 rad/s before any stop can act, a velocity reflex of the simulator)
        here = c.position_m
        f_push = np.array([0.0, 0.0, 1.5 * self.threshold_n])
        t_push = c.now_s
        c.push(f_push, 0.1)
        t_stop2 = self._stop_time()
        states = c.run_for(0.6, PATIENCE_S)
        f2 = peak(c.states_since(t_push), t_stop2 - 0.05, t_stop2 + 0.002)
        f_max = peak(c.states_since(t_push), t_push, t_push + 0.1)
        moved = float(np.linalg.norm(states[-1][1] - here))
        print(f"push {f_push[2]:.0f} N along +z: SAFETY_STOP at t = {t_stop2:.3f} s "
              f"({(t_stop2 - t_push) * 1e3:.0f} ms after its start) with |F| = "
              f"{np.linalg.norm(f2):.1f} N; peak estimate {np.round(f_max, 1).tolist()} N "
              f"(applied {f_push.tolist()}); the EE ended {moved * 1e3:.1f} mm from where the "
              "push began")
        self.assertLess(t_stop2 - t_push, 0.1)
        self.assertGreater(f2[2], 0.9 * self.threshold_n)
        self.assertLess(abs(np.linalg.norm(f_max) - f_push[2]), 0.1 * f_push[2])
        self.assertEqual(c.mode, "safety_stop")
        # a step (not a hand's ramp) lifts the soft stiffness-mode arm to ~0.5 m/s before the
        # estimate reaches the threshold; catching it may spin joint 6 past its limit: then the
        # simulator's reflex is the stop (docs/safety.md, known limits), recovered here
        reflex = c.robot_mode() == 4
        print(f"simulator reflex after the stop: {reflex}")
        if reflex:
            c.recover()
            c.run_for(0.2, PATIENCE_S)
            self.assertEqual(c.mode, "safety_stop")          # still latched
        # recover after a push: ~clear_stop (the reference is still good)
        res = c.clear_stop()
        self.assertTrue(res.success, res.message)
        try:
            c.wait_until(lambda: c.mode in ("returning", "stiffness"), PATIENCE_S)
        except AssertionError:
            raise AssertionError(f"after ~clear_stop ({res.message}): modes "
                                 f"{c.mode_sequence()[-6:]}") from None
        back, _ = c.run_until(lambda p: np.linalg.norm(p - here) < 0.005, 5.0 if LONG else 3.0,
                              hold_s=0.2)
        print(f"after ~clear_stop: back within 5 mm of the reference in {back} s, "
              f"{np.linalg.norm(c.position_m - here) * 1e3:.1f} mm from it at the end; modes "
              f"{c.mode_sequence()[-5:]}, estimate {np.round(c.states[-1][2], 1).tolist()} N")
        self.assertIsNotNone(back)
        self.assertNotEqual(c.robot_mode(), 4)   # no simulator reflex on the way


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "collision", CollisionTest)
