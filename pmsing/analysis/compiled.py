"""The compiled loops of the analysis, when their extensions were built.

* ``walk``: the ordinary steps of boundary curves (``_curve_walk.c``; boundary_curves.py), and
  ``intervals``: the feasible s̈ intervals at many (node, ṡ²) pairs (``SddotTable.many``);
* ``recurse``: the controllable-set recursion (``_controllable.c``; reachability.py);
* ``stencil_weights``, ``stencil_sum``: the coefficient interpolant's stencils (nodes and Lagrange
  weights) and weighted sums (``_stencil.c``; interpolation.py);
* ``w_limits``: the nodes' ṡ² limits from their rows (``_velocity_limits.c``;
  feasibility/canonical.py's ``w_intervals``);
* ``reference_at``, ``sddot_bounds``: the modified controller's reference and Algorithm II's s̈
  interval for many states (``_control_law.c``; control/controllers.py's ``modified_law_batch``, the
  deviation predictor's lockstep loop);
* ``hermite``, ``interval_times``: trajectories' cubic Hermite pieces at many points and the timing
  quadrature of all intervals (``_hermite.c``; trajectory/profile.py);
* ``task_forces``, ``signed_violation``: the required task forces at many samples and their largest
  violation of the force box (``_forces.c``; trajectory/check.py's ``forces_from_arrays``,
  ``signed_violation``).

Each is None when it was not built (no C compiler at install time) or when the environment sets
``PMSING_PURE_PYTHON=1``; the Python loops then do all the work. Each gives the same results bit for
bit (the extensions repeat the Python loops' floating-point operations in order; the tests compare
the two), so the extensions change only the speed.
"""

from __future__ import annotations

import os
from typing import Callable, Optional

walk: Optional[Callable] = None
#: One query of the feasible s̈ interval, as :class:`~pmsing.feasibility.canonical.SddotTable` (tests),
#: and the queries at many (node, w) pairs (``SddotTable.many``).
interval: Optional[Callable] = None
intervals: Optional[Callable] = None
recurse: Optional[Callable] = None
stencil_sum: Optional[Callable] = None
stencil_weights: Optional[Callable] = None
w_limits: Optional[Callable] = None
reference_at: Optional[Callable] = None
sddot_bounds: Optional[Callable] = None
hermite: Optional[Callable] = None
interval_times: Optional[Callable] = None
task_forces: Optional[Callable] = None
signed_violation: Optional[Callable] = None
if not os.environ.get("PMSING_PURE_PYTHON"):
    try:
        from ._curve_walk import interval, intervals, walk
    except ImportError:  # not built: the pure-Python loop
        walk = interval = intervals = None
    try:
        from ._controllable import recurse
    except ImportError:
        recurse = None
    try:
        from ._stencil import stencil_sum, stencil_weights
    except ImportError:
        stencil_sum = stencil_weights = None
    try:
        from ._velocity_limits import w_limits
    except ImportError:
        w_limits = None
    try:
        from ._control_law import reference_at, sddot_bounds
    except ImportError:
        reference_at = sddot_bounds = None
    try:
        from ._hermite import hermite, interval_times
    except ImportError:
        hermite = interval_times = None
    try:
        from ._forces import signed_violation, task_forces
    except ImportError:
        signed_violation = task_forces = None

__all__ = ["hermite", "interval", "interval_times", "intervals", "recurse", "reference_at", "sddot_bounds",
           "signed_violation", "stencil_sum", "stencil_weights", "task_forces", "w_limits", "walk"]
