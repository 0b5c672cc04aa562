"""Loop closures: two frames of the tree that must coincide, as points (3 rows), as a hinge (5 rows)
or as frames (6 rows).

Rows are expressed in world axes. For a point closure, c(q) = p_a − p_b and ċ = (J_a − J_b)_lin q̇;
for a frame closure, the rotation rows use log3(R_a R_bᵀ) and (J_a − J_b)_ang. The drift
γ = J̇ q̇ is the difference of the two frames' classical accelerations at q̈ = 0.

A ``revolute`` closure is a hinge about the frames' common z axis: the origins coincide and the axes
align, leaving the rotation about the axis free. Its rows are p_a − p_b and the two components of
z_b across frame a, c_4 = x_a·z_b and c_5 = y_a·z_b (both zero when z_b = z_a). With Δω = ω_a − ω_b,
d(u_a·z_b)/dt = (u_a × z_b)·Δω for u = x, y, so the Jacobian rows are (u_a × z_b)ᵀ (J_a − J_b)_ang and
the drift is ((ω_a × u_a) × z_b + u_a × (ω_b × z_b))·Δω + (u_a × z_b)·Δω̇|_{q̈=0}. At alignment the rows
are −y_a·Δω and x_a·Δω: the two angular velocity components across the hinge.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .task_space import LWA, FramePlacements


#: Constraint rows per closure type.
CLOSURE_ROWS = {"point": 3, "revolute": 5, "frame": 6}
#: Distance (m) along the hinge axis of the second point pair that stands for a revolute closure in
#: Pinocchio's constrained dynamics (two point contacts: six rows, one of them redundant).
HINGE_POINT_OFFSET = 0.1


class LoopClosure:
    """Closure between frames ``frame_a`` and ``frame_b`` of a Pinocchio model."""

    def __init__(self, name: str, closure_type: str, frame_a: int, frame_b: int, model: pin.Model,
                 damping: float = 0.0, joints_in_series: int = 1) -> None:
        self.name = name
        self.type = closure_type
        self.frame_a = frame_a
        self.frame_b = frame_b
        self.rows = CLOSURE_ROWS[closure_type]
        #: A point closure is a rotational joint: its viscous damping (N m s/rad per joint) and the
        #: number of such joints in series it stands for (see :class:`ClosureDeclaration`).
        self.damping = float(damping)
        self.joints_in_series = int(joints_in_series)
        self._names = (model.frames[frame_a].name, model.frames[frame_b].name)
        self._placements = None  # live views of both frames (FramePlacements), never pickled

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state["_placements"] = None
        return state

    def __repr__(self) -> str:
        return f"LoopClosure({self.name!r}, {self.type}, {self._names[0]!r} = {self._names[1]!r})"

    def residual(self, data: pin.Data) -> np.ndarray:
        """c(q) in world axes (m, rad); frame placements up to date."""
        (t_a, R_a, _), (t_b, R_b, _) = FramePlacements.of(self, data, (self.frame_a, self.frame_b))
        if self.rows == 3:
            return t_a - t_b
        if self.rows == 5:
            z_b = R_b[:, 2]
            return np.concatenate([t_a - t_b, [R_a[:, 0] @ z_b, R_a[:, 1] @ z_b]])
        return np.concatenate([t_a - t_b, pin.log3(R_a @ R_b.T)])

    def jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """∂c/∂q in the tangent space (rows × nv); joint Jacobians up to date."""
        diff = pin.getFrameJacobian(model, data, self.frame_a, LWA) - pin.getFrameJacobian(
            model, data, self.frame_b, LWA
        )
        if self.rows == 5:
            return np.vstack([diff[:3], self._hinge_directions(data) @ diff[3:]])
        return diff[: self.rows]

    def _hinge_directions(self, data: pin.Data) -> np.ndarray:
        """(x_a × z_b, y_a × z_b) as rows: the revolute rows' sensitivity to ω_a − ω_b."""
        R_a, z_b = data.oMf[self.frame_a].rotation, data.oMf[self.frame_b].rotation[:, 2]
        return np.array([np.cross(R_a[:, 0], z_b), np.cross(R_a[:, 1], z_b)])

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
        if self.rows == 5:
            w_a = pin.getFrameVelocity(model, data, self.frame_a, LWA).angular
            w_b = pin.getFrameVelocity(model, data, self.frame_b, LWA).angular
            R_a, z_b = data.oMf[self.frame_a].rotation, data.oMf[self.frame_b].rotation[:, 2]
            dz_b = np.cross(w_b, z_b)
            rows = []
            for k in (0, 1):
                u = R_a[:, k]
                du = np.cross(w_a, u)
                rows.append((np.cross(du, z_b) + np.cross(u, dz_b)) @ (w_a - w_b) + np.cross(u, z_b) @ angular)
            return np.concatenate([linear, rows])
        return np.concatenate([linear, angular])

    def relative_rotation_jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """D (3 × nv) with ω_a − ω_b = D q̇ (world axes); joint Jacobians up to date."""
        return (pin.getFrameJacobian(model, data, self.frame_a, LWA)[3:]
                - pin.getFrameJacobian(model, data, self.frame_b, LWA)[3:])

    def rigid_constraint_models(self, model: pin.Model) -> list[pin.RigidConstraintModel]:
        """The same closure as Pinocchio ``RigidConstraintModel``s (for constrained dynamics): one 3-D or
        6-D contact; a hinge as two 3-D contacts, at the origins and HINGE_POINT_OFFSET along the axis
        (an independent formulation of the 5-row closure: six rows, one redundant)."""
        fa, fb = model.frames[self.frame_a], model.frames[self.frame_b]
        if self.rows == 5:
            along = pin.SE3(np.eye(3), np.array([0.0, 0.0, HINGE_POINT_OFFSET]))
            pairs = [(fa.placement, fb.placement), (fa.placement * along, fb.placement * along)]
            kind = pin.ContactType.CONTACT_3D
        else:
            pairs = [(fa.placement, fb.placement)]
            kind = pin.ContactType.CONTACT_3D if self.rows == 3 else pin.ContactType.CONTACT_6D
        out = []
        for k, (placement_a, placement_b) in enumerate(pairs):
            constraint = pin.RigidConstraintModel(kind, model, fa.parentJoint, placement_a, fb.parentJoint,
                                                  placement_b, pin.ReferenceFrame.LOCAL)
            constraint.name = self.name if k == 0 else f"{self.name}_axis"
            out.append(constraint)
        return out
