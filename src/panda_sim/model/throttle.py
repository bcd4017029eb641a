"""Throttled reporting per kind of problem: one message per kind per period, with a count.

A node that rejects a flood of bad messages should say so once in a while, per kind of
problem, not once per message (and not only once for ever). Thread-safe: rospy calls each
subscriber and service back from its own thread, and every rejection must be counted.
"""
import threading


class ThrottledReporter:
    """Decides when a problem of a given kind may be reported again.

    :param period_s: minimum time between two reports of the same kind.
    """

    def __init__(self, period_s=2.0):
        self.period_s = float(period_s)
        self._last_s = {}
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
        last = self._last_s.get(kind)
        if last is not None and now_s - last < self.period_s:
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
            return None
        self._last_s[kind] = now_s
        return self._suppressed.pop(kind, 0)
