"""A planned trajectory sampled at a fixed rate, in task and actuator space, and as ROS 2 YAML.

At t_k = k / rate (and at the end), (s, ṡ, s̈) comes from the trajectory's time law; the task
motion is x = r(s), ẋ = r′ṡ, ẍ = r′s̈ + r″ṡ² (2.1, 2.2); the actuated joints follow from the closed
chain's inverse kinematics: q_a(x), q̇_a = (Φẋ)_a, q̈_a = (Φẍ + q̈_d)_a (q̈_d the drift acceleration
at ẋ); the feed-forward force is the consistent solution of J τ = a s̈ + c ṡ² + g (2.5), with the
free internal forces chosen as ``pmsing check`` does at singular positions.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import ClosedChainRobot
from ..path.base import Path
from ..trajectory.check import forces_for
from ..trajectory.profile import PhaseTrajectory
from ..validation import check_number
from .exceptions import ExportError

#: Sample rates accepted (Hz), and at most this many samples.
MAX_RATE = 100_000.0
MAX_SAMPLES = 2_000_000


def sample_times(duration: float, rate: float) -> np.ndarray:
    rate = check_number(rate, "rate", 0.0, MAX_RATE, low_open=True, hint="samples per second (Hz)", error=ExportError)
    count = int(math.floor(duration * rate + 1e-9)) + 1
    if count > MAX_SAMPLES:
        raise ExportError(f"{count} samples at {rate:g} Hz exceed the limit of {MAX_SAMPLES}; lower --rate")
    times = np.arange(count) / rate
    return times if times[-1] >= duration - 1e-12 else np.append(times, duration)


def trajectory_columns(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory, rate: float
                       ) -> dict[str, np.ndarray]:
    """Columns ``t``, ``s``, ``sdot``, ``sddot``; ``x_*``, ``xdot_*``, ``xddot_*`` (task coordinates and
    tangent components); ``q_*``, ``qdot_*``, ``qddot_*``, ``tau_*`` per actuated joint."""
    times = sample_times(trajectory.duration, rate)
    robot.reset_warm_start()
    rows = {key: [] for key in ("s", "sdot", "sddot", "x", "xdot", "xddot", "q", "qdot", "qddot")}
    forces, jacobians = [], []
    for s, sdot, sddot in zip(*(column.tolist() for column in trajectory.states_at_times(times))):
        r, r1, r2 = path.derivatives(s)
        xdot, xddot = r1 * sdot, r1 * sddot + r2 * sdot * sdot
        state = robot.dynamics(r, xdot)
        qddot = state.phi @ xddot + state.qddot_drift
        forces.append(state.M @ xddot + state.b)  # = a s̈ + c ṡ² + g (2.5) at this state
        jacobians.append(state.J)
        for key, value in (("s", s), ("sdot", sdot), ("sddot", sddot), ("x", r), ("xdot", xdot), ("xddot", xddot),
                           ("q", state.q_active), ("qdot", state.qdot_active), ("qddot", qddot[robot.active_idx_v])):
            rows[key].append(value)
    _, _, tau = forces_for(np.array(forces), np.array(jacobians), robot.force_min, robot.force_max)
    columns: dict[str, np.ndarray] = {"t": times, "s": np.array(rows["s"]), "sdot": np.array(rows["sdot"]),
                                      "sddot": np.array(rows["sddot"])}
    x = np.array(rows["x"])
    for j, name in enumerate(robot.task.coordinate_names):
        columns[f"x_{name}"] = x[:, j]
    tangent = getattr(robot.task, "velocity_names", robot.task.coordinate_names)
    for key in ("xdot", "xddot"):
        values = np.array(rows[key])
        for j, name in enumerate(tangent):
            columns[f"{key}_{name}"] = values[:, j]
    for key in ("q", "qdot", "qddot"):
        values = np.array(rows[key])
        for j, joint in enumerate(robot.actuated_joints):
            columns[f"{key}_{joint}"] = values[:, j]
    for j, joint in enumerate(robot.actuated_joints):
        columns[f"tau_{joint}"] = tau[:, j]
    return columns


def ros2_joint_trajectory(robot: ClosedChainRobot, columns: dict[str, np.ndarray], frame_id: str = "") -> dict:
    """A ``trajectory_msgs/msg/JointTrajectory`` as plain data (YAML-ready): the actuated joints'
    positions, velocities, accelerations and feed-forward efforts, times from the start as sec/nanosec."""
    joints = list(robot.actuated_joints)
    points = []
    for k, t in enumerate(columns["t"].tolist()):
        sec = int(math.floor(t))
        nanosec = int(round((t - sec) * 1e9))
        if nanosec >= 1_000_000_000:
            sec, nanosec = sec + 1, nanosec - 1_000_000_000
        points.append({
            "positions": [float(columns[f"q_{j}"][k]) for j in joints],
            "velocities": [float(columns[f"qdot_{j}"][k]) for j in joints],
            "accelerations": [float(columns[f"qddot_{j}"][k]) for j in joints],
            "effort": [float(columns[f"tau_{j}"][k]) for j in joints],
            "time_from_start": {"sec": sec, "nanosec": nanosec},
        })
    return {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": frame_id}, "joint_names": joints,
            "points": points}
