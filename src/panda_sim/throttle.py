"""Throttled reporting per kind of problem: one message per kind per period, with a count.

A node that rejects a flood of bad messages should say so once in a while, per kind of
problem, not once per message (and not only once for ever).
"""


class ThrottledReporter:
    """Decides when a problem of a given kind may be reported again.

    :param period_s: minimum time between two reports of the same kind.
    """

    def __init__(self, period_s=2.0):
        self.period_s = float(period_s)
        self._last_s = {}
        self._suppressed = {}
        self.counts = {}

    def report(self, kind, now_s):
        """Count one occurrence; return None to stay quiet, or the number of occurrences
        suppressed since the last report (0 or more) when it is time to report."""
        self.counts[kind] = self.counts.get(kind, 0) + 1
        last = self._last_s.get(kind)
        if last is not None and now_s - last < self.period_s:
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
            return None
        self._last_s[kind] = now_s
        return self._suppressed.pop(kind, 0)
