"""``rosrun panda_sim plot_bag BAG --experiment NAME --out DIR``: the plot, CSV and table of an
experiment from a bag alone: a bag of ``reproduce`` or one recorded by a user, e.g. of the
main job (``make run``: the circle, ``--experiment path``) with the topic list of
docs/reproduce.md. No ROS master needed."""
import argparse
import os
import sys

from panda_sim.experiments.plan import NAMES, TIP_STATE


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bag")
    ap.add_argument("--experiment", required=True, choices=NAMES)
    ap.add_argument("--out", required=True, help="output folder")
    a = ap.parse_args(argv)
    from panda_sim.experiments import analysis, plots, report
    from panda_sim.ros.experiment_bags import read_runs
    runs = read_runs(a.bag, default_label=os.path.splitext(os.path.basename(a.bag))[0])
    if not runs or all(r.tip_t.size == 0 for r in runs):
        print(f"plot_bag: {a.bag} has no tip_state messages: record {TIP_STATE}",
              file=sys.stderr)
        return 2
    rep = analysis.analyze(a.experiment, runs)
    plots.write_png(rep, a.out)
    base = report.write(rep, a.out)
    print(report.markdown_table(rep))
    print(f"plot_bag: wrote {base}.png, .csv, .md, .json")
    return 0
