#!/usr/bin/env python3
"""Exit 1 while a committed run is stale: the tree no longer gives its figures.

    python3 tools/check_fresh.py        # make check-fresh

Each committed run (panda_sim.experiments.results_docs.COMMITTED_RUNS: reproduce's
docs/results/run.json, the benchmark's docs/benchmark_result.json, the robustness sweep's
docs/robustness/summary.json) recorded a digest of what
its figures depend on (panda_sim.experiments.source_digest); a run is stale when a file of it
changed, was added or removed since (each is named), or when it recorded no digest.
"""
import os
import sys

from panda_sim.experiments import results_docs as rd

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    stale = rd.stale_runs(ROOT)
    for name, why in stale.items():
        print(f"{name}: {why}")
    if stale:
        print("rerun them at the final commit (make results; make sweep; make bench, then "
              "copy its result.json and RESULT.md into docs/)")
        return 1
    print(f"fresh: {', '.join(rd.COMMITTED_RUNS)} give the tree's figures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
