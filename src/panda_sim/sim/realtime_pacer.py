"""Pacing a fixed-step simulation to wall time without losing steps after a stall.

A loop paced by ``rospy.Rate`` sleeps a fixed period after each step, so every stall of the
machine is simulated time lost for good. :class:`RealtimePacer` instead compares simulated
time with wall time since the start and tells the loop how many steps are due: after a stall it
runs the missed steps back to back (up to ``max_catch_up_s``; beyond that it drops the excess
and counts it, rather than running behind for ever).
"""


class RealtimePacer:
    """How many steps are due at a given wall time.

    :param step_s: the physics step.
    :param real_time_factor: simulated seconds per wall second (1.0 = real time).
    :param max_catch_up_s: the largest backlog, in simulated seconds, that is made up.
    """

    def __init__(self, step_s, real_time_factor=1.0, max_catch_up_s=0.5):
        if step_s <= 0 or real_time_factor <= 0 or max_catch_up_s < 0:
            raise ValueError("step_s and real_time_factor must be > 0, max_catch_up_s >= 0")
        self.step_s = float(step_s)
        self.real_time_factor = float(real_time_factor)
        self.max_catch_up_steps = int(round(max_catch_up_s / step_s))
        self._wall_start_s = None
        self._steps_done = 0
        self._steps_offset = 0
        self.dropped_steps = 0

    def start(self, wall_s):
        self._wall_start_s = float(wall_s)
        self._steps_done = 0
        self._steps_offset = 0

    def due_steps(self, wall_s):
        """Steps to run now so that simulated time catches up with ``wall_s``."""
        if self._wall_start_s is None:
            self.start(wall_s)
        target = int((wall_s - self._wall_start_s) * self.real_time_factor / self.step_s)
        due = target - self._steps_offset - self._steps_done
        if due > self.max_catch_up_steps:
            dropped = due - self.max_catch_up_steps
            self._steps_offset += dropped
            self.dropped_steps += dropped
            due = self.max_catch_up_steps
        return max(due, 0)

    def stepped(self, n=1):
        """Record that ``n`` steps were run."""
        self._steps_done += n

    def wall_time_of_last_step(self):
        """Wall time at which the simulated instant reached by the steps run so far was due
        (the true time of the newest state, even while catching up)."""
        return self._wall_start_s + (self._steps_done + self._steps_offset) * \
            self.step_s / self.real_time_factor

    def wall_time_of_next_step(self):
        """Wall time at which the next step falls due."""
        return self._wall_start_s + (self._steps_done + self._steps_offset + 1) * \
            self.step_s / self.real_time_factor
