"""Loop closures: two frames of the tree that must coincide, as points (3 rows) or frames (6 rows).

Rows are expressed in world axes. For a point closure, c(q) = p_a − p_b and ċ = (J_a − J_b)_lin q̇;
for a frame closure, the rotation rows use log3(R_a R_bᵀ) and (J_a − J_b)_ang. The drift
γ = J̇ q̇ is the difference of the two frames' classical accelerations at q̈ = 0.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .task_space import LWA


class LoopClosure:
    """Closure between frames ``frame_a`` and ``frame_b`` of a Pinocchio model."""

    def __init__(self, name: str, closure_type: str, frame_a: int, frame_b: int, model: pin.Model,
                 damping: float = 0.0, joints_in_series: int = 1) -> None:
        self.name = name
        self.type = closure_type
        self.frame_a = frame_a
        self.frame_b = frame_b
        self.rows = 3 if closure_type == "point" else 6
        #: A point closure is a rotational joint: its viscous damping (N m s/rad per joint) and the
        #: number of such joints in series it stands for (see :class:`ClosureDeclaration`).
        self.damping = float(damping)
        self.joints_in_series = int(joints_in_series)
        self._names = (model.frames[frame_a].name, model.frames[frame_b].name)

    def __repr__(self) -> str:
        return f"LoopClosure({self.name!r}, {self.type}, {self._names[0]!r} = {self._names[1]!r})"

    def residual(self, data: pin.Data) -> np.ndarray:
        """c(q) in world axes (m, rad); frame placements up to date."""
        a, b = data.oMf[self.frame_a], data.oMf[self.frame_b]
        if self.rows == 3:
            return a.translation - b.translation
        return np.concatenate([a.translation - b.translation, pin.log3(a.rotation @ b.rotation.T)])

    def jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """∂c/∂q in the tangent space (rows × nv); joint Jacobians up to date."""
        diff = pin.getFrameJacobian(model, data, self.frame_a, LWA) - pin.getFrameJacobian(
            model, data, self.frame_b, LWA
        )
        return diff[: self.rows]

    def drift(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """γ = J̇ q̇ after ``forwardKinematics(q, q̇, 0)``."""
        linear = (
            pin.getFrameClassicalAcceleration(model, data, self.frame_a, LWA).linear
            - pin.getFrameClassicalAcceleration(model, data, self.frame_b, LWA).linear
        )
        if self.rows == 3:
            return linear
        angular = (
            pin.getFrameAcceleration(model, data, self.frame_a, LWA).angular
            - pin.getFrameAcceleration(model, data, self.frame_b, LWA).angular
        )
        return np.concatenate([linear, angular])

    def relative_rotation_jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """D (3 × nv) with ω_a − ω_b = D q̇ (world axes); joint Jacobians up to date."""
        return (pin.getFrameJacobian(model, data, self.frame_a, LWA)[3:]
                - pin.getFrameJacobian(model, data, self.frame_b, LWA)[3:])

    def rigid_constraint_model(self, model: pin.Model) -> pin.RigidConstraintModel:
        """The same closure as Pinocchio's ``RigidConstraintModel`` (for constrained dynamics)."""
        fa, fb = model.frames[self.frame_a], model.frames[self.frame_b]
        kind = pin.ContactType.CONTACT_3D if self.rows == 3 else pin.ContactType.CONTACT_6D
        constraint = pin.RigidConstraintModel(
            kind, model, fa.parentJoint, fa.placement, fb.parentJoint, fb.placement, pin.ReferenceFrame.LOCAL
        )
        constraint.name = self.name
        return constraint
