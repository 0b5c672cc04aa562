#!/usr/bin/env python3
"""pmsing's time-optimal planner against TOPP-RA (toppra) on the same models and grids.

Per case: durations of pmsing's time-optimal trajectory and of toppra's collocation optimum on the
same nodes, the dense force check of both (``pmsing check``: excess over the limits, N), and — on
paths without singularities, where toppra's standard ``SecondOrderConstraint`` route applies — the
end-to-end wall time of both from the same model functions on the same grid.

    python benchmarks/compare_toppra.py [--samples 10] [--repeat 5] [--baseline REV]

``--baseline REV`` (e.g. ``0bc8617``, version 0.2.0) adds a second table: pmsing's planning time and
duration per case for the current code and for that revision (a temporary git worktree), each in
fresh processes, alternating ``--repeat`` times — the speed-up over the previous release and the
change of the durations.
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from toppra_reference import toppra_on_rows, toppra_second_order, zoh_trajectory  # noqa: E402

from pmsing.analysis.phase_plane import build_phase_plane  # noqa: E402
from pmsing.model import load_robot  # noqa: E402
from pmsing.model.example_robots import example_robot_path  # noqa: E402
from pmsing.path import load_path  # noqa: E402
from pmsing.path_dynamics import PathDynamics  # noqa: E402
from pmsing.trajectory import check_trajectory, plan_time_optimal  # noqa: E402
from pmsing.trajectory.time_optimal import SINGULAR_REFINEMENT  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
GRID = 1000


def median_time(function, repeat: int):
    times, value = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def plan_times(repeat: int) -> dict:
    """{case: (median planning time s, duration s)} with whatever pmsing is importable."""
    planar = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    ur5 = load_robot(example_robot_path("ur5"), open_chain=True)
    out = {}
    for name, robot, spec in [(f"planar thesis:{n}", planar, f"thesis:{n}") for n in (2, 3, 5)] + [
            ("planar away from y=0", planar, str(ROOT / "robots/paths/planar_away_from_singularity.yaml")),
            ("UR5 joint spline", ur5, str(ROOT / "robots/paths/ur5_joint_spline.yaml"))]:
        path = load_path(spec)
        plan_time_optimal(robot, path, GRID)  # warm-up
        elapsed, trajectory = median_time(lambda: plan_time_optimal(robot, path, GRID), repeat)
        out[name] = (elapsed, trajectory.duration)
    return out


def against_baseline(revision: str, repeat: int) -> None:
    from revision import ROOT as here, checkout, emitted

    with checkout(revision) as tree:
        ours, theirs = [], []
        for _ in range(repeat):
            ours.append(emitted(__file__, here, "--repeat", "3"))
            theirs.append(emitted(__file__, tree, "--repeat", "3"))
    print(f"\nagainst {revision[:7]} (fresh processes, alternating, {repeat} pairs; medians)")
    print(f"{'case':<22}{'T now':>12}{'T ' + revision[:7]:>14}{'|ΔT|/T':>10}{'plan s':>9}{revision[:7] + ' s':>11}"
          f"{'speed-up':>9}")
    for name in ours[0]:
        t_now, t_old = ours[-1][name][1], theirs[-1][name][1]
        now = statistics.median(r[name][0] for r in ours)
        old = statistics.median(r[name][0] for r in theirs)
        ratio = statistics.median(b[name][0] / a[name][0] for a, b in zip(ours, theirs))
        print(f"{name:<22}{t_now:>12.8f}{t_old:>14.8f}{abs(t_now - t_old) / t_old:>10.1e}{now:>9.3f}{old:>11.3f}"
              f"{ratio:>8.2f}×")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10, help="check samples per interval")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--baseline", metavar="REV", help="also time this git revision of pmsing")
    parser.add_argument("--emit-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.emit_json:
        import json

        print(json.dumps(plan_times(args.repeat)))
        return
    planar = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    ur5 = load_robot(example_robot_path("ur5"), open_chain=True)
    cases = [(f"planar thesis:{n}", planar, f"thesis:{n}", True) for n in (2, 3, 5)]
    cases += [("planar away from y=0", planar, str(ROOT / "robots/paths/planar_away_from_singularity.yaml"), False),
              ("UR5 joint spline", ur5, str(ROOT / "robots/paths/ur5_joint_spline.yaml"), False)]
    print(f"{'case':<22}{'pmsing T':>10}{'toppra T':>10}{'ratio':>8}{'pmsing excess N':>17}{'toppra excess N':>17}"
          f"{'pmsing s':>10}{'toppra s':>10}{'speed-up':>9}")
    for name, robot, spec, singular in cases:
        path = load_path(spec)
        ours = plan_time_optimal(robot, path, GRID)  # warm-up (imports, caches)
        plane = build_phase_plane(PathDynamics(robot, path), GRID, singular_refinement=SINGULAR_REFINEMENT)
        grid, sd, t_collocation = toppra_on_rows(plane)
        ours_excess = check_trajectory(PathDynamics(robot, path), ours, args.samples).max_force_excess
        theirs_excess = check_trajectory(PathDynamics(robot, path), zoh_trajectory(grid, sd, path.name),
                                         args.samples).max_force_excess
        end_to_end = "—"
        speed = "—"
        if singular:
            t_pmsing, ours = median_time(lambda: plan_time_optimal(robot, path, GRID), args.repeat)
        else:
            uniform = plane.s[[k for k in range(len(plane)) if k + 1 == len(plane) or plane.s[k + 1] > plane.s[k]]]
            # Interleaved runs, so that a change of the host's speed affects both alike; the
            # speed-up is the median of the per-pair ratios.
            ours_times, theirs_times = [], []
            for _ in range(args.repeat):
                t_ours, ours = median_time(lambda: plan_time_optimal(robot, path, GRID), 1)
                t_theirs, _ = median_time(lambda: toppra_second_order(PathDynamics(robot, path), uniform), 1)
                ours_times.append(t_ours), theirs_times.append(t_theirs)
            t_pmsing, t_toppra = statistics.median(ours_times), statistics.median(theirs_times)
            end_to_end = f"{t_toppra:.3f}"
            speed = f"{statistics.median(b / a for a, b in zip(ours_times, theirs_times)):.2f}×"
        print(f"{name:<22}{ours.duration:>10.4f}{t_collocation:>10.4f}{ours.duration / t_collocation:>8.4f}"
              f"{ours_excess:>17.3g}{theirs_excess:>17.3g}{t_pmsing:>10.3f}{end_to_end:>10}{speed:>9}")
    if args.baseline:
        against_baseline(args.baseline, args.repeat)


if __name__ == "__main__":
    main()
