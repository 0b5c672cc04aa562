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

from ..feasibility.canonical import FEASIBILITY_SLACK
from . import compiled
from .phase_plane import PhasePlane

#: Relative tolerance on w when testing whether a curve crossed a velocity limit curve.
CROSSING_TOLERANCE = 1e-9
#: A curve started on a VLC is checked with GRACE_TOLERANCE for this many nodes.
START_GRACE_NODES = 3
#: Relative excursion beyond a VLC treated as rounding near a curve's start.
GRACE_TOLERANCE = 1e-6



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
    #: s̈ at each sample: the extremal acceleration the curve follows there.
    sddot: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    #: Position of each sample in the phase plane's node order (fractional between nodes); it orders
    #: samples with equal s at a breakpoint (left limit before right limit).
    order: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))

    def __repr__(self) -> str:
        return (f"BoundaryCurve({self.type!r}, {'forward' if self.direction > 0 else 'backward'} {self.extreme}, "
                f"s=[{self.s.min():.4g}, {self.s.max():.4g}], ends at {self.end_reason} s={self.end_s:.6g})")

    @property
    def start(self) -> tuple[float, float]:
        return float(self.s[0]), float(self.sdot[0])


def _pick(interval: tuple[float, float], extreme) -> float:
    """The extremal s̈ ("max"/"min") or, for a number η ∈ [0, 1], η (s̈_max − s̈_min) + s̈_min (2.26)."""
    if extreme == "max":
        return interval[1]
    if extreme == "min":
        return interval[0]
    return interval[0] + float(extreme) * (interval[1] - interval[0])


def integrate_eta_curve(plane: PhasePlane, kind: str, direction: int, eta: float, s0: float, w0: float
                        ) -> BoundaryCurve:
    """A curve with s̈ = η (s̈_max − s̈_min) + s̈_min from (s0, w0) (thesis 2.26), stopped like the others."""
    s_nodes = plane.s
    if not s_nodes[0] - 1e-12 <= s0 <= s_nodes[-1] + 1e-12:
        from ..path.exceptions import PathSpecError

        raise PathSpecError(f"start s = {s0:.6g} is outside the path [{s_nodes[0]:.6g}, {s_nodes[-1]:.6g}]")
    exact = np.flatnonzero(np.abs(s_nodes - s0) <= 1e-12)
    if exact.size:
        node = int(exact[-1] if direction > 0 else exact[0])
        return integrate_curve(plane, kind, direction, eta, node, w0, grace=True)
    right = int(np.searchsorted(s_nodes, s0))
    node = right if direction > 0 else right - 1
    return integrate_curve(plane, kind, direction, eta, node, w0, prepend=(s0, w0), grace=True)


def integrate_curve(plane: PhasePlane, kind: str, direction: int, extreme: str, start_node: int, w0: float,
                    prepend: Optional[tuple[float, float]] = None, grace: bool = False,
                    slide: bool = False) -> BoundaryCurve:
    """Integrate from node ``start_node`` at w = ṡ² = w0 towards the next nodes in ``direction``.

    On a repair round's plane (``plane.reuse``) the previous round's curve from the same start is
    taken over when none of the nodes it reads (those it passed, ±1) changed; each plane records
    its curves in ``plane.memo`` for the next round.

    With ``prepend`` = (s*, w*) the curve starts at that point between nodes (a refined switching
    point): the first, partial step to ``start_node`` uses the extremal s̈ of ``start_node``'s
    feasible set at w* — the side the curve moves into — and ``w0`` is ignored. ``grace`` is for
    curves that start on a VLC: during the first START_GRACE_NODES steps an excursion beyond that VLC
    smaller than GRACE_TOLERANCE (relative) is rounding and is clamped rather than reported as a hit.
    With ``slide`` a curve that reaches the UVC follows it while that is feasible — s̈ = W′/2 allowed
    at both ends of the step just below the UVC — and ends only where it is forced out (trajectory
    planning; the verdict's boundary curves do not slide).
    """
    key = (kind, direction, extreme, int(start_node), float(w0),
           None if prepend is None else (float(prepend[0]), float(prepend[1])), bool(grace), bool(slide))
    curve = _reused_curve(plane, key)
    if curve is None:
        curve = _integrate(plane, kind, direction, extreme, start_node, w0, prepend, grace, slide)
    plane.memo.setdefault("curves", {})[key] = curve
    return curve


def _reused_curve(plane: PhasePlane, key: tuple) -> Optional[BoundaryCurve]:
    """The previous round's curve with these arguments if every node it read is unchanged."""
    reuse = plane.reuse
    if reuse is None:
        return None
    curve = reuse.previous.memo.get("curves", {}).get(key)
    if curve is None or curve.order.size == 0:
        return None
    first, last = int(np.floor(curve.order.min())) - 1, int(np.ceil(curve.order.max())) + 1
    return curve if reuse.nodes_unchanged(first, last) else None


def _integrate(plane: PhasePlane, kind: str, direction: int, extreme: str, start_node: int, w0: float,
               prepend: Optional[tuple[float, float]], grace: bool, slide: bool) -> BoundaryCurve:
    """:func:`integrate_curve`'s integration."""
    s_nodes, w_lo, w_hi = plane.node_lists()  # plain floats: this loop runs per node
    n = len(s_nodes)
    sddot = plane.sddot_table()
    side = {"max": 1, "min": 0}.get(extreme) if isinstance(extreme, str) else None  # else η (2.26)
    points_s: list[float] = [] if prepend is None else [float(prepend[0])]
    points_w: list[float] = [] if prepend is None else [float(prepend[1])]
    points_u: list[float] = []
    points_key: list[float] = [] if prepend is None else [start_node - 0.5 * direction]

    def result(reason: str, s_end: float) -> BoundaryCurve:
        u = np.array(points_u + [points_u[-1] if points_u else 0.0] * (len(points_s) - len(points_u)))
        return BoundaryCurve(kind, direction, extreme, np.array(points_s), np.sqrt(np.maximum(points_w, 0.0)),
                             reason, float(s_end), u, np.array(points_key))

    def finish(reason: str, s_end: float, w_end: float, key: Optional[float] = None) -> BoundaryCurve:
        points_s.append(float(s_end))
        points_w.append(max(float(w_end), 0.0))
        points_key.append(float(k if key is None else key))
        return result(reason, s_end)

    walk = compiled.walk if side is not None else None  # (compiled ordinary steps, when built)
    if walk is not None:
        native = sddot.native_layout() + plane.node_arrays()
        min_steps = START_GRACE_NODES if grace else 0  # (the grace steps' soft tests stay here)
    k, w, steps = start_node, float(w0), 0
    if prepend is not None:
        s_star, w_star = float(prepend[0]), float(prepend[1])
        w_side = _clamp_start(w_star, k, w_lo, w_hi)
        interval = sddot(k, w_side)
        if interval[0] != interval[0]:
            return finish("untrackable", s_nodes[k], w_side)
        points_u.append(_pick(interval, extreme))
        w = w_star + 2.0 * (s_nodes[k] - s_star) * _pick(interval, extreme)
    if grace:
        w = _clamp_start(w, k, w_lo, w_hi) if _near_vlc(w, k, w_lo, w_hi) else w
    while True:
        if walk is not None and steps >= min_steps:
            # The ordinary steps up to the next event, compiled: the same arithmetic as this loop, which
            # takes the event's step itself from the state returned.
            k, w, steps = walk(*native, k, w, steps, min_steps, direction, side, FEASIBILITY_SLACK,
                               CROSSING_TOLERANCE, points_s, points_w, points_key, points_u)
        if w_hi[k] != w_hi[k]:
            return finish("untrackable", s_nodes[k], w)
        interval = sddot(k, w)
        if interval[0] != interval[0]:
            tol = CROSSING_TOLERANCE * (1.0 + w_hi[k])
            if w > w_hi[k] - tol:
                return finish("uvc", s_nodes[k], w)
            if w < w_lo[k] + tol:
                return finish("lvc" if w_lo[k] > 0 else "s-axis", s_nodes[k], w)
            return finish("untrackable", s_nodes[k], w)
        points_s.append(float(s_nodes[k]))
        points_w.append(w)
        points_key.append(float(k))
        u = interval[side] if side is not None else _pick(interval, extreme)
        points_u.append(u)
        k_next = k + direction
        if k_next < 0 or k_next >= n:
            return result("end", float(s_nodes[k]))
        h = s_nodes[k_next] - s_nodes[k]
        w_pred = w + 2.0 * h * u
        w_new = w_pred
        if w_pred >= 0 and w_hi[k_next] == w_hi[k_next]:  # (x == x: not nan)
            corrector = sddot(k_next, w_pred)
            if corrector[0] == corrector[0]:
                w_new = w + h * (u + (corrector[side] if side is not None else _pick(corrector, extreme)))
        steps += 1
        soft = GRACE_TOLERANCE * (1.0 + w) if grace and steps <= START_GRACE_NODES else 0.0
        if w_new < 0.0:
            if w_new > -soft:
                w_new = 0.0
            else:
                frac = w / (w - w_new) if w != w_new else 0.0
                return finish("s-axis", s_nodes[k] + frac * h, 0.0, k + 0.5 * direction)
        if w_hi[k_next] != w_hi[k_next]:
            return finish("untrackable", s_nodes[k_next], w_new, k_next)
        tol = CROSSING_TOLERANCE * (1.0 + w_hi[k_next])
        if w_new > w_hi[k_next] + tol:
            slid = _slide(plane, k, k_next, h) if slide else None
            if w_new <= w_hi[k_next] + soft:
                w_new = float(w_hi[k_next])
            elif slid is not None:
                points_w[-1], points_u[-1] = slid[0], slid[1]
                w_new = slid[2]
            else:
                before, after = w - w_hi[k], w_new - w_hi[k_next]
                frac = before / (before - after) if before != after and before <= 0 else 1.0
                return finish("uvc", s_nodes[k] + frac * h, w_hi[k] + frac * (w_hi[k_next] - w_hi[k]),
                              k + 0.5 * direction)
        if w_lo[k_next] > 0 and w_new < w_lo[k_next] - tol:
            if w_new >= w_lo[k_next] - soft:
                w_new = float(w_lo[k_next])
            else:
                before, after = w - w_lo[k], w_new - w_lo[k_next]
                frac = before / (before - after) if before != after and before >= 0 else 1.0
                return finish("lvc", s_nodes[k] + frac * h, w_lo[k] + frac * (w_lo[k_next] - w_lo[k]),
                              k + 0.5 * direction)
        k, w = k_next, w_new


def _slide(plane: PhasePlane, k: int, k_next: int, h: float) -> Optional[tuple[float, float, float]]:
    """(w_k, u, w_next) of a step along the UVC from node k to k_next, or None if infeasible there."""
    from ..feasibility.canonical import w_interval_at_u

    if np.isnan(plane.w_max[k]) or np.isnan(plane.w_max[k_next]) or h == 0.0:
        return None
    w_k = plane.w_max[k] * (1.0 - GRACE_TOLERANCE)
    w_next = plane.w_max[k_next] * (1.0 - GRACE_TOLERANCE)
    u = (w_next - w_k) / (2.0 * h)
    for node, w in ((k, w_k), (k_next, w_next)):
        lo, hi = w_interval_at_u(plane.rows[node].P, plane.rows[node].q, u)
        if np.isnan(hi) or not lo <= w <= hi * (1.0 + GRACE_TOLERANCE):
            return None
    return w_k, u, w_next


def _near_vlc(w: float, k: int, w_lo: list[float], w_hi: list[float]) -> bool:
    if w_hi[k] != w_hi[k]:
        return False
    soft = GRACE_TOLERANCE * (1.0 + abs(w))
    return w_hi[k] < w <= w_hi[k] + soft or w_lo[k] - soft <= w < w_lo[k]


def _clamp_start(w: float, k: int, w_lo: list[float], w_hi: list[float]) -> float:
    if w_hi[k] != w_hi[k]:
        return w
    return float(min(max(w, w_lo[k]), w_hi[k]))
