"""Second verdict: discrete reachability by controllable sets (TOPP-RA's idea, exact at singular J).

On the phase plane's nodes, with u_i = s̈ constant on [s_i, s_{i+1}] so that w_{i+1} = w_i + 2 Δ_i u_i,
the controllable set K_i is the set of w_i from which the end (s_N, ṡ = 0) can be reached:

    K_N = {0} ∩ admissible,   K_i = { w : ∃u, (u, w) ∈ P_i,  w + 2 Δ_i u ∈ K_{i+1} }.

P_i is the exact feasible polygon at node i (so at a singular node only one s̈ per w is allowed,
and actuator forces are the eliminated variables); each K_i is an interval computed exactly by
Fourier–Motzkin on two extra rows. The path is trackable iff 0 ∈ K_0.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..feasibility.canonical import w_interval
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
    n = len(plane)
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    if plane.admissible[-1] and plane.w_min[-1] <= ZERO_SLACK:
        lo[-1], hi[-1] = 0.0, 0.0
    else:
        return lo, hi
    for i in range(n - 2, -1, -1):
        if np.isnan(lo[i + 1]) or not plane.admissible[i]:
            break
        h = plane.s[i + 1] - plane.s[i]
        extra = np.array([[2 * h, 1.0], [-2 * h, -1.0]])
        norms = np.linalg.norm(extra, axis=1)
        rows = plane.rows[i]
        P = np.vstack([rows.P, extra / norms[:, None]])
        q = np.concatenate([rows.q, np.array([hi[i + 1], -lo[i + 1]]) / norms])
        lo[i], hi[i] = w_interval(P, q)
    return lo, hi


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
