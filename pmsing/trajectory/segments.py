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
        if self.direction not in ("F", "B") or not 0.0 <= self.eta <= 1.0 or self.sdot < 0:
            raise TrajectoryError(f"bad segment {self}: direction F/B, sdot ≥ 0, eta in [0, 1]")


def parse_segments(rows: Sequence[Sequence]) -> list[Segment]:
    """Rows (direction, s, sdot, eta_percent) → segments."""
    try:
        return [Segment(str(d).upper(), float(s), float(v), float(e) / 100.0) for d, s, v, e in rows]
    except (TypeError, ValueError):
        raise TrajectoryError("segments must be rows [direction, s, sdot, eta_percent]") from None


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
