"""Build of pmsing's optional C extensions (everything else is in pyproject.toml).

``pmsing.analysis._curve_walk`` takes the ordinary steps of boundary curves, ``_controllable`` the
controllable-set recursion, ``_stencil`` the coefficient interpolant's stencils and stencil sums,
``_velocity_limits`` the nodes' ṡ² limits from their rows, ``_control_law`` the modified controller's
scalar steps for many states (the deviation predictor), ``_hermite`` trajectories' Hermite pieces and
timing quadrature, ``_forces`` the self-check's force arithmetic; all are optional: without a C compiler the
build skips them and pmsing runs the same loops in Python (same results, slower).
``-ffp-contract=off`` keeps the compiler from fusing multiply-adds, so that the results stay bit for
bit those of the Python loops.
"""

import sys

from setuptools import Extension, setup

flags = [] if sys.platform == "win32" else ["-O2", "-ffp-contract=off"]
setup(ext_modules=[Extension(f"pmsing.analysis.{name}", [f"pmsing/analysis/{name}.c"], extra_compile_args=flags,
                             depends=["pmsing/analysis/_buffers.h", "pmsing/analysis/_cubic.h"], optional=True)
                   for name in ("_curve_walk", "_controllable", "_stencil", "_velocity_limits", "_control_law", "_hermite", "_forces")])
