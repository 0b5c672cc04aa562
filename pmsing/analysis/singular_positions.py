"""Force-singular positions along a path: roots of det J(s), or zeros of σ_min(J(s)), by 1-D search."""

from __future__ import annotations

from typing import Sequence

import numpy as np
from ..brent import find_root, minimize_bounded

from ..path_dynamics import PathCoefficients, PathDynamics

#: σ_min/σ_max below this at a located minimum counts as singular.
SINGULAR_RATIO = 1e-6
#: Local minima of σ_min/σ_max below this on the grid are refined.
CANDIDATE_RATIO = 1e-2
#: Root finding tolerance in s.
S_TOLERANCE = 1e-12


def _det_or_ratio(c: PathCoefficients) -> float:
    return float(np.linalg.det(c.J)) if c.J.shape[0] == c.J.shape[1] else c.sigma_ratio


def find_singular_positions(dynamics: PathDynamics, nodes: Sequence[PathCoefficients]) -> list[float]:
    """s where J(s) loses rank, between the given nodes (sorted, each to ~1e-12 in s)."""
    square = nodes[0].J.shape[0] == nodes[0].J.shape[1]
    J = np.array([c.J for c in nodes])
    sv = np.linalg.svd(J, compute_uv=False)  # one batched call for all nodes
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.where(sv[:, 0] > 0, sv[:, -1] / sv[:, 0], 0.0)
    values = np.linalg.det(J) if square else ratios
    found: list[float] = []
    for k in range(len(nodes) - 1):
        lo, hi = nodes[k], nodes[k + 1]
        if hi.s <= lo.s:
            continue
        if ratios[k] < SINGULAR_RATIO and (lo.side == 0):
            found.append(lo.s)
        if square and values[k] * values[k + 1] < 0:
            seed = lo.q

            def det(s: float) -> float:
                return _det_or_ratio(dynamics.at(s, 0, seed))

            # Re-evaluated from one seed, an end whose det is zero to rounding may lose its sign:
            # then that end is the root.
            f_lo, f_hi = det(lo.s), det(hi.s)
            if f_lo * f_hi < 0:
                found.append(find_root(det, lo.s, hi.s, xtol=S_TOLERANCE))
            else:
                found.append(float(lo.s if abs(f_lo) <= abs(f_hi) else hi.s))
    # Touching zeros (no sign change): refine local minima of σ_min/σ_max.
    for k in range(1, len(nodes) - 1):
        if ratios[k] < CANDIDATE_RATIO and ratios[k] <= ratios[k - 1] and ratios[k] <= ratios[k + 1]:
            a, b = nodes[k - 1].s, nodes[k + 1].s
            if b <= a or any(a <= f <= b for f in found):
                continue
            seed = nodes[k].q
            s_min, ratio_min = minimize_bounded(lambda s: dynamics.at(s, 0, seed).sigma_ratio, a, b, xatol=1e-10)
            if ratio_min < SINGULAR_RATIO:
                found.append(s_min)
    found.sort()
    merged: list[float] = []
    for s in found:
        if not merged or s - merged[-1] > 1e-9:
            merged.append(s)
    return merged
