"""The benchmark's printed report (tools/benchmark.py): each phase's lines for both trees, the
soak's, the method, the machine and the closing table
(:mod:`panda_sim.experiments.benchmark_table`).
Each ``report_NAME(a, trees, R, run)`` runs its phase through ``run(tree, label, phase, **kw)``
(the figures, or None when it failed), keeps them in ``R[label]`` and prints them.
"""
import contextlib
import os
import platform
import sys
import time

import numpy as np

from panda_sim.experiments import benchmark_table as table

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


MODE_NAMES = table.MODE_NAMES


def mode_note(f):
    """'' when every robot stayed IDLE/MOVE, else which modes were seen (a reflex, say)."""
    odd = [m for m in f["robot_modes"] if m not in (1, 2)]
    if not odd:
        return ""
    return " [robot modes seen: " + ", ".join(MODE_NAMES.get(m, str(m)) for m in f["robot_modes"]) + "]"


def fmt_ms(v):
    return "-" if v is None else f"{v:.3f}"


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


def machine_info():
    model = "?"
    with contextlib.suppress(OSError):
        with open("/proc/cpuinfo") as f:
            model = next((l.split(":", 1)[1].strip() for l in f if l.startswith("model name")), "?")
    return {"date": time.strftime("%Y-%m-%d %H:%M %Z"), "host": platform.node(),
            "nproc": os.cpu_count(), "cpu": model, "kernel": platform.release(),
            "python": platform.python_version(), "load": os.getloadavg()}


def report_step(a, trees, R, run):
    say("per-step and per-state CPU of the simulator (paused, ~step over a persistent service "
        "connection):")
    for label, tree in trees:
        r = run(tree, label, "step")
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


def report_realtime(a, trees, R, variant, run):
    name = variant if variant in ("rviz", "realistic") else "realtime"
    title = {"rviz": ", RViz open (Xvfb, software GL)",
             "realistic": ", no RViz, the realistic plant (this tree's default)"}
    say(f"real time, a plain 1 kHz client, {a.seconds:.0f} s{title.get(variant, ', no RViz')}:")
    for label, tree in trees:
        r = run(tree, label, "realtime", seconds=a.seconds, variant=variant)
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


def report_robots(a, trees, R, run):
    say(f"robots in one world, real time, 1 kHz, a plain client per robot, "
        f"{a.robot_seconds:.0f} s each:")
    for n in (1, 2, 4):
        for label, tree in trees:
            r = run(tree, label, "robots", seconds=a.robot_seconds, robots_n=n)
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


def report_circle(a, trees, R, run):
    say(f"the circle (path.launch, state and control at 1 kHz, lockstep, headless), "
        f"{a.circle_seconds:.0f} s:")
    for label, tree in trees:
        r = run(tree, label, "circle", seconds=a.circle_seconds)
        R[label]["circle"] = r
        if r is None:
            continue
        say(f"  [{label}] {f1(r['sim_s_per_wall_s'], '.3f')} simulated s per wall s; simulator "
            f"{100 * r['sim_cpu_share']:.0f} % of a core{modes_txt(r['modes'])}; "
            f"{stall_txt(r['stall'])}")


def report_inprocess(a, trees, R, run):
    say("the circle in-process, without ROS:")
    for label, tree in trees:
        r = run(tree, label, "inprocess", seconds=a.circle_seconds)
        R[label]["inprocess"] = r
        if r is None:
            continue
        if not r["available"]:
            say(f"  [{label}] n/a (the tree has no tools/bench_inprocess.py)")
        else:
            for profile, raw in (r.get("profiles") or {"thesis": r["raw"]}).items():
                say(f"  [{label}] {profile}: {f1(raw.get('sim_s_per_cpu_s'), '.2f')} simulated s "
                    f"per CPU s ({f1(raw.get('sim_s_per_wall_s'), '.2f')} per wall s); CPU per "
                    f"simulated ms: world step {f1(raw.get('world_step_us'), '.0f')} us, "
                    f"controller {f1(raw.get('controller_step_us'), '.0f')} us, rest "
                    f"{f1(raw.get('rest_us'), '.0f')} us")
            say(f"  [{label}] {stall_txt(r['stall'])}")


def report_bag(a, trees, R, run):
    results = R[trees[0][0]]
    a.say = say
    results["bag"] = {}
    say(f"load: simulator + controller node at 1 kHz + RViz (Xvfb) + rosbag record -a, "
        f"{a.bag_seconds:.0f} s per rate (this tree only):")
    for rate in a.bag_rates:
        r = run(trees[0][1], trees[0][0], "bag", seconds=a.bag_seconds, rate=rate)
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


def report_soak(a, trees, R, run):
    label, tree = trees[0]
    say(f"soak: {a.soak_minutes:g} min of simulated time, lockstep, state {a.rate:g} Hz, "
        f"a client holding the start pose (this tree only):")
    r = run(tree, label, "soak", seconds=a.soak_window_seconds,
                  soak_minutes=a.soak_minutes, rate=a.rate)
    if r is None:
        return
    R[label]["soak"] = r
    soak_lines(r)


REPORTS = {"step": report_step,
           "realtime": lambda a, t, R, run: report_realtime(a, t, R, "plain", run),
           "rviz": lambda a, t, R, run: report_realtime(a, t, R, "rviz", run),
           "realistic": lambda a, t, R, run: report_realtime(a, t, R, "realistic", run),
           "robots": report_robots, "circle": report_circle, "inprocess": report_inprocess,
           "bag": report_bag, "soak": report_soak}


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
