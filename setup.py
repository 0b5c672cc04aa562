"""Build of pmsing's one optional C extension (everything else is in pyproject.toml).

``pmsing.analysis._curve_walk`` takes the ordinary steps of boundary curves; it is optional: without a
C compiler the build skips it and pmsing runs the same loop in Python (same results, slower).
``-ffp-contract=off`` keeps the compiler from fusing multiply-adds, so that the results stay bit for
bit those of the Python loop.
"""

import sys

from setuptools import Extension, setup

flags = [] if sys.platform == "win32" else ["-O2", "-ffp-contract=off"]
setup(ext_modules=[Extension("pmsing.analysis._curve_walk", ["pmsing/analysis/_curve_walk.c"],
                             extra_compile_args=flags, optional=True)])
