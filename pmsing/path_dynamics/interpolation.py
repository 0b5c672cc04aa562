"""Cubic interpolation of the path-dynamics coefficients between phase-plane nodes.

a(s), c(s), g(s) and J(s) are smooth between the path's breakpoints, so four-point Lagrange
interpolation on the nodes of one piece reproduces them to O(h⁴) (h the node spacing): within 1e-9
relative at 1000 nodes on the thesis paths (4–6e-11 measured on paths 2, 3, 5; the bound is held by
``tests/test_trajectories.py``). The time-optimal
planner's self-check evaluates its many samples between nodes this way, at the cost of arithmetic
instead of one model evaluation each. Stencils never cross a breakpoint (each piece uses its own
one-sided node there); near force singularities, where τ = J⁻¹ f amplifies any error by cond(J),
callers evaluate the exact model instead (:meth:`CoefficientInterpolant.reliable`).
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ..linalg import same_throughout
from ..stacked_list import stacked_field
from .coefficients import stacked_coefficients

#: Intervals whose end nodes have σ_min/σ_max below this are left to the exact model.
RELIABLE_SIGMA_RATIO = 1e-2


def _stencil_sums(weights: np.ndarray, nodes: np.ndarray, stacked: np.ndarray) -> np.ndarray:
    """Σ_j weights[:, j] · stacked[nodes[:, j]], summed in the order j = 0 … 3: compiled where the
    extension was built (``pmsing/analysis/_stencil.c``: the same operations in the same order),
    else by numpy."""
    from ..analysis import compiled  # (at call time: pmsing.analysis imports this package)

    count, columns = weights.shape[0], stacked.shape[1] if stacked.ndim == 2 else 0
    if compiled.stencil_sum is not None and count and columns:
        out = np.empty((count, columns))
        compiled.stencil_sum(np.ascontiguousarray(weights, dtype=float),
                             np.ascontiguousarray(nodes, dtype=np.dtype("l")), np.ascontiguousarray(stacked),
                             out, columns)
        return out
    values = weights[:, 0:1] * stacked.take(nodes[:, 0], axis=0)
    term = np.empty_like(values)
    for j in range(1, 4):
        np.multiply(weights[:, j:j + 1], stacked.take(nodes[:, j], axis=0), out=term)
        values += term
    return values


def from_plane(plane, previous: Optional["CoefficientInterpolant"] = None) -> "CoefficientInterpolant":
    """The interpolant of a phase plane's nodes — ``previous`` itself when that was made from the same
    coefficients (a repair round's plane) with the same σ ratios and singular positions."""
    sigma_ratio = stacked_field(plane.rows, "sigma_ratio", lambda: np.array([r.sigma_ratio for r in plane.rows]))
    if (previous is not None and previous.coefficients is plane.coefficients
            and np.array_equal(previous.sigma_ratio, sigma_ratio) and previous.singular_s == list(plane.singular_s)):
        return previous
    return CoefficientInterpolant(plane.s, plane.side, plane.coefficients, plane.dynamics.path.breakpoints,
                                  sigma_ratio, plane.singular_s)


class CoefficientInterpolant:
    """a, c, g, J at any s of the path from the phase plane's nodes (see the module doc)."""

    def __init__(self, s: np.ndarray, side: np.ndarray, coefficients: Sequence, breakpoints: Sequence[float],
                 sigma_ratio: np.ndarray, singular_s: Sequence[float] = ()) -> None:
        #: Force-singular positions (evaluated exactly by callers).
        self.singular_s = list(singular_s)
        self.s = np.asarray(s, dtype=float)
        self._s_contiguous = np.ascontiguousarray(self.s)
        self.side = np.asarray(side, dtype=int)
        #: The node coefficients interpolated (not copied).
        self.coefficients = coefficients
        self.a, self.c, self.g, self.J = stacked_coefficients(coefficients, ("a", "c", "g", "J"))
        #: J the same at every node (an open chain in joint coordinates): interpolated J is that J.
        self._constant_J = same_throughout(self.J)
        # a, c, g (and J unless constant) as contiguous (nodes, columns) tables: one weighted sum per
        # field (see evaluate), each contiguous for the force arithmetic after.
        blocks = [self.a, self.c, self.g] + ([] if self._constant_J else [self.J.reshape(self.J.shape[0], -1)])
        self._fields = [np.ascontiguousarray(block, dtype=float) for block in blocks]
        self.sigma_ratio = np.asarray(sigma_ratio, dtype=float)
        #: Whether each node is far from force singularities (every node: no stencil test needed).
        self._reliable_node = self.sigma_ratio >= RELIABLE_SIGMA_RATIO
        self._all_reliable = bool(self._reliable_node.all())
        self.breakpoints = np.asarray(sorted(breakpoints), dtype=float)
        # Piece of each node: a node at a breakpoint belongs to the piece on its side.
        piece = np.searchsorted(self.breakpoints, self.s, side="right")
        at_break = np.isin(self.s, self.breakpoints)
        piece[at_break & (self.side < 0)] -= 1
        self.piece = piece
        # First and last node of each piece (pieces are 0 … len(breakpoints)); -1 where it has none.
        self._first_of = np.full(self.breakpoints.size + 1, -1, dtype=int)
        self._last_of = np.full(self.breakpoints.size + 1, -1, dtype=int)
        for p in np.unique(piece).tolist():
            nodes = np.flatnonzero(piece == p)
            self._first_of[p], self._last_of[p] = nodes[0], nodes[-1]
        #: Every piece's nodes have distinct s (then no stencil of four nodes has a zero denominator).
        self._distinct = bool(np.all((np.diff(self.s) > 0) | (np.diff(piece) != 0)))

    def __repr__(self) -> str:
        return f"CoefficientInterpolant(nodes={self.s.size}, pieces={int((self._first_of >= 0).sum())})"

    def _stencils(self, points: np.ndarray, sides: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Node indices (k, 4) and Lagrange weights (k, 4) for each query."""
        piece = np.searchsorted(self.breakpoints, points, side="right")
        on_break = np.isin(points, self.breakpoints) & (sides < 0)
        piece[on_break] -= 1
        first, last = self._first_of[piece], self._last_of[piece]
        if (first < 0).any():
            raise KeyError(int(piece[np.argmax(first < 0)]))  # a piece without nodes
        short = bool((last - first < 3).any())
        from ..analysis import compiled  # (at call time, as in _stencil_sums)

        if compiled.stencil_weights is not None and self._distinct and not short and points.size:
            # (the loop below, compiled: the same nodes and the same operations per weight)
            nodes, weights = np.empty((points.size, 4), dtype=np.dtype("l")), np.empty((points.size, 4))
            compiled.stencil_weights(np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(first, dtype=np.dtype("l")),
                                     np.ascontiguousarray(last, dtype=np.dtype("l")), self._s_contiguous, nodes, weights)
            return nodes, weights
        index = np.empty(points.size, dtype=int)
        for p in np.unique(piece).tolist():
            mask = piece == p
            lo, hi = int(self._first_of[p]), int(self._last_of[p])
            index[mask] = lo + np.searchsorted(self.s[lo:hi + 1], points[mask], side="right") - 1
        start = np.clip(index - 1, first, np.maximum(last - 3, first))
        nodes = start[:, None] + np.arange(4)[None, :]
        nodes = np.minimum(nodes, last[:, None])
        x = self.s[nodes]
        weights = np.ones((points.size, 4))
        # Pieces with fewer than four nodes repeat a node in the stencil: the repeats are left out
        # (Lagrange weights over the distinct nodes: a line on two, a parabola on three).
        duplicate = np.zeros((points.size, 4), dtype=bool)
        if short:
            for j in range(1, 4):
                duplicate[:, j] = np.any(nodes[:, j:j + 1] == nodes[:, :j], axis=1)
        offsets = [points - x[:, m] for m in range(4)]
        for j in range(4):
            for m in range(4):
                if m != j:
                    denominator = x[:, j] - x[:, m]
                    if short or not self._distinct:
                        skip = (denominator == 0.0) | duplicate[:, m]
                        safe = np.where(skip, 1.0, denominator)
                        weights[:, j] *= np.where(skip, 1.0, offsets[m] / safe)
                    else:
                        weights[:, j] *= offsets[m] / denominator
        weights[duplicate] = 0.0
        return nodes, weights

    def at(self, points, sides=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(a, c, g, J) at many s (side −1 at a breakpoint: the left piece)."""
        return self.evaluate(points, sides)[:4]

    def evaluate(self, points, sides=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(a, c, g, J, reliable) at many s: :meth:`at` and :meth:`reliable` from one set of stencils.
        With one J at every node, J is a read-only broadcast of it."""
        points = np.asarray(points, dtype=float)
        sides = np.zeros(points.size, dtype=int) if sides is None else np.asarray(sides, dtype=int)
        nodes, weights = self._stencils(points, sides)
        if self._all_reliable:
            reliable = np.ones(points.size, dtype=bool)
        else:
            ok = self._reliable_node
            reliable = ok[nodes[:, 0]] & ok[nodes[:, 1]] & ok[nodes[:, 2]] & ok[nodes[:, 3]]
        a, c, g = (_stencil_sums(weights, nodes, field) for field in self._fields[:3])
        if self._constant_J:  # a read-only view (stride 0 over the samples); copy it to write into it
            J = np.broadcast_to(self.J[0], (points.size,) + self.J.shape[1:])
        else:
            J = _stencil_sums(weights, nodes, self._fields[3]).reshape((points.size,) + self.J.shape[1:])
        return a, c, g, J, reliable

    def reliable(self, points, sides=None) -> np.ndarray:
        """Whether the stencil of each query is far from force singularities (σ ratio ≥ threshold)."""
        return self.evaluate(points, sides)[4]
