"""The benchmark's phases (tools/benchmark.py; the figures each measures: its docstring and
docs/benchmark.md). Each runs in its own process, in its tree's environment, with its own ROS
master; tools/benchmark.py loads this module and what it imports of panda_sim by path, since
that tree's panda_sim need not have them.
"""
import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from panda_sim.experiments.benchmark.figures import client_figures, rtf_of, window_figures
from panda_sim.model.interface_names import PAUSE, SIMULATOR_NODE, STEP, private
from panda_sim.ros.benchmark_graph import (Diagnostics, Graph, ProcessClock, measure, modes_seen,
                                           rows_between, rss_bytes, sim_pid, start_xvfb,
                                           stop_procs, client_argv, zero_client_argv)
from panda_sim.ros.benchmark_probes import PoseLatencyProbe, StallProbe
from panda_sim.ros.processes import signal_group

#: as the rostests: on a loaded machine a client can take longer than the default 50 ms to
#: answer, and the simulator would step on without it; 0.5 s keeps the loop a true lockstep
LOCKSTEP_TIMEOUT = "lockstep_timeout_s:=0.5"


#: The arm both trees simulate: the identified Panda, the baseline's only arm.
PLANT = "identified"
#: This tree's default plant, benchmarked in its own rows (the realistic phase).
DEFAULT_PLANT = "realistic"




STATE_TOPICS = ("/panda_simulator/custom_franka_state_controller/robot_state",
                "/panda_simulator/custom_franka_state_controller/tip_state",
                "/panda_simulator/custom_franka_state_controller/joint_states",
                "/joint_states")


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
    """A launch file of n robots in one world (as launch/two_robots.launch: robot_state_publisher
    on each robot's tf_joint_states), 1 m apart."""
    robots = ", ".join(f"{{name: robot{i + 1}, base_position: [{float(i % 2)}, {float(i // 2)}, 0.0]}}"
                       for i in range(n))
    groups = "".join(f"""
  <group ns="robot{i + 1}">
    <param name="robot_description" command="$(find panda_sim)/scripts/panda_urdf --prefix robot{i + 1}/"/>
    <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
      <remap from="joint_states" to="tf_joint_states"/>
      <param name="publish_frequency" value="1000.0"/>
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
            signal_group(rec, signal.SIGINT)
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


def phase_step(a):
    import rospy
    import rosservice
    from std_srvs.srv import Trigger
    with Graph(a.port, with_plant(a, ["panda_sim", "sim.launch", "lockstep:=false",
                                      "start_paused:=true"])) as g:
        rospy.wait_for_service(private(SIMULATOR_NODE, STEP), timeout=120)
        step_cls = rosservice.get_service_class_by_name(private(SIMULATOR_NODE, STEP))
        clock = ProcessClock(sim_pid(g))
        received = {t: 0 for t in STATE_TOPICS}

        def counter(topic):
            def cb(_msg):
                received[topic] += 1
            return cb
        subs = [rospy.Subscriber(t, rospy.AnyMsg, counter(t), queue_size=10, tcp_nodelay=True)
                for t in STATE_TOPICS]
        step = rospy.ServiceProxy(private(SIMULATOR_NODE, STEP), step_cls, persistent=True)
        pause = rospy.ServiceProxy(private(SIMULATOR_NODE, PAUSE), Trigger, persistent=True)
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


#: the control profiles the in-process circle is timed with (a tree whose tool has no
#: ``--profile`` runs its default, the thesis gains, once)
INPROCESS_PROFILES = ("thesis", "tuned")


def _bench_inprocess(tool, seconds, profile=None):
    argv = [sys.executable, tool, "--seconds", str(seconds)]
    if profile is not None:
        argv += ["--profile", profile]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=600 + 10 * seconds)
    if proc.returncode != 0:
        raise RuntimeError(f"{tool} failed: {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def phase_inprocess(a):
    tool = os.path.join(a.tree, "tools", "bench_inprocess.py")
    if not os.path.exists(tool):
        return {"available": False}
    with open(tool) as f:
        profiles = INPROCESS_PROFILES if "--profile" in f.read() else (None,)
    probe = StallProbe()
    runs = {p or "thesis": _bench_inprocess(tool, a.seconds, p) for p in profiles}
    stall = probe.stop()
    out = runs["thesis"]
    return {"available": True, "sim_s_per_wall_s": out.get("sim_s_per_wall_s"), "raw": out,
            "profiles": runs, "stall": stall}


PHASES = {"step": phase_step, "realtime": phase_realtime, "robots": phase_robots,
          "circle": phase_circle, "inprocess": phase_inprocess, "bag": phase_bag,
          "soak": phase_soak}
