"""Task-space dynamics of a closed chain, projected from Pinocchio's tree quantities.

With closure Jacobian K (rows of every closure, possibly redundant) and task Jacobian J_x, the tree
velocities that respect the closures and produce the task velocity ẋ are q̇ = Φ ẋ, where

    K = U Σ Vᵀ (SVD, rank r),  N = V[:, r:] (null space of K),  Φ = N (J_x N)⁻¹.

Differentiating K q̇ = 0 and J_x q̇ = ẋ gives q̈ = Φ ẍ + q̈_d with the drift acceleration q̈_d
solving K q̈_d = −γ_K, J_x q̈_d = −γ_x (γ = J̇ q̇ from classical accelerations at q̈ = 0).
Projecting the tree dynamics M_t q̈ + h_t = S_aᵀ τ + Kᵀ λ onto Φ (Kᵀλ vanishes since K Φ = 0)
gives the thesis's (1.3):

    M(x) ẍ + b(x, ẋ) = J(x) τ,   M = Φᵀ M_t Φ,   b = Φᵀ (M_t q̈_d + h_t),   J = (S_a Φ)ᵀ,

so that Jᵀ ẋ = q̇_a: column j of J is the gradient of actuator j's coordinate with respect to x
(for the leg pair, the unit leg vector). b splits into b_gravity = Φᵀ g_t (the gradient of the
potential energy) and b_velocity = b − b_gravity, which is quadratic in ẋ.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .exceptions import WorkspaceError

if TYPE_CHECKING:
    from .robot import ClosedChainRobot

#: Singular values of K below this times the largest are treated as zero (redundant rows).
RANK_TOLERANCE = 1e-9
#: Task coordinates must fix the configuration: σ_min(J_x N) / σ_max(J_x N) above this.
TASK_CONDITION_TOLERANCE = 1e-10


@dataclasses.dataclass(frozen=True)
class TaskDynamics:
    """M(x) ẍ + b(x, ẋ) = J(x) τ at one state, with the quantities it was computed from.

    Units: M in kg (translations) or kg m² (rotations); b and J τ in N / N m; J dimensionless for
    prismatic actuators and a translation task, m⁻¹ or m where rotations mix in.
    """

    x: np.ndarray
    xdot: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    M: np.ndarray
    b: np.ndarray
    b_velocity: np.ndarray
    b_gravity: np.ndarray
    J: np.ndarray
    phi: np.ndarray
    q_active: np.ndarray
    qdot_active: np.ndarray
    closure_residual: float

    @property
    def sigma_min_J(self) -> float:
        """Smallest singular value of J (0 at a force singularity)."""
        return float(np.linalg.svd(self.J, compute_uv=False)[-1])

    @property
    def sigma_max_J(self) -> float:
        return float(np.linalg.svd(self.J, compute_uv=False)[0])

    def __repr__(self) -> str:
        return (
            f"TaskDynamics(x={np.array2string(self.x, precision=4)}, sigma_min_J={self.sigma_min_J:.3g}, "
            f"closure_residual={self.closure_residual:.2g})"
        )


def velocity_map(robot: "ClosedChainRobot", what: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Φ, the closure Jacobian K, the task Jacobian J_x and K⁺ at the configuration in robot.data.

    Joint Jacobians must be up to date in ``robot.data``.
    """
    model, data = robot.model, robot.data
    J_x = robot.task.jacobian(model, data)
    nv = model.nv
    if robot.closures:
        K = np.vstack([c.jacobian(model, data) for c in robot.closures])
        U, S, Vt = np.linalg.svd(K)
        rank = int(np.sum(S > RANK_TOLERANCE * max(S[0], 1.0))) if S.size else 0
        N = Vt[rank:].T
        K_pinv = Vt[:rank].T @ (U[:, :rank].T / S[:rank, None])
    else:
        K = np.zeros((0, nv))
        N = np.eye(nv)
        K_pinv = np.zeros((nv, 0))
    if N.shape[1] != robot.task.dim:
        raise WorkspaceError(
            f"{what}: the closures leave {N.shape[1]} degrees of freedom instead of {robot.task.dim} "
            "(a constraint singularity)"
        )
    W = J_x @ N
    sv = np.linalg.svd(W, compute_uv=False)
    if sv[-1] <= TASK_CONDITION_TOLERANCE * max(sv[0], 1.0):
        raise WorkspaceError(f"{what}: the task coordinates do not determine the configuration here")
    phi = N @ np.linalg.solve(W, np.eye(W.shape[0]))
    return phi, K, J_x, K_pinv


def task_dynamics(robot: "ClosedChainRobot", x: np.ndarray, xdot: np.ndarray, q: np.ndarray) -> TaskDynamics:
    """M, b, J at task state (x, ẋ), given the closed configuration q whose Jacobians are in data."""
    model, data = robot.model, robot.data
    closure_residual = max((float(np.max(np.abs(c.residual(data)))) for c in robot.closures), default=0.0)
    phi, K, J_x, K_pinv = velocity_map(robot, "task dynamics")
    qdot = phi @ xdot

    # Drifts γ = J̇ q̇ from classical accelerations at q̈ = 0.
    pin.forwardKinematics(model, data, q, qdot, np.zeros(model.nv))
    gamma_x = robot.task.drift(model, data)
    if robot.closures:
        gamma_K = np.concatenate([c.drift(model, data) for c in robot.closures])
        qddot_p = -K_pinv @ gamma_K
    else:
        qddot_p = np.zeros(model.nv)
    qddot_d = qddot_p + phi @ (-gamma_x - J_x @ qddot_p)

    M_tree = pin.crba(model, data, q)
    M_tree = np.triu(M_tree) + np.triu(M_tree, 1).T
    h_tree = pin.nonLinearEffects(model, data, q, qdot)
    g_tree = pin.computeGeneralizedGravity(model, data, q)

    M = phi.T @ M_tree @ phi
    M = 0.5 * (M + M.T)
    b_gravity = phi.T @ g_tree
    b_velocity = phi.T @ (M_tree @ qddot_d + h_tree - g_tree)
    J = phi[robot.active_idx_v].T
    return TaskDynamics(
        x=np.array(x, dtype=float),
        xdot=np.array(xdot, dtype=float),
        q=q,
        qdot=qdot,
        M=M,
        b=b_velocity + b_gravity,
        b_velocity=b_velocity,
        b_gravity=b_gravity,
        J=J,
        phi=phi,
        q_active=q[robot.active_idx_q].copy(),
        qdot_active=qdot[robot.active_idx_v].copy(),
        closure_residual=closure_residual,
    )
