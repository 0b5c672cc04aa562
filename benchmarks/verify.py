#!/usr/bin/env python3
"""Time the verification per thesis path and for the Stewart path through its singular pose.

Columns: model sampling (path dynamics at every node, singular positions, feasible-set rows),
the reachability verdict (controllable sets, N = 1000 grid points), the full 13-step analysis
(model sampling included) — the median of ``--repeat`` runs.

    python benchmarks/verify.py [--repeat 3] [--baseline REV]

``--baseline REV`` (e.g. ``0bc8617``, version 0.2.0) times that revision of pmsing too, checked out in
a temporary git worktree: both run in fresh processes of this script, alternating ``--repeat`` times
(the host's speed drifts 2×), and the table adds the baseline's full time and the speed-up.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
#: Issue 13: full analysis ≤ 0.1 s per thesis path (was 2 s); the Stewart path keeps its 20 s.
TARGETS = {"reachability": 0.3, "full": 0.1, "stewart": 20.0}
CASES = [(f"thesis:{n}", "planar", f"thesis:{n}") for n in range(1, 7)]
CASES.append(("stewart singular path", "stewart", str(ROOT / "robots" / "paths" / "stewart_through_singularity.yaml")))


def measure(repeat: int) -> dict[str, dict]:
    """{case: {sampling, reach, full (medians, s), trackable}} with whatever pmsing is importable."""
    from pmsing.analysis import build_phase_plane, reachability_verdict, verify_path
    from pmsing.model import load_robot
    from pmsing.path import load_path
    from pmsing.path_dynamics import PathDynamics

    robots = {"planar": load_robot(ROOT / "robots" / "planar_2rpr.urdf"),
              "stewart": load_robot(ROOT / "robots" / "stewart_platform.urdf")}
    out = {}
    for name, robot_name, spec in CASES:
        robot, path = robots[robot_name], load_path(spec)
        verify_path(robot, path, grid_points=1000)  # warm-up
        sampling, reach, full = [], [], []
        trackable = False
        for _ in range(repeat):
            start = time.perf_counter()
            plane = build_phase_plane(PathDynamics(robot, path), 1000)
            sampling.append(time.perf_counter() - start)
            start = time.perf_counter()
            reachability_verdict(plane)
            reach.append(time.perf_counter() - start)
            start = time.perf_counter()
            trackable = verify_path(robot, path, grid_points=1000).trackable
            full.append(time.perf_counter() - start)
        out[name] = {"sampling": statistics.median(sampling), "reach": statistics.median(reach),
                     "full": statistics.median(full), "trackable": bool(trackable)}
    return out


def table(current: dict[str, list[dict]], baseline: dict[str, list[dict]] | None, label: str) -> bool:
    head = f"{'path':<24}{'sampling s':>11}{'reach s':>9}{'full s':>8}{'target':>8}"
    if baseline:
        head += f"{label + ' s':>16}{'speed-up':>10}"
    print(head + "  verdict      check")
    ok = True
    for name, _, _ in CASES:
        runs = current[name]
        sampling = statistics.median(r["sampling"] for r in runs)
        reach = statistics.median(r["reach"] for r in runs)
        full = statistics.median(r["full"] for r in runs)
        target = TARGETS["stewart"] if name.startswith("stewart") else TARGETS["full"]
        met = full <= target and reach <= TARGETS["reachability"]
        ok &= met
        line = f"{name:<24}{sampling:>11.3f}{reach:>9.3f}{full:>8.3f}{target:>8.1f}"
        if baseline:
            old = statistics.median(r["full"] for r in baseline[name])
            ratios = [b["full"] / a["full"] for a, b in zip(runs, baseline[name])]
            line += f"{old:>16.3f}{statistics.median(ratios):>9.2f}×"
        print(f"{line}  {'trackable' if runs[-1]['trackable'] else 'untrackable':<12} {'ok' if met else 'SLOW'}")
    return ok


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--baseline", metavar="REV", help="also time this git revision of pmsing")
    parser.add_argument("--emit-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.emit_json:
        print(json.dumps(measure(args.repeat)))
        return 0
    if not args.baseline:
        result = measure(args.repeat)
        return 0 if table({k: [v] for k, v in result.items()}, None, "") else 1
    from revision import checkout, emitted

    current: dict[str, list[dict]] = {name: [] for name, _, _ in CASES}
    baseline: dict[str, list[dict]] = {name: [] for name, _, _ in CASES}
    with checkout(args.baseline) as tree:
        for _ in range(args.repeat):  # alternating fresh processes, one median-of-3 each
            for store, source in ((current, str(ROOT)), (baseline, tree)):
                for name, value in emitted(__file__, source, "--repeat", "3").items():
                    store[name].append(value)
    return 0 if table(current, baseline, f"{args.baseline[:7]}") else 1


if __name__ == "__main__":
    sys.exit(main())
