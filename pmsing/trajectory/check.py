"""Dense, planner-independent check of a trajectory's actuator forces (``pmsing check``).

At ``samples_per_interval`` + 1 points of every interval of the trajectory — both ends included, so the
left limit at each node (and at each breakpoint of the path, with r″'s left value) is checked as well
as the right one — plus at every singular position (found afresh from the samples), the required task
force f = a s̈ + c ṡ² + g (2.5) is split with the SVD J = U Σ Vᵀ (singular values below σ_tol·σ_max
dropped, 2.15–2.16):

* the *unproducible* part ‖U_⊥ᵀ f‖ — the component along singular directions, which no actuator
  forces can produce (≈ 0 for a valid trajectory);
* the consistent actuator forces τ = V_r Σ_r⁻¹ U_rᵀ f + V_⊥ t, with the free internal forces t chosen
  to bring τ as close to its box as possible (an LP, only at singular samples).

``max_force_excess`` = max over samples of (largest bound violation of τ) + unproducible part, in the
actuators' units (N for prismatic, N m for revolute actuators). The trajectory is ``feasible`` when it
is at most ``FEASIBILITY_TOLERANCE`` × the smallest actuator range [τ_min, τ_max].
"""

from __future__ import annotations

import bisect
import dataclasses
import math
import os
from typing import Callable, Optional, Sequence

import numpy as np
from ..analysis import compiled
from ..analysis.singular_positions import find_singular_positions
from ..brent import minimize_bounded_steps
from ..feasibility.canonical import (FAST_PATH_CONDITION, SINGULAR_TOLERANCE, _one_norm_condition,
                                     kept_inverse_and_condition)
from ..linalg import is_identity, same_throughout
from ..path_dynamics import PathCoefficients, PathDynamics
from ..path_dynamics.coefficients import stacked_coefficients
from ..stacked_list import StackedList
from ..validation import check_number
from .exceptions import TrajectoryError
from .profile import PhaseTrajectory

#: Default samples per trajectory interval.
SAMPLES_PER_INTERVAL = 50
#: Bounds on the check's cost: samples per interval, and samples in all.
MAX_SAMPLES_PER_INTERVAL = 1000
MAX_TOTAL_SAMPLES = 2_000_000
#: Feasible: force excess at most this fraction of the smallest actuator range.
FEASIBILITY_TOLERANCE = 1e-6
#: A trajectory whose ends differ from the path's by more than this (relative to its length) is refused.
RANGE_TOLERANCE = 1e-9


@dataclasses.dataclass
class CheckReport:
    """Worst force excess along the trajectory, per actuator, and where and when it occurs."""

    max_force_excess: float
    max_unproducible: float
    worst_s: float
    samples: int
    singular_s: list[float]
    excess_profile: tuple[np.ndarray, np.ndarray]  # (s, excess) at every sample, sorted by s
    #: Largest bound violation per actuator (after the LP at singular samples), in its unit.
    actuator_excess: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    actuator_names: tuple[str, ...] = ()
    actuator_units: tuple[str, ...] = ()
    worst_t: float = 0.0
    tolerance: float = 0.0
    #: Actuator forces τ at every sample (rows, in the order of ``excess_profile``).
    forces: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))
    #: Times t at every sample (same order).
    times: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))

    @property
    def feasible(self) -> bool:
        """Whether the excess is within :data:`FEASIBILITY_TOLERANCE` of the smallest actuator range."""
        return bool(self.max_force_excess <= self.tolerance)

    @property
    def unit(self) -> str:
        """The excess's unit: N or N·m when all actuators share it, else "N or N·m"."""
        units = set(self.actuator_units)
        return units.pop() if len(units) == 1 else "N or N·m"

    def __repr__(self) -> str:
        return (f"CheckReport(feasible={self.feasible}, max_force_excess={self.max_force_excess:.4g} {self.unit}, "
                f"max_unproducible={self.max_unproducible:.3g}, worst_s={self.worst_s:.6g}, "
                f"worst_t={self.worst_t:.6g}, samples={self.samples})")

    def as_dict(self) -> dict:
        return {"feasible": self.feasible, "max_force_excess": self.max_force_excess, "unit": self.unit,
                "tolerance": self.tolerance, "max_unproducible": self.max_unproducible,
                "worst_s": self.worst_s, "worst_t": self.worst_t, "samples": self.samples,
                "singular_s": self.singular_s,
                "actuators": [{"joint": j, "excess": float(e), "unit": u} for j, e, u in
                              zip(self.actuator_names, self.actuator_excess, self.actuator_units)]}


def force_excess(c: PathCoefficients, sdot2: float, sddot: float, tau_min: np.ndarray, tau_max: np.ndarray
                 ) -> tuple[float, float, np.ndarray]:
    """(excess, unproducible, τ) of the required force at one state (N or N m)."""
    excess, unproducible, tau = forces_at_samples([c], np.array([sdot2]), np.array([sddot]), tau_min, tau_max)
    return float(excess[0]), float(unproducible[0]), tau[0]


def forces_over_time(dynamics: PathDynamics, trajectory: PhaseTrajectory, times: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, τ, excess) at the given times of a trajectory: the actuator forces the plan asks for, the
    consistent solution of J τ = a s̈ + c ṡ² + g (2.5) with the free internal forces at singular
    positions chosen as :func:`check_trajectory` does (N or N·m per actuator; excess ≥ 0 beyond the
    limits, including any part of the force the actuators cannot produce)."""
    states = np.column_stack(trajectory.states_at_times(np.asarray(times, dtype=float)))
    if states.size == 0:
        return np.zeros(0), np.zeros((0, dynamics.tau_min.size)), np.zeros(0)
    coefficients = [dynamics.at(float(s)) for s in states[:, 0]]
    excess, _, tau = forces_at_samples(coefficients, states[:, 1] ** 2, states[:, 2], dynamics.tau_min,
                                       dynamics.tau_max)
    return states[:, 0], tau, excess


def forces_at_samples(coefficients: list[PathCoefficients], w: np.ndarray, u: np.ndarray, tau_min: np.ndarray,
                      tau_max: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Excess (violation + unproducible), unproducible part and τ at many states, batched.

    One stacked SVD for all samples; the LP on the free internal forces runs only at rank-deficient
    samples whose pseudo-inverse forces violate a bound.
    """
    return forces_from_arrays(*stacked_coefficients(coefficients, ("a", "c", "g", "J")), w, u, tau_min, tau_max)


def forces_from_arrays(a: np.ndarray, cc: np.ndarray, g: np.ndarray, J: np.ndarray, w: np.ndarray, u: np.ndarray,
                       tau_min: np.ndarray, tau_max: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`forces_at_samples` on stacked coefficient arrays (rows: samples)."""
    kernel = compiled.task_forces
    if kernel is not None and a.ndim == 2 and a.size and a.shape == cc.shape == g.shape == (u.size, a.shape[1]):
        f = np.empty(a.shape)  # (the numpy below, compiled: the same operations)
        kernel(*(np.ascontiguousarray(x, dtype=float) for x in (a, cc, g, u, w)), f)
    else:
        f = a * u[:, None]  # (a u + c w) + g, in that order, without the sums' temporaries
        f += cc * w[:, None]
        f += g
    return forces_for(f, J, tau_min, tau_max, owned=True)


def forces_for(f: np.ndarray, J: np.ndarray, tau_min: np.ndarray, tau_max: np.ndarray, owned: bool = False
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(excess, unproducible, τ) of required task forces f (rows) with J τ = f, batched (see
    :func:`forces_at_samples`); ``owned``: f is the caller's own temporary (τ = f itself where J = I).

    Square, well-conditioned J (1-norm condition estimate below the feasible sets' fast-path bound,
    far from σ_tol) are solved with one stacked inverse; the others by a stacked SVD with the rank
    test, the unproducible part and the LP on the free forces.
    """
    n = f.shape[0]
    if n and J.shape[1] == J.shape[2]:
        # One J for every sample (an open chain in joint coordinates; a broadcast has stride 0).
        constant = same_throughout(J)
        if constant:  # (the inverse and condition of one matrix, not of n copies; a singular one: None or
            # an infinite condition, the SVD then)
            inverse, condition = kept_inverse_and_condition(J[0])
            if inverse is not None and math.isfinite(condition) and condition <= FAST_PATH_CONDITION:
                if is_identity(inverse):
                    # J = I (a fully actuated open chain in joint coordinates): τ = f, the values of
                    # the product (one exact product by 1 and exact zeros per entry).
                    tau = f if owned else f.copy()
                else:
                    tau = (np.broadcast_to(inverse, J.shape) @ f[:, :, None])[:, :, 0]
                return np.maximum(0.0, signed_violation(tau, tau_min, tau_max)), np.zeros(n), tau
            if inverse is not None:
                inverse, conditions = np.broadcast_to(inverse, J.shape), np.broadcast_to(condition, (n,))
        else:
            try:
                inverse = np.linalg.inv(J)
            except np.linalg.LinAlgError:
                inverse = None
            if inverse is not None:
                with np.errstate(invalid="ignore", over="ignore"):
                    conditions = _one_norm_condition(J, inverse)
        if inverse is not None:
            regular = np.isfinite(conditions) & (conditions <= FAST_PATH_CONDITION)
            if regular.all():
                tau = (inverse @ f[:, :, None])[:, :, 0]
                violation = np.maximum(0.0, signed_violation(tau, tau_min, tau_max))
                return violation, np.zeros(n), tau
            if regular.any():
                excess, unproducible, tau = np.empty(n), np.zeros(n), np.empty((n, J.shape[2]))
                tau[regular] = (inverse[regular] @ f[regular][:, :, None])[:, :, 0]
                excess[regular] = np.maximum(0.0, signed_violation(tau[regular], tau_min, tau_max))
                rest = ~regular
                excess[rest], unproducible[rest], tau[rest] = _forces_by_svd(f[rest], J[rest], tau_min, tau_max)
                return excess, unproducible, tau
    return _forces_by_svd(f, J, tau_min, tau_max)


def _forces_by_svd(f: np.ndarray, J: np.ndarray, tau_min: np.ndarray, tau_max: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = f.shape[0]
    U, S, Vt = np.linalg.svd(J)  # (n, d, d), (n, k), (n, m, m)
    k = S.shape[1]
    ranks = np.sum(S > SINGULAR_TOLERANCE * np.maximum(S[:, :1], 1e-300), axis=1)
    projected = np.einsum("nij,ni->nj", U[:, :, :k], f)  # U_kᵀ f
    safe = np.where(np.arange(k)[None, :] < ranks[:, None], S, np.inf)
    tau = np.einsum("nji,nj->ni", Vt[:, :k, :], projected / safe)
    unproducible = np.zeros(n)
    d = U.shape[1]
    for i in np.flatnonzero(ranks < d):
        unproducible[i] = float(np.linalg.norm(U[i, :, ranks[i]:].T @ f[i]))
    violation = np.maximum(0.0, signed_violation(tau, tau_min, tau_max))
    m = Vt.shape[1]
    for i in np.flatnonzero((ranks < m) & (violation > 0)):
        free = Vt[i, ranks[i]:].T
        # min ε s.t. τ_min − ε ≤ τ + V_⊥ t ≤ τ_max + ε, ε ≥ 0 (variables t, ε).
        dim = free.shape[1]
        A = np.block([[free, -np.ones((m, 1))], [-free, -np.ones((m, 1))]])
        b = np.concatenate([tau_max - tau[i], tau[i] - tau_min])
        cost = np.zeros(dim + 1)
        cost[-1] = 1.0
        from scipy.optimize import linprog  # here only: scipy.optimize takes 0.2-0.4 s to import

        lp = linprog(cost, A_ub=A, b_ub=b, bounds=[(None, None)] * dim + [(0, None)], method="highs")
        if lp.status == 0:
            violation[i] = float(lp.x[-1])
            tau[i] = tau[i] + free @ lp.x[:dim]
    return violation + unproducible, unproducible, tau


def signed_violation(tau: np.ndarray, tau_min: np.ndarray, tau_max: np.ndarray) -> np.ndarray:
    """max over actuators of (τ − τ_max, τ_min − τ) per sample: negative inside the box (the slack).

    Up to eight actuators the maximum runs column by column (np.maximum; the same values as the
    row-wise reduction, which numpy makes slow on such short rows). On many samples each column's
    two differences are formed alone (the same operations in the same order: the same values),
    without temporaries of the whole array's size, which cost more than the arithmetic."""
    if tau.ndim != 2 or not 0 < tau.shape[1] <= 8:
        return np.maximum((tau - tau_max).max(axis=1), (tau_min - tau).max(axis=1))
    kernel = compiled.signed_violation
    if kernel is not None and np.ndim(tau_min) <= 1 and np.ndim(tau_max) <= 1:  # (the numpy below, compiled)
        out = np.empty(tau.shape[0])
        kernel(np.ascontiguousarray(tau, dtype=float), _row_limits(tau_min, tau.shape[1]),
               _row_limits(tau_max, tau.shape[1]), out)
        return out
    if tau.shape[0] >= COLUMNWISE_SAMPLES and np.ndim(tau_min) <= 1 and np.ndim(tau_max) <= 1:
        lo, hi = np.broadcast_to(tau_min, tau.shape[1:]).tolist(), np.broadcast_to(tau_max, tau.shape[1:]).tolist()
        column = tau[:, 0]
        out = np.maximum(column - hi[0], lo[0] - column)
        for j in range(1, tau.shape[1]):
            column = tau[:, j]
            np.maximum(out, np.maximum(column - hi[j], lo[j] - column), out=out)
        return out
    worst = np.maximum(tau - tau_max, tau_min - tau)  # (one pass for all actuators, then the columns in order)
    out = worst[:, 0].copy()
    for j in range(1, tau.shape[1]):
        np.maximum(out, worst[:, j], out=out)
    return out


def _row_limits(limits, m: int) -> np.ndarray:
    """One row of m limits as a contiguous float array (the array itself when it is one)."""
    if type(limits) is np.ndarray and limits.shape == (m,) and limits.dtype == np.float64 and limits.flags.c_contiguous:
        return limits
    return np.ascontiguousarray(np.broadcast_to(limits, (m,)), dtype=float)


#: From this many samples on, :func:`signed_violation` takes the actuators' columns one by one.
COLUMNWISE_SAMPLES = 256


def interval_peaks(dynamics: PathDynamics, trajectory: PhaseTrajectory, samples: CheckSamples,
                   samples_per_interval: int,
                   tau: np.ndarray, unproducible: np.ndarray, band: float, cache: "CoefficientCache",
                   interpolant=None) -> list[tuple[float, float]]:
    """(s, excess) at the local maxima of the force violation inside every interval whose samples come
    within ``band`` of a limit: a bounded scalar search between the worst sample's neighbours. A
    bang-bang switch that falls inside an interval makes a peak narrower than the sample spacing.

    With ``interpolant`` (the planner's :class:`~pmsing.path_dynamics.interpolation.CoefficientInterpolant`)
    the searches locate each maximum on the interpolated coefficients where those are reliable (the
    exact model elsewhere), all searches advancing together, and the excess at each maximum found is
    then the exact model's — the maximum is flat to first order, so the located point's error (the
    interpolant's, ~1e-10 relative) changes the excess by far less than the check's tolerance.
    Without, every point of the searches is evaluated exactly."""
    signed = signed_violation(tau, dynamics.tau_min, dynamics.tau_max) + unproducible
    near = np.flatnonzero((samples.side == 0) & (signed > -band))
    intervals, points = samples.interval[near].tolist(), samples.s[near].tolist()
    best: dict[int, int] = {}  # interval → its first sample of the largest signed violation
    for j, (k, i) in enumerate(zip(intervals, near.tolist())):
        if k not in best or signed[i] > signed[near[best[k]]]:
            best[k] = j
    searches = []  # (interval k, its Brent search)
    for k, j in best.items():
        s0, s1 = float(trajectory.s[k]), float(trajectory.s[k + 1])
        step = (s1 - s0) / samples_per_interval
        lo, hi = max(s0, points[j] - step), min(s1, points[j] + step)
        if hi > lo:
            searches.append((k, minimize_bounded_steps(lo, hi, xatol=1e-9 * max(1.0, abs(hi)), maxiter=40)))

    def minus_violations(ks: list[int], s_values: list[float], exact: bool) -> list[float]:
        s_array = np.array(s_values)
        if exact:
            a, c, g, J = stacked_coefficients([cache.get(s, 0) for s in s_values], ("a", "c", "g", "J"))
        else:
            a, c, g, J, reliable = interpolant.evaluate(s_array, np.zeros(s_array.size, dtype=int))
            if not reliable.all():  # (near a force singularity: the exact model there)
                J = np.array(J)
                for i in np.flatnonzero(~reliable).tolist():
                    found = cache.get(s_values[i], 0)
                    a[i], c[i], g[i], J[i] = found.a, found.c, found.g, found.J
        w, u = trajectory.samples_in(np.array(ks), s_array)
        _, un, t = forces_from_arrays(a, c, g, J, w, u, dynamics.tau_min, dynamics.tau_max)
        return (-(signed_violation(t, dynamics.tau_min, dynamics.tau_max) + un)).tolist()

    # The searches advance together, each round's forces solved in one batch, where the order of the
    # evaluations does not matter: on the interpolant, or where the model is memoryless
    # (PathDynamics.memoryless); else one search after the other (each point's warm start as before).
    # Every point's arithmetic is its own: the same peaks either way.
    located = interpolant is not None
    groups = [searches] if located or cache.dynamics.memoryless else [[one] for one in searches]
    out: dict[int, tuple[float, float]] = {}
    for group in groups:
        pending = {k: next(search) for k, search in group}
        live = dict(group)
        while pending:
            ks = list(pending)
            values = minus_violations(ks, [pending[k] for k in ks], exact=not located)
            pending = {}
            for k, value in zip(ks, values):
                try:
                    pending[k] = live[k].send(value)
                except StopIteration as done:
                    s_peak, minus_peak = done.value
                    out[k] = (s_peak, max(0.0, -minus_peak))
    if located and out:  # the excess at every maximum found, from the exact model (in order of s)
        order = sorted(out, key=lambda k: out[k][0])
        exact = minus_violations(order, [out[k][0] for k in order], exact=True)
        for k, value in zip(order, exact):
            out[k] = (out[k][0], max(0.0, -value))
    return [out[k] for k, _ in searches]


def validate_for_path(trajectory: PhaseTrajectory, path) -> None:
    """Refuse a trajectory planned for another path, or whose s range is not the path's.

    One rule for ``check``, ``simulate`` and ``animate``: the file's path name (when it has one) must
    name this path, and its first and last s must be the path's ends.
    """
    if trajectory.path_name and os.path.basename(trajectory.path_name) != os.path.basename(path.name):
        raise TrajectoryError(f"the trajectory was planned for {trajectory.path_name}, not {path.name}")
    tolerance = RANGE_TOLERANCE * max(1.0, path.s_end - path.s_start)
    if abs(trajectory.s[0] - path.s_start) > tolerance or abs(trajectory.s[-1] - path.s_end) > tolerance:
        raise TrajectoryError(
            f"the trajectory spans s in [{trajectory.s[0]:.6g}, {trajectory.s[-1]:.6g}], the path "
            f"[{path.s_start:.6g}, {path.s_end:.6g}]")


class CoefficientCache:
    """Path-dynamics coefficients by (s, side), warm-started from the nearest cached sample below.

    ``check`` evaluates each distinct sample once (interval ends are shared); the planner's repair
    rounds adopt the phase plane's nodes (:meth:`add`) and evaluate only the samples the
    interpolation leaves to the exact model, once across rounds.
    """

    def __init__(self, dynamics: PathDynamics) -> None:
        self.dynamics = dynamics
        self._store: dict[tuple[float, int], PathCoefficients] = {}
        self._keys: list[float] = []
        self._last: Optional[float] = None
        self._adopted = None  # the list add() took last

    def add(self, coefficients) -> None:
        """Adopt already computed coefficients (a phase plane's nodes: they do not depend on limits;
        the same list again, as a repair round's plane hands it over, is skipped)."""
        if coefficients is self._adopted:
            return
        store, added = self._store, []
        s, side = (coefficients.field(name) if isinstance(coefficients, StackedList) else None for name in ("s", "side"))
        if s is not None and side is not None:  # (carried by a sampling: the nodes' own s and side)
            keys = zip(s.tolist(), side.tolist())
        else:
            keys = ((float(c.s), int(c.side)) for c in coefficients)
        for key, c in zip(keys, coefficients):
            if key not in store:
                store[key] = c
                added.append(key[0])
        if added:  # the sorted, distinct s of all samples (one merge instead of an insert each)
            self._keys = sorted(set(self._keys).union(added))
        self._adopted = coefficients

    def get_many(self, s_values: Sequence[float], sides: Sequence[int], max_step: float,
                 progress: Optional[Callable[[int, int], None]] = None) -> list[PathCoefficients]:
        """:meth:`get` at many samples: the missing ones sorted by s and split where consecutive ones
        are more than ``max_step`` apart; each run is one batched sampling (the model's
        :meth:`~pmsing.path_dynamics.PathDynamics.sample`, warm-started along s), its first sample
        seeded from the nearest cached one below (or above) as :meth:`get` does. ``progress(done,
        total)`` counts the missing samples."""
        keys = [(float(s), int(d)) for s, d in zip(s_values, sides)]
        missing = sorted({k for k in keys if k not in self._store})
        runs: list[list[tuple[float, int]]] = []
        for key in missing:
            if runs and key[0] - runs[-1][-1][0] <= max_step:
                runs[-1].append(key)
            else:
                runs.append([key])
        done, total = 0, len(missing)
        for run in runs:
            seed = None
            if self._keys:
                i = bisect.bisect_left(self._keys, run[0][0])
                near = self._keys[i - 1] if i > 0 else self._keys[0]
                seed = next(self._store[(near, d)] for d in (0, -1, 1) if (near, d) in self._store).q
            step = None if progress is None else (lambda k, _, base=done: progress(base + k, total))
            found = self.dynamics.sample(np.array([s for s, _ in run]), np.array([d for _, d in run], dtype=int),
                                         progress=step, q_seed=seed)
            done += len(run)
            for key, c in zip(run, found):
                self._store[key] = c
                i = bisect.bisect_left(self._keys, key[0])
                if i >= len(self._keys) or self._keys[i] != key[0]:
                    self._keys.insert(i, key[0])
            self._last = run[-1][0]
        return [self._store[k] for k in keys]

    def get(self, s: float, side: int) -> PathCoefficients:
        key = (s, side)
        found = self._store.get(key)
        if found is None:
            i = bisect.bisect_left(self._keys, s)
            seed = None
            if self._keys:
                near = self._keys[i - 1] if i > 0 else self._keys[0]
                if near != self._last:  # a jump along s: seed from the nearest sample, not the last one
                    seed = next(self._store[(near, d)] for d in (0, -1, 1) if (near, d) in self._store).q
            found = self.dynamics.at(s, side, seed)
            self._store[key] = found
            self._last = s
            if i >= len(self._keys) or self._keys[i] != s:
                self._keys.insert(i, s)
        return found


@dataclasses.dataclass
class CheckSamples:
    """The check's samples as arrays: trajectory interval, s and side (−1 / +1: left / right limit
    of r″ at a breakpoint) of each (the planner's self-check works on these without per-sample
    tuples)."""

    interval: np.ndarray
    s: np.ndarray
    side: np.ndarray

    def __len__(self) -> int:
        return int(self.s.size)

    def __repr__(self) -> str:
        return f"CheckSamples({len(self)} samples)"

    def extended(self, interval: Sequence[int], s: Sequence[float], side: Sequence[int]) -> "CheckSamples":
        return CheckSamples(np.concatenate([self.interval, np.asarray(interval, dtype=int)]),
                            np.concatenate([self.s, np.asarray(s, dtype=float)]),
                            np.concatenate([self.side, np.asarray(side, dtype=int)]))

    def as_list(self) -> list[tuple[int, float, int]]:
        return list(zip(self.interval.tolist(), self.s.tolist(), self.side.tolist()))


def _sample_arrays(trajectory: PhaseTrajectory, path, samples_per_interval: int) -> CheckSamples:
    """The check's samples: both ends of every interval, K − 1 points inside, and both sides of
    every breakpoint of the path that falls inside an interval (after all the others)."""
    tolerance = 1e-12 * max(1.0, path.s_end - path.s_start)
    k = trajectory.interval_indices()
    s0, s1 = trajectory.s[k], trajectory.s[k + 1]
    fractions = np.linspace(0.0, 1.0, samples_per_interval + 1)
    points = s0[:, None] + (s1 - s0)[:, None] * fractions[None, :]
    points[:, 0], points[:, -1] = s0, s1
    sides = np.zeros(points.shape, dtype=int)
    breakpoints = np.asarray(path.breakpoints, dtype=float)
    if breakpoints.size:
        nearest = np.abs(points[..., None] - breakpoints).min(axis=-1)
        at_break = nearest <= tolerance
        sides[at_break] = 1
        sides[:, -1][at_break[:, -1]] = -1
    out = CheckSamples(np.repeat(k, fractions.size), points.reshape(-1), sides.reshape(-1))
    extra_k, extra_s, extra_side = [], [], []
    for b in breakpoints.tolist():  # a breakpoint inside an interval: r″'s left and right limits there
        inside = np.flatnonzero((s0 + tolerance < b) & (b < s1 - tolerance))
        for j in inside.tolist():
            extra_k += [int(k[j]), int(k[j])]
            extra_s += [b, b]
            extra_side += [-1, 1]
    return out.extended(extra_k, extra_s, extra_side) if extra_k else out


def _singular_samples(trajectory: PhaseTrajectory, values) -> list[tuple[int, float, int]]:
    """(interval, s, 0) for every singular position that lies on the trajectory."""
    intervals = trajectory.interval_indices()
    out = []
    for value in values:
        j = int(np.searchsorted(trajectory.s[intervals + 1], value, side="left"))
        if j < intervals.size and trajectory.s[intervals[j]] <= value:
            out.append((int(intervals[j]), float(value), 0))
    return out


def _states(trajectory: PhaseTrajectory, samples: CheckSamples) -> tuple[np.ndarray, np.ndarray]:
    """(ṡ², s̈) of the trajectory at every sample (its interval's Hermite cubic), at once."""
    return trajectory.samples_in(samples.interval, samples.s)


def excess_at_samples(dynamics: PathDynamics, trajectory: PhaseTrajectory, samples_per_interval: int,
                      progress: Optional[Callable[[int, int], None]] = None):
    """(samples, excess, unproducible, τ, singular s) at the check's samples (see the module doc)."""
    cache = CoefficientCache(dynamics)
    samples = _sample_arrays(trajectory, dynamics.path, samples_per_interval)
    if len(samples) > MAX_TOTAL_SAMPLES:
        raise TrajectoryError(f"{len(samples)} check samples exceed the limit of {MAX_TOTAL_SAMPLES}; "
                              "ask for fewer samples per interval")
    coefficients = cache.get_many(samples.s, samples.side, _warm_step(trajectory), progress=progress)
    unique: dict[float, PathCoefficients] = {}
    for c, s, side in zip(coefficients, samples.s.tolist(), samples.side.tolist()):
        if side >= 0:
            unique.setdefault(s, c)
    singular = find_singular_positions(dynamics, [unique[s] for s in sorted(unique)])
    extra = _singular_samples(trajectory, singular)
    if extra:
        samples = samples.extended(*zip(*extra))
        coefficients += [cache.get(s, 0) for _, s, _ in extra]
    if progress is not None:
        progress(len(samples), len(samples))
    w, u = _states(trajectory, samples)
    excess, unproducible, tau = forces_at_samples(coefficients, w, u, dynamics.tau_min, dynamics.tau_max)
    return samples.as_list(), excess, unproducible, tau, singular


def _warm_step(trajectory: PhaseTrajectory) -> float:
    """Samples closer than this (two of the trajectory's longest intervals) are sampled in one run,
    each warm-started from the previous; farther apart, a run is seeded from a cached sample."""
    return 2.0 * float(np.max(np.diff(trajectory.s))) if trajectory.s.size > 1 else 0.0


@dataclasses.dataclass
class SelfCheck:
    """The planner's self-check of one trajectory (:func:`interpolated_excess`): the samples and, per
    sample, the force excess, its unproducible part and τ; and what they were computed with (a later
    check takes rows over only from the same dynamics, interpolant and cache)."""

    samples: CheckSamples
    excess: np.ndarray
    unproducible: np.ndarray
    tau: np.ndarray
    trajectory: PhaseTrajectory
    interpolant: object
    dynamics: PathDynamics
    cache: "CoefficientCache"
    #: (a, c, g, J) per sample, as the forces were computed from (interpolated or exact).
    coefficients: tuple

    def __repr__(self) -> str:
        return f"SelfCheck({len(self.samples)} samples, max excess {float(np.max(self.excess, initial=0.0)):.3g})"


def interpolated_excess(dynamics: PathDynamics, trajectory: PhaseTrajectory, samples_per_interval: int,
                        interpolant, cache: CoefficientCache, previous: Optional[SelfCheck] = None) -> SelfCheck:
    """The check's samples, with coefficients interpolated between phase-plane nodes where that is
    reliable (:class:`~pmsing.path_dynamics.interpolation.CoefficientInterpolant`) and from the exact
    model elsewhere (near force singularities) and at the singular positions. The planner's fast
    self-check; ``check_trajectory`` always evaluates the exact model.

    ``previous``: the last round's check with the same dynamics, interpolant and cache. Its
    coefficients are taken over for every interval whose ends in s are the same bits — the samples
    lie at the same points, since ``_sample_arrays`` places them from the ends alone; a repair round
    moves few interval ends, even where it changes the states. A sample's coefficients depend on
    nothing but its s, side, the interpolant and the cached exact samples, so the taken-over rows are
    what the computation would give again; the states and forces are computed for every sample, in
    one batch, as without ``previous``."""
    samples = _sample_arrays(trajectory, dynamics.path, samples_per_interval)
    regular = len(samples)
    singular = _singular_samples(trajectory, interpolant.singular_s)
    if singular:
        samples = samples.extended(*zip(*singular))
    n = len(samples)
    runs = _same_points(previous, trajectory, samples_per_interval, dynamics, interpolant, cache)
    if not runs:
        a, c, g, J = _coefficients_at(trajectory, samples, np.arange(n) >= regular, interpolant, cache)
    else:
        a, c, g, J = _taken_over(previous.coefficients, runs, n, samples, regular, trajectory, interpolant, cache)
    w, u = _states(trajectory, samples)
    excess, unproducible, tau = forces_from_arrays(a, c, g, J, w, u, dynamics.tau_min, dynamics.tau_max)
    return SelfCheck(samples, excess, unproducible, tau, trajectory, interpolant, dynamics, cache, (a, c, g, J))


def _coefficients_at(trajectory: PhaseTrajectory, samples: CheckSamples, always_exact: np.ndarray, interpolant,
                     cache: CoefficientCache) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(a, c, g, J) at samples: interpolated where reliable, exact elsewhere and where ``always_exact``
    (J may be a read-only broadcast: one J throughout)."""
    points, sides = samples.s, samples.side
    a, c, g, J, reliable = interpolant.evaluate(points, sides)
    where = np.flatnonzero(~reliable | always_exact)
    if where.size:
        found = cache.get_many(points[where], sides[where], _warm_step(trajectory))
        J = np.array(J)  # (the interpolant's J may be a read-only broadcast)
        a[where] = [x.a for x in found]
        c[where] = [x.c for x in found]
        g[where] = [x.g for x in found]
        J[where] = [x.J for x in found]
    return a, c, g, J


def _taken_over(old: tuple, runs: list[tuple[int, int, int]], n: int, samples: CheckSamples, regular: int,
                trajectory: PhaseTrajectory, interpolant, cache: CoefficientCache
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(a, c, g, J) at the n samples: copied from the previous check's ``old`` rows along ``runs``
    ((first row here, first row there, rows) each), found for the others."""
    a_old, c_old, g_old, J_old = old
    a, c, g = (np.empty((n,) + x.shape[1:]) for x in (a_old, c_old, g_old))
    one_J = J_old.strides[0] == 0  # (a broadcast: one J throughout, kept so while the new rows share it)
    J = None if one_J else np.empty((n,) + J_old.shape[1:])
    covered = np.zeros(n, dtype=bool)
    for here, there, count in runs:
        a[here:here + count] = a_old[there:there + count]
        c[here:here + count] = c_old[there:there + count]
        g[here:here + count] = g_old[there:there + count]
        if J is not None:
            J[here:here + count] = J_old[there:there + count]
        covered[here:here + count] = True
    rows = np.flatnonzero(~covered)
    J_new = None
    if rows.size:
        part = CheckSamples(samples.interval[rows], samples.s[rows], samples.side[rows])
        a[rows], c[rows], g[rows], J_new = _coefficients_at(trajectory, part, rows >= regular, interpolant, cache)
    if J is None:
        if J_new is None or (J_new.strides[0] == 0 and np.array_equal(J_new[0], J_old[0])):
            return a, c, g, np.broadcast_to(J_old[0], (n,) + J_old.shape[1:])
        J = np.empty((n,) + J_old.shape[1:])
        J[covered] = J_old[0]
    if J_new is not None:
        J[rows] = J_new
    return a, c, g, J


def _same_points(previous: Optional[SelfCheck], trajectory: PhaseTrajectory, samples_per_interval: int,
                 dynamics: PathDynamics, interpolant, cache: CoefficientCache) -> list[tuple[int, int, int]]:
    """Runs (first row here, first row in ``previous``, rows) of the intervals' samples at the same
    points as in ``previous`` — intervals with the same ends in s —, when it was made with the same
    dynamics, interpolant and cache (none otherwise). The breakpoint and singular rows are always
    found again (a few)."""
    if previous is None or not (
            previous.dynamics is dynamics and previous.interpolant is interpolant and previous.cache is cache):
        return []
    old = previous.trajectory
    k_new, k_old = trajectory.interval_indices(), old.interval_indices()
    if k_new.size == 0 or k_old.size == 0:
        return []
    j = np.minimum(np.searchsorted(old.s[k_old], trajectory.s[k_new]), k_old.size - 1)  # (positive lengths: s0 increase)
    i_old = k_old[j]
    same = (old.s[i_old] == trajectory.s[k_new]) & (old.s[i_old + 1] == trajectory.s[k_new + 1])
    positions = np.flatnonzero(same)
    if positions.size == 0:
        return []
    there = j[positions]
    # Runs of consecutive intervals on both sides (a repair round moves few ends: a few runs).
    breaks = np.flatnonzero((np.diff(positions) != 1) | (np.diff(there) != 1)) + 1
    starts = np.concatenate([[0], breaks])
    ends = np.concatenate([breaks, [positions.size]])
    per = samples_per_interval + 1  # (rows of interval position p: p·per … p·per + per − 1)
    return [(int(positions[a]) * per, int(there[a]) * per, int(b - a) * per)
            for a, b in zip(starts.tolist(), ends.tolist())]


def check_trajectory(dynamics: PathDynamics, trajectory: PhaseTrajectory,
                     samples_per_interval: int = SAMPLES_PER_INTERVAL,
                     progress: Optional[Callable[[int, int], None]] = None) -> CheckReport:
    """Evaluate the trajectory's forces densely against the dynamics' force limits (no margins)."""
    samples_per_interval = int(check_number(samples_per_interval, "samples", 1, MAX_SAMPLES_PER_INTERVAL,
                                            integer=True, hint="samples per trajectory interval"))
    validate_for_path(trajectory, dynamics.path)
    dynamics.robot.reset_warm_start()
    samples, excess, unproducible, tau, singular = excess_at_samples(dynamics, trajectory, samples_per_interval,
                                                                     progress=progress)
    s_all = np.array([s for _, s, _ in samples])
    worst = int(np.argmax(excess))
    order = np.argsort(s_all, kind="stable")
    times = np.empty(len(samples))
    by_interval: dict[int, list[int]] = {}
    for i, (k, _, _) in enumerate(samples):
        by_interval.setdefault(k, []).append(i)
    for k, rows in by_interval.items():
        times[rows] = trajectory.times_in_interval(k, s_all[rows])
    tau_min, tau_max = dynamics.tau_min, dynamics.tau_max
    per_actuator = np.maximum(0.0, np.maximum(tau - tau_max, tau_min - tau)).max(axis=0)
    robot = dynamics.robot
    units = tuple(robot.actuator_unit(j) for j in robot.actuated_joints)
    tolerance = FEASIBILITY_TOLERANCE * float(np.min(tau_max - tau_min))
    return CheckReport(float(excess[worst]), float(unproducible.max()), float(s_all[worst]), len(samples),
                       singular, (s_all[order], excess[order]), per_actuator, tuple(robot.actuated_joints), units,
                       float(times[worst]), tolerance, tau[order], times[order])
