#!/usr/bin/env python3
"""A client that behaves like the thesis's circle script (appendix A.3, "circular control
thread"), for panda_simulator.

Everything as the A.1 client (:mod:`thesis_a1_client`: topics, franka_core_msgs, 100 Hz
TORQUE_MODE with stamp 0, the same PD law and gains), except the goal position: at every
command it is the circle point of :func:`thesis_law.circle_goal_m` at the path time, and the
path time advances by 1/100 s per command (as the script counts ``t = t + 0.01``), so a late
loop slows the path down rather than skipping it. The coordinates are the thesis's, hard-coded
in the base frame for panda_simulator's ``panda_hand`` end effector: plane x = 0.31091106 m,
centre (y, z) = (0.00948111, 0.70) m, radius 0.15 m, 10 s per lap, starting at the bottom
point. The goal orientation is the start orientation; a MOUSE_UP on the marker changes the goal
orientation only (the script's circle ignores the marker's position).

As a script: ``python3 test/integration/thesis_a3_client.py`` beside ``sim.launch``.
"""
import thesis_law as law
from thesis_a1_client import ThesisA1Client, main


class ThesisA3Client(ThesisA1Client):
    def __init__(self, namespace="panda_simulator", stop_when_reached=False):
        super().__init__(namespace, stop_when_reached)
        self.path_time_s = 0.0
        #: (path time s, goal position, EE position) at every sample, for the tests
        self.samples = []

    def goal(self):
        t = self.path_time_s
        p_goal = law.circle_goal_m(t)
        self.path_time_s = t + 1.0 / law.RATE_HZ
        with self._lock:
            R_goal, T = self.goal_R, self._T_base_ee
        self.samples.append((t, p_goal, T[:3, 3].copy()))
        return p_goal, R_goal


if __name__ == "__main__":
    main(ThesisA3Client)
