#!/usr/bin/env python3
"""Per-call cost of workspace enforcement (the virtual wall) and of goal clamping.

Usage (from the repository root)::

    .venv/bin/python tools/bench_workspace.py [--calls N]

Prints microseconds per call of ``WorkspaceGuard.correct_wrench`` for each region type,
deep inside (the fast path), in the braking zone near the boundary, and beyond it, plus
the cost of ``clamp`` (done once per new goal, not per control cycle).  At 1 kHz one
control cycle has 1000 us.
"""
import argparse
import os
import sys
import timeit

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from panda_sim.features.workspace import WorkspaceGuard  # noqa: E402
from panda_sim.features.workspace_regions import (  # noqa: E402
    BoxRegion,
    CylinderRegion,
    PolytopeRegion,
    SphereRegion,
    UnionRegion,
)


def regions():
    """(name, region, deep point, near point, beyond point) for each region type."""
    cube_A = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    octa_A = [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    l_shape = UnionRegion([BoxRegion([0, 0, 0], [1, 0.2, 0.2]), BoxRegion([0.8, 0, 0], [1, 1, 0.2])])
    return [
        ("sphere (thesis)", SphereRegion([0.3, 0.0, 0.5], 0.5), [0.3, 0, 0.5], [0.79, 0, 0.5], [0.81, 0, 0.5]),
        ("box", BoxRegion([0, 0, 0], [1, 1, 1]), [0.5, 0.5, 0.5], [0.99, 0.5, 0.5], [1.01, 0.5, 0.5]),
        ("cylinder", CylinderRegion([0, 0, 0.5], 0.3, 0.6), [0, 0, 0.5], [0.29, 0, 0.5], [0.31, 0, 0.5]),
        ("polytope, 6 faces", PolytopeRegion(cube_A, [1] * 6), [0, 0, 0], [0.99, 0, 0], [1.01, 0, 0]),
        ("polytope, 8 faces", PolytopeRegion(octa_A, [1] * 8), [0, 0, 0], [0.33, 0.33, 0.33], [0.34, 0.34, 0.34]),
        ("union of 2 boxes (L)", l_shape, [0.5, 0.1, 0.1], [0.5, 0.19, 0.1], [0.5, 0.21, 0.1]),
    ]


def per_call_us(fn, calls):
    timer = timeit.Timer(fn)
    best = min(timer.repeat(repeat=5, number=calls))
    return best / calls * 1e6


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--calls", type=int, default=20000, help="calls per timing run (best of 5)")
    args = parser.parse_args()

    velocity = np.array([0.3, 0.0, 0.0])
    wrench = np.array([10.0, 2.0, -1.0, 0.1, 0.2, 0.3])
    print(f"correct_wrench, us per call (best of 5 x {args.calls}); numpy inputs")
    print(f"{'region':24s} {'deep inside':>12s} {'near (brake)':>13s} {'beyond':>9s} {'clamp':>9s}")
    for name, region, deep, near, beyond in regions():
        guard = WorkspaceGuard(region)
        deep, near, beyond = (np.array(p, dtype=float) for p in (deep, near, beyond))
        far = 2.0 * beyond - deep
        row = [
            per_call_us(lambda: guard.correct_wrench(deep, velocity, wrench), args.calls),
            per_call_us(lambda: guard.correct_wrench(near, velocity, wrench), args.calls),
            per_call_us(lambda: guard.correct_wrench(beyond, velocity, wrench), args.calls),
            per_call_us(lambda: region.clamp(far), max(1, args.calls // 10)),
        ]
        print(f"{name:24s} {row[0]:12.2f} {row[1]:13.2f} {row[2]:9.2f} {row[3]:9.2f}")


if __name__ == "__main__":
    main()
