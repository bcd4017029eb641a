"""Running a sweep: one task per arm (its draws, its plant file, every case of the spec on it),
the records as JSON lines, and the engines that run the tasks.

A record is one arm and one ``(experiment, controller)`` case: the arm's index, its seed (the
root seed and the arm's spawn key), its draws, the figures (:func:`~panda_sim.experiments.sweep_spec.figures_of`),
the notes of a failed run, the commit and the spec's digest, and where and how long it ran
(:data:`RUN_FIELDS`: host, worker PID, wall and CPU seconds: what differs between two runs of
the same sweep). A rerun into the same directory skips the records it has.

The engines: ``local``, a pool of spawned processes (one PyBullet world per arm at a time), and
``ray``, the same task as a Ray remote function on a running cluster (``address``) or on a
local Ray started with ``jobs`` CPUs. Both hand the finished arms back as they come; the
records are written by the calling process only.

No ROS.
"""
import json
import multiprocessing
import os
import socket
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

from panda_sim.experiments import sweep_spec

RECORDS = "records.jsonl"
PLANTS = "plants"
SPEC = "spec.json"
#: the source stamp (panda_sim.experiments.source_digest) of the tree the records ran on
SOURCE = "source.json"
#: fields of a record that say where and how long it ran, not what it found
RUN_FIELDS = ("host", "pid", "wall_s", "cpu_s")
#: fields of a figure that may differ in the last bits between machines: compare at this many
#: significant digits ("printed precision")
PRINTED_DIGITS = 6


class DelayedController:
    """A controller whose torques reach the arm ``states`` state periods late: it answers each
    state with what ``answer`` said ``states`` states before (nothing until then). What it
    does not answer (reset, restart_path, log) is ``answer``'s."""

    def __init__(self, answer, states):
        self.answer = answer
        self.queue = [None] * int(states)

    def __call__(self, snap):
        self.queue.append(self.answer(snap))
        return self.queue.pop(0)

    def __getattr__(self, name):
        return getattr(self.answer, name)


def plant_path(out_dir, arm):
    return os.path.join(out_dir, PLANTS, f"arm_{arm:04d}.json")


def write_plant_file(out_dir, arm, draws):
    path = plant_path(out_dir, arm)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(sweep_spec.plant_file_of(draws), f, indent=1, sort_keys=True)
    return path


def run_case(experiment, controller, plant_file, latency_states):
    """``run_experiment`` of one case on the arm of ``plant_file``: the figures dict."""
    from panda_sim.experiments import inprocess
    sim_values = dict(plant="realistic", plant_file=plant_file)
    if controller is None:
        return inprocess.run_experiment(experiment, sim_values=sim_values)
    if controller in sweep_spec.PROFILES and not latency_states:
        return inprocess.run_experiment(experiment, controller=controller,
                                        sim_values=sim_values)
    run = inprocess.plan.experiments(short=True, only=[experiment])[0].runs[0]
    if controller in sweep_spec.PROFILES:
        values = dict(inprocess.run_values(run)[1], profile=controller)

        def make(log):
            return inprocess.FeatureControllerAnswer(values, log)
    else:
        f = sweep_spec.resolve_controller(controller)

        def make(log):   # a class: a new controller for each run
            return inprocess.CallableAnswer(f() if isinstance(f, type) else f, log)
    return run_with_answer(experiment, make, latency_states, sim_values)


def run_with_answer(experiment, make, latency_states, sim_values):
    """``run_experiment`` with a controller answer built by ``make(log)`` and delayed by
    ``latency_states`` (:class:`DelayedController`)."""
    from panda_sim.experiments import inprocess

    answers, logs = [], []

    def controller(snap):
        if not answers:
            answers.append(DelayedController(make(logs[0] if logs else inprocess.RunLog()),
                                             latency_states))
        return answers[0](snap)

    def use_log(log):
        logs[:] = [log]

    def reset(snap):
        if answers:
            answers[0].reset(snap)

    def restart_path():
        if not answers:
            raise RuntimeError("restart_path before the controller's first state")
        answers[0].restart_path()

    controller.reset = reset
    controller.use_log = use_log
    controller.restart_path = restart_path
    return inprocess.run_experiment(experiment, controller=controller, sim_values=sim_values)


def run_arm(task):
    """One arm: every case of the task on its plant file. Returns the arm's records (dicts)."""
    records = []
    for experiment, controller in task["cases"]:
        w0, p0 = time.monotonic(), time.process_time()
        error = None
        try:
            out = run_case(experiment, controller, task["plant_file"],
                           task["draws"]["command_latency_states"])
            figures = sweep_spec.figures_of(experiment, out)
            failed = [n for n in out.get("notes", []) if n.startswith("run '")]
            error = "; ".join(failed) or None
        except (RuntimeError, ValueError) as e:
            figures, error = {f: None for f in sweep_spec.FIGURES[experiment]}, str(e)
        records.append(dict(arm=task["arm"], experiment=experiment, controller=controller,
                            seed=dict(root=task["root_seed"], spawn_key=[task["arm"]]),
                            draws=task["draws"], figures=figures, error=error,
                            commit=task["commit"], spec_digest=task["spec_digest"],
                            host=socket.gethostname(), pid=os.getpid(),
                            wall_s=time.monotonic() - w0, cpu_s=time.process_time() - p0))
    return records


def record_key(r):
    return (r["arm"], r["experiment"], r["controller"], r["spec_digest"])


def read_records(out_dir):
    path = os.path.join(out_dir, RECORDS)
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def tasks_to_run(spec, out_dir, commit, arms=None):
    """The tasks of ``spec``'s arms (all, or ``arms``) whose records ``out_dir`` lacks; each
    arm's plant file written."""
    have = {record_key(r) for r in read_records(out_dir)}
    tasks = []
    for arm in (range(spec.arms) if arms is None else arms):
        cases = [c for c in spec.cases() if (arm, c[0], c[1], spec.digest) not in have]
        if not cases:
            continue
        draws = sweep_spec.draw_arm(spec, arm)
        tasks.append(dict(arm=arm, cases=cases, draws=draws, root_seed=spec.root_seed,
                          plant_file=os.path.abspath(write_plant_file(out_dir, arm, draws)),
                          commit=commit, spec_digest=spec.digest))
    return tasks


class Progress:
    """Arms done, their rate and the time left, one line each time an arm finishes."""

    def __init__(self, total, stream=None, clock=time.monotonic):
        self.total, self.done = total, 0
        self.stream = stream or sys.stderr
        self.clock = clock
        self.t0 = clock()

    def arm_done(self, arm):
        self.done += 1
        elapsed = self.clock() - self.t0
        rate = self.done / elapsed if elapsed > 0 else float("inf")
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        self.stream.write(f"sweep: {self.done}/{self.total} arms (arm {arm}), "
                          f"{rate * 60:.1f} arms/min, {left / 60:.1f} min left\n")
        self.stream.flush()


def local_engine(tasks, jobs):
    """The tasks on a pool of ``jobs`` spawned processes; yields each arm's records."""
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        for fut in as_completed([pool.submit(run_arm, t) for t in tasks]):
            yield fut.result()


def ray_engine(tasks, jobs, address=None):
    """The tasks as Ray remote functions: on the cluster at ``address`` ("auto": the one this
    machine belongs to; HOST:PORT), or a local Ray with ``jobs`` CPUs."""
    import ray
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env = dict(env_vars=dict(PYTHONPATH=os.pathsep.join(
        [src] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])))
    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, runtime_env=env, log_to_driver=False)
        else:
            ray.init(num_cpus=jobs, runtime_env=env, log_to_driver=False,
                     include_dashboard=False)
    try:
        remote = ray.remote(num_cpus=1)(run_arm)
        pending = [remote.remote(t) for t in tasks]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            yield ray.get(ready[0])
    finally:
        if started:
            ray.shutdown()


ENGINES = dict(local=local_engine, ray=ray_engine)


def read_source(out_dir):
    """The source stamp the records in ``out_dir`` ran on, or None."""
    path = os.path.join(out_dir, SOURCE)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def _keep_source(out_dir, stamp):
    """Record ``stamp`` for ``out_dir``'s records; ValueError when the records there ran on
    another tree (their figures would mix two versions of the code)."""
    before = read_source(out_dir)
    if before is not None and read_records(out_dir) and before.get("digest") != stamp["digest"]:
        raise ValueError(f"the records in {out_dir} ran on another tree (commit "
                         f"{before.get('commit')}); sweep into a new --out")
    with open(os.path.join(out_dir, SOURCE), "w") as f:
        json.dump(stamp, f, indent=1, sort_keys=True)


def run_sweep(spec, out_dir, commit, engine="local", jobs=None, address=None, arms=None,
              stream=None, stamp=None):
    """Run ``spec``'s missing records into ``out_dir``. Returns the number of records written.
    ``stamp``: the tree's source stamp (``source_digest.source_stamp``), kept in
    :data:`SOURCE` for the report (refused when the records there ran on another tree)."""
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {sorted(ENGINES)}, got {engine!r}")
    os.makedirs(out_dir, exist_ok=True)
    if stamp is not None:
        _keep_source(out_dir, stamp)
    with open(os.path.join(out_dir, SPEC), "w") as f:
        json.dump(dict(spec.text, digest=spec.digest), f, indent=1, sort_keys=True)
    tasks = tasks_to_run(spec, out_dir, commit, arms)
    jobs = max(1, int(jobs or os.cpu_count() or 1))
    progress = Progress(len(tasks), stream)
    written = 0
    if not tasks:
        return 0
    results = (local_engine(tasks, jobs) if engine == "local"
               else ray_engine(tasks, jobs, address))
    with open(os.path.join(out_dir, RECORDS), "a") as f:
        for records in results:
            for r in records:
                f.write(json.dumps(r, sort_keys=True) + "\n")
            f.flush()
            written += len(records)
            progress.arm_done(records[0]["arm"] if records else -1)
    return written


def comparable(record):
    """A record without :data:`RUN_FIELDS`, its figures at :data:`PRINTED_DIGITS`."""
    r = {k: v for k, v in record.items() if k not in RUN_FIELDS}
    r["figures"] = {k: (None if v is None else float(f"{v:.{PRINTED_DIGITS}g}"))
                    for k, v in r["figures"].items()}
    return r
