"""Reliability benchmark: the 13-step verdict against the reachability verdict on random paths.

    python benchmarks/verdict_agreement.py [--paths 10000] [--grid 300] [--workers 2] [--seed 1]

Paths come from ``path_families.py`` (circles, ellipses, lines, quadratics, splines, lines ending
within 1 mm of the singular line y = 0). Each goes through ``verify_path`` as users call it (the grid
is refined while the verdicts disagree); the table counts disagreements that survive (target 0), the
paths that needed a finer grid, and paths per second. Not part of the test suite (it takes minutes).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))

from path_families import FAMILIES, crosses_singular_line, random_path  # noqa: E402

ROBOT = pathlib.Path(__file__).resolve().parent.parent / "robots" / "planar_2rpr.urdf"
_robot = None


def _work(job: tuple[int, int, int]) -> tuple:
    global _robot
    from pmsing import load_robot
    from pmsing.analysis import verify_path

    if _robot is None:
        _robot = load_robot(ROBOT)
    seed, start, count = job
    rng = np.random.default_rng([seed, start])
    rows = []
    for k in range(start, start + count):
        path = random_path(rng, k)
        result = verify_path(_robot, path, grid_points=GRID)
        rows.append((path.name, FAMILIES[k % len(FAMILIES)], result.trackable, result.reachability.trackable,
                     result.grid_points > 2 * GRID, crosses_singular_line(path), result.reason,
                     result.reachability.reason))
    return rows


GRID = 300


def main() -> int:
    global GRID
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paths", type=int, default=10000)
    parser.add_argument("--grid", type=int, default=300)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    GRID = args.grid
    chunk = 50
    jobs = [(args.seed, start, min(chunk, args.paths - start)) for start in range(0, args.paths, chunk)]
    start = time.perf_counter()
    rows = []
    with multiprocessing.get_context("fork").Pool(args.workers) as pool:
        for k, part in enumerate(pool.imap_unordered(_work, jobs)):
            rows += part
            done = len(rows)
            rate = done / (time.perf_counter() - start)
            print(f"\r{done}/{args.paths} paths, {rate:.1f}/s, ETA {(args.paths - done) / rate:.0f} s",
                  end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    elapsed = time.perf_counter() - start
    disagree = [r for r in rows if r[2] != r[3]]
    print("| family | paths | trackable | crossing y = 0 | refined | disagreements |")
    print("| --- | --- | --- | --- | --- | --- |")
    for family in FAMILIES:
        part = [r for r in rows if r[1] == family]
        print(f"| {family} | {len(part)} | {sum(r[2] for r in part)} | {sum(r[5] for r in part)} | "
              f"{sum(r[4] for r in part)} | {sum(r[2] != r[3] for r in part)} |")
    print(f"| all | {len(rows)} | {sum(r[2] for r in rows)} | {sum(r[5] for r in rows)} | {sum(r[4] for r in rows)} "
          f"| {len(disagree)} |")
    print(f"\n{len(rows)} paths in {elapsed:.0f} s on {args.workers} workers: {len(rows) / elapsed:.1f} paths/s; "
          f"grid {GRID}, seed {args.seed}; disagreements {len(disagree)} (target 0)")
    for name, family, a, b, _, _, reason_a, reason_b in disagree[:20]:
        print(f"  {name}: 13-step {a} ({reason_a}); reachability {b} ({reason_b})")
    return 0 if not disagree else 1


if __name__ == "__main__":
    sys.exit(main())
