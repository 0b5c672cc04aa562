"""Force-singular positions along a path: roots of det J(s), or zeros of σ_min(J(s)), by 1-D search."""

from __future__ import annotations

from typing import Sequence

import numpy as np
from ..brent import find_root, minimize_bounded
from ..linalg import same_throughout

from ..path_dynamics import PathCoefficients, PathDynamics
from ..path_dynamics.coefficients import stacked_coefficients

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
    (J,) = stacked_coefficients(nodes, ("J",))
    count = J.shape[0]
    if same_throughout(J):
        # One J at every node (an open chain in joint coordinates): its SVD and determinant once — the
        # same LAPACK call on the same matrix as for each node.
        sv = np.broadcast_to(np.linalg.svd(J[:1], compute_uv=False), (count, min(J.shape[1:])))
        values = np.broadcast_to(np.linalg.det(J[:1]), (count,)) if square else None
    else:
        sv = np.linalg.svd(J, compute_uv=False)  # one batched call for all nodes
        values = np.linalg.det(J) if square else None
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.where(sv[:, 0] > 0, sv[:, -1] / sv[:, 0], 0.0)
    if not square:
        values = ratios
    s, side = stacked_coefficients(nodes, ("s", "side"))
    found: list[float] = []
    # Per interval [k, k + 1] of positive length (in order): a singular node k, and a sign change of
    # det J between the nodes — the candidates picked by array tests, the same as node by node.
    forward = s[1:] > s[:-1]
    singular_node = forward & (ratios[:-1] < SINGULAR_RATIO) & (side[:-1] == 0)
    sign_change = forward & (values[:-1] * values[1:] < 0) if square else np.zeros(count - 1, dtype=bool)
    for k in np.flatnonzero(singular_node | sign_change).tolist():
        lo, hi = nodes[k], nodes[k + 1]
        if singular_node[k]:
            found.append(lo.s)
        if sign_change[k]:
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
    # Touching zeros (no sign change): refine local minima of σ_min/σ_max (in order: each skips a
    # stretch that holds a position found before it).
    minimum = (ratios[1:-1] < CANDIDATE_RATIO) & (ratios[1:-1] <= ratios[:-2]) & (ratios[1:-1] <= ratios[2:])
    for k in (np.flatnonzero(minimum) + 1).tolist():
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
