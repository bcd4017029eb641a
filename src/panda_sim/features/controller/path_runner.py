"""A path run on the robot's clock: approach its start, run it, then hold or loop (no rospy).

The controller's ``goal_source: path`` (thesis 4.2, appendix A.3): the goal moves from where
the end effector is to the path's start, then follows ``path.position(t)`` with ``t`` the
robot's time since the run began; the clock stops while the compliance has the arm (thesis
4.2.3) or while the robot does not follow commands.

The approach is a trajectory, not a step of the goal: a straight segment from the end
effector's position to the start along a rest-to-rest cubic, whose duration is the shortest
that keeps its peak speed (``1.5 d / T``) and acceleration (``6 d / T^2``) within
:class:`ApproachLimits`, so that no law is asked for a jump. The path starts once the end
effector is within ``approach_tolerance_m`` of the start; if it never gets there (a law
without integral action resting short of it on a plant that is not its model), it starts
anyway once the end effector has settled (moved less than :data:`SETTLED_M` over
:data:`SETTLED_S`) after the segment, with the residual said in the event.
"""
import math
from dataclasses import dataclass

import numpy as np

#: Tolerance (s) when comparing robot time stamps.
_TIME_EPS_S = 1e-9
#: The end effector has settled once it moved less than this (m) ...
SETTLED_M = 5e-4
#: ... over this long (s), after the approach segment ended.
SETTLED_S = 0.5


@dataclass(frozen=True)
class ApproachLimits:
    """The approach segment's peak speed (m/s) and acceleration (m/s^2)."""

    max_speed_mps: float = 0.15
    max_acceleration_mps2: float = 1.0

    def duration_s(self, distance_m):
        """The shortest rest-to-rest cubic over ``distance_m`` within the limits (s)."""
        d = abs(float(distance_m))
        return max(1.5 * d / self.max_speed_mps, math.sqrt(6.0 * d / self.max_acceleration_mps2))


class PathRunner:
    """Runs a path on the robot's clock: approach its start, run, then hold or loop.

    Phases: ``approach`` (the goal moves along the approach segment to the start point; the
    path starts when the EE is within ``approach_tolerance_m``, or has settled short of it),
    ``running`` (the goal is ``path.position(t)``; the clock stops while :meth:`advance` is
    told to hold), ``done`` (the end point; with ``loop`` a new approach starts instead, so a
    path that does not end where it starts is re-entered continuously).
    """

    def __init__(self, path, approach_tolerance_m=0.005, loop=True,
                 approach_limits=ApproachLimits()):
        self.path = path
        self.approach_tolerance_m = float(approach_tolerance_m)
        self.loop = bool(loop)
        self.approach_limits = approach_limits
        self.start_m = np.asarray(path.position(0.0), dtype=float)
        self.end_m = np.asarray(path.position(path.duration_s), dtype=float)
        self.restart()

    def restart(self):
        self._goal = None
        self.phase = "approach"
        self.t_s = 0.0
        self.laps = 0
        self._begin_approach()

    def approach_again(self):
        """``~restart_path``: approach the start again and run the path from there, counting
        laps from 1. An approach in progress goes on as it is (it already leads to the start:
        begun again from where the arm is, it would only shift the path's start by when the
        request came); to approach from a pose the arm was moved to meanwhile, reset the
        controller instead. Returns whether a new approach began."""
        if self.phase == "approach":
            self.laps = 0
            return False
        self.restart()
        return True

    def _begin_approach(self):
        self._origin_m = None       # set by the first advance of the approach
        self._approach_s = 0.0      # time along the approach segment
        self._duration_s = 0.0
        self._still_m, self._still_s = None, 0.0

    def _segment(self):
        """``(position, velocity, acceleration)`` along the approach segment now."""
        if self._origin_m is None or self._approach_s >= self._duration_s:
            return self.start_m.copy(), np.zeros(3), np.zeros(3)
        T = self._duration_s
        u = self._approach_s / T
        gap = self.start_m - self._origin_m
        s, ds, dds = u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / T, (6.0 - 12.0 * u) / T ** 2
        return self._origin_m + s * gap, ds * gap, dds * gap

    def reference(self):
        """The goal position (m, base frame) now (a new array)."""
        return self._goal_state()[0].copy()

    def feedforward(self, hold=False):
        """``(velocity (3,), acceleration (3,))`` of the goal now (m/s, m/s^2): along the
        path, or along the approach segment; None when the goal is not moving (done, the
        clock held, the approach segment over)."""
        if hold:
            return None
        if self.phase == "approach":
            if self._origin_m is None or self._approach_s >= self._duration_s:
                return None
        elif self.phase != "running":
            return None
        _, v, a = self._goal_state()
        return v.copy(), a.copy()

    def _goal_state(self):
        """``(position, velocity, acceleration)`` of the goal now, evaluated once per state of
        the runner (:meth:`advance` and :meth:`restart` start a new one; a cycle asks for them
        more than once)."""
        if self._goal is None:
            if self.phase == "approach":
                self._goal = self._segment()
            elif self.phase == "done":
                self._goal = (self.end_m.copy(), np.zeros(3), np.zeros(3))
            else:
                self._goal = tuple(np.asarray(x, dtype=float) for x in self.path.state(self.t_s))
        return self._goal

    def advance(self, dt_s, position_m, hold=False, ready=True):
        """Move the clock on by ``dt_s`` unless ``hold``; returns an event string or None.

        ``ready`` False keeps an approach going even within the tolerance (the tuned profile:
        until its reference has come to rest on the start)."""
        dt = 0.0 if hold else max(dt_s, 0.0)
        self._goal = None
        if self.phase == "approach":
            return self._advance_approach(dt, np.asarray(position_m, dtype=float), ready)
        if self.phase != "running" or hold:
            return None
        self.t_s = min(self.t_s + dt, self.path.duration_s)
        if self.t_s >= self.path.duration_s - _TIME_EPS_S:
            self.laps += 1
            if self.loop:
                self.phase = "approach"
                self._begin_approach()
                return f"path lap {self.laps} done; approaching its start again"
            self.phase = "done"
            return f"path done ({self.laps} lap(s)); holding its end point"
        return None

    def _advance_approach(self, dt, position, ready):
        if self._origin_m is None:
            self._origin_m = position.copy()
            self._duration_s = self.approach_limits.duration_s(
                np.linalg.norm(self.start_m - position))
        else:
            self._approach_s = min(self._approach_s + dt, self._duration_s)
        residual_m = float(np.linalg.norm(position - self.start_m))
        if self._approach_s < self._duration_s or not ready:
            return None
        if residual_m <= self.approach_tolerance_m:
            return self._start("")
        if self._still_m is None or np.linalg.norm(position - self._still_m) > SETTLED_M:
            self._still_m, self._still_s = position.copy(), 0.0
            return None
        self._still_s += dt
        if self._still_s < SETTLED_S:
            return None
        return self._start(f"; the arm settled {residual_m * 1e3:.1f} mm from its start "
                           f"(approach tolerance {self.approach_tolerance_m * 1e3:g} mm): "
                           "starting from there")

    def _start(self, note):
        self.phase, self.t_s = "running", 0.0
        return f"path started (lap {self.laps + 1}, {self.path.duration_s:g} s){note}"
