"""Timed trajectories in the phase plane: ṡ(s), s̈(s), t(s) along a path (thesis 2.3).

A trajectory is a sequence of nodes (s_k, ṡ_k, s̈_k), non-decreasing in s; a repeated s marks a jump
of s̈ (bang-bang switches, breakpoints). Between nodes, w = ṡ² is the cubic Hermite interpolant of
the node values w_k and slopes dw/ds = 2 s̈_k, so s̈(s) = w′(s)/2 is continuous within an interval
and equals the node values at its ends. This is the representation every planner writes and
``pmsing check`` reads: nothing is assumed about the planner's grid.

Timing (2.27): t(s) = ∫ ds / ṡ. On each interval the substitution s = s_k + h (1 − cos θ)/2 removes
the integrable 1/√w singularity where ṡ = 0 at an end, and Gauss–Legendre quadrature on θ is then
exact to rounding for the smooth integrand; an interval with ṡ = 0 at both ends and in between is a
stop of infinite duration and is rejected.
"""

from __future__ import annotations

import bisect
import dataclasses
import json
import os
from typing import Callable, Optional, Union

import numpy as np

from ..files import read_text_bounded
from .exceptions import TrajectoryError, TrajectoryFileError

#: Gauss–Legendre points for the timing integral per interval.
TIMING_POINTS = 24
#: Negative w (ṡ²) above this magnitude (relative to the interval's scale) is an error, not rounding.
NEGATIVE_W_TOLERANCE = 1e-9
#: Up to this many points, :meth:`PhaseTrajectory.samples_in` evaluates them one by one in floats.
FEW_POINTS = 8

_GL_X, _GL_W = np.polynomial.legendre.leggauss(TIMING_POINTS)
#: The substitution s = s_k + (h/2)(1 − cos θ) at the quadrature points θ = π (x + 1)/2 of [0, π]:
#: 1 − cos θ and sin θ (ds = (h/2) sin θ dθ), computed once.
_GL_THETA = 0.5 * np.pi * (_GL_X + 1.0)
_GL_OFFSETS = np.ascontiguousarray(1.0 - np.cos(_GL_THETA))
_GL_FACTORS = np.ascontiguousarray(np.sin(_GL_THETA))


def _compiled():
    """The compiled loops (read at call time: a test may switch them off)."""
    from ..analysis import compiled

    return compiled


#: A float, or an array of them (elementwise evaluation).
Value = Union[float, np.ndarray]


def _cubic_w(x: Value, x2: Value, x3: Value, w0: Value, m0: Value, w1: Value, m1: Value) -> Value:
    """w = h00 w0 + h10 m0 + h01 w1 + h11 m1 at x ∈ [0, 1] (the Hermite basis from x, x², x³): the
    one spelling of the cubic every evaluation below uses — and the compiled loops
    (``analysis/_hermite.c``) repeat operation by operation —, so all give the same values."""
    return (2 * x3 - 3 * x2 + 1) * w0 + (x3 - 2 * x2 + x) * m0 + (-2 * x3 + 3 * x2) * w1 + (x3 - x2) * m1


def _cubic_slope(x: Value, x2: Value, w0: Value, m0: Value, w1: Value, m1: Value, h: Value) -> Value:
    """dw/ds of :func:`_cubic_w` on an interval of length h."""
    return ((6 * x2 - 6 * x) * w0 + (3 * x2 - 4 * x + 1) * m0 + (-6 * x2 + 6 * x) * w1 + (3 * x2 - 2 * x) * m1) / h


def _terms(s0, s1, u0, u1, s) -> tuple:
    """(h, x, x², x³, m0, m1) by products, in plain floats or elementwise on arrays (the powers not by
    numpy's power, whose vector loops need not round like the products or the C library)."""
    h = s1 - s0
    x = (s - s0) / h
    x2 = x * x
    return h, x, x2, x2 * x, 2.0 * u0 * h, 2.0 * u1 * h


def hermite_w(s0: float, s1: float, w0: float, w1: float, u0: float, u1: float, s: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """w(s) and s̈(s) = w′(s)/2 of the cubic Hermite on [s0, s1] with slopes 2u0, 2u1."""
    h, x, x2, x3, m0, m1 = _terms(s0, s1, u0, u1, np.asarray(s, dtype=float))
    return _cubic_w(x, x2, x3, w0, m0, w1, m1), 0.5 * _cubic_slope(x, x2, w0, m0, w1, m1, h)


def hermite_w_only(s0, s1, w0, w1, u0, u1, s: np.ndarray) -> np.ndarray:
    """w of :func:`hermite_w` alone, where s̈ is not needed (the timing quadrature: about half the
    arithmetic)."""
    _, x, x2, x3, m0, m1 = _terms(s0, s1, u0, u1, np.asarray(s, dtype=float))
    return _cubic_w(x, x2, x3, w0, m0, w1, m1)


def hermite_scalar(s0: Value, s1: Value, w0: Value, w1: Value, u0: Value, u1: Value, s: Value
                   ) -> tuple[Value, Value]:
    """:func:`hermite_w` at one point in plain floats (per-step use in controllers) — or elementwise on
    arrays of intervals and points, with the very same operations and so identical values."""
    h, x, x2, x3, m0, m1 = _terms(s0, s1, u0, u1, s)
    return _cubic_w(x, x2, x3, w0, m0, w1, m1), 0.5 * _cubic_slope(x, x2, w0, m0, w1, m1, h)


#: Bounds on untrusted trajectory and segment files: bytes, and nodes per list.
MAX_TRAJECTORY_FILE_SIZE = 64 << 20
MAX_TRAJECTORY_NODES = 1_000_000


def read_json(filename: str | os.PathLike[str], what: str):
    """A JSON document from an untrusted file: size-bounded, nesting-safe, one-line errors."""
    name = os.fspath(filename)
    text = read_text_bounded(name, MAX_TRAJECTORY_FILE_SIZE, what, TrajectoryFileError, TrajectoryFileError)

    def refuse(token: str):
        raise TrajectoryFileError(f"{name}: {token} is not a number a {what} may hold")

    try:
        return json.loads(text, parse_constant=refuse)
    except json.JSONDecodeError as exc:
        raise TrajectoryFileError(f"{name}: not a {what} in JSON (line {exc.lineno}: {exc.msg})") from None
    except RecursionError:
        raise TrajectoryFileError(f"{name}: JSON nested too deeply for a {what}") from None


@dataclasses.dataclass
class PhaseTrajectory:
    """Nodes (s, ṡ, s̈) with Hermite interpolation of ṡ² in between, and their times."""

    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    method: str = ""
    path_name: str = ""
    t: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    meta: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        self.s = np.asarray(self.s, dtype=float)
        self.sdot = np.asarray(self.sdot, dtype=float)
        self.sddot = np.asarray(self.sddot, dtype=float)
        if not (self.s.shape == self.sdot.shape == self.sddot.shape) or self.s.ndim != 1 or self.s.size < 2:
            raise TrajectoryError("a trajectory needs equally long s, sdot, sddot with at least 2 nodes")
        for name in ("s", "sdot", "sddot"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise TrajectoryError(f"trajectory {name} contains a non-finite value")
        if np.any(np.diff(self.s) < 0):
            k = int(np.argmax(np.diff(self.s) < 0))
            raise TrajectoryError(f"trajectory s decreases at node {k + 1} (s = {self.s[k + 1]:.6g})")
        if np.any(self.sdot < 0):
            raise TrajectoryError(f"trajectory sdot is negative at s = {self.s[np.argmax(self.sdot < 0)]:.6g}")
        if self.t.size == 0:
            self.t = self._times()

    def __repr__(self) -> str:
        return (f"PhaseTrajectory({self.method!r}, path={self.path_name!r}, nodes={self.s.size}, "
                f"duration={self.duration:.4g} s)")

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def intervals(self) -> list[int]:
        """Indices k of the intervals [s_k, s_{k+1}] of positive length."""
        return self.interval_indices().tolist()

    def interval_indices(self) -> np.ndarray:
        """:attr:`intervals` as an integer array."""
        return np.flatnonzero(self.s[1:] > self.s[:-1])

    def interval_samples(self, k: int, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ṡ², s̈) at points s of interval k."""
        return self.samples_in(np.full(np.shape(s), k, dtype=int), s)

    def samples_in(self, k: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ṡ², s̈) at points s, each in its interval k[i] (arrays of one shape): the interval's Hermite
        cubic, all at once. ṡ² below −NEGATIVE_W_TOLERANCE of the interval's scale is an error
        naming the first such sample's interval; smaller negatives (rounding) are 0."""
        k = np.asarray(k, dtype=int)
        hermite = _compiled().hermite
        if hermite is not None:
            points = np.ascontiguousarray(s, dtype=float)
            if points.shape != k.shape:
                points = np.ascontiguousarray(np.broadcast_to(points, k.shape))
            w, u = np.empty(k.shape), np.empty(k.shape)
            bad = hermite(*self._node_arrays(), np.ascontiguousarray(k, dtype=np.dtype("l")).reshape(-1),
                          points.reshape(-1), w.reshape(-1), u.reshape(-1), NEGATIVE_W_TOLERANCE)
            if bad >= 0:
                j = int(k.flat[bad])
                raise TrajectoryError(f"the trajectory's ṡ² turns negative inside [{self.s[j]:.6g}, {self.s[j + 1]:.6g}]")
            return w, u
        if k.size <= FEW_POINTS and k.ndim == 1:
            return self._few_samples(k, np.asarray(s, dtype=float))
        v0, v1 = self.sdot[k], self.sdot[k + 1]
        w, u = hermite_w(self.s[k], self.s[k + 1], v0**2, v1**2, self.sddot[k], self.sddot[k + 1], s)
        bad = w < -NEGATIVE_W_TOLERANCE * (1.0 + np.maximum(v0, v1) ** 2)
        if bad.any():
            j = int(k.flat[np.argmax(bad)])
            raise TrajectoryError(f"the trajectory's ṡ² turns negative inside [{self.s[j]:.6g}, {self.s[j + 1]:.6g}]")
        return np.maximum(w, 0.0), u

    def _node_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, ṡ², s̈) at the nodes as contiguous arrays, for the compiled loops (ṡ² by numpy's square:
        the product)."""
        s, sdot, sddot = (np.ascontiguousarray(v, dtype=float) for v in (self.s, self.sdot, self.sddot))
        return s, sdot**2, sddot

    def _few_samples(self, k: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`samples_in` at a few points without the compiled loop (the peak searches' rounds,
        one-point queries): the same operations in plain floats — so the same values, without ~30
        array operations."""
        ks, points = k.tolist(), s.tolist()
        S, V, U = self.s, self.sdot, self.sddot
        w_out, u_out = [], []
        for i, point in zip(ks, points):
            s0, s1, v0, v1 = float(S[i]), float(S[i + 1]), float(V[i]), float(V[i + 1])
            h, x, x2, x3, m0, m1 = _terms(s0, s1, float(U[i]), float(U[i + 1]), point)
            w0, w1 = v0 * v0, v1 * v1  # (numpy's square of an array: the product)
            w = _cubic_w(x, x2, x3, w0, m0, w1, m1)
            high = v0 if v0 >= v1 else v1
            if w < -NEGATIVE_W_TOLERANCE * (1.0 + high * high):
                raise TrajectoryError(f"the trajectory's ṡ² turns negative inside [{s0:.6g}, {s1:.6g}]")
            w_out.append(w if not w <= 0.0 else 0.0)  # (np.maximum(w, 0): +0.0 for ±0, nan kept)
            u_out.append(0.5 * _cubic_slope(x, x2, w0, m0, w1, m1, h))
        return np.array(w_out), np.array(u_out)

    def _times(self) -> np.ndarray:
        """t at every node: the quadrature of (2.27) on all intervals at once (see module doc), each
        interval's weighted sum taken in the order of the quadrature points."""
        t = np.zeros(self.s.size)
        k = np.flatnonzero(self.s[1:] > self.s[:-1])
        if k.size == 0:
            return t
        dt = np.zeros(self.s.size - 1)
        quadrature = _compiled().interval_times
        if quadrature is not None:
            dt_k = np.empty(k.size)
            negative, infinite = quadrature(*self._node_arrays(), k.astype(np.dtype("l")), _GL_OFFSETS, _GL_FACTORS,
                                            _GL_W, NEGATIVE_W_TOLERANCE, dt_k)
        else:
            dt_k, negative, infinite = self._interval_times(k)
        if negative >= 0:
            j = k[negative]
            raise TrajectoryError(f"the trajectory's ṡ² turns negative inside [{self.s[j]:.6g}, {self.s[j + 1]:.6g}]")
        if infinite >= 0:
            j = k[infinite]
            raise TrajectoryError(f"the trajectory stops inside [{self.s[j]:.6g}, {self.s[j + 1]:.6g}] (ṡ = 0 there): "
                                  "infinite time")
        dt[k] = dt_k
        t[1:] = np.cumsum(dt)
        return t

    def _interval_times(self, k: np.ndarray) -> tuple[np.ndarray, int, int]:
        """(dt, first negative, first non-finite position in k or −1) of the intervals k in numpy: the
        operations of ``analysis/_hermite.c``'s interval_times, elementwise."""
        s0, s1 = self.s[k], self.s[k + 1]
        # Rows: the quadrature points, columns: the intervals (long inner loops for the broadcasting).
        half = (0.5 * (s1 - s0))[None, :]
        points = s0[None, :] + half * _GL_OFFSETS[:, None]
        v0, v1 = self.sdot[k], self.sdot[k + 1]
        w = hermite_w_only(s0[None, :], s1[None, :], (v0**2)[None, :], (v1**2)[None, :], self.sddot[k][None, :],
                           self.sddot[k + 1][None, :], points)
        scale = NEGATIVE_W_TOLERANCE * (1.0 + np.maximum(v0, v1) ** 2)
        negative = np.flatnonzero(np.any(w < -scale[None, :], axis=0))
        with np.errstate(divide="ignore", invalid="ignore"):
            integrand = half * _GL_FACTORS[:, None] / np.sqrt(np.maximum(w, 0.0))
        infinite = np.flatnonzero(~np.all(np.isfinite(integrand), axis=0))
        total = integrand[0] * _GL_W[0]
        for q in range(1, TIMING_POINTS):
            total = total + integrand[q] * _GL_W[q]
        return (0.5 * np.pi * total, int(negative[0]) if negative.size else -1,
                int(infinite[0]) if infinite.size else -1)

    def state_at_time(self, time: float) -> tuple[float, float, float]:
        """(s, ṡ, s̈) at time t, by bisection on t(s) inside the interval (clamped to the ends)."""
        time = min(max(time, self.t[0]), self.t[-1])
        k = int(np.clip(np.searchsorted(self.t, time, side="right") - 1, 0, self.s.size - 2))
        while k < self.s.size - 2 and self.s[k + 1] == self.s[k]:
            k += 1
        if self.s[k + 1] == self.s[k]:
            return float(self.s[k]), float(self.sdot[k]), float(self.sddot[k])
        lo, hi = self.s[k], self.s[k + 1]
        # Safeguarded Newton on t(s) − time (dt/ds = 1/ṡ), bisection when a step leaves the bracket.
        s = lo + (hi - lo) * (time - self.t[k]) / max(self.t[k + 1] - self.t[k], 1e-300)
        for _ in range(60):
            residual = self._time_to(k, s) - time
            if abs(residual) <= 1e-12 * (1.0 + abs(time)):
                break
            if residual < 0:
                lo = s
            else:
                hi = s
            w, _ = self.interval_samples(k, np.array([s]))
            step = residual * np.sqrt(w[0]) if w[0] > 0 else np.inf
            s = s - step if lo < s - step < hi else 0.5 * (lo + hi)
            if hi - lo <= 1e-14 * (1.0 + abs(hi)):
                break
        w, u = self.interval_samples(k, np.array([s]))
        return float(s), float(np.sqrt(w[0])), float(u[0])

    def states_at_times(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, ṡ, s̈) at many times: :meth:`state_at_time`'s safeguarded Newton run on all of them at
        once (the same bracket, tolerance and iteration cap; each sample stops when its own residual
        is within 1e-12 (1 + |t|) s). For sampling a motion; the simulations keep the one-time form."""
        times = np.clip(np.asarray(times, dtype=float).ravel(), self.t[0], self.t[-1])
        last = self.s.size - 2
        k = np.clip(np.searchsorted(self.t, times, side="right") - 1, 0, last)
        # Intervals of zero length: the next one of positive length (as state_at_time walks).
        positive = np.flatnonzero(self.s[1:] > self.s[:-1])
        if positive.size == 0:
            return np.full(times.size, float(self.s[0])), np.full(times.size, float(self.sdot[0])), \
                np.full(times.size, float(self.sddot[0]))
        j = np.searchsorted(positive, k)
        moved = np.where(j < positive.size, positive[np.minimum(j, positive.size - 1)], last)
        degenerate = self.s[moved + 1] == self.s[moved]
        k = moved
        lo, hi = self.s[k].copy(), self.s[k + 1].copy()
        span = np.maximum(self.t[k + 1] - self.t[k], 1e-300)
        s = lo + (hi - lo) * (times - self.t[k]) / span
        active = ~degenerate
        for _ in range(60):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            ki, si = k[idx], s[idx]
            residual = self.times_in_intervals(ki, si) - times[idx]
            done = np.abs(residual) <= 1e-12 * (1.0 + np.abs(times[idx]))
            below = residual < 0
            lo[idx] = np.where(~done & below, si, lo[idx])
            hi[idx] = np.where(~done & ~below, si, hi[idx])
            w_here, _ = self.samples_in(ki, si)
            with np.errstate(invalid="ignore", over="ignore"):
                step = np.where(w_here > 0, residual * np.sqrt(np.maximum(w_here, 0.0)), np.inf)
                trial = si - step
            inside = (lo[idx] < trial) & (trial < hi[idx])
            new = np.where(inside, trial, 0.5 * (lo[idx] + hi[idx]))
            s[idx] = np.where(done, si, new)
            closed = hi[idx] - lo[idx] <= 1e-14 * (1.0 + np.abs(hi[idx]))
            active[idx] = ~(done | closed)
        w, u = self.samples_in(k, s)
        sdot = np.sqrt(w)
        s[degenerate], sdot[degenerate], u[degenerate] = (self.s[k[degenerate]], self.sdot[k[degenerate]],
                                                          self.sddot[k[degenerate]])
        return s, sdot, u

    def time_at(self, s: float) -> float:
        """t at path parameter s (clamped to the trajectory's range): the inverse of :meth:`state_at_time`."""
        s = min(max(float(s), float(self.s[0])), float(self.s[-1]))
        k = int(np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.s.size - 2))
        return float(self.t[k]) if self.s[k + 1] == self.s[k] else self._time_to(k, s)

    def times_in_interval(self, k: int, points: np.ndarray) -> np.ndarray:
        """t at many points of interval k (:meth:`times_in_intervals` with one interval)."""
        points = np.asarray(points, dtype=float)
        return self.times_in_intervals(np.full(points.shape, k, dtype=int), points)

    def times_in_intervals(self, k: np.ndarray, points: np.ndarray) -> np.ndarray:
        """t at each point, inside its interval k[i] (1-D arrays of one length): the quadrature of
        :meth:`_time_to`, vectorised."""
        k, points = np.asarray(k, dtype=int), np.asarray(points, dtype=float)
        s0 = self.s[k][:, None]
        h = points[:, None] - s0
        theta = 0.5 * np.pi * (_GL_X + 1.0)
        nodes = s0 + 0.5 * h * (1.0 - np.cos(theta))[None, :]
        w = hermite_w_only(s0, self.s[k + 1][:, None], (self.sdot[k] ** 2)[:, None], (self.sdot[k + 1] ** 2)[:, None],
                           self.sddot[k][:, None], self.sddot[k + 1][:, None], nodes)
        with np.errstate(divide="ignore", invalid="ignore"):
            integrand = np.where(w > 0, 0.5 * h * np.sin(theta)[None, :] / np.sqrt(np.maximum(w, 1e-300)), 0.0)
        return self.t[k] + 0.5 * np.pi * (integrand @ _GL_W)

    def _time_to(self, k: int, s_end: float) -> float:
        """t at s_end inside interval k (the same quadrature on [s_k, s_end])."""
        s0, h = self.s[k], s_end - self.s[k]
        theta = 0.5 * np.pi * (_GL_X + 1.0)
        points = s0 + 0.5 * h * (1.0 - np.cos(theta))
        w, _ = self.interval_samples(k, points)
        with np.errstate(divide="ignore", invalid="ignore"):
            integrand = np.where(w > 0, 0.5 * h * np.sin(theta) / np.sqrt(np.maximum(w, 1e-300)), 0.0)
        return float(self.t[k] + 0.5 * np.pi * np.dot(_GL_W, integrand))

    # -- files --------------------------------------------------------------------------------
    def as_dict(self) -> dict:
        return {
            "format": "pmsing-trajectory-1",
            "interpolation": "cubic Hermite in sdot^2 between nodes; repeated s = jump of sddot",
            "method": self.method,
            "path": self.path_name,
            "s": self.s.tolist(),
            "sdot": self.sdot.tolist(),
            "sddot": self.sddot.tolist(),
            "t": self.t.tolist(),
            "duration": self.duration,
            "meta": self.meta,
        }

    def save(self, filename: str | os.PathLike[str]) -> None:
        """Write the trajectory file (JSON), all or nothing."""
        from ..files import write_text

        write_text(filename, json.dumps(self.as_dict(), allow_nan=False), "trajectory file")

    @classmethod
    def load(cls, filename: str | os.PathLike[str]) -> "PhaseTrajectory":
        """Read a trajectory file (untrusted): bounded size and nesting, numeric node lists only."""
        name = os.fspath(filename)
        doc = read_json(name, "trajectory file")
        if not isinstance(doc, dict) or not all(k in doc for k in ("s", "sdot", "sddot")):
            raise TrajectoryFileError(f"{name}: needs the keys s, sdot, sddot")
        arrays = []
        for key in ("s", "sdot", "sddot"):
            value = doc[key]
            if not isinstance(value, list) or len(value) > MAX_TRAJECTORY_NODES or not all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
                raise TrajectoryFileError(f"{name}: '{key}' must be a list of at most {MAX_TRAJECTORY_NODES} numbers")
            try:
                arrays.append(np.array(value, dtype=float))
            except OverflowError:
                raise TrajectoryFileError(f"{name}: '{key}' holds a number too large for a float") from None
        meta = doc.get("meta", {})
        try:
            trajectory = cls(*arrays, str(doc.get("method", ""))[:100], str(doc.get("path", ""))[:1000],
                             meta=dict(meta) if isinstance(meta, dict) else {})
        except TrajectoryError as exc:
            raise TrajectoryFileError(f"{name}: {exc}") from None
        return trajectory


class HermiteCurve:
    """A phase-plane curve through samples (s, w = ṡ², u = s̈), interpolated like a trajectory.

    Samples are ordered by ``order`` (the phase plane's node order); two samples with the same s are
    the left and right limits of a jump of s̈, so evaluation takes a ``side`` there.
    """

    def __init__(self, s: np.ndarray, w: np.ndarray, u: np.ndarray, order: Optional[np.ndarray] = None,
                 name: str = "") -> None:
        keys = np.asarray(s, dtype=float) if order is None or len(order) != len(s) else np.asarray(order)
        idx = np.argsort(keys, kind="stable")
        self.s, self.w, self.u = np.asarray(s, float)[idx], np.asarray(w, float)[idx], np.asarray(u, float)[idx]
        self.name = name
        # Plain-float copies for scalar evaluation (controllers evaluate the reference every step).
        self._s, self._w, self._u = self.s.tolist(), self.w.tolist(), self.u.tolist()

    def __repr__(self) -> str:
        return f"HermiteCurve({self.name!r}, s=[{self.s[0]:.4g}, {self.s[-1]:.4g}])"

    def covers(self, s: Value) -> Union[bool, np.ndarray]:
        """Whether s (a float, or elementwise an array) lies in the curve's range, to 1e-12."""
        return (s >= self.s[0] - 1e-12) & (s <= self.s[-1] + 1e-12)

    def jumps(self) -> np.ndarray:
        """s values where the curve's s̈ jumps (repeated samples)."""
        return self.s[1:][np.diff(self.s) == 0]

    def evaluate(self, points: np.ndarray, side: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """``self(p, side)`` for every p in ``points`` (arrays of w and u; identical values)."""
        points = np.asarray(points, dtype=float)
        n = self.s.size
        if n == 1:
            return np.full(points.size, float(self.w[0])), np.full(points.size, float(self.u[0]))
        reference_at = _compiled().reference_at
        if reference_at is not None and points.ndim == 1:  # (the scalar rules compiled, at every point)
            w, u = np.empty(points.size), np.empty(points.size)
            reference_at(self.s, self.w, self.u, np.ascontiguousarray(points), int(side), w, u)
            return w, u
        k = np.searchsorted(self.s, points, side="left" if side < 0 else "right") - 1
        k = np.clip(k, 0, n - 2)
        s0, s1 = self.s[k], self.s[k + 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            w, u = hermite_scalar(s0, s1, self.w[k], self.w[k + 1], self.u[k], self.u[k + 1], points)
        for i in np.flatnonzero(s0 == s1):  # repeated samples: the scalar rules pick the side
            w[i], u[i] = self(float(points[i]), side)
        return w, u

    def piece_w(self, lo: float, hi: float) -> Callable[[float], float]:
        """``self(s)[0]`` for s in [lo, hi]: strictly inside, when no sample of the curve lies there, on
        the one cubic piece that holds (lo, hi) without the lookup per call; at lo and hi (a sample
        may repeat there, with a jump) and otherwise by ``self``."""
        ss, ws, us = self._s, self._w, self._u
        n = len(ss)
        if n == 1:
            return lambda s: ws[0]
        if bisect.bisect_right(ss, lo) < bisect.bisect_left(ss, hi):
            return lambda s: self(s)[0]
        k = min(max(bisect.bisect_right(ss, 0.5 * (lo + hi)) - 1, 0), n - 2)
        s0, s1, w0, w1, u0, u1 = ss[k], ss[k + 1], ws[k], ws[k + 1], us[k], us[k + 1]
        if s1 == s0:
            return lambda s: ws[k]
        h = s1 - s0
        m0, m1 = 2.0 * u0 * h, 2.0 * u1 * h

        def value(s: float) -> float:
            if lo < s < hi:  # (_terms and _cubic_w inline: the same operations, fewer calls per step)
                x = (s - s0) / h
                x2 = x * x
                x3 = x2 * x
                return (2 * x3 - 3 * x2 + 1) * w0 + (x3 - 2 * x2 + x) * m0 + (-2 * x3 + 3 * x2) * w1 + (x3 - x2) * m1
            return self(s)[0]

        return value

    def __call__(self, s: float, side: int = 0) -> tuple[float, float]:
        ss, ws, us = self._s, self._w, self._u
        n = len(ss)
        if n == 1:
            return ws[0], us[0]
        if side < 0:
            k = bisect.bisect_left(ss, s) - 1
            k = min(max(k, 0), n - 2)
        else:
            k = bisect.bisect_right(ss, s) - 1
            k = min(max(k, 0), n - 2)
            while k < n - 2 and ss[k + 1] == ss[k]:
                k += 1
        while k > 0 and ss[k + 1] == ss[k]:
            k -= 1
        if ss[k + 1] == ss[k]:
            return ws[k], us[k]
        return hermite_scalar(ss[k], ss[k + 1], ws[k], ws[k + 1], us[k], us[k + 1], float(s))


def from_samples(s: np.ndarray, w: np.ndarray, u: np.ndarray, method: str, path_name: str,
                 meta: Optional[dict] = None) -> PhaseTrajectory:
    """Trajectory from node values of ṡ² (clipped at 0) and s̈."""
    return PhaseTrajectory(np.asarray(s), np.sqrt(np.maximum(np.asarray(w, dtype=float), 0.0)), np.asarray(u),
                           method, path_name, meta=meta or {})
