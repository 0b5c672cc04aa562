"""Boundary curves: phase-plane trajectories at extremal acceleration, with events (thesis 2.2.4).

Curves are integrated in w = ṡ², whose equation dw/ds = 2 s̈ has no singularity at ṡ = 0, over the
phase plane's nodes with Heun's method (a predictor–corrector of second order) and stopped by the
events the thesis names: reaching the UVC, the LVC, the s-axis, a locally untrackable node, or the
end of the path. Crossings are located by linear interpolation between nodes.
"""

from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np

from ..feasibility.canonical import Rows, sddot_interval
from .phase_plane import PhasePlane

#: Relative tolerance on w when testing whether a curve crossed a velocity limit curve.
CROSSING_TOLERANCE = 1e-9
#: A curve started on a VLC may ride along it for this many nodes without that counting as a hit.
START_GRACE_NODES = 3

END_REASONS = ("end", "uvc", "lvc", "s-axis", "untrackable")


@dataclasses.dataclass
class BoundaryCurve:
    """One boundary curve: its type (e.g. 'upper (a)'), samples, and how it ended."""

    type: str
    direction: int  # +1 forward in s, −1 backward
    extreme: str  # "max" or "min" acceleration
    s: np.ndarray
    sdot: np.ndarray
    end_reason: str
    end_s: float

    def __repr__(self) -> str:
        return (f"BoundaryCurve({self.type!r}, {'forward' if self.direction > 0 else 'backward'} {self.extreme}, "
                f"s=[{self.s.min():.4g}, {self.s.max():.4g}], ends at {self.end_reason} s={self.end_s:.6g})")

    @property
    def start(self) -> tuple[float, float]:
        return float(self.s[0]), float(self.sdot[0])


def _pick(interval: tuple[float, float], extreme: str) -> float:
    return interval[1] if extreme == "max" else interval[0]


def integrate_curve(plane: PhasePlane, kind: str, direction: int, extreme: str, start_node: int, w0: float,
                    start_s: Optional[float] = None, start_rows: Optional[Rows] = None,
                    stop_at_uvc: bool = True, grace: bool = False) -> BoundaryCurve:
    """Integrate from (start_s or s[start_node], w0) towards the next nodes in ``direction``.

    With ``start_s``/``start_rows`` the curve starts between nodes (at a refined switching point):
    the first step goes from start_s to ``start_node``. ``grace`` (implied by start_s) lets a curve
    that starts on a VLC ride along it for a few nodes without counting as a hit.
    """
    grace = grace or start_s is not None
    s_nodes, w_lo, w_hi = plane.s, plane.w_min, plane.w_max
    n = s_nodes.size
    points_s: list[float] = []
    points_w: list[float] = []

    def finish(reason: str, s_end: float, w_end: float) -> BoundaryCurve:
        points_s.append(s_end)
        points_w.append(max(w_end, 0.0))
        return BoundaryCurve(kind, direction, extreme, np.array(points_s), np.sqrt(np.array(points_w)),
                             reason, float(s_end))

    if start_s is not None:
        rows = start_rows
        interval = sddot_interval(rows.P, rows.q, w0)
        if np.isnan(interval[0]):  # rounding at the VLC: step off it slightly
            interval = sddot_interval(rows.P, rows.q, w0 * (1 - 1e-9))
        points_s.append(start_s)
        points_w.append(w0)
        if np.isnan(interval[0]):
            return finish("untrackable", start_s, w0)
        w = w0 + 2.0 * (s_nodes[start_node] - start_s) * _pick(interval, extreme)
        k = start_node
        steps = 0
        w = _clamp_start(w, k, w_lo, w_hi)
    else:
        k, w, steps = start_node, w0, 0
        if grace:
            w = _clamp_start(w, k, w_lo, w_hi)
    while True:
        points_s.append(float(s_nodes[k]))
        points_w.append(w)
        if np.isnan(w_hi[k]):
            return finish("untrackable", s_nodes[k], w)
        interval = plane.sddot(k, w)
        if np.isnan(interval[0]):
            tol = CROSSING_TOLERANCE * (1.0 + w_hi[k])
            if w > w_hi[k] - tol:
                return finish("uvc", s_nodes[k], w)
            if w < w_lo[k] + tol:
                return finish("lvc" if w_lo[k] > 0 else "s-axis", s_nodes[k], w)
            return finish("untrackable", s_nodes[k], w)
        u = _pick(interval, extreme)
        k_next = k + direction
        if k_next < 0 or k_next >= n:
            return BoundaryCurve(kind, direction, extreme, np.array(points_s), np.sqrt(np.maximum(points_w, 0.0)),
                                 "end", float(s_nodes[k]))
        h = s_nodes[k_next] - s_nodes[k]
        w_pred = w + 2.0 * h * u
        w_new = w_pred
        if w_pred >= 0 and not np.isnan(w_hi[k_next]):
            corrector = plane.sddot(k_next, w_pred)
            if not np.isnan(corrector[0]):
                w_new = w + h * (u + _pick(corrector, extreme))
        steps += 1
        in_grace = grace and steps <= START_GRACE_NODES
        if w_new < 0.0:
            frac = w / (w - w_new) if w != w_new else 0.0
            return finish("s-axis", s_nodes[k] + frac * h, 0.0)
        if np.isnan(w_hi[k_next]):
            return finish("untrackable", s_nodes[k_next], w_new)
        tol = CROSSING_TOLERANCE * (1.0 + w_hi[k_next])
        if w_new > w_hi[k_next] + tol:
            if in_grace or not stop_at_uvc:
                w_new = w_hi[k_next]
            else:
                before, after = w - w_hi[k], w_new - w_hi[k_next]
                frac = before / (before - after) if before != after and before <= 0 else 1.0
                return finish("uvc", s_nodes[k] + frac * h, w_hi[k] + frac * (w_hi[k_next] - w_hi[k]))
        if w_lo[k_next] > 0 and w_new < w_lo[k_next] - tol:
            if in_grace:
                w_new = w_lo[k_next]
            else:
                before, after = w - w_lo[k], w_new - w_lo[k_next]
                frac = before / (before - after) if before != after and before >= 0 else 1.0
                return finish("lvc", s_nodes[k] + frac * h, w_lo[k] + frac * (w_lo[k_next] - w_lo[k]))
        k, w = k_next, w_new


def _clamp_start(w: float, k: int, w_lo: np.ndarray, w_hi: np.ndarray) -> float:
    if np.isnan(w_hi[k]):
        return w
    return float(min(max(w, w_lo[k]), w_hi[k]))
