"""Closed-chain kinematics by Newton's method on the tree configuration.

Inverse kinematics solves, for the tree configuration q, the stacked equations

    c_k(q) = 0 for every loop closure k,      x(q) ⊖ x* = 0  (task coordinates),

and forward kinematics the same closures with q_a(q) = q_a* (actuated joints) instead of the task.
Steps update q ← q ⊕ δq with Pinocchio's ``integrate``; started near a reference configuration,
Newton converges to the branch that contains it.

Redundant closure rows (the out-of-plane rows of a planar mechanism) are handled by a rank-revealing
decomposition: at load time a column-pivoted QR of Kᵀ picks ``robot.independent_rows``, a set of rows
of the closure Jacobian K that are independent (their number is the rank of K). Each step then solves
the square system [K_sel; J_extra] δq = −[c_sel; r_extra]. Convergence is checked on *all* rows, so a
selection that stops being independent cannot go unnoticed: the step then falls back to a
least-squares solve by SVD (``numpy.linalg.lstsq``), which accepts any rank.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable

import numpy as np
import pinocchio as pin

from ..linalg import max_abs, square_solve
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


def closure_residual(robot: "ClosedChainRobot") -> np.ndarray:
    """All closure residual rows at the frame placements in ``robot.data``."""
    if not robot.closures:
        return np.zeros(0)
    if len(robot.closures) == 1:
        return robot.closures[0].residual(robot.data)
    return np.concatenate([c.residual(robot.data) for c in robot.closures])


def closure_jacobian(robot: "ClosedChainRobot") -> np.ndarray:
    """All closure Jacobian rows K (rows × nv) at the joint Jacobians in ``robot.data``."""
    if not robot.closures:
        return np.zeros((0, robot.model.nv))
    if len(robot.closures) == 1:
        return robot.closures[0].jacobian(robot.model, robot.data)
    return np.vstack([c.jacobian(robot.model, robot.data) for c in robot.closures])


def closure_drift(robot: "ClosedChainRobot") -> np.ndarray:
    """All closure drift rows γ_K = K̇ q̇ after ``forwardKinematics(q, q̇, 0)`` on ``robot.data``."""
    if not robot.closures:
        return np.zeros(0)
    if len(robot.closures) == 1:
        return robot.closures[0].drift(robot.model, robot.data)
    return np.concatenate([c.drift(robot.model, robot.data) for c in robot.closures])


def newton_solve(
    robot: "ClosedChainRobot",
    q0: np.ndarray,
    extra_residual: Callable[[np.ndarray], np.ndarray],
    extra_jacobian: Callable[[], np.ndarray],
    what: Callable[[], str],
    step_inverse: np.ndarray | None = None,
) -> np.ndarray:
    """Solve closures + one extra block of equations from q0 and return q.

    ``step_inverse``, if given, is [K_sel; J_extra]⁻¹ at a configuration near q0 (the previous
    solution): the first step uses it instead of a fresh factorisation (a chord step; with the
    robot's second-order predictor as q0 the step's error is fourth order in the move). Later steps
    are full Newton steps; convergence is always checked on every residual row.

    On return ``robot.data`` holds the joint Jacobians and frame placements at the solution, so
    callers may read frame Jacobians without recomputing them. ``what`` names the problem in errors.
    """
    model, data = robot.model, robot.data
    rows = robot.independent_rows
    index = robot.independent_index
    q = np.array(q0, dtype=float)
    residual_norm = np.inf
    for iteration in range(KINEMATICS_MAX_ITERATIONS + 1):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        r_closure = closure_residual(robot)
        r_extra = extra_residual(q)
        closure_norm, extra_norm = max_abs(r_closure), max_abs(r_extra)
        # (Python's max would drop a nan in second place; a nan residual must stop the iteration.)
        residual_norm = max(closure_norm, extra_norm) if extra_norm == extra_norm else extra_norm
        if residual_norm != residual_norm or residual_norm == np.inf:  # NaN or inf
            break
        if residual_norm < KINEMATICS_TOLERANCE:
            robot.check_joint_limits(q, what)
            robot.last_closure_residual = closure_norm
            return q
        step = None
        if iteration == 0 and step_inverse is not None:
            step = step_inverse @ -np.concatenate((r_closure[index], r_extra))
        else:
            K = closure_jacobian(robot)
            J_extra = extra_jacobian()
            if rows is not None and rows.size + J_extra.shape[0] == model.nv:
                # No condition estimate here: a poor step shows in the next residual, checked on all rows.
                step = square_solve(np.vstack([K[index], J_extra]), -np.concatenate([r_closure[index], r_extra]))
            if step is None or not np.all(np.isfinite(step)):
                step = np.linalg.lstsq(np.vstack([K, J_extra]), -np.concatenate([r_closure, r_extra]), rcond=None)[0]
        norm = math.sqrt(float(step @ step))
        if norm > KINEMATICS_MAX_STEP:
            step *= KINEMATICS_MAX_STEP / norm
        q = pin.integrate(model, q, step)
    raise WorkspaceError(
        f"{what()}: no closed configuration found (residual {residual_norm:.3g} after "
        f"{KINEMATICS_MAX_ITERATIONS} Newton steps): outside the workspace or too far from the seed"
    )


def _describe(label: str, values: np.ndarray) -> Callable[[], str]:
    return lambda: f"{label} = {np.array2string(np.asarray(values), precision=6, separator=',')}"


def inverse_kinematics(robot: "ClosedChainRobot", x: np.ndarray, q_seed: np.ndarray,
                       step_inverse: np.ndarray | None = None) -> np.ndarray:
    """Tree configuration q with every closure satisfied and task coordinates x, nearest q_seed.

    ``step_inverse``: [K_sel; J_x]⁻¹ near q_seed for a first chord step (see :func:`newton_solve`).
    """
    task, model, data = robot.task, robot.model, robot.data
    return newton_solve(
        robot,
        q_seed,
        lambda q: task.residual(data, q, x),
        lambda: task.jacobian(model, data),
        _describe("inverse kinematics at x", x),
        step_inverse,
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
        _describe("forward kinematics at q_a", q_active),
    )
