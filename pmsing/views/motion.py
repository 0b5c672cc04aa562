"""Motions to animate: a planned trajectory or a simulated run, as tree configurations over time."""

from __future__ import annotations

import dataclasses
from typing import Optional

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


@dataclasses.dataclass
class Motion:
    """A motion to animate: per sample, the time (s), s, the tree configuration, the task coordinates
    (the end effector's trace) and optionally the actuator forces (rows, N or N·m)."""

    times: np.ndarray
    s: np.ndarray
    configurations: list[np.ndarray]
    x: np.ndarray
    forces: Optional[np.ndarray] = None

    def __repr__(self) -> str:
        return f"Motion({len(self.configurations)} samples over {self.times[-1]:.3f} s)"


def planned_motion(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory, with_forces: bool = False
                   ) -> Motion:
    """The planned trajectory sampled at MOTION_RATE: configurations by the closed chain's inverse
    kinematics of r(s(t)); with ``with_forces`` the feed-forward actuator forces (2.5)."""
    count = int(min(MAX_MOTION_SAMPLES, max(2.0, trajectory.duration * MOTION_RATE + 1)))
    times = np.linspace(0.0, trajectory.duration, count)
    robot.reset_warm_start()
    configurations, xs, ss = [], [], []
    for s in trajectory.states_at_times(times)[0].tolist():
        x = path.position(s)
        configurations.append(robot.configuration(x).copy())
        xs.append(x)
        ss.append(s)
    forces = None
    if with_forces:
        from ..trajectory.check import forces_over_time

        _, forces, _ = forces_over_time(PathDynamics(robot, path), trajectory, times)
    return Motion(times, np.array(ss), configurations, np.array(xs), forces)


def simulated_motion(run, rate: float = MOTION_RATE) -> Motion:
    """A simulation run (:class:`~pmsing.simulation.closed_loop.SimulationResult`) thinned to about
    ``rate`` samples per second: the plant's configurations, the reference s, the applied forces."""
    step = max(1, int(round(len(run.time) / max(1.0, run.simulated_s * rate))))
    return Motion(run.time[::step], run.s[::step], list(run.q[::step]), run.x[::step], run.tau[::step])


def singular_points(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory | None = None) -> list[np.ndarray]:
    """Task coordinates of the path's singular positions."""
    return [path.position(v) for v in singular_parameters(robot, path, trajectory)]


def singular_parameters(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory | None = None) -> list[float]:
    """s of the path's singular positions: those a trajectory file recorded, when they are plausible
    (a few numbers on the path), else found on a 300-node grid."""
    values = (trajectory.meta.get("singular_s") if trajectory is not None else None)
    recorded = isinstance(values, list) and 0 < len(values) <= MAX_RECORDED_SINGULAR and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and path.s_start <= v <= path.s_end for v in values)
    if not recorded:
        dynamics = PathDynamics(robot, path)
        s, side = node_grid(path, 300)
        values = find_singular_positions(dynamics, dynamics.sample(s, side))
    return [float(v) for v in values]
