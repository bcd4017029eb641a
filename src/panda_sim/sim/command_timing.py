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

* the period is the median, over the last :data:`PERIOD_WINDOW` commands, of the mean
  interval across each :data:`SPAN_INTERVALS` consecutive intervals. The mean over a span is
  blind to bunching: a 100 Hz client whose commands reach a busy simulator in pairs (1 ms,
  then 19 ms) still has 10 ms in every 6-interval span, where the median of single intervals
  would say 1 ms and hold its torque for 3 ms of every 20. The median over the spans outvotes
  one long gap (a stall of the machine), which touches at most :data:`SPAN_INTERVALS` of them;
* while fewer intervals are known (early in a stream), the period is the mean of those known,
  and an interval is clipped to :data:`INTERVAL_GROWTH_MAX` times the current estimate before
  it is recorded, so that a gap there cannot make the next window huge either. A client that
  slows down is followed once most of the window has its new period; one that speeds up, as
  soon as that is the median;
* commands received in the same physics step (``min_period_s``) are one answer, as far as the
  arm can tell: the interval between them is not recorded, and the period is never taken below
  one step. (A simulator busy with a batch of steps takes the commands that arrived meanwhile
  together; recorded, those near-zero intervals would pull the client's period down.)
* a stream ends when its command times out or is dropped (reflex, reset, user stop, error
  recovery): :meth:`~CommandPeriodEstimator.new_stream` forgets the intervals (the gap between
  two streams is not a period) but keeps the estimate as the new stream's first guess until the
  new stream's first interval, so the first command after a gap is not applied for the whole
  timeout. Only before the first interval ever (a fresh simulator) is no period known: then a
  command is applied until the timeout, as panda_simulator does.

A client whose commands arrive late (a loaded machine: its own timer fires late, the
simulator's subscriber keeps only the newest message, the receiving thread waits for the
interpreter) keeps its period but has late intervals, which three periods do not cover. An
interval longer than :data:`LATE_PERIODS` periods, and not longer than :data:`STALL_PERIODS`
(beyond that it is a stall of the client or of the machine, and the torque, computed for a
much shorter wait, is not replayed through it), is late; the estimator remembers those of the
last :data:`LATE_HORIZON_S` of simulated time, and :attr:`CommandPeriodEstimator.late_interval_s`
is the second-longest of them (None while there are fewer than two): a client that is late
again and again shows it there, one long gap (a stall of the machine) does not. The window
(:func:`torque_hold_s`) is then :data:`LATE_MARGIN` times that interval where that is longer
than ``hold_periods`` periods, never longer than the timeout. A client that stops is held once
the window has passed after its last command: ``hold_periods`` periods on a machine that
delivers on time, at most 1.5 x :data:`STALL_PERIODS` periods and the timeout on any.
"""
import statistics
from collections import deque

import numpy as np

#: Spans the period is the median of (one per command, once the window is full).
PERIOD_WINDOW = 15
#: Intervals each span averages: pairs and triples of bunched commands average out exactly.
SPAN_INTERVALS = 6
#: Until the window is full, an interval is recorded as at most this many times the current
#: period estimate.
INTERVAL_GROWTH_MAX = 2.0
#: An interval longer than this many periods is late.
LATE_PERIODS = 2.0
#: ... and one longer than this many is a stall, not a late command: a torque computed for a
#: 1 ms update and replayed for tens of ms is what trips a light joint's velocity reflex.
STALL_PERIODS = 10.0
#: Late intervals are remembered for this long (s, simulated time).
LATE_HORIZON_S = 1.0
#: The window covers this many of the second-longest late interval.
LATE_MARGIN = 1.5


class CommandPeriodEstimator:
    """The command period of one robot's command stream, in simulated time; see the module.

    :param min_period_s: the estimate's floor (s, >= 0), the physics step.
    :param window: spans the median is taken of (>= 1).
    :param span: intervals each span averages (>= 1; 1 is the median of single intervals).
    :param growth_max: the early clip of an interval, in current estimates (>= 1).
    """

    def __init__(self, min_period_s=0.0, window=PERIOD_WINDOW, growth_max=INTERVAL_GROWTH_MAX,
                 span=SPAN_INTERVALS):
        if not (np.isfinite(min_period_s) and min_period_s >= 0.0):
            raise ValueError(f"min_period_s must be finite and >= 0, got {min_period_s!r}")
        if int(window) < 1 or int(span) < 1 or not growth_max >= 1.0:
            raise ValueError(f"window and span must be >= 1 and growth_max >= 1, got "
                             f"{window!r}, {span!r}, {growth_max!r}")
        self.min_period_s = float(min_period_s)
        self.growth_max = float(growth_max)
        self.span = int(span)
        # the stream's reception times from its first command (s), as recorded: the real
        # intervals, but for the early clip
        self._times = deque(maxlen=int(window) + self.span)
        self._last_s = None
        #: the estimate (s); None while no period is known
        self.period_s = None
        self._late = deque()            # (reception time (s), interval (s)) of late intervals
        #: the second-longest late interval of the last :data:`LATE_HORIZON_S` (s); None while
        #: there are fewer than two
        self.late_interval_s = None

    def command_received(self, t_s):
        """A command of the running stream arrived at simulated time ``t_s``."""
        t = float(t_s)
        times = self._times
        if self._last_s is None:                      # a stream's first command
            times.clear()
            times.append(0.0)
            self._last_s = t
            return
        interval = max(t - self._last_s, 0.0)
        self._last_s = t
        if interval < 0.5 * self.min_period_s:        # the same step: one answer
            return
        if self.period_s is not None and \
                LATE_PERIODS * self.period_s < interval <= STALL_PERIODS * self.period_s:
            self._late.append((t, interval))
        if self.period_s is not None and len(times) < times.maxlen:
            interval = min(interval, self.growth_max * self.period_s)
        times.append(times[-1] + interval)
        k = self.span
        if len(times) <= k:
            period = (times[-1] - times[0]) / (len(times) - 1)
        else:
            # statistics.median of a few floats: ~2 us, numpy's ~15 us (once per command)
            period = statistics.median([(times[i] - times[i - k]) / k
                                        for i in range(k, len(times))])
        self.period_s = max(period, self.min_period_s)
        late = self._late
        while late and late[0][0] < t - LATE_HORIZON_S:
            late.popleft()
        self.late_interval_s = sorted(i for _, i in late)[-2] if len(late) >= 2 else None

    def new_stream(self):
        """The stream ended (timeout, reflex, reset, user stop, recovery); the next command
        starts a new one, with the last estimate as its first guess."""
        self._times.clear()
        self._last_s = None


def torque_hold_s(period_s, hold_periods, timeout_s, late_interval_s=None):
    """How long a TORQUE command is applied after its reception (s): ``hold_periods`` command
    periods, or :data:`LATE_MARGIN` late intervals (``late_interval_s``, None: none known) if
    longer, at most the command timeout; the timeout while no period is known (None)."""
    if period_s is None:
        return float(timeout_s)
    hold = float(hold_periods) * float(period_s)
    if late_interval_s is not None:
        hold = max(hold, LATE_MARGIN * float(late_interval_s))
    return min(hold, float(timeout_s))
