"""Switching points on the velocity limit curves (thesis 2.2.4), by 1-D search along s.

On a VLC W(s) (W = ṡ², upper: w_max, lower: w_min) the feasible slope of a trajectory in w is
2 s̈ (dw/ds = 2 s̈). With ū the feasible s̈ at the curve (one value at non-critical points),

    upper: sink  ⇔ 2 ū > W′ (trajectories leave the admissible region), source ⇔ 2 ū < W′;
    lower: sink  ⇔ 2 ū < W′,                                          source ⇔ 2 ū > W′.

A switching point is where a VLC turns from sink (left) to source (right): tangency and critical
points are sign changes of f(s) = 2 ū(s, W(s)) − W′(s), bracketed on the nodes and refined by
bisection with the exact model (the thesis's future-work item: a 1-D search instead of a 2-D grid);
discontinuity points (types a–d, Fig. 2.21) come from the left and right limits at breakpoints.
"""

from __future__ import annotations

import dataclasses
import heapq
from typing import Callable, Iterator, Optional

import numpy as np
from ..brent import find_root

from ..feasibility.canonical import Rows, binding_constraint, constraint_w, sddot_interval, w_range
from ..path_dynamics.coefficients import PathDynamics
from .phase_plane import PhasePlane

#: Step of the central difference for W′(s) during refinement.
SLOPE_STEP = 1e-6
#: Refinement stops when the bracket in s is this short: a tenth of SLOPE_STEP, since closer to a
#: critical point (a kink of the VLC) than SLOPE_STEP the central difference straddles the kink and
#: cannot locate it any better.
BISECTION_TOLERANCE = 1e-7


@dataclasses.dataclass(frozen=True)
class SwitchingPoint:
    """A switching point: where, of which kind, on which curve."""

    s: float
    sdot: float
    kind: str  # "tangency/critical", "discontinuity (a)" … "(d)"
    curve: str  # "uvc" or "lvc"
    node: int  # nearest node at or after s (for integration)
    rows: Rows  # exact feasible-set rows at s (the side the curve continues on)

    def __repr__(self) -> str:
        return f"SwitchingPoint(s={self.s:.6g}, sdot={self.sdot:.6g}, kind={self.kind!r}, curve={self.curve!r})"

    def as_dict(self) -> dict:
        return {"s": self.s, "sdot": self.sdot, "kind": self.kind, "curve": self.curve}


def _middle_sddot(interval: Callable[..., tuple[float, float]], w: float, *where) -> float:
    """Middle of the s̈ interval ``interval(*where, w)`` at ṡ² = w; on a VLC, where rounding may leave
    it empty, just below."""
    lo, hi = interval(*where, w)
    if lo != lo:
        lo, hi = interval(*where, w * (1 - 1e-9))
    return 0.5 * (lo + hi)


def _middle_sddot_many(table, nodes: np.ndarray, w: np.ndarray) -> np.ndarray:
    """:func:`_middle_sddot` of a :class:`SddotTable` at many nodes at once (the same values)."""
    lo, hi = table.many(nodes, w)
    again = np.flatnonzero(lo != lo)
    if again.size:
        lo[again], hi[again] = table.many(nodes[again], w[again] * (1 - 1e-9))
    return 0.5 * (lo + hi)


def _feasible_sddot(rows: Rows, w: float) -> float:
    return _middle_sddot(sddot_interval, w, rows.P, rows.q)


def _node_slopes(plane: PhasePlane, W: np.ndarray) -> np.ndarray:
    """W′ at nodes: central differences within a smooth piece, one-sided at its ends."""
    s, side = plane.s, plane.side
    n = s.size
    left = np.zeros(n, dtype=bool)
    right = np.zeros(n, dtype=bool)
    # A neighbour counts if it is on the same smooth piece (not across a breakpoint's two sides).
    left[1:] = (s[:-1] < s[1:]) & (side[1:] != 1) & (side[:-1] != -1)
    right[:-1] = (s[1:] > s[:-1]) & (side[:-1] != -1) & (side[1:] != 1)
    slope = np.full(n, np.nan)
    Wl, Wr = np.empty(n), np.empty(n)
    sl, sr = np.empty(n), np.empty(n)
    Wl[1:], sl[1:] = W[:-1], s[:-1]
    Wr[:-1], sr[:-1] = W[1:], s[1:]
    both = left & right
    only_left = left & ~right
    only_right = right & ~left
    slope[both] = (Wr[both] - Wl[both]) / (sr[both] - sl[both])
    slope[only_left] = (W[only_left] - Wl[only_left]) / (s[only_left] - sl[only_left])
    slope[only_right] = (Wr[only_right] - W[only_right]) / (sr[only_right] - s[only_right])
    return slope


class _ExactCurve:
    """W(s) and f(s) from the exact model, for refinement.

    The first evaluation of a search starts the kinematics from the bracket's node (``start``), the
    later ones from the last solution — all within the bracket, so the robot's predictor and chord
    step apply (one Newton step instead of a fresh solve from the node's configuration).
    """

    def __init__(self, plane: PhasePlane, upper: bool) -> None:
        self.plane, self.upper = plane, upper
        self._seed: Optional[np.ndarray] = None
        # Rows by s where they depend on s alone (PathDynamics.memoryless, its own rows): a bracket's
        # point is evaluated again once located (its W), the same rows.
        dynamics = plane.dynamics
        alone = dynamics.memoryless and type(dynamics).rows_at_many is PathDynamics.rows_at_many \
            and type(dynamics).rows_at_s is PathDynamics.rows_at_s
        self._known: Optional[dict[float, Rows]] = {} if alone else None

    def start(self, q_seed: np.ndarray) -> None:
        self._seed = q_seed

    def node_rows(self, k: int) -> Optional[Rows]:
        """The plane's rows at node k where they are the exact model's at s_k (a memoryless model's,
        off breakpoints: the same rows, bit for bit —
        tests/test_verification.py::test_memoryless_node_rows_are_the_exact_rows), else None."""
        if self._known is None or self.plane.side[k] != 0:
            return None
        rows = self.plane.rows[k]
        self._known.setdefault(float(self.plane.s[k]), rows)
        return rows

    def rows(self, s: float) -> Rows:
        return self.rows_many([s])[0]

    def rows_many(self, s_values: list[float]) -> list[Rows]:
        """Exact rows at several s, in this order (one batch where the dynamics can)."""
        seed, self._seed = self._seed, None
        known = self._known
        if known is None:
            return self.plane.dynamics.rows_at_many(s_values, seed, self.plane.sdot_upper_bound)
        missing = [s for s in dict.fromkeys(s_values) if s not in known]
        if missing:
            known.update(zip(missing, self.plane.dynamics.rows_at_many(missing, seed, self.plane.sdot_upper_bound)))
        return [known[s] for s in s_values]

    def _value(self, rows: Rows) -> float:
        lo, hi = w_range(rows.P[:, 0].tolist(), rows.P[:, 1].tolist(), rows.q.tolist())
        return hi if self.upper else lo

    def W(self, s: float) -> tuple[float, Rows]:
        rows = self.rows(s)
        return self._value(rows), rows

    def W_many(self, s_values: list[float]) -> list[tuple[float, Rows]]:
        return [(self._value(rows), rows) for rows in self.rows_many(s_values)]

    def f(self, s: float) -> float:
        (w, rows), (w_plus, _), (w_minus, _) = self.W_many([s, s + SLOPE_STEP, s - SLOPE_STEP])
        slope = (w_plus - w_minus) / (2 * SLOPE_STEP)
        return 2.0 * _feasible_sddot(rows, w) - slope


class _NotANumber(Exception):
    pass


def _finite_f(curve: _ExactCurve) -> Callable[[float], float]:
    """curve.f, raising _NotANumber where it is nan (for the root finder)."""
    def f(s: float) -> float:
        value = curve.f(s)
        if value != value:
            raise _NotANumber
        return value
    return f


def _refine(curve: _ExactCurve, a: float, b: float, fa: float, before: Optional[float] = None,
            after: Optional[float] = None) -> Optional[float]:
    """Root of f in [a, b] (f(a) = fa and f(b) of opposite signs) to BISECTION_TOLERANCE.

    Brent's method (bracketing, so it cannot leave [a, b]; a handful of exact-model evaluations
    instead of bisection's ~25); where f is nan inside the bracket, plain bisection decides.

    The nodes' f takes its slope from central differences over two grid steps, so near a tangency
    its sign change can come one interval early or late. When the exact f keeps the sink's sign at
    b, the switch lies after b: it is searched in [b, after] (the next node on the same smooth
    piece), and when f already has the source's sign at a, in [before, a]. (Through 0.3.0.dev5 the
    first case bisected onto b: on thesis path 3 with N = 300 the LVC's tangency at 1.5996 was
    reported at 1.5819, one node early.) None when neither neighbour holds the switch either:
    the nodes' sign change came from their central differences straddling a jump or kink of the
    VLC outside [a, b] (a robust crossing band's end), and the exact model sees no switch from sink
    to source here.
    """
    f = _finite_f(curve)
    try:
        fb = f(b)
        if (fb > 0) != (fa > 0) and fb != 0.0:
            fa_exact = f(a)
            if fa_exact != 0.0 and (fa_exact > 0) == (fb > 0):
                if before is not None:  # source already at a: the switch may lie before it
                    f_before = f(before)
                    if f_before != 0.0 and (f_before > 0) != (fb > 0):
                        return find_root(f, before, a, xtol=BISECTION_TOLERANCE, fa=f_before, fb=fa_exact)
                return None
            return find_root(f, a, b, xtol=BISECTION_TOLERANCE, fa=fa_exact, fb=fb)
        if after is not None and fb != 0.0:  # still the sink at b: the switch may lie after it
            f_after = f(after)
            if f_after != 0.0 and (f_after > 0) != (fb > 0):
                return find_root(f, b, after, xtol=BISECTION_TOLERANCE, fa=fb, fb=f_after)
    except (_NotANumber, ValueError):
        pass
    return _bisect(curve, a, b, fa)


def _bisect(curve: _ExactCurve, a: float, b: float, fa: float) -> float:
    """Plain bisection of f's sign change in [a, b] to BISECTION_TOLERANCE (stops at a nan)."""
    while b - a > BISECTION_TOLERANCE:
        m = 0.5 * (a + b)
        fm = curve.f(m)
        if np.isnan(fm):
            break
        if (fm > 0) == (fa > 0):
            a, fa = m, fm
        else:
            b = m
    return 0.5 * (a + b)


def _refine_beside_edge(curve: _ExactCurve, a: float, b: float, sign: float) -> Optional[float]:
    """Root of f in a bracket [a, b] next to a robust crossing band's end (:func:`_structure_edge`).

    The exact f is evaluated only inside [a + 2h, b − 2h] (h = SLOPE_STEP), where its central
    difference cannot straddle the band's end (band ends are nodes): near the end, f is that of
    the VLC's jump there (~1/h), and a search on [a, b] converges onto the jump, a point h from the
    end where f does not change sign. None unless f goes from sink to source inside: the sign change
    of the nodes' f then came from the band end, which :func:`_edge_point` classifies."""
    a, b = a + 2.0 * SLOPE_STEP, b - 2.0 * SLOPE_STEP
    if not a < b:
        return None
    fa, fb = curve.f(a), curve.f(b)
    if not (sign * fa > 0 and sign * fb < 0):  # (nan, one sign, or a zero at an end: no switch inside)
        return None
    try:
        return find_root(_finite_f(curve), a, b, xtol=BISECTION_TOLERANCE, fa=fa, fb=fb)
    except (_NotANumber, ValueError):
        return _bisect(curve, a, b, fa)


#: A kink is accepted as the switching point when the binding constraints' w agree with the exact
#: VLC there to this relative tolerance.
KINK_TOLERANCE = 1e-9


def _critical_point(curve: _ExactCurve, plane: PhasePlane, k: int, j: int, sign: float) -> Optional[float]:
    """A critical point (kink of the VLC) between nodes k and j, located exactly; None otherwise.

    If a different constraint binds the VLC at the two nodes, the kink is the root of the smooth
    w_a(s) − w_b(s) of the two constraints (Brent's method, one model evaluation per step, instead
    of bisecting the discontinuous f). It is the switching point if the VLC really is w_a = w_b
    there and turns from sink (slope of a) to source (slope of b); otherwise None, and the caller
    bisects f as before.
    """
    rows_k, rows_j = plane.rows[k], plane.rows[j]
    if rows_k.P.shape != rows_j.P.shape:
        return None
    a = binding_constraint(rows_k.P, rows_k.q, curve.upper)
    b = binding_constraint(rows_j.P, rows_j.q, curve.upper)
    if a is None or b is None or a == b:
        return None
    cache: dict[float, Rows] = {}
    for node in (k, j):  # (the nodes' own rows where they are exact: two model evaluations fewer)
        known = curve.node_rows(node)
        if known is not None:
            cache[float(plane.s[node])] = known

    def rows(s: float) -> Rows:
        if s not in cache:
            cache[s] = curve.rows(s)
        return cache[s]

    def g(s: float) -> float:
        r = rows(s)
        if r.P.shape != rows_k.P.shape:  # another row structure (e.g. a robust set's reduced rows)
            raise ValueError("row structure changed")
        return constraint_w(r.P, r.q, a) - constraint_w(r.P, r.q, b)

    s_k, s_j = float(plane.s[k]), float(plane.s[j])
    try:
        g_k, g_j = g(s_k), g(s_j)
        if not (np.isfinite(g_k) and np.isfinite(g_j)) or g_k * g_j >= 0:
            return None
        root = find_root(g, s_k, s_j, xtol=1e-12)
    except (ValueError, ZeroDivisionError):
        return None
    r = rows(root)
    w_a, w_b = constraint_w(r.P, r.q, a), constraint_w(r.P, r.q, b)
    lo, hi = w_range(r.P[:, 0].tolist(), r.P[:, 1].tolist(), r.q.tolist())  # (w_interval's, in floats)
    w_exact = hi if curve.upper else lo
    if not abs(w_exact - w_a) <= KINK_TOLERANCE * (1.0 + abs(w_a)):
        return None  # another constraint binds there: not a simple kink
    # Sink on the left (slope of a), source on the right (slope of b). At the kink itself the
    # feasible s̈ on the VLC jumps (a's pair binds on the left, b's on the right), so each side's
    # test takes its own one-sided s̈ and slope.
    h = SLOPE_STEP
    left, right = curve.rows_many([root - h, root + h])
    w_left, w_right = constraint_w(left.P, left.q, a), constraint_w(right.P, right.q, b)
    slope_a = (w_a - w_left) / h
    slope_b = (w_right - w_b) / h
    u_left, u_right = _feasible_sddot(left, w_left), _feasible_sddot(right, w_right)
    if sign * (2.0 * u_left - slope_a) > 0 and sign * (2.0 * u_right - slope_b) < 0:
        return root
    return None


def find_switching_points(plane: PhasePlane, upper: bool, s_range: Optional[tuple[float, float]] = None
                          ) -> list[SwitchingPoint]:
    """Switching points on the UVC (upper=True) or LVC, optionally within s_range."""
    return list(iter_switching_points(plane, upper, s_range))


def iter_switching_points(plane: PhasePlane, upper: bool, s_range: Optional[tuple[float, float]] = None
                          ) -> Iterator[SwitchingPoint]:
    """:func:`find_switching_points` one point at a time, in the same order (increasing s), each
    located only when the points before it have been taken — a caller that stops early (the
    planner, at the first boundary curve that fails) leaves the later brackets unsearched.

    A bracket [k, k + 1] finds its point within [s_{k−1}, s_{k+2}], so once the brackets before a
    bracket k are done, every point found with s < s_{k−1} comes before all that are still to be
    found; ties keep the order of the full list (brackets in order, then the breakpoints' points)."""
    W = plane.w_max if upper else plane.w_min
    s = plane.s
    valid = plane.admissible & (~plane.capped() if upper else (plane.w_min > 0))
    slope = _node_slopes(plane, W)
    f = np.full(s.size, np.nan)
    f[valid] = 2.0 * _middle_sddot_many(plane.sddot_table(), np.flatnonzero(valid), W[valid]) - slope[valid]
    # Upper: sink f > 0 then source f < 0.  Lower: sink f < 0 then source f > 0.
    sign = 1.0 if upper else -1.0
    curve = _ExactCurve(plane, upper)
    lo_s, hi_s = s_range if s_range is not None else (s[0], s[-1])
    reuse = plane.reuse
    previous = reuse.previous.memo.get("brackets", {}) if reuse is not None else {}
    brackets = plane.memo.setdefault("brackets", {})
    # The brackets: adjacent valid nodes on one smooth piece, k within s_range, f from sink to source.
    with np.errstate(invalid="ignore"):
        sink_to_source = (valid[:-1] & valid[1:] & (s[1:] > s[:-1]) & ~np.isnan(f[:-1]) & ~np.isnan(f[1:])
                          & (lo_s <= s[:-1]) & (s[:-1] <= hi_s) & (sign * f[:-1] > 0) & (sign * f[1:] < 0))
    # Waiting points as (s, 0 for a bracket's | 1 for a breakpoint's, sequence, point): the sort key of
    # the full list (a stable sort of the brackets' points followed by the breakpoints').
    waiting = [(p.s, 1, i, p) for i, p in enumerate(_discontinuity_points(plane, upper, f, W, lo_s, hi_s))]
    heapq.heapify(waiting)
    found: list[SwitchingPoint] = []  # the brackets' points so far (the duplicate test reads them)
    for k in np.flatnonzero(sink_to_source).tolist():
        bound = float(s[max(k - 1, 0)])  # no point still to be found lies before s_{k−1}
        while waiting and waiting[0][0] < bound:
            yield heapq.heappop(waiting)[3]
        j = k + 1
        key = (upper, k, float(f[k]), float(f[j]))
        outcome = previous.get(key)
        if outcome is None or not _bracket_unchanged(plane, k, j):
            outcome = _bracket(curve, plane, k, j, f, valid, sign, upper)
        brackets[key] = outcome
        kind, point = outcome
        if point is None:
            continue
        if kind != "refined" and any(abs(point.s - p.s) <= BISECTION_TOLERANCE for p in found):
            continue  # the same kink (or band end), already found from the neighbouring bracket
        heapq.heappush(waiting, (point.s, 0, len(found), point))
        found.append(point)
    while waiting:
        yield heapq.heappop(waiting)[3]


def _bracket_unchanged(plane: PhasePlane, k: int, j: int) -> bool:
    """Whether a repair round's bracket [k, j] reads only what did not change: nodes k − 2 … j + 2
    (slopes, binding constraints, structure edges) and the exact rows within [s_{k−2}, s_{j+2}]
    (every evaluation lies within 2·SLOPE_STEP of [s_{k−1}, s_{j+1}])."""
    reuse, n = plane.reuse, len(plane)
    lo, hi = max(k - 2, 0), min(j + 2, n - 1)
    return reuse.nodes_unchanged(lo, hi) and reuse.span_unchanged(float(plane.s[lo]) - 4 * SLOPE_STEP,
                                                                  float(plane.s[hi]) + 4 * SLOPE_STEP)


def _bracket(curve: "_ExactCurve", plane: PhasePlane, k: int, j: int, f: np.ndarray, valid: np.ndarray,
             sign: float, upper: bool) -> tuple[str, Optional[SwitchingPoint]]:
    """The switching point in the bracket [k, j] where f changes from sink to source, with how it
    was found: ("critical" | "refined" | "edge", point) or ("none", None). Every exact evaluation
    starts from node k's configuration, so the outcome depends on this bracket alone (a repair round
    takes it over when that is unchanged)."""
    s = plane.s
    seed = plane.coefficients[k].q
    curve.start(seed)
    root = _critical_point(curve, plane, k, j, sign)
    kind = "critical"
    # The nodes' f uses central differences over two grid steps: a kink in the interval before k or
    # after j can flip the sign here. Then the constraint binding one node further out meets the
    # other end's: the kink is located as above.
    for left, right in ((k - 1, j), (k, j + 1)):
        if root is not None or left < 0 or right >= s.size or not (valid[left] and valid[right]):
            continue
        if s[left] < s[k] or s[right] > s[j]:
            curve.start(seed)
            root = _critical_point(curve, plane, left, right, sign)
    if root is None:
        # Next to a robust crossing band's end the exact f is searched away from the end only.
        edge = _structure_edge(plane, k, j, valid) if getattr(plane.dynamics, "bands", None) else None
        curve.start(seed)
        if edge is not None:
            root, kind = _refine_beside_edge(curve, float(s[k]), float(s[j]), sign), "refined"
        else:
            root, kind = _refine(curve, s[k], s[j], f[k], *_neighbours(plane, k, j)), "refined"
        if root is None:
            # No switch inside [s_k, s_j] by the exact f: the nodes' sign change came from a node
            # nearby where the rows change structure (a robust crossing band's end), whose kink or
            # jump the central differences straddle. Test that node's sides.
            edge = _structure_edge(plane, k, j, valid)
            if edge is None:
                return "none", None
            curve.start(seed)
            point = _edge_point(curve, float(s[edge]), edge, sign, upper)
            return ("edge", point) if point is not None else ("none", None)
    curve.start(seed)
    w_root, rows = curve.W(root)
    if not np.isfinite(w_root):
        return "none", None  # no admissible velocity at the refined root: the VLC breaks off between nodes
    return kind, SwitchingPoint(root, float(np.sqrt(max(w_root, 0.0))), "tangency/critical",
                                   "uvc" if upper else "lvc", j, rows)


def _neighbours(plane: PhasePlane, k: int, j: int) -> tuple[Optional[float], Optional[float]]:
    """(s_{k−1}, s_{j+1}) where those nodes are admissible, off breakpoints and on the bracket's smooth
    piece (else None): how far :func:`_refine` may look past the bracket [k, j]."""
    s, side, ok = plane.s, plane.side, plane.admissible
    before = float(s[k - 1]) if k >= 1 and ok[k - 1] and side[k - 1] == 0 and s[k - 1] < s[k] else None
    after = float(s[j + 1]) if j + 1 < s.size and ok[j + 1] and side[j + 1] == 0 and s[j + 1] > s[j] else None
    return before, after


def _structure_edge(plane: PhasePlane, k: int, j: int, valid: np.ndarray) -> Optional[int]:
    """The node next to the bracket [k, j] (k − 1, k, j or j + 1) where the rows change structure
    (another row count than a neighbour's: a robust crossing band's end), or None."""
    count = len(plane)
    for e in (k - 1, k, j, j + 1):
        if not 0 < e < count - 1 or not valid[e]:
            continue
        shape = plane.rows[e].P.shape
        if plane.rows[e - 1].P.shape != shape or plane.rows[e + 1].P.shape != shape:
            return e
    return None


#: A change of the VLC across a structure edge below this (relative) is continuity, not a jump.
GRACE_JUMP = 1e-6


def _edge_point(curve: "_ExactCurve", s_edge: float, edge: int, sign: float, upper: bool) -> Optional[SwitchingPoint]:
    """The switching point where the rows change structure at node ``edge`` (s_edge), or None.

    The VLC's one-sided values and slopes there come from the exact rows SLOPE_STEP and twice that
    to either side (s_edge belongs to the side whose rows it has; the other side's limit is
    extrapolated). Continuous there, it is a kink: a switching point if it turns from sink to
    source. Otherwise it is a jump, classified like a breakpoint's (thesis Fig. 2.21): on the UVC,
    up with a sink on the left (a, at the left value) or down with a source on the right (b, at the
    right value); on the LVC, down with a sink on the left (c) or up with a source on the right (d).
    """
    h = SLOPE_STEP
    (w_mid, rows_mid), (w_left, rows_left), (w_left2, _), (w_right, rows_right), (w_right2, _) = curve.W_many(
        [s_edge, s_edge - h, s_edge - 2 * h, s_edge + h, s_edge + 2 * h])
    if not all(np.isfinite(v) for v in (w_mid, w_left, w_left2, w_right, w_right2)):
        return None
    in_left = rows_mid.P.shape == rows_left.P.shape
    # The other side's limit at s_edge, extrapolated linearly from its two samples (error O(h²)).
    left_value, right_value = (w_mid, 2.0 * w_right - w_right2) if in_left else (2.0 * w_left - w_left2, w_mid)
    slope_left = (w_mid - w_left) / h if in_left else (w_left - w_left2) / h
    slope_right = (w_right2 - w_right) / h if in_left else (w_right - w_mid) / h
    sink = sign * (2.0 * _feasible_sddot(rows_left, w_left) - slope_left) > 0
    source = sign * (2.0 * _feasible_sddot(rows_right, w_right) - slope_right) < 0
    jump = right_value - left_value
    if abs(jump) <= GRACE_JUMP * (1.0 + abs(left_value)):
        kind, w = ("band end (kink)", w_mid) if sink and source else (None, 0.0)
    elif (jump > 0) == upper:  # up on the UVC, down on the LVC: the left side decides
        kind, w = ((f"band end ({'a' if upper else 'c'})", left_value) if sink else (None, 0.0))
    else:
        kind, w = ((f"band end ({'b' if upper else 'd'})", right_value) if source else (None, 0.0))
    if kind is None:
        return None
    return SwitchingPoint(s_edge, float(np.sqrt(max(w, 0.0))), kind, "uvc" if upper else "lvc",
                          edge + 1 if in_left else edge, rows_mid)


def _discontinuity_points(plane: PhasePlane, upper: bool, f: np.ndarray, W: np.ndarray, lo_s: float,
                          hi_s: float) -> list[SwitchingPoint]:
    out = []
    s, side = plane.s, plane.side
    at_breaks = (side[:-1] == -1) & (side[1:] == 1) & (s[:-1] == s[1:]) & (lo_s <= s[:-1]) & (s[:-1] <= hi_s)
    for k in np.flatnonzero(at_breaks).tolist():  # a breakpoint's left and right nodes
        left, right = k, k + 1
        if not (plane.admissible[left] and plane.admissible[right]):
            continue
        wl, wr = W[left], W[right]
        if upper:
            if wl < wr and f[left] > 0:  # (a): left limit is a sink
                out.append(SwitchingPoint(float(s[k]), float(np.sqrt(wl)), "discontinuity (a)", "uvc", right,
                                          plane.rows[right]))
            elif wl > wr and f[right] < 0:  # (b): right limit is a source
                out.append(SwitchingPoint(float(s[k]), float(np.sqrt(wr)), "discontinuity (b)", "uvc", right,
                                          plane.rows[right]))
        else:
            if wl > wr and wl > 0 and f[left] < 0:  # (c)
                out.append(SwitchingPoint(float(s[k]), float(np.sqrt(wl)), "discontinuity (c)", "lvc", right,
                                          plane.rows[right]))
            elif wl < wr and wr > 0 and f[right] > 0:  # (d)
                out.append(SwitchingPoint(float(s[k]), float(np.sqrt(wr)), "discontinuity (d)", "lvc", right,
                                          plane.rows[right]))
    return out
