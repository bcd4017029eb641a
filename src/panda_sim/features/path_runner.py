"""A path run on the robot's clock: approach its start, run it, then hold or loop (no rospy).

The controller's ``goal_source: path`` (thesis 4.2, appendix A.3): the goal is the path's start
point until the end effector is there, then ``path.position(t)`` with ``t`` the robot's time
since the run began; the clock stops while the compliance has the arm (thesis 4.2.3).
"""
import numpy as np

#: Tolerance (s) when comparing robot time stamps.
_TIME_EPS_S = 1e-9


class PathRunner:
    """Runs a path on the robot's clock: approach its start, run, then hold or loop.

    Phases: ``approach`` (the goal is the start point until the EE is within
    ``approach_tolerance_m``), ``running`` (the goal is ``path.position(t)``; the clock stops
    while :meth:`advance` is told to hold), ``done`` (the end point; with ``loop`` a new
    approach starts instead, so a path that does not end where it starts is re-entered
    continuously).
    """

    def __init__(self, path, approach_tolerance_m=0.005, loop=True):
        self.path = path
        self.approach_tolerance_m = float(approach_tolerance_m)
        self.loop = bool(loop)
        self.start_m = np.asarray(path.position(0.0), dtype=float)
        self.end_m = np.asarray(path.position(path.duration_s), dtype=float)
        self.restart()

    def restart(self):
        self.phase = "approach"
        self.t_s = 0.0
        self.laps = 0

    def reference(self):
        """The goal position (m, base frame) now."""
        if self.phase == "approach":
            return self.start_m.copy()
        if self.phase == "done":
            return self.end_m.copy()
        return np.asarray(self.path.position(self.t_s), dtype=float)

    def feedforward(self, hold=False):
        """``(velocity (3,), acceleration (3,))`` of the path now (m/s, m/s^2), or None when
        the goal is not moving along it (approach, done, or the clock held)."""
        if self.phase != "running" or hold:
            return None
        return (np.asarray(self.path.velocity(self.t_s), dtype=float),
                np.asarray(self.path.acceleration(self.t_s), dtype=float))

    def advance(self, dt_s, position_m, hold=False, ready=True):
        """Move the clock on by ``dt_s`` unless ``hold``; returns an event string or None.

        ``ready`` False keeps an approach going even within the tolerance (the tuned profile:
        until its shaped reference has come to rest on the start)."""
        if self.phase == "approach":
            if ready and np.linalg.norm(np.asarray(position_m) - self.start_m) <= \
                    self.approach_tolerance_m:
                self.phase, self.t_s = "running", 0.0
                return f"path started (lap {self.laps + 1}, {self.path.duration_s:g} s)"
            return None
        if self.phase != "running" or hold:
            return None
        self.t_s = min(self.t_s + max(dt_s, 0.0), self.path.duration_s)
        if self.t_s >= self.path.duration_s - _TIME_EPS_S:
            self.laps += 1
            if self.loop:
                self.phase = "approach"
                return f"path lap {self.laps} done; approaching its start again"
            self.phase = "done"
            return f"path done ({self.laps} lap(s)); holding its end point"
        return None
