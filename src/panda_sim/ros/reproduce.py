"""``rosrun panda_sim reproduce --out DIR [--only NAME ...] [--short]``: every experiment of the
thesis, headless, in lockstep (sim time), each recorded into a bag and computed from it alone.

It starts its own ROS master on a free localhost port (never a user's graph), then per
experiment: ``rosbag record`` of the experiment's topic list, and per run its launch file and
scenario driver (:mod:`panda_sim.ros.experiment_drivers`); then it reads the bag back
(:mod:`panda_sim.ros.experiment_bags`) and writes ``NAME.png/.csv/.md/.json`` and
``RESULTS.md`` into DIR (:mod:`panda_sim.experiments.report`). The master and the children
are :mod:`panda_sim.ros.processes`'s.
"""
import argparse
import os
import signal
import sys
import time

from panda_sim.experiments import plan
from panda_sim.ros import processes


class Progress:
    def __init__(self, stream=sys.stdout):
        self.stream = stream
        self.t0 = time.monotonic()
        self.prefix = ""

    def __call__(self, text):
        self.stream.write(f"[reproduce {time.monotonic() - self.t0:6.0f} s] {self.prefix}{text}\n")
        self.stream.flush()


class Processes:
    """Child processes in their own sessions, stopped with SIGINT, then harder."""

    def __init__(self, env, log_dir):
        self.env, self.log_dir = env, log_dir
        os.makedirs(log_dir, exist_ok=True)

    def start(self, args, log_name):
        log = open(os.path.join(self.log_dir, log_name), "w")
        return processes.start(args, env=self.env, log=log)

    stop = staticmethod(processes.stop)


def _wait_subscribed(master, node, topic, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        _, subs, _ = master.getSystemState()
        if any(t == topic and node in nodes for t, nodes in subs):
            return
        time.sleep(0.2)
    raise RuntimeError(f"{node} did not subscribe {topic}")


def run_experiment(exp, out_dir, procs, master, progress):
    """Record one experiment's bag; return (bag path, [(run, reason)] not run,
    [(run, error)] failed)."""
    import rospy
    from panda_sim.ros.experiment_bags import wait_for_closed_bag
    from panda_sim.ros.experiment_drivers import DRIVERS, STOP, RunContext
    bag_dir = os.path.join(out_dir, "bags")
    os.makedirs(bag_dir, exist_ok=True)
    bag = os.path.join(bag_dir, exp.name + ".bag")
    skipped, failed = [], []
    try:
        master.deleteParam("/use_sim_time")  # the recorder stamps the bag in wall time
    except Exception:  # noqa: BLE001 - not set
        pass
    recorder_name = f"reproduce_record_{exp.name}"
    rec = procs.start(["rosbag", "record", "-O", bag, f"__name:={recorder_name}",
                       *exp.topics], f"{exp.name}_record.log")
    try:
        _wait_subscribed(master, "/" + recorder_name, plan.RUN_MARKER)
        for i, run in enumerate(exp.runs):
            progress(f"run {i + 1}/{len(exp.runs)} '{run.label}': starting {run.launch}")
            for ns in ("/panda_controller", "/panda_simulator"):
                try:
                    master.deleteParam(ns)
                except Exception:  # noqa: BLE001 - not set
                    pass
            args = [f"{k}:={v}" for k, v in run.args.items()]
            launch = procs.start(["roslaunch", "--wait", "panda_sim", run.launch, *args],
                                 f"{exp.name}_{i}.log")
            ctx = RunContext(progress=lambda text: progress(text))
            try:
                ctx.wait_ready(controller=run.launch != "sim.launch")
                ctx.mark("start", label=run.label, launch=run.launch, args=run.args,
                         scenario=run.scenario, note=run.note)
                time.sleep(0.3)
                DRIVERS[run.scenario](ctx, run.params, run.label)
            except (RuntimeError, rospy.ROSException, rospy.ServiceException) as e:
                # one run failing (e.g. a reflex stops the arm before a path starts) must not
                # lose the others: it is listed as failed, its data stays in the bag
                progress(f"run {i + 1}/{len(exp.runs)} '{run.label}' FAILED: {e}")
                failed.append((run, str(e)))
            finally:
                Processes.stop(launch)  # first: nothing of this run after its end marker
                ctx.mark("end", label=run.label)
                time.sleep(0.5)
                ctx.close()
                if rospy.is_shutdown() or STOP.is_set():
                    raise SystemExit(130)
    finally:
        Processes.stop(rec)
        wait_for_closed_bag(bag)
    return bag, skipped, failed


def analyze_bag(name, bag, out_dir, skipped=(), failed=()):
    from panda_sim.experiments import report
    from panda_sim.ros.experiment_bags import read_runs
    rep = report.analyze(name, read_runs(bag, default_label=name))
    for run, reason in skipped:
        report.not_available_row(rep, run.label, reason)
    for run, error in failed:
        rep.notes.append(f"run '{run.label}' failed: {error}")
    report.write(rep, out_dir)
    return rep


def _write_results(reports, out_dir, progress, short):
    from panda_sim.experiments.report import results_markdown
    header = (f"`reproduce{' --short' if short else ''}`, {time.strftime('%Y-%m-%d %H:%M')}"
              f" on {os.uname().nodename} ({os.cpu_count()} cores)."
              " Every figure is computed from the experiment's bag (bags/NAME.bag) alone.")
    with open(os.path.join(out_dir, "RESULTS.md"), "w") as f:
        f.write(results_markdown(reports, header))
    progress(f"wrote {os.path.join(out_dir, 'RESULTS.md')}")


def _analyze_only(exps, out_dir, progress, short):
    reports = []
    for exp in exps:
        bag = os.path.join(out_dir, "bags", exp.name + ".bag")
        if not os.path.exists(bag):
            progress(f"{exp.name}: no {bag}, skipped")
            continue
        reports.append(analyze_bag(exp.name, bag, out_dir))
        progress(f"{exp.name}: analysed {bag}")
    _write_results(reports, out_dir, progress, short)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="output folder (plots, CSV, tables, bags)")
    ap.add_argument("--only", nargs="+", metavar="NAME", choices=plan.NAMES,
                    help=f"only these experiments ({', '.join(plan.NAMES)})")
    ap.add_argument("--short", action="store_true", help="a few seconds each (the tests)")
    ap.add_argument("--analyze-only", action="store_true",
                    help="no runs: recompute every output from the bags already in DIR/bags")
    a = ap.parse_args(argv)
    out_dir = os.path.abspath(a.out)
    os.makedirs(out_dir, exist_ok=True)
    exps = plan.experiments(short=a.short, only=a.only)
    progress = Progress()
    if a.analyze_only:
        return _analyze_only(exps, out_dir, progress, a.short)
    port = processes.free_port()
    uri = f"http://localhost:{port}"
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOSTNAME="localhost",
               OPENBLAS_NUM_THREADS="1")
    env.pop("ROS_IP", None)
    os.environ.update(ROS_MASTER_URI=uri, ROS_HOSTNAME="localhost")
    os.environ.pop("ROS_IP", None)
    procs = Processes(env, os.path.join(out_dir, "logs"))
    from panda_sim.ros.experiment_drivers import STOP

    def on_signal(signum, _frame):
        progress(f"signal {signum}: stopping after cleaning up")
        STOP.set()
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    progress(f"{len(exps)} experiment(s), master {uri}, out {out_dir}")
    core = procs.start(["roscore", "-p", str(port)], "roscore.log")
    reports = []
    try:
        master = processes.wait_master(uri, "/reproduce", 30.0, core)
        import rospy
        rospy.init_node("reproduce", anonymous=False, disable_signals=True)
        for k, exp in enumerate(exps):
            if STOP.is_set():
                raise SystemExit(130)
            progress.prefix = f"{k + 1}/{len(exps)} {exp.name}: "
            t = time.monotonic()
            bag, skipped, failed = run_experiment(exp, out_dir, procs, master, progress)
            progress("analysing the bag")
            reports.append(analyze_bag(exp.name, bag, out_dir, skipped, failed))
            progress(f"done in {time.monotonic() - t:.0f} s -> {exp.name}.png/.csv/.md")
        progress.prefix = ""
        _write_results(reports, out_dir, progress, a.short)
    finally:
        try:
            import rospy
            rospy.signal_shutdown("reproduce finished")
        except Exception:  # noqa: BLE001
            pass
        Processes.stop(core)
    return 0
