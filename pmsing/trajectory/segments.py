"""The thesis's heuristic trajectories (2.3.1): η-segments linked into one trajectory.

Each segment is integrated forward (F) or backward (B) from a given phase-plane point with
s̈ = η (s̈_max − s̈_min) + s̈_min (2.26), η ∈ [0, 1], until it meets a velocity limit curve, the s-axis
or a path end. The trajectory follows segment 1 from (s0, 0) until it meets segment 2, then segment 2
until it meets segment 3, …, and the last one into (sf, 0). Table 2.2 gives the thesis's segments.
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

from ..analysis.boundary_curves import BoundaryCurve, integrate_eta_curve
from ..analysis.phase_plane import PhasePlane
from .exceptions import TrajectoryError
from .profile import HermiteCurve, PhaseTrajectory, from_samples

#: Table 2.2 (direction, s, ṡ, η in %) for thesis paths 2, 3, 5.
TABLE_2_2 = {
    2: [("F", -2.0, 0.0, 41.0), ("F", -1.45, 0.0, 86.0), ("B", 2.5, 0.0, 45.0), ("F", 2.3, 0.0, 48.0),
        ("B", 4.7, 0.0, 13.0), ("B", 5.0, 0.0, 62.0)],
    3: [("F", -2.0, 0.0, 58.0), ("F", 0.0, 0.0, 77.7), ("F", 1.3, 13.0, 16.0), ("B", 5.0, 0.0, 40.0)],
    5: [("F", -2.0, 0.0, 58.5), ("B", 1.0, 0.0, 64.0), ("F", 0.5, 0.0, 90.0), ("B", 3.2, 0.0, 35.0),
        ("F", 3.1, 0.0, 65.0), ("B", 5.0, 0.0, 40.0)],
}


@dataclasses.dataclass(frozen=True)
class Segment:
    """One η-segment: direction 'F' or 'B', start (s, ṡ), η in [0, 1]."""

    direction: str
    s: float
    sdot: float
    eta: float

    def __post_init__(self) -> None:
        if self.direction not in ("F", "B"):
            raise TrajectoryError(f"segment direction '{self.direction[:10]}' must be F or B")
        for name, value in (("s", self.s), ("sdot", self.sdot), ("eta", self.eta)):
            if not np.isfinite(value):
                raise TrajectoryError(f"segment {name} must be a finite number")
        if not 0.0 <= self.eta <= 1.0 or self.sdot < 0 or self.sdot > 1e6:
            raise TrajectoryError(f"segment ({self.direction}, s = {self.s:g}, sdot = {self.sdot:g}, "
                                  f"eta = {100 * self.eta:g} %): sdot must be in [0, 1e6], eta_percent in [0, 100]")


#: Most η-segments a file may give.
MAX_SEGMENTS = 1000


def parse_segments(rows: Sequence[Sequence]) -> list[Segment]:
    """Rows (direction, s, sdot, eta_percent) → segments: a non-empty list, the first forward."""
    if not isinstance(rows, list) or not rows:
        raise TrajectoryError("segments must be a non-empty list of rows [direction, s, sdot, eta_percent]")
    if len(rows) > MAX_SEGMENTS:
        raise TrajectoryError(f"{len(rows)} segments exceed the limit of {MAX_SEGMENTS}")
    out = []
    for k, row in enumerate(rows):
        if not isinstance(row, (list, tuple)) or len(row) != 4 or isinstance(row[0], (list, dict)) or any(
                isinstance(v, (bool, list, dict)) for v in row[1:]):
            raise TrajectoryError(f"segment {k + 1}: a row [direction, s, sdot, eta_percent] is expected")
        d, s, v, e = row
        try:
            out.append(Segment(str(d).upper()[:10], float(s), float(v), float(e) / 100.0))
        except (TypeError, ValueError, OverflowError):
            raise TrajectoryError(f"segment {k + 1}: s, sdot and eta_percent must be numbers") from None
    return out


def integrate_segments(plane: PhasePlane, segments: Sequence[Segment]) -> list[BoundaryCurve]:
    return [integrate_eta_curve(plane, f"segment {chr(97 + i)}", +1 if seg.direction == "F" else -1, seg.eta,
                                seg.s, seg.sdot**2) for i, seg in enumerate(segments)]


def link_segments(curves: Sequence[BoundaryCurve], s_start: float, s_end: float, name: str) -> PhaseTrajectory:
    """Follow each curve until it meets the next (first sign change of the ṡ² difference)."""
    hermites = [HermiteCurve(c.s, c.sdot**2, c.sddot, c.order, c.type) for c in curves]
    out_s, out_w, out_u = [], [], []
    current, s_cur = hermites[0], s_start
    if not current.covers(s_start) or current(s_start)[0] > 1e-9:
        raise TrajectoryError(f"{curves[0].type} does not start at (s0, 0)")
    for i, nxt in enumerate(hermites[1:], start=1):
        lo, hi = max(s_cur, current.s[0], nxt.s[0]), min(current.s[-1], nxt.s[-1])
        grid = [x for x in np.unique(np.concatenate([current.s, nxt.s])) if lo <= x <= hi]
        crossing = None
        for a, b in zip(grid[:-1], grid[1:]):
            da, db = current(a, +1)[0] - nxt(a, +1)[0], current(b, -1)[0] - nxt(b, -1)[0]
            if da == 0.0:
                crossing = a
                break
            if da * db < 0:
                for _ in range(60):
                    mid = 0.5 * (a + b)
                    if (current(mid)[0] - nxt(mid)[0]) * da > 0:
                        a = mid
                    else:
                        b = mid
                crossing = 0.5 * (a + b)
                break
        if crossing is None:
            raise TrajectoryError(f"{curves[i - 1].type} and {curves[i].type} do not meet: adjust η or the start points")
        for x in current.s[(current.s >= s_cur) & (current.s < crossing)]:
            w, u = current(x, +1)
            out_s.append(x), out_w.append(w), out_u.append(u)
        for curve in (current, nxt):
            w, u = curve(crossing, -1 if curve is current else +1)
            out_s.append(crossing), out_w.append(w), out_u.append(u)
        current, s_cur = nxt, crossing
    for x in current.s[(current.s > s_cur)]:
        w, u = current(x, -1)
        out_s.append(x), out_w.append(w), out_u.append(u)
    if abs(out_s[-1] - s_end) > 1e-9 or out_w[-1] > 1e-6:
        raise TrajectoryError(f"the last segment does not end at (sf, 0) (ends at s = {out_s[-1]:.6g})")
    out_w[0], out_w[-1] = 0.0, 0.0
    return from_samples(np.array(out_s), np.array(out_w), np.array(out_u), "eta", name)


#: Candidate (η_forward, relative ṡ reduction δ at switching points) tried by the automatic search,
#: fastest first; backward segments use η_backward = 1 − η_forward (decelerating as hard as the
#: forward ones accelerate).
AUTO_ETAS = (0.9, 0.8, 0.7, 0.6, 0.5)
AUTO_DROPS = (0.05, 0.1, 0.2, 0.3)


def automatic_segments(plane: PhasePlane, switching_points, s_start: float, s_end: float,
                       lower_curves=()) -> tuple[list[Segment], PhaseTrajectory]:
    """Search η-segments and link points automatically (what the thesis did by trial and error).

    The segments mirror the time-optimal structure with η strictly inside (0, 1): forward from
    (s0, 0) and from just below every upper switching point with η_f, backward into (sf, 0) and into
    those points with 1 − η_f. The trajectory follows the lowest of them; a candidate is accepted when
    the lowest curve covers the whole path (no segment runs into the UVC first) and stays above the
    lower boundary curves. The fastest accepted candidate wins.
    """
    from .time_optimal import lowest_envelope

    best: tuple[float, list[Segment], PhaseTrajectory] | None = None
    lower = [HermiteCurve(c.s, c.sdot**2, c.sddot, c.order, c.type) for c in lower_curves if c.s.size >= 2]
    for eta in AUTO_ETAS:
        for drop in AUTO_DROPS:
            segments = [Segment("F", s_start, 0.0, eta)]
            for p in switching_points:
                if p.curve != "uvc":
                    continue
                sdot = (1.0 - drop) * p.sdot
                segments += [Segment("B", p.s, sdot, 1.0 - eta), Segment("F", p.s, sdot, eta)]
            segments.append(Segment("B", s_end, 0.0, 1.0 - eta))
            curves = integrate_segments(plane, segments)
            if any(c.end_reason in ("lvc", "s-axis", "untrackable") and c.type == "segment a" for c in curves[:1]):
                continue
            hermites = [HermiteCurve(c.s, c.sdot**2, c.sddot, c.order, c.type) for c in curves if c.s.size >= 2]
            try:
                s, w, u = lowest_envelope(hermites, s_start, s_end, plane.dynamics.path.breakpoints)
            except TrajectoryError:
                continue
            s_arr, w_arr = np.array(s), np.array(w)
            if s_arr[0] > s_start + 1e-9 or s_arr[-1] < s_end - 1e-9 or w_arr[0] > 1e-6 or w_arr[-1] > 1e-6:
                continue
            if _below_lower(s_arr, w_arr, lower) or _beyond_uvc(plane, s_arr, w_arr):
                continue
            w_arr[0] = w_arr[-1] = 0.0
            try:
                trajectory = from_samples(s_arr, w_arr, np.array(u), "eta", plane.dynamics.path.name)
            except TrajectoryError:
                continue
            if best is None or trajectory.duration < best[0]:
                best = (trajectory.duration, segments, trajectory)
        if best is not None:
            break  # the largest η that works is the fastest family; smaller η only slow down
    if best is None:
        raise TrajectoryError("the automatic η search found no linked trajectory; give --segments")
    _, segments, trajectory = best
    trajectory.meta["segments"] = [[g.direction, g.s, g.sdot, 100 * g.eta] for g in segments]
    trajectory.meta["automatic"] = True
    return segments, trajectory


def _below_lower(s: np.ndarray, w: np.ndarray, lower: list[HermiteCurve]) -> bool:
    for curve in lower:
        for x, value in zip(s, w):
            if curve.covers(x) and value < curve(x)[0] * (1 - 1e-6) - 1e-9:
                return True
    return False


def _beyond_uvc(plane: PhasePlane, s: np.ndarray, w: np.ndarray) -> bool:
    top = np.interp(s, plane.s, np.where(np.isnan(plane.w_max), -1.0, plane.w_max))
    return bool(np.any(w > top * (1 + 1e-6) + 1e-9))
