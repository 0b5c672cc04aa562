"""Robust analysis speed, paired in one run: nominal verification vs robust verification (8 vertices)
and one robust plan, on thesis paths; prints a table.

    python benchmarks/robust.py [--paths 2,3] [--grid 1000]
"""

from __future__ import annotations

import argparse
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
    args = parser.parse_args()
    robot = load_robot("robots/planar_2rpr.urdf")
    uset = load_uncertainty("robots/uncertainty/example17.yaml")
    print(f"{'path':8s} {'nominal verify s':>17s} {'robust verify s':>16s} {'ratio':>6s} {'robust plan s':>14s} {'reserve':>8s}")
    for number in args.paths.split(","):
        path = load_path(f"thesis:{number}")
        t0 = time.perf_counter()
        verify_dynamics(PathDynamics(robot, path), args.grid, reachability=False)
        t1 = time.perf_counter()
        verify_dynamics(RobustPathDynamics(robot, path, uset), args.grid, reachability=False)
        t2 = time.perf_counter()
        result = robust_plan(robot, path, uset, 2e-3, args.grid)
        t3 = time.perf_counter()
        print(f"thesis:{number:2s} {t1 - t0:17.2f} {t2 - t1:16.2f} {(t2 - t1) / (t1 - t0):6.1f} {t3 - t2:14.2f} "
              f"{result.reserve:8.3g}")


if __name__ == "__main__":
    main()
