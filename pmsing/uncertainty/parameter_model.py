"""Path dynamics linear in the plant's parameters: a(s), c(s), g(s), M(s) as matrices times π.

Pinocchio's joint torque regressor gives the tree's inverse dynamics as τ_t = Y(q, q̇, q̈) π, with π
the 10 dynamic parameters of every joint body (m, m c, I about the joint origin, in the joint frame).
On the path, q̇ = Φ r′ ṡ and q̈ = Φ (r′ s̈ + r″ ṡ²) + ṡ² q̈_d(r′) (:mod:`pmsing.model.task_dynamics`),
and the projection Φᵀ of (1.3) is linear too, so for any member of an uncertainty set

    a(s) = Φᵀ [Y(q, 0, Φ r′) − Y₀] π,   c(s) = Φᵀ [Y(q, Φ r′, Φ r″ + q̈_d) − Y₀] π,   g(s) = Φᵀ Y₀ π,
    M(s) e_i = Φᵀ [Y(q, 0, Φ e_i) − Y₀] π,        Y₀ = Y(q, 0, 0)                          (2.5)

and the damping force adds e(s) ṡ with e(s) = Φᵀ D Φ r′, linear in the damping values (D as the
plant's, :func:`pmsing.simulation.plant.damping_matrix`). Kinematic quantities (q, Φ, J) do not
depend on the parameters. With π the model's own parameters these reproduce pmsing's
:class:`~pmsing.path_dynamics.PathCoefficients` (a second computation path, checked in the tests).
"""

from __future__ import annotations

import dataclasses
from typing import Optional, Sequence

import numpy as np
import pinocchio as pin

from ..model import ClosedChainRobot
from ..simulation.plant import closure_damping_list, damping_matrix, joint_damping_vector, payload_inertia
from .uncertainty_file import Member


@dataclasses.dataclass
class ParametricNodes:
    """The linear parametrisation at a plane's nodes (N nodes, task dimension n, p = 10 · bodies).

    ``A, C, G``: (N, n, p); ``M_basis``: (N, n, n, p); ``J``: (N, n, n_a); damping bases (N, n) per
    unit damping: ``E_revolute`` (revolute tree joints and point/hinge closures), ``E_prismatic``,
    and ``E_joint[name]`` for names an uncertainty set damps individually.
    """

    robot: ClosedChainRobot
    s: np.ndarray
    A: np.ndarray
    C: np.ndarray
    G: np.ndarray
    M_basis: np.ndarray
    J: np.ndarray
    E_revolute: np.ndarray
    E_prismatic: np.ndarray
    E_joint: dict
    E_joint_revolute: dict
    E_joint_prismatic: dict
    pi_nominal: np.ndarray

    def __repr__(self) -> str:
        return f"ParametricNodes(robot={self.robot.name!r}, nodes={self.s.size}, parameters={self.pi_nominal.size})"

    def member_pi(self, member: Member) -> np.ndarray:
        """π of a member: nominal × mass_scale × body scale, plus the payload at the task frame's joint."""
        robot = self.robot
        scale = np.full(robot.model.njoints - 1, float(member.mass_scale))
        for name, value in member.body_scales:
            scale[robot.body_joint(name) - 1] *= value
        pi = (self.pi_nominal.reshape(-1, 10) * scale[:, None]).reshape(-1)
        if member.payload_mass:
            j = robot.model.frames[robot.task.frame_id].parentJoint
            pi[10 * (j - 1): 10 * j] += payload_inertia(robot, member.payload_mass,
                                                         member.payload_com).toDynamicParameters()
        return pi

    def damping_vector(self, member: Member) -> np.ndarray:
        """e(s) of a member: the task force per unit ṡ of its viscous damping, (N, n)."""
        e = member.damping_revolute * self.E_revolute + member.damping_prismatic * self.E_prismatic
        for name, value in member.joint_damping:
            # A named joint's value replaces its type's value for that joint.
            e = e + value * self.E_joint[name]
            e = e - member.damping_revolute * self.E_joint_revolute[name]
            e = e - member.damping_prismatic * self.E_joint_prismatic[name]
        return e

    def coefficients(self, member: Member) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(a, c, g, e) of a member at the nodes, each (N, n)."""
        pi = self.member_pi(member)
        return self.A @ pi, self.C @ pi, self.G @ pi, self.damping_vector(member)

    def mass_matrix(self, member: Member) -> np.ndarray:
        """M(s) of a member at the nodes, (N, n, n)."""
        return self.M_basis @ self.member_pi(member)


def _regressor(model, data, q, v, a) -> np.ndarray:
    return np.array(pin.computeJointTorqueRegressor(model, data, q, v, a), copy=True)


def parametric_nodes(robot: ClosedChainRobot, coefficients: Sequence, joint_names: Sequence[str] = (),
                     work: Optional[ClosedChainRobot] = None) -> ParametricNodes:
    """The parametrisation at nodes whose nominal coefficients (q, r, r′, r″) are given (a plane's).

    ``work``: a copy of the robot to solve the kinematics on (its warm starts change) for nodes that
    do not carry the model's Φ and drift; made here only if one is needed."""
    model = robot.model
    data = model.createData()
    count, n = len(coefficients), robot.task.dim
    p = 10 * (model.njoints - 1)
    A, C, G = np.zeros((count, n, p)), np.zeros((count, n, p)), np.zeros((count, n, p))
    M_basis = np.zeros((count, n, n, p))
    J = np.zeros((count, n, robot.n_actuators))
    E_rev, E_pri = np.zeros((count, n)), np.zeros((count, n))
    E_joint = {name: np.zeros((count, n)) for name in joint_names}
    E_joint_rev = {name: np.zeros((count, n)) for name in joint_names}
    E_joint_pri = {name: np.zeros((count, n)) for name in joint_names}
    rev_joints = joint_damping_vector(robot, 1.0, 0.0) - joint_damping_vector(robot, 0.0, 0.0)
    pri_joints = joint_damping_vector(robot, 0.0, 1.0) - joint_damping_vector(robot, 0.0, 0.0)
    rev_closures = closure_damping_list(robot, 1.0)
    zero_nv = np.zeros(model.nv)
    singles = {}
    for name in joint_names:
        vec = joint_damping_vector(robot, 0.0, 0.0, ((name, 1.0),)) - joint_damping_vector(robot, 0.0, 0.0)
        closures = [(c, 1.0 / c.joints_in_series) for c in robot.closures if c.name == name and c.rows in (3, 5)]
        in_rev = closures or (vec @ rev_joints > 0)
        in_pri = vec @ pri_joints > 0
        singles[name] = (vec, closures, bool(in_rev), bool(in_pri))
    for k, node in enumerate(coefficients):
        if node.phi is not None and node.qddot_drift is not None:
            # The model's own Φ and q̈_d at the node (what solving the kinematics again would give).
            q, phi, qddot_drift, J[k] = node.q, node.phi, node.qddot_drift, node.J
        else:
            work = work if work is not None else robot.copy()
            state = work.dynamics(node.r, node.r1, node.q)
            q, phi, qddot_drift, J[k] = state.q, state.phi, state.qddot_drift, state.J
        Y0 = _regressor(model, data, q, zero_nv, zero_nv)
        v = phi @ node.r1
        Ya = _regressor(model, data, q, zero_nv, v) - Y0
        Yc = _regressor(model, data, q, v, phi @ node.r2 + qddot_drift) - Y0
        A[k], C[k], G[k] = phi.T @ Ya, phi.T @ Yc, phi.T @ Y0
        for i in range(n):
            M_basis[k, :, i, :] = phi.T @ (_regressor(model, data, q, zero_nv, phi[:, i]) - Y0)
        E_rev[k] = phi.T @ (damping_matrix(model, data, q, rev_joints, rev_closures) @ v)
        E_pri[k] = phi.T @ (pri_joints * v)
        for name, (vec, closures, in_rev, in_pri) in singles.items():
            E_joint[name][k] = phi.T @ (damping_matrix(model, data, q, vec, closures) @ v)
            if in_rev:
                E_joint_rev[name][k] = E_joint[name][k]
            if in_pri:
                E_joint_pri[name][k] = E_joint[name][k]
    pi = np.concatenate([model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)])
    return ParametricNodes(robot, np.array([c.s for c in coefficients]), A, C, G, M_basis, J, E_rev, E_pri,
                           E_joint, E_joint_rev, E_joint_pri, pi)
