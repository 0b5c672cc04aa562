"""What a planner's repair round takes over from the previous round's phase plane.

A repair round (:func:`pmsing.trajectory.plan_time_optimal`) narrows the force limits by local,
hat-shaped reserves and verifies again on the same nodes. Off the reserves' supports nothing the
analysis reads has changed: the nodes' rows and ṡ² limits, the feasible s̈ there, and the exact rows
between nodes. :class:`PlaneReuse` records which nodes and which stretches of s did change; the
analysis then takes over, unchanged, every result whose inputs lie outside them:

* a boundary curve that starts from the same state and whose nodes (±1) are all unchanged
  (:func:`~pmsing.analysis.boundary_curves.integrate_curve` reads nothing but those nodes);
* a switching-point bracket whose nodes k − 2 … j + 2 are unchanged and whose exact evaluations
  (within [s_{k−2}, s_{j+2}]) lie off the changed stretches — each bracket's evaluations start
  from its own node's configuration, so they do not depend on the brackets before it;
* the s̈ table's entries at unchanged nodes.

Everything taken over is what the computation would return again, bit for bit
(``tests/test_trajectories.py`` compares a plan with and without reuse). Only path dynamics whose
rows are a function of the coefficients and the (locally reserved) limits alone qualify
(:meth:`~pmsing.path_dynamics.PathDynamics.limits_change`); for any other the round starts afresh.
"""

from __future__ import annotations

import bisect
import dataclasses
from typing import Any, Optional

import numpy as np


@dataclasses.dataclass
class PlaneReuse:
    """The previous plane and what changed since: ``changed`` per node, ``stretches`` of s (closed
    intervals, sorted, disjoint) where the limits may differ."""

    previous: Any  # PhasePlane (the same nodes)
    changed: np.ndarray
    stretches: list[tuple[float, float]]

    def __post_init__(self) -> None:
        self._prefix = np.concatenate([[0], np.cumsum(self.changed)]).tolist()
        self._starts = [a for a, _ in self.stretches]

    def __repr__(self) -> str:
        return f"PlaneReuse(changed nodes={int(self.changed.sum())}, stretches={len(self.stretches)})"

    def nodes_unchanged(self, first: int, last: int) -> bool:
        """No node in first … last (clipped to the plane) changed."""
        first, last = max(first, 0), min(last, self.changed.size - 1)
        return last < first or self._prefix[last + 1] == self._prefix[first]

    def span_unchanged(self, s_lo: float, s_hi: float) -> bool:
        """[s_lo, s_hi] meets no changed stretch."""
        i = bisect.bisect_right(self._starts, s_hi)  # stretches starting at or before s_hi
        return i == 0 or self.stretches[i - 1][1] < s_lo


def plane_reuse(previous, dynamics, s: np.ndarray) -> Optional[PlaneReuse]:
    """The reuse record for a new plane on ``previous``' nodes ``s`` with ``dynamics``, or None when
    the dynamics cannot say what changed."""
    stretches = dynamics.limits_change(previous.dynamics)
    if stretches is None:
        return None
    changed = np.zeros(s.size, dtype=bool)
    for a, b in stretches:
        changed |= (s >= a) & (s <= b)
    return PlaneReuse(previous, changed, stretches)
