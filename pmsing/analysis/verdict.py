"""Trackability by the thesis's 13-step procedure (2.2.5), with its reason, and the full report.

Steps 1–2: forward s̈_max from (s0, 0) and backward s̈_min from (sf, 0) — upper boundary curves (a)
and (b). If (b) meets the UVC left of where (a) met it, the path is trackable. Otherwise steps 3–6:
the UVC must exist on [s_u0, s_uf]; from each upper switching point there, forward s̈_max (c) and
backward s̈_min (d). Any upper boundary curve that hits the LVC or the s-axis (or runs into a locally
untrackable region) makes the path untrackable. Steps 7–13 compute the lower boundary curves
(c), (d) from lower switching points and (a), (b) from the s-axis regions of strictly positive /
negative slope; they bound trajectories from below and do not change the verdict.
A second verdict by discrete reachability (:mod:`.reachability`) is computed on the same nodes.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable, Optional

import numpy as np

from ..model import ClosedChainRobot
from ..gc_pause import gc_paused
from ..path.base import Path
from ..path_dynamics import PathDynamics
from .boundary_curves import BoundaryCurve, integrate_curve
from .phase_plane import DEFAULT_GRID_POINTS, PhasePlane, build_phase_plane
from .reachability import ReachabilityVerdict, reachability_verdict
from .switching_points import SwitchingPoint, find_switching_points, iter_switching_points

FAILING_ENDS = ("lvc", "s-axis", "untrackable")


@dataclasses.dataclass
class Verification:
    """Everything the verification found, and why it decided as it did."""

    trackable: bool
    locally_trackable: bool
    reason: str
    failure_s: Optional[list[float]]
    plane: PhasePlane
    switching_points: list[SwitchingPoint]
    boundary_curves: list[BoundaryCurve]
    #: The second verdict, or None where it was not computed (``reachability=False``).
    reachability: Optional[ReachabilityVerdict]
    timings: dict[str, float]
    #: Grid points asked for; ``plane`` holds the grid actually used (finer after a disagreement).
    grid_requested: int = 0

    def __repr__(self) -> str:
        second = None if self.reachability is None else self.reachability.trackable
        return (f"Verification(path={self.plane.dynamics.path.name!r}, trackable={self.trackable}, "
                f"reason={self.reason!r}, reachability_trackable={second}, verdicts_agree={self.verdicts_agree})")

    @property
    def singular_s(self) -> list[float]:
        return self.plane.singular_s

    @property
    def grid_points(self) -> int:
        """Nodes of the grid the verdicts were computed on (breakpoints and singular positions included)."""
        return int(self.plane.s.size)

    @property
    def verdicts_agree(self) -> Optional[bool]:
        """Whether the 13-step and the reachability verdicts agree; None where only one was computed."""
        return None if self.reachability is None else self.reachability.trackable == self.trackable

    @property
    def places_differ(self) -> bool:
        """Both verdicts untrackable, but at places more than a grid step apart (they search from
        opposite ends: the 13-step procedure reports the first failure along s, reachability the last)."""
        if self.reachability is None or self.trackable or self.reachability.trackable:
            return False
        if self.failure_s is None or self.reachability.failure_s is None:
            return False
        step = float(np.max(np.diff(self.plane.s))) if self.plane.s.size > 1 else 0.0
        a, b = self.failure_s, self.reachability.failure_s
        return a[0] > b[1] + step or b[0] > a[1] + step

    def summary(self) -> str:
        """One sentence on how the two verdicts relate (agree, disagree, or fail at different places)."""
        if self.reachability is None:
            return "reachability verdict not computed"
        r = self.reachability
        if not self.verdicts_agree:
            return (f"the verdicts disagree on {self.grid_points} nodes: 13-step "
                    f"{'trackable' if self.trackable else 'untrackable'} ({self.reason}), reachability "
                    f"{'trackable' if r.trackable else 'untrackable'} ({r.reason})")
        if self.places_differ:
            return (f"both verdicts untrackable, at different places: the 13-step procedure at s = "
                    f"{self.failure_s[0]:.4g} (first failure along s), reachability at s = {r.failure_s[0]:.4g} "
                    "(last failure, searching back from the end)")
        return f"both verdicts {'trackable' if self.trackable else 'untrackable'}"

    def as_dict(self) -> dict:
        plane = self.plane
        lvc_mask = plane.admissible & (plane.w_min > 0)
        return {
            "path": plane.dynamics.path.name,
            "robot": plane.dynamics.robot.name,
            "trackable": self.trackable,
            "locally_trackable": self.locally_trackable,
            "reason": self.reason,
            "failure_s": self.failure_s,
            "singular_s": list(plane.singular_s),
            "switching_points": [p.as_dict() for p in self.switching_points],
            "uvc": {"s": plane.s[plane.admissible].tolist(), "sdot": plane.uvc[plane.admissible].tolist()},
            "lvc": {"s": plane.s[lvc_mask].tolist(), "sdot": plane.lvc[lvc_mask].tolist()},
            "boundary_curves": [
                {"type": c.type, "s": c.s.tolist(), "sdot": c.sdot.tolist(), "end": c.end_reason,
                 "end_s": c.end_s} for c in self.boundary_curves
            ],
            "reachability_trackable": None if self.reachability is None else self.reachability.trackable,
            "reachability_reason": None if self.reachability is None else self.reachability.reason,
            "reachability_failure_s": None if self.reachability is None else self.reachability.failure_s,
            "verdicts_agree": self.verdicts_agree,
            "verdicts": self.summary(),
            "grid_points": self.grid_points,
            "grid_requested": self.grid_requested or self.grid_points,
            "elapsed_s": self.timings.get("total", 0.0),
            "timings_s": self.timings,
        }


def _hit(curve: BoundaryCurve) -> Optional[str]:
    if curve.end_reason not in FAILING_ENDS:
        return None
    where = {"lvc": "hits the LVC", "s-axis": "hits the s-axis", "untrackable": "runs into a locally untrackable region"}
    return f"an {curve.type} boundary curve {where[curve.end_reason]} at s = {curve.end_s:.4g}"


def _curves_from(plane: PhasePlane, point: SwitchingPoint, forward_type: str, backward_type: str,
                 forward_extreme: str, backward_extreme: str) -> list[BoundaryCurve]:
    """The two boundary curves from a switching point (forward from its right, backward from its left).

    A tangency or critical point lies between nodes j−1 and j: both curves start at the refined point,
    the forward one stepping into node j, the backward one into node j−1 (each with that node's
    feasible accelerations). A discontinuity point starts at the breakpoint's right / left node.
    """
    right = point.node
    start = (point.s, point.sdot**2)
    if point.kind.startswith("discontinuity"):
        w0 = point.sdot**2
        return [
            integrate_curve(plane, forward_type, +1, forward_extreme, right, w0, grace=True),
            integrate_curve(plane, backward_type, -1, backward_extreme, right - 1, w0, grace=True),
        ]
    return [
        integrate_curve(plane, forward_type, +1, forward_extreme, right, start[1], start, grace=True),
        integrate_curve(plane, backward_type, -1, backward_extreme, right - 1, start[1], start, grace=True),
    ]


#: Relative slack (in ṡ²) before a lower boundary above an upper one counts as closing the corridor.
CORRIDOR_TOLERANCE = 1e-6


def _curve_on_nodes(curve: BoundaryCurve, s_nodes: np.ndarray) -> np.ndarray:
    """The curve's ṡ² at the nodes it spans (nan elsewhere)."""
    order = np.argsort(curve.s, kind="stable")
    s_sorted, w_sorted = curve.s[order], curve.sdot[order] ** 2
    inside = (s_nodes >= s_sorted[0]) & (s_nodes <= s_sorted[-1])
    out = np.full(s_nodes.size, np.nan)
    out[inside] = np.interp(s_nodes[inside], s_sorted, w_sorted)
    return out


def corridor_gap(plane: PhasePlane, curves: list[BoundaryCurve]) -> Optional[tuple[float, str, str]]:
    """Where the lower boundary rises above the upper one, closing the corridor from (s0, 0) to (sf, 0).

    Feasible trajectories lie below every upper boundary curve and the UVC and above every lower
    boundary curve, the LVC and the s-axis (2.2.4); if at some s the lowest upper bound is below the
    highest lower bound, no trajectory passes. Returns (s, upper curve type, lower curve type).
    """
    s_nodes = plane.s
    upper_w = np.where(plane.admissible, plane.w_max, np.nan)
    upper_name = np.array(["UVC"] * s_nodes.size, dtype=object)
    lower_w = np.where(plane.admissible, np.maximum(plane.w_min, 0.0), np.nan)
    lower_name = np.array(["LVC/s-axis"] * s_nodes.size, dtype=object)
    for curve in curves:
        w = _curve_on_nodes(curve, s_nodes)
        known = ~np.isnan(w)
        if curve.type.startswith("upper"):
            better = known & (w < upper_w)
            upper_w[better], upper_name[better] = w[better], curve.type
        else:
            better = known & (w > lower_w)
            lower_w[better], lower_name[better] = w[better], curve.type
    gap = lower_w - upper_w
    closed = np.flatnonzero(gap > CORRIDOR_TOLERANCE * (1.0 + np.abs(upper_w)))
    if closed.size == 0:
        return None
    k = int(closed[0])
    return float(s_nodes[k]), str(upper_name[k]), str(lower_name[k])


def _axis_regions(plane: PhasePlane) -> tuple[list[int], list[int]]:
    """Left-most nodes of s-axis regions with s̈ > 0 strictly, right-most of regions with s̈ < 0."""
    positive, negative = np.zeros(len(plane), bool), np.zeros(len(plane), bool)
    at_axis = np.flatnonzero(plane.admissible & (plane.w_min <= 0.0))
    lo, hi = plane.sddot_table().many(at_axis, np.zeros(at_axis.size))
    positive[at_axis] = lo > 0  # (nan: neither)
    negative[at_axis] = hi < 0
    starts = [k for k in range(len(plane)) if positive[k] and (k == 0 or not positive[k - 1])]
    ends = [k for k in range(len(plane)) if negative[k] and (k == len(plane) - 1 or not negative[k + 1])]
    return starts, ends


def lower_boundary_curves(plane: PhasePlane) -> tuple[list[SwitchingPoint], list[BoundaryCurve]]:
    """Steps 7–13."""
    points = find_switching_points(plane, upper=False)
    curves: list[BoundaryCurve] = []
    for p in points:
        curves += _curves_from(plane, p, "lower (c)", "lower (d)", "min", "max")
    starts, ends = _axis_regions(plane)
    for k in starts:
        if k > 0:  # a region starting at s0 has no inaccessible region to its left
            curves.append(integrate_curve(plane, "lower (a)", +1, "min", k, 0.0, grace=True))
    for k in ends:
        if k < len(plane) - 1:
            curves.append(integrate_curve(plane, "lower (b)", -1, "max", k, 0.0, grace=True))
    return points, curves


#: Automatic refinement after a disagreement: the grid is doubled up to this factor of the request
#: (a locally untrackable stretch narrower than the grid step, which only reachability notices, took
#: 64× on 2 of 10 000 random paths).
MAX_REFINEMENT_FACTOR = 64
#: ... and never beyond this many nodes (memory and time stay bounded for any request).
MAX_REFINED_GRID = 64000


def verify_path(robot: ClosedChainRobot, path: Path, grid_points: int = DEFAULT_GRID_POINTS,
                sdot_upper_bound: Optional[float] = None,
                progress: Optional[Callable[[int, int], None]] = None,
                refine: bool = True) -> Verification:
    """Run the full verification of ``path`` for ``robot``: the 13-step verdict and the reachability
    verdict on the same grid.

    The two are independent discretisations of the same question; where they disagree, the grid is too
    coarse for at least one of them. With ``refine`` the grid is then doubled (up to
    ``MAX_REFINEMENT_FACTOR`` × the request, at most ``MAX_REFINED_GRID`` nodes) until they agree; a
    disagreement that survives is reported (``verdicts_agree`` False, both reasons), never hidden.
    """
    dynamics = PathDynamics(robot, path)
    result = verify_dynamics(dynamics, grid_points, sdot_upper_bound, progress)
    result.grid_requested = grid_points
    limit = min(grid_points * MAX_REFINEMENT_FACTOR, max(MAX_REFINED_GRID, grid_points))
    grid = grid_points
    while refine and result.verdicts_agree is False and 2 * grid <= limit:
        grid *= 2
        result = verify_dynamics(dynamics, grid, sdot_upper_bound, progress)
        result.grid_requested = grid_points
    return result


@gc_paused
def verify_dynamics(dynamics: PathDynamics, grid_points: int = DEFAULT_GRID_POINTS,
                    sdot_upper_bound: Optional[float] = None,
                    progress: Optional[Callable[[int, int], None]] = None,
                    singular_refinement: int = 0, reachability: bool = True,
                    nodes_from: Optional[PhasePlane] = None, stop_at_failure: bool = False) -> Verification:
    """Verify with given path dynamics (e.g. with force limits narrowed by a margin).

    ``reachability=False`` skips the second verdict (trajectory planning needs only the curves); the
    result's ``reachability`` is then None and ``verdicts_agree`` None. No grid refinement here.
    ``stop_at_failure`` (the planner, which only needs a trackable path's curves): once the verdict is
    "untrackable", nothing more is computed — the switching points after the first curve that fails
    are not searched, nor the lower boundary curves — so the result carries the same verdict, reason
    and place but not every curve and point. A trackable result is the same either way.
    """
    t0 = time.perf_counter()
    kwargs = {} if sdot_upper_bound is None else {"sdot_upper_bound": sdot_upper_bound}
    plane = build_phase_plane(dynamics, grid_points, progress=progress, singular_refinement=singular_refinement,
                              nodes_from=nodes_from, **kwargs)
    t_model = time.perf_counter()
    reach = reachability_verdict(plane) if reachability else None
    t_reach = time.perf_counter()

    curves: list[BoundaryCurve] = []
    switching: list[SwitchingPoint] = []
    reason, failure = "trackable", None
    untrackable = plane.untrackable_intervals()
    locally = not untrackable
    if untrackable:
        a, b = untrackable[0]
        reason, failure = f"locally untrackable on [{a:.4g}, {b:.4g}]", [a, b]
        if len(untrackable) > 1:
            reason += " (and " + ", ".join(f"[{x:.4g}, {y:.4g}]" for x, y in untrackable[1:]) + ")"
    # Steps 1 and 2.
    curve_a = integrate_curve(plane, "upper (a)", +1, "max", 0, 0.0)
    curve_b = integrate_curve(plane, "upper (b)", -1, "min", len(plane) - 1, 0.0)
    curves += [curve_a, curve_b]
    decided = not locally
    for curve in (curve_a, curve_b):
        message = _hit(curve)
        if message and not decided:
            reason, failure, decided = message, [curve.end_s, curve.end_s], True
    if not decided:
        s_u0 = curve_a.end_s if curve_a.end_reason == "uvc" else plane.s[-1]
        s_uf = curve_b.end_s if curve_b.end_reason == "uvc" else plane.s[0]
        if s_uf >= s_u0:
            # Steps 3–6: switching points between, and curves (c), (d) from each.
            for p in iter_switching_points(plane, upper=True, s_range=(s_u0, s_uf)):
                switching.append(p)
                for curve in _curves_from(plane, p, "upper (c)", "upper (d)", "max", "min"):
                    curves.append(curve)
                    message = _hit(curve)
                    if message and not decided:
                        reason, failure, decided = message, [curve.end_s, curve.end_s], True
                if decided and stop_at_failure:
                    break
    # Steps 7–13 (lower boundary curves); they bound trajectories from below, so the corridor between
    # the lower and the upper boundaries must stay open from (s0, 0) to (sf, 0).
    if locally and not (decided and stop_at_failure):
        lower_points, lower_curves = lower_boundary_curves(plane)
        switching += lower_points
        curves += lower_curves
        # A lower boundary curve that reaches the UVC closes the corridor there: every admissible
        # state beyond its end lies below it, and trajectories below a lower boundary curve cannot
        # avoid the s-axis (or cannot be reached from it).
        for curve in lower_curves:
            if curve.end_reason == "uvc" and not decided:
                reason = (f"the {curve.type} boundary curve meets the UVC at s = {curve.end_s:.4g}: "
                          "no trajectory gets through")
                failure, decided = [curve.end_s, curve.end_s], True
        gap = None if decided else corridor_gap(plane, curves)
        if gap is not None:
            s_gap, upper_name, lower_name = gap
            reason = (f"the {lower_name} boundary rises above the {upper_name} boundary at s = {s_gap:.4g}: "
                      "no trajectory gets through")
            failure, decided = [s_gap, s_gap], True
    trackable = not decided
    t_end = time.perf_counter()
    timings = {"model_sampling": t_model - t0, "reachability": t_reach - t_model,
               "boundary_analysis": t_end - t_reach, "total": t_end - t0}
    return Verification(trackable, locally, reason, failure, plane, switching, curves, reach, timings, grid_points)
