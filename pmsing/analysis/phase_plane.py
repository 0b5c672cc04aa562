"""The (s, ṡ) phase plane of a robot on a path, on a grid of nodes (thesis 2.2).

Built once per verification: the path-dynamics coefficients at every node (uniform points, each
breakpoint twice for its left and right limits, and every singular position), the exact
half-plane rows of the feasible set in (s̈, ṡ²) there (:mod:`pmsing.feasibility.canonical`), and the
admissible interval [w_min, w_max] of ṡ² at each node. The UVC is √w_max, the LVC √w_min where
w_min > 0 (2.2.1). Everything downstream — slopes, switching points, boundary curves, both verdicts —
reads these nodes, so the two verdicts see the same model.
"""

from __future__ import annotations

import bisect
import dataclasses
from typing import Callable, Optional

import numpy as np

from ..feasibility.canonical import DEFAULT_SDOT_UPPER_BOUND, Rows, SddotTable
from ..path_dynamics import PathCoefficients, PathDynamics, node_grid
from ..stacked_list import with_replaced
from ..validation import check_number
from .plane_reuse import PlaneReuse, plane_reuse
from .singular_positions import find_singular_positions

#: Default number of uniform grid points.
DEFAULT_GRID_POINTS = 1000
#: Accepted grid sizes: fewer than 10 nodes cannot resolve a path; memory and time grow linearly
#: (about 0.2 ms and 10 kB per node for the leg pair), so the cap keeps one plane under ~1 GB.
MIN_GRID_POINTS, MAX_GRID_POINTS = 10, 100_000
#: Largest accepted ṡ bound (1/s).
MAX_SDOT_UPPER_BOUND = 1e6


@dataclasses.dataclass
class PhasePlane:
    """Nodes s_k (with breakpoint sides), their coefficients, rows and admissible ṡ² intervals."""

    dynamics: PathDynamics
    s: np.ndarray
    side: np.ndarray
    coefficients: list[PathCoefficients]
    rows: list[Rows]
    w_min: np.ndarray  # nan where locally untrackable
    w_max: np.ndarray
    singular_s: list[float]
    sdot_upper_bound: float
    #: What this plane took over from a repair round's previous plane (:mod:`.plane_reuse`).
    reuse: Optional[PlaneReuse] = dataclasses.field(default=None, repr=False)
    #: Results of the analysis on this plane, for the next round's reuse: "curves" (by the
    #: integration's arguments) and "brackets" (switching-point brackets).
    memo: dict = dataclasses.field(default_factory=dict, init=False, repr=False)
    _table: Optional[SddotTable] = dataclasses.field(default=None, init=False, repr=False)
    _lists: Optional[tuple[list, list, list]] = dataclasses.field(default=None, init=False, repr=False)
    _arrays: Optional[tuple] = dataclasses.field(default=None, init=False, repr=False)

    def __len__(self) -> int:
        return self.s.size

    def __repr__(self) -> str:
        return (f"PhasePlane(path={self.dynamics.path.name!r}, nodes={self.s.size}, "
                f"singular_s={[round(v, 4) for v in self.singular_s]})")

    @property
    def uvc(self) -> np.ndarray:
        """ṡ_max(s) at the nodes (nan where no velocity is admissible)."""
        return np.sqrt(self.w_max)

    @property
    def lvc(self) -> np.ndarray:
        """ṡ_min(s) at the nodes: 0 where ṡ = 0 is admissible (nan where none is)."""
        return np.sqrt(self.w_min)

    @property
    def admissible(self) -> np.ndarray:
        return ~np.isnan(self.w_max)

    def node_lists(self) -> tuple[list[float], list[float], list[float]]:
        """(s, w_min, w_max) at the nodes as Python lists (for per-node loops)."""
        if self._lists is None:
            self._lists = (self.s.tolist(), self.w_min.tolist(), self.w_max.tolist())
        return self._lists

    def node_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, w_min, w_max) at the nodes as contiguous float64 arrays (for compiled loops; the same
        values as :meth:`node_lists`)."""
        if self._arrays is None:
            self._arrays = tuple(np.ascontiguousarray(v, dtype=float) for v in (self.s, self.w_min, self.w_max))
        return self._arrays

    def sddot(self, k: int, w: float) -> tuple[float, float]:
        """[s̈_min, s̈_max] at node k and ṡ² = w (nan, nan when none)."""
        return self.sddot_table()(k, w)

    def sddot_table(self) -> SddotTable:
        """The nodes' :class:`SddotTable` (built on first use): ``table(k, w)`` is :meth:`sddot` without
        the extra call, for per-step loops."""
        if self._table is None:
            previous = self.reuse.previous._table if self.reuse is not None else None
            if previous is not None:
                self._table = previous.updated(self.rows, np.flatnonzero(self.reuse.changed))
            else:
                self._table = SddotTable(self.rows)
        return self._table

    def untrackable_intervals(self) -> list[tuple[float, float]]:
        """Runs of nodes with no admissible velocity, as [s_first, s_last]."""
        bad = ~self.admissible
        out: list[tuple[float, float]] = []
        k = 0
        while k < bad.size:
            if bad[k]:
                j = k
                while j + 1 < bad.size and bad[j + 1]:
                    j += 1
                out.append((float(self.s[k]), float(self.s[j])))
                k = j + 1
            else:
                k += 1
        return out

    def capped(self) -> np.ndarray:
        """Nodes where the UVC is the ṡ_ub cap rather than an actuator limit."""
        return self.w_max >= (1 - 1e-9) * self.sdot_upper_bound**2


def build_phase_plane(dynamics: PathDynamics, grid_points: int = DEFAULT_GRID_POINTS,
                      sdot_upper_bound: float = DEFAULT_SDOT_UPPER_BOUND,
                      progress: Optional[Callable[[int, int], None]] = None,
                      singular_refinement: int = 0, nodes_from: Optional["PhasePlane"] = None) -> PhasePlane:
    """Sample the path, locate singular positions, add them as nodes, and build the rows.

    ``singular_refinement`` = m adds m nodes on each side of every singular position, spaced a tenth
    of the grid step (trajectory planning: the single admissible s̈ changes fastest there).
    ``nodes_from``: reuse another plane's nodes, coefficients and singular positions (they do not
    depend on the force limits) and build only the rows — the planner's repair rounds.
    """
    if nodes_from is not None:
        if nodes_from.dynamics.path is not dynamics.path or nodes_from.dynamics.robot is not dynamics.robot:
            raise ValueError("nodes_from must come from the same robot and path")
        return _plane_from_nodes(dynamics, nodes_from.s, nodes_from.side, nodes_from.coefficients,
                                 nodes_from.singular_s, nodes_from.sdot_upper_bound,
                                 plane_reuse(nodes_from, dynamics, nodes_from.s))
    grid_points = int(check_number(grid_points, "grid", MIN_GRID_POINTS, MAX_GRID_POINTS, integer=True))
    sdot_upper_bound = check_number(sdot_upper_bound, "sdot-max", 0.0, MAX_SDOT_UPPER_BOUND, low_open=True,
                                    hint="a path velocity bound in 1/s")
    path = dynamics.path
    s, side = node_grid(path, grid_points)
    coefficients = dynamics.sample(s, side, progress)
    singular = find_singular_positions(dynamics, coefficients)
    if singular:
        extra = list(singular)
        if singular_refinement:
            step = (path.s_end - path.s_start) / (grid_points - 1) / 10.0
            offsets = step * np.arange(1, singular_refinement + 1)
            for value in singular:
                extra += list(value - offsets) + list(value + offsets)
        s_all, side_all = node_grid(path, grid_points, extra)
        by_key = {(c.s, c.side): c for c in coefficients}
        s_sampled = [c.s for c in coefficients]  # sorted (node_grid's order)
        keys = [(float(value), int(sd)) for value, sd in zip(s_all, side_all)]
        missing = [i for i, key in enumerate(keys) if key not in by_key]
        # The added nodes in runs (gaps of at most two grid steps), each run sampled in one batch
        # warm-started along it from the sampled node nearest to its first point.
        step = (path.s_end - path.s_start) / (grid_points - 1)
        runs: list[list[int]] = []
        for i in missing:
            if runs and keys[i][0] - keys[runs[-1][-1]][0] <= 2.0 * step:
                runs[-1].append(i)
            else:
                runs.append([i])
        for run in runs:
            seed = _nearest(s_sampled, coefficients, keys[run[0]][0]).q
            batch = dynamics.sample([keys[i][0] for i in run], [keys[i][1] for i in run], q_seed=seed)
            for i, c in zip(run, batch):
                by_key[keys[i]] = c
        merged = [by_key[key] for key in keys]
        s, side, coefficients = s_all, side_all, merged
    return _plane_from_nodes(dynamics, s, side, coefficients, singular, sdot_upper_bound)


def _nearest(s_list: list[float], coefficients: list, value: float):
    """The first of the samples (at ``s_list``, sorted) nearest to ``value`` — ``min`` by
    |s − value| — by bisection instead of a scan."""
    i = bisect.bisect_left(s_list, value)
    if i == len(s_list):
        return coefficients[bisect.bisect_left(s_list, s_list[-1])]
    if i == 0:
        return coefficients[0]
    left = bisect.bisect_left(s_list, s_list[i - 1])  # the first of equal s (a breakpoint's two sides)
    return coefficients[left] if abs(s_list[left] - value) <= abs(s_list[i] - value) else coefficients[i]


def _plane_from_nodes(dynamics: PathDynamics, s: np.ndarray, side: np.ndarray, coefficients: list,
                      singular: list[float], sdot_upper_bound: float,
                      reuse: Optional[PlaneReuse] = None) -> PhasePlane:
    """The plane on these nodes; with ``reuse`` (the same nodes and ṡ bound as ``reuse.previous``)
    only the changed nodes' rows and ṡ² limits are computed."""
    if dynamics.local_reserve is None:
        tau_min, tau_max = dynamics.tau_min, dynamics.tau_max
    else:
        tau_min, tau_max = dynamics.limits_at(s)
    if reuse is None:
        rows = dynamics.rows(coefficients, tau_min, tau_max, sdot_upper_bound)
        w = dynamics.velocity_limits(rows)
        return PhasePlane(dynamics, s, side, coefficients, rows, w[:, 0], w[:, 1], singular, sdot_upper_bound)
    # A repair round: only the changed nodes' rows and ṡ² limits are computed again.
    previous = reuse.previous
    w_min, w_max = previous.w_min.copy(), previous.w_max.copy()
    changed = np.flatnonzero(reuse.changed)
    fresh = []
    if changed.size:
        lo, hi = (np.broadcast_to(t, (s.size, dynamics.tau_min.size)) for t in (tau_min, tau_max))
        fresh = dynamics.rows([coefficients[k] for k in changed.tolist()], lo[changed], hi[changed], sdot_upper_bound)
        w = dynamics.velocity_limits(fresh)
        w_min[changed], w_max[changed] = w[:, 0], w[:, 1]
    rows = with_replaced(previous.rows, changed.tolist(), fresh)  # (a copy, the arrays carried along)
    return PhasePlane(dynamics, s, side, coefficients, rows, w_min, w_max, singular, sdot_upper_bound, reuse)
