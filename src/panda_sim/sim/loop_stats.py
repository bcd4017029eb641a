"""Windowed statistics of a control loop: rate, real-time factor, latency percentiles."""
import numpy as np


class LoopStats:
    """Accumulates one reporting window of a loop's figures; :meth:`take` returns and resets.

    :param late_threshold_s: a command whose state-to-command latency exceeds this is late
        (the real Panda allows no missed 1 ms cycle).
    """

    def __init__(self, late_threshold_s=1e-3):
        self.late_threshold_s = float(late_threshold_s)
        self._start_wall_s = None
        self._start_sim_s = None
        self._states = 0
        self._latencies = []
        self._late = 0

    def start(self, wall_s, sim_s):
        self._start_wall_s, self._start_sim_s = float(wall_s), float(sim_s)
        self._states = 0
        self._latencies = []
        self._late = 0

    def state_published(self):
        self._states += 1

    def command_latency(self, latency_s):
        self._latencies.append(latency_s)
        if latency_s > self.late_threshold_s:
            self._late += 1

    def take(self, wall_s, sim_s):
        """The window's figures as a dict, then a new window starts."""
        wall = max(wall_s - self._start_wall_s, 1e-9)
        out = {
            "window_s": wall,
            "real_time_factor": (sim_s - self._start_sim_s) / wall,
            "state_rate_hz": self._states / wall,
            "commands_timed": len(self._latencies),
            "late_commands": self._late,
        }
        if self._latencies:
            lat = np.asarray(self._latencies)
            out.update(latency_p50_ms=1e3 * float(np.percentile(lat, 50)),
                       latency_p99_ms=1e3 * float(np.percentile(lat, 99)),
                       latency_max_ms=1e3 * float(lat.max()))
        self.start(wall_s, sim_s)
        return out
