"""Robust analysis speed, paired in one run: nominal verification vs robust verification (8 vertices)
and one robust plan, on thesis paths; prints a table.

    python benchmarks/robust.py [--paths 2,3] [--grid 1000] [--repeat 5]

The two verifications alternate ``--repeat`` times (the host's speed drifts); the table gives their
medians and the median of the per-pair ratios. Issue 10's targets: ratio ≤ 3, one robust plan ≤ 5 s.
"""

from __future__ import annotations

import argparse
import statistics
import time

from pmsing import load_robot
from pmsing.analysis.verdict import verify_dynamics
from pmsing.path import load_path
from pmsing.path_dynamics import PathDynamics
from pmsing.uncertainty import load_uncertainty
from pmsing.uncertainty.robust_analysis import robust_plan
from pmsing.uncertainty.robust_sets import RobustPathDynamics


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paths", default="2,3")
    parser.add_argument("--grid", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    robot = load_robot("robots/planar_2rpr.urdf")
    uset = load_uncertainty("robots/uncertainty/example17.yaml")
    print(f"{'path':8s} {'nominal verify s':>17s} {'robust verify s':>16s} {'ratio':>6s} {'robust plan s':>14s} "
          f"{'reserve':>8s}  check")
    for number in args.paths.split(","):
        path = load_path(f"thesis:{number}")
        verify_dynamics(PathDynamics(robot, path), args.grid, reachability=False)  # warm-up
        nominal, robust = [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            verify_dynamics(PathDynamics(robot, path), args.grid, reachability=False)
            t1 = time.perf_counter()
            verify_dynamics(RobustPathDynamics(robot, path, uset), args.grid, reachability=False)
            t2 = time.perf_counter()
            nominal.append(t1 - t0)
            robust.append(t2 - t1)
        ratio = statistics.median(b / a for a, b in zip(nominal, robust))
        t2 = time.perf_counter()
        result = robust_plan(robot, path, uset, 2e-3, args.grid)
        plan = time.perf_counter() - t2
        ok = ratio <= 3.0 and plan <= 5.0
        print(f"thesis:{number:2s} {statistics.median(nominal):17.3f} {statistics.median(robust):16.3f} {ratio:6.2f} "
              f"{plan:14.2f} {result.reserve:8.3g}  {'ok' if ok else 'SLOW'}")


if __name__ == "__main__":
    main()
