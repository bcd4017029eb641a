"""The probes beside a benchmark window (tools/benchmark.py): the stall probe, a process that
sleeps 1 ms in a loop and records each overshoot, and the pose and latency probe on the
simulator's topics. Loaded by path like :mod:`panda_sim.ros.benchmark_graph`.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

from panda_sim.model.interface_names import RobotNames
from panda_sim.ros.benchmark_graph import BENCH, CLK
from panda_sim.ros.processes import signal_group

#: the simulator's topics, of its one robot
ROBOT = RobotNames()
STALL_THRESHOLD_S = 1e-3


def steal_seconds():
    """The hypervisor's steal time of all CPUs so far (/proc/stat), in CPU seconds."""
    with open("/proc/stat") as f:
        fields = f.readline().split()
    return int(fields[8]) / CLK if len(fields) > 8 else 0.0


def stall_probe_main(out_path):
    """Sleep 1 ms in a loop until SIGTERM; write the overshoots beyond 1 ms as JSON."""
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    stalls, n = [], 0
    t_start, steal0 = time.monotonic(), steal_seconds()
    while not stop.is_set():
        t = time.monotonic()
        time.sleep(0.001)
        over = time.monotonic() - t - 0.001
        n += 1
        if over > STALL_THRESHOLD_S:
            stalls.append(over)
    out = {"window_s": time.monotonic() - t_start, "iterations": n,
           "max_ms": 1e3 * max(stalls, default=0.0), "total_ms": 1e3 * sum(stalls),
           "stalls": len(stalls), "over_10ms": sum(1 for s in stalls if s > 0.01),
           "steal_ms": 1e3 * (steal_seconds() - steal0)}
    with open(out_path, "w") as f:
        json.dump(out, f)


class StallProbe:
    """The probe process for the window between start and stop (SCHED_FIFO if allowed)."""

    def __init__(self):
        fd, self.path = tempfile.mkstemp(prefix="panda_sim_stall_", suffix=".json")
        os.close(fd)
        argv = [sys.executable, BENCH, "--stall-probe", self.path]
        self.fifo = os.geteuid() == 0 and shutil.which("chrt") is not None
        if self.fifo:
            argv = ["chrt", "-f", "20"] + argv
        self.proc = subprocess.Popen(argv, start_new_session=True)

    def stop(self):
        signal_group(self.proc, signal.SIGTERM)
        self.proc.wait(timeout=30)
        try:
            with open(self.path) as f:
                out = json.load(f)
        except (OSError, ValueError):
            out = None
        os.unlink(self.path)
        if out is not None:
            out["fifo"] = self.fifo
        return out


class PoseLatencyProbe:
    """For a while: EE position (tip_state) and the wall-clock state-to-command latency seen
    here (command receipt minus state receipt, matched by the echoed stamp)."""

    def __init__(self):
        import rospy
        from sensor_msgs.msg import JointState
        from panda_sim.msg import EndPointState, JointCommand
        self.states, self.latencies, self.poses, self.joints = {}, [], [], []
        self.lock = threading.Lock()
        self.subs = [rospy.Subscriber(ROBOT.tip_state, EndPointState, self._on_tip,
                                      queue_size=100, tcp_nodelay=True),
                     rospy.Subscriber(ROBOT.joint_commands, JointCommand, self._on_cmd, queue_size=100,
                                      tcp_nodelay=True),
                     rospy.Subscriber(ROBOT.state_joint_states, JointState,
                                      lambda m: self.joints.append(np.asarray(m.position[:7])),
                                      queue_size=10)]

    def _on_tip(self, msg):
        now = time.monotonic()
        with self.lock:
            self.states[msg.header.stamp.to_nsec()] = now
            self.poses.append(np.asarray(msg.O_T_EE, float).reshape(4, 4, order="F"))
            if len(self.states) > 10000:
                self.states.clear()

    def _on_cmd(self, msg):
        now = time.monotonic()
        with self.lock:
            t = self.states.pop(msg.header.stamp.to_nsec(), None)
            if t is not None:
                self.latencies.append(now - t)

    def close(self):
        for s in self.subs:
            s.unregister()
        lat = 1e3 * np.asarray(self.latencies)
        last = self.poses[-1] if self.poses else None
        return {"position_m": last[:3, 3].tolist() if last is not None else None,
                "rotation": last[:3, :3].tolist() if last is not None else None,
                "joints_rad": self.joints[-1].tolist() if self.joints else None,
                "latency_p50_ms": float(np.percentile(lat, 50)) if lat.size else None,
                "latency_p99_ms": float(np.percentile(lat, 99)) if lat.size else None,
                "latency_max_ms": float(lat.max()) if lat.size else None,
                "latency_samples": int(lat.size)}
