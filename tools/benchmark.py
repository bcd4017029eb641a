#!/usr/bin/env python3
"""Performance figures of the simulator on this machine (prints them; asserts nothing).

Phases (each in its own process with its own ROS master; none selected = all but the soak):

--realtime  real time, a 1 kHz torque client in the loop (tools/bench_client.py), for
            --seconds (60): state rate, real-time factor, state-to-command latency
            p50/p99/max (the simulator's /diagnostics), late commands, CPU per node
            (utime + stime from /proc/PID/stat over the window).
--circle    the thesis's 10 s circle (launch/path.launch, the controller node) headless in
            lockstep, as fast as it goes: simulated s per wall s, with state and control at
            1 kHz (the main job's), 250 Hz and 100 Hz (the thesis's), plus the simulator alone
            (lockstep with no controller connected: it does not wait; physics + publishing).
            Lockstep is the unbounded mode: ~real_time_factor > 1 paces to a multiple of wall
            time, and when the machine falls behind it publishes one state per catch-up batch.
--robots    1, 2 and 4 robots in namespaces in one world, real time at 1 kHz, a client per
            robot: the rate each robot's loop keeps, real-time factor, latency, CPU; where it
            stops holding.
--bag       the simulator at 1 kHz, the controller node at 1 kHz, RViz under Xvfb and
            `rosbag record -a` for --bag-seconds (60): messages lost in the bag per topic
            (from header.seq), the rates achieved; then lower ~publish_rate_hz until nothing
            is lost.
--soak      (never by default) --soak-minutes (30) of simulated time in lockstep, as fast as it
            goes, a client holding the start pose: RSS of each node, drift of the held pose,
            wall-clock state-to-command latency and speed at the start and at the end.

--quick shortens every phase (for development; the figures are rough). --json FILE also
writes every figure as JSON. Run it with the workspace sourced (``make bench``,
``make bench BENCH_ARGS="--bag --quick"``, or ``source tools/env.sh``).
"""
import argparse
import contextlib
import json
import os
import platform
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
CLK = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")
#: this tool's ROS master ports (the project's convention: one pool per helper tool)
PORTS = (11411, 11412) + tuple(range(11461, 11470))
#: as the rostests: on a loaded machine a client can take longer than the default 50 ms to
#: answer, and the simulator would step on without it (and, answered too rarely, brake the arm
#: in a communication reflex); 0.5 s keeps the loop a true lockstep
LOCKSTEP_TIMEOUT = "lockstep_timeout_s:=0.5"
STATE_NS = "/panda_simulator/custom_franka_state_controller/"
CMD_TOPIC = "/panda_simulator/motion_controller/arm/joint_commands"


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


def port_free(port):
    with socket.socket() as s:
        try:
            s.bind(("localhost", port))
        except OSError:
            return False
    return True


def pick_port(exclude=()):
    for p in PORTS:
        if p not in exclude and port_free(p):
            return p
    raise SystemExit(f"benchmark: every port of {PORTS} is busy")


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
        import rosgraph
        master = rosgraph.Master("/benchmark", master_uri=self.env["ROS_MASTER_URI"])
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if master.is_online():
                break
            if self.launch.poll() is not None:
                raise RuntimeError(f"roslaunch exited (log: {self.log.name})")
            time.sleep(0.2)
        import rospy
        rospy.init_node("benchmark", anonymous=True, disable_signals=True)

    def pids(self):
        return node_pids([p.pid for p in self.procs] + [os.getpid()])

    def stop(self):
        for p in reversed(self.procs):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGINT)
        for p in reversed(self.procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.pid, signal.SIGKILL)
                p.wait()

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
                    self.windows.setdefault(st.name, []).append(
                        (now, {kv.key: _number(kv.value) for kv in st.values}))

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
def phase_realtime(a):
    with Graph(a.port, ["panda_sim", "sim.launch", "lockstep:=false"]) as g:
        diag = Diagnostics()
        diag.wait_first()
        g.spawn(client_argv())
        _, _, cpu, windows = measure(g, diag, a.seconds, settle_s=4.0)
    return {"figures": window_figures(windows), "cpu": cpu}


def phase_circle(a):
    """The circle in lockstep (rate = state rate, rate_hz = control rate); 'none' = no
    controller (the simulator alone)."""
    if a.variant == "none":
        args = ["panda_sim", "sim.launch", "lockstep:=true"]
    else:
        state_hz, control_hz = a.variant.split("/")
        args = ["panda_sim", "path.launch", "lockstep:=true", LOCKSTEP_TIMEOUT, "rviz:=false",
                f"rate:={state_hz}", f"rate_hz:={control_hz}", "console_period_s:=0"]
    with Graph(a.port, args) as g:
        diag = Diagnostics()
        diag.wait_first()
        _, _, cpu, windows = measure(g, diag, a.seconds, settle_s=5.0)
    return {"figures": window_figures(windows), "cpu": cpu}


def robots_launch(n, rate_hz):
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
    <param name="publish_rate_hz" value="{rate_hz}"/>
  </node>{groups}
</launch>
"""


def client_rate(stats_path, t0, t1):
    with open(stats_path) as f:
        s = np.array(json.load(f)["samples"])
    n0, n1 = np.interp([t0, t1], s[:, 0], s[:, 1])
    return float((n1 - n0) / (t1 - t0))


def phase_robots(a):
    n = a.robots
    tmp = tempfile.mkdtemp(prefix="panda_sim_bench_")
    launch = os.path.join(tmp, f"robots_{n}.launch")
    with open(launch, "w") as f:
        f.write(robots_launch(n, a.rate))
    stats = [os.path.join(tmp, f"robot{i + 1}.json") for i in range(n)]
    try:
        with Graph(a.port, [launch]) as g:
            diag = Diagnostics()
            diag.wait_first()
            clients = [g.spawn(client_argv(f"robot{i + 1}", stats[i])) for i in range(n)]
            t0, t1, cpu, windows = measure(g, diag, a.seconds, settle_s=5.0)
            for c in clients:
                os.killpg(c.pid, signal.SIGINT)
            for c in clients:
                c.wait(timeout=30)
        rates = [client_rate(s, t0, t1) for s in stats]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"figures": window_figures(windows), "cpu": cpu, "answered_hz": rates}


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
        with Graph(a.port, ["panda_sim", "task_space.launch", "rviz:=true", "lockstep:=false",
                            f"rate:={a.rate}", "rate_hz:=1000", "console_period_s:=0"],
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
            os.killpg(rec.pid, signal.SIGINT)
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
    with Graph(a.port, ["panda_sim", "sim.launch", "lockstep:=true", LOCKSTEP_TIMEOUT,
                        f"rate:={a.rate}"]) as g:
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


PHASES = {"realtime": phase_realtime, "circle": phase_circle, "robots": phase_robots,
          "bag": phase_bag, "soak": phase_soak}


def run_phase(name, a, **kw):
    """A phase in its own process: rospy joins one master per process."""
    port = pick_port()
    argv = [sys.executable, os.path.abspath(__file__), "--phase", name, "--port", str(port)]
    for k, v in kw.items():
        argv += [f"--{k.replace('_', '-')}", str(v)]
    if a.keep_bags:
        argv.append("--keep-bags")
    if a.bag_dir:
        argv += ["--bag-dir", a.bag_dir]
    # its own session: a Ctrl-C reaches this process only, which passes it on once
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, text=True, start_new_session=True)
    while True:
        try:
            stdout, _ = proc.communicate()
            break
        except KeyboardInterrupt:   # the soak ends early with its figures; others abort
            INTERRUPTED.set()
            with contextlib.suppress(ProcessLookupError):
                proc.send_signal(signal.SIGINT)
    if proc.returncode != 0:
        print(f"  phase {name} {kw} failed (exit {proc.returncode})", flush=True)
        return None
    return json.loads(stdout.strip().splitlines()[-1])


INTERRUPTED = threading.Event()


# -- printing -------------------------------------------------------------------------------
MODE_NAMES = {0: "OTHER", 1: "IDLE", 2: "MOVE", 3: "GUIDING", 4: "REFLEX", 5: "USER_STOPPED"}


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


def report_realtime(a, results):
    r = run_phase("realtime", a, seconds=a.seconds)
    if r is None:
        return
    f = r["figures"]
    results["realtime"] = r
    print(f"real time, 1 kHz torque client in the loop, {f['windows']} windows of 1 s:")
    print(f"  state rate       mean {f['state_rate_hz_mean']:7.1f} Hz   min {f['state_rate_hz_min']:7.1f} Hz")
    print(f"  real-time factor mean {f['rtf_mean']:7.4f}      min {f['rtf_min']:7.4f}")
    print(f"  steps dropped beyond the catch-up bound: {f['dropped_steps']}{mode_note(f)}")
    print(f"  state-to-command latency: p50 {fmt_ms(f['latency_p50_ms'])} ms, p99 "
          f"{fmt_ms(f['latency_p99_ms'])} ms (median of windows; worst window "
          f"{fmt_ms(f['latency_p99_worst_ms'])} ms), max {fmt_ms(f['latency_max_ms'])} ms")
    timed = max(f["commands_timed"], 1)
    print(f"  commands received: {f['commands_timed']} for {f['states']} states "
          f"({100 * f['commands_timed'] / max(f['states'] or 1, 1):.1f} %; the client skips a state "
          f"that arrives while it computes)")
    print(f"  late commands (> 1 ms): {f['late_commands']} of {f['commands_timed']} "
          f"({100 * f['late_commands'] / timed:.2f} %)")
    print("  CPU per node (share of one core):")
    print_cpu(r["cpu"])


def report_circle(a, results):
    print(f"circle experiment (launch/path.launch), headless, lockstep, as fast as it goes "
          f"({a.circle_seconds:.0f} s of wall time each):")
    results["circle"] = {}
    fastest = None
    for variant, label in (("1000/1000", "state 1 kHz, control 1 kHz (main job)"),
                           ("250/250", "state 250 Hz, control 250 Hz"),
                           ("100/100", "state 100 Hz, control 100 Hz (thesis)"),
                           ("none", "simulator alone, 1 kHz, no controller")):
        r = run_phase("circle", a, seconds=a.circle_seconds, variant=variant)
        if r is None:
            continue
        results["circle"][variant] = r
        f = r["figures"]
        modes = mode_note(f)
        print(f"  {label:40s} {f['sim_s_per_wall_s']:6.3f} simulated s per wall s "
              f"(windows {f['rtf_min']:.3f}-{f['rtf_max']:.3f}), state rate "
              f"{f['state_rate_hz_mean']:6.0f} Hz{modes}")
        top = sorted(r["cpu"].items(), key=lambda kv: -kv[1])[:3]
        print("      CPU " + ", ".join(f"{n} {100 * s:.0f} %" for n, s in top))
        if variant != "none" and 4 not in f["robot_modes"] and \
                (fastest is None or f["sim_s_per_wall_s"] > fastest[1]):
            fastest = (label, f["sim_s_per_wall_s"])
    if fastest:
        print(f"  fastest circle run without a reflex: {fastest[1]:.3f} simulated s per wall s "
              f"({fastest[0]}); one 10 s lap takes {10.0 / max(fastest[1], 1e-9):.0f} wall s")


def holds(f, rate_hz):
    """The world keeps its rate: state rate >= 95 % of it and real time in every window."""
    return f["rtf_min"] >= 0.95 and f["state_rate_hz_mean"] >= 0.95 * rate_hz


def report_robots(a, results):
    results["robots"] = {}
    for rate in a.robot_rates:
        print(f"robots in one world, real time, state {rate:.0f} Hz, a 1-client-per-robot "
              f"loop ({a.robot_seconds:.0f} s each):")
        print(f"  {'robots':>6s} {'state rate':>10s} {'answered per robot (Hz)':>28s} {'RTF min':>8s} "
              f"{'p50/p99 ms':>14s} {'sim CPU':>8s} {'all CPU':>8s}  holds")
        last_holding = None
        for n in (1, 2, 4):
            r = run_phase("robots", a, seconds=a.robot_seconds, robots_n=n, rate=rate)
            if r is None:
                continue
            results["robots"][f"{n}@{rate:.0f}"] = r
            f = r["figures"]
            ok = holds(f, rate)
            last_holding = n if ok else last_holding
            ans = " ".join(f"{x:.0f}" for x in r["answered_hz"])
            sim_cpu = r["cpu"].get("panda_simulator", 0.0)
            print(f"  {n:6d} {f['state_rate_hz_mean']:8.0f} Hz {ans:>28s} {f['rtf_min']:8.3f} "
                  f"{fmt_ms(f['latency_p50_ms']):>6s}/{fmt_ms(f['latency_p99_ms']):<7s} "
                  f"{100 * sim_cpu:7.0f}% {100 * sum(r['cpu'].values()):7.0f}%  "
                  f"{'yes' if ok else 'NO'}{mode_note(f)}")
        print(f"  holds (state rate >= 95 % of {rate:.0f} Hz and real-time factor >= 0.95 in every "
              f"window) up to: {last_holding if last_holding else 'no'} robot(s); 'answered' is "
              f"the rate each robot's Python client kept")


def report_bag(a, results):
    results["bag"] = {}
    print(f"load: simulator + controller node at 1 kHz + RViz (Xvfb) + rosbag record -a, "
          f"{a.bag_seconds:.0f} s per rate:")
    for rate in a.bag_rates:
        r = run_phase("bag", a, seconds=a.bag_seconds, rate=rate)
        if r is None:
            continue
        results["bag"][str(rate)] = r
        f = r["figures"]
        lost = sum(t["lost"] for t in r["topics"])
        expected = sum(t["expected"] or 0 for t in r["topics"] if t["numbered"])
        print(f"  ~publish_rate_hz {rate:g}: bag {r['bag_mb']:.0f} MB over {r['record_s']:.0f} s "
              f"(read in {r['read_s']:.1f} s); simulator state rate {f['state_rate_hz_mean']:.0f} Hz, "
              f"RTF min {f['rtf_min']:.3f}; lost {lost} of {expected} numbered messages{mode_note(f)}")
        print(f"    {'topic':62s} {'msgs':>7s} {'Hz':>7s} {'lost':>6s}")
        for t in r["topics"]:
            if t["messages"] < 2 and not t["lost"]:
                continue
            lost_txt = str(t["lost"]) if t["numbered"] else "n/a"
            name = t["topic"] + ("" if t["publisher"] in ("?",) else f" ({t['publisher']})")
            print(f"    {name[:62]:62s} {t['messages']:7d} {t['rate_hz']:7.1f} {lost_txt:>6s}")
        print("    CPU: " + ", ".join(f"{n} {100 * s:.0f} %" for n, s in
                                       sorted(r["cpu"].items(), key=lambda kv: -kv[1]) if s >= 0.005))
        kept = f["state_rate_hz_mean"] >= 0.9 * rate
        if lost == 0 and kept:
            print(f"  highest ~publish_rate_hz kept (>= 90 %) with nothing lost: {rate:g} Hz")
            results["bag"]["highest_lossless_hz"] = rate
            break
        if not kept:
            print(f"    the simulator did not keep {rate:g} Hz (the machine is short of CPU): "
                  f"trying lower")
    else:
        print("  no rate tried was kept with nothing lost")


def report_soak(a, results):
    print(f"soak: {a.soak_minutes:g} min of simulated time, lockstep, state {a.rate:g} Hz, "
          f"a client holding the start pose:", flush=True)
    r = run_phase("soak", a, seconds=a.soak_window_seconds, soak_minutes=a.soak_minutes,
                  rate=a.rate)
    if r is None:
        return
    results["soak"] = r
    s, e = r["start"], r["end"]
    first, last = r["samples"][0], r["samples"][-1]
    wall = last["wall_s"] - first["wall_s"]
    early = " (stopped early by a signal)" if r.get("stopped_early") else ""
    print(f"  ran {e['sim_s'] - s['sim_s']:.0f} simulated s in {wall:.0f} wall s{early}")
    for label, w in (("start", s), ("end", e)):
        print(f"  {label:5s} (sim t {w['sim_s']:7.1f} s): {w['sim_s_per_wall_s']:.3f} simulated s per "
              f"wall s; state-to-command latency (wall clock, seen by a probe) p50 "
              f"{fmt_ms(w['latency_p50_ms'])} ms, p99 {fmt_ms(w['latency_p99_ms'])} ms, max "
              f"{fmt_ms(w['latency_max_ms'])} ms ({w['latency_samples']} samples){mode_note(w)}")
    modes = sorted(set().union(*(row.get("modes", []) for row in r["samples"])))
    print("  robot modes during the soak: " + ", ".join(MODE_NAMES.get(m, str(m)) for m in modes))
    if s["position_m"] and e["position_m"]:
        drift = np.linalg.norm(np.subtract(e["position_m"], s["position_m"]))
        rot = np.asarray(s["rotation"]).T @ np.asarray(e["rotation"])
        angle = np.arccos(np.clip((np.trace(rot) - 1.0) / 2.0, -1.0, 1.0))
        print(f"  drift of the held pose over {e['sim_s'] - s['sim_s']:.0f} simulated s: EE "
              f"position {1e6 * drift:.4f} um, orientation {1e6 * angle:.4f} urad", end="")
        if s["joints_rad"] and e["joints_rad"]:
            dq = np.abs(np.subtract(e["joints_rad"], s["joints_rad"])).max()
            print(f", largest joint {1e6 * dq:.4f} urad (the null space is free)", end="")
        print()
    print(f"  RSS per node (MB): {'start':>8s} {'end':>8s} {'max':>8s}")
    for name in sorted(first["rss_mb"]):
        vals = [row["rss_mb"].get(name) for row in r["samples"] if name in row["rss_mb"]]
        print(f"    {name:30s} {vals[0]:8.1f} {vals[-1]:8.1f} {max(vals):8.1f}")


def machine_line():
    load = os.getloadavg()
    return (f"panda_sim benchmark, {time.strftime('%Y-%m-%d %H:%M %Z')}, {platform.node()}, "
            f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    for name in ("realtime", "circle", "robots", "bag", "soak"):
        parser.add_argument(f"--{name}", action="store_true", help=f"run the {name} phase")
    parser.add_argument("--quick", action="store_true", help="short phases (development)")
    parser.add_argument("--seconds", type=float, default=None, help="real-time run (60 s)")
    parser.add_argument("--circle-seconds", type=float, default=None, help="each lockstep run (25 s)")
    parser.add_argument("--robot-seconds", type=float, default=None, help="each robots run (25 s)")
    parser.add_argument("--robot-rates", type=float, nargs="+", default=None,
                        help="state rates of the robots phase (1000 100)")
    parser.add_argument("--bag-seconds", type=float, default=None, help="each recording (60 s)")
    parser.add_argument("--bag-rates", type=float, nargs="+", default=None,
                        help="~publish_rate_hz tried, highest first (1000 500 250 100)")
    parser.add_argument("--bag-dir", default=None, help="where bags go (a temporary folder)")
    parser.add_argument("--keep-bags", action="store_true")
    parser.add_argument("--soak-minutes", type=float, default=None, help="simulated minutes (30)")
    parser.add_argument("--soak-window-seconds", type=float, default=None,
                        help="wall seconds of the start and end windows (20)")
    parser.add_argument("--rate", type=float, default=1000.0, help="state rate of the soak (1000)")
    parser.add_argument("--json", default=None, help="also write every figure to this file")
    parser.add_argument("--phase", choices=sorted(PHASES), help=argparse.SUPPRESS)
    parser.add_argument("--port", type=int, default=11411, help=argparse.SUPPRESS)
    parser.add_argument("--variant", default="", help=argparse.SUPPRESS)
    parser.add_argument("--robots-n", dest="robots_n", type=int, default=1, help=argparse.SUPPRESS)
    a = parser.parse_args()
    # a shell starts background jobs with SIGINT ignored: take it (and SIGTERM) back
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)

    if a.phase:
        if a.phase == "robots":
            a.robots = a.robots_n
        print(json.dumps(PHASES[a.phase](a)))
        return

    q = a.quick
    a.seconds = a.seconds or (10.0 if q else 60.0)
    a.circle_seconds = a.circle_seconds or (8.0 if q else 25.0)
    a.robot_seconds = a.robot_seconds or (8.0 if q else 25.0)
    a.robot_rates = a.robot_rates or ([1000.0] if q else [1000.0, 100.0])
    a.bag_seconds = a.bag_seconds or (10.0 if q else 60.0)
    a.bag_rates = a.bag_rates or ([1000.0, 250.0] if q else [1000.0, 500.0, 250.0, 100.0])
    a.soak_minutes = a.soak_minutes or (1.0 if q else 30.0)
    a.soak_window_seconds = a.soak_window_seconds or (5.0 if q else 20.0)
    chosen = [n for n in ("realtime", "circle", "robots", "bag", "soak") if getattr(a, n)]
    if not chosen:
        chosen = ["realtime", "circle", "robots", "bag"]

    print(machine_line(), flush=True)
    results = {"machine": machine_line(), "quick": q}
    reports = {"realtime": report_realtime, "circle": report_circle, "robots": report_robots,
               "bag": report_bag, "soak": report_soak}
    for name in chosen:
        t0 = time.monotonic()
        reports[name](a, results)
        print(f"  ({name}: {time.monotonic() - t0:.0f} s)", flush=True)
        if a.json:
            with open(a.json, "w") as f:
                json.dump(results, f, indent=1)
        if INTERRUPTED.is_set():
            break


if __name__ == "__main__":
    main()
