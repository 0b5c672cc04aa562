"""Geometric paths x = r(s), s ∈ [s_start, s_end], with exact first and second derivatives.

A path is C¹ with r′(s) ≠ 0 (thesis 2.1.1); r″ may jump at finitely many *breakpoints*, where
``second(s, side)`` returns the left (side = −1) or right (side = +1) limit. Derivatives are tangent
vectors of the task space: for SE(3) tasks r′ = [p′; ω_s] (world axes) so that ẋ = r′ ṡ and
ẍ = r′ s̈ + r″ ṡ² (2.1, 2.2) hold for the twist.
"""

from __future__ import annotations

import abc
from typing import Sequence

import numpy as np

from .exceptions import PathContinuityError, PathSpecError

#: Joins must agree in r and r′ to this, relative to the path's scale.
CONTINUITY_TOLERANCE = 1e-8
#: ‖r′‖ below this times the path's typical ‖r′‖ counts as vanishing.
SPEED_TOLERANCE = 1e-9
#: Samples used to check finiteness and to bracket the minima of ‖r′‖ (each then located exactly).
CHECK_SAMPLES = 4001
#: Most coordinates a path may have.
MAX_COORDINATES = 64


class Path(abc.ABC):
    """A geometric path in task coordinates."""

    #: "translation", "se3" or "joints"-like vector paths ("vector"): what task it fits.
    kind: str = "vector"
    s_start: float
    s_end: float
    #: Interior points where r″ may jump (sorted).
    breakpoints: tuple[float, ...] = ()
    #: Tangent dimension (size of r′) and size of a coordinate vector r(s).
    dim: int
    coordinate_size: int
    name: str = "path"

    @abc.abstractmethod
    def position(self, s: float) -> np.ndarray:
        """r(s): task coordinates."""

    @abc.abstractmethod
    def first(self, s: float) -> np.ndarray:
        """r′(s)."""

    @abc.abstractmethod
    def second(self, s: float, side: int = 0) -> np.ndarray:
        """r″(s); at a breakpoint side −1 / +1 picks the left / right limit (0: right)."""

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({self.name!r}, s=[{self.s_start:g}, {self.s_end:g}], "
            f"breakpoints={[round(b, 6) for b in self.breakpoints]})"
        )

    def derivatives(self, s: float, side: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """r, r′, r″ at s (r″ on ``side`` at a breakpoint); pieces may do this in one lookup."""
        return self.position(s), self.first(s), self.second(s, side)

    def tangents_at(self, s_values: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """r′ and r″ (rows) at a few s, each the values :meth:`derivatives` gives there — evaluated
        one by one, which for a few points is cheaper than :meth:`sample` (and, unlike a vectorised
        evaluation, the same bits as ``derivatives``)."""
        derivatives = [self.derivatives(v) for v in s_values]
        return (np.array([d[1] for d in derivatives], dtype=float), np.array([d[2] for d in derivatives], dtype=float))

    def sample(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """r, r′, r″ at many s (rows); r″ is the right limit at breakpoints. Pieces may vectorise."""
        s = np.asarray(s, dtype=float)
        return (np.array([self.position(v) for v in s]), np.array([self.first(v) for v in s]),
                np.array([self.second(v) for v in s]))

    def clamp(self, s: float) -> float:
        return min(max(s, self.s_start), self.s_end)

    def check(self) -> None:
        """Check finiteness, C¹ joins and r′ ≠ 0; raise naming the place."""
        samples = np.linspace(self.s_start, self.s_end, CHECK_SAMPLES)
        values = self.sample(samples)
        for label, value in zip(("r", "r'", "r''"), values):
            bad = ~np.all(np.isfinite(value), axis=1)
            if np.any(bad):
                raise PathSpecError(f"{self.name}: {label}(s) is not finite at s = {samples[np.argmax(bad)]:.6g}")
        speeds = np.linalg.norm(values[1], axis=1)
        scale = float(np.median(speeds))
        if scale <= 0.0:
            raise PathContinuityError(f"{self.name}: r'(s) = 0 on most of the path")
        k = int(np.argmin(speeds))
        if speeds[k] <= SPEED_TOLERANCE * scale:
            raise PathContinuityError(f"{self.name}: r'(s) vanishes at s = {samples[k]:.6g}")
        self._check_speed_minima(samples, values[1], values[2], scale)
        self._check_joins(scale)

    def _check_speed_minima(self, samples: np.ndarray, r1: np.ndarray, r2: np.ndarray, scale: float) -> None:
        """r′ ≠ 0 everywhere, not only at the samples: every local minimum of ‖r′‖² is located exactly
        as a root of its derivative 2 r′·r″ (a sign change from − to + between samples, Brent's
        method on the exact derivatives), and ‖r′‖ there must exceed SPEED_TOLERANCE × the typical speed.
        A cusp between samples (r′ = 0 at s = π/2 of an astroid, say) is found so."""
        from ..brent import find_root

        slope = np.einsum("ij,ij->i", r1, r2)  # ½ d‖r′‖²/ds
        candidates = np.flatnonzero((slope[:-1] < 0) & (slope[1:] >= 0))
        for k in candidates.tolist():
            lo, hi = float(samples[k]), float(samples[k + 1])

            def g(s: float) -> float:
                _, d1, d2 = self.derivatives(s, -1 if s == hi else +1)
                return float(np.dot(d1, d2))

            try:
                root = find_root(g, lo, hi, xtol=1e-14 * max(1.0, abs(hi)), maxiter=200) if g(lo) < 0 < g(hi) else \
                    (lo if abs(g(lo)) <= abs(g(hi)) else hi)
            except (ValueError, RuntimeError):
                root = 0.5 * (lo + hi)
            speed = float(np.linalg.norm(self.first(root)))
            if not speed > SPEED_TOLERANCE * scale:
                raise PathContinuityError(f"{self.name}: r'(s) vanishes at s = {root:.9g} (a cusp or a stop: "
                                          "split the path there)")

    def _check_joins(self, speed_scale: float) -> None:
        """Pieces must meet in r and r′ at each breakpoint (C¹)."""
        for s in self.breakpoints:
            left, right = self.one_sided(s, -1), self.one_sided(s, +1)
            position_scale = max(1.0, float(np.abs(left[0]).max()))
            if np.abs(left[0] - right[0]).max() > CONTINUITY_TOLERANCE * position_scale:
                raise PathContinuityError(f"{self.name}: r jumps at s = {s:.6g} (the path is not continuous)")
            if np.abs(left[1] - right[1]).max() > CONTINUITY_TOLERANCE * max(1.0, speed_scale):
                raise PathContinuityError(
                    f"{self.name}: r' jumps at s = {s:.6g} (not C1: split the path there, with a stop)"
                )

    def one_sided(self, s: float, side: int) -> tuple[np.ndarray, np.ndarray]:
        """(r, r′) of the piece on the given side of s; pieces override to expose joins."""
        return self.position(s), self.first(s)


def validate_range(s_start: float, s_end: float, name: str) -> tuple[float, float]:
    if not (np.isfinite(s_start) and np.isfinite(s_end)) or not s_start < s_end:
        raise PathSpecError(f"{name}: s range [{s_start}, {s_end}] must be finite with start < end")
    return float(s_start), float(s_end)


def as_matrix(values: Sequence, name: str, width: int | None = None) -> np.ndarray:
    if isinstance(values, (str, bytes, dict)):
        raise PathSpecError(f"{name}: not a list of number lists")
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise PathSpecError(f"{name}: not a list of number lists") from None
    if array.ndim != 2 or array.shape[1] == 0 or array.shape[1] > MAX_COORDINATES or (
            width is not None and array.shape[1] != width):
        raise PathSpecError(f"{name}: expected rows of {width if width else 'equal'} numbers, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        row = int(np.argwhere(~np.isfinite(array))[0][0])
        raise PathSpecError(f"{name}: row {row + 1} contains a non-finite number")
    return array
