"""Time-optimal trajectories: the lowest of the upper boundary curves (thesis 2.2.4, beyond 2.3).

The fastest admissible trajectory from (s0, 0) to (sf, 0) runs along the upper boundary: at each s
the lowest of the upper boundary curves (a)–(d) — forward maximum-acceleration curves from the
start and from switching points, backward minimum-acceleration curves from the end and from
switching points. It is bang-bang: where the lowest curve changes, s̈ jumps (a repeated node).

Feasibility between grid points: the curves follow the extremal s̈ at every node and are stored
with it, so the trajectory's Hermite interpolation of ṡ² (slopes 2 s̈) matches them to third order;
singular positions are nodes, refined around (``SINGULAR_REFINEMENT``) where the single admissible
s̈ changes fastest. A small ``interpolation_margin`` (a fraction of each actuator's range, reserved
while planning) absorbs what remains, so that ``pmsing check`` finds the trajectory feasible
between nodes as well. ``margin`` reserves a larger fraction for feedback (Examples 17, 18).
"""

from __future__ import annotations

from typing import Callable, Optional

import numpy as np

from ..analysis.verdict import verify_dynamics
from ..gc_pause import gc_paused
from ..model import ClosedChainRobot
from ..path.base import Path
from ..path_dynamics import PathDynamics
from ..path_dynamics.interpolation import from_plane
from ..validation import check_number
from .check import CheckSamples, CoefficientCache, interpolated_excess, interval_peaks
from .exceptions import TrajectoryError
from .profile import HermiteCurve, PhaseTrajectory, from_samples

#: Fraction of each actuator's range kept in reserve against interpolation error between nodes.
INTERPOLATION_MARGIN = 0.002
#: Extra nodes on each side of a singular position (spacing grid/10 over ±5 grid steps).
SINGULAR_REFINEMENT = 50


def reserved_dynamics(robot: ClosedChainRobot, path: Path, margin: float) -> PathDynamics:
    """Path dynamics whose force limits keep ``margin`` of each actuator's range in reserve."""
    margin = check_number(margin, "margin", 0.0, 1.0, high_open=True,
                          hint="a fraction of each actuator's range, e.g. 0.25")
    dynamics = PathDynamics(robot, path)
    half = 0.5 * margin * (dynamics.tau_max - dynamics.tau_min)
    dynamics.tau_min = dynamics.tau_min + half
    dynamics.tau_max = dynamics.tau_max - half
    return dynamics


#: The UVC rider runs this fraction below the UVC (w = ṡ²).
UVC_RIDER_OFFSET = 1e-6


def uvc_rider(plane) -> HermiteCurve:
    """A curve just below the UVC with s̈ = W′/2 (clipped into the feasible interval).

    Where no upper boundary curve bounds the trajectory (a forward curve reached the UVC in a region
    where trajectories just below it are pushed up again, before the next backward curve leaves it),
    the fastest trajectory slides along the UVC; this curve represents that arc.
    """
    from ..analysis.switching_points import _node_slopes

    from ..feasibility.canonical import w_interval_at_u

    W = plane.w_max * (1.0 - UVC_RIDER_OFFSET)
    slope = _node_slopes(plane, plane.w_max)
    keep = plane.admissible & ~plane.capped() & np.isfinite(slope)
    u = np.zeros(plane.s.size)
    for k in np.flatnonzero(keep):
        # Slide along the UVC with s̈ = W′/2, at the highest ṡ² where that s̈ is feasible (just below
        # the UVC where the polygon's top is a sharp vertex).
        target = 0.5 * slope[k]
        lo_w, hi_w = w_interval_at_u(plane.rows[k].P, plane.rows[k].q, target)
        if not np.isnan(hi_w) and hi_w >= 0.9 * W[k]:
            W[k] = min(W[k], hi_w * (1.0 - UVC_RIDER_OFFSET))
            u[k] = target
        else:
            lo, hi = plane.sddot(k, W[k])
            u[k] = np.clip(target, lo, hi) if not np.isnan(lo) else target
    order = np.arange(plane.s.size, dtype=float)
    return HermiteCurve(plane.s[keep], W[keep], u[keep], order[keep], "UVC arc")


def lowest_envelope(curves: list[HermiteCurve], s_start: float, s_end: float, breakpoints=(),
                    fallback: Optional[HermiteCurve] = None) -> tuple[list, list, list]:
    """Nodes (s, w, u) of the pointwise lowest curve, with repeated nodes where s̈ jumps.

    s̈ jumps where the lowest curve changes (located by bisection between sample points) and at the
    path's breakpoints (left and right limits). Where no curve covers s, ``fallback`` (the UVC arc)
    is used.
    """
    if fallback is not None:
        curves = list(curves) + [fallback]
    n_regular = len(curves) - (fallback is not None)
    points = np.unique(np.concatenate([c.s for c in curves[:n_regular]] + [np.asarray(breakpoints, float)]))
    points = points[(points >= s_start - 1e-12) & (points <= s_end + 1e-12)]
    jumps = np.asarray(breakpoints, dtype=float)  # s̈ jumps at every breakpoint

    def lowest_at_points(side: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(curve index, w, u) of the lowest curve at every point on ``side`` (−1 where none)."""
        best_i = np.full(points.size, -1)
        best_w = np.full(points.size, np.inf)
        best_u = np.zeros(points.size)
        for i, c in enumerate(curves[:n_regular]):
            covered = c.covers(points)
            if not covered.any():
                continue
            w, u = c.evaluate(points[covered], side)
            better = w < best_w[covered] - 1e-12 * (1 + np.abs(w))
            idx = np.flatnonzero(covered)[better]
            best_i[idx], best_w[idx], best_u[idx] = i, w[better], u[better]
        missing = np.flatnonzero(best_i < 0)
        if missing.size and fallback is not None:
            on = fallback.covers(points[missing])
            if on.any():
                w, u = fallback.evaluate(points[missing[on]], side)
                best_i[missing[on]], best_w[missing[on]], best_u[missing[on]] = n_regular, w, u
        return best_i, best_w, best_u

    if fallback is not None:
        # Nodes of the UVC arc inside gaps between regular curves.
        gap_points = [x for x in fallback.s if not any(c.covers(x) for c in curves[:n_regular])]
        points = np.unique(np.concatenate([points, np.asarray(gap_points, float)]))
    left_i, left_w, left_u = lowest_at_points(-1)
    right_i, right_w, right_u = lowest_at_points(+1)
    uncovered = (right_i < 0) | np.concatenate([[False], left_i[1:] < 0])
    if uncovered.any():
        raise TrajectoryError(f"no boundary curve bounds the trajectory at s = {points[np.argmax(uncovered)]:.6g}")

    # Emitted per point j ≥ 1, in this order: where the lowest curve changed since point j − 1, the
    # switch (the left curve's end, the right one's start, located by bisection); (p_j, left values);
    # and (p_j, right values) again where s̈ jumps at p_j — a breakpoint, or another curve or s̈ on
    # the right. Point 0 emits its right values. Ordered by the key 4 j + slot.
    j_all = np.arange(1, points.size)
    double = ((np.isin(points[1:], jumps) | (right_i[1:] != left_i[1:])
               | (right_u[1:] != left_u[1:])) & (points[1:] < points[-1]))
    keys = [np.array([3]), 4 * j_all + 2, 4 * j_all[double] + 3]
    s_parts = [points[:1], points[1:], points[1:][double]]
    w_parts = [right_w[:1], left_w[1:], right_w[1:][double]]
    u_parts = [right_u[:1], left_u[1:], right_u[1:][double]]
    switch_keys, switch_s, switch_w, switch_u = [], [], [], []
    for j in np.flatnonzero(left_i[1:] != right_i[:-1]).tolist():
        j += 1
        a, b = curves[int(right_i[j - 1])], curves[int(left_i[j])]
        lo, hi = float(points[j - 1]), float(points[j])  # (the last point emitted is p_{j−1})
        start = lo
        if a.covers(hi) and b.covers(lo):
            s_x = crossing(a.piece_w(lo, hi), b.piece_w(lo, hi), lo, hi)
        else:
            s_x = lo if b.covers(lo) else hi
        if s_x > start:
            w_a = a(s_x, -1)
            switch_keys.append(4 * j), switch_s.append(s_x), switch_w.append(w_a[0]), switch_u.append(w_a[1])
        if s_x < float(points[j]):
            w_b = b(s_x, +1)
            switch_keys.append(4 * j + 1), switch_s.append(s_x), switch_w.append(w_b[0]), switch_u.append(w_b[1])
    if switch_keys:
        keys.append(np.array(switch_keys))
        s_parts.append(np.array(switch_s, dtype=float))
        w_parts.append(np.array(switch_w, dtype=float))
        u_parts.append(np.array(switch_u, dtype=float))
    order = np.argsort(np.concatenate(keys), kind="stable")
    return tuple(np.concatenate(parts)[order].tolist() for parts in (s_parts, w_parts, u_parts))


def crossing(w_a: Callable[[float], float], w_b: Callable[[float], float], lo: float, hi: float,
             steps: int = 60) -> float:
    """Where w_a − w_b changes from ≤ 0 (at lo) to > 0 (at hi): ``steps`` bisection steps, then the
    middle. A step that leaves [lo, hi] as it was (its middle is an end, in floats) ends the loop:
    every later step would repeat it, so the answer is the one all the steps give."""
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if w_a(mid) <= w_b(mid):
            if mid == lo:
                break
            lo = mid
        else:
            if mid == hi:
                break
            hi = mid
    return 0.5 * (lo + hi)


def _gaps(plane, curves) -> list[tuple[int, int]]:
    """Runs of nodes (first, last) that no upper boundary curve (or HermiteCurve) covers."""
    covered = np.zeros(len(plane), dtype=bool)
    for c in curves:
        covered |= (plane.s >= c.s.min() - 1e-12) & (plane.s <= c.s.max() + 1e-12)
    # Runs of uncovered nodes: where ~covered steps up (a run's first node) and down (after its last).
    edges = np.diff(np.concatenate([[0], (~covered).view(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(), (np.flatnonzero(edges == -1) - 1).tolist()))


def gap_curves(plane, curves) -> list:
    """Extra, sliding boundary curves across stretches that no upper boundary curve covers.

    A forward curve that reached the UVC and the next backward curve may leave a stretch between
    them. From the left end of the curve bounding the stretch on the right, a backward
    minimum-acceleration curve, and from the right end of the curve bounding it on the left, a
    forward maximum-acceleration curve, both sliding along the UVC where that is feasible, bound it.
    """
    from ..analysis.boundary_curves import integrate_curve

    extra = []
    for first, last in _gaps(plane, curves):
        s_first, s_last = plane.s[first], plane.s[last]
        right = [c for c in curves if c.s.min() > s_last]
        left = [c for c in curves if c.s.max() < s_first]
        if right:
            c = min(right, key=lambda c: c.s.min())
            j = int(np.argmin(c.s))
            start = (float(c.s[j]), float(c.sdot[j] ** 2))
            extra.append(integrate_curve(plane, "upper (d)", -1, "min", last, start[1], start, grace=True, slide=True))
        if left:
            c = max(left, key=lambda c: c.s.max())
            j = int(np.argmax(c.s))
            start = (float(c.s[j]), float(c.sdot[j] ** 2))
            extra.append(integrate_curve(plane, "upper (c)", +1, "max", first, start[1], start, grace=True, slide=True))
    return [c for c in extra if c.s.size >= 2]


#: The planner's own dense check: samples per trajectory interval (ends included, as ``pmsing check``;
#: the ends are mostly phase-plane nodes, whose coefficients are reused). The violations it repairs
#: (curve switches, kinks) span whole intervals, yet 4 samples missed one of 0.26 N on path 2; the
#: suite and the README check at 31 and 50.
REPAIR_SAMPLES = 10
#: Intervals whose samples come within this fraction of the range of a limit get their maximum
#: located exactly: half the slack the interpolation reserve leaves on each side (elsewhere at least
#: that much of the reserve is intact).
PEAK_BAND = 0.25 * INTERPOLATION_MARGIN
#: ... accepts a force excess up to this fraction of the smallest actuator range (``pmsing check``
#: calls a trajectory feasible up to 1e-6; the factor 10 covers what lies between the planner's samples).
REPAIR_TOLERANCE = 1e-7
#: Repair rounds: each adds or doubles a local reserve around every violation (half-width
#: REPAIR_WIDTH grid steps); from round GLOBAL_REPAIR_ROUND on, the whole path's reserve grows by
#: REPAIR_FACTOR as well.
MAX_REPAIR_ROUNDS = 12
REPAIR_WIDTH = 8
GLOBAL_REPAIR_ROUND = 6
REPAIR_FACTOR = 1.5


@gc_paused
def plan_time_optimal(robot: ClosedChainRobot, path: Path, grid_points: int = 1000, margin: float = 0.0,
                      interpolation_margin: float = INTERPOLATION_MARGIN,
                      progress: Optional[Callable[[int, int], None]] = None, repair: bool = True,
                      make_dynamics: Optional[Callable[[float], PathDynamics]] = None,
                      nodes_from=None, coefficient_cache: Optional[CoefficientCache] = None) -> PhaseTrajectory:
    """The fastest trajectory the boundary curves allow, with ``margin`` of the range in reserve.

    ``make_dynamics(fraction)`` builds the path dynamics planned with (default: this robot's, with
    ``fraction`` of each range reserved; the robust planner passes its set of plants). ``nodes_from``:
    a phase plane of an earlier plan of this robot and path whose nodes and coefficients to reuse.
    ``coefficient_cache``: the self-check's exact samples of an earlier plan of this robot and path
    (they depend on neither limits nor margins), extended here — the robust planner's designs share
    one.

    The curves are planned with ``margin + interpolation_margin`` reserved. With ``repair`` the
    trajectory is then checked densely (``REPAIR_SAMPLES`` per interval, singular positions and left
    limits included, as ``pmsing check`` does) against the limits with only ``margin`` reserved. Where
    it exceeds them by more than ``REPAIR_TOLERANCE`` of the range — between nodes, where the envelope
    switches curves, or at a critical point where the UVC has a kink — it is repaired locally: the
    force limits are narrowed by a hat-shaped extra reserve around each violation (4× the relative
    excess at first, doubled while the violation persists) and the trajectory is planned again; only if
    that does not converge does the reserve grow along the whole path. ``meta["check"]`` records the
    rounds, the reserves and the excess finally found; a trajectory that cannot be repaired is an error.
    """
    target = reserved_dynamics(robot, path, margin)  # checks the margin
    margin = float(margin)
    span = float(np.min(target.tau_max - target.tau_min))
    tolerance = REPAIR_TOLERANCE * span
    if coefficient_cache is not None and (coefficient_cache.dynamics.robot is not robot
                                          or coefficient_cache.dynamics.path is not path):
        raise ValueError("coefficient_cache must come from the same robot and path")
    cache = coefficient_cache if coefficient_cache is not None else CoefficientCache(target)
    width = REPAIR_WIDTH * (path.s_end - path.s_start) / max(int(grid_points) - 1, 1)
    reserve = interpolation_margin
    bumps: list[list[float]] = []  # [s*, height] of each local reserve
    plane = nodes_from  # after the first round, its nodes and coefficients are reused
    interpolant = None
    checked = None  # the last round's self-check (its unchanged intervals are taken over)
    for round_ in range(MAX_REPAIR_ROUNDS + 1):
        if margin + reserve + max((h for _, h in bumps), default=0.0) >= 1.0:
            break
        dynamics = (make_dynamics or (lambda f: reserved_dynamics(robot, path, f)))(margin + reserve)
        dynamics.local_reserve = _hat_profile(bumps, width) if bumps else None
        trajectory, plane = _plan_envelope(dynamics, grid_points, margin, reserve, progress, plane)
        if not repair:
            return trajectory
        cache.add(plane.coefficients)
        interpolant = from_plane(plane, interpolant)
        checked = interpolated_excess(target, trajectory, REPAIR_SAMPLES, interpolant, cache, checked)
        # Between samples: the maximum of each interval that comes near a limit, located exactly.
        peaks = interval_peaks(target, trajectory, checked.samples, REPAIR_SAMPLES, checked.tau, checked.unproducible,
                               PEAK_BAND * span, cache, interpolant)
        samples = checked.samples.extended([-1] * len(peaks), [s_peak for s_peak, _ in peaks], [0] * len(peaks))
        excess = np.concatenate([checked.excess, [e for _, e in peaks]])
        worst = int(np.argmax(excess))
        if excess[worst] <= tolerance:
            trajectory.meta["check"] = {"samples_per_interval": REPAIR_SAMPLES, "max_force_excess": float(excess[worst]),
                                        "tolerance": tolerance, "repair_rounds": round_, "interpolation_margin": reserve,
                                        "local_reserves": [[float(a), float(h)] for a, h in bumps]}
            return trajectory
        for s_star, value in _violations(samples, excess, tolerance, width):
            near = [b for b in bumps if abs(b[0] - s_star) <= 0.5 * width]
            if near:
                for b in near:
                    b[1] *= 2.0
            else:
                bumps.append([s_star, max(reserve, 4.0 * value / span)])
        if round_ + 1 >= GLOBAL_REPAIR_ROUND:
            reserve *= REPAIR_FACTOR
    raise TrajectoryError(
        f"{path.name}: the time-optimal trajectory still exceeds the force limits by {excess[worst]:.3g} at "
        f"s = {samples.s[worst]:.6g} after {round_} repair rounds; try a finer --grid")


def _hat_profile(bumps: list[list[float]], width: float) -> tuple[np.ndarray, np.ndarray]:
    """(knots, fractions) of the pointwise largest of hat functions h·max(0, 1 − |s − s*|/width)."""
    knots = np.unique(np.concatenate([[a - width, a, a + width] for a, _ in bumps]))
    values = np.zeros(knots.size)
    for a, h in bumps:
        hat = h * np.clip(1.0 - np.abs(knots - a) / width, 0.0, None)
        hat[(knots == a - width) | (knots == a + width)] = 0.0  # its feet exactly (not a rounding's 1e-17)
        values = np.maximum(values, hat)
    return knots, values


def _violations(samples: CheckSamples, excess: np.ndarray, tolerance: float, width: float) -> list[tuple[float, float]]:
    """(s, excess) of the worst sample in each cluster of violating samples (clusters: gaps < width)."""
    bad = np.flatnonzero(excess > tolerance)
    order = bad[np.argsort(samples.s[bad], kind="stable")]
    out: list[tuple[float, float]] = []
    last = None
    for i in order.tolist():
        s = float(samples.s[i])
        if last is None or s - last > width:
            out.append((s, float(excess[i])))
        elif excess[i] > out[-1][1]:
            out[-1] = (s, float(excess[i]))
        last = s
    return out


def _plan_envelope(dynamics: PathDynamics, grid_points: int, margin: float, reserve: float,
                   progress: Optional[Callable[[int, int], None]], nodes_from=None):
    """(trajectory, phase plane): the lowest envelope of the upper boundary curves with ``dynamics``'
    (reserved) limits."""
    path = dynamics.path
    result = verify_dynamics(dynamics, grid_points, progress=progress, singular_refinement=SINGULAR_REFINEMENT,
                             reachability=False, nodes_from=nodes_from, stop_at_failure=True)
    if not result.trackable:
        raise TrajectoryError(f"{path.name} is not trackable with margin {margin:g}: {result.reason}")
    plane = result.plane
    upper = [c for c in result.boundary_curves if c.type.startswith("upper") and c.s.size >= 2]
    upper += gap_curves(plane, upper)
    curves = [HermiteCurve(c.s, c.sdot**2, c.sddot, c.order, c.type) for c in upper]
    # The UVC arc is needed only at nodes no curve covers (the envelope's points are nodes and curve
    # samples); it is costly to build, so only then.
    rider = uvc_rider(plane) if _gaps(plane, curves) else None
    s, w, u = lowest_envelope(curves, path.s_start, path.s_end, path.breakpoints, rider)
    if s[0] > path.s_start + 1e-9 or s[-1] < path.s_end - 1e-9:
        raise TrajectoryError("the upper boundary curves do not span the path")
    w[0], w[-1] = 0.0, 0.0
    meta = {"margin": margin, "interpolation_margin": reserve, "grid_points": grid_points,
            "singular_s": result.singular_s}
    return from_samples(np.array(s), np.array(w), np.array(u), "time-optimal", path.name, meta), plane
