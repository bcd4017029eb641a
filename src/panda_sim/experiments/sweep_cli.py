"""``rosrun panda_sim sweep``: run a sweep, report it, replay one of its arms.

    sweep run SPEC.yaml --out DIR [--arms N] [--engine local|ray] [--jobs K] [--address ADDR]
    sweep report DIR [--doc docs/robustness.md]
    sweep replay DIR ARM [--print] [roslaunch args ...]

``run`` and ``report`` need no ROS; ``replay`` starts ``roslaunch panda_sim sim.launch`` with
the arm's plant file (``plant_file:=DIR/plants/arm_NNNN.json``), so a controller and RViz can
be started against it as against any simulator.
"""
import argparse
import os
import sys

from panda_sim.experiments import source_digest, sweep_report, sweep_run, sweep_spec

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
#: what a sweep depends on besides source_digest.SOURCE_PATHS: the specs
SWEEP_TOOLS = ("sweeps",)


def source_stamp(root=ROOT):
    """The tree's source stamp (what the sweep's figures depend on, the spec files included)
    and its commit as the records name it (``+dirty`` when tracked files differ from it,
    ``unknown`` outside a git checkout)."""
    stamp = source_digest.source_stamp(root, tools=SWEEP_TOOLS)
    commit = stamp["commit"] or "unknown"
    return stamp, commit + ("" if stamp["clean"] or not stamp["commit"] else "+dirty")


def replay_command(sweep_dir, arm, extra=()):
    path = os.path.abspath(sweep_run.plant_path(sweep_dir, arm))
    if not os.path.exists(path):
        raise ValueError(f"no plant file for arm {arm} in {sweep_dir} ({path})")
    return ["roslaunch", "panda_sim", "sim.launch", f"plant_file:={path}", *extra]


def parser():
    p = argparse.ArgumentParser(prog="sweep", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a spec's arms (skips the records DIR has)")
    r.add_argument("spec")
    r.add_argument("--out", required=True)
    r.add_argument("--arms", type=int, help="number of arms (default: the spec's)")
    r.add_argument("--engine", choices=sorted(sweep_run.ENGINES), default="local")
    r.add_argument("--jobs", type=int, help="worker processes / local Ray CPUs (default: all cores)")
    r.add_argument("--address", help="Ray: 'auto' or HOST:PORT of a running cluster")
    r.add_argument("--no-report", action="store_true", help="records only")
    rep = sub.add_parser("report", help="median, spread, worst arm, targets, plots")
    rep.add_argument("dir")
    rep.add_argument("--doc", help="also write this Markdown (docs/robustness.md)")
    rp = sub.add_parser("replay", help="the ROS simulator on one arm's plant file")
    rp.add_argument("dir")
    rp.add_argument("arm", type=int)
    rp.add_argument("--print", action="store_true", help="print the command, start nothing")
    rp.epilog = "more args (NAME:=VALUE) go to roslaunch as they are"
    return p


def main(argv=None):
    p = parser()
    args, extra = p.parse_known_args(argv)
    if extra and (args.command != "replay" or any(":=" not in a for a in extra)):
        p.error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        if args.command == "run":
            if args.address and args.engine != "ray":
                raise ValueError("--address is for --engine ray")
            spec = sweep_spec.load_spec(args.spec, arms=args.arms)
            stamp, commit = source_stamp()
            n = sweep_run.run_sweep(spec, args.out, commit, engine=args.engine,
                                    jobs=args.jobs, address=args.address, stamp=stamp)
            print(f"sweep: {n} new records in {os.path.join(args.out, sweep_run.RECORDS)}")
            if not args.no_report:
                sweep_report.write_report(args.out)
                print(f"sweep: report in {os.path.join(args.out, 'report.md')}")
        elif args.command == "report":
            text = sweep_report.write_report(args.dir, doc=args.doc)
            print(text)
        else:
            cmd = replay_command(args.dir, args.arm, extra)
            print(" ".join(cmd))
            if not args.print:
                os.execvp(cmd[0], cmd)
    except (OSError, ValueError) as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 2
    return 0
