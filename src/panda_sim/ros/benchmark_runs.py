"""Running the benchmark (tools/benchmark.py): the trees (this one, and a baseline worktree set up
with its own tools/setup.sh), each phase in its own process in its tree's environment, and the
run that prints the report (:mod:`panda_sim.experiments.benchmark.report`) and writes RESULT.md
and result.json.
"""
import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

from panda_sim.experiments import source_digest
from panda_sim.experiments.benchmark.report import METHOD, REPORTS, machine_info, print_table, say
from panda_sim.ros.benchmark_graph import BENCH, TREE as ROOT
from panda_sim.ros.benchmark_phases import PLANT
from panda_sim.ros.processes import free_port

#: What the run calls beyond the package (its stamp hashes them too): this script, its
#: clients, and RViz's configuration (the rviz window).
#: Phases of this tree only (the baseline has nothing to compare).
THIS_TREE_ONLY = ("realistic", "bag", "soak")
BENCHMARK_TOOLS = ("tools/benchmark.py", "tools/bench_client.py", "tools/bench_zero_client.py",
                   "tools/bench_inprocess.py", "rviz")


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
        say(f"baseline: git worktree add --detach {shown_path(tree)} {a.baseline_commit}")
        os.makedirs(os.path.dirname(tree), exist_ok=True)
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", tree,
                        a.baseline_commit], check=True, stdout=subprocess.DEVNULL)
    if not a.baseline or not os.path.exists(os.path.join(tree, ".ws", "devel", "setup.bash")):
        say(f"baseline: bash {shown_path(tree)}/tools/setup.sh")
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


def shown_path(path):
    """``path`` as the printout shows it: relative to this tree when inside it, ``~/...`` under
    the home folder (no machine's absolute paths in a committed printout)."""
    if not isinstance(path, str) or not os.path.isabs(path):
        return path
    if os.path.commonpath([path, ROOT]) == ROOT:
        return os.path.relpath(path, ROOT)
    home = os.path.expanduser("~")
    return "~" + path[len(home):] if os.path.commonpath([path, home]) == home else path


def run_benchmark(a, chosen, with_baseline):
    """The run of tools/benchmark.py's ``chosen`` phases (``a``: its arguments), this tree and,
    ``with_baseline``, the baseline: prints the report and writes a.out/RESULT.md and
    a.out/result.json (rewritten after each phase)."""
    a.robot_seconds = a.robot_seconds or min(15.0, a.seconds)
    a.circle_seconds = a.circle_seconds or min(20.0, a.seconds)
    a.out = os.path.abspath(a.out)
    os.makedirs(os.path.join(a.out, "logs"), exist_ok=True)
    a.say = say
    info = machine_info()
    trees = [("this", ROOT)]
    base_head = ""
    if with_baseline:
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

    def run(tree, label, name, **kw):
        return run_phase(a, tree, label, name, **kw)
    t_start = time.monotonic()
    for name in chosen:
        t0 = time.monotonic()
        REPORTS[name](a, trees if name not in THIS_TREE_ONLY else trees[:1], R, run)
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
