"""Process control of a benchmark phase (tools/benchmark.py): a launch on a private ROS master,
the simulator's /diagnostics, each node's CPU time (the kernel's per-process CPU clock,
clock_getcpuclockid, read to the nanosecond) and memory, a virtual X display for RViz.

A phase runs in another tree's environment, whose panda_sim need not have this module:
tools/benchmark.py loads it by path, so it imports of panda_sim only what that loads too
(``panda_sim.ros.processes``, ``panda_sim.model.interface_names``).
"""
import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from panda_sim.model.interface_names import DIAGNOSTICS
from panda_sim.ros.processes import stop_all, wait_master

#: the tree this module is in, and its benchmark script and clients
TREE = str(Path(__file__).resolve().parents[3])
TOOLS = os.path.join(TREE, "tools")
BENCH = os.path.join(TOOLS, "benchmark.py")
CLK = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")
#: a graph's children: SIGINT, 30 s for all, then SIGKILL
GRAPH_STOP = ((signal.SIGINT, 30.0), (signal.SIGKILL, 30.0))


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
            wait_master(self.env["ROS_MASTER_URI"], "/benchmark", timeout_s, self.launch)
        except RuntimeError as e:
            raise RuntimeError(f"{e} (log: {self.log.name})") from None
        import rospy
        rospy.init_node("benchmark", anonymous=True, disable_signals=True)

    def pids(self):
        return node_pids([p.pid for p in self.procs] + [os.getpid()])

    def stop(self):
        stop_all(list(reversed(self.procs)), GRAPH_STOP)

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
        self.sub = rospy.Subscriber(DIAGNOSTICS, DiagnosticArray, self._on)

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


def _tool_node_argv(script, ns, stats_path):
    """``tools/SCRIPT`` as a node named after it (in namespace ``ns``, writing ``stats_path``)."""
    name = os.path.splitext(script)[0]
    argv = [sys.executable, os.path.join(TOOLS, script), f"__name:={name}"]
    if ns:
        argv.append(f"__ns:=/{ns}")
    if stats_path:
        argv.append(f"_stats_path:={stats_path}")
    return argv


def client_argv(ns="", stats_path=""):
    return _tool_node_argv("bench_client.py", ns, stats_path)


def zero_client_argv(ns="", stats_path=""):
    return _tool_node_argv("bench_zero_client.py", ns, stats_path)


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


def sim_pid(graph, name="panda_simulator"):
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        pids = graph.pids()
        for key, pid in pids.items():
            if key.split("/")[-1] == name:
                return pid
        time.sleep(0.5)
    raise RuntimeError("no panda_simulator process")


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


def stop_procs(procs):
    stop_all(procs, GRAPH_STOP)
