"""Windowed statistics of a control loop: rate, real-time factor, latency percentiles, and
where its CPU time goes."""
import numpy as np

#: the loop's CPU split is sampled on one state in this many (the clock costs a syscall)
CPU_SAMPLE_EVERY = 10


class LoopStats:
    """Accumulates one reporting window of a loop's figures; :meth:`take` returns and resets.

    :param late_threshold_s: a command whose state-to-command latency exceeds this is late
        (the real Panda allows no missed 1 ms cycle).
    """

    def __init__(self, late_threshold_s=1e-3):
        self.late_threshold_s = float(late_threshold_s)
        self._start_wall_s = None
        self._start_sim_s = None
        self._start_cpu_s = None
        self.start(0.0, 0.0)

    def start(self, wall_s, sim_s, process_cpu_s=None):
        self._start_wall_s, self._start_sim_s = float(wall_s), float(sim_s)
        self._start_cpu_s = process_cpu_s
        self._states = 0
        self._steps = 0
        self._latencies = []
        self._late = 0
        self._cpu = np.zeros(3)   # sampled step, build, publish CPU (s)
        self._cpu_samples = 0

    def state_published(self):
        self._states += 1

    def stepped(self):
        self._steps += 1

    def cpu_sample_due(self):
        """Is the coming state one whose CPU split is to be sampled?"""
        return self._states % CPU_SAMPLE_EVERY == 0

    def cpu_split(self, step_s, build_s, publish_s):
        """The loop thread's CPU time of one sampled state: its physics step, building its
        messages (and the state's bookkeeping), publishing them (serialising and writing to
        every subscriber)."""
        self._cpu += (step_s, build_s, publish_s)
        self._cpu_samples += 1

    def command_latency(self, latency_s):
        self._latencies.append(latency_s)
        if latency_s > self.late_threshold_s:
            self._late += 1

    def take(self, wall_s, sim_s, process_cpu_s=None):
        """The window's figures as a dict, then a new window starts.

        With the process's CPU time (s) at the window's start and end: ``cpu_percent``, the
        process's CPU share of one core (all its threads). With sampled CPU splits: the loop's
        mean CPU per physics step (``cpu_step_us``) and per state (``cpu_build_us``,
        ``cpu_publish_us``), and their shares of one core at the window's rates
        (``cpu_*_percent``)."""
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
        if process_cpu_s is not None and self._start_cpu_s is not None:
            out["cpu_percent"] = 100.0 * (process_cpu_s - self._start_cpu_s) / wall
        if self._cpu_samples:
            step_us, build_us, publish_us = 1e6 * self._cpu / self._cpu_samples
            out.update(cpu_step_us=step_us, cpu_build_us=build_us, cpu_publish_us=publish_us,
                       cpu_step_percent=1e-4 * step_us * self._steps / wall,
                       cpu_build_percent=1e-4 * build_us * self._states / wall,
                       cpu_publish_percent=1e-4 * publish_us * self._states / wall)
        self.start(wall_s, sim_s, process_cpu_s)
        return out
