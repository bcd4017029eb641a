"""``rosrun panda_sim reproduce --out DIR [--only NAME ...] [--short]``: every experiment of the
thesis, headless, in lockstep (sim time), each recorded into a bag and computed from it alone.

It starts its own ROS master on a free localhost port (never a user's graph), then per
experiment: ``rosbag record`` of the experiment's topic list, and per run its launch file and
scenario driver (:mod:`panda_sim.ros.experiment_drivers`); then it reads the bag back
(:mod:`panda_sim.ros.experiment_bags`), computes its figures
(:mod:`panda_sim.experiments.analysis`) and writes ``NAME.png`` (:mod:`~panda_sim.experiments.plots`),
``NAME.csv/.md/.json`` and ``RESULTS.md`` (:mod:`~panda_sim.experiments.report`) into DIR. The
master and the children are :mod:`panda_sim.ros.processes`'s.
"""
import argparse
import json
import os
import signal
import sys
import time

from panda_sim.experiments import plan, source_digest
from panda_sim.model import interface_names as names
from panda_sim.ros import processes

#: The repository root (this file is ROOT/src/panda_sim/ros/reproduce.py).
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))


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
            for ns in ("/" + names.CONTROLLER_NODE, "/" + names.SIMULATOR_NODE):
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


def analyze_bag(name, bag, out_dir, skipped=(), failed=(), plan_runs=()):
    from panda_sim.experiments import analysis, plots, report
    from panda_sim.ros.experiment_bags import read_runs
    rep = analysis.analyze(name, read_runs(bag, default_label=name))
    rep.runs = [dict(label=r.label, launch=r.launch, args=r.args, scenario=r.scenario,
                     params=r.params) for r in plan_runs]
    for run, reason in skipped:
        report.not_available_row(rep, run.label, reason)
    for run, error in failed:
        rep.notes.append(f"run '{run.label}' failed: {error}")
    plots.write_png(rep, out_dir)
    report.write(rep, out_dir)
    return rep


def _cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def run_meta(argv, started_s):
    """What RESULTS.md's header says: the command, the commit, the machine, the dates; and
    the stamp of what its figures depend on (:mod:`panda_sim.experiments.source_digest`)."""
    stamp = source_digest.source_stamp(ROOT)
    return dict(command="reproduce " + " ".join(argv), commit=stamp["commit"],
                clean=stamp["clean"], **{source_digest.STAMP_KEY: stamp},
                machine=os.uname().nodename, cpus=os.cpu_count(), cpu_model=_cpu_model(),
                started_utc=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(started_s)),
                finished_utc=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                experiments=[])


def _write_results(reports, out_dir, meta, progress, finished=True):
    """RESULTS.md and run.json (``finished``: the run ends now; False: the bags' own run)."""
    from panda_sim.experiments.results_docs import results_header
    from panda_sim.experiments.report import results_markdown
    if finished:
        meta = dict(meta, finished_utc=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    with open(os.path.join(out_dir, "RESULTS.md"), "w") as f:
        f.write(results_markdown(reports, results_header(meta)))
    with open(os.path.join(out_dir, "run.json"), "w") as f:
        json.dump(meta, f, indent=1)
    progress(f"wrote {os.path.join(out_dir, 'RESULTS.md')}")


def _analyze_only(exps, out_dir, progress, argv):
    reports = []
    meta = run_meta(argv, time.time())
    old = os.path.join(out_dir, "run.json")
    if os.path.exists(old):  # the run's own header: its commit, machine and dates
        with open(old) as f:
            meta = json.load(f)
    for exp in exps:
        bag = os.path.join(out_dir, "bags", exp.name + ".bag")
        if not os.path.exists(bag):
            progress(f"{exp.name}: no {bag}, skipped")
            continue
        reports.append(analyze_bag(exp.name, bag, out_dir, plan_runs=exp.runs))
        progress(f"{exp.name}: analysed {bag}")
    _write_results(reports, out_dir, meta, progress, finished=False)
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
    exps = plan.experiments(short=a.short, only=a.only, run_order=True)
    progress = Progress()
    argv = sys.argv[1:] if argv is None else list(argv)
    if a.analyze_only:
        return _analyze_only(exps, out_dir, progress, argv)
    meta = run_meta(argv, time.time())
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
            reports.append(analyze_bag(exp.name, bag, out_dir, skipped, failed, exp.runs))
            meta["experiments"].append(dict(name=exp.name, wall_s=time.monotonic() - t,
                                            runs=len(exp.runs), failed=len(failed)))
            progress(f"done in {time.monotonic() - t:.0f} s -> {exp.name}.png/.csv/.md")
            # after each experiment: an interrupted run still leaves the finished ones
            _write_results(reports, out_dir, meta, progress)
        progress.prefix = ""
    finally:
        try:
            import rospy
            rospy.signal_shutdown("reproduce finished")
        except Exception:  # noqa: BLE001
            pass
        Processes.stop(core)
    return 0
