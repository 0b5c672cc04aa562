"""Path dynamics: the robot's task dynamics along x = r(s) (thesis 2.1.1).

With ẋ = r′ṡ and ẍ = r′s̈ + r″ṡ² (2.1, 2.2), and b(x, ẋ) = b_v(x, ẋ) + g(x) quadratic in ẋ,

    a(s) s̈ + c(s) ṡ² + g(s) = J(s) τ,     a = M r′ (= a_c),   c = M r″ + b_v(r, r′),   (2.5)

so b_c = c ṡ² + g. At breakpoints r″ jumps and c(s) has a left and a right value (``side``).
"""

from __future__ import annotations

import bisect
import dataclasses
from typing import Iterable, Optional, Sequence

import numpy as np

from ..model import ClosedChainRobot, WorkspaceError
from ..model.task_dynamics import joint_space_terms, task_dynamics_along
from ..path.base import Path
from ..path.exceptions import PathSpecError, PathWorkspaceError
from ..stacked_list import BatchItem, StackedList, stacked_field


@dataclasses.dataclass(frozen=True)
class PathCoefficients:
    """a, c, g, J at one s (units: a in N s² per unit s, c in N s² per unit s², g in N)."""

    s: float
    side: int
    a: np.ndarray
    c: np.ndarray
    g: np.ndarray
    J: np.ndarray
    M: np.ndarray
    r: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    q: np.ndarray
    #: Φ (nv × n) and q̈_d at r(s) (task velocity r′), where the model computed them: the
    #: parametrisation of :mod:`pmsing.uncertainty` reuses them instead of solving the kinematics again.
    phi: Optional[np.ndarray] = None
    qddot_drift: Optional[np.ndarray] = None

    def b_c(self, sdot: float) -> np.ndarray:
        """b_c = c ṡ² + g (2.5)."""
        return self.c * sdot * sdot + self.g

    @property
    def sigma_ratio(self) -> float:
        """σ_min(J)/σ_max(J) (0 at a force singularity)."""
        sv = np.linalg.svd(self.J, compute_uv=False)
        return float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0

    def __repr__(self) -> str:
        return f"PathCoefficients(s={self.s:.6g}, side={self.side}, sigma_ratio={self.sigma_ratio:.3g})"


#: The array fields of a :class:`PathCoefficients` a sampled node takes from its batch's arrays.
_NODE_FIELDS = ("a", "c", "g", "J", "M", "r", "r1", "r2", "q", "phi", "qddot_drift")
_FORCE_FIELDS = ("a", "c", "g", "J")  # (read together: the rows, the forces)


class _SampledNode(BatchItem, PathCoefficients):
    """A node of :meth:`PathDynamics.sample`: s and side set, its array fields rows of the batch's
    arrays taken when first read (:class:`~pmsing.stacked_list.BatchItem`). A plan reads the fields
    of few nodes one by one; making 11 views per node up front cost more than the model's own
    evaluation of an open chain."""

    _GROUPS = {name: _FORCE_FIELDS for name in _FORCE_FIELDS}
    _PLAIN = PathCoefficients


class SampledCoefficients(StackedList):
    """The coefficients :meth:`PathDynamics.sample` returns, with ``stacked``: their a, c, g, J as the
    arrays (nodes first) each coefficient's arrays are rows of, and their s and side — so the batched
    consumers (rows, the planner's interpolant, the singular positions, the self-check's cache) need
    not stack them again (:mod:`pmsing.stacked_list`)."""


def stacked_coefficients(coefficients: Sequence[PathCoefficients], names: Sequence[str]) -> list[np.ndarray]:
    """The coefficients' ``names`` (of a, c, g, J, s, side) stacked over the nodes (taken from
    :class:`SampledCoefficients` when it carries them)."""
    return [stacked_field(coefficients, name, lambda name=name: np.array([getattr(c, name) for c in coefficients]))
            for name in names]


def node_grid(path: Path, count: int, extra: Iterable[float] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Nodes in s: ``count`` uniform points, extra points, and each breakpoint twice (sides −1, +1)."""
    if count < 2:
        raise PathSpecError("a grid needs at least 2 points")
    s = list(np.linspace(path.s_start, path.s_end, count))
    side = [0] * len(s)
    tolerance = 1e-12 * max(1.0, path.s_end - path.s_start)
    for b in path.breakpoints:
        keep = [k for k, v in enumerate(s) if abs(v - b) > tolerance]
        s, side = [s[k] for k in keep], [side[k] for k in keep]
        s += [b, b]
        side += [-1, 1]
    # An extra point is kept if it is farther than the tolerance from every node so far. Rounded
    # subtraction is monotone, so the nearest nodes in sorted order decide (O(log n) per point
    # instead of a scan over all nodes).
    taken = sorted(s)
    for e in extra:
        if not path.s_start < e < path.s_end:
            continue
        i = bisect.bisect_left(taken, e)
        if (i == 0 or abs(e - taken[i - 1]) > tolerance) and (i == len(taken) or abs(e - taken[i]) > tolerance):
            s.append(float(e))
            side.append(0)
            taken.insert(i, float(e))
    order = np.lexsort((np.array(side), np.array(s)))
    return np.array(s)[order], np.array(side)[order]


class PathDynamics:
    """Evaluate the path-dynamics coefficients of a robot along a path."""

    def __init__(self, robot: ClosedChainRobot, path: Path) -> None:
        if path.coordinate_size != robot.task.coordinate_size or path.dim != robot.task.dim:
            raise PathSpecError(
                f"{path.name}: path has {path.coordinate_size} coordinates, the robot's task "
                f"{robot.task!r} needs {robot.task.coordinate_size}"
            )
        if (path.kind == "se3") != (robot.task.coordinate_size == 7 and robot.task.dim == 6):
            raise PathSpecError(f"{path.name}: a {path.kind} path does not fit the task {robot.task!r}")
        self.robot = robot
        self.path = path
        self.tau_min = robot.force_min.copy()
        self.tau_max = robot.force_max.copy()
        #: Optional extra reserve along s: (s knots, fractions of each actuator's range), linear in
        #: between and zero outside; narrows [tau_min, tau_max] locally (the planner's local repair).
        self.local_reserve: Optional[tuple[np.ndarray, np.ndarray]] = None

    def limits_at(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Force limits at s (arrays: one row per s), the global ones narrowed by ``local_reserve``."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        lo = np.broadcast_to(self.tau_min, (s.size, self.tau_min.size))
        hi = np.broadcast_to(self.tau_max, (s.size, self.tau_max.size))
        if self.local_reserve is None:
            return lo, hi
        knots, fractions = self.local_reserve
        extra = np.interp(s, knots, fractions, left=0.0, right=0.0)[:, None]
        half = 0.5 * extra * (self.robot.force_max - self.robot.force_min)[None, :]
        return lo + half, hi - half

    def __repr__(self) -> str:
        return f"PathDynamics(robot={self.robot.name!r}, path={self.path!r})"

    def limits_change(self, other: "PathDynamics") -> Optional[list[tuple[float, float]]]:
        """The stretches of s (closed, sorted, disjoint) where this model's limits may differ from
        ``other``'s, when everything else the rows depend on is the same; None when that cannot be
        said (another class — a robust model's rows depend on more —, robot, path or global limits).

        Only the local reserves can differ: their supports (where either profile is non-zero) are
        the stretches. A repair round's plane takes over everything else
        (:mod:`pmsing.analysis.plane_reuse`)."""
        if type(self) is not PathDynamics or type(other) is not PathDynamics:
            return None
        if self.robot is not other.robot or self.path is not other.path:
            return None
        if not (np.array_equal(self.tau_min, other.tau_min) and np.array_equal(self.tau_max, other.tau_max)):
            return None
        pieces = []
        for profile in (self.local_reserve, other.local_reserve):
            if profile is None:
                continue
            knots, fractions = (np.asarray(v, dtype=float) for v in profile)
            # np.interp is 0 outside the knots; between two knots it is non-zero iff one end is.
            for i in np.flatnonzero((fractions[:-1] != 0.0) | (fractions[1:] != 0.0)).tolist():
                pieces.append((float(knots[i]), float(knots[i + 1])))
            for i in np.flatnonzero(fractions != 0.0).tolist():  # (a lone knot with a value)
                pieces.append((float(knots[i]), float(knots[i])))
        pieces.sort()
        merged: list[tuple[float, float]] = []
        for a, b in pieces:
            if merged and a <= merged[-1][1]:
                merged[-1] = (merged[-1][0], max(merged[-1][1], b))
            else:
                merged.append((a, b))
        return merged

    def rows(self, coefficients: Sequence[PathCoefficients], tau_min: np.ndarray, tau_max: np.ndarray,
             sdot_upper_bound: float) -> list:
        """The feasible set's half-plane rows at the nodes (the phase plane's one model query).

        Here the exact set of this model (:func:`~pmsing.feasibility.canonical.rows_at_nodes`);
        :class:`pmsing.uncertainty.RobustPathDynamics` returns the intersection over a set of plants."""
        from ..feasibility.canonical import rows_at_nodes

        return rows_at_nodes(coefficients, tau_min, tau_max, sdot_upper_bound)

    def velocity_limits(self, rows: list) -> np.ndarray:
        """[w_min, w_max] of ṡ² per node of ``rows`` (from :meth:`rows`): (N, 2), nan where empty."""
        from ..feasibility.canonical import w_intervals

        return w_intervals(rows)

    def rows_at_s(self, s: float, q_seed: Optional[np.ndarray], sdot_upper_bound: float):
        """The rows at any s from the exact model (switching-point refinement between nodes)."""
        from ..feasibility.canonical import rows_at

        c = self.at(s, 0, q_seed)
        if self.local_reserve is None:  # (the limits themselves: limits_at's rows, without its arrays)
            lo, hi = self.tau_min, self.tau_max
        else:
            lo, hi = (limits[0] for limits in self.limits_at(s))
        return rows_at(c.a, c.c, c.g, c.J, lo, hi, sdot_upper_bound)

    def rows_at_many(self, s_values: Sequence[float], q_seed: Optional[np.ndarray], sdot_upper_bound: float) -> list:
        """:meth:`rows_at_s` at several s in this order, the kinematics warm-started along them (the
        first from ``q_seed``); a subclass may compute them in one batch."""
        return [self.rows_at_s(s, q_seed if i == 0 else None, sdot_upper_bound) for i, s in enumerate(s_values)]

    @property
    def memoryless(self) -> bool:
        """Whether :meth:`at` depends on (s, side) alone — not on its seed or on the evaluations before
        it — so that evaluations may run in any order with the same results: the exact model of an
        open chain in joint coordinates (a closed chain's kinematics start from a warm start)."""
        return (type(self).at is PathDynamics.at and type(self)._coefficients is PathDynamics._coefficients
                and type(self)._make_coefficients is PathDynamics._make_coefficients and self.robot.joint_space)

    def at(self, s: float, side: int = 0, q_seed: Optional[np.ndarray] = None) -> PathCoefficients:
        """Coefficients at s (side −1 / +1: left / right limit of r″ at a breakpoint)."""
        r, r1, r2 = self.path.derivatives(s, side)
        return self._coefficients(float(s), int(side), r, r1, r2, q_seed)

    def _coefficients(self, s: float, side: int, r: np.ndarray, r1: np.ndarray, r2: np.ndarray,
                      q_seed: Optional[np.ndarray]) -> PathCoefficients:
        robot = self.robot
        if robot.joint_space:  # (robot.dynamics' joint-space terms, without its TaskDynamics)
            return self._joint_space_coefficients(s, side, r, r1, r2)
        try:
            state = robot.dynamics(r, r1, q_seed)
        except WorkspaceError as exc:
            raise PathWorkspaceError(f"{self.path.name} at s = {s:.6g}: {exc}", s) from None
        M = state.M
        return self._make_coefficients(s, side, M @ r1, M @ r2 + state.b_velocity, state.b_gravity, state.J, M,
                                       r, r1, r2, state.q, state.phi, state.qddot_drift)

    def _joint_space_coefficients(self, s: float, side: int, r: np.ndarray, r1: np.ndarray, r2: np.ndarray
                                  ) -> PathCoefficients:
        """:meth:`_coefficients` of an open chain in joint coordinates: what ``robot.dynamics`` gives
        there (joint_space_dynamics: the same arrays, the same operations), J and Φ the robot's
        constant ones (read-only), and the robot's warm state left as ``robot.dynamics`` leaves it."""
        robot = self.robot
        x, xdot = np.asarray(r, dtype=float), np.asarray(r1, dtype=float)
        try:
            q, _, M, b, b_gravity = joint_space_terms(robot, x, xdot)
        except WorkspaceError as exc:
            raise PathWorkspaceError(f"{self.path.name} at s = {s:.6g}: {exc}", s) from None
        drift = np.zeros(robot.model.nv)
        robot.remember_state(x, xdot, None, None, drift)
        phi, J = robot.joint_selection()
        return self._make_coefficients(s, side, M @ r1, M @ r2 + (b - b_gravity), b_gravity, J, M, r, r1, r2, q, phi,
                                       drift)

    def _make_coefficients(self, s: float, side: int, a: np.ndarray, c: np.ndarray, g: np.ndarray,
                           J: np.ndarray, M: np.ndarray, r: np.ndarray, r1: np.ndarray, r2: np.ndarray,
                           q: np.ndarray, phi: Optional[np.ndarray] = None,
                           qddot_drift: Optional[np.ndarray] = None) -> PathCoefficients:
        """Every coefficient (:meth:`at` and :meth:`sample`) is made here."""
        # The frozen dataclass's __init__ sets each field through object.__setattr__ (3 µs a node);
        # filling the instance's dict directly makes the same object.
        out = object.__new__(PathCoefficients)
        out.__dict__.update(s=s, side=side, a=a, c=c, g=g, J=J, M=M, r=r, r1=r1, r2=r2, q=q, phi=phi,
                            qddot_drift=qddot_drift)
        return out

    def sample(self, s: Sequence[float], side: Optional[Sequence[int]] = None,
               progress=None, q_seed: Optional[np.ndarray] = None) -> list[PathCoefficients]:
        """Coefficients at nodes in increasing s, warm-starting each from the previous one (the first
        from ``q_seed``, else from the robot's home configuration).

        r, r′, r″ come from one vectorised path evaluation (left limits of r″ where side = −1).
        """
        s = np.asarray(s, dtype=float)
        side = np.zeros(s.size, dtype=int) if side is None else np.asarray(side, dtype=int)
        with np.errstate(all="ignore"):
            r, r1, r2 = (np.array(v, dtype=float).reshape(s.size, -1) for v in self.path.sample(s))
        for k in np.flatnonzero(side < 0):
            r2[k] = self.path.second(float(s[k]), -1)
        try:
            along = task_dynamics_along(self.robot, r, r1, progress, q_seed)
        except WorkspaceError as exc:
            k = getattr(exc, "node_index", 0)
            raise PathWorkspaceError(f"{self.path.name} at s = {s[k]:.6g}: {exc}", float(s[k])) from None
        M = along.M
        a = (M @ r1[:, :, None])[:, :, 0]
        c = (M @ r2[:, :, None])[:, :, 0] + along.b_velocity
        g, J, q, phi, qddot = along.b_gravity, along.J, along.q, along.phi, along.qddot_drift
        s_list, side_list = s.tolist(), side.tolist()
        make = self._make_coefficients
        if type(self)._make_coefficients is not PathDynamics._make_coefficients:  # (a subclass's own)
            # (Iterating an array yields its rows, the same views as indexing it, with less dispatch.)
            return SampledCoefficients(map(make, s_list, side_list, a, c, g, J, M, r, r1, r2, q, phi, qddot))
        batch = dict(zip(_NODE_FIELDS, (a, c, g, J, M, r, r1, r2, q, phi, qddot)))
        new, node = object.__new__, _SampledNode
        out = SampledCoefficients()
        append = list.append  # (the StackedList's own append drops `stacked`, set below)
        for k, (s_k, side_k) in enumerate(zip(s_list, side_list)):
            item = new(node)
            item.__dict__.update(s=s_k, side=side_k, _batch=batch, _k=k)
            append(out, item)
        out.stacked = {"a": a, "c": c, "g": g, "J": J, "s": s.copy(), "side": side.copy()}
        return out
