"""The compiled ordinary steps of boundary curves (``_curve_walk.c``), when the extension was built.

``walk`` is None when it was not (no C compiler at install time) or when the environment sets
``PMSING_PURE_PYTHON=1``; the boundary curves then take every step in Python. Both give the same
curves bit for bit (the extension repeats the Python loop's floating-point operations in order; the
tests compare the two), so the extension changes only the speed.
"""

from __future__ import annotations

import os
from typing import Callable, Optional

walk: Optional[Callable] = None
#: One query of the feasible s̈ interval, as :class:`~pmsing.feasibility.canonical.SddotTable` (tests).
interval: Optional[Callable] = None
if not os.environ.get("PMSING_PURE_PYTHON"):
    try:
        from ._curve_walk import interval, walk
    except ImportError:  # not built: the pure-Python loop
        walk = interval = None

__all__ = ["interval", "walk"]
