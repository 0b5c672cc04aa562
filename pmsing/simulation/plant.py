"""The plant: the full URDF tree with its loop closures, simulated by constrained forward dynamics.

The controllers use pmsing's reduced task-space model of the *nominal* robot; the plant is a second,
independent model — the tree with the closures as Pinocchio ``RigidConstraintModel``s, advanced by
``constraintDynamics`` — with "actual" parameters (thesis ch. 3):

* every link's and the payload's mass and rotational inertia scaled by ``mass_scale``;
* viscous damping τ_d = −d q̇ at every revolute and prismatic joint, passive ones too (URDF
  ``<dynamics damping>``, or an override for all revolute / all prismatic joints); a point closure
  is a rotational joint too (the leg pair's end-effector joints, a Stewart leg's spherical joint):
  a torque −d_c (ω_a − ω_b) between its two bodies, τ = −d_c Dᵀ D q̇ with ω_a − ω_b = D q̇, where
  d_c = d / joints_in_series (the closure's declared damping, or the revolute override);
* actuator saturation: commanded forces are clipped to [τ_min, τ_max];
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

    def __post_init__(self) -> None:
        check_number(self.mass_scale, "mass-scale", 0.0, MAX_MASS_SCALE, low_open=True)
        for name, value in (("damping (revolute)", self.damping_revolute), ("damping (prismatic)", self.damping_prismatic)):
            if value is not None:
                check_number(value, name, 0.0, MAX_DAMPING)

    def describe(self) -> str:
        rev = "URDF" if self.damping_revolute is None else f"{self.damping_revolute:g}"
        pri = "URDF" if self.damping_prismatic is None else f"{self.damping_prismatic:g}"
        return f"mass ×{self.mass_scale:g}, damping {rev} N·m·s/rad, {pri} N·s/m"


class ClosedChainPlant:
    """The simulated machine: state (q, q̇) of the full tree."""

    def __init__(self, robot: ClosedChainRobot, parameters: PlantParameters = PlantParameters(),
                 substeps: int = 4) -> None:
        self.robot = robot
        self.parameters = parameters
        self.model = pin.Model(robot.model)
        for i in range(1, self.model.njoints):
            inertia = self.model.inertias[i]
            self.model.inertias[i] = pin.Inertia(inertia.mass * parameters.mass_scale, inertia.lever,
                                                 inertia.inertia * parameters.mass_scale)
        self.damping = self._damping_vector()
        #: (closure, d_c): the point closures' rotational damping (N m s/rad) on ω_a − ω_b.
        self.closure_damping = []
        for c in robot.closures:
            if c.rows in (3, 5):  # a point closure turns freely, a hinge about its axis
                per_joint = parameters.damping_revolute if parameters.damping_revolute is not None else c.damping
                if per_joint > 0.0:
                    self.closure_damping.append((c, per_joint / c.joints_in_series))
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

    def _damping_vector(self) -> np.ndarray:
        d = np.array(self.model.damping, dtype=float).copy()
        p = self.parameters
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            name = joint.shortname()
            if joint.nv != 1:
                continue
            if name.startswith("JointModelR") and p.damping_revolute is not None:
                d[joint.idx_v] = p.damping_revolute
            if name.startswith("JointModelP") and p.damping_prismatic is not None:
                d[joint.idx_v] = p.damping_prismatic
        return d

    def reset(self, x: np.ndarray, xdot: np.ndarray) -> None:
        """Start at task state (x, ẋ), on the nominal model's closed configuration."""
        state = self.robot.dynamics(x, xdot, self.robot.home_q)
        self.q, self.v = state.q.copy(), state.qdot.copy()

    def damping_force(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Generalized viscous forces of the tree joints and of the point closures' joints (N, N m)."""
        tau = -self.damping * v
        if self.closure_damping:
            pin.computeJointJacobians(self.model, self.data, q)
            if any(c.rows == 5 for c, _ in self.closure_damping):
                pin.updateFramePlacements(self.model, self.data)
            for closure, d in self.closure_damping:
                D = closure.relative_rotation_jacobian(self.model, self.data)
                if closure.rows == 5:  # the hinge's rotation only: (z_a·(ω_a − ω_b)) z_a
                    D = self.data.oMf[closure.frame_a].rotation[:, 2][None, :] @ D
                tau -= d * (D.T @ (D @ v))
        return tau

    def _acceleration(self, q: np.ndarray, v: np.ndarray, tau_tree: np.ndarray) -> np.ndarray:
        return pin.constraintDynamics(self.model, self.data, q, v, tau_tree + self.damping_force(q, v),
                                      self.constraints, self.constraint_data, self.settings)

    def step(self, tau_active: np.ndarray, dt: float) -> np.ndarray:
        """Advance by dt with actuator forces held (saturated); returns the applied forces."""
        applied = np.clip(tau_active, self.robot.force_min, self.robot.force_max)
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
