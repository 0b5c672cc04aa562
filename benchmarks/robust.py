"""Robust analysis speed, paired in one run: nominal verification vs robust verification (8 vertices)
and one robust plan, on thesis paths; prints a table.

    python benchmarks/robust.py [--paths 2,3,5] [--sets example17] [--grid 1000] [--repeat 5] [--baseline REV]

``--sets`` names files of ``robots/uncertainty/`` (default Example 17's set, the issue's). The two
verifications alternate ``--repeat`` times (the host's speed drifts); the table gives their
medians and the median of the per-pair ratios, and the median of ``--repeat`` robust plans. Issue 10's
targets: ratio ≤ 3, one robust plan ≤ 5 s.

``--baseline REV`` times the robust plans of that revision of pmsing too, checked out in a temporary
git worktree: this tree and the revision run in fresh processes of this script, alternating
``--repeat`` times, and the table adds the revision's plan time and the median per-pair speed-up.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
#: Issue 10: robust verification ≤ 3× the nominal one; one robust plan ≤ 5 s.
TARGET_RATIO, TARGET_PLAN = 3.0, 5.0


def measure(sets: list[str], paths: list[str], grid: int, repeat: int, verifications: bool = True
            ) -> dict[str, dict]:
    """{"set path": {nominal, robust, ratio (medians), plan (median s), reserve}} with whatever pmsing
    is importable (verifications skipped when not asked for)."""
    from pmsing import load_robot
    from pmsing.analysis.verdict import verify_dynamics
    from pmsing.path import load_path
    from pmsing.path_dynamics import PathDynamics
    from pmsing.uncertainty import load_uncertainty
    from pmsing.uncertainty.robust_analysis import robust_plan
    from pmsing.uncertainty.robust_sets import RobustPathDynamics

    robot = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    out = {}
    for set_name, number in ((a, b) for a in sets for b in paths):
        uset = load_uncertainty(ROOT / "robots" / "uncertainty" / f"{set_name}.yaml")
        path = load_path(f"thesis:{number}")
        verify_dynamics(PathDynamics(robot, path), grid, reachability=False)  # warm-up
        nominal, robust, plans = [], [], []
        for _ in range(repeat if verifications else 0):
            t0 = time.perf_counter()
            verify_dynamics(PathDynamics(robot, path), grid, reachability=False)
            t1 = time.perf_counter()
            verify_dynamics(RobustPathDynamics(robot, path, uset), grid, reachability=False)
            t2 = time.perf_counter()
            nominal.append(t1 - t0)
            robust.append(t2 - t1)
        reserve = None
        for _ in range(repeat):
            t0 = time.perf_counter()
            result = robust_plan(robot, path, uset, 2e-3, grid)
            plans.append(time.perf_counter() - t0)
            reserve = result.reserve
        out[f"{set_name} {number}"] = {"nominal": statistics.median(nominal) if nominal else None,
                       "robust": statistics.median(robust) if robust else None,
                       "ratio": statistics.median(b / a for a, b in zip(nominal, robust)) if nominal else None,
                       "plan": statistics.median(plans), "reserve": reserve}
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paths", default="2,3,5")
    parser.add_argument("--sets", default="example17")
    parser.add_argument("--grid", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--baseline", metavar="REV", help="also time this git revision's robust plans")
    parser.add_argument("--emit-json", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--plans-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    paths, sets = args.paths.split(","), args.sets.split(",")
    if args.emit_json:
        print(json.dumps(measure(sets, paths, args.grid, args.repeat, not args.plans_only)))
        return 0
    result = measure(sets, paths, args.grid, args.repeat)
    old: dict[str, list[float]] = {}
    new: dict[str, list[float]] = {}
    if args.baseline:
        from revision import checkout, emitted

        with checkout(args.baseline) as tree:
            for _ in range(args.repeat):  # alternating fresh processes, one plan per path each
                for store, source in ((new, str(ROOT)), (old, tree)):
                    for number, value in emitted(__file__, source, "--paths", args.paths, "--sets", args.sets,
                                                 "--grid", str(args.grid), "--repeat", "1", "--plans-only").items():
                        store.setdefault(number, []).append(value["plan"])
    header = (f"{'set, path':21s} {'nominal verify s':>17s} {'robust verify s':>16s} {'ratio':>6s} {'robust plan s':>14s} "
              f"{'reserve':>8s}")
    if args.baseline:
        header += f" {'paired plan s':>14s} {args.baseline[:7] + ' plan s':>15s} {'speed-up':>9s}"
    print(header + "  check")
    ok_all = True
    for number, row in result.items():
        ok = row["ratio"] <= TARGET_RATIO and row["plan"] <= TARGET_PLAN
        set_name, path_number = number.split()
        line = (f"{set_name + ', thesis:' + path_number:21s} {row['nominal']:17.3f} {row['robust']:16.3f} {row['ratio']:6.2f} "
                f"{row['plan']:14.2f} {row['reserve']:8.3g}")
        if args.baseline:
            ratios = [b / a for a, b in zip(new[number], old[number])]
            line += (f" {statistics.median(new[number]):14.2f} {statistics.median(old[number]):15.2f} "
                     f"{statistics.median(ratios):8.2f}×")
        print(line + f"  {'ok' if ok else 'SLOW'}")
        ok_all &= ok
    return 0 if ok_all else 1


if __name__ == "__main__":
    sys.exit(main())
