"""Task coordinates x of a closed chain and their velocities.

Conventions (all vectors in world axes):

* ``TranslationTask``: x = selected world coordinates of the task frame's origin (m); ẋ their rates.
* ``SE3Task``: x = [p (m); quaternion (qx, qy, qz, qw)] of the task frame in the world; the velocity is
  the twist [v; ω] of the task frame at its origin in world-aligned axes (Pinocchio's
  LOCAL_WORLD_ALIGNED), and ẍ = [dv/dt; dω/dt]. Its tangent dimension is 6.
* ``SE2Task``: x = [px, py, θ] of the task frame in the world x-y plane, θ its rotation about world z
  (rad, atan2 of the frame's x axis); ẋ = [vx, vy, ωz]. For planar robots whose task frame turns
  about z only (the 3-RRR); θ differences are wrapped to (−π, π].
* ``JointTask``: x = the actuated joints' positions (open chains, task space = joint space).

Every task exposes, at a configuration already processed by Pinocchio, its coordinates, a residual
against target coordinates (in the tangent space), its Jacobian rows J_x (ẋ = J_x q̇) and its drift
γ_x = J̇_x q̇ (the task acceleration when q̈ = 0).
"""

from __future__ import annotations

import abc
from typing import Sequence

import numpy as np
import pinocchio as pin

from .exceptions import TaskCoordinateError

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: Accepted deviation of a user quaternion's norm from 1 before it is normalised.
QUATERNION_NORM_TOLERANCE = 1e-3

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


class FramePlacements:
    """Live views of frames' world placements in one ``pin.Data``: (translation, rotation) per frame.

    Pinocchio's ``data.oMf[i].translation`` is a numpy view of the Data's own memory, so it shows every
    later ``updateFramePlacements`` — but looking it up costs ≈ 1 µs per frame, more than the closure
    or task residual itself. An owner (a closure, a task) keeps one instance per Data and reads the
    views. The instance holds the Data, so the memory the views point into outlives them; it is not
    pickled (the views would be copies, frozen): owners drop it from their state.
    """

    __slots__ = ("data", "views")

    def __init__(self, data: pin.Data, frame_ids: Sequence[int]) -> None:
        self.data = data
        placements = [data.oMf[i] for i in frame_ids]
        # (Keep the SE3 element references too: the views are into their storage inside data.)
        self.views = [(p.translation, p.rotation, p) for p in placements]

    @staticmethod
    def of(owner, data: pin.Data, frame_ids: Sequence[int]) -> list:
        """The views for ``data``, cached on ``owner`` as ``_placements`` (rebuilt for another Data)."""
        cached = owner._placements
        if cached is None or cached.data is not data:
            cached = owner._placements = FramePlacements(data, frame_ids)
        return cached.views


class TaskSpace(abc.ABC):
    """Independent task coordinates of a robot."""

    #: Tangent dimension n (size of ẋ, ẍ, rows of M).
    dim: int
    #: Number of numbers in a coordinate vector x.
    coordinate_size: int
    #: Names of the coordinates of x, in order.
    coordinate_names: tuple[str, ...]
    #: Names of the components of ẋ, in order.
    velocity_names: tuple[str, ...]

    def parse(self, values: Sequence[float], what: str = "task coordinates") -> np.ndarray:
        """Check and normalise user coordinates; raises :class:`TaskCoordinateError`."""
        x = np.asarray(values, dtype=float).reshape(-1)
        if x.size != self.coordinate_size:
            raise TaskCoordinateError(
                f"{what}: expected {self.coordinate_size} numbers "
                f"({','.join(self.coordinate_names)}), got {x.size}"
            )
        if not np.all(np.isfinite(x)):
            raise TaskCoordinateError(f"{what}: contains a non-finite number")
        return x

    def parse_velocity(self, values: Sequence[float]) -> np.ndarray:
        """Check a task velocity ẋ (tangent vector)."""
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.size != self.dim:
            raise TaskCoordinateError(
                f"task velocity: expected {self.dim} numbers ({','.join(self.velocity_names)}), got {v.size}"
            )
        if not np.all(np.isfinite(v)):
            raise TaskCoordinateError("task velocity: contains a non-finite number")
        return v

    #: Live frame views of the last Data seen (:class:`FramePlacements`); never pickled.
    _placements = None

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state.pop("_placements", None)
        return state

    #: Components of a tangent vector that are positions (m) and rotations (rad); a task with no
    #: rotation lists every component as position (joint tasks: their own units).
    position_rows: slice = slice(None)
    rotation_rows: slice = slice(0, 0)

    def integrate(self, x: np.ndarray, dx: np.ndarray) -> np.ndarray:
        """x ⊕ dx: move coordinates along a tangent vector (exact on the task manifold)."""
        return np.asarray(x, dtype=float) + dx

    def difference(self, x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        """x1 ⊖ x0: the tangent vector from x0 to x1."""
        return np.asarray(x1, dtype=float) - x0

    @abc.abstractmethod
    def coordinates(self, data: pin.Data, q: np.ndarray) -> np.ndarray:
        """x at a configuration whose frame placements are up to date."""

    @abc.abstractmethod
    def residual(self, data: pin.Data, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        """x(q) ⊖ x in the tangent space (frame placements up to date)."""

    @abc.abstractmethod
    def jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """J_x (dim × nv) with joint Jacobians up to date."""

    @abc.abstractmethod
    def drift(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """γ_x = J̇_x q̇ after ``forwardKinematics(q, q̇, 0)``."""


class TranslationTask(TaskSpace):
    """Selected world coordinates of a frame's origin (planar leg pair: axes x, y)."""

    def __init__(self, frame_id: int, frame_name: str, axes: Sequence[str]) -> None:
        self.frame_id = frame_id
        self.frame_name = frame_name
        self.axes = tuple(axes)
        self._rows = np.array([_AXIS_INDEX[a] for a in self.axes])
        self.dim = len(self.axes)
        self.coordinate_size = self.dim
        self.coordinate_names = self.axes
        self.velocity_names = tuple(f"v{a}" for a in self.axes)

    def __repr__(self) -> str:
        return f"TranslationTask(frame={self.frame_name!r}, axes={self.axes})"

    def coordinates(self, data: pin.Data, q: np.ndarray) -> np.ndarray:
        return data.oMf[self.frame_id].translation[self._rows].copy()

    def residual(self, data: pin.Data, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        return FramePlacements.of(self, data, (self.frame_id,))[0][0][self._rows] - x

    def jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        return pin.getFrameJacobian(model, data, self.frame_id, LWA)[self._rows]

    def drift(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        return pin.getFrameClassicalAcceleration(model, data, self.frame_id, LWA).linear[self._rows]


class SE3Task(TaskSpace):
    """Full pose of a frame: x = [p; qx, qy, qz, qw], velocity = twist [v; ω] in world axes."""

    dim = 6
    coordinate_size = 7
    coordinate_names = ("px", "py", "pz", "qx", "qy", "qz", "qw")
    velocity_names = ("vx", "vy", "vz", "wx", "wy", "wz")
    position_rows = slice(0, 3)
    rotation_rows = slice(3, 6)

    def __init__(self, frame_id: int, frame_name: str) -> None:
        self.frame_id = frame_id
        self.frame_name = frame_name

    def __repr__(self) -> str:
        return f"SE3Task(frame={self.frame_name!r})"

    def parse(self, values: Sequence[float], what: str = "task coordinates") -> np.ndarray:
        x = super().parse(values, what)
        norm = np.linalg.norm(x[3:])
        if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
            raise TaskCoordinateError(
                f"{what}: quaternion (qx,qy,qz,qw) has norm {norm:.6g}, not 1 (tolerance "
                f"{QUATERNION_NORM_TOLERANCE})"
            )
        x[3:] /= norm
        return x

    @staticmethod
    def rotation(x: np.ndarray) -> np.ndarray:
        """Rotation matrix R (world ← frame) of coordinates x."""
        return pin.Quaternion(x[6], x[3], x[4], x[5]).normalized().toRotationMatrix()

    @staticmethod
    def from_pose(translation: np.ndarray, rotation: np.ndarray) -> np.ndarray:
        quat = pin.Quaternion(rotation).coeffs()  # (x, y, z, w)
        if quat[3] < 0.0:  # one sign convention for the double cover
            quat = -quat
        return np.concatenate([translation, quat])

    def integrate(self, x: np.ndarray, dx: np.ndarray) -> np.ndarray:
        # Twist components are in world axes: R ← exp(δθ) R.
        rotation = pin.exp3(np.asarray(dx[3:], dtype=float)) @ self.rotation(x)
        return self.from_pose(x[:3] + dx[:3], rotation)

    def difference(self, x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        rotation = self.rotation(x1) @ self.rotation(x0).T
        return np.concatenate([x1[:3] - x0[:3], pin.log3(rotation)])

    def coordinates(self, data: pin.Data, q: np.ndarray) -> np.ndarray:
        placement = data.oMf[self.frame_id]
        return self.from_pose(placement.translation, placement.rotation)

    def residual(self, data: pin.Data, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        translation, rotation, _ = FramePlacements.of(self, data, (self.frame_id,))[0]
        rotation_error = rotation @ self.rotation(x).T
        return np.concatenate([translation - x[:3], pin.log3(rotation_error)])

    def jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        return pin.getFrameJacobian(model, data, self.frame_id, LWA)

    def drift(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        linear = pin.getFrameClassicalAcceleration(model, data, self.frame_id, LWA).linear
        angular = pin.getFrameAcceleration(model, data, self.frame_id, LWA).angular
        return np.concatenate([linear, angular])


def _wrap(angle: float) -> float:
    """An angle in (−π, π]."""
    return float(angle - 2.0 * np.pi * np.ceil((angle - np.pi) / (2.0 * np.pi)))


class SE2Task(TaskSpace):
    """Planar pose of a frame: x = [px, py, θ] in the world x-y plane, θ about world z."""

    dim = 3
    coordinate_size = 3
    coordinate_names = ("x", "y", "theta")
    velocity_names = ("vx", "vy", "wz")
    position_rows = slice(0, 2)
    rotation_rows = slice(2, 3)
    _ROWS = np.array([0, 1, 5])  # vx, vy, ωz of the LOCAL_WORLD_ALIGNED twist

    def __init__(self, frame_id: int, frame_name: str) -> None:
        self.frame_id = frame_id
        self.frame_name = frame_name

    def __repr__(self) -> str:
        return f"SE2Task(frame={self.frame_name!r})"

    @staticmethod
    def angle(rotation: np.ndarray) -> float:
        return float(np.arctan2(rotation[1, 0], rotation[0, 0]))

    def difference(self, x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        d = np.asarray(x1, dtype=float) - x0
        d[2] = _wrap(d[2])
        return d

    def coordinates(self, data: pin.Data, q: np.ndarray) -> np.ndarray:
        placement = data.oMf[self.frame_id]
        return np.array([placement.translation[0], placement.translation[1], self.angle(placement.rotation)])

    def residual(self, data: pin.Data, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        translation, rotation, _ = FramePlacements.of(self, data, (self.frame_id,))[0]
        return np.array([translation[0] - x[0], translation[1] - x[1], _wrap(self.angle(rotation) - x[2])])

    def jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        return pin.getFrameJacobian(model, data, self.frame_id, LWA)[self._ROWS]

    def drift(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        linear = pin.getFrameClassicalAcceleration(model, data, self.frame_id, LWA).linear
        angular = pin.getFrameAcceleration(model, data, self.frame_id, LWA).angular
        return np.array([linear[0], linear[1], angular[2]])


class JointTask(TaskSpace):
    """Task coordinates = positions of the actuated one-DOF joints (open chains)."""

    def __init__(self, joint_names: Sequence[str], idx_q: Sequence[int], idx_v: Sequence[int], nv: int) -> None:
        self.joint_names = tuple(joint_names)
        self.idx_q = np.asarray(idx_q, dtype=int)
        self.idx_v = np.asarray(idx_v, dtype=int)
        self.dim = len(self.joint_names)
        self.coordinate_size = self.dim
        self.coordinate_names = self.joint_names
        self.velocity_names = tuple(f"d{n}" for n in self.joint_names)
        self._selection = np.zeros((self.dim, nv))
        self._selection[np.arange(self.dim), self.idx_v] = 1.0

    def __repr__(self) -> str:
        return f"JointTask(joints={self.joint_names})"

    def coordinates(self, data: pin.Data, q: np.ndarray) -> np.ndarray:
        return q[self.idx_q].copy()

    def residual(self, data: pin.Data, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        return q[self.idx_q] - x

    def jacobian(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        return self._selection

    def drift(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        return np.zeros(self.dim)
