"""Whether it is time again: a steady period on a given clock, and throttled reporting.

:class:`PeriodGate` says which instants of a clock (robot time, a monotonic clock) start a new
period: the controller's decimation to ``~rate_hz``, its status, marker and console outputs.
:class:`ThrottledReporter` builds on it: one message per kind of problem per period, with a
count. A node that rejects a flood of bad messages should say so once in a while, per kind of
problem, not once per message (and not only once for ever). The reporter is thread-safe:
rospy calls each subscriber and service back from its own thread, and every rejection must be
counted.
"""
import threading

#: Tolerance (s) when comparing clock readings.
TIME_EPS_S = 1e-9


class PeriodGate:
    """True at the first instant of each period of ``period_s`` on the caller's clock.

    The periods keep a steady grid (``t0, t0 + T, t0 + 2T, ...``); after a gap longer than a
    period, or when the clock goes back before the last instant that was due (a new run), the
    grid starts again at the instant asked about.

    :param period_s: the period (s), >= 0.
    :param zero_period_due: what a period of 0 means: every instant is due (True, e.g. a
        controller that computes every cycle) or none is (False, e.g. an output that is off).
    """

    def __init__(self, period_s, zero_period_due=True):
        self.period_s = float(period_s)
        if not self.period_s >= 0.0:
            raise ValueError(f"period_s must be a finite number >= 0, got {period_s!r}")
        self.zero_period_due = bool(zero_period_due)
        self._next_s = None

    @classmethod
    def from_rate_hz(cls, rate_hz, zero_period_due=True):
        """A gate for ``rate_hz`` (0: see ``zero_period_due``)."""
        return cls(0.0 if rate_hz <= 0.0 else 1.0 / float(rate_hz), zero_period_due)

    def reset(self):
        """Forget the grid: the next instant asked about is due."""
        self._next_s = None

    def due(self, time_s):
        """True if ``time_s`` starts a new period."""
        if self.period_s == 0.0:
            return self.zero_period_due
        t = float(time_s)
        nxt = self._next_s
        if nxt is None or t < nxt - self.period_s - TIME_EPS_S:
            self._next_s = t + self.period_s
            return True
        if t < nxt - TIME_EPS_S:
            return False
        nxt += self.period_s
        if nxt <= t + TIME_EPS_S:  # more than a period behind: resync
            nxt = t + self.period_s
        self._next_s = nxt
        return True

    __call__ = due


class ThrottledReporter:
    """Decides when a problem of a given kind may be reported again.

    :param period_s: minimum time between two reports of the same kind.
    """

    def __init__(self, period_s=2.0):
        self.period_s = float(period_s)
        self._gates = {}
        self._suppressed = {}
        self.counts = {}
        self._lock = threading.Lock()

    def report(self, kind, now_s):
        """Count one occurrence; return None to stay quiet, or the number of occurrences
        suppressed since the last report (0 or more) when it is time to report."""
        with self._lock:
            return self._report(kind, now_s)

    def counts_snapshot(self):
        """A copy of ``counts`` (kind -> occurrences), safe to iterate while others report."""
        with self._lock:
            return dict(self.counts)

    def _report(self, kind, now_s):
        self.counts[kind] = self.counts.get(kind, 0) + 1
        gate = self._gates.get(kind)
        if gate is None:
            gate = self._gates[kind] = PeriodGate(self.period_s)
        if not gate.due(now_s):
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
            return None
        return self._suppressed.pop(kind, 0)
