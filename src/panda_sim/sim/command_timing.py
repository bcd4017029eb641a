"""How long a TORQUE command is applied: a few of its client's own command periods (no ROS).

A TORQUE_MODE effort is a torque computed from one state; applied for much longer than the
client takes to send the next one, it is no longer what the client would send (on a light joint
a few tens of ms of an old damping torque are a velocity reflex). How long is too long depends
on the client: a 1 kHz client's command is old after a few ms, a 100 Hz client's (the thesis's
scripts, franka_ros_interface) after a few tens of ms. So the simulator measures each stream's
command period and applies a command for ``hold_periods`` of them (:func:`torque_hold_s`),
never longer than the command timeout.

:class:`CommandPeriodEstimator` estimates the period in simulated time from the reception times
of the commands:

* the period is the median of the last :data:`PERIOD_WINDOW` inter-arrival intervals, so a
  jittered stream gets its typical period and one long gap (a stall of the machine) is outvoted;
* while fewer than :data:`PERIOD_WINDOW` intervals are known (early in a stream, when the
  median has few intervals to outvote a gap with), an interval is clipped to
  :data:`INTERVAL_GROWTH_MAX` times the current estimate before it is recorded, so that a gap
  there cannot make the next window huge either. A client that slows down is followed once
  most of the window has its new period; one that speeds up, as soon as that is the median;
* commands received in the same physics step (``min_period_s``) are one answer, as far as the
  arm can tell: the interval between them is not recorded, and the period is never taken below
  one step. (A simulator busy with a batch of steps takes the commands that arrived meanwhile
  together; recorded, those near-zero intervals would outvote the client's true period.)
* a stream ends when its command times out or is dropped (reflex, reset, user stop, error
  recovery): :meth:`~CommandPeriodEstimator.new_stream` forgets the intervals (the gap between
  two streams is not a period) but keeps the estimate as the new stream's first guess until the
  new stream's first interval, so the first command after a gap is not applied for the whole
  timeout. Only before the first interval ever (a fresh simulator) is no period known: then a
  command is applied until the timeout, as panda_simulator does.
"""
import statistics
from collections import deque

import numpy as np

#: Inter-arrival intervals the period is the median of.
PERIOD_WINDOW = 15
#: Until the window is full, an interval is recorded as at most this many times the current
#: period estimate.
INTERVAL_GROWTH_MAX = 2.0


class CommandPeriodEstimator:
    """The command period of one robot's command stream, in simulated time; see the module.

    :param min_period_s: the estimate's floor (s, >= 0), the physics step.
    """

    def __init__(self, min_period_s=0.0, window=PERIOD_WINDOW, growth_max=INTERVAL_GROWTH_MAX):
        if not (np.isfinite(min_period_s) and min_period_s >= 0.0):
            raise ValueError(f"min_period_s must be finite and >= 0, got {min_period_s!r}")
        if int(window) < 1 or not growth_max >= 1.0:
            raise ValueError(f"window must be >= 1 and growth_max >= 1, got {window!r}, "
                             f"{growth_max!r}")
        self.min_period_s = float(min_period_s)
        self.growth_max = float(growth_max)
        self._intervals = deque(maxlen=int(window))
        self._last_s = None
        #: the estimate (s); None while no period is known
        self.period_s = None

    def command_received(self, t_s):
        """A command of the running stream arrived at simulated time ``t_s``."""
        t = float(t_s)
        if self._last_s is not None:
            interval = max(t - self._last_s, 0.0)
            if interval < 0.5 * self.min_period_s:    # the same step: one answer
                self._last_s = t
                return
            if self.period_s is not None and len(self._intervals) < self._intervals.maxlen:
                interval = min(interval, self.growth_max * self.period_s)
            self._intervals.append(interval)
            # statistics.median of a few floats: ~1 us, numpy's ~15 us (once per command)
            self.period_s = max(statistics.median(self._intervals), self.min_period_s)
        self._last_s = t

    def new_stream(self):
        """The stream ended (timeout, reflex, reset, user stop, recovery); the next command
        starts a new one, with the last estimate as its first guess."""
        self._intervals.clear()
        self._last_s = None


def torque_hold_s(period_s, hold_periods, timeout_s):
    """How long a TORQUE command is applied after its reception (s): ``hold_periods`` command
    periods, at most the command timeout; the timeout while no period is known (None)."""
    if period_s is None:
        return float(timeout_s)
    return min(float(hold_periods) * float(period_s), float(timeout_s))
