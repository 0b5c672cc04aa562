#!/usr/bin/env python3
"""Time the verification per thesis path and for the Stewart path through its singular pose.

Columns: model sampling (path dynamics at every node, singular positions, feasible-set rows),
the reachability verdict (controllable sets, N = 1000 grid points), the full 13-step analysis
(model sampling included) — the median of ``--repeat`` runs.

    python benchmarks/verify.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import time

from pmsing.analysis import build_phase_plane, reachability_verdict, verify_path
from pmsing.model import load_robot
from pmsing.path import load_path
from pmsing.path_dynamics import PathDynamics

ROOT = pathlib.Path(__file__).resolve().parent.parent
TARGETS = {"reachability": 0.3, "full": 2.0, "stewart": 20.0}


def time_case(robot, path, repeat: int) -> tuple[float, float, float, bool]:
    sampling, reach, full = [], [], []
    verdict = False
    for _ in range(repeat):
        start = time.perf_counter()
        plane = build_phase_plane(PathDynamics(robot, path), 1000)
        sampling.append(time.perf_counter() - start)
        start = time.perf_counter()
        reachability_verdict(plane)
        reach.append(time.perf_counter() - start)
        start = time.perf_counter()
        verdict = verify_path(robot, path, grid_points=1000).trackable
        full.append(time.perf_counter() - start)
    return statistics.median(sampling), statistics.median(reach), statistics.median(full), verdict


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    planar = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    stewart = load_robot(ROOT / "robots" / "stewart_platform.urdf")
    cases = [(f"thesis:{n}", planar, load_path(f"thesis:{n}"), TARGETS["full"]) for n in range(1, 7)]
    cases.append(("stewart singular path", stewart,
                  load_path(str(ROOT / "robots" / "paths" / "stewart_through_singularity.yaml")), TARGETS["stewart"]))
    print(f"{'path':<24}{'sampling s':>11}{'reach s':>9}{'full s':>8}{'target':>8}  verdict      check")
    for name, robot, path, target in cases:
        sampling, reach, full, trackable = time_case(robot, path, args.repeat)
        ok = full <= target and reach <= TARGETS["reachability"]
        print(f"{name:<24}{sampling:>11.3f}{reach:>9.3f}{full:>8.3f}{target:>8.1f}  "
              f"{'trackable' if trackable else 'untrackable':<12} {'ok' if ok else 'SLOW'}")


if __name__ == "__main__":
    main()
