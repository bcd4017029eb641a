#!/usr/bin/env python3
"""Performance figures of the simulator, this tree beside a baseline tree, in one run (prints
them and writes them to --out/RESULT.md; asserts nothing).

Every figure is taken through interfaces both trees share: the ROS topics, the simulator node's
services (~pause, ~step with a step count), /diagnostics (sim_time_s, robot_mode) and the
simulator process's CPU time (the kernel's per-process CPU clock, clock_getcpuclockid: the
counter /proc/PID/stat's utime + stime show in 10 ms ticks, read to the nanosecond). Each phase
runs in its own process, in the tree's own environment (its tools/env.sh), with its own ROS
master on a free port, and ends only the processes it started (by process group).

Phases (--only a,b,...; default: step,realtime,rviz,realistic,robots,circle,inprocess), each
for this tree and then for the baseline (realistic: this tree only):

step       the simulator paused (sim.launch start_paused:=true, no client), a subscriber on each
           of the four state topics; ~step(N) called over a persistent service connection, the
           simulator's CPU time read before each call and 3 ms after it (so its publisher
           threads have finished), less its idle CPU rate. physics step = (CPU of ~step(10) -
           median CPU of ~step(1)) / 9: service overhead and the one published state cancel;
           p50/p99 over 500 calls (each a mean of 9 steps). one state (RobotState +
           EndPointState + two JointStates, as the tree publishes them) = CPU of ~step(1) -
           median physics step - median CPU of a no-op service call (~pause while paused).
realtime   sim.launch in real time, a plain 1 kHz client (tools/bench_zero_client.py: queue_size
           1, answers every robot_state with a zero-effort TORQUE_MODE command echoing its
           stamp) for --seconds (60): states/s the client received; real-time factor over the
           window = simulated time advanced / wall time (sim_time_s of the first and last
           /diagnostics of the window against their header stamps, which are wall-clock time);
           p99 lag = the client's wall-clock time on reception - the state's stamp.
rviz       the same with RViz (sim.launch rviz:=true) under Xvfb, software GL (llvmpipe).
realistic  the realtime window on this tree's default realistic plant (seed 0; the baseline
           has no such plant).
robots     1, 2 and 4 robots in one world (the ~robots parameter, as two_robots.launch), real
           time at 1 kHz, a plain client per robot, --robot-seconds (15) each: states/s each
           client received (the lowest), real-time factor, p99 lag (the worst robot).
circle     the thesis's 10 s circle (launch/path.launch, the controller node at 1 kHz, state at
           1 kHz, lockstep, headless) for --circle-seconds (20): simulated s per wall s.
inprocess  the circle without ROS, if the tree offers tools/bench_inprocess.py (run as
           `bench_inprocess.py --seconds S`, last stdout line JSON with sim_s_per_wall_s);
           otherwise n/a.

Every window records the robot modes the simulator reported; a window that saw a mode other
than MOVE (IDLE: commands not taken; REFLEX: the arm braked) timed a stopped arm, and its
figures are marked so and compared with nothing.

Beside every window: the stall probe, a separate process (SCHED_FIFO when run as root, so it
waits for no other process) that sleeps 1 ms in a loop and records each overshoot beyond 1 ms
(max, total stalled time), plus the hypervisor's steal time (/proc/stat) in the window.

Other phases, this tree only, never by default: --only bag (RViz + rosbag record -a sweep
over ~publish_rate_hz, lost messages), --only soak (30 simulated minutes in lockstep: memory,
drift, latency at the start and the end).

The baseline (default: commit 5d682ee) is a `git worktree add --detach` into
~/.cache/panda_sim/bench-base-<commit> ($XDG_CACHE_HOME if set), set up with its own
tools/setup.sh, unless --baseline DIR names a tree already set up. Never inside this tree: the
workspace links the package to this folder, so rosrun would find two copies of every script.
Run it as ``make bench`` (``make bench BENCH_ARGS="--only step --seconds 10"``) or, with the
workspace sourced, ``python3 tools/benchmark.py``.
"""
import argparse
import contextlib
import ctypes
import importlib.util
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BENCH = os.path.abspath(__file__)
CLK = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")
BASELINE_COMMIT = "5d682ee"
#: as the rostests: on a loaded machine a client can take longer than the default 50 ms to
#: answer, and the simulator would step on without it; 0.5 s keeps the loop a true lockstep
LOCKSTEP_TIMEOUT = "lockstep_timeout_s:=0.5"
#: The arm both trees simulate: the identified Panda, the baseline's only arm.
PLANT = "identified"
#: This tree's default plant, benchmarked in its own rows (the realistic phase).
DEFAULT_PLANT = "realistic"
SIM_NODE = "/panda_simulator"
STATE_NS = "/panda_simulator/custom_franka_state_controller/"
CMD_TOPIC = "/panda_simulator/motion_controller/arm/joint_commands"
STATE_TOPICS = ("/panda_simulator/custom_franka_state_controller/robot_state",
                "/panda_simulator/custom_franka_state_controller/tip_state",
                "/panda_simulator/custom_franka_state_controller/joint_states",
                "/joint_states")
DEFAULT_PHASES = ("step", "realtime", "rviz", "realistic", "robots", "circle", "inprocess")
#: Phases of this tree only (the baseline has nothing to compare).
THIS_TREE_ONLY = ("realistic", "bag", "soak")
ALL_PHASES = DEFAULT_PHASES + ("bag", "soak")


def _load_tree_module(room, name):
    """panda_sim.ROOM.NAME of this tree, by path: a phase runs with the baseline tree's
    panda_sim on sys.path, which need not have it (the module imports no other of the package)."""
    path = os.path.join(ROOT, "src", "panda_sim", room, name + ".py")
    spec = importlib.util.spec_from_file_location(f"panda_sim_bench_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


processes = _load_tree_module("ros", "processes")
table = _load_tree_module("experiments", "benchmark_table")
source_digest = _load_tree_module("experiments", "source_digest")
#: What the run calls beyond the package (its stamp hashes them too): this script, its
#: clients, and RViz's configuration (the rviz window).
BENCHMARK_TOOLS = ("tools/benchmark.py", "tools/bench_client.py", "tools/bench_zero_client.py",
                   "tools/bench_inprocess.py", "rviz")
free_port = processes.free_port
#: a graph's children: SIGINT, 30 s for all, then SIGKILL
GRAPH_STOP = ((signal.SIGINT, 30.0), (signal.SIGKILL, 30.0))


# -- process CPU time to the nanosecond ------------------------------------------------------
_LIBC = ctypes.CDLL(None, use_errno=True)


class ProcessClock:
    """CPU time (s) of another process, all its threads: the kernel's process CPU clock."""

    def __init__(self, pid):
        cid = ctypes.c_int()
        if _LIBC.clock_getcpuclockid(int(pid), ctypes.byref(cid)) != 0:
            raise OSError(ctypes.get_errno(), f"no CPU clock for pid {pid}")
        self.clock_id = cid.value

    def __call__(self):
        return time.clock_gettime(self.clock_id)




# -- processes ------------------------------------------------------------------------------
def cpu_seconds(pid):
    """utime + stime of one process (all its threads; not its children)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK


def rss_bytes(pid):
    with open(f"/proc/{pid}/statm") as f:
        return int(f.read().split()[1]) * PAGE


def _parent(pid):
    with open(f"/proc/{pid}/stat") as f:
        return int(f.read().rsplit(")", 1)[1].split()[1])


def node_pids(roots):
    """{name: pid} of the ROS nodes (by ``__name:=``), masters, recorders and X servers that
    descend from the ``roots`` pids (so a concurrent benchmark's processes are not counted)."""
    out = {}
    roots = set(roots)
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        pid = int(pid)
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
            p = pid
            while p > 1 and p not in roots:
                p = _parent(p)
            if p not in roots:
                continue
        except (OSError, ValueError, IndexError):
            continue
        name = next((a[8:].decode() for a in argv if a.startswith(b"__name:=")), None)
        head = [os.path.basename(a.decode(errors="replace")) for a in argv[:2]]
        ns = next((a[6:].decode().strip("/") for a in argv if a.startswith(b"__ns:=")), "")
        if not ns:   # roslaunch gives a node in a <group ns> its namespace in the environment
            with contextlib.suppress(OSError):
                with open(f"/proc/{pid}/environ", "rb") as f:
                    env = f.read().split(b"\0")
                ns = next((e[15:].decode().strip("/") for e in env
                           if e.startswith(b"ROS_NAMESPACE=")), "")
        if name is None:
            if "rosmaster" in head:
                name = "rosmaster"
            elif head[0] == "record":
                name = "rosbag record"
            elif head[0] == "Xvfb":
                name = "Xvfb"
            elif head[0] == "rviz":
                name = "rviz"
        if name is not None:
            out[f"{ns}/{name}" if ns else name] = pid
    return out


class CpuWindow:
    """CPU share (of one core) of each process between start() and stop()."""

    def __init__(self, pids):
        self.pids = dict(pids)
        self.t0 = time.monotonic()
        self.c0 = {}
        for n, p in self.pids.items():
            with contextlib.suppress(OSError):
                self.c0[n] = cpu_seconds(p)

    def stop(self):
        wall = time.monotonic() - self.t0
        out = {}
        for n, p in self.pids.items():
            with contextlib.suppress(OSError):
                if n in self.c0:
                    out[n] = (cpu_seconds(p) - self.c0[n]) / wall
        return out


# -- a graph on a private master ------------------------------------------------------------
class Graph:
    """roslaunch of LAUNCH ARGS... on a private master, plus extra processes; rospy joins it."""

    def __init__(self, port, launch_args, env_extra=None):
        self.port = port
        self.env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", **(env_extra or {}))
        os.environ["ROS_MASTER_URI"] = self.env["ROS_MASTER_URI"]
        self.procs = []
        self.log = tempfile.NamedTemporaryFile("w", prefix="panda_sim_bench_", suffix=".log",
                                               delete=False)
        self.launch = self.spawn(["roslaunch", "-p", str(port)] + list(launch_args))
        self._wait_master()

    def spawn(self, argv, **kw):
        p = subprocess.Popen(argv, env=self.env, stdout=self.log, stderr=subprocess.STDOUT,
                             start_new_session=True, **kw)
        self.procs.append(p)
        return p

    def _wait_master(self, timeout_s=60.0):
        try:
            processes.wait_master(self.env["ROS_MASTER_URI"], "/benchmark", timeout_s, self.launch)
        except RuntimeError as e:
            raise RuntimeError(f"{e} (log: {self.log.name})") from None
        import rospy
        rospy.init_node("benchmark", anonymous=True, disable_signals=True)

    def pids(self):
        return node_pids([p.pid for p in self.procs] + [os.getpid()])

    def stop(self):
        processes.stop_all(list(reversed(self.procs)), GRAPH_STOP)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc):
        self.stop()
        self.log.close()
        if exc_type is None:   # kept (its name is in the error) when the phase failed
            os.unlink(self.log.name)


class Diagnostics:
    """The simulator's /diagnostics windows: {status name: [(wall_s, {key: value})]}."""

    def __init__(self):
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray
        self.windows = {}
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber("/diagnostics", DiagnosticArray, self._on)

    def _on(self, msg):
        now = time.monotonic()
        with self.lock:
            for st in msg.status:
                if st.name.startswith("panda_sim: simulator"):
                    values = {kv.key: _number(kv.value) for kv in st.values}
                    values["_stamp_s"] = msg.header.stamp.to_sec()
                    self.windows.setdefault(st.name, []).append((now, values))

    def wait_first(self, timeout_s=90.0):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not self.windows:
            time.sleep(0.1)
        if not self.windows:
            raise RuntimeError("the simulator published no /diagnostics")

    def between(self, t0, t1, name="panda_sim: simulator"):
        with self.lock:
            rows = self.windows.get(name) or next(iter(self.windows.values()), [])
            return [w for t, w in rows if t0 < t <= t1]

    def modes_between(self, t0, t1):
        """robot_mode values any robot reported in (t0, t1]."""
        with self.lock:
            return sorted({int(w["robot_mode"]) for rows in self.windows.values()
                           for t, w in rows if t0 < t <= t1 and isinstance(w.get("robot_mode"), float)})

    def latest(self, name="panda_sim: simulator"):
        with self.lock:
            rows = self.windows.get(name) or next(iter(self.windows.values()), [])
            return rows[-1][1] if rows else {}


def _number(text):
    try:
        return float(text)
    except ValueError:
        return text


def client_argv(ns="", stats_path=""):
    argv = [sys.executable, os.path.join(HERE, "bench_client.py"), "__name:=bench_client"]
    if ns:
        argv.append(f"__ns:=/{ns}")
    if stats_path:
        argv.append(f"_stats_path:={stats_path}")
    return argv


def window_figures(windows):
    """Summary of the simulator's 1 s windows."""
    def col(key):
        return np.array([w[key] for w in windows if isinstance(w.get(key), float)])
    rate, rtf = col("state_rate_hz"), col("real_time_factor")
    p50, p99, pmax = col("latency_p50_ms"), col("latency_p99_ms"), col("latency_max_ms")
    late, timed = col("late_commands").sum(), col("commands_timed").sum()
    sim = col("sim_time_s")
    wall = col("window_s").sum()
    modes = sorted({int(w["robot_mode"]) for w in windows if isinstance(w.get("robot_mode"), float)}
                   | set(windows[-1].get("all_modes", []) if windows else []))
    dropped = col("dropped_steps_total")
    return {
        "windows": len(windows),
        "state_rate_hz_mean": float(rate.mean()) if rate.size else 0.0,
        "state_rate_hz_min": float(rate.min()) if rate.size else 0.0,
        "rtf_mean": float(rtf.mean()) if rtf.size else 0.0,
        "rtf_min": float(rtf.min()) if rtf.size else 0.0,
        "rtf_max": float(rtf.max()) if rtf.size else 0.0,
        "sim_s_per_wall_s": float((sim[-1] - sim[0]) / col("window_s")[1:].sum())
        if sim.size > 1 else 0.0,
        "wall_s": float(wall),
        "latency_p50_ms": float(np.median(p50)) if p50.size else None,
        "latency_p99_ms": float(np.median(p99)) if p99.size else None,
        "latency_p99_worst_ms": float(p99.max()) if p99.size else None,
        "latency_max_ms": float(pmax.max()) if pmax.size else None,
        "late_commands": int(late), "commands_timed": int(timed),
        "states": int(round(float((rate * col("window_s")).sum()))) if rate.size == col("window_s").size else None,
        "dropped_steps": int(dropped.max() - dropped.min()) if dropped.size else 0,
        "robot_modes": modes,
    }


def measure(graph, diag, seconds, settle_s):
    """Wait settle_s, then CPU per node and the diagnostics windows over `seconds`."""
    time.sleep(settle_s)
    cpu = CpuWindow(graph.pids())
    t0 = time.monotonic()
    time.sleep(seconds)
    t1 = time.monotonic()
    time.sleep(0.05)
    windows = diag.between(t0 + 0.5, t1 + 0.05)
    if windows:
        windows[-1] = dict(windows[-1], all_modes=diag.modes_between(t0 + 0.5, t1 + 0.05))
    return t0, t1, cpu.stop(), windows


# -- phases (each runs in its own process) --------------------------------------------------
def with_plant(a, launch_args, plant=PLANT):
    """``launch_args`` (``panda_sim FILE.launch ...``) with ``plant:=PLANT`` when the tree's
    launch file takes a ``plant`` arg, declared or passed on to sim.launch with pass_all_args
    (a tree without one has only that arm)."""
    with open(os.path.join(a.tree, "launch", launch_args[1])) as f:
        text = f.read()
    with open(os.path.join(a.tree, "launch", "sim.launch")) as f:
        sim_declares = 'arg name="plant"' in f.read()
    declared = 'arg name="plant"' in text or (
        sim_declares and 'sim.launch" pass_all_args="true"' in text)
    return list(launch_args) + ([f"plant:={plant}"] if declared else [])


def plant_param(a):
    """The ``<param>`` line of :data:`PLANT` for a generated launch file, if the tree has it."""
    with open(os.path.join(a.tree, "config", "sim.yaml")) as f:
        declared = any(line.startswith("plant:") for line in f)
    return f'\n    <param name="plant" value="{PLANT}"/>' if declared else ""


def robots_launch(n, rate_hz, extra_params=""):
    """A launch file of n robots in one world (as launch/two_robots.launch), 1 m apart."""
    robots = ", ".join(f"{{name: robot{i + 1}, base_position: [{float(i % 2)}, {float(i // 2)}, 0.0]}}"
                       for i in range(n))
    groups = "".join(f"""
  <group ns="robot{i + 1}">
    <param name="robot_description" command="$(find panda_sim)/scripts/panda_urdf --prefix robot{i + 1}/"/>
    <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
      <param name="publish_frequency" value="100.0"/>
    </node>
  </group>""" for i in range(n))
    return f"""<?xml version="1.0"?>
<launch>
  <param name="/use_sim_time" value="false"/>
  <node name="panda_simulator" pkg="panda_sim" type="panda_simulator" required="true">
    <rosparam command="load" file="$(find panda_sim)/config/sim.yaml"/>
    <rosparam param="robots">[{robots}]</rosparam>
    <param name="publish_rate_hz" value="{rate_hz}"/>{extra_params}
  </node>{groups}
</launch>
"""


def start_xvfb():
    """An Xvfb on a free display (it picks the number: -displayfd)."""
    r, w = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x800x24",
                             "-nolisten", "tcp"], pass_fds=(w,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    os.close(w)
    with os.fdopen(r) as f:
        display = f.readline().strip()
    if not display:
        raise RuntimeError("Xvfb did not start")
    return xvfb, ":" + display


def phase_bag(a):
    from panda_sim.ros.bag_sequences import bag_sequences
    xvfb, display = start_xvfb()
    tmp = tempfile.mkdtemp(prefix="panda_sim_bag_", dir=a.bag_dir)
    bag = os.path.join(tmp, "all.bag")
    try:
        with Graph(a.port, with_plant(a, ["panda_sim", "task_space.launch", "rviz:=true",
                                          "lockstep:=false", f"rate:={a.rate}", "rate_hz:=1000",
                                          "console_period_s:=0"]),
                   env_extra={"DISPLAY": display}) as g:
            g.procs.append(xvfb)   # counted in CPU, stopped with the graph
            diag = Diagnostics()
            diag.wait_first()
            time.sleep(8.0)        # RViz and the controller up, every topic advertised
            rec = g.spawn(["rosbag", "record", "-a", "-O", bag])
            deadline = time.monotonic() + 30
            while not os.path.exists(bag + ".active") and time.monotonic() < deadline:
                time.sleep(0.1)
            t0, t1, cpu, windows = measure(g, diag, a.seconds, settle_s=2.0)
            processes.signal_group(rec, signal.SIGINT)
            rec.wait(timeout=60)
        size = os.path.getsize(bag)
        t_read = time.monotonic()
        topics = bag_sequences(bag)
        read_s = time.monotonic() - t_read
    finally:
        if xvfb.poll() is None:
            xvfb.terminate()
            xvfb.wait(timeout=30)
        if not a.keep_bags:
            shutil.rmtree(tmp, ignore_errors=True)
    rows = [{"topic": f.topic, "publisher": f.publisher, "type": f.datatype,
             "messages": f.messages, "rate_hz": f.rate_hz,
             "numbered": bool(f.loss is not None and f.loss.numbered),
             "lost": f.lost, "expected": f.loss.expected if f.loss is not None else None}
            for f in sorted(topics.values(), key=lambda f: (f.topic, f.publisher))]
    return {"figures": window_figures(windows), "cpu": cpu, "topics": rows,
            "bag_mb": size / 1e6, "read_s": read_s, "record_s": t1 - t0,
            "bag": bag if a.keep_bags else None}


class PoseLatencyProbe:
    """For a while: EE position (tip_state) and the wall-clock state-to-command latency seen
    here (command receipt minus state receipt, matched by the echoed stamp)."""

    def __init__(self):
        import rospy
        from sensor_msgs.msg import JointState
        from panda_sim.msg import EndPointState, JointCommand
        self.states, self.latencies, self.poses, self.joints = {}, [], [], []
        self.lock = threading.Lock()
        self.subs = [rospy.Subscriber(STATE_NS + "tip_state", EndPointState, self._on_tip,
                                      queue_size=100, tcp_nodelay=True),
                     rospy.Subscriber(CMD_TOPIC, JointCommand, self._on_cmd, queue_size=100,
                                      tcp_nodelay=True),
                     rospy.Subscriber(STATE_NS + "joint_states", JointState,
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


def phase_soak(a):
    target_s = 60.0 * a.soak_minutes
    samples = []
    with Graph(a.port, with_plant(a, ["panda_sim", "sim.launch", "lockstep:=true",
                                      LOCKSTEP_TIMEOUT, f"rate:={a.rate}"])) as g:
        diag = Diagnostics()
        diag.wait_first()
        g.spawn(client_argv())

        def sample():
            now = time.monotonic()
            row = {"wall_s": now, "sim_s": diag.latest().get("sim_time_s", 0.0), "rss_mb": {},
                   "modes": diag.modes_between(samples[-1]["wall_s"] if samples else 0.0, now)}
            for n, p in g.pids().items():
                with contextlib.suppress(OSError):
                    row["rss_mb"][n] = rss_bytes(p) / 1e6
            samples.append(row)
            return row

        def window():
            probe = PoseLatencyProbe()
            t0 = time.monotonic()
            time.sleep(a.seconds)
            out = window_figures(diag.between(t0 + 0.5, time.monotonic()))
            out.update(probe.close())   # lockstep: the simulator times nothing in sim time
            out["sim_s"] = diag.latest().get("sim_time_s", 0.0)
            return out

        while diag.latest().get("sim_time_s", 0.0) < 5.0:   # the hold settled
            time.sleep(0.5)
        start = window()
        sample()
        wall0 = time.monotonic()
        next_print = wall0
        stopped_early = False
        try:
            while diag.latest().get("sim_time_s", 0.0) < \
                    target_s - a.seconds * max(start["sim_s_per_wall_s"], 0.05):
                time.sleep(5.0)
                row = sample()
                if time.monotonic() >= next_print:
                    next_print += 60.0
                    print(f"soak: {row['sim_s']:7.1f} of {target_s:.0f} simulated s, "
                          f"{row['wall_s'] - wall0:6.0f} wall s", file=sys.stderr, flush=True)
        except KeyboardInterrupt:   # SIGINT/SIGTERM: end now, with the figures so far
            stopped_early = True
        end = window()
        sample()
    return {"start": start, "end": end, "samples": samples, "target_s": target_s,
            "stopped_early": stopped_early}


MODE_NAMES = table.MODE_NAMES


def mode_note(f):
    """'' when every robot stayed IDLE/MOVE, else which modes were seen (a reflex, say)."""
    odd = [m for m in f["robot_modes"] if m not in (1, 2)]
    if not odd:
        return ""
    return " [robot modes seen: " + ", ".join(MODE_NAMES.get(m, str(m)) for m in f["robot_modes"]) + "]"


def fmt_ms(v):
    return "-" if v is None else f"{v:.3f}"


def print_cpu(cpu, indent="    "):
    for name, share in sorted(cpu.items(), key=lambda kv: -kv[1]):
        if share >= 0.0005:
            print(f"{indent}{name:34s} {100 * share:6.1f} %")
    print(f"{indent}{'total':34s} {100 * sum(cpu.values()):6.1f} %")




def soak_lines(r):
    s, e = r["start"], r["end"]
    first, last = r["samples"][0], r["samples"][-1]
    wall = last["wall_s"] - first["wall_s"]
    early = " (stopped early by a signal)" if r.get("stopped_early") else ""
    say(f"  ran {e['sim_s'] - s['sim_s']:.0f} simulated s in {wall:.0f} wall s{early}")
    for label, w in (("start", s), ("end", e)):
        say(f"  {label:5s} (sim t {w['sim_s']:7.1f} s): {w['sim_s_per_wall_s']:.3f} simulated s per "
              f"wall s; state-to-command latency (wall clock, seen by a probe) p50 "
              f"{fmt_ms(w['latency_p50_ms'])} ms, p99 {fmt_ms(w['latency_p99_ms'])} ms, max "
              f"{fmt_ms(w['latency_max_ms'])} ms ({w['latency_samples']} samples){mode_note(w)}")
    modes = sorted(set().union(*(row.get("modes", []) for row in r["samples"])))
    say("  robot modes during the soak: " + ", ".join(MODE_NAMES.get(m, str(m)) for m in modes))
    if s["position_m"] and e["position_m"]:
        drift = np.linalg.norm(np.subtract(e["position_m"], s["position_m"]))
        rot = np.asarray(s["rotation"]).T @ np.asarray(e["rotation"])
        angle = np.arccos(np.clip((np.trace(rot) - 1.0) / 2.0, -1.0, 1.0))
        say(f"  drift of the held pose over {e['sim_s'] - s['sim_s']:.0f} simulated s: EE "
              f"position {1e6 * drift:.4f} um, orientation {1e6 * angle:.4f} urad", end="")
        if s["joints_rad"] and e["joints_rad"]:
            dq = np.abs(np.subtract(e["joints_rad"], s["joints_rad"])).max()
            say(f", largest joint {1e6 * dq:.4f} urad (the null space is free)", end="")
        say()
    say(f"  RSS per node (MB): {'start':>8s} {'end':>8s} {'max':>8s}")
    for name in sorted(first["rss_mb"]):
        vals = [row["rss_mb"].get(name) for row in r["samples"] if name in row["rss_mb"]]
        say(f"    {name:30s} {vals[0]:8.1f} {vals[-1]:8.1f} {max(vals):8.1f}")




# -- the stall probe -------------------------------------------------------------------------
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
        processes.signal_group(self.proc, signal.SIGTERM)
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


# -- figures from a window -------------------------------------------------------------------
def sim_pid(graph, name="panda_simulator"):
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        pids = graph.pids()
        for key, pid in pids.items():
            if key.split("/")[-1] == name:
                return pid
        time.sleep(0.5)
    raise RuntimeError("no panda_simulator process")


def rtf_of(rows, wall_stamps):
    """Simulated time advanced / wall time between the first and the last /diagnostics row:
    rows = [(receipt monotonic s, values)]; in real time the header stamp is wall-clock
    time taken with sim_time_s, else the receipt time is the wall clock."""
    rows = [(t, w) for t, w in rows if isinstance(w.get("sim_time_s"), float)]
    if len(rows) < 2:
        return None
    (ta, a), (tb, b) = rows[0], rows[-1]
    wall = (b["_stamp_s"] - a["_stamp_s"]) if wall_stamps else (tb - ta)
    if wall <= 0:
        return None
    return (b["sim_time_s"] - a["sim_time_s"]) / wall


def rows_between(diag, t0, t1, name=None):
    with diag.lock:
        if name is None:
            name = next((n for n in diag.windows if n == "panda_sim: simulator"),
                        next(iter(diag.windows), None))
        return [(t, w) for t, w in diag.windows.get(name, []) if t0 <= t <= t1]


def modes_seen(diag, t0, t1):
    with diag.lock:
        return sorted({int(w["robot_mode"]) for rows in diag.windows.values()
                       for t, w in rows if t0 <= t <= t1 and isinstance(w.get("robot_mode"), float)})


def zero_client_argv(ns="", stats_path=""):
    argv = [sys.executable, os.path.join(HERE, "bench_zero_client.py"), "__name:=bench_zero_client"]
    if ns:
        argv.append(f"__ns:=/{ns}")
    if stats_path:
        argv.append(f"_stats_path:={stats_path}")
    return argv


def client_figures(stats_path, t0, t1):
    with open(stats_path) as f:
        s = json.load(f)
    t, lag = np.asarray(s["t_s"]), np.asarray(s["lag_s"])
    sel = (t >= t0) & (t <= t1)
    lag = 1e3 * lag[sel]
    return {"states_per_s": float(sel.sum() / (t1 - t0)),
            "lag_p50_ms": float(np.percentile(lag, 50)) if lag.size else None,
            "lag_p99_ms": float(np.percentile(lag, 99)) if lag.size else None,
            "lag_max_ms": float(lag.max()) if lag.size else None}


def stop_procs(procs):
    processes.stop_all(procs, GRAPH_STOP)


# -- phases (each runs in its own process, in its tree's environment) ------------------------
def phase_step(a):
    import rospy
    import rosservice
    from std_srvs.srv import Trigger
    with Graph(a.port, with_plant(a, ["panda_sim", "sim.launch", "lockstep:=false",
                                      "start_paused:=true"])) as g:
        rospy.wait_for_service(SIM_NODE + "/step", timeout=120)
        step_cls = rosservice.get_service_class_by_name(SIM_NODE + "/step")
        clock = ProcessClock(sim_pid(g))
        received = {t: 0 for t in STATE_TOPICS}

        def counter(topic):
            def cb(_msg):
                received[topic] += 1
            return cb
        subs = [rospy.Subscriber(t, rospy.AnyMsg, counter(t), queue_size=10, tcp_nodelay=True)
                for t in STATE_TOPICS]
        step = rospy.ServiceProxy(SIM_NODE + "/step", step_cls, persistent=True)
        pause = rospy.ServiceProxy(SIM_NODE + "/pause", Trigger, persistent=True)
        time.sleep(3.0)   # start-up finished
        deadline = time.monotonic() + 60
        while not all(received.values()) and time.monotonic() < deadline:
            step(steps=1)   # until every state topic's subscriber is connected
            time.sleep(0.1)
        if not all(received.values()):
            raise RuntimeError(f"state topics silent: {received}")
        w0, c0 = time.monotonic(), clock()
        time.sleep(2.0)
        idle = (clock() - c0) / (time.monotonic() - w0)
        probe = StallProbe()

        def sample(call, n):
            out = np.empty(n)
            for i in range(n):
                w0, c0 = time.monotonic(), clock()
                call()
                time.sleep(0.003)
                out[i] = (clock() - c0) - idle * (time.monotonic() - w0)
            return out
        chunk = 10
        noop = sample(lambda: pause(), 300)
        one = sample(lambda: step(steps=1), 500)
        many = sample(lambda: step(steps=chunk), 500)
        one_b = sample(lambda: step(steps=1), 300)   # a second look: drift over the phase
        stall = probe.stop()
        for s in subs:
            s.unregister()
        one = np.r_[one, one_b]
        step_s = (many - np.median(one)) / (chunk - 1)
        state_s = one - np.median(step_s) - np.median(noop)

        def q(x):
            return {"p50_us": 1e6 * float(np.percentile(x, 50)),
                    "p99_us": 1e6 * float(np.percentile(x, 99)),
                    "mean_us": 1e6 * float(np.mean(x))}
        return {"step": q(step_s), "state": q(state_s), "noop": q(noop), "step1": q(one),
                "idle_cpu_share": idle, "chunk": chunk, "stall": stall,
                "received": received}


def realtime_window(g, diag, a, clients, stats, settle_s):
    """settle, then the window: client figures per robot, RTF, stall, CPU of the simulator."""
    time.sleep(settle_s)
    pid = sim_pid(g)
    clock = ProcessClock(pid)
    probe = StallProbe()
    t0, c0 = time.monotonic(), clock()
    time.sleep(a.seconds)
    t1, c1 = time.monotonic(), clock()
    stall = probe.stop()
    time.sleep(1.2)   # the window's last /diagnostics
    stop_procs(clients)
    rows = rows_between(diag, t0, t1 + 0.05)
    per_robot = [client_figures(s, t0, t1) for s in stats]
    return {"clients": per_robot, "rtf": rtf_of(rows, wall_stamps=True),
            "modes": modes_seen(diag, t0, t1 + 1.0), "stall": stall,
            "sim_cpu_share": (c1 - c0) / (t1 - t0), "window_s": t1 - t0}


def phase_realtime(a):
    rviz = a.variant == "rviz"
    plant = DEFAULT_PLANT if a.variant == "realistic" else PLANT
    tmp = tempfile.mkdtemp(prefix="panda_sim_bench_")
    xvfb, env_extra, args = None, {}, ["panda_sim", "sim.launch", "lockstep:=false"]
    if rviz:
        xvfb, display = start_xvfb()
        env_extra = {"DISPLAY": display, "LIBGL_ALWAYS_SOFTWARE": "1"}
        args.append("rviz:=true")
    try:
        with Graph(a.port, with_plant(a, args, plant), env_extra=env_extra) as g:
            if xvfb is not None:
                g.procs.append(xvfb)   # stopped with the graph
            diag = Diagnostics()
            diag.wait_first()
            stats = os.path.join(tmp, "client.json")
            client = g.spawn(zero_client_argv(stats_path=stats))
            out = realtime_window(g, diag, a, [client], [stats], settle_s=15.0 if rviz else 6.0)
            if rviz:
                out["rviz_running"] = any(k.endswith("rviz") for k in g.pids())
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def phase_robots(a):
    n = a.robots_n
    tmp = tempfile.mkdtemp(prefix="panda_sim_bench_")
    launch = os.path.join(tmp, f"robots_{n}.launch")
    with open(launch, "w") as f:
        f.write(robots_launch(n, 1000.0, plant_param(a)))
    stats = [os.path.join(tmp, f"robot{i + 1}.json") for i in range(n)]
    try:
        with Graph(a.port, [launch]) as g:
            diag = Diagnostics()
            diag.wait_first()
            clients = [g.spawn(zero_client_argv(f"robot{i + 1}", stats[i])) for i in range(n)]
            out = realtime_window(g, diag, a, clients, stats, settle_s=6.0)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def phase_circle(a):
    args = ["panda_sim", "path.launch", "lockstep:=true", LOCKSTEP_TIMEOUT, "rviz:=false",
            "rate:=1000", "rate_hz:=1000", "console_period_s:=0"]
    with Graph(a.port, with_plant(a, args)) as g:
        diag = Diagnostics()
        diag.wait_first()
        time.sleep(5.0)
        clock = ProcessClock(sim_pid(g))
        probe = StallProbe()
        t0, c0 = time.monotonic(), clock()
        time.sleep(a.seconds)
        t1, c1 = time.monotonic(), clock()
        stall = probe.stop()
        rows = rows_between(diag, t0, t1)
    return {"sim_s_per_wall_s": rtf_of(rows, wall_stamps=False), "modes": modes_seen(diag, t0, t1),
            "stall": stall, "sim_cpu_share": (c1 - c0) / (t1 - t0)}


def phase_inprocess(a):
    tool = os.path.join(a.tree, "tools", "bench_inprocess.py")
    if not os.path.exists(tool):
        return {"available": False}
    probe = StallProbe()
    proc = subprocess.run([sys.executable, tool, "--seconds", str(a.seconds)],
                          capture_output=True, text=True, timeout=600 + 10 * a.seconds)
    stall = probe.stop()
    if proc.returncode != 0:
        raise RuntimeError(f"{tool} failed: {proc.stderr[-2000:]}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    return {"available": True, "sim_s_per_wall_s": out.get("sim_s_per_wall_s"), "raw": out,
            "stall": stall}


PHASES = {"step": phase_step, "realtime": phase_realtime, "robots": phase_robots,
          "circle": phase_circle, "inprocess": phase_inprocess, "bag": phase_bag,
          "soak": phase_soak}


# -- trees and running a phase in one ---------------------------------------------------------
def tree_env(tree):
    """The environment a shell gets from TREE/tools/env.sh, started from a bare one (so
    nothing of another tree's workspace leaks in)."""
    base = {k: os.environ[k] for k in ("HOME", "USER", "LOGNAME", "LANG", "LC_ALL", "TERM",
                                       "TMPDIR") if k in os.environ}
    base["PATH"] = "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
    out = subprocess.run(["bash", "-c", f'source "{tree}/tools/env.sh" >/dev/null 2>&1 && env -0'],
                         env=base, capture_output=True, check=True)
    env = dict(kv.split("=", 1) for kv in out.stdout.decode().split("\0") if "=" in kv)
    env.pop("ROS_MASTER_URI", None)
    return env


def git_head(tree):
    with contextlib.suppress(subprocess.CalledProcessError, OSError):
        return subprocess.run(["git", "-C", tree, "log", "-1", "--format=%h %s"],
                              capture_output=True, text=True, check=True).stdout.strip()
    return "?"


def default_baseline_dir(commit):
    """Where the benchmark keeps its baseline worktree: the user's cache, outside this tree."""
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(cache, "panda_sim", f"bench-base-{commit}")


def prepare_baseline(a, say):
    """The baseline tree: --baseline DIR, or a detached worktree of BASELINE_COMMIT in
    :func:`default_baseline_dir` set up with its own tools/setup.sh."""
    tree = os.path.abspath(a.baseline or default_baseline_dir(a.baseline_commit))
    if os.path.commonpath([tree, ROOT]) == ROOT:
        raise SystemExit(f"benchmark: the baseline {tree} is inside this tree ({ROOT}): "
                         "rosrun would find two copies of every script; put it elsewhere")
    if not a.baseline and not os.path.exists(os.path.join(tree, "tools", "env.sh")):
        say(f"baseline: git worktree add --detach {tree} {a.baseline_commit}")
        os.makedirs(os.path.dirname(tree), exist_ok=True)
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", tree,
                        a.baseline_commit], check=True, stdout=subprocess.DEVNULL)
    if not a.baseline or not os.path.exists(os.path.join(tree, ".ws", "devel", "setup.bash")):
        say(f"baseline: bash {tree}/tools/setup.sh")
        log = os.path.join(a.out, "logs", "baseline_setup.log")
        with open(log, "w") as f:
            subprocess.run(["bash", os.path.join(tree, "tools", "setup.sh")], stdout=f,
                           stderr=subprocess.STDOUT, check=True, cwd=tree)
    return tree


def run_phase(a, tree, label, name, **kw):
    """A phase in its own process, in TREE's environment; its figures, or None."""
    env = tree_env(tree)
    py = shutil.which("python3", path=env["PATH"]) or sys.executable
    argv = [py, BENCH, "--phase", name, "--tree", tree, "--port", str(free_port())]
    for k, v in kw.items():
        argv += [f"--{k.replace('_', '-')}", str(v)]
    if a.keep_bags:
        argv.append("--keep-bags")
    if a.bag_dir:
        argv += ["--bag-dir", a.bag_dir]
    log = os.path.join(a.out, "logs", f"{label}_{name}{'_' + '_'.join(map(str, kw.values())) if kw else ''}.log")
    with open(log, "w") as err:
        # its own session: a Ctrl-C reaches this process only, which passes it on once
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=err, text=True, env=env,
                                start_new_session=True)
        while True:
            try:
                stdout, _ = proc.communicate()
                break
            except KeyboardInterrupt:
                INTERRUPTED.set()
                with contextlib.suppress(ProcessLookupError):
                    proc.send_signal(signal.SIGINT)
    if proc.returncode != 0 or not stdout.strip():
        a.say(f"  [{label}] phase {name} {kw} failed (exit {proc.returncode}; log "
              f"{shown_path(log)})")
        return None
    return json.loads(stdout.strip().splitlines()[-1])


INTERRUPTED = threading.Event()


# -- printing ---------------------------------------------------------------------------------
def shown_path(path):
    """``path`` as the printout shows it: relative to this tree when inside it, ``~/...`` under
    the home folder (no machine's absolute paths in a committed printout)."""
    if not isinstance(path, str) or not os.path.isabs(path):
        return path
    if os.path.commonpath([path, ROOT]) == ROOT:
        return os.path.relpath(path, ROOT)
    home = os.path.expanduser("~")
    return "~" + path[len(home):] if os.path.commonpath([path, home]) == home else path


class Say:
    """print, and keep the line for RESULT.md."""

    def __init__(self):
        self.lines = []
        self._partial = ""

    def __call__(self, *args, end="\n", flush=True):
        text = " ".join(str(x) for x in args) + end
        sys.stdout.write(text)
        sys.stdout.flush()
        text = self._partial + text
        *done, self._partial = text.split("\n")
        self.lines.extend(done)


say = Say()


f1 = table.fmt


def stall_txt(s):
    if not s:
        return "stall probe: n/a"
    return (f"stall probe: max {s['max_ms']:.1f} ms, total {s['total_ms']:.0f} ms stalled in "
            f"{s['window_s']:.0f} s ({s['stalls']} overshoots > 1 ms, {s['over_10ms']} > 10 ms), "
            f"steal {s['steal_ms']:.0f} ms")


def modes_txt(modes):
    """'' when the window's arm stayed in MOVE, else the modes it saw (not compared)."""
    odd = table.stopped_modes({"modes": modes})
    return "" if not odd else (" [robot modes seen: " + ", ".join(MODE_NAMES.get(m, str(m))
                                                                  for m in modes)
                               + ": a stopped arm, not compared]")


def machine_info():
    model = "?"
    with contextlib.suppress(OSError):
        with open("/proc/cpuinfo") as f:
            model = next((l.split(":", 1)[1].strip() for l in f if l.startswith("model name")), "?")
    return {"date": time.strftime("%Y-%m-%d %H:%M %Z"), "host": platform.node(),
            "nproc": os.cpu_count(), "cpu": model, "kernel": platform.release(),
            "python": platform.python_version(), "load": os.getloadavg()}


def report_step(a, trees, R):
    say("per-step and per-state CPU of the simulator (paused, ~step over a persistent service "
        "connection):")
    for label, tree in trees:
        r = run_phase(a, tree, label, "step")
        R[label]["step"] = r
        if r is None:
            continue
        s, st, no = r["step"], r["state"], r["noop"]
        say(f"  [{label}] physics step p50 {s['p50_us']:.0f} us, p99 {s['p99_us']:.0f} us "
            f"(mean {s['mean_us']:.0f}); one state p50 {st['p50_us']:.0f} us, p99 "
            f"{st['p99_us']:.0f} us; service call overhead p50 {no['p50_us']:.0f} us; "
            f"~step(1) p50 {r['step1']['p50_us']:.0f} us; idle {100 * r['idle_cpu_share']:.1f} % "
            f"of a core")
        say(f"      {stall_txt(r['stall'])}")


def report_realtime(a, trees, R, variant):
    name = variant if variant in ("rviz", "realistic") else "realtime"
    title = {"rviz": ", RViz open (Xvfb, software GL)",
             "realistic": f", no RViz, the {DEFAULT_PLANT} plant (this tree's default)"}
    say(f"real time, a plain 1 kHz client, {a.seconds:.0f} s{title.get(variant, ', no RViz')}:")
    for label, tree in trees:
        r = run_phase(a, tree, label, "realtime", seconds=a.seconds, variant=variant)
        R[label][name] = r
        if r is None:
            continue
        c = r["clients"][0]
        extra = "" if variant != "rviz" or r.get("rviz_running") else " [RViz was NOT running]"
        say(f"  [{label}] {c['states_per_s']:.0f} states/s received, real-time factor "
            f"{f1(r['rtf'], '.4f')}, lag p50 {f1(c['lag_p50_ms'], '.2f')} ms p99 "
            f"{f1(c['lag_p99_ms'], '.1f')} ms max {f1(c['lag_max_ms'], '.0f')} ms; simulator "
            f"{100 * r['sim_cpu_share']:.0f} % of a core{modes_txt(r['modes'])}{extra}")
        say(f"      {stall_txt(r['stall'])}")


def report_robots(a, trees, R):
    say(f"robots in one world, real time, 1 kHz, a plain client per robot, "
        f"{a.robot_seconds:.0f} s each:")
    for n in (1, 2, 4):
        for label, tree in trees:
            r = run_phase(a, tree, label, "robots", seconds=a.robot_seconds, robots_n=n)
            R[label][f"robots{n}"] = r
            if r is None:
                continue
            rates = [c["states_per_s"] for c in r["clients"]]
            p99 = [c["lag_p99_ms"] for c in r["clients"] if c["lag_p99_ms"] is not None]
            say(f"  [{label}] {n} robot(s): states/s per client "
                f"{' '.join(f'{x:.0f}' for x in rates)}, real-time factor {f1(r['rtf'], '.3f')}, "
                f"lag p99 (worst robot) {f1(max(p99) if p99 else None, '.1f')} ms; simulator "
                f"{100 * r['sim_cpu_share']:.0f} %{modes_txt(r['modes'])}; "
                f"{stall_txt(r['stall'])}")


def report_circle(a, trees, R):
    say(f"the circle (path.launch, state and control at 1 kHz, lockstep, headless), "
        f"{a.circle_seconds:.0f} s:")
    for label, tree in trees:
        r = run_phase(a, tree, label, "circle", seconds=a.circle_seconds)
        R[label]["circle"] = r
        if r is None:
            continue
        say(f"  [{label}] {f1(r['sim_s_per_wall_s'], '.3f')} simulated s per wall s; simulator "
            f"{100 * r['sim_cpu_share']:.0f} % of a core{modes_txt(r['modes'])}; "
            f"{stall_txt(r['stall'])}")


def report_inprocess(a, trees, R):
    say("the circle in-process, without ROS:")
    for label, tree in trees:
        r = run_phase(a, tree, label, "inprocess", seconds=a.circle_seconds)
        R[label]["inprocess"] = r
        if r is None:
            continue
        if not r["available"]:
            say(f"  [{label}] n/a (the tree has no tools/bench_inprocess.py)")
        else:
            say(f"  [{label}] {f1(r['sim_s_per_wall_s'], '.2f')} simulated s per wall s; "
                f"{stall_txt(r['stall'])}")


def report_bag(a, trees, R):
    results = R[trees[0][0]]
    a.say = say
    results["bag"] = {}
    say(f"load: simulator + controller node at 1 kHz + RViz (Xvfb) + rosbag record -a, "
        f"{a.bag_seconds:.0f} s per rate (this tree only):")
    for rate in a.bag_rates:
        r = run_phase(a, trees[0][1], trees[0][0], "bag", seconds=a.bag_seconds, rate=rate)
        if r is None:
            continue
        results["bag"][str(rate)] = r
        f = r["figures"]
        lost = sum(t["lost"] for t in r["topics"])
        expected = sum(t["expected"] or 0 for t in r["topics"] if t["numbered"])
        say(f"  ~publish_rate_hz {rate:g}: bag {r['bag_mb']:.0f} MB over {r['record_s']:.0f} s "
            f"(read in {r['read_s']:.1f} s); simulator state rate {f['state_rate_hz_mean']:.0f} Hz, "
            f"RTF min {f['rtf_min']:.3f}; lost {lost} of {expected} numbered messages{mode_note(f)}")
        say(f"    {'topic':62s} {'msgs':>7s} {'Hz':>7s} {'lost':>6s}")
        for t in r["topics"]:
            if t["messages"] < 2 and not t["lost"]:
                continue
            lost_txt = str(t["lost"]) if t["numbered"] else "n/a"
            name = t["topic"] + ("" if t["publisher"] in ("?",) else f" ({t['publisher']})")
            say(f"    {name[:62]:62s} {t['messages']:7d} {t['rate_hz']:7.1f} {lost_txt:>6s}")
        kept = f["state_rate_hz_mean"] >= 0.9 * rate
        if lost == 0 and kept:
            say(f"  highest ~publish_rate_hz kept (>= 90 %) with nothing lost: {rate:g} Hz")
            results["bag"]["highest_lossless_hz"] = rate
            break
    else:
        say("  no rate tried was kept with nothing lost")


def report_soak(a, trees, R):
    label, tree = trees[0]
    say(f"soak: {a.soak_minutes:g} min of simulated time, lockstep, state {a.rate:g} Hz, "
        f"a client holding the start pose (this tree only):")
    r = run_phase(a, tree, label, "soak", seconds=a.soak_window_seconds,
                  soak_minutes=a.soak_minutes, rate=a.rate)
    if r is None:
        return
    R[label]["soak"] = r
    soak_lines(r)


REPORTS = {"step": report_step,
           "realtime": lambda a, t, R: report_realtime(a, t, R, "plain"),
           "rviz": lambda a, t, R: report_realtime(a, t, R, "rviz"),
           "realistic": lambda a, t, R: report_realtime(a, t, R, "realistic"),
           "robots": report_robots, "circle": report_circle, "inprocess": report_inprocess,
           "bag": report_bag, "soak": report_soak}


# -- the closing table ------------------------------------------------------------------------
def print_table(R, trees, chosen, info, baseline_head):
    labels = [l for l, _ in trees]
    heads = ["this tree"] + ([f"baseline {baseline_head.split()[0]}"] if len(labels) > 1 else [])
    lines = table.table_lines(R, labels, heads, chosen)
    if not lines:
        return
    say("")
    for line in lines:
        say(line)
    say("")
    load = info["load"]
    say(f"{info['date']}, {info['host']}: nproc {info['nproc']}, {info['cpu']}, Linux "
        f"{info['kernel']}, Python {info['python']}; load average at the start "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}, at the end "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")


METHOD = """\
Method (every figure through interfaces both trees share; each phase has its own ROS master):
- the arm: both trees simulate the identified Panda (plant:=identified here; the baseline has
  no other); the realistic rows are this tree's default plant (seed 0), compared with nothing.
- a window whose arm was not in MOVE (IDLE, REFLEX) timed a stopped arm: marked, not compared.
- physics step: the simulator paused, CPU time of its process (clock_getcpuclockid, ns) over
  ~step(10) minus the median over ~step(1), divided by 9 (service overhead and the state
  cancel); p50/p99 over 500 calls, each a mean of 9 steps. CPU read before a call and 3 ms
  after it (the publisher threads done), less the simulator's idle CPU rate.
- one state (RobotState + EndPointState + two JointStates, a subscriber on each): CPU of
  ~step(1) - median physics step - median CPU of a no-op service call (~pause while paused).
- real time: a plain 1 kHz client (queue_size 1, a zero-effort TORQUE_MODE command per
  state, stamp echoed): states/s it received; real-time factor = simulated time advanced /
  wall time (sim_time_s of /diagnostics against its wall-clock header stamps); lag = client's
  wall clock on reception - state stamp.
- stall probe: a SCHED_FIFO process sleeping 1 ms in a loop; overshoots beyond 1 ms: the
  largest, and their total (time the VM did not run a thread that was due); steal from /proc/stat.
- circle: simulated s per wall s from /diagnostics over the window."""


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", default=",".join(DEFAULT_PHASES),
                        help=f"phases, comma-separated, of {','.join(ALL_PHASES)} "
                             f"(default {','.join(DEFAULT_PHASES)})")
    parser.add_argument("--baseline", default=None,
                        help="a baseline tree already set up (default: a worktree of "
                             f"{BASELINE_COMMIT} in ~/.cache/panda_sim, made and set up here)")
    parser.add_argument("--baseline-commit", default=BASELINE_COMMIT)
    parser.add_argument("--no-baseline", action="store_true", help="this tree only")
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "bench"),
                        help="RESULT.md, result.json and logs/ go here (out/bench)")
    parser.add_argument("--seconds", type=float, default=60.0, help="real-time windows (60)")
    parser.add_argument("--robot-seconds", type=float, default=None, help="each robots run (15)")
    parser.add_argument("--circle-seconds", type=float, default=None, help="circle runs (20)")
    parser.add_argument("--bag-seconds", type=float, default=60.0, help="each recording (60)")
    parser.add_argument("--bag-rates", type=float, nargs="+", default=[1000.0, 500.0, 250.0, 100.0],
                        help="~publish_rate_hz tried, highest first (1000 500 250 100)")
    parser.add_argument("--bag-dir", default=None, help="where bags go (a temporary folder)")
    parser.add_argument("--keep-bags", action="store_true")
    parser.add_argument("--soak-minutes", type=float, default=30.0, help="simulated minutes (30)")
    parser.add_argument("--soak-window-seconds", type=float, default=20.0,
                        help="wall seconds of the start and end windows (20)")
    parser.add_argument("--rate", type=float, default=1000.0, help="state rate of the soak (1000)")
    parser.add_argument("--phase", choices=sorted(PHASES), help=argparse.SUPPRESS)
    parser.add_argument("--tree", default=ROOT, help=argparse.SUPPRESS)
    parser.add_argument("--port", type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--variant", default="", help=argparse.SUPPRESS)
    parser.add_argument("--robots-n", dest="robots_n", type=int, default=1, help=argparse.SUPPRESS)
    parser.add_argument("--stall-probe", default=None, help=argparse.SUPPRESS)
    a = parser.parse_args()
    if a.stall_probe:
        stall_probe_main(a.stall_probe)
        return
    # a shell starts background jobs with SIGINT ignored: take it (and SIGTERM) back
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    if a.phase:
        if a.phase == "robots":
            a.robots = a.robots_n
        print(json.dumps(PHASES[a.phase](a)))
        return

    chosen = [p.strip() for p in a.only.split(",") if p.strip()]
    bad = [p for p in chosen if p not in ALL_PHASES]
    if bad:
        parser.error(f"unknown phase(s) {bad}; choose from {list(ALL_PHASES)}")
    a.robot_seconds = a.robot_seconds or min(15.0, a.seconds)
    a.circle_seconds = a.circle_seconds or min(20.0, a.seconds)
    a.out = os.path.abspath(a.out)
    os.makedirs(os.path.join(a.out, "logs"), exist_ok=True)
    a.say = say
    info = machine_info()
    trees = [("this", ROOT)]
    base_head = ""
    if not a.no_baseline and any(p in chosen for p in DEFAULT_PHASES):
        trees.append(("base", prepare_baseline(a, say)))
        base_head = git_head(trees[1][1])
    commits = {label: git_head(tree) for label, tree in trees}
    stamp = source_digest.source_stamp(ROOT, tools=BENCHMARK_TOOLS)
    say(f"# panda_sim benchmark, {info['date']}")
    say("")
    say("```")
    say(f"this tree: . ({git_head(ROOT)})")
    if base_head:
        say(f"baseline:  {shown_path(trees[1][1])} ({base_head})")
    say(f"command:   {' '.join(shown_path(x) for x in sys.argv)}")
    say(METHOD)
    say("")
    R = {label: {} for label, _ in trees}
    t_start = time.monotonic()
    for name in chosen:
        t0 = time.monotonic()
        REPORTS[name](a, trees if name not in THIS_TREE_ONLY else trees[:1], R)
        say(f"  ({name}: {time.monotonic() - t0:.0f} s)")
        with open(os.path.join(a.out, "result.json"), "w") as f:
            json.dump({"machine": info,
                       "trees": {label: shown_path(tree) for label, tree in trees},
                       "commits": commits,
                       source_digest.STAMP_KEY: stamp, "plant": PLANT, "results": R}, f,
                      indent=1)
        if INTERRUPTED.is_set():
            break
    say(f"(all: {time.monotonic() - t_start:.0f} s)")
    say("```")
    print_table(R, trees, chosen, info, base_head)
    with open(os.path.join(a.out, "RESULT.md"), "w") as f:
        f.write("\n".join(say.lines) + "\n")
    print(f"written: {os.path.join(a.out, 'RESULT.md')}")


if __name__ == "__main__":
    main()
