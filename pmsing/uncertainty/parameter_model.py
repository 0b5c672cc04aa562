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
import weakref
from typing import Optional, Sequence

import numpy as np
import pinocchio as pin

from ..model import ClosedChainRobot
from ..simulation.plant import closure_damping_list, damping_matrix, joint_damping_vector, payload_inertia
from .uncertainty_file import Member


@dataclasses.dataclass
class ParametricNodes:
    """The linear parametrisation at a plane's nodes (N nodes, task dimension n, p = 10 · bodies).

    ``A, C, G``: (N, n, p); ``M_basis``: (N, n, n, p), computed when first asked for (the deviation
    predictor needs it, the robust rows do not); ``J``: (N, n, n_a); damping bases (N, n) per unit
    damping: ``E_revolute`` (revolute tree joints and point/hinge closures), ``E_prismatic``, and
    ``E_joint[name]`` for names an uncertainty set damps individually.
    """

    robot: ClosedChainRobot
    s: np.ndarray
    A: np.ndarray
    C: np.ndarray
    G: np.ndarray
    J: np.ndarray
    E_revolute: np.ndarray
    E_prismatic: np.ndarray
    E_joint: dict
    E_joint_revolute: dict
    E_joint_prismatic: dict
    pi_nominal: np.ndarray
    #: q (N, nq), Φ (N, nv, n) and Y₀ (N, nv, p) at the nodes, for M_basis.
    q: np.ndarray = dataclasses.field(repr=False, default=None)
    phi: np.ndarray = dataclasses.field(repr=False, default=None)
    Y0: np.ndarray = dataclasses.field(repr=False, default=None)
    _M_basis: Optional[np.ndarray] = dataclasses.field(repr=False, default=None)

    def __repr__(self) -> str:
        return f"ParametricNodes(robot={self.robot.name!r}, nodes={self.s.size}, parameters={self.pi_nominal.size})"

    @property
    def M_basis(self) -> np.ndarray:
        """M(s) e_i = Φᵀ [Y(q, 0, Φ e_i) − Y₀] π (2.5): (N, n, n, p)."""
        if self._M_basis is None:
            model = self.robot.model
            data = model.createData()
            count, nv, n = self.phi.shape
            zero_nv = np.zeros(nv)
            Y = np.empty((count, n, nv, self.Y0.shape[2]))
            for k in range(count):
                for i in range(n):
                    Y[k, i] = pin.computeJointTorqueRegressor(model, data, self.q[k], zero_nv, self.phi[k, :, i])
            Y -= self.Y0[:, None]
            # (N, n_out, n_i, p): Φᵀ applied to each column's regressor.
            self._M_basis = np.einsum("kvo,kivp->koip", self.phi, Y)
        return self._M_basis

    def member_pi(self, member: Member) -> np.ndarray:
        """π of a member: nominal × mass_scale × body scale, plus the payload at the task frame's joint
        (read-only: kept per robot and member, since neither changes)."""
        cache = _ROBOT_CONSTANTS.setdefault(self.robot, {})
        key = ("pi", member, self.pi_nominal.tobytes())
        if key not in cache:
            pi = self._member_pi(member)
            pi.setflags(write=False)
            cache[key] = pi
        return cache[key]

    def _member_pi(self, member: Member) -> np.ndarray:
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


#: Per robot (held weakly): what the parametrisation needs of it that depends on no node — the damping
#: selections and the nominal π — and each member's π. The switching-point refinement parametrises a
#: few nodes at a time, dozens of times per verification.
_ROBOT_CONSTANTS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _node_independent(robot: ClosedChainRobot, joint_names: tuple):
    """(revolute and prismatic joint selections, the closures' damping list, per named joint (its
    selection, closures, whether it is revolute / prismatic), the nominal π); arrays read-only."""
    cache = _ROBOT_CONSTANTS.setdefault(robot, {})
    key = ("nodes", joint_names)
    if key not in cache:
        model = robot.model
        base = joint_damping_vector(robot, 0.0, 0.0)
        rev_joints = joint_damping_vector(robot, 1.0, 0.0) - base
        pri_joints = joint_damping_vector(robot, 0.0, 1.0) - base
        rev_closures = closure_damping_list(robot, 1.0)
        singles = {}
        for name in joint_names:
            vec = joint_damping_vector(robot, 0.0, 0.0, ((name, 1.0),)) - base
            closures = [(c, 1.0 / c.joints_in_series) for c in robot.closures if c.name == name and c.rows in (3, 5)]
            in_rev = closures or (vec @ rev_joints > 0)
            in_pri = vec @ pri_joints > 0
            vec.setflags(write=False)
            singles[name] = (vec, closures, bool(in_rev), bool(in_pri))
        pi = np.concatenate([model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)])
        for array in (rev_joints, pri_joints, pi):
            array.setflags(write=False)
        cache[key] = (rev_joints, pri_joints, rev_closures, singles, pi)
    return cache[key]


def parametric_nodes(robot: ClosedChainRobot, coefficients: Sequence, joint_names: Sequence[str] = (),
                     work: Optional[ClosedChainRobot] = None) -> ParametricNodes:
    """The parametrisation at nodes whose nominal coefficients (q, r, r′, r″) are given (a plane's).

    ``work``: a copy of the robot to solve the kinematics on (its warm starts change) for nodes that
    do not carry the model's Φ and drift; made here only if one is needed. Per node only Pinocchio's
    regressors and the closures' rotation Jacobians; the projections by Φᵀ are stacked products."""
    model = robot.model
    data = model.createData()
    count, n, nv = len(coefficients), robot.task.dim, model.nv
    p = 10 * (model.njoints - 1)
    J = np.zeros((count, n, robot.n_actuators))
    Q = np.zeros((count, model.nq))
    PHI = np.zeros((count, nv, n))
    QDD = np.zeros((count, nv))
    for k, node in enumerate(coefficients):
        if node.phi is not None and node.qddot_drift is not None:
            # The model's own Φ and q̈_d at the node (what solving the kinematics again would give).
            Q[k], PHI[k], QDD[k], J[k] = node.q, node.phi, node.qddot_drift, node.J
        else:
            work = work if work is not None else robot.copy()
            state = work.dynamics(node.r, node.r1, node.q)
            Q[k], PHI[k], QDD[k], J[k] = state.q, state.phi, state.qddot_drift, state.J
    R1 = np.array([c.r1 for c in coefficients]).reshape(count, n)
    R2 = np.array([c.r2 for c in coefficients]).reshape(count, n)
    V = (PHI @ R1[:, :, None])[:, :, 0]  # q̇ per unit ṡ
    ACC = (PHI @ R2[:, :, None])[:, :, 0] + QDD  # q̈ per unit ṡ² at s̈ = 0
    rev_joints, pri_joints, rev_closures, singles, pi = _node_independent(robot, tuple(joint_names))
    zero_nv = np.zeros(nv)
    Y0, Ya, Yc = np.empty((count, nv, p)), np.empty((count, nv, p)), np.empty((count, nv, p))
    F_rev = np.empty((count, nv))  # damping force −D q̇ per unit ṡ, without the sign
    F_joint = {name: np.empty((count, nv)) for name in joint_names}
    regressor = pin.computeJointTorqueRegressor
    for k in range(count):
        q, v = Q[k], V[k]
        Y0[k] = regressor(model, data, q, zero_nv, zero_nv)  # (copied: Pinocchio returns its buffer)
        Ya[k] = regressor(model, data, q, zero_nv, v)
        Yc[k] = regressor(model, data, q, v, ACC[k])
        F_rev[k] = damping_matrix(model, data, q, rev_joints, rev_closures) @ v
        for name, (vec, closures, _, _) in singles.items():
            F_joint[name][k] = damping_matrix(model, data, q, vec, closures) @ v
    PHI_T = PHI.transpose(0, 2, 1)
    Ya -= Y0
    Yc -= Y0
    A, C, G = PHI_T @ Ya, PHI_T @ Yc, PHI_T @ Y0
    E_rev = (PHI_T @ F_rev[:, :, None])[:, :, 0]
    E_pri = (PHI_T @ (pri_joints * V)[:, :, None])[:, :, 0]
    E_joint, E_joint_rev, E_joint_pri = {}, {}, {}
    for name, (_, _, in_rev, in_pri) in singles.items():
        E_joint[name] = (PHI_T @ F_joint[name][:, :, None])[:, :, 0]
        E_joint_rev[name] = E_joint[name] if in_rev else np.zeros((count, n))
        E_joint_pri[name] = E_joint[name] if in_pri else np.zeros((count, n))
    return ParametricNodes(robot, np.array([c.s for c in coefficients]), A, C, G, J, E_rev, E_pri,
                           E_joint, E_joint_rev, E_joint_pri, pi, q=Q, phi=PHI, Y0=Y0)
