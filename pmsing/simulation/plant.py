"""The plant: the full URDF tree with its loop closures, simulated by constrained forward dynamics.

The controllers use pmsing's reduced task-space model of the *nominal* robot; the plant is a second,
independent model — the tree with the closures as Pinocchio ``RigidConstraintModel``s, advanced by
``constraintDynamics`` — with "actual" parameters (thesis ch. 3):

* every link's and the payload's mass and rotational inertia scaled by ``mass_scale``, and per body
  by ``body_scales`` (a moving link's name: the scale applies to that joint's rigid body);
* an optional point-mass ``payload_mass`` (kg) fixed to the task frame at ``payload_com`` (m, in
  the task frame), not scaled by ``mass_scale``;
* viscous damping τ_d = −d q̇ at every revolute and prismatic joint, passive ones too (URDF
  ``<dynamics damping>``, or an override for all revolute / all prismatic joints); a point closure
  is a rotational joint too (the leg pair's end-effector joints, a Stewart leg's spherical joint):
  a torque −d_c (ω_a − ω_b) between its two bodies, τ = −d_c Dᵀ D q̇ with ω_a − ω_b = D q̇, where
  d_c = d / joints_in_series (the closure's declared damping, or the revolute override);
* actuator saturation: commanded forces are clipped to ``derating`` × [τ_min, τ_max];
* ``joint_damping``: per-joint damping replacing the type's value (tree joints or point closures);
* closure drift stabilised by Baumgarte correction (Kp, Kd) and reported.

Integration: classical RK4 on (q, q̇) with Pinocchio's ``integrate`` for q, ``substeps`` per control
period, forces held constant over the period (zero-order hold, as a 1 kHz controller would).
"""

from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np
import pinocchio as pin

from ..model import ClosedChainRobot
from ..validation import check_number

#: Baumgarte gains on the closure error (1/s², 1/s).
BAUMGARTE_KP = 400.0
BAUMGARTE_KD = 40.0


#: Accepted plant mass scales (0, MAX_MASS_SCALE] and damping [0, MAX_DAMPING] (N·m·s/rad, N·s/m).
MAX_MASS_SCALE = 100.0
MAX_DAMPING = 1e6


@dataclasses.dataclass(frozen=True)
class PlantParameters:
    """The plant's deviation from the nominal model (checked: finite, within documented ranges)."""

    mass_scale: float = 1.0
    damping_revolute: Optional[float] = None  # N m s/rad; None: URDF values
    damping_prismatic: Optional[float] = None  # N s/m; None: URDF values
    body_scales: tuple = ()  # ((link name, scale), ...) on top of mass_scale
    payload_mass: float = 0.0  # kg, a point mass at the task frame
    payload_com: tuple = (0.0, 0.0, 0.0)  # m, in the task frame
    joint_damping: tuple = ()  # ((joint or closure name, damping), ...)
    derating: float = 1.0  # fraction of the force range available

    def __post_init__(self) -> None:
        check_number(self.mass_scale, "mass-scale", 0.0, MAX_MASS_SCALE, low_open=True)
        for name, value in (("damping (revolute)", self.damping_revolute), ("damping (prismatic)", self.damping_prismatic)):
            if value is not None:
                check_number(value, name, 0.0, MAX_DAMPING)
        for name, value in self.body_scales:
            check_number(value, f"scale of {name}", 0.0, MAX_MASS_SCALE)
        for name, value in self.joint_damping:
            check_number(value, f"damping of {name}", 0.0, MAX_DAMPING)
        check_number(self.payload_mass, "payload", 0.0, 1e4)
        check_number(self.derating, "derating", 0.0, 1.0, low_open=True)

    @classmethod
    def from_member(cls, member) -> "PlantParameters":
        """The plant of one member of an uncertainty set (:class:`pmsing.uncertainty.Member`)."""
        return cls(member.mass_scale, member.damping_revolute, member.damping_prismatic, tuple(member.body_scales),
                   member.payload_mass, tuple(member.payload_com), tuple(member.joint_damping), member.derating)

    def describe(self) -> str:
        rev = "URDF" if self.damping_revolute is None else f"{self.damping_revolute:g}"
        pri = "URDF" if self.damping_prismatic is None else f"{self.damping_prismatic:g}"
        text = f"mass ×{self.mass_scale:g}, damping {rev} N·m·s/rad, {pri} N·s/m"
        if self.payload_mass:
            text += f", payload {self.payload_mass:g} kg"
        if self.body_scales or self.joint_damping or self.derating != 1.0:
            text += ", per-body/joint changes"
        return text


def payload_inertia(robot: ClosedChainRobot, mass: float, com) -> "pin.Inertia":
    """A point mass ``mass`` (kg) at ``com`` (m, task frame) as an inertia in the task frame's joint frame."""
    frame = robot.model.frames[robot.task.frame_id]
    lever = frame.placement.act(np.asarray(com, dtype=float))
    return pin.Inertia(float(mass), lever, np.zeros((3, 3)))


def member_inertias(robot: ClosedChainRobot, parameters: PlantParameters) -> list:
    """The plant's joint-body inertias: nominal × mass_scale × body scale, plus the payload."""
    scale = np.full(robot.model.njoints, float(parameters.mass_scale))
    for name, value in parameters.body_scales:
        scale[robot.body_joint(name)] *= value
    out = [robot.model.inertias[0]]
    for i in range(1, robot.model.njoints):
        inertia = robot.model.inertias[i]
        out.append(pin.Inertia(inertia.mass * scale[i], inertia.lever, inertia.inertia * scale[i]))
    if parameters.payload_mass:
        j = robot.model.frames[robot.task.frame_id].parentJoint
        out[j] = out[j] + payload_inertia(robot, parameters.payload_mass, parameters.payload_com)
    return out


def joint_damping_vector(robot: ClosedChainRobot, revolute: Optional[float], prismatic: Optional[float],
                         per_joint=()) -> np.ndarray:
    """Viscous damping per tree velocity (URDF values where the type's value is None)."""
    model = robot.model
    d = np.array(model.damping, dtype=float).copy()
    named = dict(per_joint)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nv != 1:
            continue
        name = joint.shortname()
        if name.startswith("JointModelR") and revolute is not None:
            d[joint.idx_v] = revolute
        if name.startswith("JointModelP") and prismatic is not None:
            d[joint.idx_v] = prismatic
        if model.names[j] in named:
            d[joint.idx_v] = named[model.names[j]]
    return d


def closure_damping_list(robot: ClosedChainRobot, revolute: Optional[float], per_joint=()) -> list:
    """(closure, d_c): the point and hinge closures' rotational damping, d_c = d / joints_in_series."""
    named = dict(per_joint)
    out = []
    for c in robot.closures:
        if c.rows in (3, 5):  # a point closure turns freely, a hinge about its axis
            per = named.get(c.name, revolute if revolute is not None else c.damping)
            if per > 0.0:
                out.append((c, per / c.joints_in_series))
    return out


def damping_matrix(model: "pin.Model", data: "pin.Data", q: np.ndarray, joint_damping: np.ndarray,
                   closure_damping: list) -> np.ndarray:
    """D (nv × nv) with generalized viscous force −D q̇: diagonal joint damping plus, per point or
    hinge closure, d_c Dᵀ D with D q̇ = ω_a − ω_b (a hinge: its axis component only)."""
    D = np.diag(joint_damping)
    if closure_damping:
        pin.computeJointJacobians(model, data, q)
        if any(c.rows == 5 for c, _ in closure_damping):
            pin.updateFramePlacements(model, data)
        for closure, d in closure_damping:
            R = closure.relative_rotation_jacobian(model, data)
            if closure.rows == 5:
                R = data.oMf[closure.frame_a].rotation[:, 2][None, :] @ R
            D += d * (R.T @ R)
    return D


class ClosedChainPlant:
    """The simulated machine: state (q, q̇) of the full tree."""

    def __init__(self, robot: ClosedChainRobot, parameters: PlantParameters = PlantParameters(),
                 substeps: int = 4) -> None:
        self.robot = robot
        self.parameters = parameters
        self.model = pin.Model(robot.model)
        for i, inertia in enumerate(member_inertias(robot, parameters)):
            if i:
                self.model.inertias[i] = inertia
        self.damping = joint_damping_vector(robot, parameters.damping_revolute, parameters.damping_prismatic,
                                            parameters.joint_damping)
        #: (closure, d_c): the point closures' rotational damping (N m s/rad) on ω_a − ω_b.
        self.closure_damping = closure_damping_list(robot, parameters.damping_revolute, parameters.joint_damping)
        self.force_min = parameters.derating * robot.force_min
        self.force_max = parameters.derating * robot.force_max
        self.data = self.model.createData()
        self.constraints = robot.rigid_constraint_models()
        for c in self.constraints:
            c.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(BAUMGARTE_KP, BAUMGARTE_KD))
        self.constraint_data = pin.StdVec_RigidConstraintData()
        for c in self.constraints:
            self.constraint_data.append(c.createData())
        pin.initConstraintDynamics(self.model, self.data, self.constraints, self.constraint_data)
        self.settings = pin.ProximalSettings(1e-12, 1e-10, 20)
        self.substeps = substeps
        self.q = robot.home_q.copy()
        self.v = np.zeros(self.model.nv)
        self.max_closure_drift = 0.0
        self.last_closure_drift = 0.0

    def __repr__(self) -> str:
        return f"ClosedChainPlant({self.robot.name!r}, {self.parameters.describe()})"

    def reset(self, x: np.ndarray, xdot: np.ndarray) -> None:
        """Start at task state (x, ẋ), on the nominal model's closed configuration."""
        state = self.robot.dynamics(x, xdot, self.robot.home_q)
        self.q, self.v = state.q.copy(), state.qdot.copy()

    def damping_force(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Generalized viscous forces of the tree joints and of the point closures' joints (N, N m)."""
        if not self.closure_damping:
            return -self.damping * v
        return -(damping_matrix(self.model, self.data, q, self.damping, self.closure_damping) @ v)

    def _acceleration(self, q: np.ndarray, v: np.ndarray, tau_tree: np.ndarray) -> np.ndarray:
        return pin.constraintDynamics(self.model, self.data, q, v, tau_tree + self.damping_force(q, v),
                                      self.constraints, self.constraint_data, self.settings)

    def step(self, tau_active: np.ndarray, dt: float) -> np.ndarray:
        """Advance by dt with actuator forces held (saturated); returns the applied forces."""
        applied = np.clip(tau_active, self.force_min, self.force_max)
        tau_tree = np.zeros(self.model.nv)
        tau_tree[self.robot.active_idx_v] = applied
        h = dt / self.substeps
        model = self.model
        for _ in range(self.substeps):
            q, v = self.q, self.v
            a1 = self._acceleration(q, v, tau_tree)
            q2, v2 = pin.integrate(model, q, 0.5 * h * v), v + 0.5 * h * a1
            a2 = self._acceleration(q2, v2, tau_tree)
            q3, v3 = pin.integrate(model, q, 0.5 * h * v2), v + 0.5 * h * a2
            a3 = self._acceleration(q3, v3, tau_tree)
            q4, v4 = pin.integrate(model, q, h * v3), v + h * a3
            a4 = self._acceleration(q4, v4, tau_tree)
            self.q = pin.integrate(model, q, h / 6.0 * (v + 2 * v2 + 2 * v3 + v4))
            self.v = v + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        self.last_closure_drift = self.closure_drift()
        self.max_closure_drift = max(self.max_closure_drift, self.last_closure_drift)
        return applied

    def closure_drift(self) -> float:
        """Largest closure residual now (m, rad)."""
        pin.framesForwardKinematics(self.model, self.data, self.q)
        return max((float(np.max(np.abs(c.residual(self.data)))) for c in self.robot.closures), default=0.0)

    def measure(self) -> tuple[np.ndarray, np.ndarray]:
        """Task coordinates and velocity of the task frame (the redundant sensors of ch. 1)."""
        pin.computeJointJacobians(self.model, self.data, self.q)
        pin.updateFramePlacements(self.model, self.data)
        x = self.robot.task.coordinates(self.data, self.q)
        xdot = self.robot.task.jacobian(self.model, self.data) @ self.v
        return x, xdot
