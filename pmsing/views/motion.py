"""Motions to animate: a planned trajectory or a simulated run, as tree configurations over time."""

from __future__ import annotations

import numpy as np

from ..analysis.singular_positions import find_singular_positions
from ..model import ClosedChainRobot
from ..path.base import Path
from ..path_dynamics import PathDynamics, node_grid
from ..trajectory.profile import PhaseTrajectory

#: Samples per second of a planned motion, and at most this many samples (long trajectories get fewer
#: per second, so an untrusted file's duration cannot make the animation unbounded).
MOTION_RATE = 200.0
MAX_MOTION_SAMPLES = 6000
#: A trajectory file's recorded singular positions are used only if they are this few numbers on the path.
MAX_RECORDED_SINGULAR = 1000


def planned_motion(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory
                   ) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
    """(times, configurations, task coordinates) along the planned trajectory."""
    count = int(min(MAX_MOTION_SAMPLES, max(2.0, trajectory.duration * MOTION_RATE + 1)))
    times = np.linspace(0.0, trajectory.duration, count)
    robot.reset_warm_start()
    configurations, xs = [], []
    for t in times:
        s, _, _ = trajectory.state_at_time(t)
        x = path.position(s)
        configurations.append(robot.configuration(x).copy())
        xs.append(x)
    return times, configurations, np.array(xs)


def singular_points(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory | None = None) -> list[np.ndarray]:
    """Task coordinates of the path's singular positions."""
    values = (trajectory.meta.get("singular_s") if trajectory is not None else None)
    recorded = isinstance(values, list) and 0 < len(values) <= MAX_RECORDED_SINGULAR and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and path.s_start <= v <= path.s_end for v in values)
    if not recorded:
        dynamics = PathDynamics(robot, path)
        s, side = node_grid(path, 300)
        values = find_singular_positions(dynamics, dynamics.sample(s, side))
    return [path.position(v) for v in values]
