#!/usr/bin/env python3
"""Rewrite the docs' figures from one reproduce run's JSON (panda_sim.experiments.results_docs).

    python3 tools/render_results.py --from out/reproduce   # take that run: copy its JSON and
                                                           # plots into docs/, then render
    python3 tools/render_results.py                        # render from docs/results/*.json
    python3 tools/render_results.py --check                # exit 1 naming the stale docs

Rendered: docs/RESULTS.md and the marked blocks (<!-- NAME:begin --> ... <!-- NAME:end -->)
of README.md, docs/reproduce.md, docs/tuned_profile.md and docs/plants.md, each stamped with
its run (commit, plants and their arms, profiles) and, when the tree no longer gives the run's
figures, "stale since COMMIT: N files changed (...)": render again after any change to what a
run depends on (seconds; no rerun), and rerun the runs to clear it (make check-fresh).
"""
import argparse
import os
import shutil
import sys

from panda_sim.experiments import plan
from panda_sim.experiments import results_docs as rd

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def take_run(src):
    """Copy run.json, NAME.json and NAME.png of the run in ``src`` into docs/."""
    results = os.path.join(ROOT, rd.RESULTS_DIR)
    os.makedirs(results, exist_ok=True)
    if not os.path.exists(os.path.join(src, "run.json")):
        raise SystemExit(f"{src}: no run.json (not a reproduce output folder)")
    for old in os.listdir(results):  # nothing of an older run stays
        if old.endswith(".json"):
            os.remove(os.path.join(results, old))
    shutil.copy(os.path.join(src, "run.json"), results)
    for name in plan.NAMES:
        if os.path.exists(os.path.join(src, name + ".json")):
            shutil.copy(os.path.join(src, name + ".json"), results)
            png = os.path.join(src, name + ".png")
            if os.path.exists(png):
                shutil.copy(png, os.path.join(ROOT, rd.IMAGE_DIR, f"reproduce_{name}.png"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--from", dest="src", help="a reproduce output folder to take first")
    ap.add_argument("--check", action="store_true", help="change nothing: list stale docs")
    a = ap.parse_args(argv)
    if a.check:
        stale = rd.stale_docs(ROOT)
        for rel in stale:
            print(f"stale: {rel} differs from {rd.RESULTS_DIR}/*.json and the tree's stamps "
                  f"(python3 tools/render_results.py)")
        return 1 if stale else 0
    if a.src:
        take_run(os.path.abspath(a.src))
    for rel, text in rd.rendered(ROOT).items():
        with open(os.path.join(ROOT, rel), "w") as f:
            f.write(text)
        print(f"wrote {rel}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
