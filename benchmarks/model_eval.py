#!/usr/bin/env python3
"""Time one full model evaluation from (x, ẋ): warm-started inverse kinematics plus M, b, J.

The states walk along a small loop around the home pose, as a controller or a path sampler would,
so each inverse kinematics is warm-started from the previous solution.

    python benchmarks/model_eval.py [--samples N]
"""

from __future__ import annotations

import argparse
import pathlib
import time

import numpy as np

from pmsing.model import load_robot

ROBOTS = pathlib.Path(__file__).resolve().parent.parent / "robots"
TARGETS_US = {"planar_2rpr.urdf": 150.0, "stewart_platform.urdf": 600.0}


def states(robot, count: int):
    rng = np.random.default_rng(0)
    direction = rng.standard_normal(robot.dim)
    direction /= np.linalg.norm(direction)
    for k in range(count):
        phase = 2 * np.pi * k / count
        x = robot.task.integrate(robot.home_x, 0.03 * np.sin(phase) * direction)
        yield x, 0.2 * np.cos(phase) * direction


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000)
    args = parser.parse_args()
    print(f"{'robot':<24}{'tree nv':>8}{'median µs':>12}{'p90 µs':>10}{'target µs':>11}  verdict")
    for name, target in TARGETS_US.items():
        robot = load_robot(ROBOTS / name)
        work = list(states(robot, args.samples))
        for x, v in work[:50]:  # warm-up
            robot.dynamics(x, v)
        times = []
        for x, v in work:
            start = time.perf_counter()
            robot.dynamics(x, v)
            times.append(time.perf_counter() - start)
        median, p90 = np.median(times) * 1e6, np.percentile(times, 90) * 1e6
        verdict = "ok" if median <= target else "SLOW"
        print(f"{name:<24}{robot.model.nv:>8}{median:>12.1f}{p90:>10.1f}{target:>11.0f}  {verdict}")


if __name__ == "__main__":
    main()
