#!/usr/bin/env python3
"""The compiled loops against the pure-Python loops they replace, in one run (same results).

Per case: the controllable sets of a phase plane (``controllable_sets``), a verification without the
reachability verdict (``verify_dynamics``: sampling, the ṡ² limits, switching points and the boundary
curves, whose steps are compiled), the same for Example 17's set, and one time-optimal plan, each timed
with every compiled loop (``LOOPS``) and with them off,
alternating ``--repeat`` times (medians; the host's speed drifts). The last column checks that both
gave the same results bit for bit.

    python benchmarks/compiled_loops.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pmsing.analysis import compiled  # noqa: E402
from pmsing.analysis.phase_plane import build_phase_plane  # noqa: E402
from pmsing.analysis.reachability import controllable_sets  # noqa: E402
from pmsing.analysis.verdict import verify_dynamics  # noqa: E402
from pmsing.model import load_robot  # noqa: E402
from pmsing.model.example_robots import example_robot_path  # noqa: E402
from pmsing.path import load_path  # noqa: E402
from pmsing.path_dynamics import PathDynamics  # noqa: E402
from pmsing.trajectory import plan_time_optimal  # noqa: E402
from pmsing.uncertainty import load_uncertainty  # noqa: E402
from pmsing.uncertainty.robust_sets import RobustPathDynamics  # noqa: E402


#: The compiled loops switched off for the Python timings (``pmsing.analysis.compiled``).
LOOPS = ("walk", "intervals", "recurse", "stencil_sum", "stencil_weights", "w_limits", "reference_at", "sddot_bounds",
         "hermite", "interval_times", "task_forces", "signed_violation")


def timed(function):
    start = time.perf_counter()
    value = function()
    return time.perf_counter() - start, value


def fingerprint(value) -> list:
    """The arrays a result is made of (for the bit-for-bit comparison)."""
    if isinstance(value, tuple):
        return list(value)
    if hasattr(value, "boundary_curves"):
        return [np.concatenate([c.s, c.sdot, c.sddot, c.order]) for c in value.boundary_curves]
    return [value.s, value.sdot, value.sddot]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    loops = {name: getattr(compiled, name) for name in LOOPS}
    if any(f is None for f in loops.values()):
        print("the compiled loops are not built (or PMSING_PURE_PYTHON is set): nothing to compare", file=sys.stderr)
        return 1

    def switch(on: bool) -> None:
        for name, f in loops.items():
            setattr(compiled, name, f if on else None)

    planar = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    ur5 = load_robot(example_robot_path("ur5"), open_chain=True)
    ex17 = load_uncertainty(ROOT / "robots" / "uncertainty" / "example17.yaml")
    cases = []
    for spec in ("thesis:2", "thesis:3"):
        path = load_path(spec)
        dynamics = PathDynamics(planar, path)
        plane = build_phase_plane(dynamics, 1000)
        robust_plane = build_phase_plane(RobustPathDynamics(planar, path, ex17), 1000)
        cases += [(f"controllable sets, {spec}", lambda p=plane: controllable_sets(p)),
                  (f"controllable sets, {spec}, Ex. 17 set", lambda p=robust_plane: controllable_sets(p)),
                  (f"verification, no reachability, {spec}", lambda d=dynamics: verify_dynamics(d, 1000, reachability=False)),
                  (f"same, Ex. 17 set, {spec}", lambda p=path: verify_dynamics(RobustPathDynamics(planar, p, ex17), 1000,
                                                                                reachability=False)),
                  (f"time-optimal plan, {spec}", lambda p=path: plan_time_optimal(planar, p, 1000))]
    away = load_path(str(ROOT / "robots" / "paths" / "planar_away_from_singularity.yaml"))
    spline = load_path(str(ROOT / "robots" / "paths" / "ur5_joint_spline.yaml"))
    cases += [("time-optimal plan, planar away from y=0", lambda: plan_time_optimal(planar, away, 1000)),
              ("time-optimal plan, UR5 joint spline", lambda: plan_time_optimal(ur5, spline, 1000))]
    print(f"{'case':<44}{'compiled s':>12}{'Python s':>11}{'speed-up':>10}  same")
    for name, function in cases:
        function()  # warm-up (caches, imports)
        ours, theirs, same = [], [], True
        for _ in range(args.repeat):
            switch(True)
            t_compiled, a = timed(function)
            switch(False)
            t_python, b = timed(function)
            switch(True)
            ours.append(t_compiled), theirs.append(t_python)
            fa, fb = fingerprint(a), fingerprint(b)
            same = same and len(fa) == len(fb) and all(np.array_equal(x, y, equal_nan=True) for x, y in zip(fa, fb))
        ratio = statistics.median(b / a for a, b in zip(ours, theirs))
        print(f"{name:<44}{statistics.median(ours):>12.4f}{statistics.median(theirs):>11.4f}{ratio:>9.2f}×  "
              f"{'yes' if same else 'NO'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
