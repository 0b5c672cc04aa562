"""Second verdict: discrete reachability by controllable sets (TOPP-RA's idea, exact at singular J).

On the phase plane's nodes the controllable set K_i is the set of w_i = ṡ_i² from which the end
(s_N, ṡ = 0) can be reached. TOPP-RA holds s̈ constant on each interval (w_{i+1} = w_i + 2 Δ_i u_i,
first order in Δ); pmsing uses the trapezoidal rule, second order like the boundary curves' Heun
steps, with an s̈ at each end of the interval:

    w_{i+1} = w_i + Δ_i (u_i + u'_{i+1}),   (u_i, w_i) ∈ P_i,   (u'_{i+1}, w_{i+1}) ∈ P_{i+1}.

With V_{i+1} = { w − Δ_i u' : (u', w) ∈ P_{i+1}, w ∈ K_{i+1} } (an interval), the recursion is

    K_N = {0} ∩ admissible,   K_i = { w : ∃u, (u, w) ∈ P_i,  w + Δ_i u ∈ V_{i+1} }.

P_i is the exact feasible polygon at node i (at a singular node only one s̈ per w is allowed; the
actuator forces are the eliminated variables), so each V and K is an interval computed exactly by
Fourier–Motzkin on two extra rows. v = w_i + Δ_i u_i = w_{i+1} − Δ_i u'_{i+1} is the trapezoid's
estimate of ṡ² at mid-interval and is kept ≥ 0. The path is trackable iff 0 ∈ K_0.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..feasibility.canonical import COEFFICIENT_TOLERANCE, FEASIBILITY_SLACK, normalised_rows, w_range
from ..stacked_list import stacked_field
from . import compiled
from .phase_plane import PhasePlane

#: 0 ∈ K_0 is accepted with this slack on w (1/s²).
ZERO_SLACK = 1e-9


@dataclasses.dataclass
class ReachabilityVerdict:
    """Controllable sets K_i = [lo_i, hi_i] in ṡ² (nan where empty) and the verdict."""

    trackable: bool
    reason: str
    failure_s: list[float] | None
    controllable_min: np.ndarray
    controllable_max: np.ndarray

    def __repr__(self) -> str:
        return f"ReachabilityVerdict(trackable={self.trackable}, reason={self.reason!r})"


def controllable_sets(plane: PhasePlane) -> tuple[np.ndarray, np.ndarray]:
    """K_i = [lo_i, hi_i] for every node, from the end backwards (nan from the first empty set on).

    The recursion runs on Python floats (:func:`w_range`, :func:`normalised_rows`): the same
    arithmetic as numpy's :func:`w_interval` on the same rows, without its per-call overhead on a
    handful of rows per node. When the compiled recursion (``_controllable.c``, loaded by
    :mod:`.compiled`) is built it takes the nodes instead, with the same operations in the same
    order; a node it cannot take (a NaN combination, which w_range hands to numpy) comes back here.
    """
    n = len(plane)
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    if plane.admissible[-1] and plane.w_min[-1] <= ZERO_SLACK:
        lo[-1], hi[-1] = 0.0, 0.0
    else:
        return lo, hi
    s = plane.s.tolist()
    admissible = plane.admissible.tolist()
    rows = plane.rows
    recurse = compiled.recurse
    if recurse is not None:
        P, q, offset = _flat_rows(rows)
        nodes = (P, q, offset, np.ascontiguousarray(plane.s, dtype=float),
                 np.ascontiguousarray(plane.admissible, dtype=np.int8))
    lo_next, hi_next = 0.0, 0.0
    here = None  # (node, its row lists) of the last node the loop below read: node i + 1's next time
    i = n - 2
    while i >= 0:
        if recurse is not None:
            i, lo_next, hi_next, status = recurse(*nodes, i, lo_next, hi_next, lo, hi, COEFFICIENT_TOLERANCE,
                                                  FEASIBILITY_SLACK)
            if status != 2:  # done, or the recursion ends where the loop below would break
                break
        if not admissible[i]:
            break
        h = s[i + 1] - s[i]
        # V_{i+1}: range of v = w − h u' over P_{i+1} ∩ {w ∈ K_{i+1}}; in (u', v), w = v + h u'.
        alpha, beta, q_next = here[1] if here is not None and here[0] == i + 1 else _row_lists(rows[i + 1])
        beta = beta + [1.0, -1.0]  # the band lo_{i+1} ≤ w ≤ hi_{i+1}
        alpha_v = [a + h * b for a, b in zip(alpha + [0.0, 0.0], beta)]
        # v is also the trapezoid's estimate of w at mid-interval: it must not be negative (a start
        # from rest needs s̈ ≥ 0, an arrival at rest s̈ ≤ 0) — hence the clamp to v ≥ 0.
        v_lo, v_hi = w_range(*normalised_rows(alpha_v, beta, q_next + [hi_next, -lo_next]), clamp=True)
        if v_lo != v_lo:
            break
        # K_i: w-range of P_i ∩ {v_lo ≤ w + h u ≤ v_hi}.
        here = (i, _row_lists(rows[i]))
        alpha, beta, q_here = here[1]
        lo_i, hi_i = w_range(*normalised_rows(alpha + [h, -h], beta + [1.0, -1.0], q_here + [v_hi, -v_lo]))
        lo[i], hi[i] = lo_i, hi_i
        if lo_i != lo_i:
            break
        lo_next, hi_next = lo_i, hi_i
        i -= 1
    return lo, hi


def _flat_rows(rows) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All nodes' rows as (P (R, 2), q (R,), offsets (N + 1,)) for the compiled recursion."""
    sizes = np.array([r.q.size for r in rows], dtype=np.intc)
    offset = np.zeros(len(rows) + 1, dtype=np.intc)
    np.cumsum(sizes, out=offset[1:])
    if sizes.size and int(sizes.min()) == int(sizes.max()):
        P = stacked_field(rows, "P", lambda: np.array([r.P for r in rows])).reshape(-1, 2)
        q = stacked_field(rows, "q", lambda: np.array([r.q for r in rows])).reshape(-1)
    else:
        P = np.concatenate([r.P.reshape(-1, 2) for r in rows]) if rows else np.zeros((0, 2))
        q = np.concatenate([r.q.reshape(-1) for r in rows]) if rows else np.zeros(0)
    return np.ascontiguousarray(P, dtype=float), np.ascontiguousarray(q, dtype=float), offset


def _row_lists(rows) -> tuple[list[float], list[float], list[float]]:
    return rows.P[:, 0].tolist(), rows.P[:, 1].tolist(), rows.q.tolist()


def reachability_verdict(plane: PhasePlane) -> ReachabilityVerdict:
    lo, hi = controllable_sets(plane)
    if not plane.admissible.all():
        a, b = plane.untrackable_intervals()[0]
        return ReachabilityVerdict(False, f"locally untrackable on [{a:.4g}, {b:.4g}]", [a, b], lo, hi)
    if np.isnan(lo[-1]):
        return ReachabilityVerdict(False, f"the manipulator cannot stop at the path end s = {plane.s[-1]:.4g}",
                                   [float(plane.s[-1])] * 2, lo, hi)
    empty = np.flatnonzero(np.isnan(lo))
    if empty.size:
        k = int(empty[-1])
        s_k = float(plane.s[k])
        return ReachabilityVerdict(False, f"no admissible velocity at s = {s_k:.4g} can still reach the end",
                                   [s_k, float(plane.s[k + 1])], lo, hi)
    if lo[0] > ZERO_SLACK:
        return ReachabilityVerdict(False, "the end cannot be reached from rest at the start "
                                          f"(smallest controllable ṡ(s0) = {np.sqrt(lo[0]):.4g})",
                                   [float(plane.s[0])] * 2, lo, hi)
    return ReachabilityVerdict(True, "trackable", None, lo, hi)
