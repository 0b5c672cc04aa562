"""Piecewise analytic paths: each coordinate an expression of s on each piece (restricted grammar)."""

from __future__ import annotations

import bisect
from typing import Sequence

import numpy as np

from .base import Path, validate_range
from .exceptions import PathSpecError
from .expression import Expr, check_size, compile_scalar, compile_vector, parse_expression


class PiecewiseExpressionPath(Path):
    """r(s) given by expression pieces on consecutive intervals [b_k, b_{k+1}].

    r′ and r″ are the expressions' symbolic derivatives, so they are exact; the interior interval
    ends are the breakpoints, where r″ may jump (r and r′ must join: checked by :meth:`check`).
    """

    def __init__(self, bounds: Sequence[float], pieces: Sequence[Sequence[str | Expr]], name: str = "path",
                 kind: str = "vector") -> None:
        if len(bounds) != len(pieces) + 1 or not pieces:
            raise PathSpecError(f"{name}: {len(pieces)} pieces need {len(pieces) + 1} bounds, got {len(bounds)}")
        self.name = name
        self.kind = kind
        self.bounds = np.asarray(bounds, dtype=float)
        if np.any(np.diff(self.bounds) <= 0):
            raise PathSpecError(f"{name}: piece bounds {list(self.bounds)} must increase")
        self.s_start, self.s_end = validate_range(self.bounds[0], self.bounds[-1], name)
        width = len(pieces[0])
        if width == 0 or any(len(p) != width for p in pieces):
            raise PathSpecError(f"{name}: every piece needs the same number of coordinates")
        self.dim = self.coordinate_size = width
        self.breakpoints = tuple(float(b) for b in self.bounds[1:-1])
        self._bounds_list = [float(b) for b in self.bounds]
        self._r: list[list[Expr]] = []
        for k, piece in enumerate(pieces):
            exprs = []
            for j, item in enumerate(piece):
                try:
                    exprs.append(item if isinstance(item, Expr) else parse_expression(item))
                except PathSpecError as exc:
                    raise type(exc)(f"{name}: piece {k + 1}, coordinate {j + 1}: {exc}") from None
            self._r.append(exprs)
        self._dr = [[e.diff() for e in piece] for piece in self._r]
        self._ddr = [[e.diff() for e in piece] for piece in self._dr]
        for k, (r, dr, ddr) in enumerate(zip(self._r, self._dr, self._ddr)):
            check_size(r + dr + ddr, f"{name}: piece {k + 1}")
        # Per piece, one compiled function for r, r′, r″ together (shared subexpressions once), for
        # floats and for arrays.
        self._all = [compile_scalar(r + dr + ddr) for r, dr, ddr in zip(self._r, self._dr, self._ddr)]
        self._vector = [compile_vector(r + dr + ddr) for r, dr, ddr in zip(self._r, self._dr, self._ddr)]

    def _piece(self, s: float, side: int = 0) -> int:
        if len(self._r) == 1:
            return 0
        k = (bisect.bisect_left if side < 0 else bisect.bisect_right)(self._bounds_list, s) - 1
        return min(max(k, 0), len(self._r) - 1)

    def _values(self, k: int, s: float) -> tuple[float, ...]:
        """(r, r′, r″) of piece k at s, flattened, from its compiled function."""
        return self._all[k](float(s))

    def derivatives(self, s: float, side: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """r, r′, r″ at s in one call (r″ from the piece on ``side``)."""
        k, k2 = self._piece(s), self._piece(s, side)
        n = self.dim
        values = self._values(k, s)
        r2 = values[2 * n:] if k2 == k else self._values(k2, s)[2 * n:]
        return np.array(values[:n]), np.array(values[n:2 * n]), np.array(r2)

    def tangents_at(self, s_values: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        # (the compiled functions' floats straight into the two arrays: no three arrays per point)
        n = self.dim
        first, second = [], []
        for v in s_values:
            values = self._values(self._piece(v), v)
            first.append(values[n:2 * n])
            second.append(values[2 * n:])
        return np.array(first, dtype=float), np.array(second, dtype=float)

    def position(self, s: float) -> np.ndarray:
        return np.array(self._values(self._piece(s), s)[: self.dim])

    def first(self, s: float) -> np.ndarray:
        return np.array(self._values(self._piece(s), s)[self.dim: 2 * self.dim])

    def second(self, s: float, side: int = 0) -> np.ndarray:
        return np.array(self._values(self._piece(s, side), s)[2 * self.dim:])

    def sample(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.asarray(s, dtype=float)
        pieces = np.clip(np.searchsorted(self.bounds, s, side="right") - 1, 0, len(self._r) - 1)
        out = [np.empty((s.size, self.dim)) for _ in range(3)]
        n = self.dim
        for k in np.unique(pieces):
            mask = pieces == k
            values = self._vector[k](s[mask])
            for part, target in enumerate(out):
                for j in range(n):
                    target[mask, j] = values[part * n + j]
        return out[0], out[1], out[2]

    def one_sided(self, s: float, side: int) -> tuple[np.ndarray, np.ndarray]:
        values = self._values(self._piece(s, side), s)
        return np.array(values[: self.dim]), np.array(values[self.dim: 2 * self.dim])
