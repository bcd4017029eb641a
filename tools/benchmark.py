#!/usr/bin/env python3
"""Performance figures of the simulator on this machine (prints them; asserts nothing).

1. Real time with a 1 kHz torque client in the loop, for --seconds (default 60): achieved state
   rate, real-time factor, state-to-command latency p50/p99/max (from the simulator's
   /diagnostics), late commands, and CPU per process.
2. Lockstep with the same client: simulated seconds per wall second.

Run it with the workspace sourced (``make bench``, or ``source tools/env.sh``).
"""
import argparse
import json
import os
import platform
import signal
import subprocess
import sys
import time

import numpy as np
import rospy
from diagnostic_msgs.msg import DiagnosticArray

HERE = os.path.dirname(os.path.abspath(__file__))
CLK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    """utime + stime of a process and its children that have been waited for."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK


def node_pids():
    """pid of each running ROS node process, by its __name."""
    out = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        for a in argv:
            if a.startswith(b"__name:="):
                out[a[8:].decode()] = int(pid)
        if any(a.endswith(b"rosmaster") for a in argv[:2]):
            out["rosmaster"] = int(pid)
    return out


class Graph:
    """roslaunch of the simulator plus the benchmark client, on a private master port."""

    def __init__(self, port, lockstep):
        env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}")
        self.env = env
        self.launch = subprocess.Popen(
            ["roslaunch", "-p", str(port), "panda_sim", "sim.launch",
             f"lockstep:={'true' if lockstep else 'false'}"],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        time.sleep(6.0)
        self.client = subprocess.Popen([sys.executable, os.path.join(HERE, "bench_client.py"),
                                        "__name:=bench_client"],
                                       env=env, stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL)

    def stop(self):
        self.client.send_signal(signal.SIGINT)
        os.killpg(self.launch.pid, signal.SIGINT)
        for p in (self.client, self.launch):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def collect_diagnostics(seconds):
    windows = []

    def on_diag(msg):
        for st in msg.status:
            if st.name == "panda_sim: simulator":
                windows.append({kv.key: kv.value for kv in st.values})
    sub = rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag)
    time.sleep(seconds)
    sub.unregister()
    return windows


def realtime_run(seconds, port):
    os.environ["ROS_MASTER_URI"] = f"http://localhost:{port}"
    g = Graph(port, lockstep=False)
    try:
        rospy.init_node("benchmark", anonymous=True, disable_signals=True)
        time.sleep(3.0)  # let the client connect
        pids = node_pids()
        cpu0 = {n: cpu_seconds(p) for n, p in pids.items()}
        t0 = time.monotonic()
        windows = collect_diagnostics(seconds)
        wall = time.monotonic() - t0
        cpu = {n: (cpu_seconds(p) - cpu0[n]) / wall for n, p in pids.items() if n in cpu0}
    finally:
        g.stop()
    return windows, cpu


def lockstep_run(seconds, port):
    """Simulated seconds per wall second in lockstep, read from /diagnostics."""
    os.environ["ROS_MASTER_URI"] = f"http://localhost:{port}"
    g = Graph(port, lockstep=True)
    try:
        rospy.init_node("benchmark", anonymous=True, disable_signals=True)
        time.sleep(3.0)
        windows = collect_diagnostics(seconds)
    finally:
        g.stop()
    return windows


def summarise(windows, key):
    vals = np.array([float(w[key]) for w in windows if key in w])
    return vals


def run_phase(name, seconds, port):
    """Each phase in its own process: rospy can join only one master per process."""
    out = subprocess.run([sys.executable, os.path.abspath(__file__), "--phase", name,
                          "--seconds", str(seconds), "--port", str(port)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="real-time run length")
    parser.add_argument("--lockstep-seconds", type=float, default=20.0)
    parser.add_argument("--phase", choices=("realtime", "lockstep"), help=argparse.SUPPRESS)
    parser.add_argument("--port", type=int, default=11411, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.phase == "realtime":
        windows, cpu = realtime_run(args.seconds, args.port)
        print(json.dumps({"windows": windows, "cpu": cpu}))
        return
    if args.phase == "lockstep":
        print(json.dumps({"windows": lockstep_run(args.seconds, args.port)}))
        return

    print(f"panda_sim benchmark, {time.strftime('%Y-%m-%d %H:%M')}, {platform.node()}, "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}")
    res = run_phase("realtime", args.seconds, 11411)
    windows, cpu = res["windows"][1:], res["cpu"]  # the first window includes start-up
    rate = summarise(windows, "state_rate_hz")
    rtf = summarise(windows, "real_time_factor")
    p50, p99, pmax = (summarise(windows, k) for k in ("latency_p50_ms", "latency_p99_ms", "latency_max_ms"))
    late = summarise(windows, "late_commands").sum()
    timed = summarise(windows, "commands_timed").sum()
    dropped = summarise(windows, "dropped_steps_total")
    print(f"real time, 1 kHz torque client in the loop, {len(windows)} windows of 1 s:")
    print(f"  state rate       mean {rate.mean():7.1f} Hz   min {rate.min():7.1f} Hz")
    print(f"  real-time factor mean {rtf.mean():7.4f}      min {rtf.min():7.4f}")
    print(f"  steps dropped beyond the catch-up bound: {int(dropped.max()) if dropped.size else 0}")
    print(f"  state-to-command latency: p50 {np.median(p50):.3f} ms, p99 {np.median(p99):.3f} ms "
          f"(median of windows; worst window {p99.max():.3f} ms), max {pmax.max():.3f} ms")
    print(f"  late commands (> 1 ms): {int(late)} of {int(timed)} ({100 * late / max(timed, 1):.2f} %)")
    print("  CPU per process (share of one core):")
    for name, share in sorted(cpu.items(), key=lambda kv: -kv[1]):
        print(f"    {name:28s} {100 * share:6.1f} %")
    lw = run_phase("lockstep", args.lockstep_seconds, 11412)["windows"][1:]
    lrtf = summarise(lw, "real_time_factor")
    print(f"lockstep with the same client: {lrtf.mean():.3f} simulated s per wall s "
          f"(min {lrtf.min():.3f}, max {lrtf.max():.3f})")


if __name__ == "__main__":
    main()
