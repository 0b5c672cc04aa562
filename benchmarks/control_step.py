#!/usr/bin/env python3
"""Time one modified-controller step (model at the measured state, s̈ bounds, inverse dynamics) per
robot, and one simulated second of closed-loop control at 1 kHz on the 2-DOF plant.

    python benchmarks/control_step.py [--steps 2000]
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import time

from pmsing.control import ModifiedController
from pmsing.model import load_robot
from pmsing.path import load_path
from pmsing.simulation import PlantParameters
from pmsing.simulation.closed_loop import simulate
from pmsing.trajectory import plan

ROOT = pathlib.Path(__file__).resolve().parent.parent
TARGETS_US = {"planar_2rpr": 200.0, "stewart_platform": 1000.0}


def step_time(robot, path, trajectory, steps: int) -> float:
    controller = ModifiedController(robot.copy(), path, trajectory)
    times = []
    dt = 1e-3
    for k in range(steps):
        s = min(trajectory.s[0] + (trajectory.s[-1] - trajectory.s[0]) * k / steps, trajectory.s[-1])
        x, xdot = path.position(s), path.first(s) * 1.0
        controller.s = s
        start = time.perf_counter()
        controller.command(k * dt, x, xdot, dt)
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    planar = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    stewart = load_robot(ROOT / "robots" / "stewart_platform.urdf")
    path2 = load_path("thesis:2")
    stewart_path = load_path(str(ROOT / "robots" / "paths" / "stewart_through_singularity.yaml"))
    cases = [("planar_2rpr", planar, path2, plan(planar, path2, "eta")),
             ("stewart_platform", stewart, stewart_path, plan(stewart, stewart_path, "time-optimal", margin=0.5,
                                                              grid_points=500))]
    print(f"{'robot':<20}{'step µs (median)':>18}{'target µs':>11}  verdict")
    for name, robot, path, trajectory in cases:
        us = step_time(robot, path, trajectory, args.steps)
        print(f"{name:<20}{us:>18.1f}{TARGETS_US[name]:>11.0f}  {'ok' if us <= TARGETS_US[name] else 'SLOW'}")
    trajectory = cases[0][3]
    result = simulate(planar, path2, trajectory, "modified", PlantParameters(1.1, 1.0, 3.0))
    per_second = result.elapsed_s / max(result.simulated_s, 1e-9)
    print(f"\nclosed loop, planar thesis:2 (η trajectory, Ex. 16 plant): {result.simulated_s:.3f} s simulated in "
          f"{result.elapsed_s:.2f} s wall = {per_second:.2f} s wall per simulated second (target ≤ 10) "
          f"{'ok' if per_second <= 10 else 'SLOW'}")


if __name__ == "__main__":
    main()
