#!/usr/bin/env python3
"""The thesis's appendix scripts, as clients of panda_sim in real time (thesis_clients.test:
``sim.launch plant:=gazebo``, panda_simulator's arm as the thesis ran it: its description's
inertials, viscous joint damping, no dry friction, gravity compensated exactly).

In order, on one arm (the tests share it, and unittest runs them by name), what the thesis
showed:

a. the A.1 client, started with its goal at the current pose, holds still: the EE drifts less
   than 2 mm over 5 s;
b. a MOUSE_UP feedback on the "basic_control" marker 12 cm above: the client takes it as its
   goal and the EE gets within 1 cm of it in at most 10 s of wall time, without a reflex, and
   stays within 1 cm over the next 3 s (offline, test/unit/system/test_thesis_gains.py: within 1 cm
   in about 2.4 s);
c. the A.3 client runs its circle for two laps without a reflex or an error flag, and over the
   second lap the EE covers at least 70 % of the circle's diameter along y and along z. Its
   lag behind the moving goal (the delay that brings the EE nearest the goal, and the RMS
   distance then) and its distance from the ideal circle are printed, not asserted.

The robot's modes and errors are taken from every robot_state the client receives.
"""
import time
import unittest

import numpy as np
import rospy
import rostest
from franka_core_msgs.msg import RobotState
from visualization_msgs.msg import InteractiveMarkerFeedback

import thesis_law as law
from thesis_a1_client import MARKER_NAME, MARKER_SERVER, ThesisA1Client, pose_from_matrix
from thesis_a3_client import ThesisA3Client
from waiting import wait_for

#: the (b) goal's offset from the start pose (m, base frame)
GOAL_OFFSET_M = np.array([0.0, 0.0, 0.12])


def sample_positions(client, duration_s, period_s=0.01):
    """The client's EE positions every ``period_s`` of wall time over ``duration_s``."""
    out = []
    deadline = time.monotonic() + duration_s
    while time.monotonic() < deadline:
        out.append(client.pose()[:3, 3])
        time.sleep(period_s)
    return np.array(out)


class ThesisClientsTest(unittest.TestCase):
    a1 = None

    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_thesis_clients")
        cls.a1 = ThesisA1Client()
        cls.a1.start(timeout_s=90.0)
        cls.start_T = cls.a1.pose()
        cls.feedback_pub = rospy.Publisher(MARKER_SERVER + "/feedback", InteractiveMarkerFeedback,
                                           queue_size=1, latch=False)

    def assert_no_reflex(self, client):
        self.assertNotIn(RobotState.ROBOT_MODE_REFLEX, client.robot_modes_seen,
                         f"errors seen: {sorted(client.errors_seen)}")
        self.assertEqual(client.errors_seen, set())

    def test_a_holds_still_at_the_start_goal(self):
        positions = sample_positions(self.a1, 5.0)
        drift = np.linalg.norm(positions - positions[0], axis=1).max()
        print(f"[thesis A.1] hold: max drift over 5 s {drift * 1e3:.2f} mm, "
              f"{self.a1.commands_sent} commands so far")
        self.assertGreater(self.a1.commands_sent, 100)
        self.assertLess(drift, 0.002)
        self.assert_no_reflex(self.a1)

    def test_b_moves_towards_a_marker_goal(self):
        goal = self.start_T.copy()
        goal[:3, 3] += GOAL_OFFSET_M
        feedback = InteractiveMarkerFeedback(marker_name=MARKER_NAME, client_id="/rviz/test",
                                             event_type=InteractiveMarkerFeedback.MOUSE_UP,
                                             pose=pose_from_matrix(goal))
        feedback.header.frame_id = "panda_link0"
        self.assertTrue(wait_for(lambda: self.feedback_pub.get_num_connections() > 0, 30.0),
                        "the marker server did not subscribe to its feedback topic")
        t0 = time.monotonic()
        # as RViz does, one MOUSE_UP at the release; resent until the server took it
        self.assertTrue(wait_for(lambda: self.feedback_pub.publish(feedback) or
                                 np.allclose(self.a1.goal()[0], goal[:3, 3]), 10.0),
                        "the MOUSE_UP feedback did not become the client's goal")

        def distance():
            return float(np.linalg.norm(self.a1.pose()[:3, 3] - goal[:3, 3]))

        reached = wait_for(lambda: distance() < 0.01, 10.0)
        took_s = time.monotonic() - t0
        print(f"[thesis A.1] goal {np.linalg.norm(GOAL_OFFSET_M) * 100:.0f} cm away: "
              f"{'within 1 cm after' if reached else 'NOT within 1 cm in'} {took_s:.1f} s "
              f"wall; distance {distance() * 1e3:.1f} mm; script error "
              f"{self.a1.error * 1e3:.1f} mm")
        positions = sample_positions(self.a1, 3.0)
        final = np.linalg.norm(positions - goal[:3, 3], axis=1)
        print(f"[thesis A.1] over the next 3 s: distance {final.min() * 1e3:.1f}.."
              f"{final.max() * 1e3:.1f} mm, final {final[-1] * 1e3:.1f} mm")
        self.assertTrue(reached, f"not within 1 cm of the marker's goal in 10 s "
                                 f"({distance() * 1e3:.1f} mm)")
        self.assertLess(final.max(), 0.01, "left the goal again")
        self.assert_no_reflex(self.a1)

    def test_c_a3_circle(self):
        self.a1.stop()   # its publisher stays: A.3's shares the process's connection to the sim
        a3 = ThesisA3Client()
        self.assertTrue(wait_for(lambda: a3._pub.get_num_connections() > 0, 30.0))
        a3.start(timeout_s=30.0)
        laps = 2
        self.assertTrue(wait_for(lambda: a3.path_time_s >= laps * law.CIRCLE_PERIOD_S,
                                 laps * law.CIRCLE_PERIOD_S * 3.0),
                        f"path time only {a3.path_time_s:.1f} s")
        mode_while_commanding = a3.robot_mode
        a3.stop()
        t = np.array([s[0] for s in a3.samples])
        goal = np.array([s[1] for s in a3.samples])
        ee = np.array([s[2] for s in a3.samples])
        lag = np.linalg.norm(ee - goal, axis=1)
        second = t >= law.CIRCLE_PERIOD_S
        shape = law.circle_radial_error_m(ee[second])
        span_y, span_z = law.circle_coverage(ee[second])
        lag_s, lagged_rms_m = law.tracking_lag_s(goal[second], ee[second])
        rms = lambda v: float(np.sqrt(np.mean(np.square(v))))  # noqa: E731
        print(f"[thesis A.3] {len(t)} samples, {t[-1]:.1f} s of path; RMS EE-goal distance "
              f"lap 1 {rms(lag[~second]) * 1e3:.1f} mm, lap 2 {rms(lag[second]) * 1e3:.1f} mm "
              f"(max {lag[second].max() * 1e3:.1f}); lap 2 lag {lag_s:.2f} s (then "
              f"{lagged_rms_m * 1e3:.1f} mm RMS from the goal); distance from the ideal circle "
              f"RMS {rms(shape) * 1e3:.1f} mm, max {shape.max() * 1e3:.1f} mm; span y "
              f"{span_y * 100:.0f} %, z {span_z * 100:.0f} % of the diameter")
        self.assert_no_reflex(a3)
        self.assertGreaterEqual(len(t), laps * law.CIRCLE_PERIOD_S * law.RATE_HZ)
        self.assertEqual(mode_while_commanding, RobotState.ROBOT_MODE_MOVE,
                         "the robot was not executing A.3's torques")
        self.assertGreaterEqual(span_y, 0.7, "the circle's y extent was not covered")
        self.assertGreaterEqual(span_z, 0.7, "the circle's z extent was not covered")


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "thesis_clients", ThesisClientsTest)
