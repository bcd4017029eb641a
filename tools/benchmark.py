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
import importlib.util
import json
import os
import signal
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BASELINE_COMMIT = "5d682ee"
DEFAULT_PHASES = ("step", "realtime", "rviz", "realistic", "robots", "circle", "inprocess")
ALL_PHASES = DEFAULT_PHASES + ("bag", "soak")
#: what a phase process (and the stall probe) runs of this tree, in import order. It runs in
#: its tree's environment, the baseline's too, whose panda_sim need not have these modules:
#: they are loaded by path under their own names, and import of panda_sim only each other.
PHASE_MODULES = ("model.interface_names", "ros.processes", "experiments.benchmark.figures",
                 "ros.benchmark_graph", "ros.benchmark_probes", "ros.benchmark_phases")


def load_tree_modules(names):
    """This tree's ``panda_sim.NAME`` modules, by path, into sys.modules (the last one)."""
    for name in names:
        full = "panda_sim." + name
        path = os.path.join(ROOT, "src", "panda_sim", *name.split(".")) + ".py"
        spec = importlib.util.spec_from_file_location(full, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[full] = module
        spec.loader.exec_module(module)
    return module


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
    parser.add_argument("--phase", choices=("bag", "circle", "inprocess", "realtime", "robots",
                                            "soak", "step"), help=argparse.SUPPRESS)
    parser.add_argument("--tree", default=ROOT, help=argparse.SUPPRESS)
    parser.add_argument("--port", type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--variant", default="", help=argparse.SUPPRESS)
    parser.add_argument("--robots-n", dest="robots_n", type=int, default=1, help=argparse.SUPPRESS)
    parser.add_argument("--stall-probe", default=None, help=argparse.SUPPRESS)
    a = parser.parse_args()
    if a.stall_probe:
        probes = load_tree_modules(PHASE_MODULES[:5])
        probes.stall_probe_main(a.stall_probe)
        return
    # a shell starts background jobs with SIGINT ignored: take it (and SIGTERM) back
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    if a.phase:
        if a.phase == "robots":
            a.robots = a.robots_n
        phases = load_tree_modules(PHASE_MODULES)
        print(json.dumps(phases.PHASES[a.phase](a)))
        return

    chosen = [p.strip() for p in a.only.split(",") if p.strip()]
    bad = [p for p in chosen if p not in ALL_PHASES]
    if bad:
        parser.error(f"unknown phase(s) {bad}; choose from {list(ALL_PHASES)}")
    from panda_sim.ros.benchmark_runs import run_benchmark
    run_benchmark(a, chosen, not a.no_baseline and any(p in chosen for p in DEFAULT_PHASES))


if __name__ == "__main__":
    main()
