#!/usr/bin/env python3
"""The main job as ``make run`` starts it (main_job.test: ``main.launch`` with its defaults,
real time, headless) follows its circle on the default plant.

Watched from the start of the launch for ``RUN_SECONDS`` (30 s, ``make run``'s
``RUN_SECONDS=30``) of wall time, from the simulator's own topics:

* the controller's ``path started`` event comes at most 5 s after the robot first reports
  MOVE (the first command arrived);
* over the window the hand spans at least 80 % of the circle's diameter along y and along z,
  and its mean distance from the path's curve (the nearest point of the commanded circle, the
  thesis's cubic one) after the start is at most 10 mm; the mean distance from the ideal
  circle of radius 0.15 m is printed beside it (the cubic circle itself is 6.8 mm from it on
  average);
* once MOVE, robot_mode stays MOVE (no IDLE hold, no reflex);
* the state monitor prints the tracking error (its ``|e|`` lines reach rosout).

The figures are printed as ``main_job:`` lines. ``PANDA_SIM_MAIN_JOB_S`` (development only)
changes the window.
"""
import os
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from franka_core_msgs.msg import EndPointState, RobotState
from rosgraph_msgs.msg import Log
from std_msgs.msg import String

from panda_sim.model import robot_modes

import main_job_figures as fig

RUN_SECONDS = float(os.environ.get("PANDA_SIM_MAIN_JOB_S", "30"))
STATE_NS = "/panda_simulator/custom_franka_state_controller/"


class MainJobTest(unittest.TestCase):
    def test_the_main_job_follows_its_circle(self):
        rospy.init_node("test_main_job")
        lock = threading.Lock()
        samples, modes, log_lines = [], [], []
        first_move, started = [None], [None]

        def on_tip(msg):
            T = np.array(msg.O_T_EE, dtype=float).reshape(4, 4, order="F")
            with lock:
                samples.append((time.monotonic(), T[:3, 3].copy()))

        def on_robot(msg):
            now = time.monotonic()
            with lock:
                if msg.robot_mode == robot_modes.MOVE and first_move[0] is None:
                    first_move[0] = now
                if first_move[0] is not None:
                    modes.append(msg.robot_mode)

        def on_event(msg):
            if "] path started" in msg.data and started[0] is None:
                started[0] = time.monotonic()

        def on_log(msg):
            if msg.name.endswith("state_monitor") and "|e|" in msg.msg:
                log_lines.append(msg.msg)

        t0 = time.monotonic()
        subs = [rospy.Subscriber(STATE_NS + "tip_state", EndPointState, on_tip, queue_size=50),
                rospy.Subscriber(STATE_NS + "robot_state", RobotState, on_robot, queue_size=50),
                rospy.Subscriber("/panda_controller/events", String, on_event, queue_size=50),
                rospy.Subscriber("/rosout", Log, on_log, queue_size=200)]
        while time.monotonic() - t0 < RUN_SECONDS and not rospy.is_shutdown():
            time.sleep(0.1)
        for s in subs:
            s.unregister()
        with lock:
            t = np.array([s[0] for s in samples])
            ee = np.array([s[1] for s in samples])
            mode_list = list(modes)
        self.assertIsNotNone(first_move[0], "the robot never reported MOVE (no command)")
        self.assertIsNotNone(started[0], "the path never started")
        delay_s = started[0] - first_move[0]
        f = fig.figures(ee, ee[t >= started[0]])
        names = {n: name for name, n in robot_modes.BY_NAME.items()}
        others = sorted({names.get(m, str(m)) for m in mode_list if m != robot_modes.MOVE})
        print(f"main_job: path started {delay_s:.2f} s after the first MOVE; {fig.describe(f)}; "
              f"modes other than MOVE: {others or 'none'} ("
              f"{sum(m != robot_modes.MOVE for m in mode_list)} of {len(mode_list)} robot "
              f"states); "
              f"state monitor lines with |e|: {len(log_lines)}", flush=True)
        self.assertLessEqual(delay_s, fig.MAX_START_DELAY_S)
        self.assertGreaterEqual(f["coverage_y"], fig.MIN_COVERAGE)
        self.assertGreaterEqual(f["coverage_z"], fig.MIN_COVERAGE)
        self.assertLessEqual(f["mean_to_path_m"], fig.MAX_MEAN_DISTANCE_M)
        self.assertNotIn("REFLEX", others, "a reflex on the main job")
        self.assertNotIn("USER_STOPPED", others)
        moving = sum(m == robot_modes.MOVE for m in mode_list) / len(mode_list)
        self.assertGreaterEqual(moving, fig.MIN_MOVE_SHARE, "robot_mode MOVE too rarely")
        self.assertTrue(log_lines, "the state monitor printed no tracking error")


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "test_main_job", MainJobTest)
