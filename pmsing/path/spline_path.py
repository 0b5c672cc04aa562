"""Waypoint splines: cubic splines through task-space waypoints (C², so no r″ jumps).

``SplinePath`` interpolates vector coordinates (translation or joint tasks) with SciPy's
``CubicSpline``, whose derivatives are exact. ``SE3SplinePath`` interpolates positions the same way
and orientations as R(s) = Exp(φ(s)) R₀ with φ a cubic spline of rotation vectors (world axes) through
φ_k = Log(R_k R₀ᵀ). Its angular velocity per unit s is ω_s = J_l(φ) φ′ (J_l the left Jacobian of
SO(3)) and ω_s′ = J̇_l φ′ + J_l φ″, both continuous because φ is C²; formulas below are exact, with
Taylor series near φ = 0 where the closed forms cancel.
"""

from __future__ import annotations

import bisect
from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from scipy.interpolate import CubicSpline
import pinocchio as pin

from .base import Path, as_matrix, validate_range
from .exceptions import PathSpecError

#: Below this rotation angle (rad) the left Jacobian uses its Taylor series.
SMALL_ANGLE = 1e-2
#: Orientation waypoints must stay within this angle of the first (rad): Log is unique below π.
MAX_WAYPOINT_ANGLE = 0.95 * np.pi
BOUNDARY_CONDITIONS = ("not-a-knot", "natural", "clamped")
#: Most waypoints of one spline (bounds memory and time on untrusted files).
MAX_WAYPOINTS = 100_000


def _knots(knots: Optional[Sequence[float]], count: int, name: str) -> np.ndarray:
    if count < 2:
        raise PathSpecError(f"{name}: a spline needs at least 2 waypoints, got {count}")
    if count > MAX_WAYPOINTS:
        raise PathSpecError(f"{name}: {count} waypoints exceed the limit of {MAX_WAYPOINTS}")
    if knots is None:
        return np.arange(count, dtype=float)
    try:
        array = np.asarray(knots, dtype=float).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        raise PathSpecError(f"{name}: knots must be a list of numbers") from None
    if array.size != count:
        raise PathSpecError(f"{name}: {count} waypoints need {count} knots, got {array.size}")
    if not np.all(np.isfinite(array)) or np.any(np.diff(array) <= 0):
        raise PathSpecError(f"{name}: knots must be finite and strictly increasing")
    return array


def _spline(knots: np.ndarray, values: np.ndarray, boundary: str, name: str) -> "CubicSpline":
    if boundary not in BOUNDARY_CONDITIONS:
        raise PathSpecError(f"{name}: boundary '{boundary[:40]}' is not one of {', '.join(BOUNDARY_CONDITIONS)}")
    if boundary == "not-a-knot" and len(knots) < 4:
        boundary = "natural"  # not-a-knot needs four points; natural is the usual fallback
    from scipy.interpolate import CubicSpline  # here only: scipy.interpolate takes 0.2 s to import

    return CubicSpline(knots, values, axis=0, bc_type=boundary)


class SplinePath(Path):
    """Cubic spline through vector waypoints at increasing knots (default 0, 1, 2, …)."""

    def __init__(self, waypoints: Sequence[Sequence[float]], knots: Optional[Sequence[float]] = None,
                 boundary: str = "not-a-knot", name: str = "spline", kind: str = "vector") -> None:
        self.name, self.kind = name, kind
        points = as_matrix(waypoints, f"{name} waypoints")
        self.knots = _knots(knots, len(points), name)
        self.s_start, self.s_end = validate_range(self.knots[0], self.knots[-1], name)
        self.dim = self.coordinate_size = points.shape[1]
        self._r = _spline(self.knots, points, boundary, name)
        self._dr, self._ddr = self._r.derivative(1), self._r.derivative(2)
        self._stacked = _StackedCubic(self._r, self._dr, self._ddr)

    def derivatives(self, s: float, side: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._stacked(float(s))

    def position(self, s: float) -> np.ndarray:
        return self._r(s)

    def first(self, s: float) -> np.ndarray:
        return self._dr(s)

    def second(self, s: float, side: int = 0) -> np.ndarray:
        return self._ddr(s)

    def sample(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.asarray(s, dtype=float)
        return self._r(s), self._dr(s), self._ddr(s)


class _StackedCubic:
    """r, r′, r″ of a cubic :class:`~scipy.interpolate.CubicSpline` at one s with one interval
    lookup and one pass over the stacked coefficients — the values SciPy's ``PPoly.__call__`` gives
    for the spline and its two derivative polynomials (tested equal), at a fifth of the cost.

    SciPy evaluates a piece as the power sum Σ_p c_p z^p in increasing p (z = s − x_i, the powers by
    repeated multiplication, interval i with x_i ≤ s < x_{i+1}, the end ones extended); the columns
    here are [r | r′ | r″] and each term is added only to the columns whose polynomial has it, so
    every column sees SciPy's operations in SciPy's order.
    """

    def __init__(self, r, dr, ddr) -> None:
        dim = r.c.shape[2]
        self.dim, self.breaks = dim, r.x.tolist()
        pieces = r.c.shape[1]
        # powers[p, i] = coefficient of z^p on piece i for the columns that have it (zeros elsewhere,
        # never added).
        powers = np.zeros((4, pieces, 3 * dim))
        for block, poly in enumerate((r, dr, ddr)):
            c = poly.c  # (order, pieces, dim), highest power first
            for p in range(c.shape[0]):
                powers[p, :, block * dim:(block + 1) * dim] = c[c.shape[0] - 1 - p]
        self.powers = powers

    def __call__(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        breaks, dim = self.breaks, self.dim
        i = min(max(bisect.bisect_right(breaks, s) - 1, 0), len(breaks) - 2)
        z = s - breaks[i]
        c = self.powers[:, i]
        out = 0.0 + c[0]
        out += c[1] * z
        z2 = z * z
        out[:2 * dim] += c[2, :2 * dim] * z2  # r and r′ (r″ is linear)
        out[:dim] += c[3, :dim] * (z2 * z)  # r only
        return out[:dim], out[dim:2 * dim], out[2 * dim:]


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def left_jacobian_terms(phi: np.ndarray) -> tuple[float, float, float, float]:
    """a, b, a′/θ, b′/θ of J_l(φ) = I + a [φ]× + b [φ]×² (θ = ‖φ‖; derivatives wrt θ)."""
    theta = float(np.linalg.norm(phi))
    t2 = theta * theta
    if theta < SMALL_ANGLE:
        return (0.5 - t2 / 24 + t2 * t2 / 720, 1 / 6 - t2 / 120 + t2 * t2 / 5040,
                -1 / 12 + t2 / 180 - t2 * t2 / 6720, -1 / 60 + t2 / 1260 - t2 * t2 / 60480)
    c, s = np.cos(theta), np.sin(theta)
    a = (1 - c) / t2
    b = (theta - s) / (t2 * theta)
    da = (theta * s - 2 * (1 - c)) / (t2 * t2)
    db = ((1 - c) * theta - 3 * (theta - s)) / (t2 * t2 * theta)
    return a, b, da, db


class SE3SplinePath(Path):
    """Pose path: cubic position spline and rotation-vector orientation spline (see module doc)."""

    kind = "se3"
    dim = 6
    coordinate_size = 7

    def __init__(self, positions: Sequence[Sequence[float]], orientations: Sequence[Sequence[float]],
                 knots: Optional[Sequence[float]] = None, boundary: str = "not-a-knot", name: str = "se3") -> None:
        self.name = name
        points = as_matrix(positions, f"{name} positions", 3)
        quats = as_matrix(orientations, f"{name} orientations", 4)
        if len(quats) != len(points):
            raise PathSpecError(f"{name}: {len(points)} positions but {len(quats)} orientations")
        norms = np.linalg.norm(quats, axis=1)
        if np.any(np.abs(norms - 1.0) > 1e-3):
            k = int(np.argmax(np.abs(norms - 1.0)))
            raise PathSpecError(f"{name}: orientation {k + 1} (qx,qy,qz,qw) has norm {norms[k]:.6g}, not 1")
        self.knots = _knots(knots, len(points), name)
        self.s_start, self.s_end = validate_range(self.knots[0], self.knots[-1], name)
        rotations = [pin.Quaternion(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix() for q in quats]
        self.rotation_start = rotations[0]
        phis = np.array([pin.log3(R @ self.rotation_start.T) for R in rotations])
        angles = np.linalg.norm(phis, axis=1)
        if np.any(angles > MAX_WAYPOINT_ANGLE):
            k = int(np.argmax(angles))
            raise PathSpecError(f"{name}: orientation {k + 1} is {np.degrees(angles[k]):.1f}° from the first; "
                                f"keep within {np.degrees(MAX_WAYPOINT_ANGLE):.0f}° (split the path)")
        self._p = _spline(self.knots, points, boundary, name)
        self._phi = _spline(self.knots, phis, boundary, name)
        self._dp, self._ddp = self._p.derivative(1), self._p.derivative(2)
        self._dphi, self._ddphi = self._phi.derivative(1), self._phi.derivative(2)

    def rotation(self, s: float) -> np.ndarray:
        return pin.exp3(self._phi(s)) @ self.rotation_start

    def position(self, s: float) -> np.ndarray:
        quat = pin.Quaternion(self.rotation(s)).coeffs()
        if quat[3] < 0:
            quat = -quat
        return np.concatenate([self._p(s), quat])

    def _angular(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        phi, dphi, ddphi = self._phi(s), self._dphi(s), self._ddphi(s)
        a, b, da_t, db_t = left_jacobian_terms(phi)
        K, dK = _skew(phi), _skew(dphi)
        J_l = np.eye(3) + a * K + b * K @ K
        dot = float(phi @ dphi)  # θ θ′
        dJ_l = da_t * dot * K + a * dK + db_t * dot * K @ K + b * (dK @ K + K @ dK)
        return J_l @ dphi, dJ_l @ dphi + J_l @ ddphi

    def first(self, s: float) -> np.ndarray:
        return np.concatenate([self._dp(s), self._angular(s)[0]])

    def second(self, s: float, side: int = 0) -> np.ndarray:
        return np.concatenate([self._ddp(s), self._angular(s)[1]])
