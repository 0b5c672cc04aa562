"""Closed-chain kinematics by Newton's method on the tree configuration.

Inverse kinematics solves, for the tree configuration q, the stacked equations

    c_k(q) = 0 for every loop closure k,      x(q) ⊖ x* = 0  (task coordinates),

and forward kinematics the same closures with q_a(q) = q_a* (actuated joints) instead of the task.
Each step solves A δq = −r in the least-squares sense by an SVD (so redundant closure rows, such as
the out-of-plane rows of a planar mechanism, are harmless) and updates q ← q ⊕ δq with Pinocchio's
``integrate``. Started near a reference configuration, Newton converges to the branch that contains it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np
import pinocchio as pin

from .exceptions import WorkspaceError

if TYPE_CHECKING:
    from .robot import ClosedChainRobot

#: Newton stops when every residual component is below this (m or rad).
KINEMATICS_TOLERANCE = 1e-11
#: Newton gives up after this many steps.
KINEMATICS_MAX_ITERATIONS = 40
#: Largest step norm taken at once (rad or m, tangent space); longer steps are scaled down.
KINEMATICS_MAX_STEP = 0.3
#: Joint limits are accepted with this slack (m or rad).
JOINT_LIMIT_SLACK = 1e-9


def newton_solve(
    robot: "ClosedChainRobot",
    q0: np.ndarray,
    extra_residual: Callable[[np.ndarray], np.ndarray],
    extra_jacobian: Callable[[], np.ndarray],
    what: str,
) -> np.ndarray:
    """Solve closures + one extra block of equations from q0; return q with joint Jacobians at q.

    On return ``robot.data`` holds the joint Jacobians and frame placements at the solution, so
    callers may read frame Jacobians without recomputing them.
    """
    model, data = robot.model, robot.data
    q = np.array(q0, dtype=float)
    residual_norm = np.inf
    for _ in range(KINEMATICS_MAX_ITERATIONS + 1):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        residual = np.concatenate([c.residual(data) for c in robot.closures] + [extra_residual(q)])
        if not np.all(np.isfinite(residual)):
            break
        residual_norm = float(np.max(np.abs(residual)))
        if residual_norm < KINEMATICS_TOLERANCE:
            robot.check_joint_limits(q, what)
            return q
        jacobian = np.vstack([c.jacobian(model, data) for c in robot.closures] + [extra_jacobian()])
        step = np.linalg.lstsq(jacobian, -residual, rcond=None)[0]
        norm = np.linalg.norm(step)
        if norm > KINEMATICS_MAX_STEP:
            step *= KINEMATICS_MAX_STEP / norm
        q = pin.integrate(model, q, step)
    raise WorkspaceError(
        f"{what}: no closed configuration found (residual {residual_norm:.3g} after "
        f"{KINEMATICS_MAX_ITERATIONS} Newton steps): outside the workspace or too far from the seed"
    )


def inverse_kinematics(robot: "ClosedChainRobot", x: np.ndarray, q_seed: np.ndarray) -> np.ndarray:
    """Tree configuration q with every closure satisfied and task coordinates x, nearest q_seed."""
    task, model, data = robot.task, robot.model, robot.data
    return newton_solve(
        robot,
        q_seed,
        lambda q: task.residual(data, q, x),
        lambda: task.jacobian(model, data),
        f"inverse kinematics at x = {np.array2string(np.asarray(x), precision=6, separator=',')}",
    )


def forward_kinematics(robot: "ClosedChainRobot", q_active: np.ndarray, q_seed: np.ndarray) -> np.ndarray:
    """Tree configuration q with every closure satisfied and actuated joints at q_active."""
    q_active = np.asarray(q_active, dtype=float)
    selection = robot.active_selection
    return newton_solve(
        robot,
        q_seed,
        lambda q: q[robot.active_idx_q] - q_active,
        lambda: selection,
        f"forward kinematics at q_a = {np.array2string(q_active, precision=6, separator=',')}",
    )
