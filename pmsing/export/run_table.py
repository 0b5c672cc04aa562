"""A simulation run as a table: one row per control step."""

from __future__ import annotations

import numpy as np

from ..model import ClosedChainRobot
from .exceptions import ExportError


def run_columns(result, robot: ClosedChainRobot) -> dict[str, np.ndarray]:
    """Columns of a :class:`~pmsing.simulation.closed_loop.SimulationResult`.

    ``t`` (s); ``s``, ``sdot``: the controller's path parameter and rate (the modified controller's own
    state; the conventional controller's time-indexed reference); ``s_ref``, ``sdot_ref``: the planned
    trajectory at t; ``x_*`` and ``x_ref_*``: measured and reference task coordinates (the task's
    coordinate names); ``deviation`` (m, position part); ``q_*``, ``qdot_*``: actuated joints (m or
    rad, per s); ``tau_*``: applied actuator forces (N or N·m); ``saturated_*``: the force was clipped
    or at a limit; ``closure_drift``: largest closure residual after the step (m, rad).
    """
    if result.reference_s.size != result.time.size:
        raise ExportError("the run was simulated without record_reference=True: no s, sdot, s_ref columns")
    names = robot.task.coordinate_names
    columns: dict[str, np.ndarray] = {"t": result.time, "s": result.path_s, "sdot": result.path_sdot,
                                      "s_ref": result.reference_s, "sdot_ref": result.reference_sdot}
    for j, name in enumerate(names):
        columns[f"x_{name}"] = result.x[:, j]
    for j, name in enumerate(names):
        columns[f"x_ref_{name}"] = result.reference[:, j]
    columns["deviation"] = result.deviation
    for j, joint in enumerate(robot.actuated_joints):
        columns[f"q_{joint}"] = result.q_active[:, j]
    for j, joint in enumerate(robot.actuated_joints):
        columns[f"qdot_{joint}"] = result.qdot_active[:, j]
    for j, joint in enumerate(robot.actuated_joints):
        columns[f"tau_{joint}"] = result.tau[:, j]
    for j, joint in enumerate(robot.actuated_joints):
        columns[f"saturated_{joint}"] = result.saturated[:, j]
    columns["closure_drift"] = result.closure_drift
    return columns
